"""Observation kind ``"see"``: what each player knows from its own see and sense_body.

Every agent gets the soccer server's senses (:mod:`soccer_env.sensors`): a see message
every 1–3 cycles by its view width (narrow / normal / wide), a sense_body every cycle,
the referee's play mode by ear. The observation is the agent's own *memory* of these, in
its team's frame (the team attacks +x; the right team turns (x, y) → (−x, −y) and angles
by π, as in ``"full"``), never the true state of what it does not see:

* **self** — position and head direction localised from the flags of the last see (a
  least-squares rotation + translation of the seen flags onto their known spots; at least
  two flags), carried between sees by the sensed velocity and the player's own turns;
  neck angle, velocity, stamina and effort from sense_body; the view width; how old the
  last see is.
* **ball** and **players** — one slot each (teammates by uniform number, opponents by
  uniform number), holding the last sighting turned into the team frame with the
  player's own position estimate: known / seen this cycle / age, position, velocity
  (from dist_chg and dir_chg where the see gives them) and body direction (players, when
  the unum was seen). Between sightings a slot moves by the server's dynamics (``pos +=
  vel``, ``vel *= decay``) and is forgotten after :data:`MAX_AGE` cycles. A sighting
  without unum (20–40 m, or a close ``(P)``) updates the slot of its team whose
  prediction is nearest.
* **play mode** (one-hot over ``REL_MODES``, heard from the referee) and the **match**
  block, as in ``"full"``.

Layout (``S`` = ``obs_team_slots``, ``M`` = len(REL_MODES))::

    0 .. 17          self      x, y, cos head, sin head, cos body, sin body, neck/90°,
                               vx, vy, stamina, effort, narrow, normal, wide,
                               see age/3, goalie, localised, kickable (from the ball seen)
    18 .. 26         ball      known, seen now, age/MAX_AGE, x, y, vx, vy, rel x, rel y
    27 .. +9(S−1)    teammates known, seen now, age/MAX_AGE, x, y, vx, vy, cos body, sin body
    .. +9S           opponents the same nine features
    .. +M            play mode
    last 4           match     our goals/10, their goals/10, episode time, match time

Positions are scaled by 52.5 and 34, velocities by ``player_speed_max`` (``ball_speed_max``
for the ball), relative positions by 10 m; empty or forgotten slots are zero.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from typing import Any, ClassVar

import gymnasium
import numpy as np

from soccer_env.config import Roster
from soccer_env.observations import (
    HALF_LENGTH,
    HALF_WIDTH,
    LIM_MATCH,
    LIM_POS,
    LIM_REL,
    LIM_SCORE,
    LIM_VEL,
    MODE_CODE,
    MODE_REL,
    REL_MODES,
    REL_SCALE,
    MatchView,
    register,
)
from soccer_env.params import ServerParams
from soccer_env.sensors import DEG2RAD, LANDMARK_POS, Senses, normalize_angle, quantize

MAX_AGE = 30  # cycles after which an unseen object is forgotten
SELF_FEATURES = (
    "x", "y", "head_cos", "head_sin", "body_cos", "body_sin", "neck", "vx", "vy", "stamina",
    "effort", "narrow", "normal", "wide", "see_age", "goalie", "localised", "kickable",
)  # fmt: skip
BALL_FEATURES = ("known", "seen", "age", "x", "y", "vx", "vy", "rel_x", "rel_y")
SLOT_FEATURES = ("known", "seen", "age", "x", "y", "vx", "vy", "body_cos", "body_sin")
MATCH_FEATURES = ("score_us", "score_them", "episode_time", "match_time")
_NS, _NB, _NP = len(SELF_FEATURES), len(BALL_FEATURES), len(SLOT_FEATURES)


@dataclass(frozen=True)
class SeeView:
    """A decoded ``"see"`` observation in metres, metres/cycle and radians (team frame)."""

    pos: np.ndarray
    head: np.ndarray
    body: np.ndarray
    neck: np.ndarray
    vel: np.ndarray
    stamina: np.ndarray
    effort: np.ndarray
    view: np.ndarray  # "narrow" / "normal" / "wide"
    see_age: np.ndarray
    localised: np.ndarray
    kickable: np.ndarray
    ball_known: np.ndarray
    ball_seen: np.ndarray
    ball_age: np.ndarray
    ball_pos: np.ndarray
    ball_vel: np.ndarray
    ball_rel: np.ndarray
    mates_known: np.ndarray
    mates_seen: np.ndarray
    mates_age: np.ndarray
    mates_pos: np.ndarray
    mates_vel: np.ndarray
    mates_body: np.ndarray
    opps_known: np.ndarray
    opps_seen: np.ndarray
    opps_age: np.ndarray
    opps_pos: np.ndarray
    opps_vel: np.ndarray
    opps_body: np.ndarray
    play_mode: np.ndarray
    score_us: np.ndarray
    score_them: np.ndarray
    episode_time: np.ndarray
    match_time: np.ndarray


@register("see")
class SeeObservation:
    """Kind ``"see"``: each player's memory of its own senses (layout in the module docs)."""

    name: ClassVar[str]

    def __init__(self, roster: Roster, params: ServerParams) -> None:
        self.roster, self.params = roster, params
        self.slots = s = roster.team_slots
        n = roster.n
        self.n = n
        self.ball_off = _NS
        self.mate_off = _NS + _NB
        self.opp_off = self.mate_off + _NP * (s - 1)
        self.mode_offset = self.opp_off + _NP * s
        self.dim = self.mode_offset + len(REL_MODES) + len(MATCH_FEATURES)
        lo = np.zeros(self.dim)
        hi = np.ones(self.dim)
        for off, names in ((0, SELF_FEATURES), (self.ball_off, BALL_FEATURES)):
            for k, f in enumerate(names):
                lo[off + k], hi[off + k] = _bounds(f)
        for slot in range(2 * s - 1):
            for k, f in enumerate(SLOT_FEATURES):
                (
                    lo[self.mate_off + _NP * slot + k],
                    hi[self.mate_off + _NP * slot + k],
                ) = _bounds(f)
        hi[self.dim - 4 :] = (LIM_SCORE, LIM_SCORE, 1.0, LIM_MATCH)
        self.space = gymnasium.spaces.Box(
            lo.astype(np.float32), hi.astype(np.float32), dtype=np.float32
        )
        side = np.asarray(roster.side)
        self.side = side
        # slot of player j in agent i's vector: teammates by uniform order without self
        self.slot_of = np.full((n, n), -1, dtype=np.int64)
        left, right = list(range(roster.n_left)), list(range(roster.n_left, n))
        for i in range(n):
            own, other = (left, right) if side[i] > 0 else (right, left)
            mates = [j for j in own if j != i]
            for k, j in enumerate(mates):
                self.slot_of[i, j] = self.mate_off + _NP * k
            for k, j in enumerate(other):
                self.slot_of[i, j] = self.opp_off + _NP * k
        self._mode_l, self._mode_r = MODE_REL[0].tolist(), MODE_REL[1].tolist()
        self._regulation = params.half_time_cycles * max(params.nr_normal_halfs, 1)
        self.senses: Senses | None = None

    # ------------------------------------------------------------------------------------
    def reset(self, sim: Any, rng: np.random.Generator) -> None:
        """A new episode: fresh senses (normal view) and empty memories."""
        n = self.n
        self.senses = Senses(sim)
        self._cycle = sim.cycle
        self._last_body = sim.body_c.copy()
        self._last_neck = sim.neck_c.copy()
        self.self_pos = np.zeros((n, 2))
        self.self_head = sim.body_c + sim.neck_c  # where a client starts: its own init
        self.localised = np.zeros(n, dtype=bool)
        self.see_age = np.full(n, MAX_AGE, dtype=np.int64)
        self.ball_pos = np.zeros((n, 2))
        self.ball_vel = np.zeros((n, 2))
        self.ball_age = np.full(n, MAX_AGE + 1, dtype=np.int64)
        self.ball_dist = np.full(n, np.inf)  # distance of the ball in the last see
        self._own_vel = np.zeros((n, 2))
        self.pl_pos = np.zeros((n, n, 2))
        self.pl_vel = np.zeros((n, n, 2))
        self.pl_body = np.zeros((n, n))
        self.pl_age = np.full((n, n), MAX_AGE + 1, dtype=np.int64)

    def get_state(self) -> dict[str, Any]:
        """The kind's memory and sensor state (for ``env.get_state``)."""
        se = self.senses
        state = {
            k: copy.deepcopy(v)
            for k, v in self.__dict__.items()
            if k not in ("roster", "params", "senses", "space")
        }
        state["senses"] = {
            k: copy.deepcopy(v) for k, v in se.__dict__.items() if k != "sim"
        }
        return state

    def set_state(self, state: dict[str, Any]) -> None:
        """Restore :meth:`get_state` (the simulator is re-attached at the next observe)."""
        sim = self.senses.sim if self.senses is not None else None
        for k, v in state.items():
            if k != "senses":
                setattr(self, k, copy.deepcopy(v))
        se = Senses.__new__(Senses)
        se.__dict__.update(copy.deepcopy(state["senses"]))
        se.sim = sim
        self.senses = se

    def senses_of(self, sim: Any) -> Senses:
        """The senses, attached to ``sim`` (the env's simulator is a new object after
        ``set_state``)."""
        if self.senses is None:
            raise RuntimeError("senses_of() before reset()")
        self.senses.sim = sim
        return self.senses

    # ------------------------------------------------------------------------------------
    def observe(self, sim: Any, match: MatchView) -> np.ndarray:
        """Advance the senses to the simulator's cycle, take in the sees that are due and
        return every agent's observation, (n_agents, dim) float32."""
        se = self.senses
        if se is None:
            raise RuntimeError("observe() before reset()")
        se.sim = sim
        new = sim.cycle - self._cycle
        if new > 0:
            for _ in range(new):
                se.after_step()
            self._dead_reckon(sim, new)
            due = np.flatnonzero(se.due)
        else:  # the first observation of an episode: every player looks once
            due = np.arange(self.n)
        self._cycle = sim.cycle
        if due.size:
            self._take_in(se.visual(due), due)
        return self._vector(sim, match, self.params)

    def _dead_reckon(self, sim: Any, cycles: int) -> None:
        p = self.params
        # own body: the sensed velocity (post-decay) was displaced as vel / decay
        v = _sensed_velocity(sim, self.self_head)
        self.self_pos += v / p.player_decay
        self.self_head = (
            self.self_head
            + normalize_angle(sim.body_c - self._last_body)
            + (sim.neck_c - self._last_neck)
        )
        self._last_body = sim.body_c.copy()
        self._last_neck = sim.neck_c.copy()
        self._own_vel = v
        for _ in range(cycles):
            self.ball_pos += self.ball_vel
            self.ball_vel *= p.ball_decay
            self.pl_pos += self.pl_vel
            self.pl_vel *= p.player_decay
        self.ball_age += cycles
        self.pl_age += cycles
        self.see_age += cycles

    def _take_in(self, f: Any, due: np.ndarray) -> None:
        """Update the memories of the ``due`` agents with their new see."""
        sim = self.senses.sim
        for r, i in enumerate(due):
            i = int(i)
            self.see_age[i] = 0
            seen = np.flatnonzero(f.flag_seen[r])
            if seen.size >= 2:
                rel = f.flag_dist[r, seen] * np.exp(1j * f.flag_dir[r, seen] * DEG2RAD)
                glob = LANDMARK_POS[seen, 0] + 1j * LANDMARK_POS[seen, 1]
                rc, gc = rel - rel.mean(), glob - glob.mean()
                rot = np.vdot(rc, gc)
                if abs(rot) > 0:
                    rot /= abs(rot)
                    pos = glob.mean() - rot * rel.mean()
                    self.self_pos[i] = (pos.real, pos.imag)
                    self.self_head[i] = math.atan2(rot.imag, rot.real)
                    self.localised[i] = True
            me = self.self_pos[i]
            head = self.self_head[i]
            my_vel = self._own_vel[i]
            # ball
            if f.ball_seen[r] or f.ball_close[r]:
                d, a = f.ball_dist[r], head + f.ball_dir[r] * DEG2RAD
                self.ball_pos[i] = me + d * np.array([math.cos(a), math.sin(a)])
                if f.ball_vel[r]:
                    self.ball_vel[i] = my_vel + _rel_velocity(
                        d, a, f.ball_dist_chg[r], f.ball_dir_chg[r]
                    )
                self.ball_age[i] = 0
                self.ball_dist[i] = d
            else:
                self.ball_dist[i] = np.inf
            # players: named ones first, then the anonymous ones by nearest prediction
            updated = np.zeros(self.n, dtype=bool)
            anon: list[tuple[int, float, float]] = []
            for j in np.flatnonzero(f.pl_seen[r] | f.pl_close[r]):
                d, a = f.pl_dist[r, j], head + f.pl_dir[r, j] * DEG2RAD
                if f.pl_seen[r, j] and f.pl_unum[r, j]:
                    self.pl_pos[i, j] = me + d * np.array([math.cos(a), math.sin(a)])
                    self.pl_vel[i, j] = my_vel + _rel_velocity(
                        d, a, f.pl_dist_chg[r, j], f.pl_dir_chg[r, j]
                    )
                    self.pl_body[i, j] = head + f.pl_body[r, j] * DEG2RAD
                    self.pl_age[i, j] = 0
                    updated[j] = True
                else:
                    team = (
                        int(sim.side[j]) if f.pl_seen[r, j] else 0
                    )  # (P) carries no team
                    anon.append((team, d, a))
            for team, d, a in anon:
                pos = me + d * np.array([math.cos(a), math.sin(a)])
                cand = [
                    j
                    for j in range(self.n)
                    if j != i and not updated[j] and (team == 0 or sim.side[j] == team)
                ]
                if not cand:
                    continue
                pred = self.pl_pos[i, cand]
                known = self.pl_age[i, cand] <= MAX_AGE
                dist = np.where(
                    known, ((pred - pos) ** 2).sum(-1), 1e9 + np.arange(len(cand))
                )
                j = cand[int(np.argmin(dist))]
                if not known.any() and team == 0:
                    continue  # a close player of unknown team with no prediction to match
                self.pl_pos[i, j] = pos
                self.pl_age[i, j] = 0
                updated[j] = True

    def _vector(self, sim: Any, match: MatchView, p: ServerParams) -> np.ndarray:
        n, se = self.n, self.senses
        out = np.zeros((n, self.dim), dtype=np.float32)
        mirror = self.side[:, None] < 0
        turn = np.where(self.side < 0, math.pi, 0.0)
        scale = np.array([HALF_LENGTH, HALF_WIDTH])

        pos = np.where(mirror, -self.self_pos, self.self_pos)
        vel = _sensed_velocity(sim, self.self_head)
        vel = np.where(mirror, -vel, vel)
        head = self.self_head + turn
        body = head - sim.neck_c
        out[:, 0:2] = np.clip(pos / scale, -LIM_POS, LIM_POS)
        out[:, 2], out[:, 3] = np.cos(head), np.sin(head)
        out[:, 4], out[:, 5] = np.cos(body), np.sin(body)
        out[:, 6] = np.trunc(sim.neck_c / DEG2RAD) / 90.0
        out[:, 7:9] = np.clip(vel / p.player_speed_max, -LIM_VEL, LIM_VEL)
        out[:, 9] = np.clip(sim.stamina / p.stamina_max, 0.0, 1.0)
        out[:, 10] = sim.effort
        out[np.arange(n), 11 + se.view] = 1.0
        out[:, 14] = np.minimum(self.see_age, 3) / 3.0
        out[:, 15] = sim.goalie
        out[:, 16] = self.localised
        out[:, 17] = self.ball_dist <= p.kickable_area
        # ball
        b = self.ball_off
        known = self.ball_age <= MAX_AGE
        bpos = np.where(mirror, -self.ball_pos, self.ball_pos)
        bvel = np.where(mirror, -self.ball_vel, self.ball_vel)
        out[:, b] = known
        out[:, b + 1] = self.ball_age == 0
        out[:, b + 2] = np.minimum(self.ball_age, MAX_AGE) / MAX_AGE * known
        out[:, b + 3 : b + 5] = (
            np.clip(bpos / scale, -LIM_POS, LIM_POS) * known[:, None]
        )
        out[:, b + 5 : b + 7] = (
            np.clip(bvel / p.ball_speed_max, -LIM_VEL, LIM_VEL) * known[:, None]
        )
        out[:, b + 7 : b + 9] = (
            np.clip((bpos - pos) / REL_SCALE, -LIM_REL, LIM_REL) * known[:, None]
        )
        # players
        kn = self.pl_age <= MAX_AGE  # (n, n)
        ppos = np.where(self.side[:, None, None] < 0, -self.pl_pos, self.pl_pos)
        pvel = np.where(self.side[:, None, None] < 0, -self.pl_vel, self.pl_vel)
        pbody = self.pl_body + turn[:, None]
        feats = np.zeros((n, n, _NP))
        feats[..., 0] = kn
        feats[..., 1] = self.pl_age == 0
        feats[..., 2] = np.minimum(self.pl_age, MAX_AGE) / MAX_AGE
        feats[..., 3:5] = np.clip(ppos / scale, -LIM_POS, LIM_POS)
        feats[..., 5:7] = np.clip(pvel / p.player_speed_max, -LIM_VEL, LIM_VEL)
        feats[..., 7], feats[..., 8] = np.cos(pbody), np.sin(pbody)
        feats *= kn[..., None]
        ii, jj = np.nonzero(self.slot_of >= 0)
        cols = self.slot_of[ii, jj][:, None] + np.arange(_NP)[None, :]
        out[ii[:, None], cols] = feats[ii, jj]
        # play mode and match
        code = MODE_CODE[sim.play_mode]
        out[self.side > 0, self.mode_offset + self._mode_l[code]] = 1.0
        out[self.side < 0, self.mode_offset + self._mode_r[code]] = 1.0
        sl, sr = match.score
        us = np.where(self.side > 0, sl, sr) / 10.0
        them = np.where(self.side > 0, sr, sl) / 10.0
        k = self.dim - 4
        out[:, k] = np.minimum(us, LIM_SCORE)
        out[:, k + 1] = np.minimum(them, LIM_SCORE)
        out[:, k + 2] = min(max(match.cycle / match.max_cycles, 0.0), 1.0)
        reg = self._regulation
        out[:, k + 3] = min(max(sim.time / reg if reg > 0 else 0.0, 0.0), LIM_MATCH)
        return out

    # ------------------------------------------------------------------------------------
    def decode(self, obs: np.ndarray) -> SeeView:
        """The structured view of one observation (or a batch; leading axes kept).

        Raises:
            ValueError: if the last axis is not this layout's length.
        """
        o = np.asarray(obs, dtype=np.float64)
        if o.ndim < 1 or o.shape[-1] != self.dim:
            raise ValueError(
                f"a 'see' observation has {self.dim} values, got shape {o.shape}"
            )
        p, s = self.params, self.slots
        xy = np.array([HALF_LENGTH, HALF_WIDTH])

        def slots(start: int, count: int) -> tuple[np.ndarray, ...]:
            x = o[..., start : start + _NP * count].reshape(o.shape[:-1] + (count, _NP))
            known = x[..., 0] > 0.5
            return (known, x[..., 1] > 0.5, np.rint(x[..., 2] * MAX_AGE), x[..., 3:5] * xy,
                    x[..., 5:7] * p.player_speed_max, np.arctan2(x[..., 8], x[..., 7]) * known)  # fmt: skip

        b = self.ball_off
        mates = slots(self.mate_off, s - 1)
        opps = slots(self.opp_off, s)
        views = np.array(["narrow", "normal", "wide"])
        m = self.mode_offset
        k = self.dim - 4
        return SeeView(
            pos=o[..., 0:2] * xy, head=np.arctan2(o[..., 3], o[..., 2]),
            body=np.arctan2(o[..., 5], o[..., 4]), neck=o[..., 6] * 90.0 * DEG2RAD,
            vel=o[..., 7:9] * p.player_speed_max, stamina=o[..., 9] * p.stamina_max,
            effort=o[..., 10], view=views[np.argmax(o[..., 11:14], axis=-1)],
            see_age=np.rint(o[..., 14] * 3), localised=o[..., 16] > 0.5, kickable=o[..., 17] > 0.5,
            ball_known=o[..., b] > 0.5, ball_seen=o[..., b + 1] > 0.5,
            ball_age=np.rint(o[..., b + 2] * MAX_AGE), ball_pos=o[..., b + 3 : b + 5] * xy,
            ball_vel=o[..., b + 5 : b + 7] * p.ball_speed_max, ball_rel=o[..., b + 7 : b + 9] * REL_SCALE,
            mates_known=mates[0], mates_seen=mates[1], mates_age=mates[2], mates_pos=mates[3],
            mates_vel=mates[4], mates_body=mates[5],
            opps_known=opps[0], opps_seen=opps[1], opps_age=opps[2], opps_pos=opps[3],
            opps_vel=opps[4], opps_body=opps[5],
            play_mode=np.array(REL_MODES)[np.argmax(o[..., m : m + len(REL_MODES)], axis=-1)],
            score_us=np.rint(o[..., k] * 10.0), score_them=np.rint(o[..., k + 1] * 10.0),
            episode_time=o[..., k + 2], match_time=o[..., k + 3],
        )  # fmt: skip


