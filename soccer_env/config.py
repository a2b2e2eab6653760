"""The environment's configuration: one frozen :class:`EnvConfig`, from defaults, a scenario
file and keyword overrides.

Three layers, later ones winning: the defaults of :class:`EnvConfig` (listed in
``configs/env/default.toml``), a scenario (``configs/scenarios/NAME.toml`` or a path to a
TOML file), and keyword overrides. A TOML file has up to four tables::

    description = "3 vs 3 with goalies, one half of 3000 cycles"   # optional

    [env]          # EnvConfig fields (and the shorthands team_size, goalies)
    team_size = 3
    max_cycles = 3500

    [server]       # any ServerParams name (the referee's switches among them)
    half_time = 300
    nr_normal_halfs = 1

    [rewards]      # reward term -> weight (terms: soccer_env.rewards.REWARD_TERMS)
    scoring = 1.0

    [start]        # the start state (StartConfig fields)
    mode = "kick_off"

Top-level scalar keys are read like the ``[env]`` table; :func:`read_toml` turns a file
into overrides, so files layer: ``parallel_env("3v3", **read_toml("configs/env/x.toml"))``.
Keyword overrides are flat: an
EnvConfig field, a shorthand (``team_size``, ``goalies``), any ServerParams name
(``use_offside=False``), or the mappings ``rewards=``, ``server=``, ``start=`` (merged
into what the scenario gave). An unknown key or a bad value raises ``ValueError`` naming
the key and the value.

Frames: start positions are given in each team's own frame (the team attacks +x); the
right team's are turned (x, y) → (−x, −y), body + 180°, when placed on the pitch.
"""

from __future__ import annotations

import dataclasses
import math
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from soccer_env.params import ServerParams

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

MAX_TEAM = 11
START_MODES = ("kick_off", "play_on")
TABLES = ("env", "server", "rewards", "start")


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _finite(v: Any) -> bool:
    return _is_number(v) and math.isfinite(v)


@dataclass(frozen=True, slots=True)
class StartConfig:
    """How an episode starts (the ``[start]`` table).

    Attributes:
        mode: ``"kick_off"``: players at their formation spots, the ball at the centre and
            the referee's kick-off (``sim.kick_off()``, the trainer's ``(start)``); with
            ``referee = false`` play simply goes on from there. ``"play_on"``: the
            positions below, play on from the first cycle.
        ball: ball position (x, y), metres, global frame.
        ball_vel: ball velocity (vx, vy), metres/cycle, global frame.
        left: per left player ``(x, y, body_deg)`` in the left team's frame, or ``None``
            for the default formation.
        right: per right player ``(x, y, body_deg)`` in the right team's own frame
            (it attacks +x there), or ``None`` for the default formation.
        jitter: players' start spots are moved by a uniform draw in
            ``[-jitter, jitter]`` metres per axis (from the env's ``np_random``).
        ball_jitter: the same for the ball.
    """

    mode: str = "kick_off"
    ball: tuple[float, float] = (0.0, 0.0)
    ball_vel: tuple[float, float] = (0.0, 0.0)
    left: tuple[tuple[float, float, float], ...] | None = None
    right: tuple[tuple[float, float, float], ...] | None = None
    jitter: float = 0.0
    ball_jitter: float = 0.0

    def __post_init__(self) -> None:
        if self.mode not in START_MODES:
            raise ValueError(
                f"start.mode must be one of {START_MODES}, got {self.mode!r}"
            )
        for name in ("ball", "ball_vel"):
            object.__setattr__(self, name, _pair(f"start.{name}", getattr(self, name)))
        for name in ("jitter", "ball_jitter"):
            v = getattr(self, name)
            if not _finite(v) or v < 0:
                raise ValueError(
                    f"start.{name} must be a finite number >= 0, got {v!r}"
                )
            object.__setattr__(self, name, float(v))
        for name in ("left", "right"):
            v = getattr(self, name)
            if v is not None:
                object.__setattr__(self, name, _spots(f"start.{name}", v))


