"""The server's play modes as a type: :class:`PlayMode`, and the sides they name.

``PlayMode`` is a string enum: each member *is* its server name (``PlayMode.PLAY_ON ==
"play_on"``, ``str()``, f-strings and JSON give the name), so game logs, the command
language (``(change_mode free_kick_l)``) and referee messages keep their text, while code
names a mode by attribute — a misspelt one is an ``AttributeError``, an unknown name
given as text a ``ValueError`` (:meth:`PlayMode.parse`). The simulator holds its mode
as a member.

A mode that exists once per side (``free_kick_l``, ``free_kick_r``) is also a
:class:`SidedMode` pair: ``FREE_KICK.of(side)`` is the side's mode, ``mode in
FREE_KICK`` tests for either, ``mode.side`` says whose it is. Sides are the server's:
``LEFT`` (+1, attacking +x), ``RIGHT`` (−1), ``NEUTRAL`` (0).
"""

from __future__ import annotations

from enum import Enum
from typing import NamedTuple

LEFT, NEUTRAL, RIGHT = 1, 0, -1


class PlayMode(str, Enum):
    """The play modes of rcssserver 19 (``PlayModeString``), in the server's order.

    A ``str`` mix-in whose ``str()`` and ``format()`` give the server's text (what Python
    3.11's ``StrEnum`` does, written out so that Python 3.10 has it too).

    Attributes:
        side: the side the mode names: ``LEFT`` for ``*_l``, ``RIGHT`` for ``*_r``, else
            ``NEUTRAL``.
    """

    side: int

    def __str__(self) -> str:
        return str.__str__(self)

    def __format__(self, format_spec: str) -> str:
        return str.__format__(self, format_spec)

    BEFORE_KICK_OFF = "before_kick_off"
    TIME_OVER = "time_over"
    PLAY_ON = "play_on"
    KICK_OFF_L = "kick_off_l"
    KICK_OFF_R = "kick_off_r"
    KICK_IN_L = "kick_in_l"
    KICK_IN_R = "kick_in_r"
    FREE_KICK_L = "free_kick_l"
    FREE_KICK_R = "free_kick_r"
    CORNER_KICK_L = "corner_kick_l"
    CORNER_KICK_R = "corner_kick_r"
    GOAL_KICK_L = "goal_kick_l"
    GOAL_KICK_R = "goal_kick_r"
    GOAL_L = "goal_l"
    GOAL_R = "goal_r"
    DROP_BALL = "drop_ball"
    OFFSIDE_L = "offside_l"
    OFFSIDE_R = "offside_r"
    PENALTY_KICK_L = "penalty_kick_l"
    PENALTY_KICK_R = "penalty_kick_r"
    FIRST_HALF_OVER = "first_half_over"
    PAUSE = "pause"
    HUMAN_JUDGE = "human_judge"
    FOUL_CHARGE_L = "foul_charge_l"
    FOUL_CHARGE_R = "foul_charge_r"
    FOUL_PUSH_L = "foul_push_l"
    FOUL_PUSH_R = "foul_push_r"
    FOUL_MULTIPLE_ATTACK_L = "foul_multiple_attack_l"
    FOUL_MULTIPLE_ATTACK_R = "foul_multiple_attack_r"
    FOUL_BALLOUT_L = "foul_ballout_l"
    FOUL_BALLOUT_R = "foul_ballout_r"
    BACK_PASS_L = "back_pass_l"
    BACK_PASS_R = "back_pass_r"
    FREE_KICK_FAULT_L = "free_kick_fault_l"
    FREE_KICK_FAULT_R = "free_kick_fault_r"
    CATCH_FAULT_L = "catch_fault_l"
    CATCH_FAULT_R = "catch_fault_r"
    INDIRECT_FREE_KICK_L = "indirect_free_kick_l"
    INDIRECT_FREE_KICK_R = "indirect_free_kick_r"
    PENALTY_SETUP_L = "penalty_setup_l"
    PENALTY_SETUP_R = "penalty_setup_r"
    PENALTY_READY_L = "penalty_ready_l"
    PENALTY_READY_R = "penalty_ready_r"
    PENALTY_TAKEN_L = "penalty_taken_l"
    PENALTY_TAKEN_R = "penalty_taken_r"
    PENALTY_MISS_L = "penalty_miss_l"
    PENALTY_MISS_R = "penalty_miss_r"
    PENALTY_SCORE_L = "penalty_score_l"
    PENALTY_SCORE_R = "penalty_score_r"
    ILLEGAL_DEFENSE_L = "illegal_defense_l"
    ILLEGAL_DEFENSE_R = "illegal_defense_r"
    PENALTY_ONFIELD_L = "penalty_onfield_l"
    PENALTY_ONFIELD_R = "penalty_onfield_r"
    PENALTY_FOUL_L = "penalty_foul_l"
    PENALTY_FOUL_R = "penalty_foul_r"
    GOALIE_CATCH_BALL_L = "goalie_catch_ball_l"
    GOALIE_CATCH_BALL_R = "goalie_catch_ball_r"

    @classmethod
    def parse(cls, name: str) -> PlayMode:
        """The mode named ``name`` (a member or the server's text).

        Raises:
            ValueError: ``name`` is no play mode (the message lists them).
        """
        try:
            return cls(name)
        except ValueError:
            raise ValueError(
                f"unknown play mode {name!r}; the server's are: {', '.join(cls)}"
            ) from None


