"""Observation kinds: what each agent sees, as one shared float32 ``Box``.

Every kind sees the world in its team's own frame: the team always attacks +x. For the
right team positions and velocities turn (x, y) → (−x, −y) and body angles by +π, as the
server turns the world for its right-side clients, so one policy can play either side.

A kind is a class registered in :data:`OBSERVATION_KINDS` (use :func:`register`) with::

    kind = Kind(roster, params)          # builds ``kind.space`` once
    kind.reset(sim, rng)                 # a new episode (rng: derived from env.np_random)
    obs = kind.observe(sim, match)       # (n_agents, *space.shape) float32, a fresh array
    view = kind.decode(obs_of_one_agent) # a structured view

so a sensor model (view cone, quantised noisy ``see``) can be added later as a new kind
without touching the env. ``match`` is a :class:`MatchView` (score, cycle, kickable
flags) that the env keeps up to date.

Kind ``"full"`` (:class:`FullObservation`), the layout of one agent's vector, with
``S`` = player slots per team (``obs_team_slots``, default the bigger team's size),
``M`` = 57 play modes; scaled values are clipped to the bounds given::

    index            block      features                                        bounds
    0  .. 9          self       x/52.5, y/34, vx/v_p, vy/v_p, cos body,          ±2, ±2, ±2, ±2, ±1, ±1,
                                sin body, stamina/stamina_max, goalie,          [0,1], {0,1},
                                kickable, frozen (tackle/foul)                  {0,1}, {0,1}
    10 .. 17         ball       x/52.5, y/34, vx/v_b, vy/v_b,                    ±2 each,
                                (x−self x)/10, (y−self y)/10,                    ±25,
                                held by our goalie, held by theirs               {0,1}
    18 .. +9(S−1)    teammates  per slot (uniform order, self left out):         {0,1}, ±2 ×4, ±1 ×2,
                                present, x, y, vx, vy, cos, sin, stamina, goalie [0,1], {0,1}
    .. +9S           opponents  per slot, the same nine features
    .. +M            play mode  one-hot over REL_MODES (the team's own frame)   {0,1}
    last 4           match      our goals/10, their goals/10,                    [0,100],
                                episode time (cycle/max_cycles),                 [0,1],
                                match time (server clock / regulation time)      [0,4]

``v_p`` = ``player_speed_max``, ``v_b`` = ``ball_speed_max``. Empty slots are all zero.
Play modes are renamed to the team's frame (:class:`RelativeMode`): ``_l``/``_r`` become
``_us``/``_them``, so ``kick_in_l`` reads ``kick_in_us`` for the left team and
``kick_in_them`` for the right (``goal_us``: we scored; ``offside_us``: we were offside).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from typing import Any, ClassVar, Protocol

import gymnasium
import numpy as np

from soccer_env import obs_kernels
from soccer_env.commands import PLAY_MODES
from soccer_env.config import Roster
from soccer_env.params import HALF_LENGTH, HALF_WIDTH, ServerParams
from soccer_env.play_modes import PlayMode

# --- play modes in a team's frame ------------------------------------------------------
MODE_CODE: dict[str, int] = {m: k for k, m in enumerate(PLAY_MODES)}


def _relative(mode: str, side: int) -> str:
    for own, other in (("_l", "_r"), ("_r", "_l")):
        if mode.endswith(own):
            return mode[:-2] + ("_us" if (own == "_l") == (side > 0) else "_them")
    return mode


class RelativeMode(str, Enum):
    """The play modes in a team's own frame, in the server's order: ``_l``/``_r`` read
    ``_us``/``_them`` (:func:`relative_mode`), the modes of no side keep their name.

    A string enum like :class:`~soccer_env.play_modes.PlayMode` (written out so that
    Python 3.10 has it too): each member *is* its name (``RelativeMode.KICK_IN_US ==
    "kick_in_us"``; ``str()``, f-strings and JSON give the name, and a neutral member
    equals its ``PlayMode``), so logs keep their text while code names a mode by
    attribute — a misspelt one is an ``AttributeError``, an unknown name given as text a
    ``ValueError`` (:meth:`RelativeMode.parse`).
    """

    def __str__(self) -> str:
        return str.__str__(self)

    def __format__(self, format_spec: str) -> str:
        return str.__format__(self, format_spec)

    BEFORE_KICK_OFF = PlayMode.BEFORE_KICK_OFF.value
    TIME_OVER = PlayMode.TIME_OVER.value
    PLAY_ON = PlayMode.PLAY_ON.value
    KICK_OFF_US = "kick_off_us"
    KICK_OFF_THEM = "kick_off_them"
    KICK_IN_US = "kick_in_us"
    KICK_IN_THEM = "kick_in_them"
    FREE_KICK_US = "free_kick_us"
    FREE_KICK_THEM = "free_kick_them"
    CORNER_KICK_US = "corner_kick_us"
    CORNER_KICK_THEM = "corner_kick_them"
    GOAL_KICK_US = "goal_kick_us"
    GOAL_KICK_THEM = "goal_kick_them"
    GOAL_US = "goal_us"
    GOAL_THEM = "goal_them"
    DROP_BALL = PlayMode.DROP_BALL.value
    OFFSIDE_US = "offside_us"
    OFFSIDE_THEM = "offside_them"
    PENALTY_KICK_US = "penalty_kick_us"
    PENALTY_KICK_THEM = "penalty_kick_them"
    FIRST_HALF_OVER = PlayMode.FIRST_HALF_OVER.value
    PAUSE = PlayMode.PAUSE.value
    HUMAN_JUDGE = PlayMode.HUMAN_JUDGE.value
    FOUL_CHARGE_US = "foul_charge_us"
    FOUL_CHARGE_THEM = "foul_charge_them"
    FOUL_PUSH_US = "foul_push_us"
    FOUL_PUSH_THEM = "foul_push_them"
    FOUL_MULTIPLE_ATTACK_US = "foul_multiple_attack_us"
    FOUL_MULTIPLE_ATTACK_THEM = "foul_multiple_attack_them"
    FOUL_BALLOUT_US = "foul_ballout_us"
    FOUL_BALLOUT_THEM = "foul_ballout_them"
    BACK_PASS_US = "back_pass_us"
    BACK_PASS_THEM = "back_pass_them"
    FREE_KICK_FAULT_US = "free_kick_fault_us"
    FREE_KICK_FAULT_THEM = "free_kick_fault_them"
    CATCH_FAULT_US = "catch_fault_us"
    CATCH_FAULT_THEM = "catch_fault_them"
    INDIRECT_FREE_KICK_US = "indirect_free_kick_us"
    INDIRECT_FREE_KICK_THEM = "indirect_free_kick_them"
    PENALTY_SETUP_US = "penalty_setup_us"
    PENALTY_SETUP_THEM = "penalty_setup_them"
    PENALTY_READY_US = "penalty_ready_us"
    PENALTY_READY_THEM = "penalty_ready_them"
    PENALTY_TAKEN_US = "penalty_taken_us"
    PENALTY_TAKEN_THEM = "penalty_taken_them"
    PENALTY_MISS_US = "penalty_miss_us"
    PENALTY_MISS_THEM = "penalty_miss_them"
    PENALTY_SCORE_US = "penalty_score_us"
    PENALTY_SCORE_THEM = "penalty_score_them"
    ILLEGAL_DEFENSE_US = "illegal_defense_us"
    ILLEGAL_DEFENSE_THEM = "illegal_defense_them"
    PENALTY_ONFIELD_US = "penalty_onfield_us"
    PENALTY_ONFIELD_THEM = "penalty_onfield_them"
    PENALTY_FOUL_US = "penalty_foul_us"
    PENALTY_FOUL_THEM = "penalty_foul_them"
    GOALIE_CATCH_BALL_US = "goalie_catch_ball_us"
    GOALIE_CATCH_BALL_THEM = "goalie_catch_ball_them"

    @classmethod
    def parse(cls, name: str) -> RelativeMode:
        """The team-frame mode named ``name`` (a member or its text).

        Raises:
            ValueError: ``name`` is no team-frame play mode (the message lists them).
        """
        try:
            return cls(name)
        except ValueError:
            raise ValueError(
                f"unknown team-frame play mode {name!r}; they are: {', '.join(cls)}"
            ) from None


#: the team-frame modes in the order of the observation's one-hot block
REL_MODES: tuple[RelativeMode, ...] = tuple(RelativeMode)
_REL_INDEX: dict[str, int] = {m.value: k for k, m in enumerate(REL_MODES)}
#: MODE_REL[0 (left) / 1 (right), code of the global mode] → index in REL_MODES
MODE_REL = np.array(
    [[_REL_INDEX[_relative(m, s)] for m in PLAY_MODES] for s in (1, -1)], dtype=np.int64
)


def relative_mode(mode: str, side: int) -> RelativeMode:
    """The global play mode ``mode`` in the frame of team ``side`` (±1)."""
    if mode not in MODE_CODE:
        raise ValueError(f"unknown play mode {mode!r}")
    return RelativeMode(_relative(mode, side))


# --- scales and bounds ---------------------------------------------------------------------
REL_SCALE = 10.0  # metres per unit of the ball's relative position
LIM_POS = 2.0
LIM_VEL = 2.0
LIM_REL = 25.0
LIM_SCORE = 100.0
LIM_MATCH = 4.0

SELF_FEATURES = (
    "x",
    "y",
    "vx",
    "vy",
    "body_cos",
    "body_sin",
    "stamina",
    "goalie",
    "kickable",
    "frozen",
)
BALL_FEATURES = ("x", "y", "vx", "vy", "rel_x", "rel_y", "held_us", "held_them")
PLAYER_FEATURES = (
    "present",
    "x",
    "y",
    "vx",
    "vy",
    "body_cos",
    "body_sin",
    "stamina",
    "goalie",
)
MATCH_FEATURES = ("score_us", "score_them", "episode_time", "match_time")

_SELF_HI = (LIM_POS, LIM_POS, LIM_VEL, LIM_VEL, 1, 1, 1, 1, 1, 1)
_SELF_LO = (-LIM_POS, -LIM_POS, -LIM_VEL, -LIM_VEL, -1, -1, 0, 0, 0, 0)
_BALL_HI = (LIM_POS, LIM_POS, LIM_VEL, LIM_VEL, LIM_REL, LIM_REL, 1, 1)
_BALL_LO = (-LIM_POS, -LIM_POS, -LIM_VEL, -LIM_VEL, -LIM_REL, -LIM_REL, 0, 0)
_PLAYER_HI = (1, LIM_POS, LIM_POS, LIM_VEL, LIM_VEL, 1, 1, 1, 1)
_PLAYER_LO = (0, -LIM_POS, -LIM_POS, -LIM_VEL, -LIM_VEL, -1, -1, 0, 0)
_MATCH_HI = (LIM_SCORE, LIM_SCORE, 1, LIM_MATCH)


class MatchView:
    """What the env knows beside the simulator, updated in place every step.

    Attributes:
        score: goals (left, right).
        cycle: steps taken in this episode.
        max_cycles: the episode's truncation length.
        kickable: (n,) whether the ball is in each player's kickable area.
        possessor: the player in possession (the last to touch the ball; at the start,
            the player with the ball at his feet), −1 nobody yet.
    """

    __slots__ = ("cycle", "kickable", "max_cycles", "possessor", "score")

    def __init__(self, n: int, max_cycles: int) -> None:
        self.score = (0, 0)
        self.cycle = 0
        self.max_cycles = max_cycles
        self.kickable = np.zeros(n, dtype=bool)
        self.possessor = -1


def match_time(sim: Any) -> float:
    """The server clock over the regulation time (0 when half time is off)."""
    p = sim.params
    regulation = p.half_time_cycles * max(p.nr_normal_halfs, 1)
    return sim.time / regulation if regulation > 0 else 0.0


class ObservationKind(Protocol):
    """What the env needs of an observation kind."""

    name: ClassVar[str]
    space: gymnasium.spaces.Box

    def __init__(self, roster: Roster, params: ServerParams) -> None: ...
    def reset(self, sim: Any, rng: np.random.Generator) -> None: ...
    def observe(self, sim: Any, match: MatchView) -> np.ndarray: ...
    def decode(self, obs: np.ndarray) -> Any: ...


OBSERVATION_KINDS: dict[str, type] = {}


def register(name: str):
    """Class decorator: make an observation kind available as ``obs_kind=name``."""

    def deco(cls: type) -> type:
        setattr(
            cls, "name", name
        )  # the class attribute every kind has (setattr: for mypy)
        OBSERVATION_KINDS[name] = cls
        return cls

    return deco


# --- the "full" kind ----------------------------------------------------------------------
@dataclass(frozen=True)
class FullView:
    """A decoded "full" observation, in metres, metres/cycle and radians, team frame.

    Arrays of the teammate/opponent blocks have one row per slot; rows of empty slots
    (``present`` False) are zero. For a batch of observations every field gains the
    batch's leading axes.
    """

    pos: np.ndarray  # (2,)
    vel: np.ndarray  # (2,)
    body: np.ndarray  # () radians
    stamina: np.ndarray  # () in stamina units
    goalie: np.ndarray  # () bool
    kickable: np.ndarray  # () bool
    frozen: np.ndarray  # () bool
    ball_pos: np.ndarray  # (2,)
    ball_vel: np.ndarray  # (2,)
    ball_rel: np.ndarray  # (2,) ball − self
    ball_held_us: np.ndarray  # () bool
    ball_held_them: np.ndarray  # () bool
    mates_present: np.ndarray  # (S−1,) bool
    mates_pos: np.ndarray  # (S−1, 2)
    mates_vel: np.ndarray
    mates_body: np.ndarray  # (S−1,)
    mates_stamina: np.ndarray
    mates_goalie: np.ndarray
    opps_present: np.ndarray  # (S,) bool
    opps_pos: np.ndarray  # (S, 2)
    opps_vel: np.ndarray
    opps_body: np.ndarray
    opps_stamina: np.ndarray
    opps_goalie: np.ndarray
    play_mode: np.ndarray  # () str, a REL_MODES name ("play_on", "kick_in_us", ...)
    score_us: np.ndarray  # () goals
    score_them: np.ndarray
    episode_time: np.ndarray  # () fraction of max_cycles
    match_time: np.ndarray  # () fraction of the regulation time


@register("full")
class FullObservation:
    """Kind ``"full"``: every object on the pitch, exactly (layout in the module docs)."""

    name: ClassVar[str]

    def __init__(self, roster: Roster, params: ServerParams) -> None:
        self.roster = roster
        self.slots = s = roster.team_slots
        self.params = params
        n = roster.n
        self.mode_offset = len(SELF_FEATURES) + len(BALL_FEATURES) + 9 * (2 * s - 1)
        self.dim = self.mode_offset + len(REL_MODES) + len(MATCH_FEATURES)
        self.full_dim = self.dim  # the "full" part (a kind built on this one appends)
        lo = np.concatenate(
            [
                _SELF_LO,
                _BALL_LO,
                _PLAYER_LO * (2 * s - 1),
                np.zeros(len(REL_MODES)),
                np.zeros(4),
            ]
        )
        hi = np.concatenate(
            [
                _SELF_HI,
                _BALL_HI,
                _PLAYER_HI * (2 * s - 1),
                np.ones(len(REL_MODES)),
                _MATCH_HI,
            ]
        )
        self.space = gymnasium.spaces.Box(
            lo.astype(np.float32), hi.astype(np.float32), dtype=np.float32
        )
        # slot tables: which player each agent sees in each teammate/opponent slot
        self.mate_idx = np.full((n, max(s - 1, 0)), -1, dtype=np.int64)
        self.opp_idx = np.full((n, s), -1, dtype=np.int64)
        left = list(range(roster.n_left))
        right = list(range(roster.n_left, n))
        for i in range(n):
            own, other = (left, right) if roster.side[i] > 0 else (right, left)
            mates = [j for j in own if j != i]
            self.mate_idx[i, : len(mates)] = mates
            self.opp_idx[i, : len(other)] = other
        self._shape = (n, self.dim)
        self._cos = np.empty(n)  # full_obs's scratch
        self._sin = np.empty(n)
        self._regulation = params.half_time_cycles * max(params.nr_normal_halfs, 1)
        self._mode_l = MODE_REL[0].tolist()
        self._mode_r = MODE_REL[1].tolist()
        self._scales = (
            HALF_LENGTH,
            HALF_WIDTH,
            params.player_speed_max,
            params.ball_speed_max,
            REL_SCALE,
            params.stamina_max,
        )
        self._consts = np.array(
            self._scales + (LIM_POS, LIM_VEL, LIM_REL, LIM_SCORE, LIM_MATCH),
            dtype=np.float64,
        )

    def reset(self, sim: Any, rng: np.random.Generator) -> None:
        """Nothing to reset: the full observation holds no state and draws nothing."""

    def observe(self, sim: Any, match: MatchView) -> np.ndarray:
        """The observations of all agents, (n_agents, dim) float32 (a fresh array)."""
        out = np.empty(self._shape, dtype=np.float32)
        code = MODE_CODE[sim.play_mode]
        score_l, score_r = match.score
        reg = self._regulation
        obs_kernels.full_obs(
            out,
            sim.pos,
            sim.vel,
            sim.body,
            sim.stamina,
            sim.goalie,
            sim.tackle_cycles,
            sim.foul_cycles,
            match.kickable,
            sim.side,
            self.mate_idx,
            self.opp_idx,
            sim.ball_holder,
            self._mode_l[code],
            self._mode_r[code],
            self.mode_offset,
            score_l,
            score_r,
            match.cycle / match.max_cycles,
            sim.time / reg if reg > 0 else 0.0,
            self._consts,
            self._cos,
            self._sin,
        )
        return out

    def decode(self, obs: np.ndarray) -> FullView:
        """The structured view of one observation (or of a batch, leading axes kept).

        Raises:
            ValueError: if the last axis is not this layout's length.
        """
        o = np.asarray(obs, dtype=np.float64)
        if o.ndim < 1 or o.shape[-1] != self.full_dim:
            raise ValueError(
                f"a 'full' observation has {self.full_dim} values, got shape {o.shape}"
            )
        sx, sy, pv, bv, rel, smax = self._scales
        xy = np.array([sx, sy])
        s = self.slots

        def players(start: int, count: int) -> tuple[np.ndarray, ...]:
            b = o[..., start : start + 9 * count].reshape(o.shape[:-1] + (count, 9))
            present = b[..., 0] > 0.5
            return (
                present,
                b[..., 1:3] * xy,
                b[..., 3:5] * pv,
                obs_kernels.atan2(b[..., 6], b[..., 5]) * present,
                b[..., 7] * smax,
                b[..., 8] > 0.5,
            )

        mates = players(18, s - 1)
        opps = players(18 + 9 * (s - 1), s)
        m = self.mode_offset
        modes = np.array(REL_MODES)[np.argmax(o[..., m : m + len(REL_MODES)], axis=-1)]
        k = self.full_dim - 4
        return FullView(
            pos=o[..., 0:2] * xy,
            vel=o[..., 2:4] * pv,
            body=obs_kernels.atan2(o[..., 5], o[..., 4]),
            stamina=o[..., 6] * smax,
            goalie=o[..., 7] > 0.5,
            kickable=o[..., 8] > 0.5,
            frozen=o[..., 9] > 0.5,
            ball_pos=o[..., 10:12] * xy,
            ball_vel=o[..., 12:14] * bv,
            ball_rel=o[..., 14:16] * rel,
            ball_held_us=o[..., 16] > 0.5,
            ball_held_them=o[..., 17] > 0.5,
            mates_present=mates[0],
            mates_pos=mates[1],
            mates_vel=mates[2],
            mates_body=mates[3],
            mates_stamina=mates[4],
            mates_goalie=mates[5],
            opps_present=opps[0],
            opps_pos=opps[1],
            opps_vel=opps[2],
            opps_body=opps[3],
            opps_stamina=opps[4],
            opps_goalie=opps[5],
            play_mode=modes,
            score_us=np.rint(o[..., k] * 10.0),
            score_them=np.rint(o[..., k + 1] * 10.0),
            episode_time=o[..., k + 2],
            match_time=o[..., k + 3],
        )

    def index(self, block: str, feature: str, slot: int = 0) -> int:
        """Position of one feature in the vector (``block``: self, ball, mate, opp, mode,
        match; ``feature``: a name of that block's feature list or a REL_MODES name)."""
        if block == "self":
            return SELF_FEATURES.index(feature)
        if block == "ball":
            return len(SELF_FEATURES) + BALL_FEATURES.index(feature)
        if block in ("mate", "opp"):
            count = self.slots - 1 if block == "mate" else self.slots
            if not 0 <= slot < count:
                raise ValueError(
                    f"{block} slot must be in 0..{count - 1}, got {slot!r}"
                )
            base = 18 + (9 * (self.slots - 1) if block == "opp" else 0)
            return base + 9 * slot + PLAYER_FEATURES.index(feature)
        if block == "mode":
            return self.mode_offset + REL_MODES.index(feature)
        if block == "match":
            return self.full_dim - 4 + MATCH_FEATURES.index(feature)
        raise ValueError(f"unknown block {block!r}")


# --- the global state ---------------------------------------------------------------------
STATE_PLAYER_FEATURES = (
    "x",
    "y",
    "vx",
    "vy",
    "body_cos",
    "body_sin",
    "stamina",
    "goalie",
    "kickable",
)


def state_space(roster: Roster) -> gymnasium.spaces.Box:
    """The space of :func:`global_state` (layout there)."""
    n = roster.n
    lo = np.concatenate(
        [
            [-LIM_POS, -LIM_POS, -LIM_VEL, -LIM_VEL],
            np.tile([-LIM_POS, -LIM_POS, -LIM_VEL, -LIM_VEL, -1, -1, 0, 0, 0], n),
            np.zeros(len(PLAY_MODES)),
            np.zeros(4),
        ]
    )
    hi = np.concatenate(
        [
            [LIM_POS, LIM_POS, LIM_VEL, LIM_VEL],
            np.tile([LIM_POS, LIM_POS, LIM_VEL, LIM_VEL, 1, 1, 1, 1, 1], n),
            np.ones(len(PLAY_MODES)),
            _MATCH_HI,
        ]
    )
    return gymnasium.spaces.Box(
        lo.astype(np.float32), hi.astype(np.float32), dtype=np.float32
    )


def global_state(sim: Any, match: MatchView) -> np.ndarray:
    """The global state, in the server's global frame (the left team attacks +x).

    Layout: ball (x/52.5, y/34, vx/v_b, vy/v_b); per player in index order
    (``STATE_PLAYER_FEATURES``: x, y, vx, vy scaled as in the observation, cos and sin of
    the body, stamina/stamina_max, goalie, kickable); the global play mode one-hot over
    ``soccer_env.commands.PLAY_MODES``; goals left/10, goals right/10, episode time,
    match time. Clipped to :func:`state_space`.
    """
    p = sim.params
    n = sim.n_players
    xy = np.array([HALF_LENGTH, HALF_WIDTH])
    players = np.empty((n, 9))
    players[:, 0:2] = np.clip(sim.pos[1:] / xy, -LIM_POS, LIM_POS)
    players[:, 2:4] = np.clip(sim.vel[1:] / p.player_speed_max, -LIM_VEL, LIM_VEL)
    players[:, 4] = np.cos(sim.body)
    players[:, 5] = np.sin(sim.body)
    players[:, 6] = np.clip(sim.stamina / p.stamina_max, 0.0, 1.0)
    players[:, 7] = sim.goalie
    players[:, 8] = match.kickable
    mode = np.zeros(len(PLAY_MODES))
    mode[MODE_CODE[sim.play_mode]] = 1.0
    ball = np.concatenate(
        [
            np.clip(sim.pos[0] / xy, -LIM_POS, LIM_POS),
            np.clip(sim.vel[0] / p.ball_speed_max, -LIM_VEL, LIM_VEL),
        ]
    )
    tail = [
        min(match.score[0] / 10.0, LIM_SCORE),
        min(match.score[1] / 10.0, LIM_SCORE),
        min(max(match.cycle / match.max_cycles, 0.0), 1.0),
        min(max(match_time(sim), 0.0), LIM_MATCH),
    ]
    return np.concatenate([ball, players.ravel(), mode, tail]).astype(np.float32)


__all__ = [
    "MODE_REL",
    "OBSERVATION_KINDS",
    "REL_MODES",
    "RelativeMode",
    "FullObservation",
    "FullView",
    "MatchView",
    "ObservationKind",
    "global_state",
    "match_time",
    "register",
    "relative_mode",
    "state_space",
]


from soccer_env import obs_see as _obs_see  # noqa: F401  (registers obs_kind "see")
from soccer_env import obs_types as _obs_types  # noqa: F401  (registers "full_types")
