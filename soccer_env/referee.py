"""The referee of rcssserver 19.0.0: play modes, set plays, goals, offside, goalie rules.

:class:`Referee` attaches to a :class:`~soccer_env.simulator.Simulator` (``Referee(sim)``)
and plays the part of the server's referees (``src/referee.cpp``), called in the
server's order for every event and every cycle::

    TimeRef → BallStuckRef → OffsideRef → FreeKickRef → TouchRef → CatchRef → FoulRef

Each keeps its own state, as in the server. The façade also does what ``Stadium`` does for
the referees: ``placeBall``, ``changePlayMode`` (with the kick-off side and the referee's
audio messages, kept in :attr:`Referee.messages`), ``kickOff`` and ``callHalfTime``.

Switches, with the server's defaults, are in the simulator's :class:`ServerParams`:
``use_offside``, ``forbid_kick_off_offside``, ``offside_active_area_size``,
``free_kick_faults``, ``back_passes``, ``drop_ball_time``, ``ball_stuck_area``,
``half_time`` (seconds; ≤ 0 disables), ``nr_normal_halfs``, ``nr_extra_halfs``,
``extra_half_time``, ``golden_goal``, ``proper_goal_kicks``, ``max_goal_kicks``,
``stopped_ball_vel``, ``foul_detect_probability``, ``red_card_probability``.

Not modelled: the penalty shoot-out (a match tied after extra time ends in
``time_over`` where the server, with its default ``penalty_shoot_outs``, would start
one) and keepaway. Fouls and cards of tackles (FoulRef) and illegal defence
(IllegalDefenseRef, active when ``illegal_defense_number`` > 0) are modelled.
Positions and geometry are the server's global frame (+x towards the right goal).
"""

from __future__ import annotations

import copy
import functools
import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from soccer_env.areas import RArea, circle_edge
from soccer_env.geometry import PI
from soccer_env.params import (
    CENTER_CIRCLE_R,
    EPS,
    GOAL_AREA_LENGTH,
    GOAL_AREA_WIDTH,
    GOAL_POST_RADIUS,
    HALF_LENGTH,
    HALF_WIDTH,
    PENALTY_AREA_LENGTH,
    PENALTY_AREA_WIDTH,
    PITCH_LENGTH,
    PITCH_MARGIN,
    PITCH_WIDTH,
)

from soccer_env.play_modes import (
    BACK_PASS,
    BEFORE_KICK_OFF,
    CATCH_FAULT,
    CORNER_KICK,
    DROP_BALL,
    FOUL_CHARGE,
    FOUL_PUSH,
    FREE_KICK,
    FREE_KICK_FAULT,
    GOAL,
    GOALIE_CATCH_BALL,
    GOAL_KICK,
    ILLEGAL_DEFENSE,
    INDIRECT_FREE_KICK,
    KICK_IN,
    KICK_OFF,
    LEFT,
    NEUTRAL,
    OFFSIDE,
    PLAY_ON,
    RIGHT,
    TIME_OVER,
    PlayMode,
    SidedMode,
)
from soccer_env.simulator import STOPPAGE_MODES

if TYPE_CHECKING:  # pragma: no cover
    from soccer_env.params import ServerParams
    from soccer_env.simulator import Simulator

PEN_X = HALF_LENGTH - PENALTY_AREA_LENGTH  # 36
PEN_Y = PENALTY_AREA_WIDTH / 2  # 20.16
GOAL_AREA_X = HALF_LENGTH - GOAL_AREA_LENGTH  # 47
GOAL_AREA_Y = GOAL_AREA_WIDTH / 2  # 9.16
AFTER_GOAL_WAIT = 50
AFTER_OFFSIDE_WAIT = 30
AFTER_BACKPASS_WAIT = 30
AFTER_CATCH_FAULT_WAIT = 30
AFTER_FREE_KICK_FAULT_WAIT = 30
AFTER_FOUL_WAIT = 30
CLEAR_PLAYER_TIME = 5  # players are cleared in the last 5 cycles of a wait
OFFSIDE_CIRCLE_R = 2.5  # checkPlayerAfterOffside's circle (a literal in the server)
AFTER_ILLEGAL_DEFENSE_WAIT = 30
ILLEGAL_DEFENSE_FREE_KICK_X = (
    41.5  # calculateFreeKickPositon: (∓41.5, 0) before the goal
)

#: modes that stop play (TimeRef does not count them; ``Stadium::step``'s stoppages)
STOPPED_MODES = STOPPAGE_MODES
#: the stoppages after a fault (all but a goal)
FAULT_MODES = STOPPED_MODES - set(GOAL)
#: set plays taken with a kick, and who takes them (``Stadium``'s kick-off side)
FREE_KICKS = frozenset(
    {*KICK_OFF, *KICK_IN, *FREE_KICK, *CORNER_KICK, *INDIRECT_FREE_KICK}
)
_KICK_OFF_SIDE: dict[str, int] = {
    **{m: m.side for m in (*FREE_KICKS, *GOAL_KICK)},
    PlayMode.ILLEGAL_DEFENSE_R: LEFT,
    PlayMode.ILLEGAL_DEFENSE_L: RIGHT,
    DROP_BALL: NEUTRAL,
}
#: where the referee has nothing to do after a kick (no play_on, no timer)
_STOPPED = frozenset({BEFORE_KICK_OFF, TIME_OVER}) | STOPPED_MODES
_BEFORE_KICK_OFF = frozenset({BEFORE_KICK_OFF, *KICK_OFF})
_NO_OFFSIDE_MARKS = frozenset(
    {*GOAL_KICK, *KICK_IN, *CORNER_KICK}
)  # OffsideRef::kickTaken
_NEAR_CLEAR = frozenset({*ILLEGAL_DEFENSE, *BACK_PASS})  # clearPlayersFromBall: 5.5 m
_INDIRECT = frozenset({*BACK_PASS, *FOUL_CHARGE, *FOUL_PUSH, *INDIRECT_FREE_KICK})
_FOULS = frozenset({*FOUL_CHARGE, *FOUL_PUSH})
_NO_FREE_KICK_CHECK = frozenset({*BACK_PASS, *CATCH_FAULT})  # FreeKickRef::analyse


def sfx(side: int) -> str:
    """The suffix of a side in the referee's messages (``goal_l_1``, ``yellow_card_r_5``)."""
    return "l" if side == LEFT else "r"


def truncate_to_pitch(x: float, y: float) -> tuple[float, float]:
    """``Referee::truncateToPitch``."""
    return min(max(x, -HALF_LENGTH), HALF_LENGTH), min(max(y, -HALF_WIDTH), HALF_WIDTH)


def move_out_of_penalty(side: int, x: float, y: float) -> tuple[float, float]:
    """``Referee::moveOutOfPenalty``: out of ``side``'s penalty area (NEUTRAL: both)."""
    if side != RIGHT and x <= -PEN_X and abs(y) <= PEN_Y:
        x = -PEN_X + EPS
        y = PEN_Y + EPS if y > 0 else -(PEN_Y + EPS)
    if side != LEFT and x >= PEN_X and abs(y) <= PEN_Y:
        x = PEN_X - EPS
        y = PEN_Y + EPS if y > 0 else -(PEN_Y + EPS)
    return x, y


def move_out_of_goal_area(side: int, x: float, y: float) -> tuple[float, float]:
    """``Referee::moveOutOfGoalArea``."""
    if side != RIGHT and x <= -GOAL_AREA_X and abs(y) <= GOAL_AREA_Y:
        x = -GOAL_AREA_X + EPS
    if side != LEFT and x >= GOAL_AREA_X and abs(y) <= GOAL_AREA_Y:
        x = GOAL_AREA_X - EPS
    return x, y


