"""The per-match objects of the batched env, with their scalars in the batch's arrays.

The batched env (:mod:`soccer_env.vector_env`) keeps each match's env, simulator and
referee as the single env builds them, so that a match in which something happens is
run by the single env's own code. The scalars that the compiled common cycle reads and
writes (the play mode, the clock, the ball holder, the counters of the referees that act
in every play_on cycle, the env's step count and possession, the score) live in rows of
batch-wide tables instead: :func:`attach_sim`, :func:`attach_referee` and
:func:`attach_env` give the objects subclasses whose attributes of those names are
properties over their match's row. Python code reads and writes them as before; the
kernels see them as columns, so neither side has to copy anything to the other.

Columns of the integer table (``ints[m]``): :data:`MODE` (the play mode's code,
``observations.MODE_CODE``), :data:`HOLDER`, :data:`TIME`, :data:`STOPPAGE`,
:data:`CYCLE` (the simulator's), :data:`ENV_CYCLE` (the env's steps; the match view's
``cycle`` too), :data:`POSSESSION`, :data:`HALF_COUNT` (``TimeRef.half_time_count``),
:data:`STUCK_COUNT` (``BallStuckRef.counter``), :data:`KICK_OFF_SIDE`
(``Referee.kick_off_side``), :data:`KICK_TIMER` (``FreeKickRef.timer``),
:data:`AFTER_GOAL_TIME` (``TouchRef.after_goal_time``), :data:`FAULT_TIME`
(``FreeKickRef.after_fault_time``). Of the float table (``flts[m]``):
:data:`STUCK_X`, :data:`STUCK_Y` (``BallStuckRef.last``), :data:`PREV_X`, :data:`PREV_Y`
(``TouchRef.prev_ball``). ``score[m]`` is ``Referee.score`` and ``touched[m]`` is
``CatchRef.touched`` (both mutable in place, as the lists they replace).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from soccer_env.observations import MODE_CODE, MatchView

__all__ = [
    "AFTER_GOAL_TIME",
    "CYCLE",
    "ENV_CYCLE",
    "FAULT_TIME",
    "HALF_COUNT",
    "HOLDER",
    "KICK_OFF_SIDE",
    "KICK_TIMER",
    "MODE",
    "MODE_NAMES",
    "N_FLOATS",
    "N_INTS",
    "POSSESSION",
    "PREV_X",
    "PREV_Y",
    "STOPPAGE",
    "STUCK_COUNT",
    "STUCK_X",
    "STUCK_Y",
    "TIME",
    "attach_env",
    "attach_referee",
    "attach_sim",
]

(
    MODE,
    HOLDER,
    TIME,
    STOPPAGE,
    CYCLE,
    ENV_CYCLE,
    POSSESSION,
    HALF_COUNT,
    STUCK_COUNT,
    KICK_OFF_SIDE,
    KICK_TIMER,
    AFTER_GOAL_TIME,
    FAULT_TIME,
) = range(13)
N_INTS = 13
STUCK_X, STUCK_Y, PREV_X, PREV_Y = range(4)
N_FLOATS = 4

#: play-mode names by code (``MODE_NAMES[MODE_CODE[m]] == m``)
MODE_NAMES: tuple[str, ...] = tuple(MODE_CODE)


def _int_column(col: int) -> property:
    def get(self: Any) -> int:
        return int(self._vi[col])

    def put(self: Any, value: int) -> None:
        self._vi[col] = value

    return property(get, put, doc=f"column {col} of the batch's integer table")


def _pair_columns(c0: int, c1: int) -> property:
    def get(self: Any) -> tuple[float, float]:
        row = self._vf
        return (float(row[c0]), float(row[c1]))

    def put(self: Any, value: tuple[float, float]) -> None:
        row = self._vf
        row[c0], row[c1] = value

    return property(get, put, doc=f"columns {c0}, {c1} of the batch's float table")


def _row_view(attr: str) -> property:
    """An attribute that is a row of a batch array, changed in place."""

    def get(self: Any) -> np.ndarray:
        return getattr(self, attr)

    def put(self: Any, value: Any) -> None:
        getattr(self, attr)[:] = value

    return property(get, put, doc="a row of a batch array (changed in place)")


def _mode_get(self: Any) -> str:
    return self._vmode


def _mode_put(self: Any, value: str) -> None:
    self._vi[MODE] = MODE_CODE[value]
    self._vmode = value


_SIM_PROPS: dict[str, property] = {
    "play_mode": property(
        _mode_get, _mode_put, doc="the play mode (its code in the table)"
    ),
    "ball_holder": _int_column(HOLDER),
    "time": _int_column(TIME),
    "stoppage": _int_column(STOPPAGE),
    "cycle": _int_column(CYCLE),
}
#: the referee's parts (attribute of ``Referee``) and their backed attributes
_PART_PROPS: dict[str, dict[str, property]] = {
    "time_ref": {"half_time_count": _int_column(HALF_COUNT)},
    "ball_stuck_ref": {
        "counter": _int_column(STUCK_COUNT),
        "last": _pair_columns(STUCK_X, STUCK_Y),
    },
    "touch_ref": {
        "prev_ball": _pair_columns(PREV_X, PREV_Y),
        "after_goal_time": _int_column(AFTER_GOAL_TIME),
    },
    "free_kick_ref": {
        "timer": _int_column(KICK_TIMER),
        "after_fault_time": _int_column(FAULT_TIME),
    },
    "catch_ref": {"touched": _row_view("_vtouched")},
}
_REF_PROPS: dict[str, property] = {
    "score": _row_view("_vscore"),
    "kick_off_side": _int_column(KICK_OFF_SIDE),
}
_ENV_PROPS: dict[str, property] = {
    "_cycle": _int_column(ENV_CYCLE),
    "_possession": _int_column(POSSESSION),
}

_CLASSES: dict[type, type] = {}


def _backed_class(base: type, props: dict[str, property]) -> type:
    cls = _CLASSES.get(base)
    if cls is None:
        doc = f"{base.__name__} with {', '.join(props)} in the batched env's arrays"
        cls = type(f"Batched{base.__name__}", (base,), {**props, "__doc__": doc})
        _CLASSES[base] = cls
    return cls


def _attach(obj: Any, props: dict[str, property], **rows: Any) -> None:
    """Turn ``obj`` into its backed subclass; its current values move into the rows."""
    values = {name: obj.__dict__.pop(name) for name in props if name in obj.__dict__}
    if type(obj) not in _CLASSES.values():
        obj.__class__ = _backed_class(type(obj), props)
    for attr, row in rows.items():
        setattr(obj, attr, row)
    for name, value in values.items():
        setattr(obj, name, value)


def attach_sim(sim: Any, ints: np.ndarray) -> None:
    """Back the simulator's play mode, ball holder, clock and cycle by ``ints`` (a row)."""
    _attach(sim, _SIM_PROPS, _vi=ints)


