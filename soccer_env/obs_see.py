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
from dataclasses import dataclass
from typing import Any, ClassVar

import gymnasium
import numpy as np

from soccer_env import obs_kernels, see_kernels
from soccer_env.config import Roster
from soccer_env.observations import (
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
from soccer_env.params import HALF_LENGTH, HALF_WIDTH, ServerParams
from soccer_env.sensors import DEG2RAD, LANDMARK_POS, Draws, Senses

MAX_AGE = 30  # cycles after which an unseen object is forgotten
SELF_FEATURES = (
    "x",
    "y",
    "head_cos",
    "head_sin",
    "body_cos",
    "body_sin",
    "neck",
    "vx",
    "vy",
    "stamina",
    "effort",
    "narrow",
    "normal",
    "wide",
    "see_age",
    "goalie",
    "localised",
    "kickable",
)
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
        self._consts = np.array(
            [
                HALF_LENGTH,
                HALF_WIDTH,
                params.player_speed_max,
                params.ball_speed_max,
                REL_SCALE,
                params.stamina_max,
                params.kickable_area,
                LIM_POS,
                LIM_VEL,
                LIM_REL,
                LIM_SCORE,
                LIM_MATCH,
            ]
        )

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
        self._updated = np.zeros(n, dtype=bool)
        self._scratch = np.zeros((len(LANDMARK_POS), 2))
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
            k: copy.deepcopy(v)
            for k, v in se.__dict__.items()
            if k not in ("sim", "_buffers")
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
        se.sim = sim  # type: ignore[assignment]  # None until the next observe attaches it
        se._buffers = {}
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
        due = self._due(se, new)
        self._cycle = sim.cycle
        if due.size:
            self._take_in(se.visual(due, self._draws(due), reuse=True), due)
        return self._vector(sim, match, self.params)

    def _due(self, senses: Senses, new: int) -> np.ndarray:
        """The players who look now: those whose see is due after ``new`` steps; on the
        first observation of an episode (``new`` <= 0) every player looks once."""
        return np.flatnonzero(senses.due) if new > 0 else np.arange(self.n)

    def _draws(self, due: np.ndarray) -> Draws | None:
        """The random parts of the sees of ``due`` (None: drawn from the match's
        generator, ``sim.rng``)."""
        return None

    def _dead_reckon(self, sim: Any, cycles: int) -> None:
        """Carry the memories over ``cycles`` cycles (:func:`see_kernels.dead_reckon`)."""
        p = self.params
        see_kernels.dead_reckon(
            cycles,
            sim.vel,
            sim.body_c,
            sim.neck_c,
            self._last_body,
            self._last_neck,
            p.player_decay,
            p.ball_decay,
            self.self_pos,
            self.self_head,
            self._own_vel,
            self.ball_pos,
            self.ball_vel,
            self.ball_age,
            self.pl_pos,
            self.pl_vel,
            self.pl_age,
            self.see_age,
        )

    def _take_in(self, f: Any, due: np.ndarray) -> None:
        """Update the memories of the ``due`` agents with their new see (compiled:
        :func:`soccer_env.see_kernels.take_in`)."""
        see_kernels.take_in(
            due,
            self.side,
            LANDMARK_POS,
            MAX_AGE,
            f.flag_seen,
            f.flag_dist,
            f.flag_dir,
            f.ball_seen,
            f.ball_close,
            f.ball_dist,
            f.ball_dir,
            f.ball_vel,
            f.ball_dist_chg,
            f.ball_dir_chg,
            f.pl_seen,
            f.pl_close,
            f.pl_unum,
            f.pl_dist,
            f.pl_dir,
            f.pl_dist_chg,
            f.pl_dir_chg,
            f.pl_body,
            self.self_pos,
            self.self_head,
            self.localised,
            self.see_age,
            self._own_vel,
            self.ball_pos,
            self.ball_vel,
            self.ball_age,
            self.ball_dist,
            self.pl_pos,
            self.pl_vel,
            self.pl_body,
            self.pl_age,
            self._updated,
            self._scratch,
        )

    def _vector(self, sim: Any, match: MatchView, p: ServerParams) -> np.ndarray:
        out = np.empty((self.n, self.dim), dtype=np.float32)
        code = MODE_CODE[sim.play_mode]
        reg = self._regulation
        assert self.senses is not None  # attached by observe()
        see_kernels.vector(
            out,
            self.side,
            self.slot_of,
            sim.neck_c,
            sim.stamina,
            sim.effort,
            sim.goalie,
            self.senses.view,
            self.see_age,
            self.localised,
            self._own_vel,
            self.self_pos,
            self.self_head,
            self.ball_pos,
            self.ball_vel,
            self.ball_age,
            self.ball_dist,
            self.pl_pos,
            self.pl_vel,
            self.pl_body,
            self.pl_age,
            MAX_AGE,
            self._consts,
            self._mode_l[code],
            self._mode_r[code],
            self.mode_offset,
            match.score[0],
            match.score[1],
            match.cycle / match.max_cycles,
            sim.time / reg if reg > 0 else 0.0,
        )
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
            return (
                known,
                x[..., 1] > 0.5,
                np.rint(x[..., 2] * MAX_AGE),
                x[..., 3:5] * xy,
                x[..., 5:7] * p.player_speed_max,
                obs_kernels.atan2(x[..., 8], x[..., 7]) * known,
            )

        b = self.ball_off
        mates = slots(self.mate_off, s - 1)
        opps = slots(self.opp_off, s)
        views = np.array(["narrow", "normal", "wide"])
        m = self.mode_offset
        k = self.dim - 4
        return SeeView(
            pos=o[..., 0:2] * xy,
            head=obs_kernels.atan2(o[..., 3], o[..., 2]),
            body=obs_kernels.atan2(o[..., 5], o[..., 4]),
            neck=o[..., 6] * 90.0 * DEG2RAD,
            vel=o[..., 7:9] * p.player_speed_max,
            stamina=o[..., 9] * p.stamina_max,
            effort=o[..., 10],
            view=views[np.argmax(o[..., 11:14], axis=-1)],
            see_age=np.rint(o[..., 14] * 3),
            localised=o[..., 16] > 0.5,
            kickable=o[..., 17] > 0.5,
            ball_known=o[..., b] > 0.5,
            ball_seen=o[..., b + 1] > 0.5,
            ball_age=np.rint(o[..., b + 2] * MAX_AGE),
            ball_pos=o[..., b + 3 : b + 5] * xy,
            ball_vel=o[..., b + 5 : b + 7] * p.ball_speed_max,
            ball_rel=o[..., b + 7 : b + 9] * REL_SCALE,
            mates_known=mates[0],
            mates_seen=mates[1],
            mates_age=mates[2],
            mates_pos=mates[3],
            mates_vel=mates[4],
            mates_body=mates[5],
            opps_known=opps[0],
            opps_seen=opps[1],
            opps_age=opps[2],
            opps_pos=opps[3],
            opps_vel=opps[4],
            opps_body=opps[5],
            play_mode=np.array(REL_MODES)[
                np.argmax(o[..., m : m + len(REL_MODES)], axis=-1)
            ],
            score_us=np.rint(o[..., k] * 10.0),
            score_them=np.rint(o[..., k + 1] * 10.0),
            episode_time=o[..., k + 2],
            match_time=o[..., k + 3],
        )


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