def in_penalty_area(side: int, x: float, y: float, ball_size: float) -> bool:
    """``Referee::inPenaltyArea``: ``side``'s area grown by the ball size (NEUTRAL: either)."""
    sx, sy = PENALTY_AREA_LENGTH + 2 * ball_size, PENALTY_AREA_WIDTH + 2 * ball_size
    cx = HALF_LENGTH - PENALTY_AREA_LENGTH / 2
    if side != RIGHT and RArea.centred(-cx, 0.0, sx, sy).contains(x, y):
        return True
    return side != LEFT and RArea.centred(cx, 0.0, sx, sy).contains(x, y)


def cross_goal_line(
    side: int,
    prev: tuple[float, float],
    ball: tuple[float, float],
    ball_size: float,
    goal_width: float,
) -> bool:
    """``Referee::crossGoalLine``: the ball, moving from ``prev`` to ``ball`` in this cycle,
    entered ``side``'s goal (LEFT: the goal at x = −52.5) between the posts.

    The goal test of both referee modes (:class:`TouchRef` and :class:`Judge`), in the
    server's arithmetic: the line through the two positions, its height at the goal line
    (pitch half-length + ball size), within the goal's half-width + the post radius.
    """
    px, py = prev
    cx, cy = ball
    line = HALF_LENGTH + ball_size
    if px == cx or abs(cx) <= line or abs(px) > line or side * cx >= 0:
        return False
    post_y = goal_width / 2 + GOAL_POST_RADIUS
    if abs(py) > post_y and abs(px) > HALF_LENGTH:
        return False  # the ball came from behind the goal line, outside the posts
    gradient = (cy - py) / (cx - px)
    offset = py - gradient * px
    return abs(gradient * (line * -side) + offset) <= post_y


def goal_scored(
    prev: tuple[float, float],
    ball: tuple[float, float],
    ball_size: float,
    goal_width: float,
) -> int:
    """The side that scored in this cycle (the ball entered the other side's goal:
    :func:`cross_goal_line`), ``NEUTRAL`` for none."""
    for goal_side in (LEFT, RIGHT):
        if cross_goal_line(goal_side, prev, ball, ball_size, goal_width):
            return -goal_side
    return NEUTRAL


class _Part:
    """One of the server's referees: shares the façade and the simulator."""

    def __init__(self, ref: Referee) -> None:
        self.ref = ref
        self.sim: Simulator = ref.sim

    # hooks (no-ops unless overridden)
    def kick_taken(self, i: int, accel: float) -> None: ...
    def failed_kick_taken(self, i: int) -> None: ...
    def tackle_taken(self, i: int, accel: float, foul: bool) -> None:
        self.kick_taken(i, accel)

    def failed_tackle_taken(self, i: int, foul: bool) -> None: ...
    def ball_touched(self, i: int) -> None: ...
    def ball_caught(self, i: int) -> None: ...
    def ball_punched(self, i: int) -> None: ...
    def play_mode_change(self, mode: PlayMode) -> None: ...
    def analyse(self) -> None: ...

    def wait(
        self, counter: str, side: int, wait: int, next_mode: PlayMode, every_cycle=None
    ) -> None:
        """One cycle of a stoppage: count; clear ``side`` from the ball in its last
        ``CLEAR_PLAYER_TIME`` cycles; call ``every_cycle(side)`` (every cycle of the
        stoppage); after ``wait`` cycles go to ``next_mode``."""
        t = getattr(self, counter) + 1
        setattr(self, counter, t)
        if t > wait - CLEAR_PLAYER_TIME:
            self.ref.clear_players_from_ball(side)
        if every_cycle is not None:
            every_cycle(side)
        if t > wait:
            self.ref.change_mode(next_mode)

    def state(self) -> dict[str, Any]:
        return {
            k: copy.copy(v) for k, v in vars(self).items() if k not in ("ref", "sim")
        }

    def restore(self, state: dict[str, Any]) -> None:
        for k, v in state.items():
            setattr(self, k, copy.copy(v))


# --- TimeRef --------------------------------------------------------------------------------
class TimeRef(_Part):
    """Half time, extra time, time over (``TimeRef::analyse``)."""

    def __init__(self, ref: Referee) -> None:
        super().__init__(ref)
        self.half_time_count = 0

    def analyse(self) -> None:
        sim, p, ref = self.sim, self.sim.params, self.ref
        if sim.play_mode in _STOPPED:
            return
        ht = p.half_time_cycles
        if ht <= 0:
            return
        normal = ht * p.nr_normal_halfs
        extra = p.extra_half_time_cycles
        maximum = normal + extra * p.nr_extra_halfs
        t = sim.time
        tied = ref.score[0] == ref.score[1]
        if t >= maximum:
            # a tied match would go to the penalty shoot-out, which is not modelled
            ref.audio("time_up")
            ref.change_mode(TIME_OVER)
        elif t >= normal:
            extra_count = self.half_time_count + 1 - p.nr_normal_halfs
            if sim.n_left == 0 or sim.n_right == 0:
                ref.audio("time_up_without_a_team")
                ref.change_mode(TIME_OVER)
            elif p.golden_goal and not tied:
                ref.audio("time_up")
                ref.change_mode(TIME_OVER)
            elif t >= normal + extra * extra_count:
                if extra_count == 0 and not tied:
                    ref.audio("time_up")
                    ref.change_mode(TIME_OVER)
                else:
                    self.half_time_count += 1
                    ref.audio("time_extended")
                    side = LEFT if self.half_time_count % 2 == 0 else RIGHT
                    ref.call_half_time(side, self.half_time_count)
                    ref.place_players_in_their_field()
        elif t >= ht * (self.half_time_count + 1):
            self.half_time_count += 1
            side = LEFT if self.half_time_count % 2 == 0 else RIGHT
            ref.audio("half_time")
            ref.call_half_time(side, self.half_time_count)
            ref.place_players_in_their_field()


# --- BallStuckRef ---------------------------------------------------------------------------
class BallStuckRef(_Part):
    """A ball that stays within ``ball_stuck_area`` for ``drop_ball_time`` cycles is dropped."""

    def __init__(self, ref: Referee) -> None:
        super().__init__(ref)
        self.last = (0.0, 0.0)
        self.counter = 0

    def analyse(self) -> None:
        sim, p = self.sim, self.sim.params
        if p.ball_stuck_area <= 0 or p.drop_ball_time <= 0:
            return
        bx, by = float(sim.pos[0, 0]), float(sim.pos[0, 1])
        if sim.play_mode != PLAY_ON:
            self.last, self.counter = (bx, by), 0
            return
        dx, dy = bx - self.last[0], by - self.last[1]
        if dx * dx + dy * dy <= p.ball_stuck_area**2:
            self.counter += 1
            if self.counter >= p.drop_ball_time:
                self.last, self.counter = (bx, by), 0
                self.ref.award_drop_ball(bx, by)
        else:
            self.last, self.counter = (bx, by), 0


