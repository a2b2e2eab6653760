"""Action kinds: how an agent's action becomes one of the server's main commands.

Both kinds map every agent's action to ``Simulator.act(kind, arg0, arg1)``, one call per
step for all players. Directions are relative to the player's body, as in the server's
``dash``/``kick``/``turn``/``tackle``/``catch``, so the right team's actions need no
mirroring: an action means the same thing in the team's own (mirrored) frame that its
observation shows. Values beyond the server's ranges are clipped as the server clips
them. An agent left out of the action dict (or given ``None``) does nothing that cycle.

Kind ``"commands"`` (:class:`CommandsAction`): ``Box(-1, 1, (13,), float32)``::

    index  meaning                 maps [-1, 1] onto (server units, default params)
    0      score: no-op            the largest of 0..5 picks the command
    1      score: dash             (ties go to the lowest index)
    2      score: turn
    3      score: kick
    4      score: tackle
    5      score: catch            (a no-op for field players)
    6      dash power              [max(0, min_dash_power), max_dash_power] = [0, 100]
    7      dash direction          [min_dash_angle, max_dash_angle]         = [-180, 180]
    8      turn moment             [minmoment, maxmoment]                   = [-180, 180]
    9      kick power              [max(0, minpower), maxpower]             = [0, 100]
    10     kick direction          [minmoment, maxmoment]                   = [-180, 180]
    11     tackle direction        [minmoment, maxmoment]                   = [-180, 180]
    12     catch direction         [min_catch_angle, max_catch_angle]       = [-90, 90]

Arguments outside [-1, 1] are clipped to it, which is the server's own clip at the range
ends. :meth:`CommandsAction.encode` / :meth:`CommandsAction.decode` convert to and from
the typed commands of :mod:`soccer_env.commands` (``Dash``, ``Turn``, ``Kick``,
``Tackle``, ``Catch``; ``None`` is the no-op).

Kind ``"discrete"`` (:class:`DiscreteAction`): ``Discrete(56)`` over the fixed table
:data:`DISCRETE_TABLE` (ids are stable: entries are only ever appended)::

    0        no-op
    1..16    dash, power in (50, 100) × direction in (0, 45, 90, 135, 180, -135, -90, -45)
    17..23   turn, moment in (-90, -45, -15, 15, 45, 90, 180)
    24..53   kick, power in (30, 60, 100) × direction in
             (0, 30, -30, 60, -60, 90, -90, 135, -135, 180)
    54       tackle, direction 0
    55       catch, direction 0 (a no-op for field players)

An action kind is a class registered in :data:`ACTION_KINDS` (see :func:`register`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar, Protocol

import gymnasium
import numpy as np

from soccer_env import commands
from soccer_env import obs_kernels
from soccer_env.config import Roster
from soccer_env.params import ServerParams
from soccer_env.simulator import CATCH, DASH, KICK, NOOP, TACKLE, TURN

ACTION_KINDS: dict[str, type] = {}


def register(name: str):
    """Class decorator: make an action kind available as ``action_kind=name``."""

    def deco(cls: type) -> type:
        cls.name = name  # type: ignore[attr-defined]  # the registry tag, set on any class
        ACTION_KINDS[name] = cls
        return cls

    return deco


class ActionKind(Protocol):
    """What the env needs of an action kind."""

    name: ClassVar[str]
    space: gymnasium.spaces.Space

    def __init__(self, roster: Roster, params: ServerParams) -> None: ...
    def new_buffer(self) -> np.ndarray: ...
    def fill(self, actions: Mapping[str, Any], buf: np.ndarray) -> None: ...
    def to_sim(
        self, buf: np.ndarray, kind: np.ndarray, a0: np.ndarray, a1: np.ndarray
    ) -> None: ...
    def encode(self, cmd: commands.PlayerCommand | None) -> Any: ...
    def decode(self, action: Any) -> commands.PlayerCommand | None: ...


def _unknown_agent(agent: Any, roster: Roster) -> ValueError:
    return ValueError(
        f"unknown agent {agent!r} in the actions (agents: {list(roster.agents)})"
    )


# --- "commands" ---------------------------------------------------------------------------
SELECT = ("noop", "dash", "turn", "kick", "tackle", "catch")
ARGS = (
    "dash_power",
    "dash_direction",
    "turn_moment",
    "kick_power",
    "kick_direction",
    "tackle_direction",
    "catch_direction",
)
COMMANDS_LAYOUT = SELECT + ARGS
_SELECT_KIND = np.array([NOOP, DASH, TURN, KICK, TACKLE, CATCH], dtype=np.int64)


def argument_ranges(params: ServerParams) -> tuple[np.ndarray, np.ndarray]:
    """Server-unit ranges ``(lo, hi)`` that arguments −1 … +1 map onto (order: ARGS)."""
    p = params
    lo = [max(0.0, p.min_dash_power), p.min_dash_angle, p.minmoment, max(0.0, p.minpower),
          p.minmoment, p.minmoment, p.min_catch_angle]  # fmt: skip
    hi = [p.max_dash_power, p.max_dash_angle, p.maxmoment, p.maxpower, p.maxmoment,
          p.maxmoment, p.max_catch_angle]  # fmt: skip
    return np.array(lo, dtype=np.float64), np.array(hi, dtype=np.float64)


@register("commands")
class CommandsAction:
    """Kind ``"commands"``: a score per command and its arguments (module docs)."""

    name: ClassVar[str]

    def __init__(self, roster: Roster, params: ServerParams) -> None:
        self.roster = roster
        self.space = gymnasium.spaces.Box(
            -1.0, 1.0, (len(COMMANDS_LAYOUT),), np.float32
        )
        self.lo, self.hi = argument_ranges(params)
        self._shape = (len(COMMANDS_LAYOUT),)
        self._noop = self.encode(None).astype(np.float64)
        self._index = {a: i for i, a in enumerate(roster.agents)}
        self._agents = list(roster.agents)
        self._agent_set = self._index.keys()
        self._goalie = np.ascontiguousarray(roster.goalie)

    def new_buffer(self) -> np.ndarray:
        """A per-step buffer, (n_agents, 13) float64."""
        return np.zeros((self.roster.n, len(COMMANDS_LAYOUT)))

    def fill(self, actions: Mapping[str, Any], buf: np.ndarray) -> None:
        """Copy ``actions`` into ``buf`` (missing agents and ``None``: no-op); NaN and
        infinity are caught by :meth:`to_sim`.

        Raises:
            ValueError: an unknown agent, a wrong shape or a non-number (the message
                names the agent).
        """
        if actions.keys() == self._agent_set:  # everybody acted: one conversion for all
            try:
                arr = np.array(list(actions.values()))
            except (TypeError, ValueError):
                arr = None
            if arr is not None and arr.shape == buf.shape and arr.dtype.kind in "biuf":
                if list(actions) == self._agents:
                    buf[:] = arr
                else:
                    buf[[self._index[a] for a in actions]] = arr
                return
        buf[:] = self._noop
        index, shape = self._index, self._shape
        for agent, a in actions.items():
            i = index.get(agent)
            if i is None:
                raise _unknown_agent(agent, self.roster)
            if a is None:
                continue
            if type(a) is not np.ndarray or a.shape != shape or a.dtype.kind != "f":
                a = self._coerce(agent, a)
            buf[i] = a

    def _coerce(self, agent: str, a: Any) -> np.ndarray:
        try:
            arr = np.asarray(a)
            if arr.dtype.kind not in "biuf":
                raise TypeError(f"dtype {arr.dtype}")
            arr = arr.astype(np.float64)
        except (TypeError, ValueError) as e:
            raise ValueError(
                f"action for agent {agent!r} must be {self._shape[0]} numbers, got {a!r} ({e})"
            ) from e
        if arr.shape != self._shape:
            raise ValueError(
                f"action for agent {agent!r} must have shape {self._shape}, got shape "
                f"{arr.shape}: {a!r}"
            )
        return arr

    def to_sim(
        self, buf: np.ndarray, kind: np.ndarray, a0: np.ndarray, a1: np.ndarray
    ) -> None:
        """Fill the ``Simulator.act`` arrays from a filled buffer.

        Raises:
            ValueError: a NaN or infinity in an agent's action (the message names it).
        """
        bad = obs_kernels.commands_to_sim(
            buf, self._goalie, self.lo, self.hi, len(SELECT), _SELECT_KIND, kind, a0, a1
        )
        if bad >= 0:
            raise ValueError(
                f"action for agent {self.roster.agents[bad]!r} is not finite: "
                f"{buf[bad].tolist()} (NaN and infinity are refused; out-of-range values "
                f"are clipped)"
            )

    # -- typed commands --------------------------------------------------------------------
    def encode(self, cmd: commands.PlayerCommand | None) -> np.ndarray:
        """The action (float32, in the space) that gives ``cmd`` (``None``: the no-op).

        Values beyond the server's ranges are clipped, as the server would clip them.

        Raises:
            ValueError: a command this kind cannot express (``turn_neck``, ``move``, a
                per-leg dash, a foul tackle).
        """
        a = np.zeros(len(COMMANDS_LAYOUT), dtype=np.float64)
        a[: len(SELECT)] = -1.0
        if cmd is None:
            a[0] = 1.0
            return a.astype(np.float32)
        args: tuple[tuple[int, float], ...]
        if isinstance(cmd, commands.Dash):
            sel, args = 1, ((0, cmd.power), (1, cmd.direction))
        elif isinstance(cmd, commands.Turn):
            sel, args = 2, ((2, cmd.moment),)
        elif isinstance(cmd, commands.Kick):
            sel, args = 3, ((3, cmd.power), (4, cmd.direction))
        elif isinstance(cmd, commands.Tackle):
            if cmd.foul:
                raise ValueError(
                    f"the 'commands' action kind has no foul tackle: {cmd}"
                )
            sel, args = 4, ((5, cmd.direction),)
        elif isinstance(cmd, commands.Catch):
            sel, args = 5, ((6, cmd.direction),)
        else:
            raise ValueError(f"the 'commands' action kind cannot express {cmd!r}")
        a[sel] = 1.0
        for k, value in args:
            lo, hi = self.lo[k], self.hi[k]
            v = 0.0 if hi == lo else 2.0 * (value - lo) / (hi - lo) - 1.0
            a[len(SELECT) + k] = min(max(v, -1.0), 1.0)
        return a.astype(np.float32)

    def decode(self, action: Any) -> commands.PlayerCommand | None:
        """The typed command an action gives (``None`` for the no-op), in server units.

        A ``Catch`` is returned for any agent; for a field player the env makes it a
        no-op, as the server ignores a field player's catch.
        """
        a = self._coerce("(decode)", action)
        kind, a0, a1 = np.zeros(1, np.int64), np.zeros(1), np.zeros(1)
        bad = obs_kernels.commands_to_sim(
            a[None, :],
            np.ones(1, dtype=bool),
            self.lo,
            self.hi,
            len(SELECT),
            _SELECT_KIND,
            kind,
            a0,
            a1,
        )
        if bad >= 0:
            raise ValueError(f"action is not finite: {action!r}")
        return _typed(int(kind[0]), float(a0[0]), float(a1[0]))


def _typed(kind: int, a0: float, a1: float) -> commands.PlayerCommand | None:
    if kind == NOOP:
        return None
    if kind == DASH:
        return commands.Dash(a0, a1)
    if kind == TURN:
        return commands.Turn(a0)
    if kind == KICK:
        return commands.Kick(a0, a1)
    if kind == TACKLE:
        return commands.Tackle(a0)
    return commands.Catch(a0)


# --- "discrete" ---------------------------------------------------------------------------
def _table() -> tuple[tuple[int, float, float], ...]:
    t: list[tuple[int, float, float]] = [(NOOP, 0.0, 0.0)]
    t += [(DASH, p, d) for p in (50.0, 100.0)
          for d in (0.0, 45.0, 90.0, 135.0, 180.0, -135.0, -90.0, -45.0)]  # fmt: skip
    t += [(TURN, m, 0.0) for m in (-90.0, -45.0, -15.0, 15.0, 45.0, 90.0, 180.0)]
    t += [(KICK, p, d) for p in (30.0, 60.0, 100.0)
          for d in (0.0, 30.0, -30.0, 60.0, -60.0, 90.0, -90.0, 135.0, -135.0, 180.0)]  # fmt: skip
    t += [(TACKLE, 0.0, 0.0), (CATCH, 0.0, 0.0)]
    return tuple(t)


#: (Simulator.act kind, arg0, arg1) of every discrete action id; append-only.
DISCRETE_TABLE: tuple[tuple[int, float, float], ...] = _table()


@register("discrete")
class DiscreteAction:
    """Kind ``"discrete"``: one id of :data:`DISCRETE_TABLE` per agent."""

    name: ClassVar[str]

    def __init__(self, roster: Roster, params: ServerParams) -> None:
        self.roster = roster
        self.space: gymnasium.spaces.Discrete = gymnasium.spaces.Discrete(
            len(DISCRETE_TABLE)
        )
        self.t_kind = np.array([e[0] for e in DISCRETE_TABLE], dtype=np.int64)
        self.t_a0 = np.array([e[1] for e in DISCRETE_TABLE])
        self.t_a1 = np.array([e[2] for e in DISCRETE_TABLE])
        self._index = {a: i for i, a in enumerate(roster.agents)}
        self._goalie = np.ascontiguousarray(roster.goalie)
        self._n = len(DISCRETE_TABLE)

    def new_buffer(self) -> np.ndarray:
        """A per-step buffer, (n_agents,) int64."""
        return np.zeros(self.roster.n, dtype=np.int64)

    def fill(self, actions: Mapping[str, Any], buf: np.ndarray) -> None:
        """Validate ``actions`` into ``buf`` (missing agents and ``None``: no-op, id 0).

        Raises:
            ValueError: an unknown agent, a non-integer or an id outside 0..55 (the
                message names the agent).
        """
        buf[:] = 0
        index = self._index
        for agent, a in actions.items():
            i = index.get(agent)
            if i is None:
                raise _unknown_agent(agent, self.roster)
            if a is not None:
                buf[i] = self._check_id(agent, a)

    def _check_id(self, agent: str, a: Any) -> int:
        n = self._n
        if isinstance(a, np.ndarray) and a.shape == () and a.dtype.kind in "iu":
            a = a.item()
        if isinstance(a, bool) or not isinstance(a, (int, np.integer)):
            raise ValueError(
                f"action for agent {agent!r} must be an integer id in 0..{n - 1}, got {a!r}"
            )
        if not 0 <= a < n:
            raise ValueError(
                f"action for agent {agent!r} must be an id in 0..{n - 1}, got {a!r}"
            )
        return int(a)

    def to_sim(
        self, buf: np.ndarray, kind: np.ndarray, a0: np.ndarray, a1: np.ndarray
    ) -> None:
        """Fill the ``Simulator.act`` arrays from a validated buffer."""
        obs_kernels.table_to_sim(
            buf,
            self._goalie,
            self.t_kind,
            self.t_a0,
            self.t_a1,
            CATCH,
            NOOP,
            kind,
            a0,
            a1,
        )

    def encode(self, cmd: commands.PlayerCommand | None) -> int:
        """The id of ``cmd`` in the table (``None``: 0, the no-op).

        Raises:
            ValueError: if the table has no such command.
        """
        if cmd is None:
            return 0
        for i, entry in enumerate(DISCRETE_TABLE):
            if _typed(*entry) == cmd:
                return i
        raise ValueError(f"the 'discrete' action table has no {cmd!r}")

    def decode(self, action: Any) -> commands.PlayerCommand | None:
        """The typed command of id ``action`` (``None`` for the no-op)."""
        return _typed(*DISCRETE_TABLE[self._check_id("(decode)", action)])


__all__ = [
    "ACTION_KINDS",
    "ARGS",
    "COMMANDS_LAYOUT",
    "DISCRETE_TABLE",
    "SELECT",
    "ActionKind",
    "CommandsAction",
    "DiscreteAction",
    "argument_ranges",
    "register",
]