# ``side`` is a plain attribute, not a property: it is read every cycle and must be cheap
for _mode in PlayMode:
    object.__setattr__(
        _mode,
        "side",
        LEFT if _mode.endswith("_l") else RIGHT if _mode.endswith("_r") else NEUTRAL,
    )
del _mode

#: the modes of no side as module constants, which code read every cycle compares with
#: (an enum attribute lookup such as ``PlayMode.PLAY_ON`` costs about 0.3 µs in Python
#: 3.11, a module constant a tenth of that)
BEFORE_KICK_OFF = PlayMode.BEFORE_KICK_OFF
TIME_OVER = PlayMode.TIME_OVER
PLAY_ON = PlayMode.PLAY_ON
DROP_BALL = PlayMode.DROP_BALL
FIRST_HALF_OVER = PlayMode.FIRST_HALF_OVER
PAUSE = PlayMode.PAUSE
HUMAN_JUDGE = PlayMode.HUMAN_JUDGE


class SidedMode(NamedTuple):
    """A play mode of each side: ``(left, right)``; ``mode in pair`` tests for either."""

    left: PlayMode
    right: PlayMode

    def of(self, side: int) -> PlayMode:
        """The mode of ``side`` (``LEFT``: the left one; otherwise the right one)."""
        return self.left if side == LEFT else self.right