# --- OffsideRef -----------------------------------------------------------------------------
class OffsideRef(_Part):
    """Offside marks at every kick and touch, and the offside call (``OffsideRef``)."""

    def __init__(self, ref: Referee) -> None:
        super().__init__(ref)
        self.last_kick_time = -1
        self.last_kick_stoppage = -1
        self.last_kick_accel = 0.0
        self.last_kicker_side = NEUTRAL
        self.candidates: list[
            tuple[int, float, float]
        ] = []  # (player, line x, player y)
        self.offside_pos = (0.0, 0.0)
        self.after_time = 0

    def kick_taken(self, i: int, accel: float) -> None:
        self._mark(i, accel)

    def ball_touched(self, i: int) -> None:
        self._mark(i, 0.0)

    def failed_kick_taken(self, i: int) -> None:
        self._intentional(i)

    def failed_tackle_taken(self, i: int, foul: bool) -> None:
        self._intentional(i)

    def play_mode_change(self, mode: PlayMode) -> None:
        if mode != PLAY_ON:
            self.candidates = []

    def _intentional(self, i: int) -> None:
        sim = self.sim
        if not sim.params.use_offside:
            return
        area = sim.params.offside_active_area_size
        for c, lx, ly in list(self.candidates):
            d = sim.pos[0] - sim.pos[1 + c]
            if c == i and d[0] * d[0] + d[1] * d[1] < area * area:
                self.offside_pos = (lx, ly)
                self._call()

    def _mark(self, i: int, accel: float) -> None:
        sim = self.sim
        if not sim.params.use_offside:
            return
        if self.last_kick_time == sim.time and self.last_kick_stoppage == sim.stoppage:
            self.last_kicker_side = NEUTRAL  # a second kick or touch in the same cycle
            self.candidates = []
            return
        if self.last_kick_time != sim.time:
            self.last_kick_accel = 0.0
        self.last_kick_time, self.last_kick_stoppage = sim.time, sim.stoppage
        side = int(sim.side[i])
        if self.last_kick_accel < accel:
            self.last_kicker_side, self.last_kick_accel = side, accel
        for c, lx, ly in self.candidates:
            if c == i:
                self.offside_pos = (lx, ly)
                self._call()
                return
        self.candidates = []
        mode = sim.play_mode
        if mode in _NO_OFFSIDE_MARKS:
            return
        ball_x = float(sim.pos[0, 0])
        first = second = 0.0
        xs = sim.pos[1:, 0] * side  # in the kicker's attacking direction
        for j in np.flatnonzero(sim.side == -side):
            x = float(xs[j])
            if x > second:
                second = x
                if second > first:
                    first, second = second, first
        line = max(second, ball_x * side)
        marks = []  # assigned whole: in the batched env the list is a table's row
        for j in np.flatnonzero(sim.side == side):
            if xs[j] > line and sim.unum[j] != sim.unum[i]:
                marks.append((int(j), line * side, float(sim.pos[1 + j, 1])))
        self.candidates = marks

    def _call(self) -> None:
        """``OffsideRef::callOffside``: the ball to the offence point, offside_x."""
        ref = self.ref
        if self.last_kicker_side == NEUTRAL:
            return
        ox, oy = self.offside_pos
        sign = 1.0 if oy > 0 else -1.0
        pt = RArea.centred(0.0, 0.0, PITCH_LENGTH - 2.0, PITCH_WIDTH - 2.0)
        g_r = RArea(GOAL_AREA_X, HALF_LENGTH, -GOAL_AREA_Y, GOAL_AREA_Y)
        g_l = RArea(-HALF_LENGTH, -GOAL_AREA_X, -GOAL_AREA_Y, GOAL_AREA_Y)
        if ox > HALF_LENGTH or g_r.contains(ox, oy):
            pos = (GOAL_AREA_X, sign * GOAL_AREA_Y)
        elif ox < -HALF_LENGTH or g_l.contains(ox, oy):
            pos = (-GOAL_AREA_X, sign * GOAL_AREA_Y)
        elif not pt.contains(ox, oy):
            pos = pt.nearest_edge(ox, oy)
        else:
            pos = (ox, oy)
        side = self.last_kicker_side
        ref.place_ball(OFFSIDE.of(side), -side, *pos)
        self.sim.release_ball()
        self.candidates = []
        ref.place_players_in_field()
        self.after_time = 0

    def analyse(self) -> None:
        sim, ref = self.sim, self.ref
        if not sim.params.use_offside:
            return
        mode = sim.play_mode
        if mode in _BEFORE_KICK_OFF:
            if sim.params.forbid_kick_off_offside:
                ref.place_players_in_their_field()
            return
        if mode in OFFSIDE:
            side = mode.side
            self.wait(
                "after_time",
                side,
                AFTER_OFFSIDE_WAIT,
                FREE_KICK.of(-side),
                every_cycle=self._check_players_after_offside,
            )
            return
        if mode != PLAY_ON:
            self.candidates = []

    def _check_players_after_offside(self, side: int) -> None:
        """``OffsideRef::checkPlayerAfterOffside``, every cycle of offside_x: the
        offending side out of the circle around the offence point and behind the
        offside line by ``offside_kick_margin`` (velocities kept: ``moveTo``)."""
        sim = self.sim
        ox, oy = self.offside_pos
        if side == LEFT:
            fld = RArea.centred(
                -PITCH_LENGTH / 4 + ox / 2, 0.0, PITCH_LENGTH / 2 + ox, PITCH_WIDTH
            )
        else:
            fld = RArea.centred(
                PITCH_LENGTH / 4 + ox / 2, 0.0, PITCH_LENGTH / 2 - ox, PITCH_WIDTH
            )
        clear = sim.params.offside_kick_margin
        for j in np.flatnonzero(sim.side == side):
            x, y = float(sim.pos[1 + j, 0]), float(sim.pos[1 + j, 1])
            dx, dy = ox - x, oy - y
            if math.sqrt(dx * dx + dy * dy) <= OFFSIDE_CIRCLE_R:
                x, y = circle_edge(ox, oy, OFFSIDE_CIRCLE_R, x, y)
            if not fld.contains(x, y):
                ex, ey = fld.nearest_v_edge(x, y)
                x, y = ex - clear * side, ey
            sim.move_player_to(int(j), x, y)


# --- IllegalDefenseRef -------------------------------------------------------------------------
class IllegalDefenseRef(_Part):
    """Too many defenders near their own goal line (``IllegalDefenseRef``, v16).

    Active when ``illegal_defense_number`` > 0 (the server's ``useIllegalDefense``). After
    a kick by one side, with the ball in the other side's half, every cycle with at least
    ``illegal_defense_number`` defenders within ``illegal_defense_dist_x`` of their goal
    line counts; more than ``illegal_defense_duration`` such cycles in a row call
    illegal_defense_x (30 cycles, then a free kick for the attackers at (±41.5, 0)).
    ``illegal_defense_width`` is only reported to clients, as in the server.
    """

    def __init__(self, ref: Referee) -> None:
        super().__init__(ref)
        self.last_kick_time = -1
        self.last_kicker_side = NEUTRAL
        self.counters = [0, 0]  # consecutive illegal cycles of the left, the right team
        self.after_time = 0

    def kick_taken(self, i: int, accel: float) -> None:
        sim = self.sim
        if sim.params.illegal_defense_number == 0:
            return
        side = int(sim.side[i])
        if self.last_kick_time == sim.time and (
            side != self.last_kicker_side or self.last_kicker_side == NEUTRAL
        ):
            self.last_kicker_side = NEUTRAL
            return
        self.last_kick_time = sim.time
        self.last_kicker_side = side

    def play_mode_change(self, mode: PlayMode) -> None:
        if mode in ILLEGAL_DEFENSE:
            self.after_time = 0

    def analyse(self) -> None:
        sim, p = self.sim, self.sim.params
        if p.illegal_defense_number == 0:
            return
        mode = sim.play_mode
        if mode in ILLEGAL_DEFENSE:
            side = mode.side
            self.wait(
                "after_time", side, AFTER_ILLEGAL_DEFENSE_WAIT, FREE_KICK.of(-side)
            )
            return
        if mode != PLAY_ON:
            return
        bx = float(sim.pos[0, 0])
        defending = NEUTRAL
        if bx < 0 and self.last_kicker_side == RIGHT:
            defending = LEFT
        elif bx > 0 and self.last_kicker_side == LEFT:
            defending = RIGHT
        counts = [0, 0]
        if defending != NEUTRAL:
            xs = (
                sim.pos[1:, 0] * defending
            )  # the defenders' own goal line at x = -HALF_LENGTH
            near = (sim.side == defending) & (
                xs < -HALF_LENGTH + p.illegal_defense_dist_x
            )
            counts[0 if defending == LEFT else 1] = int(np.count_nonzero(near))
        for k in (0, 1):
            if counts[k] >= p.illegal_defense_number:
                self.counters[k] += 1
            else:
                self.counters[k] = 0
        for k, side in ((0, LEFT), (1, RIGHT)):
            if self.counters[k] > p.illegal_defense_duration:
                sim.release_ball()
                x = -ILLEGAL_DEFENSE_FREE_KICK_X * side
                self.ref.place_ball(ILLEGAL_DEFENSE.of(side), -side, x, 0.0)
                self.counters[k] = 0
                self.after_time = 0