def _pair(name: str, v: Any) -> tuple[float, float]:
    if isinstance(v, (str, bytes)) or not hasattr(v, "__len__") or len(v) != 2:
        raise ValueError(f"{name} must be a pair of finite numbers, got {v!r}")
    if not all(_finite(c) for c in v):
        raise ValueError(f"{name} must be a pair of finite numbers, got {v!r}")
    return (float(v[0]), float(v[1]))


def _spots(name: str, v: Any) -> tuple[tuple[float, float, float], ...]:
    if isinstance(v, (str, bytes)) or not hasattr(v, "__len__") or len(v) > MAX_TEAM:
        raise ValueError(
            f"{name} must be a list of at most 11 [x, y, body] spots, got {v!r}"
        )
    out = []
    for k, s in enumerate(v):
        ok = (
            not isinstance(s, (str, bytes))
            and hasattr(s, "__len__")
            and len(s) in (2, 3)
        )
        if not ok or not all(_finite(c) for c in s):
            raise ValueError(
                f"{name}[{k}] must be [x, y] or [x, y, body_deg] (finite), got {s!r}"
            )
        out.append((float(s[0]), float(s[1]), float(s[2]) if len(s) == 3 else 0.0))
    return tuple(out)


@dataclass(frozen=True, slots=True)
class EnvConfig:
    """Everything that defines a match of the environment (defaults: ``configs/env/default.toml``).

    Attributes:
        scenario: the scenario's name (informational; ``"default"`` without one).
        description: one line on the scenario.
        team_size_left: players of the left team, 0–11 (``team_size`` sets both, 1–11).
        team_size_right: players of the right team, 0–11.
        goalie_left: uniform 1 of the left team is a goalie (``goalies`` sets both).
        goalie_right: uniform 1 of the right team is a goalie.
        max_cycles: the episode is truncated after this many steps (one cycle each).
        noise: the server's actuator noise (``ball_rand``, ``player_rand``,
            ``kick_rand``); ``False`` zeroes all three.
        referee: attach ``soccer_env.referee.Referee`` (out of play, fouls, offside,
            half time, goals from the play mode). ``False``: pure physics, ``play_on``
            throughout, no out-of-play handling; the env itself detects goals (the ball
            crossing a goal line between the posts) and restarts from the kick-off spots.
        end_on_goal: terminate the episode at the first goal.
        end_on_out_of_play: terminate when play stops (the play mode leaves ``play_on``;
            without the referee: the ball leaves the pitch).
        end_on_possession_change: terminate when the ball passes from one team's
            possession to the other's (the GRF academy rule).
        obs_kind: the observation kind (``soccer_env.observations.OBSERVATION_KINDS``).
        action_kind: the action kind (``soccer_env.actions.ACTION_KINDS``).
        obs_team_slots: player slots per team in the observation (0: the bigger team's
            size); set 11 to give every team size one layout.
        rewards: reward term → weight; terms with weight 0 are neither computed nor
            reported.
        server: ServerParams overrides (validated by ServerParams).
        start: the start state.
    """

    scenario: str = "default"
    description: str = ""
    team_size_left: int = 11
    team_size_right: int = 11
    goalie_left: bool = True
    goalie_right: bool = True
    max_cycles: int = 8000
    noise: bool = True
    referee: bool = True
    end_on_goal: bool = False
    end_on_out_of_play: bool = False
    end_on_possession_change: bool = False
    obs_kind: str = "full"
    action_kind: str = "commands"
    obs_team_slots: int = 0
    rewards: Mapping[str, float] = field(default_factory=lambda: {"scoring": 1.0})
    server: Mapping[str, Any] = field(default_factory=dict)
    start: StartConfig = field(default_factory=StartConfig)

    def __post_init__(self) -> None:
        for name in ("scenario", "description", "obs_kind", "action_kind"):
            if not isinstance(getattr(self, name), str):
                raise ValueError(
                    f"{name} must be a string, got {getattr(self, name)!r}"
                )
        for name in ("team_size_left", "team_size_right"):
            v = getattr(self, name)
            if not _is_int(v) or not 0 <= v <= MAX_TEAM:
                raise ValueError(f"{name} must be an integer in 0..11, got {v!r}")
        if self.team_size_left + self.team_size_right == 0:
            raise ValueError("team_size_left and team_size_right are both 0: no agents")
        for name in (
            "goalie_left",
            "goalie_right",
            "noise",
            "referee",
            "end_on_goal",
            "end_on_out_of_play",
            "end_on_possession_change",
        ):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(
                    f"{name} must be true or false, got {getattr(self, name)!r}"
                )
        if not _is_int(self.max_cycles) or not 1 <= self.max_cycles < 2**31:
            raise ValueError(  # the server counts cycles in a C int
                f"max_cycles must be an integer from 1 to 2147483647, got "
                f"{self.max_cycles!r}"
            )
        biggest = max(self.team_size_left, self.team_size_right)
        s = self.obs_team_slots
        if not _is_int(s) or not (s == 0 or biggest <= s <= MAX_TEAM):
            raise ValueError(
                f"obs_team_slots must be 0 or an integer in {biggest}..11 (the bigger "
                f"team has {biggest} players), got {s!r}"
            )
        from soccer_env.actions import ACTION_KINDS
        from soccer_env.observations import OBSERVATION_KINDS
        from soccer_env.rewards import REWARD_TERMS

        if self.obs_kind not in OBSERVATION_KINDS:
            raise ValueError(
                f"obs_kind must be one of {sorted(OBSERVATION_KINDS)}, got {self.obs_kind!r}"
            )
        if self.action_kind not in ACTION_KINDS:
            raise ValueError(
                f"action_kind must be one of {sorted(ACTION_KINDS)}, got {self.action_kind!r}"
            )
        if not isinstance(self.rewards, Mapping):
            raise ValueError(
                f"rewards must be a table of term = weight, got {self.rewards!r}"
            )
        weights = {}
        for term, w in self.rewards.items():
            if term not in REWARD_TERMS:
                raise ValueError(
                    f"unknown reward term {term!r} (weight {w!r}); terms: {sorted(REWARD_TERMS)}"
                )
            if not _finite(w):
                raise ValueError(f"rewards.{term} must be a finite number, got {w!r}")
            weights[term] = float(w)
        object.__setattr__(self, "rewards", weights)
        if not isinstance(self.server, Mapping):
            raise ValueError(
                f"server must be a table of ServerParams values, got {self.server!r}"
            )
        object.__setattr__(self, "server", dict(self.server))
        p = (
            self.params()
        )  # validates the server values (ValueError names the parameter)
        # the simulator's kick and tackle noise divide by these (a request is filed)
        for name, why in (
            ("ball_decay", "ball_speed_max * ball_decay"),
            ("maxpower", "maxpower"),
        ):
            if getattr(p, name) <= 0.0:
                raise ValueError(
                    f"{name} must be > 0 in the env (kick and tackle noise divide by "
                    f"{why}), got {getattr(p, name)!r}"
                )
        if not isinstance(self.start, StartConfig):
            raise ValueError(f"start must be a StartConfig, got {self.start!r}")
        for side, n in (("left", self.team_size_left), ("right", self.team_size_right)):
            spots = getattr(self.start, side)
            if spots is not None and len(spots) != n:
                raise ValueError(
                    f"start.{side} gives {len(spots)} spots but the {side} team has {n} "
                    f"players (team_size_{side} = {n})"
                )

    # ------------------------------------------------------------------------------------
    def params(self) -> ServerParams:
        """The ServerParams of this configuration (``noise = false`` zeroes the noise)."""
        p = ServerParams(**self.server)
        return p if self.noise else p.noise_off()

    @property
    def goalies(self) -> tuple[int | None, int | None]:
        """Goalie uniform numbers per side, as ``Simulator(goalies=...)`` takes them."""
        left = 1 if self.goalie_left and self.team_size_left else None
        right = 1 if self.goalie_right and self.team_size_right else None
        return (left, right)

    @property
    def team_slots(self) -> int:
        """Player slots per team in the observation."""
        return self.obs_team_slots or max(self.team_size_left, self.team_size_right)

    def replace(self, **overrides: Any) -> EnvConfig:
        """A copy with flat ``overrides`` applied (the keys :func:`make_config` takes)."""
        return _apply(self, overrides, source="override")

    def to_dict(self) -> dict[str, Any]:
        """The configuration as nested plain values (the layout of the TOML files)."""
        env = {
            f.name: getattr(self, f.name)
            for f in dataclasses.fields(self)
            if f.name not in ("rewards", "server", "start")
        }
        start = {
            k: v for k, v in dataclasses.asdict(self.start).items() if v is not None
        }
        return {
            "env": env,
            "server": dict(self.server),
            "rewards": dict(self.rewards),
            "start": start,
        }


