"""The action kinds with the senses: ``turn_neck`` and ``change_view`` beside the main command.

With ``obs_kind="see"`` the env builds its ``"commands"`` / ``"discrete"`` action kind
from this module: the same layout as :mod:`soccer_env.actions` with the sensor commands
appended (the kinds without senses keep their spaces, so trained policies stay valid).

``"commands"``: ``Box(-1, 1, (18,))`` = the 13 values of the plain kind, then::

    13     turn_neck moment        [minneckmoment, maxneckmoment] = [-180, 180]
                                   (sent every cycle, beside the main command; 0: none)
    14     score: keep the view    the largest of 14..17 picks the view width
    15     score: narrow           (60°, a see every cycle)
    16     score: normal           (120°, every 2nd cycle)
    17     score: wide             (180°, every 3rd cycle)

``"discrete"``: ``Discrete(63)`` = the 56 ids of the plain table, then 56..59
``turn_neck`` −90, −30, 30, 90 and 60..62 ``change_view`` narrow, normal, wide (these ids
give no main command that cycle).
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np

from soccer_env import commands
from soccer_env import see_kernels
from soccer_env.actions import (
    COMMANDS_LAYOUT,
    DISCRETE_TABLE,
    CommandsAction,
    DiscreteAction,
)
from soccer_env.config import Roster
from soccer_env.params import ServerParams
from soccer_env.sensors import Senses

N_BASE = len(COMMANDS_LAYOUT)  # 13
NECK = N_BASE
VIEW = N_BASE + 1  # keep, narrow, normal, wide
N_SENSOR = 5
NECK_IDS = (-90.0, -30.0, 30.0, 90.0)
NECK_TABLE = np.array(NECK_IDS)
VIEW_IDS = ("narrow", "normal", "wide")
N_DISCRETE = len(DISCRETE_TABLE) + len(NECK_IDS) + len(VIEW_IDS)


class SensorCommandsAction(CommandsAction):
    """``"commands"`` plus the neck moment and the view width (module docs)."""

    def __init__(self, roster: Roster, params: ServerParams) -> None:
        super().__init__(roster, params)
        n = N_BASE + N_SENSOR
        self.space = gymnasium.spaces.Box(-1.0, 1.0, (n,), np.float32)
        self._shape = (n,)
        self._noop = self.encode(None).astype(np.float64)
        self.neck_lo = float(params.minneckmoment)
        self.neck_hi = float(params.maxneckmoment)
        self._moment = np.zeros(roster.n)
        self._width = np.zeros(roster.n, dtype=np.int64)

    def new_buffer(self) -> np.ndarray:
        """A per-step buffer, (n_agents, 18) float64."""
        return np.zeros((self.roster.n, N_BASE + N_SENSOR))

    def to_senses(self, buf: np.ndarray, senses: Senses) -> None:
        """Give every player its ``turn_neck`` (a non-zero moment) and ``change_view`` (a
        width other than the current one); ``to_sim`` has checked the values are finite."""
        see_kernels.commands_to_senses(
            buf, NECK, VIEW, self.neck_lo, self.neck_hi, self._moment, self._width
        )
        senses.sensor_commands(self._moment, self._width, checked=True)

    def encode(
        self,
        cmd: commands.PlayerCommand | None,
        *,
        neck: float = 0.0,
        view: str | None = None,
    ) -> np.ndarray:
        """The action of a main command plus a neck moment (degrees) and a view width
        (``None``: keep)."""
        a = np.zeros(N_BASE + N_SENSOR, dtype=np.float32)
        a[:N_BASE] = super().encode(cmd)
        lo, hi = getattr(self, "neck_lo", -180.0), getattr(self, "neck_hi", 180.0)
        a[NECK] = (
            np.clip(2.0 * (neck - lo) / (hi - lo) - 1.0, -1.0, 1.0) if hi > lo else 0.0
        )
        a[VIEW : VIEW + 4] = -1.0
        a[VIEW + (0 if view is None else 1 + VIEW_IDS.index(view))] = 1.0
        return a

    def decode(self, action: Any) -> commands.PlayerCommand | None:
        """The main command of an action (the sensor part: :meth:`decode_senses`)."""
        a = self._coerce("(decode)", action)
        return _base(a, self)

    def decode_senses(self, action: Any) -> tuple[float, str | None]:
        """(neck moment in degrees, view width or None for keep) of an action."""
        a = self._coerce("(decode)", action)
        v = float(np.clip(a[NECK], -1.0, 1.0))
        w = int(np.argmax(a[VIEW : VIEW + 4]))
        return self.neck_lo + (v + 1.0) * 0.5 * (self.neck_hi - self.neck_lo), (
            None if w == 0 else VIEW_IDS[w - 1]
        )


def _base(a: np.ndarray, kind: SensorCommandsAction) -> commands.PlayerCommand | None:
    """Decode the 13 main-command values with the plain kind's rules."""
    shape = kind._shape
    kind._shape = (N_BASE,)
    try:
        return CommandsAction.decode(kind, a[:N_BASE])
    finally:
        kind._shape = shape


class SensorDiscreteAction(DiscreteAction):
    """``"discrete"`` plus four neck turns and the three view widths (module docs)."""

    def __init__(self, roster: Roster, params: ServerParams) -> None:
        super().__init__(roster, params)
        n0 = len(DISCRETE_TABLE)
        self.space = gymnasium.spaces.Discrete(N_DISCRETE)
        self._n = N_DISCRETE
        self._base_n = n0
        self._main = np.zeros(roster.n, dtype=np.int64)

    def to_sim(
        self, buf: np.ndarray, kind: np.ndarray, a0: np.ndarray, a1: np.ndarray
    ) -> None:
        """Main commands of the plain ids; the sensor ids give none."""
        np.copyto(self._main, np.where(buf < self._base_n, buf, 0))
        super().to_sim(self._main, kind, a0, a1)

    def to_senses(self, buf: np.ndarray, senses: Senses) -> None:
        """The ``turn_neck`` / ``change_view`` of the sensor ids."""
        k = buf - self._base_n
        if not (k >= 0).any():
            return
        neck = np.where(
            (k >= 0) & (k < len(NECK_IDS)), NECK_TABLE[np.clip(k, 0, 3)], 0.0
        )
        senses.sensor_commands(
            neck, np.where(k >= len(NECK_IDS), k - len(NECK_IDS), -1)
        )

    def encode(self, cmd: Any) -> int:
        """The id of a main command, a ``TurnNeck`` of the table or a view width name."""
        if isinstance(cmd, commands.TurnNeck) and cmd.moment in NECK_IDS:
            return self._base_n + NECK_IDS.index(cmd.moment)
        if isinstance(cmd, str) and cmd in VIEW_IDS:
            return self._base_n + len(NECK_IDS) + VIEW_IDS.index(cmd)
        return super().encode(cmd)

    def decode(self, action: Any) -> Any:
        """A main command, a ``TurnNeck`` or a view width name (``None``: the no-op)."""
        k = self._check_id("(decode)", action)
        if k < self._base_n:
            return super().decode(k)
        k -= self._base_n
        return (
            commands.TurnNeck(NECK_IDS[k])
            if k < len(NECK_IDS)
            else VIEW_IDS[k - len(NECK_IDS)]
        )


#: The action kinds the env uses with ``obs_kind="see"``.
SENSOR_ACTION_KINDS: dict[str, type] = {
    "commands": SensorCommandsAction,
    "discrete": SensorDiscreteAction,
}

__all__ = ["SENSOR_ACTION_KINDS", "SensorCommandsAction", "SensorDiscreteAction"]