# --- FreeKickRef ------------------------------------------------------------------------------
class FreeKickRef(_Part):
    """Set plays: clearing, the first kick → play_on, timeouts, goal kicks, faults."""

    def __init__(self, ref: Referee) -> None:
        super().__init__(ref)
        self.timer = -1
        self.kick_taken_flag = False
        self.goal_kick_count = 0
        self.taker = -1
        self.taker_dashes = 0
        self.after_fault_time = 0

    def kick_taken(self, i: int, accel: float) -> None:
        sim, ref, p = self.sim, self.ref, self.sim.params
        mode = sim.play_mode
        side = int(sim.side[i])
        bx, by = float(sim.pos[0, 0]), float(sim.pos[0, 1])
        if mode in GOAL_KICK:
            if mode.side != side:  # an opponent kicks: retaken
                ref.award_goal_kick(-side, bx, by)
                self.goal_kick_count = -1
                self.kick_taken_flag = False
                return
            if self.kick_taken_flag:
                taker_side = int(sim.side[self.taker])
                if i != self.taker:
                    if p.proper_goal_kicks:
                        ref.award_goal_kick(taker_side, bx, by)
                elif self.taker_dashes != sim.dash_count[self.taker]:
                    if p.free_kick_faults:
                        self._fault(side, bx, by)
                    elif p.proper_goal_kicks:
                        ref.award_goal_kick(taker_side, bx, by)
            self.kick_taken_flag, self.taker = True, i
            self.taker_dashes = int(sim.dash_count[i])
        elif mode in OFFSIDE:
            pass
        elif mode != PLAY_ON:
            self.kick_taken_flag, self.taker = True, i
            self.taker_dashes = int(sim.dash_count[i])
            ref.change_mode(PLAY_ON)
        elif self.kick_taken_flag:
            if self.taker == i and p.free_kick_faults:
                if sim.dash_count[i] > self.taker_dashes:
                    self._fault(int(sim.side[self.taker]), bx, by)
            else:
                self.kick_taken_flag = False

    def ball_touched(self, i: int) -> None:
        sim, ref = self.sim, self.ref
        mode = sim.play_mode
        side = int(sim.side[i])
        bx, by = float(sim.pos[0, 0]), float(sim.pos[0, 1])
        if mode in GOAL_KICK and mode.side != side:
            ref.award_goal_kick(-side, bx, by)
            self.goal_kick_count = -1
            self.kick_taken_flag = False
            return
        if self.kick_taken_flag:
            if self.taker == i and sim.params.free_kick_faults:
                if sim.dash_count[i] > self.taker_dashes:
                    self._fault(int(sim.side[self.taker]), bx, by)
            else:
                self.kick_taken_flag = False

    def _fault(self, side: int, x: float, y: float) -> None:
        """``callFreeKickFault``: ``side`` committed it."""
        self.ref.call_fault(FREE_KICK_FAULT, side, x, y)
        self.after_fault_time = 0

    def play_mode_change(self, mode: PlayMode) -> None:
        ref = self.ref
        if mode != PLAY_ON:
            self.kick_taken_flag = False
        if mode in FREE_KICKS or mode in GOAL_KICK:
            ref.clear_players_from_ball(-mode.side)  # the other side
        elif mode == DROP_BALL:
            ref.clear_players_from_ball(NEUTRAL)
        drop = self.sim.params.drop_ball_time
        if mode in GOAL_KICK:
            self.timer = drop
            self.goal_kick_count += 1
        else:
            self.goal_kick_count = 0
        if mode in FREE_KICKS:
            self.timer = drop
        if mode not in FREE_KICKS and mode not in GOAL_KICK:
            self.timer = -1
        if mode in FREE_KICK_FAULT:
            self.sim.release_ball()
            self.after_fault_time = 0

    def _countdown(self) -> None:
        if self.timer > -1:
            self.timer -= 1
        if self.timer == 0:
            self.ref.award_drop_ball(
                float(self.sim.pos[0, 0]), float(self.sim.pos[0, 1])
            )

    def analyse(self) -> None:
        sim, ref, p = self.sim, self.ref, self.sim.params
        mode = sim.play_mode
        if mode in FREE_KICK_FAULT:
            side = mode.side
            self.wait(
                "after_fault_time",
                side,
                AFTER_FREE_KICK_FAULT_WAIT,
                FREE_KICK.of(-side),
            )
            return
        if mode in _NO_FREE_KICK_CHECK:
            return
        bx, by = float(sim.pos[0, 0]), float(sim.pos[0, 1])
        if mode in GOAL_KICK:
            self._place_players_for_goal_kick(mode)
            ref.place_players_in_field()
            if not in_penalty_area(NEUTRAL, bx, by, p.ball_size):
                ref.change_mode(PLAY_ON)
            elif self.kick_taken_flag and p.proper_goal_kicks:
                if math.hypot(*sim.vel[0]) < p.stopped_ball_vel:
                    taker_side = int(sim.side[self.taker])
                    if self.goal_kick_count >= p.max_goal_kicks:
                        ref.award_free_kick(-taker_side, bx, by)
                    else:
                        ref.award_goal_kick(taker_side, bx, by)
            else:
                self._countdown()
            return
        if (
            mode != PLAY_ON
            and mode not in _STOPPED
            and (sim.vel[0, 0] != 0.0 or sim.vel[0, 1] != 0.0)
        ):
            ref.change_mode(PLAY_ON)
        ref.place_players_in_field()
        if mode not in (PLAY_ON, TIME_OVER) and mode not in FAULT_MODES:
            ref.clear_players_from_ball(-ref.kick_off_side)
        if mode in FREE_KICKS:
            self._countdown()

    def _place_players_for_goal_kick(self, mode: PlayMode) -> None:
        sim = self.sim
        if mode == GOAL_KICK.left:
            opp, area = RIGHT, RArea(-HALF_LENGTH, -PEN_X, -PEN_Y, PEN_Y)
        else:
            opp, area = LEFT, RArea(PEN_X, HALF_LENGTH, -PEN_Y, PEN_Y)
        for j in np.flatnonzero(sim.side == opp):
            s = float(sim.psize[j])
            grown = RArea(area.left - s, area.right + s, area.top - s, area.bottom + s)
            x, y = float(sim.pos[1 + j, 0]), float(sim.pos[1 + j, 1])
            if grown.contains(x, y):
                nx, ny = grown.nearest_edge(x, y)
                if nx * opp >= HALF_LENGTH:
                    nx = (HALF_LENGTH - PENALTY_AREA_LENGTH - s) * opp
                sim.move_player_to(int(j), nx, ny)