@dataclass(frozen=True, slots=True)
class Roster:
    """The fixed roster of a match: agent names and what every part of the env needs.

    Agent ``i`` is simulator player ``i``: ``left_1 … left_N`` then ``right_1 … right_M``.

    Attributes:
        agents: the agent names in player-index order.
        n_left: players of the left team.
        n_right: players of the right team.
        side: (n,) +1 for the left team, −1 for the right.
        goalie: (n,) whether the player is a goalie.
        team_slots: player slots per team in the observation.
    """

    agents: tuple[str, ...]
    n_left: int
    n_right: int
    side: np.ndarray
    goalie: np.ndarray
    team_slots: int

    @classmethod
    def from_config(cls, cfg: EnvConfig) -> Roster:
        nl, nr = cfg.team_size_left, cfg.team_size_right
        agents = tuple(
            [f"left_{u}" for u in range(1, nl + 1)]
            + [f"right_{u}" for u in range(1, nr + 1)]
        )
        side = np.array([1] * nl + [-1] * nr, dtype=np.int64)
        goalie = np.zeros(nl + nr, dtype=bool)
        gl, gr = cfg.goalies
        if gl is not None:
            goalie[gl - 1] = True
        if gr is not None:
            goalie[nl + gr - 1] = True
        side.setflags(write=False)
        goalie.setflags(write=False)
        return cls(agents, nl, nr, side, goalie, cfg.team_slots)

    @property
    def n(self) -> int:
        """Number of agents (= players)."""
        return len(self.agents)