def _sensed_velocity(sim: Any, head_est: np.ndarray) -> np.ndarray:
    """Each player's velocity as its sense_body gives it (``Quantize(|v|, 0.01)`` and the
    truncated direction relative to the head), turned into the global frame with the
    player's own head estimate."""
    v = sim.vel[1:]
    speed = quantize(np.sqrt(v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1]), 0.01)
    rel = np.trunc(
        normalize_angle(np.arctan2(v[:, 1], v[:, 0]) - sim.body_c - sim.neck_c)
        / DEG2RAD
    )
    a = head_est + rel * DEG2RAD
    return np.stack((speed * np.cos(a), speed * np.sin(a)), axis=-1)


def _rel_velocity(d: float, a: float, dist_chg: float, dir_chg: float) -> np.ndarray:
    """The relative velocity that dist_chg (m/cycle, radial) and dir_chg (deg/cycle)
    describe, in the global frame (``a``: the global direction of the object)."""
    radial, tangential = dist_chg, dir_chg * DEG2RAD * d
    c, s = math.cos(a), math.sin(a)
    return np.array([radial * c - tangential * s, radial * s + tangential * c])


def _bounds(feature: str) -> tuple[float, float]:
    if feature in ("x", "y"):
        return -LIM_POS, LIM_POS
    if feature in ("vx", "vy"):
        return -LIM_VEL, LIM_VEL
    if feature in ("rel_x", "rel_y"):
        return -LIM_REL, LIM_REL
    if feature.endswith(("_cos", "_sin")) or feature == "neck":
        return -1.0, 1.0
    return 0.0, 1.0


__all__ = ["MAX_AGE", "SeeObservation", "SeeView"]