# --- TouchRef -----------------------------------------------------------------------------------
class TouchRef(_Part):
    """Goals, ball out of play, the last toucher, the wait after a goal."""

    def __init__(self, ref: Referee) -> None:
        super().__init__(ref)
        self.last_touched = -1
        self.last_touched_time = 0
        self.last_touched_accel = 0.0
        self.last_indirect_kicker = -1
        self.indirect_mode = False
        self.after_goal_time = 0
        self.prev_ball = (0.0, 0.0)

    def kick_taken(self, i: int, accel: float) -> None:
        sim = self.sim
        if abs(sim.pos[0, 0]) > HALF_LENGTH + sim.params.ball_size:
            return
        if sim.play_mode == PLAY_ON and self.last_indirect_kicker not in (
            -1,
            i,
        ):
            self.last_indirect_kicker = -1
            self.indirect_mode = False
        if self.indirect_mode:
            self.last_indirect_kicker = i
        if self.last_touched_time == sim.time and self.last_touched_accel <= accel:
            self.last_touched, self.last_touched_accel = i, accel
        elif self.last_touched_time < sim.time:
            self.last_touched, self.last_touched_time, self.last_touched_accel = (
                i,
                sim.time,
                accel,
            )

    def ball_touched(self, i: int) -> None:
        self.kick_taken(i, 0.0)

    def play_mode_change(self, mode: PlayMode) -> None:
        if mode != PLAY_ON:
            self.last_touched = -1
        if mode in INDIRECT_FREE_KICK:
            self.last_indirect_kicker = -1
            self.indirect_mode = True
        elif mode not in (PLAY_ON, DROP_BALL):
            self.last_indirect_kicker = -1
            self.indirect_mode = False

    def analyse(self) -> None:
        self._analyse()
        self.prev_ball = (float(self.sim.pos[0, 0]), float(self.sim.pos[0, 1]))

    def _analyse(self) -> None:
        sim, ref = self.sim, self.ref
        mode = sim.play_mode
        if mode in GOAL:
            self.after_goal_time += 1
            if self.after_goal_time > AFTER_GOAL_WAIT:
                kicker = -mode.side  # the team that conceded
                ref.place_ball(KICK_OFF.of(kicker), kicker, 0.0, 0.0)
                ref.place_players_in_their_field()
            return
        if self._check_goal() or mode == TIME_OVER:
            return
        bx, by = float(sim.pos[0, 0]), float(sim.pos[0, 1])
        bs = sim.params.ball_size
        if abs(bx) > HALF_LENGTH + bs:
            side = (
                int(sim.side[self.last_touched]) if self.last_touched >= 0 else NEUTRAL
            )
            if bx > HALF_LENGTH + bs:
                if side == RIGHT:
                    ref.award_corner_kick(LEFT, bx, by)
                elif sim.ball_holder < 0:
                    ref.award_goal_kick(RIGHT, bx, by)
            elif bx < HALF_LENGTH - bs:
                if side == LEFT:
                    ref.award_corner_kick(RIGHT, bx, by)
                elif sim.ball_holder < 0:
                    ref.award_goal_kick(LEFT, bx, by)
        elif abs(by) > HALF_WIDTH + bs:
            side = (
                int(sim.side[self.last_touched]) if self.last_touched >= 0 else NEUTRAL
            )
            if side == NEUTRAL:
                ref.award_drop_ball(bx, by)
            else:
                ref.award_kick_in(-side, bx, by)

    def _cross_goal_line(self, side: int) -> bool:
        """``Referee::crossGoalLine``: the ball entered ``side``'s goal in this cycle."""
        sim = self.sim
        ball = (float(sim.pos[0, 0]), float(sim.pos[0, 1]))
        return cross_goal_line(
            side, self.prev_ball, ball, sim.params.ball_size, sim.params.goal_width
        )

    def _check_goal(self) -> bool:
        sim, ref = self.sim, self.ref
        if sim.play_mode in GOAL or sim.play_mode == TIME_OVER or self.indirect_mode:
            return False
        if abs(sim.pos[0, 0]) <= HALF_LENGTH + sim.params.ball_size:
            return False
        holder_side = (
            int(sim.side[sim.ball_holder]) if sim.ball_holder >= 0 else NEUTRAL
        )
        for goal_side in (LEFT, RIGHT):
            if holder_side in (NEUTRAL, goal_side) and self._cross_goal_line(goal_side):
                scorer = -goal_side
                if (sim.n_right if scorer == RIGHT else sim.n_left) > 0:
                    ref.score[0 if scorer == LEFT else 1] += 1
                ref.audio(f"{GOAL.of(scorer)}_{ref.score[0 if scorer == LEFT else 1]}")
                ref.goals.append((sim.cycle, scorer, self.last_touched))
                self.after_goal_time = 0
                ref.place_ball_only(
                    goal_side, float(sim.pos[0, 0]), float(sim.pos[0, 1])
                )
                p = sim.params
                if (
                    p.half_time > 0
                    and p.golden_goal
                    and sim.time >= p.half_time_cycles * p.nr_normal_halfs
                ):
                    ref.change_mode(TIME_OVER)
                else:
                    ref.change_mode(GOAL.of(scorer))
                return True
        return False


# --- CatchRef -----------------------------------------------------------------------------------
class CatchRef(_Part):
    """Goalie catches: catch fault outside the area, back pass, the goalie's free kick."""

    def __init__(self, ref: Referee) -> None:
        super().__init__(ref)
        self.last_passer = -1
        self.before_last_passer = -1
        self.last_passer_time = 0
        self.touched = [False, False]  # left, right, in this cycle
        self.after_back_pass_time = 0
        self.after_catch_fault_time = 0

    def _touch(self, i: int) -> bool:
        self.touched[0 if self.sim.side[i] == LEFT else 1] = True
        if all(self.touched):
            self.last_passer = self.before_last_passer = -1
            return False
        return True

    def kick_taken(self, i: int, accel: float) -> None:
        if not self._touch(i):
            return
        if self.last_passer != i:
            self.before_last_passer = self.last_passer
            self.last_passer = i
        self.last_passer_time = self.sim.time

    def ball_touched(self, i: int) -> None:
        self._touch(i)

    def play_mode_change(self, mode: PlayMode) -> None:
        if mode != PLAY_ON:
            self.last_passer = self.before_last_passer = -1

    def _same_team(self, a: int, b: int) -> bool:
        return a >= 0 and b >= 0 and self.sim.side[a] == self.sim.side[b]

    def ball_caught(self, c: int) -> None:
        sim, ref = self.sim, self.ref
        side = int(sim.side[c])
        bx, by = float(sim.pos[0, 0]), float(sim.pos[0, 1])
        stopped = sim.play_mode in GOAL or sim.play_mode == TIME_OVER
        if not stopped and not in_penalty_area(side, bx, by, sim.params.ball_size):
            self._catch_fault(side, bx, by)
            return
        last, before = self.last_passer, self.before_last_passer
        if sim.params.back_passes and not stopped and self._same_team(last, c):
            if last == c and before >= 0 and not self._same_team(before, c):
                pass  # the goalie's own kick after an opponent's
            elif sim.time == self.last_passer_time and (
                before < 0 or not self._same_team(before, c)
            ):
                pass  # kick and catch in the same cycle
            else:
                self._back_pass(side)
                return
        self.last_passer = self.before_last_passer = -1
        ref.award_free_kick(side, bx, by)

    def ball_punched(self, c: int) -> None:
        sim = self.sim
        side = int(sim.side[c])
        bx, by = float(sim.pos[0, 0]), float(sim.pos[0, 1])
        stopped = sim.play_mode in GOAL or sim.play_mode == TIME_OVER
        if not stopped and not in_penalty_area(side, bx, by, sim.params.ball_size):
            self._catch_fault(side, bx, by)
            return
        last, before = self.last_passer, self.before_last_passer
        if (
            not stopped
            and sim.time != self.last_passer_time
            and self._same_team(last, c)
            and sim.params.back_passes
        ):
            if not (last == c and before >= 0 and not self._same_team(before, c)):
                self._back_pass(side)
            return
        self.last_passer = self.before_last_passer = -1

    def _catch_fault(self, side: int, x: float, y: float) -> None:
        """``callCatchFault``: the goalie of ``side`` caught outside his area."""
        self.ref.call_fault(CATCH_FAULT, side, x, y)
        self.after_catch_fault_time = 0

    def _back_pass(self, side: int) -> None:
        sim = self.sim
        x, y = truncate_to_pitch(float(sim.pos[0, 0]), float(sim.pos[0, 1]))
        x, y = move_out_of_goal_area(side, x, y)
        sim.release_ball()
        self.ref.place_ball(BACK_PASS.of(side), -side, x, y)
        self.last_passer = -1
        self.after_back_pass_time = 0

    def analyse(self) -> None:
        sim = self.sim
        self.touched = [False, False]
        mode = sim.play_mode
        if mode in BACK_PASS:
            side = mode.side
            self.wait(
                "after_back_pass_time",
                side,
                AFTER_BACKPASS_WAIT,
                INDIRECT_FREE_KICK.of(-side),
            )
            return
        if mode in CATCH_FAULT:
            side = mode.side
            self.wait(
                "after_catch_fault_time",
                side,
                AFTER_CATCH_FAULT_WAIT,
                FREE_KICK.of(-side),
            )
            return
        c = sim.ball_holder
        if c >= 0 and mode not in GOAL and mode != TIME_OVER:
            side = int(sim.side[c])
            bx, by = float(sim.pos[0, 0]), float(sim.pos[0, 1])
            if not in_penalty_area(side, bx, by, sim.params.ball_size):
                self._catch_fault(side, bx, by)