def attach_referee(
    ref: Any, ints: np.ndarray, flts: np.ndarray, score: np.ndarray, touched: np.ndarray
) -> None:
    """Back the referee's score and its parts' per-cycle counters by the match's rows."""
    _attach(ref, _REF_PROPS, _vscore=score, _vi=ints)
    for name, props in _PART_PROPS.items():
        part = getattr(ref, name)
        if name == "catch_ref":
            _attach(part, props, _vtouched=touched)
        else:
            _attach(part, props, _vi=ints, _vf=flts)


class _BatchedMatchView(MatchView):
    """A :class:`MatchView` whose ``cycle`` is the env's step count in the batch's table."""

    __slots__ = ("_vi",)

    def __init__(self, n: int, max_cycles: int, ints: np.ndarray) -> None:
        self._vi = ints
        super().__init__(n, max_cycles)

    @property  # type: ignore[override]
    def cycle(self) -> int:
        return int(self._vi[ENV_CYCLE])

    @cycle.setter
    def cycle(self, value: int) -> None:
        self._vi[ENV_CYCLE] = value


def attach_env(env: Any, ints: np.ndarray, kickable: np.ndarray) -> None:
    """Back the env's step count and possession by ``ints`` (a row); its match view's
    ``kickable`` becomes ``kickable`` (a row of the batch's array)."""
    old = env._match
    view = _BatchedMatchView(len(kickable), old.max_cycles, ints)
    view.score, view.possessor, view.kickable = old.score, old.possessor, kickable
    kickable[:] = old.kickable
    env._match = view
    _attach(env, _ENV_PROPS, _vi=ints)
    view.cycle = getattr(env, "_cycle", 0)