KICK_OFF = SidedMode(PlayMode.KICK_OFF_L, PlayMode.KICK_OFF_R)
KICK_IN = SidedMode(PlayMode.KICK_IN_L, PlayMode.KICK_IN_R)
FREE_KICK = SidedMode(PlayMode.FREE_KICK_L, PlayMode.FREE_KICK_R)
CORNER_KICK = SidedMode(PlayMode.CORNER_KICK_L, PlayMode.CORNER_KICK_R)
GOAL_KICK = SidedMode(PlayMode.GOAL_KICK_L, PlayMode.GOAL_KICK_R)
GOAL = SidedMode(PlayMode.GOAL_L, PlayMode.GOAL_R)
OFFSIDE = SidedMode(PlayMode.OFFSIDE_L, PlayMode.OFFSIDE_R)
PENALTY_KICK = SidedMode(PlayMode.PENALTY_KICK_L, PlayMode.PENALTY_KICK_R)
FOUL_CHARGE = SidedMode(PlayMode.FOUL_CHARGE_L, PlayMode.FOUL_CHARGE_R)
FOUL_PUSH = SidedMode(PlayMode.FOUL_PUSH_L, PlayMode.FOUL_PUSH_R)
FOUL_MULTIPLE_ATTACK = SidedMode(
    PlayMode.FOUL_MULTIPLE_ATTACK_L, PlayMode.FOUL_MULTIPLE_ATTACK_R
)
FOUL_BALLOUT = SidedMode(PlayMode.FOUL_BALLOUT_L, PlayMode.FOUL_BALLOUT_R)
BACK_PASS = SidedMode(PlayMode.BACK_PASS_L, PlayMode.BACK_PASS_R)
FREE_KICK_FAULT = SidedMode(PlayMode.FREE_KICK_FAULT_L, PlayMode.FREE_KICK_FAULT_R)
CATCH_FAULT = SidedMode(PlayMode.CATCH_FAULT_L, PlayMode.CATCH_FAULT_R)
INDIRECT_FREE_KICK = SidedMode(
    PlayMode.INDIRECT_FREE_KICK_L, PlayMode.INDIRECT_FREE_KICK_R
)
PENALTY_SETUP = SidedMode(PlayMode.PENALTY_SETUP_L, PlayMode.PENALTY_SETUP_R)
PENALTY_READY = SidedMode(PlayMode.PENALTY_READY_L, PlayMode.PENALTY_READY_R)
PENALTY_TAKEN = SidedMode(PlayMode.PENALTY_TAKEN_L, PlayMode.PENALTY_TAKEN_R)
PENALTY_MISS = SidedMode(PlayMode.PENALTY_MISS_L, PlayMode.PENALTY_MISS_R)
PENALTY_SCORE = SidedMode(PlayMode.PENALTY_SCORE_L, PlayMode.PENALTY_SCORE_R)
ILLEGAL_DEFENSE = SidedMode(PlayMode.ILLEGAL_DEFENSE_L, PlayMode.ILLEGAL_DEFENSE_R)
PENALTY_ONFIELD = SidedMode(PlayMode.PENALTY_ONFIELD_L, PlayMode.PENALTY_ONFIELD_R)
PENALTY_FOUL = SidedMode(PlayMode.PENALTY_FOUL_L, PlayMode.PENALTY_FOUL_R)
GOALIE_CATCH_BALL = SidedMode(
    PlayMode.GOALIE_CATCH_BALL_L, PlayMode.GOALIE_CATCH_BALL_R
)

#: every penalty shoot-out mode (``penalty_*``: the goalie may catch in them)
PENALTY_MODES: frozenset[PlayMode] = frozenset(
    m for m in PlayMode if m.startswith("penalty_")
)

__all__ = [
    "BEFORE_KICK_OFF",
    "DROP_BALL",
    "FIRST_HALF_OVER",
    "HUMAN_JUDGE",
    "PAUSE",
    "PLAY_ON",
    "TIME_OVER",
    "LEFT",
    "NEUTRAL",
    "PENALTY_MODES",
    "RIGHT",
    "PlayMode",
    "SidedMode",
    "KICK_OFF",
    "KICK_IN",
    "FREE_KICK",
    "CORNER_KICK",
    "GOAL_KICK",
    "GOAL",
    "OFFSIDE",
    "PENALTY_KICK",
    "FOUL_CHARGE",
    "FOUL_PUSH",
    "FOUL_MULTIPLE_ATTACK",
    "FOUL_BALLOUT",
    "BACK_PASS",
    "FREE_KICK_FAULT",
    "CATCH_FAULT",
    "INDIRECT_FREE_KICK",
    "PENALTY_SETUP",
    "PENALTY_READY",
    "PENALTY_TAKEN",
    "PENALTY_MISS",
    "PENALTY_SCORE",
    "ILLEGAL_DEFENSE",
    "PENALTY_ONFIELD",
    "PENALTY_FOUL",
    "GOALIE_CATCH_BALL",
]