# --- FoulRef ------------------------------------------------------------------------------------
class FoulRef(_Part):
    """Fouls of successful tackles, yellow and red cards (``FoulRef``, ``Referee::checkFoul``)."""

    def __init__(self, ref: Referee) -> None:
        super().__init__(ref)
        self.after_foul_time = 0
        self.cards: dict[int, list[str]] = {}

    def tackle_taken(self, t: int, accel: float, foul: bool) -> None:
        sim, p = self.sim, self.sim.params
        side = int(sim.side[t])
        rng = sim.rng
        tp, bp = sim.pos[1 + t], sim.pos[0]
        to_ball = bp - tp
        ang = math.atan2(to_ball[1], to_ball[0])
        charge = yellow = red = False
        for opp in np.flatnonzero(sim.side == -side):
            j = int(opp)
            if not sim.kickable(j):
                continue
            pre = False
            if foul:
                sim.set_foul_charged(j)
                if rng.random() < p.foul_detect_probability:
                    pre = charge = True
            if sim.dash_cycles[j] < 0:
                continue
            d = sim.pos[1 + j] - tp
            if d @ d > to_ball @ to_ball:
                continue
            r, th = math.hypot(*d), math.atan2(d[1], d[0]) - ang
            rx, ry = r * math.cos(th), r * math.sin(th)
            if rx < 0.0 or abs(ry) > sim.psize[j] + sim.psize[t]:
                continue
            rel = (sim.body_c[j] - ang + PI) % (2 * PI) - PI
            if abs(rel) > PI / 2:
                continue
            if foul:
                if pre:
                    yellow = True
                    if rng.random() < p.red_card_probability:
                        yellow, red = False, True
            elif rng.random() < p.foul_detect_probability:
                charge = True
                if rng.random() < p.red_card_probability:
                    yellow = True
        if red or yellow or charge:
            self._call_foul(t)
            if red or yellow:
                self._card(t, "red" if red else "yellow")

    def _call_foul(self, t: int) -> None:
        sim = self.sim
        side = int(sim.side[t])
        x, y = truncate_to_pitch(float(sim.pos[1 + t, 0]), float(sim.pos[1 + t, 1]))
        x, y = move_out_of_goal_area(NEUTRAL, x, y)
        sim.release_ball()
        x, y = move_out_of_penalty(-side, x, y)
        self.ref.place_ball(FOUL_CHARGE.of(side), -side, x, y)
        self.after_foul_time = 0

    def _card(self, t: int, colour: str) -> None:
        sim = self.sim
        cards = self.cards.setdefault(t, [])
        who = f"{sfx(int(sim.side[t]))}_{int(sim.unum[t])}"
        self.ref.audio(f"{colour}_card_{who}")
        cards.append(colour)
        if colour == "yellow" and cards.count("yellow") >= 2:
            self.ref.audio(f"red_card_{who}")
            cards.append("red")

    def play_mode_change(self, mode: PlayMode) -> None:
        if mode in _FOULS:
            self.after_foul_time = 0

    def analyse(self) -> None:
        sim = self.sim
        mode = sim.play_mode
        if mode not in _FOULS:
            return
        side = mode.side
        bx, by = float(sim.pos[0, 0]), float(sim.pos[0, 1])
        kick = (
            INDIRECT_FREE_KICK
            if in_penalty_area(side, bx, by, sim.params.ball_size)
            else FREE_KICK
        )
        self.wait("after_foul_time", side, AFTER_FOUL_WAIT, kick.of(-side))


# --- the façade -----------------------------------------------------------------------------------
_HOOKS = (
    "kick_taken",
    "failed_kick_taken",
    "tackle_taken",
    "failed_tackle_taken",
    "ball_touched",
    "ball_caught",
    "ball_punched",
    "play_mode_change",
)


@functools.cache
def _overriding_index(
    types: tuple[type[_Part], ...],
) -> dict[str, tuple[int, ...]]:
    """Per hook, the indices of the part types, in order, whose hook is not ``_Part``'s
    no-op (``tackle_taken`` defaults to ``kick_taken``, so a part overriding either one
    counts for it). A function of the classes alone: computed once, not for every new
    :class:`Referee` (every reset)."""
    out = {}
    for hook in _HOOKS:
        names = (hook, "kick_taken") if hook == "tackle_taken" else (hook,)
        out[hook] = tuple(
            i
            for i, t in enumerate(types)
            if any(getattr(t, h) is not getattr(_Part, h) for h in names)
        )
    return out