ENV_KEYS = tuple(f.name for f in dataclasses.fields(EnvConfig) if f.name not in TABLES)
SHORTHANDS = ("team_size", "goalies")
START_KEYS = tuple(f.name for f in dataclasses.fields(StartConfig))


def _apply(cfg: EnvConfig, values: Mapping[str, Any], *, source: str) -> EnvConfig:
    """Apply flat keys (env fields, shorthands, ServerParams names, the three tables)."""
    env: dict[str, Any] = {}
    server = dict(cfg.server)
    rewards = dict(cfg.rewards)
    start = dataclasses.asdict(cfg.start)
    server_names = set(ServerParams.names())
    for key, value in values.items():
        if key == "team_size":
            if not _is_int(value) or not 1 <= value <= MAX_TEAM:
                raise ValueError(
                    f"team_size must be an integer in 1..11, got {value!r}"
                )
            env["team_size_left"] = env["team_size_right"] = value
        elif key == "goalies":
            if not isinstance(value, bool):
                raise ValueError(f"goalies must be true or false, got {value!r}")
            env["goalie_left"] = env["goalie_right"] = value
        elif key in ENV_KEYS:
            env[key] = value
        elif key in server_names:
            server[key] = value
        elif key in ("server", "rewards", "start"):
            if not isinstance(value, Mapping):
                raise ValueError(f"{key} must be a table/mapping, got {value!r}")
            if key == "server":
                server.update(value)
            elif key == "rewards":
                rewards.update(value)
            else:
                for k, v in value.items():
                    if k not in START_KEYS:
                        raise ValueError(
                            f"unknown start key {k!r} (value {v!r}); keys: {list(START_KEYS)}"
                        )
                    start[k] = v
        else:
            raise ValueError(
                f"unknown config key {key!r} (value {value!r}, from {source}); keys are the "
                f"EnvConfig fields {list(ENV_KEYS)}, {list(SHORTHANDS)}, the tables "
                f"'server', 'rewards', 'start', or any ServerParams name"
            )
    # explicit per-side keys win over the shorthands given in the same layer
    for key in ("team_size_left", "team_size_right", "goalie_left", "goalie_right"):
        if key in values:
            env[key] = values[key]
    return dataclasses.replace(
        cfg, **env, server=server, rewards=rewards, start=StartConfig(**start)
    )


