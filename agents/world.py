"""A team's world model for one cycle, built from its agents' "full" observations alone.

Everything is in the team's own frame (it attacks +x; own goal at x = −52.5), as the
env's observations are. :func:`build_world` stacks the team's observations, decodes them
in one batch and arranges players by uniform number; :class:`World` then holds the
shared predictions every agent's maps use (ball path, interception steps of all
players), computed once per cycle (spec §10.3).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from agents import kernels
from agents.motion import Model, ball_path, coast_steps, in_penalty_area
from soccer_env.observations import REL_MODES, FullView, RelativeMode
from soccer_env.params import HALF_LENGTH, PENALTY_AREA_LENGTH, PENALTY_AREA_WIDTH

BALL_HORIZON = 100
# the play modes of the observation's one-hot block, by index (as build_worlds reads it)
_MODE_NAMES = list(REL_MODES)
_MODE_MEMBERS = [RelativeMode.parse(name) for name in _MODE_NAMES]
# the own penalty area as in_penalty_area tests one point: x_hi, x_lo, |y| max
_AREA = np.array(
    [
        -HALF_LENGTH + PENALTY_AREA_LENGTH + 0.0,
        -HALF_LENGTH - 0.0,
        PENALTY_AREA_WIDTH / 2.0 + 0.0,
    ]
)
OPP_BONUS = 0  # extra cycles granted to opponents in reach tests (full observations)


@dataclass
class World:
    """One team's view of the pitch in one cycle (team frame, server units).

    Players of our team are in uniform order (index k is uniform k + 1); ``agents[k]``
    is the env agent name, ``None`` if that player gave no observation this cycle.
    """

    model: Model
    mode: RelativeMode  # text (a decoded view's, a test's) is parsed on construction
    ball: np.ndarray
    ball_vel: np.ndarray
    us_pos: np.ndarray
    us_vel: np.ndarray
    us_body: np.ndarray
    us_stamina: np.ndarray
    us_goalie: np.ndarray
    us_kickable: np.ndarray
    them_pos: np.ndarray
    them_vel: np.ndarray
    them_body: np.ndarray
    them_goalie: np.ndarray
    held_us: bool
    held_them: bool
    agents: Sequence[str | None]
    score: tuple[int, int] = (0, 0)
    use_offside: bool = True
    ball_pos_count: int = 0  # cycles since the ball was seen ("full": always 0)
    self_pos_count: int = 0
    _cache: dict = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        if type(self.mode) is not RelativeMode:  # text: a member's name or an error
            self.mode = RelativeMode.parse(self.mode)

    # ----------------------------------------------------------------------- basics
    @property
    def n_us(self) -> int:
        return len(self.us_pos)

    @property
    def n_them(self) -> int:
        return len(self.them_pos)

    @property
    def all_pos(self) -> np.ndarray:
        """(n_us + n_them, 2): our players, then theirs (built once per world, as
        all_vel and all_body; the callers only read them)."""
        out = self._cache.get("all_pos")
        if out is None:
            out = self._cache["all_pos"] = np.concatenate([self.us_pos, self.them_pos])
        return out

    @property
    def all_vel(self) -> np.ndarray:
        out = self._cache.get("all_vel")
        if out is None:
            out = self._cache["all_vel"] = np.concatenate([self.us_vel, self.them_vel])
        return out

    @property
    def all_body(self) -> np.ndarray:
        out = self._cache.get("all_body")
        if out is None:
            out = self._cache["all_body"] = np.concatenate(
                [self.us_body, self.them_body]
            )
        return out

    def ball_dists(self) -> tuple[np.ndarray, np.ndarray]:
        """Distances of our players and of theirs to the ball, ``(n_us,)``, ``(n_them,)``."""
        c = self._cache
        d_us = c.get("d_us")
        if d_us is None:
            d_us = c["d_us"] = np.hypot(*(self.us_pos - self.ball).T)
            c["d_them"] = np.hypot(*(self.them_pos - self.ball).T)
        return d_us, c["d_them"]

    def offside_line(self) -> float:
        """x of the second-last opponent (never behind the half-way line)."""
        if not self.use_offside or self.n_them < 2:
            return HALF_LENGTH
        xs = np.sort(self.them_pos[:, 0])
        return float(max(xs[-2], 0.0))

    # ----------------------------------------------------------------------- predictions
    def ball_path(self, horizon: int = BALL_HORIZON) -> np.ndarray:
        """Free-ball prediction (T+1, 2), held balls stay put."""
        key = ("ball", horizon)
        path = self._cache.get(key)
        if path is None:
            longer = (
                self._cache.get(("ball", BALL_HORIZON))
                if horizon < BALL_HORIZON
                else None
            )
            if longer is not None:  # the same elementwise formula: its first rows
                path = self._cache[key] = longer[: horizon + 1]
            else:
                vel = np.zeros(2) if (self.held_us or self.held_them) else self.ball_vel
                path = self._cache[key] = ball_path(
                    self.ball, vel, horizon, self.model.ball_decay
                )
        return path

    def intercepts(self) -> np.ndarray:
        """Steps at which every player reaches the free ball, ``(n_us + n_them,)``
        (ours: turn cycles counted; theirs: conservative, no turn cycles)."""
        out = self._cache.get("icpt")
        if out is None:
            m = self.model
            n_us, n_them = self.n_us, self.n_them
            n = n_us + n_them
            pos = self.all_pos
            own = np.zeros(n, bool)
            own[:n_us] = True
            radius = np.empty(n)
            radius[:n_us] = m.kickable_area - 0.1
            radius[n_us:] = m.kickable_area
            catch = max(m.catch_reach, m.kickable_area) - 0.1
            for q in range(n):  # goalies in their own penalty area reach farther
                goalie = self.us_goalie[q] if q < n_us else self.them_goalie[q - n_us]
                if goalie and in_penalty_area(pos[q], own=q < n_us):
                    radius[q] = catch
            bonus = np.zeros(n, dtype=np.int64)
            bonus[n_us:] = OPP_BONUS
            delay = np.zeros(n, dtype=np.int64)
            out = np.empty(n)
            kernels.intercept_steps(
                self.ball_path(),
                pos,
                np.ascontiguousarray(self.all_vel),
                np.ascontiguousarray(self.all_body),
                radius,
                bonus,
                delay,
                own,
                m.player_decay,
                math.radians(m.maxmoment),
                m.inertia_moment,
                m.dash_table,
                m.v_max,
                out,
            )
            self._cache["icpt"] = out
        return out

    def self_min(self, k: int) -> float:
        return float(self.intercepts()[k])

    def mate_min(self, k: int) -> float:
        """Fastest teammate other than ``k`` (goalie included)."""
        t = self.intercepts()[: self.n_us]
        others = np.delete(t, k)
        return float(others.min()) if others.size else math.inf

    def opp_min(self) -> float:
        t = self.intercepts()[self.n_us :]
        return float(t.min()) if t.size else math.inf

    def focus_point(self) -> np.ndarray:
        """The ball where the first player gets it (helios-base's formation focus)."""
        t = self.intercepts()
        tmin = min(t.tolist()) if t.size else math.inf
        path = self.ball_path()
        idx = int(min(tmin, len(path) - 1)) if math.isfinite(tmin) else len(path) - 1
        return path[idx]


def build_world(
    view: FullView,
    rows: list[int],
    agents: Sequence[str | None],
    model: Model,
    use_offside: bool,
    start: int = 0,
) -> World:
    """Arrange a batch of decoded observations of our team's agents into a :class:`World`.

    Args:
        view: a FullView decoded from the stacked observations of our agents (leading
            axis: the agents of ``rows``, from row ``start`` on; a view of several
            teams' observations decoded together holds each team's rows in a block).
        rows: the uniform index (0-based) of each row of ``view``.
        agents: agent names by uniform index.
        model: the server model.
        use_offside: whether the referee calls offside.
        start: the first row of this team in ``view``.
    """
    n_us = len(agents)
    k0 = rows[0]
    b = start
    sl = slice(b, b + len(rows))
    # our team from the first agent's view (mates in uniform order, self left out) ...
    order = [k for k in range(n_us) if k != k0]
    mates_present = np.asarray(view.mates_present[b])
    us_pos = np.zeros((n_us, 2))
    us_vel = np.zeros((n_us, 2))
    us_body = np.zeros(n_us)
    us_stamina = np.full(n_us, model.stamina_max)
    us_goalie = np.zeros(n_us, dtype=bool)
    slots = [s for s in range(min(len(order), len(mates_present))) if mates_present[s]]
    if slots:
        ks = [order[s] for s in slots]
        us_pos[ks] = view.mates_pos[b][slots]
        us_vel[ks] = view.mates_vel[b][slots]
        us_body[ks] = view.mates_body[b][slots]
        us_stamina[ks] = view.mates_stamina[b][slots]
        us_goalie[ks] = view.mates_goalie[b][slots]
    # ... and every agent's own view of itself (its kickable flag too)
    us_pos[rows] = view.pos[sl]
    us_vel[rows] = view.vel[sl]
    us_body[rows] = view.body[sl]
    us_stamina[rows] = view.stamina[sl]
    us_goalie[rows] = view.goalie[sl]
    us_kickable = np.zeros(n_us, dtype=bool)
    us_kickable[rows] = view.kickable[sl]
    present = np.asarray(view.opps_present[b])
    return World(
        model=model,
        mode=RelativeMode.parse(str(view.play_mode[b])),
        ball=np.array(view.ball_pos[b], dtype=np.float64),
        ball_vel=np.array(view.ball_vel[b], dtype=np.float64),
        us_pos=us_pos,
        us_vel=us_vel,
        us_body=us_body,
        us_stamina=us_stamina,
        us_goalie=us_goalie,
        us_kickable=us_kickable,
        them_pos=np.ascontiguousarray(view.opps_pos[b][present], dtype=np.float64),
        them_vel=np.ascontiguousarray(view.opps_vel[b][present], dtype=np.float64),
        them_body=np.ascontiguousarray(view.opps_body[b][present], dtype=np.float64),
        them_goalie=np.asarray(view.opps_goalie[b][present]).astype(bool),
        held_us=bool(view.ball_held_us[b]),
        held_them=bool(view.ball_held_them[b]),
        agents=agents,
        score=(int(view.score_us[b]), int(view.score_them[b])),
        use_offside=use_offside,
    )


def layout_key(obs_kind: Any) -> tuple | None:
    """What :func:`build_worlds` needs of a "full" observation layout (``None``: an
    unknown layout, decoded by :func:`build_world`)."""
    scales = getattr(obs_kind, "_scales", None)
    if getattr(obs_kind, "name", None) != "full" or scales is None:
        return None
    return (
        type(obs_kind),
        obs_kind.dim,
        obs_kind.slots,
        obs_kind.mode_offset,
        tuple(scales),
    )


def world_constants(obs_kind: Any, model: Model) -> tuple[np.ndarray, np.ndarray]:
    """The layout (int64) and constants (float64) of :func:`agents.kernels.team_worlds`
    for a "full" observation kind and a model."""
    sx, sy, pv, bv, _rel, smax = obs_kind._scales
    layout = np.array(
        [obs_kind.slots, obs_kind.mode_offset, len(REL_MODES), obs_kind.full_dim - 4],
        dtype=np.int64,
    )
    consts = np.array(
        [
            sx,
            sy,
            pv,
            bv,
            smax,
            model.stamina_max,
            *_AREA,
            max(model.catch_reach, model.kickable_area) - 0.1,
            model.kickable_area - 0.1,
            model.kickable_area,
            model.player_decay,
            math.radians(model.maxmoment),
            model.inertia_moment,
            model.v_max,
        ],
        dtype=np.float64,
    )
    return layout, consts


def build_worlds(
    obs: np.ndarray,
    teams: Sequence[tuple[list[int], Sequence[str | None]]],
    obs_kind: Any,
    model: Model,
    use_offside: bool,
    constants: tuple[np.ndarray, np.ndarray] | None = None,
) -> list[World]:
    """The worlds of several teams from their stacked "full" observations, in one
    compiled pass (:func:`agents.kernels.team_worlds`): the same values as
    ``build_world(obs_kind.decode(obs), ...)`` for each team, with the ball path and
    every player's interception step already computed.

    Args:
        obs: (R, dim) observations; team t's rows follow those of team t − 1.
        teams: per team the uniform index (0-based) of each of its rows and its agent
            names by uniform index.
        obs_kind: the env's ``"full"`` observation kind (:func:`layout_key` not ``None``).
        model, use_offside: as :func:`build_world`.
        constants: :func:`world_constants` of ``obs_kind`` and ``model`` (computed if
            not given).
    """
    layout, consts = constants or world_constants(obs_kind, model)
    info: list[int] = []
    uidx: list[int] = []
    for rows, agents in teams:
        info += (len(uidx), len(rows), len(agents))
        uidx += rows
    (
        us_pos,
        us_vel,
        us_body,
        us_stamina,
        us_goalie,
        us_kick,
        them_pos,
        them_vel,
        them_body,
        them_goalie,
        n_them,
        ball,
        ball_vel,
        held,
        mode,
        score,
        path,
        icpt,
        d_us,
        d_them,
    ) = kernels.team_worlds(
        np.asarray(obs, dtype=np.float64),
        np.array(info, dtype=np.int64).reshape(-1, 3),
        np.array(uidx, dtype=np.int64),
        layout,
        consts,
        model.dash_table,
        coast_steps(BALL_HORIZON, model.ball_decay)[1],
    )
    out = []
    n_them_l, mode_l, held_l, score_l = (
        n_them.tolist(),
        mode.tolist(),
        held.tolist(),
        score.tolist(),
    )
    for t, (_, agents) in enumerate(teams):
        n, q = len(agents), n_them_l[t]
        cache = {
            ("ball", BALL_HORIZON): path[t],
            "icpt": icpt[t, : n + q],
            "d_us": d_us[t, :n],
            "d_them": d_them[t, :q],
        }
        out.append(
            World(
                model=model,
                mode=_MODE_MEMBERS[mode_l[t]],
                ball=ball[t],
                ball_vel=ball_vel[t],
                us_pos=us_pos[t, :n],
                us_vel=us_vel[t, :n],
                us_body=us_body[t, :n],
                us_stamina=us_stamina[t, :n],
                us_goalie=us_goalie[t, :n],
                us_kickable=us_kick[t, :n],
                them_pos=them_pos[t, :q],
                them_vel=them_vel[t, :q],
                them_body=them_body[t, :q],
                them_goalie=them_goalie[t, :q],
                held_us=held_l[t][0],
                held_them=held_l[t][1],
                agents=agents,
                score=(int(score_l[t][0]), int(score_l[t][1])),
                use_offside=use_offside,
                _cache=cache,
            )
        )
    return out


def make_world(
    model: Model,
    ball: tuple[float, float],
    us: Sequence[tuple[float, ...]],
    them: Sequence[tuple[float, ...]] = (),
    ball_vel: tuple[float, float] = (0.0, 0.0),
    mode: RelativeMode | str = RelativeMode.PLAY_ON,
    us_goalie: int | None = None,
    them_goalie: int | None = None,
    stamina: float | None = None,
    use_offside: bool = True,
) -> World:
    """A constructed situation (tests, figures): players as ``(x, y, body_deg[, vx, vy])``
    in the team frame; kickable flags follow from the distances."""

    def players(
        rows: list[tuple[float, ...]],
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        arr = np.zeros((len(rows), 5))
        for r, row in enumerate(rows):
            arr[r, : len(row)] = row
        return arr[:, :2].copy(), arr[:, 3:5].copy(), np.radians(arr[:, 2])

    up, uv, ub = players(list(us))
    tp, tv, tb = players(list(them))
    b = np.asarray(ball, dtype=np.float64)
    ug = np.zeros(len(up), bool)
    if us_goalie is not None:
        ug[us_goalie] = True
    tg = np.zeros(len(tp), bool)
    if them_goalie is not None:
        tg[them_goalie] = True
    kick = (
        np.hypot(*(up - b).T) <= model.kickable_area if len(up) else np.zeros(0, bool)
    )
    st = np.full(len(up), model.stamina_max if stamina is None else stamina)
    return World(
        model=model,
        mode=RelativeMode.parse(mode),
        ball=b,
        ball_vel=np.asarray(ball_vel, float),
        us_pos=up,
        us_vel=uv,
        us_body=ub,
        us_stamina=st,
        us_goalie=ug,
        us_kickable=kick,
        them_pos=tp,
        them_vel=tv,
        them_body=tb,
        them_goalie=tg,
        held_us=False,
        held_them=False,
        agents=[f"left_{k + 1}" for k in range(len(up))],
        use_offside=use_offside,
    )


__all__ = [
    "BALL_HORIZON",
    "World",
    "build_world",
    "build_worlds",
    "layout_key",
    "make_world",
    "world_constants",
]