class Referee:
    """All of rcssserver's referees for one match; attaches itself to ``sim``.

    Attributes:
        score: [left goals, right goals].
        goals: (cycle, scoring side, last toucher index or −1) per goal.
        messages: the referee's audio messages as (time, message), e.g. (120, "kick_in_r").
        kick_off_side: the side that takes the current set play (``Stadium``'s kickOffSide).
    """

    def __init__(self, sim: Simulator) -> None:
        self.sim = sim
        self.score = [0, 0]
        self.goals: list[tuple[int, int, int]] = []
        self.messages: list[tuple[int, str]] = []
        self.kick_off_side = LEFT
        self.time_ref = TimeRef(self)
        self.ball_stuck_ref = BallStuckRef(self)
        self.offside_ref = OffsideRef(self)
        self.free_kick_ref = FreeKickRef(self)
        self.touch_ref = TouchRef(self)
        self.catch_ref = CatchRef(self)
        self.foul_ref = FoulRef(self)
        self.illegal_defense_ref = IllegalDefenseRef(self)
        self.parts: tuple[_Part, ...] = (
            self.time_ref,
            self.ball_stuck_ref,
            self.offside_ref,
            self.free_kick_ref,
            self.touch_ref,
            self.catch_ref,
            self.foul_ref,
            self.illegal_defense_ref,
        )
        # per hook, only the parts that override it (the others' hooks are no-ops)
        index = _overriding_index(tuple(map(type, self.parts)))
        self._on = {h: tuple(self.parts[i] for i in ix) for h, ix in index.items()}
        sim.attach_referee(self)

    # --- hooks called by the simulator ---------------------------------------------------
    def kick_taken(self, player: int, accel: float) -> None:
        for part in self._on["kick_taken"]:
            part.kick_taken(player, accel)

    def failed_kick_taken(self, player: int) -> None:
        for part in self._on["failed_kick_taken"]:
            part.failed_kick_taken(player)

    def tackle_taken(self, player: int, accel: float, foul: bool) -> None:
        for part in self._on["tackle_taken"]:
            part.tackle_taken(player, accel, foul)

    def failed_tackle_taken(self, player: int, foul: bool) -> None:
        for part in self._on["failed_tackle_taken"]:
            part.failed_tackle_taken(player, foul)

    def ball_touched(self, player: int) -> None:
        for part in self._on["ball_touched"]:
            part.ball_touched(player)

    def ball_caught(self, player: int) -> None:
        self.audio(GOALIE_CATCH_BALL.of(int(self.sim.side[player])))
        for part in self._on["ball_caught"]:
            part.ball_caught(player)

    def ball_punched(self, player: int) -> None:
        for part in self._on["ball_punched"]:
            part.ball_punched(player)

    def play_mode_changed(self, mode: PlayMode) -> None:
        """``Stadium::changePlayMode`` after the mode is set: hooks, kick-off side, audio."""
        for part in self._on["play_mode_change"]:
            part.play_mode_change(mode)
        if mode in _KICK_OFF_SIDE:
            self.kick_off_side = _KICK_OFF_SIDE[mode]
        if mode not in GOAL:
            self.audio(mode)

    def analyse(self) -> bool:
        """Every referee's analysis of the cycle; True if the play mode changed."""
        before = self.sim.play_mode
        for part in self.parts:
            part.analyse()
        return self.sim.play_mode != before

    def kick_off(self) -> None:
        """``Stadium::kickOff`` (the trainer's ``(start)``): start a half if it is due."""
        sim, p = self.sim, self.sim.params
        ht, extra = p.half_time_cycles, p.extra_half_time_cycles
        normal = ht * p.nr_normal_halfs
        t = sim.time
        due = (
            ht <= 0
            or (t <= normal and t % ht == 0)
            or (t > normal and extra > 0 and (t - normal) % extra == 0)
        )
        if not due:
            return
        cur, h = (t - normal, extra) if t > normal else (t, ht)
        side = LEFT if h <= 0 or (cur // h) % 2 == 0 else RIGHT
        if p.nr_normal_halfs >= 0 and t < ht * p.nr_normal_halfs:
            sim.recover_all()
        self.place_ball(KICK_OFF.of(side), side, 0.0, 0.0)

    # --- Stadium's helpers ------------------------------------------------------------------
    def audio(self, message: str) -> None:
        """A referee message, heard by every player (``sendRefereeAudio``)."""
        self.messages.append((self.sim.time, str(message)))

    def change_mode(self, mode: PlayMode) -> None:
        """``Stadium::changePlayMode``."""
        self.sim.change_mode(mode)

    def place_ball_only(self, side: int, x: float, y: float) -> None:
        """``Stadium::placeBall(side, pos)``: the ball at rest at (x, y); kick-off side."""
        self.sim.place_ball(x, y)
        self.kick_off_side = side

    def place_ball(self, mode: PlayMode, side: int, x: float, y: float) -> None:
        """``Stadium::placeBall(pm, side, pos)``: place the ball, then change the mode."""
        self.place_ball_only(side, x, y)
        self.change_mode(mode)

    def call_half_time(self, side: int, count: int) -> None:
        """``Stadium::callHalfTime``."""
        sim, p = self.sim, self.sim.params
        sim.release_ball()
        self.place_ball(BEFORE_KICK_OFF, side, 0.0, 0.0)
        ht = p.half_time_cycles
        if count < p.nr_normal_halfs:
            sim.set_time(ht * count)
        else:
            sim.set_time(
                ht * p.nr_normal_halfs
                + p.extra_half_time_cycles * (count - p.nr_normal_halfs)
            )
        if count == p.nr_normal_halfs:
            sim.recover_capacity()

    def call_fault(self, fault: SidedMode, side: int, x: float, y: float) -> None:
        """A fault of ``side`` (``callFreeKickFault`` / ``callCatchFault``: ``fault`` is
        ``FREE_KICK_FAULT`` or ``CATCH_FAULT``): the ball at (x, y) truncated to the pitch
        and moved out of ``side``'s penalty area."""
        x, y = move_out_of_penalty(side, *truncate_to_pitch(x, y))
        self.sim.release_ball()
        self.place_ball(fault.of(side), -side, x, y)

    def award_free_kick(self, side: int, x: float, y: float) -> None:
        x, y = move_out_of_penalty(-side, *truncate_to_pitch(x, y))
        self.place_ball(FREE_KICK.of(side), side, x, y)

    def award_goal_kick(self, side: int, x: float, y: float) -> None:
        self.sim.release_ball()
        y = GOAL_AREA_Y if y > 0 else -GOAL_AREA_Y
        x = -GOAL_AREA_X if side == LEFT else GOAL_AREA_X
        self.place_ball(GOAL_KICK.of(side), side, x, y)

    def award_corner_kick(self, side: int, x: float, y: float) -> None:
        self.sim.release_ball()
        m = self.sim.params.ckick_margin
        y = HALF_WIDTH - m if y > 0 else -HALF_WIDTH + m
        x = HALF_LENGTH - m if side == LEFT else -HALF_LENGTH + m
        self.place_ball(CORNER_KICK.of(side), side, x, y)

    def award_kick_in(self, side: int, x: float, y: float) -> None:
        self.sim.release_ball()
        self.place_ball(KICK_IN.of(side), side, *truncate_to_pitch(x, y))

    def award_drop_ball(self, x: float, y: float) -> None:
        self.sim.release_ball()
        x, y = move_out_of_penalty(NEUTRAL, *truncate_to_pitch(x, y))
        self.place_ball(DROP_BALL, NEUTRAL, x, y)
        self.place_players_in_field()
        self.change_mode(PLAY_ON)

    def place_players_in_field(self) -> None:
        """``Stadium::placePlayersInField`` (:meth:`Simulator.place_players_in_field`)."""
        self.sim.place_players_in_field()

    def place_players_in_their_field(self) -> None:
        """``Referee::placePlayersInTheirField``: each team in its half; the other side out
        of the centre circle."""
        sim = self.sim
        rng = sim.rng
        kick_off_offside = (
            sim.params.forbid_kick_off_offside and sim.play_mode in KICK_OFF
        )
        for j in range(sim.n_players):
            side = int(sim.side[j])
            size = float(sim.psize[j])
            x, y = float(sim.pos[1 + j, 0]), float(sim.pos[1 + j, 1])
            if side * x > 0:  # in the opponent half
                if kick_off_offside:
                    x = -size * side
                else:
                    x = (
                        rng.uniform(-HALF_LENGTH, 0.0)
                        if side == LEFT
                        else rng.uniform(0.0, HALF_LENGTH)
                    )
                    y = rng.uniform(
                        -HALF_WIDTH, HALF_WIDTH
                    )  # RArea::randomize: x, then y
            if side != self.kick_off_side:
                r = CENTER_CIRCLE_R + size
                if math.sqrt(x * x + y * y) <= r:
                    x, y = circle_edge(0.0, 0.0, r, x, y)
            sim.move_player_to(j, x, y)

    def clear_players_from_ball(self, side: int) -> None:
        """``Referee::clearPlayersFromBall``: ``side``'s players (NEUTRAL: all) off the ball."""
        sim = self.sim
        mode = sim.play_mode
        bx, by = float(sim.pos[0, 0]), float(sim.pos[0, 1])
        bs = sim.params.ball_size
        near = mode in _NEAR_CLEAR or (
            mode in _FOULS and in_penalty_area(mode.side, bx, by, bs)
        )
        clear = GOAL_AREA_LENGTH if near else CENTER_CIRCLE_R
        indirect = mode in _INDIRECT
        max_x, max_y = HALF_LENGTH + PITCH_MARGIN, HALF_WIDTH + PITCH_MARGIN
        at_corner = abs(bx) > max_x - clear and abs(by) > max_y - clear
        for _ in range(10):
            moved = False
            for j in range(sim.n_players):
                if side != NEUTRAL and sim.side[j] != side:
                    continue
                x, y = float(sim.pos[1 + j, 0]), float(sim.pos[1 + j, 1])
                if indirect and abs(x) >= HALF_LENGTH:
                    continue  # defenders may stand on their goal line
                r = clear + float(sim.psize[j])
                dx, dy = bx - x, by - y  # CArea::inArea: (centre - p).r(), x*x not pow
                if math.sqrt(dx * dx + dy * dy) > r:
                    continue
                nx, ny = circle_edge(bx, by, r + 1.0e-5, x, y)
                if at_corner and abs(nx) > HALF_LENGTH and abs(ny) > HALF_WIDTH:
                    nx, ny = 2 * bx - nx, 2 * by - ny
                if indirect and abs(nx) > HALF_LENGTH:
                    t = (ny - by) / (nx - bx)
                    nx = HALF_LENGTH if nx > 0 else -HALF_LENGTH
                    ny = by + t * (nx - bx)
                if abs(nx) > max_x:
                    ty = abs(r * math.sin(math.acos(min(1.0, (max_x - abs(bx)) / r))))
                    nx = -max_x if nx < 0 else max_x
                    ny = by + (-ty - 1.0e-5 if ny < by else ty + 1.0e-5)
                if abs(ny) > max_y:
                    tx = abs(r * math.sin(math.acos(min(1.0, (max_y - abs(by)) / r))))
                    nx = bx + (-tx - 1.0e-5 if nx < bx else tx + 1.0e-5)
                    ny = -max_y if ny < 0 else max_y
                if abs(nx) > max_x or abs(ny) > max_y:
                    nx, ny = 2 * bx - nx, 2 * by - ny
                sim.place_player(j, nx, ny)  # Player::place: at rest
                moved = True
            if not moved:
                break
            sim.collisions()

    # --- snapshots -----------------------------------------------------------------------
    def get_state(self) -> dict[str, Any]:
        """The referee's whole state (for :meth:`Simulator.get_state`)."""
        return {
            "score": list(self.score),
            "goals": list(self.goals),
            "messages": list(self.messages),
            "kick_off_side": self.kick_off_side,
            "parts": [part.state() for part in self.parts],
        }

    def set_state(self, state: dict[str, Any]) -> None:
        """Restore :meth:`get_state`."""
        self.score = list(state["score"])
        self.goals = list(state["goals"])
        self.messages = list(state["messages"])
        self.kick_off_side = state["kick_off_side"]
        for part, s in zip(self.parts, state["parts"], strict=False):
            part.restore(s)


# --- the env's judge ----------------------------------------------------------------------------
class Verdict(NamedTuple):
    """What the judge made of one cycle."""

    goal: int  #: the side that scored (LEFT, RIGHT), NEUTRAL for no goal
    restarted: bool  #: play restarts: a set play began, or the ball was put back
    out_of_play: (
        bool  #: play stopped in this cycle (the ball out, a foul, an offside, ...)
    )


class Judge:
    """Goals, restarts and half time as the env sees them, with the referee on or off.

    * Referee on (``sim.referee`` set): the :class:`Referee` decides and the judge reads
      its play-mode change — ``goal_l``/``goal_r`` a goal, any change to a mode but
      ``play_on`` a restart, ``play_on`` stopping out of play. When the referee stops for
      half time (``before_kick_off``), the judge puts the players back on their spots and
      kicks off the next half at once (the server's auto mode waits for the clients).
    * Referee off: the judge is the referee, a small one. The ball crossing a goal line
      between the posts is a goal (:func:`cross_goal_line`, the referee's own test);
      beyond a goal line or a touch line (by the ball size) it is out of play, but nothing
      is called. After a goal the players go back to their kick-off spots (the conceding
      team kicks off) and the ball to the centre at rest — unless the episode ends there.

    Either way, a ball that moved farther in the cycle than physics lets it
    (2 · ``ball_speed_max``) was put somewhere: a restart.

    Args:
        params: the match's server parameters.
        place_players: ``place_players(sim, kick_off_side)`` puts the players on their
            start spots with ``kick_off_side`` (LEFT, RIGHT) kicking off (the env's start
            placement, :func:`soccer_env.scenarios.put_players`).
    """

    def __init__(
        self, params: ServerParams, place_players: Callable[[Simulator, int], None]
    ) -> None:
        self.params = params
        self.place_players = place_players
        self._goal_x = HALF_LENGTH + params.ball_size
        self._out_y = HALF_WIDTH + params.ball_size
        #: the square of the farthest a ball moves in a cycle by physics (2 · speed max)
        self.max_ball_step2 = (2.0 * params.ball_speed_max) ** 2

    def judge(
        self,
        sim: Simulator,
        prev_mode: PlayMode,
        prev_ball: tuple[float, float],
        ball: tuple[float, float],
        restart_after_goal: bool,
    ) -> Verdict:
        """The verdict on the cycle just simulated.

        Args:
            sim: the match, after its cycle.
            prev_mode: the play mode before the cycle (before the commands).
            prev_ball: the ball's position before the cycle.
            ball: its position after the cycle.
            restart_after_goal: referee off: restart play after a goal (False where the
                episode ends at it).
        """
        if sim.referee is not None:
            goal, restarted, out_of_play = self._read_referee(sim, prev_mode)
        else:
            goal, restarted, out_of_play = self._referee_off(
                sim, prev_ball, ball, restart_after_goal
            )
        if (
            not restarted
        ):  # a ball moved further than physics can: the referee placed it
            dx, dy = ball[0] - prev_ball[0], ball[1] - prev_ball[1]
            restarted = dx * dx + dy * dy > self.max_ball_step2
        return Verdict(goal, restarted, out_of_play)

    def _read_referee(
        self, sim: Simulator, prev_mode: PlayMode
    ) -> tuple[int, bool, bool]:
        mode = sim.play_mode
        goal, restarted, out_of_play = NEUTRAL, False, False
        if mode != prev_mode:
            if mode in GOAL:
                goal = mode.side
            restarted = mode != PLAY_ON
            out_of_play = prev_mode == PLAY_ON and mode != PLAY_ON
        if mode == BEFORE_KICK_OFF:
            self.start_half(sim)
            restarted = True
        return goal, restarted, out_of_play

    def _referee_off(
        self,
        sim: Simulator,
        prev_ball: tuple[float, float],
        ball: tuple[float, float],
        restart_after_goal: bool,
    ) -> tuple[int, bool, bool]:
        bx, by = ball
        goal = NEUTRAL
        if abs(bx) > self._goal_x:
            goal = goal_scored(
                prev_ball, ball, self.params.ball_size, self.params.goal_width
            )
        out_of_play = abs(bx) > self._goal_x or abs(by) > self._out_y
        restarted = False
        if goal and restart_after_goal:
            self.restart(sim, kick_off_side=-goal)
            restarted = True
        return goal, restarted, out_of_play

    def restart(self, sim: Simulator, kick_off_side: int) -> None:
        """Referee off, after a goal: kick-off spots again and the ball at the centre."""
        self.place_players(sim, kick_off_side)
        sim.move_ball(0.0, 0.0)

    def start_half(self, sim: Simulator) -> None:
        """The referee stopped for half time: players to their spots, then the kick-off."""
        ht = self.params.half_time_cycles
        half = sim.time // ht if ht > 0 else 0
        self.place_players(sim, LEFT if half % 2 == 0 else RIGHT)
        sim.kick_off()
