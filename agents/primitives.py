"""The primitive maps of Table 1 and the masks, for one agent in one cycle.

:class:`MapContext` is one agent's view of a :class:`~agents.world.World` with caches:
reach times of velocity cells per object, and the impulse table (who reaches every
kicked ball when, and when it enters the goal), so that all maps of a cycle share their
work. Primitive maps (spec §5.1, [paper] Table 1):

=============  ============================================================  ==========
map            object / model                                                 radius
=============  ============================================================  ==========
GotoBall       the free ball, ``b0 + v_b(1 − 0.94^t)/0.06``                   kickable − 0.1
GotoTeam_j     teammate j (player model of §1.6.3)                            0.8
GotoOpp_k      opponent k                                                     0.8
GotoLoc        a special location (set pieces)                               max(1, 0.1·d_ball)
GotoDefloc     the default location                                           max(1, 0.1·d_ball)
Avoid*         ``−Goto*`` (AvoidBall: radius player+ball+0.5, horizon 15;     —
               AvoidTeam/AvoidOpp: horizon 10)
KicktoGoal     first crossing of the goal line between the posts             impulse
KicktoTeam_j   teammate j reaches the kicked ball (reach test)               impulse
KicktoOpp_k    opponent k reaches the kicked ball                            impulse
KickNear       the kicker gets the ball back nearer the goal (≥ 0.5 m, ≤ 2 s) impulse
KickFar        the ball has made 15 m towards the goal                        impulse
DontKick*      ``−Kick*``                                                     impulse
=============  ============================================================  ==========

Masks: :meth:`MapContext.forbidden_sector` (impulses whose ball hits the kicker,
[paper] Fig. 5), :meth:`MapContext.feasible` (impulses the kick can give),
:meth:`MapContext.stamina_mask` (speeds allowed by the stamina).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from agents import kernels
from agents.maps import (
    ActionMap,
    ImpulseGrid,
    VelocityGrid,
    avoid_map,
    bin_penalties,
    dont_map,
    propagate,
    reach_times,
    weights_from_times,
)
from agents.motion import Model, coast_steps, in_penalty_area
from agents.world import World
from soccer_env.params import HALF_LENGTH, HALF_WIDTH, KICK_EFFECT_LOSS

MAX_TURN_CYCLES = 3  # a half turn at full speed (spec §1.6.2)
NO_PROPAGATION = 1e12  # a propagation penalty that leaves no weight (exp(−1e12/τ) = 0)


@dataclass(frozen=True)
class MapConfig:
    """Every tunable of the maps (spec Appendix A; [design] unless marked)."""

    vgrid: VelocityGrid = field(default_factory=VelocityGrid)
    igrid: ImpulseGrid = field(default_factory=ImpulseGrid)
    tau: float = 10.0
    pen_dir: float = 2.0
    pen_speed: float = 2.0
    pen_dir_avoid: float = 2.0
    pen_speed_avoid: float = 2.0
    ball_horizon: int = 100
    loc_horizon: int = 100
    player_horizon: int = 100
    avoid_horizon: int = 10
    avoid_ball_horizon: int = 15
    impulse_horizon: int = 50
    t_avoid_opp: float = 10.0
    t_avoid_team: float = 10.0
    t_avoid_ball: float = 15.0  # [paper] 1.5 s in MovetoSpecloc
    ball_radius_margin: float = 0.1
    player_radius_margin: float = 0.2
    avoid_ball_margin: float = 0.5
    fs_horizon: int = 10
    fs_margin: float = 0.05
    near_min_progress: float = 0.5
    near_max_time: float = 20.0
    far_progress: float = 15.0
    post_margin: float = 0.3
    own_goal_margin: float = (
        2.0  # impulses whose ball would enter our goal ± this are masked
    )
    mate_radius_margin: float = 0.2
    opp_bonus: int = 0
    stamina_low: float = 0.5  # fraction of stamina_max below which speeds are capped
    stamina_low_speed: float = 0.6  # fraction of v_max allowed then
    stamina_critical: float = (
        0.35  # below this only the sustainable speed (no net loss)
    )
    cull_margin: float = 1.0
    # ablation switches (spec §11); the defaults are the team of the paper
    avoid_opp: bool = True  # AvoidOpp maps in the velocity composites (claim 1)
    avoid_team: bool = True  # AvoidTeam maps in the velocity composites
    avoid_boundary: bool = (
        False  # AvoidLoc maps of the nearest boundary points (claim 3)
    )
    t_avoid_boundary: float = 10.0  # their filter, cycles
    combine: str = "mav"  # "mav" [paper] or "sum" (DAMN-style summed votes, claim 7)
    propagate: bool = True  # propagation for non-reaching actions (spec §3, claim 8)
    use_forbidden_sector: bool = True  # the ForbiddenSector mask (claim 9)

    def __post_init__(self) -> None:
        if self.combine not in ("mav", "sum"):
            raise ValueError(
                f"MapConfig.combine: use 'mav' or 'sum', got {self.combine!r}"
            )

    @property
    def fusable(self) -> bool:
        """The compiled velocity composite covers this configuration."""
        return self.combine == "mav" and not self.avoid_boundary

    def penalties(self, avoid: bool) -> tuple[float, float]:
        """Propagation penalties (per 5°, per 0.1 m/cycle) of Goto (``avoid=False``) or
        Avoid maps; with ``propagate=False`` penalties so large that no non-reaching cell
        keeps a weight."""
        if not self.propagate:
            return NO_PROPAGATION, NO_PROPAGATION
        return (
            (self.pen_dir_avoid, self.pen_speed_avoid)
            if avoid
            else (self.pen_dir, self.pen_speed)
        )

    @classmethod
    def fast(cls) -> MapConfig:
        """The reduced "fast" grids (36 × 6 velocities, 36 × 9 impulses) of spec §1.2."""
        return cls(vgrid=VelocityGrid(36, 6), igrid=ImpulseGrid(36, 9))


@functools.lru_cache(maxsize=16)
def _vgrid(n_dir: int, n_speed: int, v_max: float) -> VelocityGrid:
    return VelocityGrid(n_dir, n_speed, v_max)


@functools.lru_cache(maxsize=16)
def _igrid(n_dir: int, n_mag: int, m_max: float) -> ImpulseGrid:
    return ImpulseGrid(n_dir, n_mag, m_max)


@functools.lru_cache(maxsize=16)
def _impulse_fac(decay: float, T: int) -> np.ndarray:
    """The impulse table's coasting factors ``(1 − decay^t)/(1 − decay)``, t = 0..T
    (read-only, shared)."""
    fac = (1.0 - decay ** np.arange(T + 1)) / (1.0 - decay)
    fac.flags.writeable = False
    return fac


_VC_CONSTANTS: dict[tuple[int, int, int], tuple] = {}


def _vc_constants(cfg: MapConfig, vgrid: VelocityGrid, m: Model) -> tuple:
    """The per-configuration constants of the compiled velocity composite: propagation
    penalties (Goto, Avoid), the turn limit, tan of half a bin, the AvoidBall radius
    (kept by the identity of the frozen config, grid and model)."""
    key = (id(cfg), id(vgrid), id(m))
    hit = _VC_CONSTANTS.get(key)
    if hit is None or hit[0] is not cfg or hit[1] is not vgrid or hit[2] is not m:
        pd, ps = bin_penalties(vgrid, *cfg.penalties(False))
        pda, psa = bin_penalties(vgrid, *cfg.penalties(True))
        consts = (
            pd,
            ps,
            pda,
            psa,
            math.radians(m.maxmoment),
            math.tan(vgrid.bin_width / 2.0),
            m.player_size + m.ball_size + cfg.avoid_ball_margin,
        )
        if len(_VC_CONSTANTS) > 64:
            _VC_CONSTANTS.clear()
        hit = _VC_CONSTANTS[key] = (cfg, vgrid, m, consts)
    return hit[3]


class MapContext:
    """One agent's maps in one cycle; all results are cached.

    Args:
        world: the team's world model of this cycle.
        k: the agent's uniform index (0-based) in ``world``.
        cfg: the map configuration.
        effort: the agent's (estimated) effort.
    """

    def __init__(
        self,
        world: World,
        k: int,
        cfg: MapConfig | None = None,
        effort: float | None = None,
    ) -> None:
        self.world = world
        self.k = k
        self.cfg = cfg = cfg or MapConfig()
        self.model = m = world.model
        self.p = world.us_pos[k]
        self.u = world.us_vel[k]
        self.body = float(world.us_body[k])
        self.effort = m.effort_max if effort is None else float(effort)
        self.goalie = bool(world.us_goalie[k])
        self.vgrid = _vgrid(cfg.vgrid.n_dir, cfg.vgrid.n_speed, m.v_max)
        self.igrid = _igrid(cfg.igrid.n_dir, cfg.igrid.n_mag, m.m_max)
        self._cache: dict = {}

    # ----------------------------------------------------------------------- helpers
    @property
    def d_ball(self) -> float:
        d = self._cache.get("d_ball")
        if d is None:
            (bx, by), (px, py) = self.world.ball.tolist(), self.p.tolist()
            d = self._cache["d_ball"] = float(math.hypot(bx - px, by - py))
        return d

    @property
    def kickable(self) -> bool:
        return bool(self.world.us_kickable[self.k])

    def _times(self, key: object, path: np.ndarray, radius: float) -> np.ndarray:
        if key not in self._cache:
            self._cache[key] = reach_times(
                self.p,
                self.u,
                self.body,
                self.vgrid,
                path,
                radius,
                self.model,
                self.effort,
            )
        return self._cache[key]

    def _prop(self, key: object, t: np.ndarray, avoid: bool) -> np.ndarray:
        pk = ("prop", key)
        if pk not in self._cache:
            pd, ps = self.cfg.penalties(avoid)
            self._cache[pk] = propagate(t, self.vgrid, pd, ps)
        return self._cache[pk]

    def ball_radius(self) -> float:
        """GotoBall's radius: kickable area − 0.1 (the goalie in its own penalty area:
        the reliable catch distance − 0.1)."""
        m = self.model
        if self.goalie and bool(in_penalty_area(self.world.ball, own=True)):
            return max(m.catch_reach, m.kickable_area) - self.cfg.ball_radius_margin
        return m.kickable_area - self.cfg.ball_radius_margin

    loc_radius_override: float | None = None

    def loc_radius(self) -> float:
        """GotoLoc's radius: max(1, 0.1·d_ball) (helios-base's go-to tolerance)."""
        if self.loc_radius_override is not None:
            return self.loc_radius_override
        return max(1.0, 0.1 * self.d_ball)

    def player_paths(self, horizon: int) -> np.ndarray:
        """Predicted positions of all players (ours, then theirs), (n, horizon+1, 2)."""
        key = ("ppaths", horizon)
        cache = self.world._cache
        out = cache.get(key)
        if out is None:  # motion.obstacle_path, compiled
            m, w = self.model, self.world
            t, f = coast_steps(horizon, m.player_decay)
            out = np.empty((w.n_us + w.n_them, horizon + 1, 2))
            kernels.obstacle_paths(
                np.ascontiguousarray(w.all_pos),
                np.ascontiguousarray(w.all_vel),
                t,
                f,
                m.player_decay,
                m.player_speed_max,
                out,
            )
            cache[key] = out
        return out

    def _player_index(self, side: str, q: int) -> int:
        return q if side == "us" else self.world.n_us + q

    # ----------------------------------------------------------------------- velocity times
    def times_ball(
        self, horizon: int | None = None, radius: float | None = None
    ) -> np.ndarray:
        h = horizon or self.cfg.ball_horizon
        r = self.ball_radius() if radius is None else radius
        return self._times(("ball", h, r), self.world.ball_path(h), r)

    def times_loc(
        self, loc: np.ndarray, radius: float | None = None, horizon: int | None = None
    ) -> np.ndarray:
        h = horizon or self.cfg.loc_horizon
        r = self.loc_radius() if radius is None else radius
        loc = np.asarray(loc, dtype=np.float64)
        path = np.broadcast_to(loc, (h + 1, 2))
        return self._times(("loc", float(loc[0]), float(loc[1]), h, r), path, r)

    def times_player(
        self, side: str, q: int, horizon: int | None = None, avoid: bool = False
    ) -> np.ndarray:
        """Reach times of a player (radius 2·player_size + margin). For avoiding, a
        player already that close counts only for approaching it further (radius 0.8 of
        its distance), as in the compiled avoid groups."""
        h = horizon or self.cfg.player_horizon
        idx = self._player_index(side, q)
        path = self.player_paths(h)[idx]
        r = 2.0 * self.model.player_size + self.cfg.player_radius_margin
        d0 = float(math.hypot(*(path[0] - self.p)))
        if avoid:
            r = min(r, 0.8 * d0 / (1.0 + math.tan(self.vgrid.bin_width / 2.0)))
        return self._times(("player", idx, h, r), path, r)

    # ----------------------------------------------------------------------- velocity maps
    def goto_ball(self) -> ActionMap:
        t = self._prop("ball", self.times_ball(), False)
        return ActionMap(weights_from_times(t, self.cfg.tau), self.vgrid, "GotoBall")

    def avoid_ball(self) -> ActionMap:
        c = self.cfg
        r = self.model.player_size + self.model.ball_size + c.avoid_ball_margin
        # as for players: a ball already that close counts only for approaching it
        r = min(r, 0.8 * self.d_ball / (1.0 + math.tan(self.vgrid.bin_width / 2.0)))
        t = self.times_ball(c.avoid_ball_horizon + MAX_TURN_CYCLES, r)
        tp = self._prop(("avoid_ball", r), t, True)
        return ActionMap(-weights_from_times(tp, c.tau), self.vgrid, "AvoidBall")

    def goto_team(self, j: int) -> ActionMap:
        t = self._prop(("team", j), self.times_player("us", j), False)
        return ActionMap(
            weights_from_times(t, self.cfg.tau), self.vgrid, f"GotoTeam_{j + 1}"
        )

    def goto_opp(self, q: int) -> ActionMap:
        t = self._prop(("opp", q), self.times_player("them", q), False)
        return ActionMap(
            weights_from_times(t, self.cfg.tau), self.vgrid, f"GotoOpp_{q + 1}"
        )

    def avoid_team(self, j: int) -> ActionMap:
        h = self.cfg.avoid_horizon + MAX_TURN_CYCLES
        t = self._prop(("team", j, h), self.times_player("us", j, h, avoid=True), True)
        return ActionMap(
            -weights_from_times(t, self.cfg.tau), self.vgrid, f"AvoidTeam_{j + 1}"
        )

    def avoid_opp(self, q: int) -> ActionMap:
        h = self.cfg.avoid_horizon + MAX_TURN_CYCLES
        t = self._prop(("opp", q, h), self.times_player("them", q, h, avoid=True), True)
        return ActionMap(
            -weights_from_times(t, self.cfg.tau), self.vgrid, f"AvoidOpp_{q + 1}"
        )

    def goto_loc(self, loc: np.ndarray, name: str = "GotoLoc") -> ActionMap:
        t = self.times_loc(loc)
        key = ("loc", float(loc[0]), float(loc[1]))
        return ActionMap(
            weights_from_times(self._prop(key, t, False), self.cfg.tau),
            self.vgrid,
            name,
        )

    def goto_defloc(self, loc: np.ndarray) -> ActionMap:
        return self.goto_loc(loc, "GotoDefloc")

    def avoid_loc(self, loc: np.ndarray) -> ActionMap:
        return avoid_map(self.goto_loc(loc), "AvoidLoc")

    def avoid_defloc(self, loc: np.ndarray) -> ActionMap:
        return avoid_map(self.goto_defloc(loc), "AvoidDefloc")

    def avoid_boundary(self) -> ActionMap:
        """``MAV`` of ``filter(AvoidLoc(b), t_avoid_boundary)`` over the nearest point of
        each boundary line (touch lines, goal lines) — the boundary handling the paper's
        team played better without (spec §11, claim 3) [design]."""
        if "avoid_boundary" in self._cache:
            return self._cache["avoid_boundary"]
        x, y = float(self.p[0]), float(self.p[1])
        hl, hw = HALF_LENGTH, HALF_WIDTH
        points = (
            (min(max(x, -hl), hl), hw),
            (min(max(x, -hl), hl), -hw),
            (hl, min(max(y, -hw), hw)),
            (-hl, min(max(y, -hw), hw)),
        )
        lim = self.cfg.t_avoid_boundary + self.turn_cycles()[:, None] + 1e-9
        t = np.full(self.vgrid.shape, np.inf)
        for b in points:
            tb = self.times_loc(np.array(b), radius=self.model.player_size)
            t = np.minimum(t, np.where(tb <= lim, tb, np.inf))
        res = ActionMap(
            -weights_from_times(t, self.cfg.tau), self.vgrid, "AvoidBoundary"
        )
        self._cache["avoid_boundary"] = res
        return res

    def turn_cycles(self) -> np.ndarray:
        """(D,) turn cycles before each direction row starts moving."""
        if "nturn" not in self._cache:
            m = self.model
            self._cache["nturn"] = kernels.turn_rows(
                self.vgrid.dirs,
                float(math.hypot(*self.u)),
                m.player_decay,
                math.radians(m.maxmoment),
                m.inertia_moment,
            )
        return self._cache["nturn"]

    def avoid_group(self, side: str, horizon: float) -> ActionMap:
        """``MAV`` of ``filter(Avoid_q, horizon)`` over the players of ``side`` ("us":
        teammates, "them": opponents) — "all teammate and opponent maps are utilized"
        [paper]. Players that cannot be reached within the horizon are culled (spec
        §10.3); one compiled kernel does the group.

        The filter counts from the moment the motion starts, i.e. ``horizon`` plus the
        row's turn cycles [design]: otherwise a turn, which delays the motion, hides
        collisions just beyond the horizon and the player oscillates between headings.
        """
        key = ("avoid_group", side, horizon)
        if key in self._cache:
            return self._cache[key]
        name = "AvoidTeam_all" if side == "us" else "AvoidOpp_all"
        w, m, c = self.world, self.model, self.cfg
        h = c.avoid_horizon + MAX_TURN_CYCLES
        paths = self.player_paths(h)
        n_us = w.n_us
        sl = slice(0, n_us) if side == "us" else slice(n_us, n_us + w.n_them)
        use = np.full(sl.stop - sl.start, c.avoid_team if side == "us" else c.avoid_opp)
        if side == "us":
            use[self.k] = False
        r = 2.0 * m.player_size + c.player_radius_margin
        vel = w.all_vel[sl]
        cull = (
            (m.v_max + np.hypot(vel[:, 0], vel[:, 1]) / m.player_decay) * h
            + r
            + c.cull_margin
        )
        out = np.empty(self.vgrid.shape)
        pd, ps = bin_penalties(self.vgrid, *c.penalties(True))
        a_max = min(float(m.accel(self.effort)), m.player_accel_max)
        kernels.avoid_times(
            float(self.p[0]),
            float(self.p[1]),
            float(self.u[0]),
            float(self.u[1]),
            self.body,
            self.vgrid.dirs,
            self.vgrid.speeds,
            a_max,
            m.player_decay,
            math.radians(m.maxmoment),
            m.inertia_moment,
            np.ascontiguousarray(paths[sl]),
            use,
            cull,
            r,
            math.tan(self.vgrid.bin_width / 2.0),
            pd,
            ps,
            float(horizon),
            out,
        )
        res = ActionMap(-weights_from_times(out, c.tau), self.vgrid, name)
        self._cache[key] = res
        return res

    def velocity_composite(
        self, target: str, loc: np.ndarray | None = None, avoid_ball: bool = False
    ) -> ActionMap:
        """``MAV(Goto<target>, F(AvoidOpp_all), F(AvoidTeam_all)[, filter(AvoidBall,
        t_avoid_ball)]) ⊙ stamina`` in one compiled pass (``target``: "ball" or "loc");
        equal to the operator form of :mod:`agents.composites`."""
        w, m, c = self.world, self.model, self.cfg
        if target == "ball":
            r = self.ball_radius()
            path = w.ball_path(c.ball_horizon)
        else:
            r = self.loc_radius()
            path = np.empty((c.loc_horizon + 1, 2))
            path[:] = np.asarray(loc, dtype=np.float64)
        h = c.avoid_horizon + MAX_TURN_CYCLES
        shared = w._cache.get(("vc_shared", h))
        if shared is None:
            obs_r = 2.0 * m.player_size + c.player_radius_margin
            vel = np.ascontiguousarray(w.all_vel)
            n = len(vel)
            paths = w._cache.get(("ppaths", h))
            if paths is None:  # the paths and the culls in one compiled call
                paths = np.empty((n, h + 1, 2))
                cull = np.empty(n)
                t, f = coast_steps(h, m.player_decay)
                kernels.vc_shared(
                    np.ascontiguousarray(w.all_pos),
                    vel,
                    t,
                    f,
                    m.player_decay,
                    m.player_speed_max,
                    m.v_max,
                    h,
                    obs_r,
                    c.cull_margin,
                    paths,
                    cull,
                )
                w._cache[("ppaths", h)] = paths
            else:
                paths = np.ascontiguousarray(paths)
                cull = (
                    (m.v_max + np.hypot(vel[:, 0], vel[:, 1]) / m.player_decay) * h
                    + obs_r
                    + c.cull_margin
                )
            use_opp = np.zeros(len(paths), dtype=bool)
            use_opp[w.n_us :] = True
            bpath = np.ascontiguousarray(
                w.ball_path(c.avoid_ball_horizon + MAX_TURN_CYCLES)
            )
            shared = w._cache[("vc_shared", h)] = (paths, cull, use_opp, obs_r, bpath)
        paths, cull, use_opp, obs_r, bpath = shared
        use_team = ~use_opp if c.avoid_team else np.zeros_like(use_opp)
        use_team[self.k] = False
        if not c.avoid_opp:
            use_opp = np.zeros_like(use_opp)
        pd, ps, pda, psa, max_turn, tanhalf, ball_r = _vc_constants(c, self.vgrid, m)
        a_max = min(float(m.accel(self.effort)), m.player_accel_max)
        v_cap = self.speed_cap()
        out = np.empty(self.vgrid.shape)
        kernels.velocity_composite(
            float(self.p[0]),
            float(self.p[1]),
            float(self.u[0]),
            float(self.u[1]),
            self.body,
            self.vgrid.dirs,
            self.vgrid.speeds,
            a_max,
            m.player_decay,
            max_turn,
            m.inertia_moment,
            np.ascontiguousarray(path),
            float(r),
            tanhalf,
            pd,
            ps,
            paths,
            use_team,
            use_opp,
            cull,
            obs_r,
            pda,
            psa,
            float(c.t_avoid_team),
            float(c.t_avoid_opp),
            bpath,
            ball_r,
            float(c.t_avoid_ball) if avoid_ball else -1.0,
            float(v_cap),
            c.tau,
            out,
        )
        return ActionMap(out, self.vgrid)

    def speed_cap(self) -> float:
        """The fastest speed the stamina allows (spec §1.6.2, two levels [design]):
        below ``stamina_low`` of the maximum ``stamina_low_speed·v_max``; below
        ``stamina_critical`` the speed a dash can hold on the stamina recovered per
        cycle (``stamina_inc_max·dash_power_rate·effort/(1 − decay)``, 0.45 m/cycle), so
        that the stamina never falls to the threshold where the recovery drops for good."""
        c, m = self.cfg, self.model
        f = float(self.world.us_stamina[self.k]) / m.stamina_max
        if f < c.stamina_critical:
            return (
                m.stamina_inc_max
                * m.dash_power_rate
                * self.effort
                / (1.0 - m.player_decay)
            )
        if f < c.stamina_low:
            return c.stamina_low_speed * m.v_max
        return math.inf

    def stamina_mask(self) -> np.ndarray:
        """1 for the speeds the stamina allows (:meth:`speed_cap`), 0 above."""
        mask = np.ones(self.vgrid.shape)
        mask[:, self.vgrid.speeds > self.speed_cap() + 1e-9] = 0.0
        return mask

    # ----------------------------------------------------------------------- impulses
    def kick_factor(self) -> float:
        """The kick's power factor (``Player::kick``): direction and distance of the ball."""
        m = self.model
        rel = self.world.ball - self.p
        dist = math.hypot(*rel)
        dir_diff = abs(
            math.remainder(math.atan2(rel[1], rel[0]) - self.body, 2 * math.pi)
        )
        dist_ball = dist - m.player_size - m.ball_size
        loss = KICK_EFFECT_LOSS
        return 1.0 - loss * dir_diff / math.pi - loss * dist_ball / m.kickable_margin

    def own_goal_mask(self) -> np.ndarray:
        """0 for impulses whose free ball would cross our own goal line between the
        posts (widened by ``own_goal_margin``) within the impulse horizon [design: a
        failed reception there is a goal]."""
        out = self._cache.get("own_goal_mask")
        if out is None:
            out = self._cache["own_goal_mask"] = np.isinf(
                self.impulse()["own_goal"]
            ).astype(np.float64)
        return out

    def m_eff(self) -> float:
        """The largest impulse the kick can give now."""
        m = self.model
        return max(0.0, m.maxpower * m.kick_power_rate * self.kick_factor())

    def feasible(self) -> np.ndarray:
        """Impulse cells the kick can give (``m_k ≤ m_eff``), 0/1 (kept for the cycle:
        callers do not write into it)."""
        out = self._cache.get("feasible")
        if out is None:
            out = self._cache["feasible"] = (
                self.igrid.mags[None, :] <= self.m_eff() + 1e-9
            ) * np.ones(self.igrid.shape)
        return out

    def impulse_mask(self) -> np.ndarray:
        """The impulse composites' mask ``ForbiddenSector · Feasible · own-goal``
        (``ForbiddenSector`` left out with ``use_forbidden_sector=False``), once per
        cycle."""
        out = self._cache.get("impulse_mask")
        if out is None:
            fs = self.forbidden_sector() if self.cfg.use_forbidden_sector else 1.0
            out = self._cache["impulse_mask"] = (
                fs * self.feasible() * self.own_goal_mask()
            )
        return out

    exact_opponents = (
        False  # per-opponent impulse reach times (inspection) or only their min
    )

    def impulse(self) -> dict:
        """The shared impulse table: ``vel`` (D, K, 2) ball velocities v', ``reach``
        (n_players, D, K) first reach steps (ours, then theirs; self with the kick's
        one-cycle delay), ``goal`` (D, K) goal-entry times.

        Of the opponents only the earliest per cell is computed exactly (the others are
        ``inf`` where they come later), which is all the composites need; set
        ``exact_opponents`` for every KicktoOpp_k map."""
        if "impulse" in self._cache:
            return self._cache["impulse"]
        exact = self.exact_opponents
        w, m, c, g = self.world, self.model, self.cfg, self.igrid
        n_us, n_them = w.n_us, w.n_them
        n = n_us + n_them
        own = np.zeros(n, bool)
        own[:n_us] = True
        pos = np.ascontiguousarray(w.all_pos)
        # per player (ours, then theirs): the reach radius — a goalie in its own
        # penalty area (the one-point test, the same floats as the array test) reaches
        # the catch distance —, the bonus cycles and the group
        catch = max(m.catch_reach, m.kickable_area)
        mate_r = m.kickable_area - c.mate_radius_margin
        goalie = w.us_goalie.tolist() + w.them_goalie.tolist()
        radius_l = [mate_r] * n_us + [m.kickable_area] * n_them
        for q in range(n):
            if goalie[q] and in_penalty_area(pos[q], own=q < n_us):
                radius_l[q] = catch
        radius = np.array(radius_l, dtype=np.float64)
        bonus = np.array([0] * n_us + [c.opp_bonus] * n_them, dtype=np.int64)
        delay = np.zeros(n, dtype=np.int64)
        delay[self.k] = 1
        group = np.array([0] * n_us + [0 if exact else 1] * n_them, dtype=np.int64)
        T = c.impulse_horizon
        reach = np.empty((n,) + g.shape)
        goal = np.empty(g.shape)
        own_goal = np.empty(g.shape)
        vel = np.empty(g.shape + (2,))
        held = w.held_us or w.held_them
        bv = np.zeros(2) if held else w.ball_vel
        half = m.goal_half_width - m.ball_size - c.post_margin
        kernels.impulse_table(
            float(w.ball[0]),
            float(w.ball[1]),
            float(bv[0]),
            float(bv[1]),
            self.body,
            g.dirs,
            g.mags,
            m.ball_decay,
            m.ball_speed_max,
            T,
            pos,
            np.ascontiguousarray(w.all_vel),
            np.ascontiguousarray(w.all_body),
            radius,
            bonus,
            delay,
            own,
            group,
            m.player_decay,
            math.radians(m.maxmoment),
            m.inertia_moment,
            m.dash_table,
            m.v_max,
            HALF_LENGTH,
            half,
            m.goal_half_width + c.own_goal_margin,
            reach,
            goal,
            own_goal,
            vel,
        )
        fac = _impulse_fac(m.ball_decay, T)
        self._cache["impulse"] = out = {
            "vel": vel,
            "reach": reach,
            "goal": goal,
            "own_goal": own_goal,
            "fac": fac,
            "own": own,
        }
        return out

    def ball_at(self, t: np.ndarray) -> np.ndarray:
        """Position of every kicked ball (D, K) at times ``t`` (D, K) (inf → the end)."""
        imp = self.impulse()
        fac = imp["fac"]
        ti = np.where(np.isfinite(t), np.minimum(t, len(fac) - 1), len(fac) - 1)
        f = fac[ti.astype(np.int64)]
        return self.world.ball + imp["vel"] * f[..., None]

    def forbidden_sector(self) -> np.ndarray:
        """ForbiddenSector mask [paper]: 0 for impulses whose ball passes within
        player_size + ball_size + margin of the kicker in the next ``fs_horizon`` cycles."""
        if "fs" not in self._cache:
            m, c = self.model, self.cfg
            out = np.empty(self.igrid.shape)
            held = self.world.held_us or self.world.held_them
            imp_vel = (
                self.impulse()["vel"]
                if "impulse" in self._cache
                else self._kick_vel(held)
            )
            kernels.forbidden_sector(
                float(self.p[0]),
                float(self.p[1]),
                float(self.u[0]),
                float(self.u[1]),
                float(self.world.ball[0]),
                float(self.world.ball[1]),
                imp_vel,
                m.ball_decay,
                m.player_decay,
                c.fs_horizon,
                m.player_size + m.ball_size + c.fs_margin,
                out,
            )
            self._cache["fs"] = out
        return self._cache["fs"]

    def _kick_vel(self, held: bool) -> np.ndarray:
        g, m = self.igrid, self.model
        bv = np.zeros(2) if held else self.world.ball_vel
        e = np.stack([np.cos(self.body + g.dirs), np.sin(self.body + g.dirs)], axis=-1)
        v = bv + g.mags[None, :, None] * e[:, None, :]
        sp = np.hypot(v[..., 0], v[..., 1])
        scale = np.where(
            sp > m.ball_speed_max, m.ball_speed_max / np.maximum(sp, 1e-12), 1.0
        )
        return np.ascontiguousarray(v * scale[..., None])

    # ----------------------------------------------------------------------- impulse maps
    def _imap(self, t: np.ndarray, name: str) -> ActionMap:
        return ActionMap(weights_from_times(t, self.cfg.tau), self.igrid, name)

    def kickto_goal(self) -> ActionMap:
        return self._imap(self.impulse()["goal"], "KicktoGoal")

    def _reception_ok(self, t: np.ndarray, at: np.ndarray | None = None) -> np.ndarray:
        """Kicked balls received inside the pitch at times ``t`` (``at``: their
        positions then, :meth:`ball_at` of ``t``, if already known)."""
        if at is None:
            at = self.ball_at(t)
        return (np.abs(at[..., 0]) <= HALF_LENGTH) & (np.abs(at[..., 1]) <= HALF_WIDTH)

    def kickto_team(self, j: int) -> ActionMap:
        """Teammate j gets the ball, inside the pitch, not offside at kick time."""
        imp = self.impulse()
        t = imp["reach"][j].copy()
        t[~self._reception_ok(t)] = np.inf
        if self.offside(j):
            t[:] = np.inf
        return self._imap(t, f"KicktoTeam_{j + 1}")

    def offside(self, j: int) -> bool:
        """Whether teammate j would be offside if the ball were played now."""
        w = self.world
        if not w.use_offside:
            return False
        x = float(w.us_pos[j, 0])
        return x > 0.0 and x > float(w.ball[0]) and x > w.offside_line()

    def kickto_opp(self, q: int) -> ActionMap:
        return self._imap(
            self.impulse()["reach"][self.world.n_us + q], f"KicktoOpp_{q + 1}"
        )

    def kick_near(self) -> ActionMap:
        """KickNear: the kicker gets the ball back (t_self ≤ near_max_time) at least
        ``near_min_progress`` m nearer the opponent goal, inside the pitch."""
        c = self.cfg
        t = self.impulse()["reach"][self.k].copy()
        goal = np.array([HALF_LENGTH, 0.0])
        at = self.ball_at(t)
        progress = np.hypot(*(self.world.ball - goal)) - np.hypot(
            at[..., 0] - goal[0], at[..., 1] - goal[1]
        )
        ok = (
            (progress >= c.near_min_progress)
            & (t <= c.near_max_time)
            & self._reception_ok(t, at)
        )
        return self._imap(np.where(ok, t, np.inf), "KickNear")

    def kick_far(self) -> ActionMap:
        """KickFar: the time at which the ball has made ``far_progress`` m towards the goal."""
        c = self.cfg
        imp = self.impulse()
        goal = np.array([HALF_LENGTH, 0.0])
        d0 = float(np.hypot(*(self.world.ball - goal)))
        bx, by = self.world.ball.tolist()
        t = np.empty(self.igrid.shape)
        kernels.far_times(
            bx,
            by,
            imp["vel"],
            imp["fac"],
            HALF_LENGTH,
            0.0,
            d0,
            float(c.far_progress),
            t,
        )
        return self._imap(t, "KickFar")

    def dont_kickto_goal(self) -> ActionMap:
        return dont_map(self.kickto_goal())

    def dont_kickto_team(self, j: int) -> ActionMap:
        return dont_map(self.kickto_team(j))

    def dont_kickto_opp(self, q: int) -> ActionMap:
        return dont_map(self.kickto_opp(q))

    def dont_kick_near(self) -> ActionMap:
        return dont_map(self.kick_near())

    def dont_kick_far(self) -> ActionMap:
        return dont_map(self.kick_far())

    def kickto_team_all(self) -> ActionMap:
        """MAV of KicktoTeam_j over all teammates (the earliest receiver per cell)."""
        t = np.full(self.igrid.shape, np.inf)
        for j in range(self.world.n_us):
            if j != self.k:
                t = np.minimum(t, self.kickto_team(j).times())
        return self._imap(t, "KicktoTeam_all")

    def dont_kickto_team_all(self) -> ActionMap:
        """MAV of DontKicktoTeam_j (reach times of the teammates, no reception checks);
        once per cycle (the composites share it and do not write into it)."""
        out = self._cache.get("dont_team_all")
        if out is None:
            reach = self.impulse()["reach"]
            idx = [j for j in range(self.world.n_us) if j != self.k]
            t = reach[idx].min(axis=0) if idx else np.full(self.igrid.shape, np.inf)
            out = self._cache["dont_team_all"] = ActionMap(
                -weights_from_times(t, self.cfg.tau), self.igrid, "DontKicktoTeam_all"
            )
        return out

    def dont_kickto_opp_all(self) -> ActionMap:
        """MAV of DontKicktoOpp_k; once per cycle, as :meth:`dont_kickto_team_all`."""
        out = self._cache.get("dont_opp_all")
        if out is None:
            reach = self.impulse()["reach"][self.world.n_us :]
            t = reach.min(axis=0) if len(reach) else np.full(self.igrid.shape, np.inf)
            out = self._cache["dont_opp_all"] = ActionMap(
                -weights_from_times(t, self.cfg.tau), self.igrid, "DontKicktoOpp_all"
            )
        return out


__all__ = ["MAX_TURN_CYCLES", "MapConfig", "MapContext"]
