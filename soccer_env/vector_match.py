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
(``FreeKickRef.after_fault_time``), the counters of the other stoppages' waits:
:data:`OFFSIDE_TIME` (``OffsideRef.after_time``), :data:`BACK_PASS_TIME` and
:data:`CATCH_FAULT_TIME` (``CatchRef.after_back_pass_time``,
``after_catch_fault_time``), :data:`FOUL_TIME` (``FoulRef.after_foul_time``). Of the
float table (``flts[m]``): :data:`STUCK_X`, :data:`STUCK_Y` (``BallStuckRef.last``),
:data:`PREV_X`, :data:`PREV_Y` (``TouchRef.prev_ball``), :data:`OFFSIDE_X`,
:data:`OFFSIDE_Y` (``OffsideRef.offside_pos``). ``score[m]`` is ``Referee.score`` and ``touched[m]`` is
``CatchRef.touched`` (both mutable in place, as the lists they replace).

What the referee's kick and touch hooks keep is in the tables too, so that the batched
env's compiled kicks (``vector_kernels.take_kicks``) and the Python code read and write
the same values: ``OffsideRef``'s last kick (:data:`OFF_KICK_TIME`,
:data:`OFF_KICK_STOPPAGE`, :data:`OFF_KICKER_SIDE`, float :data:`OFF_KICK_ACCEL`) and
its candidates (three per-player rows: flag, line, y), ``FreeKickRef``'s taker
(:data:`FK_TAKEN`, :data:`FK_TAKER`, :data:`FK_TAKER_DASHES`), ``TouchRef``'s last
toucher (:data:`LAST_TOUCHED`, :data:`LAST_TOUCHED_TIME`, float
:data:`LAST_TOUCHED_ACCEL`, :data:`LAST_INDIRECT`, :data:`INDIRECT_MODE`),
``CatchRef``'s passers (:data:`LAST_PASSER`, :data:`BEFORE_LAST_PASSER`,
:data:`LAST_PASSER_TIME`) and the env's possessor (:data:`POSSESSOR`). The single
env's compiled quiet cycle uses only the first :data:`N_QUIET_INTS` and
:data:`N_QUIET_FLOATS` columns.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from soccer_env.observations import MODE_CODE, MatchView

__all__ = [
    "AFTER_GOAL_TIME",
    "BACK_PASS_TIME",
    "BEFORE_LAST_PASSER",
    "CATCH_FAULT_TIME",
    "CYCLE",
    "ENV_CYCLE",
    "FAULT_TIME",
    "FK_TAKEN",
    "FK_TAKER",
    "FK_TAKER_DASHES",
    "FOUL_TIME",
    "HALF_COUNT",
    "HOLDER",
    "INDIRECT_MODE",
    "KICK_OFF_SIDE",
    "KICK_TIMER",
    "LAST_INDIRECT",
    "LAST_PASSER",
    "LAST_PASSER_TIME",
    "LAST_TOUCHED",
    "LAST_TOUCHED_ACCEL",
    "LAST_TOUCHED_TIME",
    "MODE",
    "MODE_NAMES",
    "N_FLOATS",
    "N_INTS",
    "N_QUIET_FLOATS",
    "N_QUIET_INTS",
    "OFF_KICKER_SIDE",
    "OFF_KICK_ACCEL",
    "OFF_KICK_STOPPAGE",
    "OFF_KICK_TIME",
    "OFFSIDE_TIME",
    "OFFSIDE_X",
    "OFFSIDE_Y",
    "POSSESSION",
    "POSSESSOR",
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
    OFFSIDE_TIME,
    BACK_PASS_TIME,
    CATCH_FAULT_TIME,
    FOUL_TIME,
    # what the referee's kick and touch hooks keep (the batched env's compiled kicks)
    OFF_KICK_TIME,
    OFF_KICK_STOPPAGE,
    OFF_KICKER_SIDE,
    FK_TAKEN,
    FK_TAKER,
    FK_TAKER_DASHES,
    LAST_TOUCHED,
    LAST_TOUCHED_TIME,
    LAST_INDIRECT,
    INDIRECT_MODE,
    LAST_PASSER,
    BEFORE_LAST_PASSER,
    LAST_PASSER_TIME,
    POSSESSOR,
) = range(31)
N_INTS = 31
#: the columns the single env's compiled quiet cycle reads and writes (the first ones)
N_QUIET_INTS = 17
(
    STUCK_X,
    STUCK_Y,
    PREV_X,
    PREV_Y,
    OFFSIDE_X,
    OFFSIDE_Y,
    OFF_KICK_ACCEL,
    LAST_TOUCHED_ACCEL,
) = range(8)
N_FLOATS = 8
N_QUIET_FLOATS = 6

#: play-mode names by code (``MODE_NAMES[MODE_CODE[m]] == m``)
MODE_NAMES: tuple[str, ...] = tuple(MODE_CODE)