def load_toml(path: str | Path) -> dict[str, Any]:
    """The tables of a TOML file; a missing, unreadable or malformed file raises
    ``ValueError`` naming the file (every config file of the project is read here)."""
    path = Path(path)
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except tomllib.TOMLDecodeError as e:
        raise ValueError(
            f"{path}: not valid TOML ({' '.join(str(e).split())})"
        ) from None
    except UnicodeDecodeError as e:
        raise ValueError(f"{path}: not valid TOML (not UTF-8: {e.reason})") from None
    except OSError as e:
        raise ValueError(f"{path}: cannot read the file ({e.strerror or e})") from None


def read_toml(path: str | Path) -> dict[str, Any]:
    """Read a config file into flat override keys (``ValueError`` for a bad layout)."""
    path = Path(path)
    data = load_toml(path)
    flat: dict[str, Any] = {}
    for key, value in data.items():
        if key == "env":
            if not isinstance(value, Mapping):
                raise ValueError(f"{path}: [env] must be a table, got {value!r}")
            flat.update(value)
        elif key in ("server", "rewards", "start"):
            if not isinstance(value, Mapping):
                raise ValueError(f"{path}: [{key}] must be a table, got {value!r}")
            flat[key] = dict(value)
        else:
            flat[key] = value
    return flat


def match_cycles(cfg: EnvConfig) -> int:
    """The length of a match of ``cfg`` in server cycles (the clock), as far as it is
    known before the kick-off: the normal time (``half_time`` cycles × ``nr_normal_halfs``)
    when the referee runs the clock, capped by ``max_cycles`` (steps, and the clock never
    runs faster than the steps); ``max_cycles`` alone without a clock. Extra time and an
    early end (``end_on_goal``, golden goal) are not foreseen."""
    if cfg.referee:
        p = cfg.params()
        if p.half_time_cycles > 0 and p.nr_normal_halfs > 0:
            return min(cfg.max_cycles, p.half_time_cycles * p.nr_normal_halfs)
    return cfg.max_cycles


def make_config(scenario: str | Path | None = None, /, **overrides: Any) -> EnvConfig:
    """The configuration of ``scenario`` (a name in ``configs/scenarios`` or a TOML path)
    with ``overrides`` applied (a ``scenario=`` override only relabels the result).

    Raises:
        ValueError: an unknown scenario, key or a bad value (the message names it).
    """
    cfg = EnvConfig()
    if scenario is not None:
        from soccer_env.scenarios import scenario_path

        path = scenario_path(scenario)
        values = read_toml(path)
        values.setdefault("scenario", Path(path).stem)
        try:
            cfg = _apply(cfg, values, source=str(path))
        except ValueError as e:
            raise ValueError(f"{path}: {e}") from e
    return _apply(cfg, overrides, source="override") if overrides else cfg


__all__ = [
    "ENV_KEYS",
    "EnvConfig",
    "Roster",
    "StartConfig",
    "load_toml",
    "make_config",
    "match_cycles",
    "read_toml",
]