def _int_column(col: int) -> property:
    def get(self: Any) -> int:
        return int(self._vi[col])

    def put(self: Any, value: int) -> None:
        self._vi[col] = value

    return property(get, put, doc=f"column {col} of the batch's integer table")


def _bool_column(col: int) -> property:
    def get(self: Any) -> bool:
        return bool(self._vi[col])

    def put(self: Any, value: bool) -> None:
        self._vi[col] = bool(value)

    return property(get, put, doc=f"column {col} of the batch's integer table (a flag)")


def _float_column(col: int) -> property:
    def get(self: Any) -> float:
        return float(self._vf[col])

    def put(self: Any, value: float) -> None:
        self._vf[col] = value

    return property(get, put, doc=f"column {col} of the batch's float table")


def _candidates_get(self: Any) -> list[tuple[int, float, float]]:
    cand, cx, cy = self._vcand, self._vcx, self._vcy
    return [(j, float(cx[j]), float(cy[j])) for j in np.flatnonzero(cand).tolist()]


def _candidates_put(self: Any, value: list[tuple[int, float, float]]) -> None:
    cand = self._vcand
    cand[:] = False
    for j, lx, ly in value:
        cand[j] = True
        self._vcx[j] = lx
        self._vcy[j] = ly


#: ``OffsideRef.candidates`` (player, line x, player y; by player, as the referee lists
#: them) in three rows of the batch: a flag, the line, the player's y
_CANDIDATES = property(
    _candidates_get, _candidates_put, doc="the offside candidates, in the batch's rows"
)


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
    "offside_ref": {
        "last_kick_time": _int_column(OFF_KICK_TIME),
        "last_kick_stoppage": _int_column(OFF_KICK_STOPPAGE),
        "last_kick_accel": _float_column(OFF_KICK_ACCEL),
        "last_kicker_side": _int_column(OFF_KICKER_SIDE),
        "candidates": _CANDIDATES,
        "after_time": _int_column(OFFSIDE_TIME),
        "offside_pos": _pair_columns(OFFSIDE_X, OFFSIDE_Y),
    },
    "touch_ref": {
        "prev_ball": _pair_columns(PREV_X, PREV_Y),
        "after_goal_time": _int_column(AFTER_GOAL_TIME),
        "last_touched": _int_column(LAST_TOUCHED),
        "last_touched_time": _int_column(LAST_TOUCHED_TIME),
        "last_touched_accel": _float_column(LAST_TOUCHED_ACCEL),
        "last_indirect_kicker": _int_column(LAST_INDIRECT),
        "indirect_mode": _bool_column(INDIRECT_MODE),
    },
    "free_kick_ref": {
        "timer": _int_column(KICK_TIMER),
        "after_fault_time": _int_column(FAULT_TIME),
        "kick_taken_flag": _bool_column(FK_TAKEN),
        "taker": _int_column(FK_TAKER),
        "taker_dashes": _int_column(FK_TAKER_DASHES),
    },
    "catch_ref": {
        "touched": _row_view("_vtouched"),
        "last_passer": _int_column(LAST_PASSER),
        "before_last_passer": _int_column(BEFORE_LAST_PASSER),
        "last_passer_time": _int_column(LAST_PASSER_TIME),
        "after_back_pass_time": _int_column(BACK_PASS_TIME),
        "after_catch_fault_time": _int_column(CATCH_FAULT_TIME),
    },
    "foul_ref": {"after_foul_time": _int_column(FOUL_TIME)},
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
    ref: Any,
    ints: np.ndarray,
    flts: np.ndarray,
    score: np.ndarray,
    touched: np.ndarray,
    cand: np.ndarray,
    cand_x: np.ndarray,
    cand_y: np.ndarray,
) -> None:
    """Back the referee's score, its parts' per-cycle counters and what its kick and
    touch hooks keep by the match's rows (``cand``, ``cand_x``, ``cand_y``: the offside
    candidates' flags, lines and y, one entry per player)."""
    _attach(ref, _REF_PROPS, _vscore=score, _vi=ints)
    for name, props in _PART_PROPS.items():
        part = getattr(ref, name)
        if name == "catch_ref":
            _attach(part, props, _vtouched=touched, _vi=ints)
        elif name == "offside_ref":
            _attach(
                part, props, _vi=ints, _vf=flts, _vcand=cand, _vcx=cand_x, _vcy=cand_y
            )
        else:
            _attach(part, props, _vi=ints, _vf=flts)


class _BatchedMatchView(MatchView):
    """A :class:`MatchView` whose ``cycle`` (the env's step count) and ``possessor``
    are in the batch's table."""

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

    @property  # type: ignore[override]
    def possessor(self) -> int:
        return int(self._vi[POSSESSOR])

    @possessor.setter
    def possessor(self, value: int) -> None:
        self._vi[POSSESSOR] = value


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
