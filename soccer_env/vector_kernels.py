"""numba kernels of the batched env (:mod:`soccer_env.vector_env`): one call per step
each, looping over all matches.

Every array has the match as its first axis (``pos[m]`` is match m's (n + 1, 2) object
positions, as :class:`~soccer_env.simulator.Simulator` holds them); per-player constants
(sizes, decays, noise amplitudes) are shared, since all matches of a batch have the same
roster and parameters. The per-match work calls the simulator's own kernels
(:mod:`soccer_env.kernels`) on the match's slices, in the order of ``Simulator.step``, so
a batched cycle is bitwise the single simulator's.

Random numbers: each match keeps its own ``numpy.random.Generator`` (PCG64), seeded as
the single env seeds it. The kernels draw from it through the bit generator's C
``next_double`` (``bit_generator.ctypes``), called with the address of that match's
state: it is the very function ``Generator.random()`` calls, so the draws are the ones
the single simulator makes, in the same order, and Python-side draws (tackles, catches)
continue the same stream. The function's address is an argument of the kernels that
draw (``next_double``: :data:`NEXT_DOUBLE_ADDRESS`, called through a pointer by
:func:`_next`), not a constant of their code, so they are cached like the others.
"""

from __future__ import annotations

import ctypes
import math

import numpy as np

from soccer_env import kernels
from soccer_env import obs_kernels
from soccer_env.geometry import DEG2RAD
from soccer_env.kernels import njit
from soccer_env.params import (
    CENTER_CIRCLE_R,
    EPS,
    GOAL_AREA_LENGTH,
    GOAL_POST_RADIUS,
    HALF_LENGTH,
    HALF_WIDTH,
    PENALTY_AREA_LENGTH,
    PENALTY_AREA_WIDTH,
    PITCH_LENGTH,
    PITCH_WIDTH,
)
from soccer_env.referee import (
    AFTER_BACKPASS_WAIT,
    AFTER_CATCH_FAULT_WAIT,
    AFTER_FOUL_WAIT,
    AFTER_FREE_KICK_FAULT_WAIT,
    AFTER_GOAL_WAIT,
    AFTER_OFFSIDE_WAIT,
    CLEAR_PLAYER_TIME,
    OFFSIDE_CIRCLE_R,
    PEN_X,
    PEN_Y,
)
from soccer_env import vector_match

#: the C function behind ``Generator.random()`` for PCG64 (the same for every instance)
NEXT_DOUBLE = np.random.PCG64().ctypes.next_double

# mode classes of Simulator.step
BEFORE_KICK_OFF, STOPPAGE, PLAYING, TIME_OVER = range(4)
# why a match left the compiled cycle (``slow[m]``): not at all, a kick the referee hears,
# a tackle, catch or move that needs the simulator's code, the referee or the env's
# bookkeeping (anything but a quiet play_on cycle)
FAST, SLOW_KICK, SLOW_COMMAND, SLOW_REFEREE = range(4)
# the cycles settle_fast can run, per play mode: none, play_on, a kick-off, a direct set
# play (kick-in, free kick, corner kick), an indirect free kick, waiting for the kick;
# the stoppages after a goal and after a free-kick fault of the left / right team; a
# goal kick of the left / right team; and the stoppages after an offside, a back pass,
# a catch fault and a foul (charge or push) of the left / right team
(
    NOT_QUIET,
    QUIET_PLAY_ON,
    QUIET_KICK_OFF,
    QUIET_SET_PLAY,
    QUIET_INDIRECT,
    QUIET_AFTER_GOAL,
    QUIET_FAULT_L,
    QUIET_FAULT_R,
    QUIET_GOAL_KICK_L,
    QUIET_GOAL_KICK_R,
    QUIET_OFFSIDE_L,
    QUIET_OFFSIDE_R,
    QUIET_BACK_PASS_L,
    QUIET_BACK_PASS_R,
    QUIET_CATCH_FAULT_L,
    QUIET_CATCH_FAULT_R,
    QUIET_FOUL_L,
    QUIET_FOUL_R,
) = range(18)
CLEAR_TRIES = 10  # Referee.clear_players_from_ball: rounds of moving and collisions
# the referee's events the compiled cycle ran itself (``events[m]`` after settle_fast):
# none, the stuck ball's drop ball (BallStuckRef: drop_ball, play_on), a goal (TouchRef)
NO_EVENT, EV_DROP_BALL, EV_GOAL, EV_KICK_OFF, EV_TOUCH = range(5)
# reward terms the compiled cycle computes (others: the terms' own code)
TERM_SCORING, TERM_BALL_PROGRESS, TERM_POSSESSION, TERM_FIRST_TOUCH = range(4)


def next_double_address(rng: np.random.Generator) -> int:
    """The address of ``rng``'s ``next_double`` function (PCG64's is :data:`NEXT_DOUBLE`)."""
    return ctypes.cast(rng.bit_generator.ctypes.next_double, ctypes.c_void_p).value or 0


def state_address(rng: np.random.Generator) -> int:
    """The address of ``rng``'s bit generator state (what ``next_double`` takes)."""
    return int(rng.bit_generator.ctypes.state_address)


#: the address of :data:`NEXT_DOUBLE` (the ``next_double`` argument of the kernels)
NEXT_DOUBLE_ADDRESS: int = ctypes.cast(NEXT_DOUBLE, ctypes.c_void_p).value or 0

try:  # pragma: no cover - exercised implicitly
    from llvmlite import ir  # type: ignore[import-untyped]
    from numba.core import cgutils
    from numba.core import types as nb_types
    from numba.extending import intrinsic
except ImportError:  # pragma: no cover - without numba the kernels run as Python

    def _next(fn: int, state: int) -> float:
        """PCG64's ``next_double`` on the bit generator state at ``state``."""
        return float(NEXT_DOUBLE(int(state)))

else:

    @intrinsic
    def _next(typingctx, fn, state):  # type: ignore[no-untyped-def]
        """``double fn(void *state)``: the ``next_double`` at address ``fn`` (an
        integer) on the bit generator state at address ``state``."""
        if not isinstance(fn, nb_types.Integer) or not isinstance(
            state, nb_types.Integer
        ):
            return None
        sig = nb_types.float64(fn, state)

        def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
            fnty = ir.FunctionType(ir.DoubleType(), [cgutils.voidptr_t])
            f = builder.inttoptr(args[0], fnty.as_pointer())
            return builder.call(f, [builder.inttoptr(args[1], cgutils.voidptr_t)])

        return sig, codegen


@njit(cache=True)
def decode_commands(buf, goalie, lo, hi, n_select, kind_map, kind, a0, a1, bad):
    """The "commands" actions of every match → ``Simulator.act`` arrays (per match:
    ``obs_kernels.commands_to_sim``); ``bad[m]`` is the first non-finite row (−1: none)."""
    for m in range(buf.shape[0]):
        bad[m] = obs_kernels.commands_to_sim(
            buf[m], goalie, lo, hi, n_select, kind_map, kind[m], a0[m], a1[m]
        )


@njit(cache=True)
def decode_table(buf, goalie, t_kind, t_a0, t_a1, catch_kind, noop_kind, kind, a0, a1):
    """The "discrete" actions of every match → ``Simulator.act`` arrays."""
    for m in range(buf.shape[0]):
        obs_kernels.table_to_sim(
            buf[m],
            goalie,
            t_kind,
            t_a0,
            t_a1,
            catch_kind,
            noop_kind,
            kind[m],
            a0[m],
            a1[m],
        )


@njit(cache=True)
def cycle_motion(
    cls,
    play_on,
    holder,
    addr,
    next_double,
    pos,
    vel,
    acc,
    body,
    body_c,
    neck,
    neck_c,
    stamina,
    effort,
    leg_on,
    leg_power,
    leg_dir,
    leg_rate,
    leg_busy,
    turn_neck_done,
    dash_cycles,
    tackle_cycles,
    foul_cycles,
    command_done,
    dash_count,
    collided,
    post_collided,
    touched,
    overlap,
    extra_stamina,
    dash_power_rate,
    psize,
    slowness,
    rand,
    accel_max,
    speed_max,
    size,
    decays,
    post_radius,
    post_x,
    post_y,
    min_power,
    max_power,
    player_rand,
    any_rand,
):
    """Steps 1 and 2 of ``Simulator.step`` for every match with ``cls[m] >= 0``: dash
    effects, command flags, then by mode class (``cls``: BEFORE_KICK_OFF, STOPPAGE,
    PLAYING, TIME_OVER) the angles commit and players stop, or objects accelerate, get
    noise, move (posts), decay and collide ("rcss" model). ``touched[m]`` gets the
    players the ball touched in the collisions (the referee is told afterwards) and
    ``overlap[m]`` whether the collision pass ran. The held ball, the referee, the clock
    and stamina are the caller's (between this and :func:`cycle_stamina`)."""
    n_m = pos.shape[0]
    n = stamina.shape[1]
    u_dash = np.zeros(n)
    zeros_n = np.zeros(n)
    u_noise = np.empty((n + 1, 2))
    u8 = np.empty(8)
    for m in range(n_m):
        c = cls[m]
        if c < 0:
            continue
        a = addr[m]
        # 1. dash effects (Simulator._apply_dash_effects)
        any_on = False
        for i in range(n):
            if leg_on[m, i, 0] or leg_on[m, i, 1]:
                any_on = True
                break
        if any_on:
            if player_rand:
                for i in range(n):
                    u_dash[i] = _next(next_double, a)
                u = u_dash
            else:
                u = zeros_n
            kernels.dash_effects(
                leg_on[m],
                leg_power[m],
                leg_dir[m],
                leg_rate[m],
                stamina[m],
                extra_stamina,
                effort[m],
                dash_power_rate,
                pos[m],
                vel[m],
                acc[m],
                body[m],
                body_c[m],
                psize,
                slowness,
                rand,
                u,
                min_power,
                max_power,
                dash_count[m],
            )
        kernels.reset_command_flags(
            leg_on[m],
            leg_busy[m],
            turn_neck_done[m],
            dash_cycles[m],
            tackle_cycles[m],
            foul_cycles[m],
            command_done[m],
        )
        overlap[m] = False
        if c == BEFORE_KICK_OFF:  # Simulator._turn_objects
            for i in range(n):
                body_c[m, i] = body[m, i]
                neck_c[m, i] = neck[m, i]
                vel[m, 1 + i, 0] = 0.0
                vel[m, 1 + i, 1] = 0.0
                acc[m, 1 + i, 0] = 0.0
                acc[m, 1 + i, 1] = 0.0
        elif (
            c == STOPPAGE or c == PLAYING
        ):  # Simulator._move_objects, "rcss" collisions
            kernels.accelerate(acc[m], vel[m], pos[m], accel_max, speed_max, slowness)
            for i in range(n):
                body_c[m, i] = body[m, i]
                neck_c[m, i] = neck[m, i]
            if any_rand:
                for o in range(n + 1):
                    u_noise[o, 0] = _next(next_double, a)
                    u_noise[o, 1] = _next(next_double, a)
                kernels.add_noise(vel[m], rand, u_noise)
            for o in range(n + 1):
                collided[m, o] = False
                post_collided[m, o] = False
            kernels.move_objects(
                pos[m],
                vel[m],
                size,
                post_radius,
                post_x,
                post_y,
                post_collided[m],
                _next(next_double, a),
            )
            kernels.decay(vel[m], acc[m], decays)
            if kernels.any_overlap(pos[m], size, holder[m]):
                overlap[m] = True
                for i in range(n):
                    touched[m, i] = 0
                for k in range(8):
                    u8[k] = _next(next_double, a)
                kernels.collisions_rcss(
                    pos[m],
                    vel[m],
                    size,
                    holder[m],
                    play_on[m],
                    collided[m],
                    touched[m],
                    u8,
                )


@njit(cache=True)
def act_basic(
    kind,
    a0,
    a1,
    kick_allowed,
    addr,
    next_double,
    command_done,
    leg_on,
    leg_busy,
    leg_power,
    leg_dir,
    leg_rate,
    dash_cycles,
    pos,
    vel,
    acc,
    body,
    body_c,
    kick_accel,
    kick_state,
    kicks,
    extra,
    inertia,
    rand,
    kickable_area,
    psize,
    kick_power_rate,
    kickable_margin,
    kick_rand,
    dash_limits,
    turn_limits,
    kick_limits,
    ball_size,
    ball_speed_max,
    ball_decay,
    side_dash_rate,
    back_dash_rate,
    player_rand,
    any_kick_rand,
    turn_kind,
    kick_kind,
    dash_kind,
    tackle_kind,
):
    """``Simulator.act``'s dashes, turns and kicks for every match (its draws, then
    ``kernels.main_commands``); ``kicks[m]``: match m kicked (the caller tells the
    referee, ``Simulator._after_kicks``), ``extra[m]``: it has tackles, catches or moves
    (the caller runs them)."""
    n = kind.shape[1]
    rand_t = np.zeros(n)
    zeros_n = np.zeros(n)
    u_kick = np.zeros((n, 2))
    zeros_n2 = np.zeros((n, 2))
    for m in range(kind.shape[0]):
        basic = False
        turns = False
        has_kick = False
        has_extra = False
        for i in range(n):
            k = kind[m, i]
            if k >= dash_kind and k <= kick_kind:
                basic = True
                if k == turn_kind:
                    turns = True
                elif k == kick_kind:
                    has_kick = True
            elif k >= tackle_kind:
                has_extra = True
        kicks[m] = False
        extra[m] = has_extra
        if not basic:
            continue
        a = addr[m]
        if player_rand and turns:
            for i in range(n):
                rand_t[i] = _next(next_double, a)
            rt = rand_t
        else:
            rt = zeros_n
        if has_kick and any_kick_rand:
            for i in range(n):
                u_kick[i, 0] = _next(next_double, a)
                u_kick[i, 1] = _next(next_double, a)
            uk = u_kick
        else:
            uk = zeros_n2
        for i in range(n):
            kick_accel[m, i, 0] = 0.0
            kick_accel[m, i, 1] = 0.0
            kick_state[m, i] = 0
        kernels.main_commands(
            kind[m],
            a0[m],
            a1[m],
            command_done[m],
            leg_on[m],
            leg_busy[m],
            leg_power[m],
            leg_dir[m],
            leg_rate[m],
            dash_cycles[m],
            pos[m],
            vel[m],
            acc[m],
            body[m],
            body_c[m],
            inertia,
            rand,
            kickable_area,
            psize,
            kick_power_rate,
            kickable_margin,
            kick_rand,
            kick_allowed[m],
            rt,
            uk,
            kick_accel[m],
            kick_state[m],
            dash_limits,
            turn_limits,
            kick_limits,
            ball_size,
            ball_speed_max,
            ball_decay,
            side_dash_rate,
            back_dash_rate,
        )
        kicks[m] = has_kick


@njit(cache=True)
def _offside_marks(
    m, k, accel, no_marks, ints, flts, cand, cand_x, cand_y, pos, pside, unum
):  # fmt: skip
    """``OffsideRef._mark`` of player k's kick (``accel``: its acceleration) or touch
    (0) in match m at the cycle's time, the kicker no candidate: a second one in the
    same cycle leaves no kicker side and no candidates; else the marks — the players
    of the kicker's side beyond the line (the second-last defender or the ball, the
    further; none where ``no_marks``: a kick-in, a corner kick), with the line and
    their y."""
    n = pside.shape[0]
    t = ints[m, vector_match.TIME]
    side = pside[k]
    if (
        ints[m, vector_match.OFF_KICK_TIME] == t
        and ints[m, vector_match.OFF_KICK_STOPPAGE] == ints[m, vector_match.STOPPAGE]
    ):
        ints[m, vector_match.OFF_KICKER_SIDE] = 0  # NEUTRAL
        for j in range(n):
            cand[m, j] = False
        return
    if ints[m, vector_match.OFF_KICK_TIME] != t:
        flts[m, vector_match.OFF_KICK_ACCEL] = 0.0
    ints[m, vector_match.OFF_KICK_TIME] = t
    ints[m, vector_match.OFF_KICK_STOPPAGE] = ints[m, vector_match.STOPPAGE]
    if flts[m, vector_match.OFF_KICK_ACCEL] < accel:
        ints[m, vector_match.OFF_KICKER_SIDE] = int(side)
        flts[m, vector_match.OFF_KICK_ACCEL] = accel
    for j in range(n):
        cand[m, j] = False
    first = 0.0
    second = 0.0
    for j in range(n):
        if pside[j] == -side:
            x = pos[m, 1 + j, 0] * side
            if x > second:
                second = x
                if second > first:
                    first, second = second, first
    line = second  # max(second, ball x), the first of equals
    bxs = pos[m, 0, 0] * side
    if bxs > line:
        line = bxs
    for j in range(0 if no_marks else n):  # none at kick-ins, corners
        if pside[j] == side and pos[m, 1 + j, 0] * side > line and unum[j] != unum[k]:
            cand[m, j] = True
            cand_x[m, j] = line * side
            cand_y[m, j] = pos[m, 1 + j, 1]


@njit(cache=True)
def _touch_ref_kick(m, k, accel, ints, flts, pos, out_x):
    """``TouchRef.kick_taken`` of player k's kick (``accel``) or touch (0) in match m
    at the cycle's time: the indirect kicker, the last toucher (the strongest kick of
    the cycle); nothing with the ball beyond the goal lines (``out_x``)."""
    if abs(pos[m, 0, 0]) > out_x:
        return
    t = ints[m, vector_match.TIME]
    last_ind = ints[m, vector_match.LAST_INDIRECT]
    if last_ind != -1 and last_ind != k:
        ints[m, vector_match.LAST_INDIRECT] = -1
        ints[m, vector_match.INDIRECT_MODE] = 0
    if ints[m, vector_match.INDIRECT_MODE] != 0:
        ints[m, vector_match.LAST_INDIRECT] = k
    lt_time = ints[m, vector_match.LAST_TOUCHED_TIME]
    if lt_time == t and flts[m, vector_match.LAST_TOUCHED_ACCEL] <= accel:
        ints[m, vector_match.LAST_TOUCHED] = k
        flts[m, vector_match.LAST_TOUCHED_ACCEL] = accel
    elif lt_time < t:
        ints[m, vector_match.LAST_TOUCHED] = k
        ints[m, vector_match.LAST_TOUCHED_TIME] = t
        flts[m, vector_match.LAST_TOUCHED_ACCEL] = accel


@njit(cache=True)
def _catch_ref_touch(m, side, catch_touched, ints):
    """``CatchRef._touch`` of a player of ``side`` in match m: that side touched the
    ball this cycle; once both have, no passers. True while only one side has."""
    catch_touched[m, 0 if side > 0.0 else 1] = True
    if catch_touched[m, 0] and catch_touched[m, 1]:
        ints[m, vector_match.LAST_PASSER] = -1
        ints[m, vector_match.BEFORE_LAST_PASSER] = -1
        return False
    return True


@njit(cache=True)
def take_kicks(
    kicks,
    kick_state,
    kick_accel,
    ints,
    flts,
    cand,
    cand_x,
    cand_y,
    catch_touched,
    kicked,
    pos,
    dash_count,
    pside,
    unum,
    play_on_code,
    starts_play,
    no_marks,
    referee_fast,
    use_offside,
    free_kick_faults,
    out_x,
    restarted,
):
    """The referee's hooks of a kick taken in play_on or as a set play's kick
    (``Simulator._after_kicks``), for every match where one player's kick took effect
    and no other did: what ``OffsideRef``, ``FreeKickRef``, ``TouchRef`` and
    ``CatchRef`` keep of it (``vector_match``'s columns; the offside candidates in
    ``cand``, ``cand_x``, ``cand_y``), the ball released. Such a match gets
    ``kicked[m, i] = True`` (the kicker: ``Simulator.kicked_by``) and ``kicks[m] =
    False``, so that :func:`act_extra` does not hand it to the simulator's code; failed
    kicks beside it are heard by ``OffsideRef._intentional`` alone, and only for its
    candidates.

    A set play's kick (``starts_play[mode]``: kick-off, kick-in, free kick, corner kick,
    indirect free kick) starts play: ``OffsideRef`` marks (not at a kick-in or a corner:
    ``no_marks[mode]``), ``FreeKickRef`` takes the kicker as its taker and changes the
    mode to play_on, whose hooks stop its timer; then ``TouchRef`` and ``CatchRef`` hear
    the kick in play_on. Such a match gets ``restarted[m] = True``: the caller adds what
    the referee's Python state keeps of the change (the mode's name, the goal-kick
    count, the message). Left to the simulator's code (``kicks[m]`` kept): a kick in
    another mode (a goal kick), two kicks taken in the cycle, a failed one by an
    offside candidate, a kicker who is one (the offside is called), a set-play taker's
    fault (``free_kick_faults``), or a referee this kernel does not know
    (``referee_fast`` false)."""
    n = kick_state.shape[1]
    for m in range(kick_state.shape[0]):
        restarted[m] = False
        for i in range(n):
            kicked[m, i] = False
        if not kicks[m] or not referee_fast:
            continue
        code = ints[m, vector_match.MODE]
        set_play = starts_play[code]
        if code != play_on_code and not set_play:
            continue
        k = -1
        alone = True
        for i in range(n):
            s = kick_state[m, i]
            if s == 1:
                if k < 0:
                    k = i
                else:
                    alone = False  # two kicks
            elif s != 0 and use_offside and cand[m, i]:
                alone = False  # a failed kick: OffsideRef._intentional may call it
        if k < 0 or not alone:
            continue
        if use_offside and cand[m, k]:
            continue  # OffsideRef._mark: the offside is called
        fk_taken = ints[m, vector_match.FK_TAKEN] != 0
        taker = ints[m, vector_match.FK_TAKER]
        if (
            fk_taken
            and taker == k
            and free_kick_faults
            and dash_count[m, k] > ints[m, vector_match.FK_TAKER_DASHES]
        ):
            continue  # FreeKickRef: the taker's fault
        ax = kick_accel[m, k, 0]
        ay = kick_accel[m, k, 1]
        accel = math.sqrt(ax * ax + ay * ay)  # simulator._speed
        _kick_heard(
            m, k, accel, set_play, no_marks[code], ints, flts, cand, cand_x, cand_y,
            catch_touched, pos, dash_count, pside, unum, out_x, use_offside,
            free_kick_faults, play_on_code,
        )  # fmt: skip
        restarted[m] = set_play
        # Simulator._after_kicks
        ints[m, vector_match.HOLDER] = -1
        kicked[m, k] = True
        kicks[m] = False


@njit(cache=True)
def _kick_heard(
    m, k, accel, set_play, no_marks, ints, flts, cand, cand_x, cand_y, catch_touched,
    pos, dash_count, pside, unum, out_x, use_offside, free_kick_faults, play_on_code,
):  # fmt: skip
    """``Referee.kick_taken`` of player k's kick (``accel``: its acceleration) in
    match m, in play_on or as the kick of a set play (``set_play``) that starts play,
    as far as :func:`take_kicks` runs it (the kicker no offside candidate, no taker's
    fault due): ``OffsideRef``'s marks (none where ``no_marks``), ``FreeKickRef`` (a set
    play's taker and the change to play_on with its hooks; in play_on the taken flag
    dropped), ``TouchRef``, ``CatchRef``."""
    t = ints[m, vector_match.TIME]
    if use_offside:  # OffsideRef.kick_taken: the marks
        _offside_marks(
            m, k, accel, no_marks, ints, flts, cand, cand_x, cand_y, pos, pside, unum
        )
    if set_play:  # FreeKickRef.kick_taken: the taker, play on (its mode hooks)
        ints[m, vector_match.FK_TAKEN] = 1
        ints[m, vector_match.FK_TAKER] = k
        ints[m, vector_match.FK_TAKER_DASHES] = dash_count[m, k]
        ints[m, vector_match.MODE] = play_on_code
        ints[m, vector_match.KICK_TIMER] = -1
    elif ints[m, vector_match.FK_TAKEN] != 0 and not (
        ints[m, vector_match.FK_TAKER] == k and free_kick_faults
    ):  # ... in play_on
        ints[m, vector_match.FK_TAKEN] = 0
    _touch_ref_kick(m, k, accel, ints, flts, pos, out_x)  # TouchRef.kick_taken
    if _catch_ref_touch(m, pside[k], catch_touched, ints):  # CatchRef.kick_taken
        if ints[m, vector_match.LAST_PASSER] != k:
            ints[m, vector_match.BEFORE_LAST_PASSER] = ints[m, vector_match.LAST_PASSER]
            ints[m, vector_match.LAST_PASSER] = k
        ints[m, vector_match.LAST_PASSER_TIME] = t


@njit(cache=True)
def _in_offside_reach(pos, i, area):
    """``OffsideRef._intentional``'s test: the ball within ``area`` of player i."""
    dx = pos[0, 0] - pos[1 + i, 0]
    dy = pos[0, 1] - pos[1 + i, 1]
    return dx * dx + dy * dy < area * area


@njit(cache=True)
def _tackle_heard_quietly(
    m, i, ints, cand, kicked, tackled, pos, pside, kickable_area, use_offside,
    free_kick_faults, dash_count, play_on_code, starts_play,
):  # fmt: skip
    """Whether player i's tackle with a chance (foul off) in match m can run in
    :func:`_take_tackle`: in play_on or a set play waiting for the kick that starts
    play (``starts_play``, as :func:`take_kicks` runs it); the first ball contact of
    the match's cycle (no kick taken, no tackle won before it); the tackler no offside
    candidate (whose failure ``OffsideRef._intentional`` and whose success ``_mark``
    may call); no set-play taker's fault due (``FreeKickRef``); nobody of the other
    side with the ball kickable (``FoulRef.tackle_taken``'s charges, which draw)."""
    code = ints[m, vector_match.MODE]
    if not (code == play_on_code or starts_play[code]) or tackled:
        return False
    if use_offside and cand[m, i]:
        return False
    n = pside.shape[0]
    for j in range(n):
        if kicked[m, j]:
            return False
    if (
        ints[m, vector_match.FK_TAKEN] != 0
        and ints[m, vector_match.FK_TAKER] == i
        and free_kick_faults
        and dash_count[m, i] > ints[m, vector_match.FK_TAKER_DASHES]
    ):
        return False
    bx, by = pos[m, 0, 0], pos[m, 0, 1]
    for j in range(n):
        if pside[j] != pside[i]:
            dx = bx - pos[m, 1 + j, 0]
            dy = by - pos[m, 1 + j, 1]
            if dx * dx + dy * dy <= kickable_area[j] ** 2:  # Simulator.kickable
                return False
    return True


@njit(cache=True)
def _take_tackle(
    m, i, prob, direction, rx, ry, ints, flts, cand, cand_x, cand_y, catch_touched,
    kicked, addr, next_double, pos, vel, acc, body_c, dash_count, pside, unum,
    no_marks, out_x, kick_rand, use_offside, free_kick_faults, play_on_code, consts,
):  # fmt: skip
    """``Simulator._tackle`` (foul off) of player i in match m past its reach test
    (``prob`` < 1; ball at ``rx``, ``ry`` in his body frame), where
    :func:`_tackle_heard_quietly` holds: the success draw; a failure is heard by
    nobody; a success kicks the ball (the direction's power, the tackle noise: the
    simulator's floats and draws) and is heard as :func:`take_kicks` hears a kick
    (``OffsideRef``'s marks, ``FreeKickRef`` — a set play's kick starts play —,
    ``TouchRef``, ``CatchRef``; no opponent has the ball, so ``FoulRef`` does
    nothing). ``consts``: tackle_rand_factor, max_tackle_power, max_back_tackle_power,
    tackle_power_rate, minmoment, maxmoment, ball_speed_max, ball_decay. Returns
    whether the tackle won the ball."""
    if not _next(next_double, addr[m]) < 1.0 - prob:  # Simulator._tackle_succeeds
        return False
    (rand_factor, max_power, max_back_power, power_rate, min_moment, max_moment,
     ball_speed_max, ball_decay) = consts  # fmt: skip
    body = body_c[m, i]
    ang = min(max(direction, min_moment), max_moment) * DEG2RAD
    eff = (
        max_back_power + (max_power - max_back_power) * (1.0 - abs(ang) / math.pi)
    ) * power_rate
    eff *= 1.0 - 0.5 * abs(math.atan2(ry, rx)) / math.pi
    ax = eff * math.cos(ang + body)
    ay = eff * math.sin(ang + body)
    if kick_rand[i] > 0:  # _polar_noise: polar(U[0, max_rand], U[-pi, pi])
        bvx, bvy = vel[m, 0, 0], vel[m, 0, 1]
        speed_rate = 0.5 + 0.5 * math.sqrt(bvx * bvx + bvy * bvy) / (
            ball_speed_max * ball_decay
        )
        max_rand = kick_rand[i] * rand_factor * (0.5 + 0.5 * (1.0 - prob) + speed_rate)
        if max_rand > 0:  # rows with rmax = 0 draw nothing
            r = 0.0 + max_rand * _next(next_double, addr[m])
            th = -math.pi + (math.pi - -math.pi) * _next(next_double, addr[m])
            ax += r * math.cos(th)
            ay += r * math.sin(th)
    ints[m, vector_match.HOLDER] = -1
    acc[m, 0, 0] += ax
    acc[m, 0, 1] += ay
    kicked[m, i] = True
    accel = math.sqrt(ax * ax + ay * ay)  # Referee.tackle_taken(i, _speed(acc))
    code = ints[m, vector_match.MODE]
    _kick_heard(
        m, i, accel, code != play_on_code, no_marks[code], ints, flts, cand, cand_x,
        cand_y, catch_touched, pos, dash_count, pside, unum, out_x, use_offside,
        free_kick_faults, play_on_code,
    )  # fmt: skip
    return True


@njit(cache=True)
def act_extra(
    kind,
    a0,
    kicks,
    kick_state,
    cand,
    ints,
    catch_mode_ok,
    move_mode,
    free_kick_mode,
    command_done,
    leg_busy,
    tackle_cycles,
    catch_ban,
    pos,
    body_c,
    goalie,
    catch_stretch,
    use_offside,
    offside_area,
    tackle_dist,
    tackle_back_dist,
    tackle_width,
    tackle_exponent,
    tackle_cycles_p,
    catch_ban_cycle,
    min_catch_angle,
    max_catch_angle,
    catchable_l,
    catchable_w,
    tackle_kind,
    catch_kind,
    move_kind,
    slow,
    resume,
    tackles_fast,
    kicked,
    tackled,
    addr,
    next_double,
    vel,
    acc,
    flts,
    cand_x,
    cand_y,
    catch_touched,
    dash_count,
    pside,
    unum,
    no_marks,
    out_x,
    kickable_area,
    kick_rand,
    free_kick_faults,
    play_on_code,
    starts_play,
    tackle_refused,
    tackle_consts,
):
    """The rest of ``Simulator.act`` (after :func:`act_basic`) where the referee hears
    nothing, for every match; ``slow[m]`` says where the simulator's code must take over.

    ``SLOW_KICK``: a kick the referee acts on (one taken, or one out of reach by an
    offside candidate near the ball: ``OffsideRef._intentional``); the caller runs
    ``Simulator._after_kicks`` and every tackle, catch and move. Otherwise the tackles,
    catches and moves run here in player order while they are quiet — a tackle with
    no chance (``prob >= 1``, its failure heard by no offside check), a field player's
    or a banned goalie's catch, a catch out of the catchable area, a refused move; at
    the first one that is not, ``slow[m] = SLOW_COMMAND`` and ``resume[m]`` is that
    player (nothing of his is done here: the caller runs ``_act_rest`` from him).
    ``cand[m, i]``: player i is an offside candidate (``OffsideRef.candidates``).

    With ``tackles_fast`` (the batched env, where :func:`take_kicks` runs the kicks'
    hooks) a tackle with a chance runs here too where the referee's answer is known
    before its draw (:func:`_tackle_heard_quietly`): :func:`_take_tackle` draws, and a
    success kicks the ball (``kicked[m, i]``, ``tackled[m]``) and is heard as a kick
    (a set play's starts play). The other arguments after ``resume`` are those of that path (unread without
    it: the single env's ``quiet_cycle`` passes stand-ins of the right types).
    """
    n = kind.shape[1]
    for m in range(kind.shape[0]):
        slow[m] = FAST
        resume[m] = -1
        tackled[m] = False
        if kicks[m]:
            for i in range(n):
                s = kick_state[m, i]
                if s == 1 or (
                    s == -1
                    and use_offside
                    and cand[m, i]
                    and _in_offside_reach(pos[m], i, offside_area)
                ):
                    slow[m] = SLOW_KICK
                    break
            if slow[m] != FAST:
                continue
        for i in range(n):
            k = kind[m, i]
            if k < tackle_kind or command_done[m, i]:
                continue
            code = ints[m, vector_match.MODE]  # a tackle before may have started play
            quiet = True
            if k == tackle_kind:  # Simulator._tackle (foul = False)
                rx0 = pos[m, 0, 0] - pos[m, 1 + i, 0]
                ry0 = pos[m, 0, 1] - pos[m, 1 + i, 1]
                r = math.sqrt(rx0 * rx0 + ry0 * ry0)
                t = math.atan2(ry0, rx0) - body_c[m, i]
                rx, ry = r * math.cos(t), r * math.sin(t)
                td = tackle_dist if rx > 0.0 else tackle_back_dist
                chance = refused = False
                if abs(td) > 1.0e-5:
                    prob = (abs(rx) / td) ** tackle_exponent + (
                        abs(ry) / tackle_width
                    ) ** tackle_exponent
                    if prob < 1.0:  # the success draw
                        refused = tackle_refused[code]
                        chance = quiet = tackles_fast and (
                            refused
                            or _tackle_heard_quietly(
                                m, i, ints, cand, kicked, tackled[m], pos, pside,
                                kickable_area, use_offside, free_kick_faults,
                                dash_count, play_on_code, starts_play,
                            )
                        )  # fmt: skip
                    elif (
                        use_offside
                        and cand[m, i]
                        and _in_offside_reach(pos[m], i, offside_area)
                    ):
                        quiet = False  # failed_tackle_taken may call offside
                if quiet:
                    command_done[m, i] = True
                    leg_busy[m, i, 0] = True
                    leg_busy[m, i, 1] = True
                    tackle_cycles[m, i] = tackle_cycles_p
                if chance and refused:  # the draw; the tackle is refused either way
                    _next(next_double, addr[m])
                elif chance:
                    tackled[m] = _take_tackle(
                        m, i, prob, a0[m, i], rx, ry, ints, flts, cand, cand_x, cand_y,
                        catch_touched, kicked, addr, next_double, pos, vel, acc,
                        body_c, dash_count, pside, unum, no_marks, out_x, kick_rand,
                        use_offside, free_kick_faults, play_on_code, tackle_consts,
                    )  # fmt: skip
            elif k == catch_kind:  # Simulator._catch
                if goalie[i] and catch_ban[m, i] <= 0 and catch_mode_ok[code]:
                    d = min(max(a0[m, i], min_catch_angle), max_catch_angle)
                    ang = body_c[m, i] + d * DEG2RAD  # deg2rad, as Simulator._catch
                    rx0 = pos[m, 0, 0] - pos[m, 1 + i, 0]
                    ry0 = pos[m, 0, 1] - pos[m, 1 + i, 1]
                    r = math.sqrt(rx0 * rx0 + ry0 * ry0)
                    t = math.atan2(ry0, rx0) - ang
                    rx, ry = r * math.cos(t), r * math.sin(t)
                    delta = catchable_l * (catch_stretch[i] - 1.0)
                    l_max = catchable_l + delta
                    half_w = catchable_w * 0.5
                    if 0.0 <= rx <= l_max and -half_w <= ry <= half_w:
                        quiet = False
                    else:
                        catch_ban[m, i] = catch_ban_cycle
                if quiet:
                    command_done[m, i] = True
            elif k == move_kind:  # Simulator._move: refused unless allowed
                if move_mode[code] or (
                    ints[m, vector_match.HOLDER] == i and free_kick_mode[code]
                ):
                    quiet = False
            if not quiet:
                slow[m] = SLOW_COMMAND
                resume[m] = i
                break


@njit(cache=True)
def _place_in_field(pos, max_x, max_y):
    """``Simulator.place_players_in_field``: players beyond [−max_x, max_x] ×
    [−max_y, max_y] onto its nearest edge (``RArea::nearestEdge``; velocities kept)."""
    left, right, top, bottom = -max_x, max_x, -max_y, max_y
    for o in range(1, pos.shape[0]):
        x, y = pos[o, 0], pos[o, 1]
        if left <= x <= right and top <= y <= bottom:
            continue
        if min(abs(x - left), abs(x - right)) < min(abs(y - top), abs(y - bottom)):
            pos[o, 0] = left if abs(x - left) < abs(x - right) else right
            pos[o, 1] = min(max(y, top), bottom)
        else:
            pos[o, 0] = min(max(x, left), right)
            pos[o, 1] = top if abs(y - top) < abs(y - bottom) else bottom


@njit(cache=True)
def _circle_edge(cx, cy, r, x, y):
    """``areas.circle_edge`` (``CArea::nearestEdge``)."""
    dx, dy = x - cx, y - cy
    if dx == 0.0 and dy == 0.0:
        dx, dy = EPS, EPS
    k = r / math.sqrt(dx * dx + dy * dy)
    return cx + dx * k, cy + dy * k


@njit(cache=True)
def _clear_players(p, bx, by, side, indirect, pside, psize, size, max_x, max_y, placed):
    """``Referee.clear_players_from_ball(side)`` on the positions ``p`` (the ball at
    (bx, by), the centre-circle radius; ``side`` 0: everybody): every such player within
    the radius (+ his size) of the ball onto that circle (+ 1e-5), kept in the field
    (``max_x``, ``max_y``: the pitch + its margin), defenders on their goal line left
    alone at an indirect kick (``indirect``), in up to ``CLEAR_TRIES`` rounds, each
    followed by ``Simulator.collisions``, which, with nothing overlapping, only clears the
    collision flags. ``placed[j]``: player j was moved (``Player::place``: at rest; the
    caller stops him). Returns 1 if somebody was moved, 0 if nobody, −1 if a round left
    objects overlapping (their collisions draw random numbers and may touch the ball:
    the caller leaves the cycle to the referee's code, ``p`` is then spoiled)."""
    n = psize.shape[0]
    clear = CENTER_CIRCLE_R
    at_corner = abs(bx) > max_x - clear and abs(by) > max_y - clear
    cleared = 0
    for _ in range(CLEAR_TRIES):
        moved = False
        for j in range(n):
            if side != 0 and pside[j] != side:
                continue
            px, py = p[1 + j, 0], p[1 + j, 1]
            if indirect and abs(px) >= HALF_LENGTH:
                continue  # defenders may stand on their goal line
            r = clear + psize[j]
            dx, dy = bx - px, by - py
            if math.sqrt(dx * dx + dy * dy) > r:
                continue
            nx, ny = _circle_edge(bx, by, r + 1.0e-5, px, py)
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
            p[1 + j, 0] = nx
            p[1 + j, 1] = ny
            placed[j] = True
            moved = True
        if not moved:
            break
        if kernels.any_overlap(p, size, -1):  # collisions to resolve: the referee's
            return -1
        cleared = 1
    return cleared


@njit(cache=True)
def _commit_placed(p, placed, cleared, pos, vel, acc, collided):
    """One match's positions ``p`` after :func:`_clear_players` (``cleared``: its
    result, ``placed``: the players it moved, ``Player::place``: at rest); where it
    moved somebody, its rounds' collision passes cleared every collision flag."""
    pos[:, :] = p
    for j in range(placed.shape[0]):
        if placed[j]:
            vel[1 + j, 0] = vel[1 + j, 1] = 0.0
            acc[1 + j, 0] = acc[1 + j, 1] = 0.0
    if cleared > 0:
        collided[:] = False


@njit(cache=True)
def _drop_ball(pos, vel, acc, collided, size, psize, max_x, max_y):
    """``Referee.award_drop_ball`` at the ball's position in a play_on cycle whose ball is
    free (``BallStuckRef``), if its clearing resolves no collision; False (nothing
    changed) if it would: the caller runs the referee's own code then.

    In the referee's order: the ball truncated to the pitch and moved out of both penalty
    areas, put there at rest (``place_ball``); the drop_ball mode's
    ``clearPlayersFromBall(NEUTRAL)`` — every player within the centre-circle radius (+
    his size) of the ball onto that circle (+ 1e-5), at rest, kept in the field
    (``max_x``, ``max_y``: the pitch + its margin), in up to ``CLEAR_TRIES`` rounds, each
    followed by ``Simulator.collisions``, which, with nothing overlapping, only clears the
    collision flags (an overlap would draw random numbers and may touch the ball: refused
    here); then ``placePlayersInField``. The mode changes, the referee's hooks and
    messages are the caller's (``NEUTRAL`` kick-off side, timer −1, no offside
    candidates)."""
    n = psize.shape[0]
    x = min(max(pos[0, 0], -HALF_LENGTH), HALF_LENGTH)  # truncate_to_pitch
    y = min(max(pos[0, 1], -HALF_WIDTH), HALF_WIDTH)
    if x <= -PEN_X and abs(y) <= PEN_Y:  # move_out_of_penalty(NEUTRAL)
        x = -PEN_X + EPS
        y = PEN_Y + EPS if y > 0 else -(PEN_Y + EPS)
    if x >= PEN_X and abs(y) <= PEN_Y:
        x = PEN_X - EPS
        y = PEN_Y + EPS if y > 0 else -(PEN_Y + EPS)
    p = pos.copy()
    p[0, 0] = x
    p[0, 1] = y
    placed = np.zeros(n, dtype=np.bool_)
    # clearPlayersFromBall(NEUTRAL): nobody's side is read (psize stands for pside)
    cleared = _clear_players(
        p, x, y, 0, False, psize, psize, size, max_x, max_y, placed
    )
    if cleared < 0:
        return False
    _commit_placed(p, placed, cleared, pos, vel, acc, collided)
    vel[0, 0] = vel[0, 1] = 0.0
    acc[0, 0] = acc[0, 1] = 0.0
    _place_in_field(pos, max_x, max_y)
    return True


@njit(cache=True)
def _set_play_quiet(
    q,
    pos,
    vel,
    cand,
    kick_off_side,
    timer,
    use_offside,
    kick_off_offside,
    psize,
    pside,
    fk_taken,
    proper_goal_kicks,
    ball_size,
    placed,
):
    """Whether the referee does nothing but count and place players in this cycle of
    a set play waiting for its kick (:func:`settle_fast`): the ball at rest, the timer
    not running out, no offside candidates to forget.

    ``placed`` gets the players' positions after the referee's placing: at a kick-off
    with ``kick_off_offside``, ``OffsideRef``'s ``placePlayersInTheirField`` (a player
    in the other half to the halfway line, the other side out of the centre circle);
    at a goal kick, ``FreeKickRef._place_players_for_goal_kick`` (an opponent within
    the taker's penalty area grown by his size to its nearest edge, the front one
    where that is the goal line); ``Simulator.move_player_to``: the position only; else
    the positions. The caller clears the players from the ball
    (:func:`_clear_players`) and moves them only if the whole cycle stays quiet.

    Goal kicks (``FreeKickRef.analyse``): the ball inside a penalty area (else play
    on), no kick taken (``proper_goal_kicks``), the timer not running out; no
    clearing, and the ball need not be at rest.
    """
    n = psize.shape[0]
    for j in range(n):
        placed[j, 0] = pos[1 + j, 0]
        placed[j, 1] = pos[1 + j, 1]
    if timer > -1 and timer - 1 == 0:  # FreeKickRef._countdown: a drop ball
        return False
    if use_offside and q != QUIET_KICK_OFF:
        for j in range(n):  # OffsideRef: the candidates forgotten
            if cand[j]:
                return False
    bx, by = pos[0, 0], pos[0, 1]
    if q == QUIET_GOAL_KICK_L or q == QUIET_GOAL_KICK_R:
        if fk_taken and proper_goal_kicks:
            return False
        # in_penalty_area(NEUTRAL, ...): either area grown by the ball size
        sx = PENALTY_AREA_LENGTH + 2 * ball_size
        sy = PENALTY_AREA_WIDTH + 2 * ball_size
        cx = HALF_LENGTH - PENALTY_AREA_LENGTH / 2
        in_y = -sy / 2 <= by <= sy / 2
        in_l = -cx - sx / 2 <= bx <= -cx + sx / 2
        in_r = cx - sx / 2 <= bx <= cx + sx / 2
        if not (in_y and (in_l or in_r)):
            return False  # play on
        if q == QUIET_GOAL_KICK_L:
            opp, left, right = -1.0, -HALF_LENGTH, -PEN_X
        else:
            opp, left, right = 1.0, PEN_X, HALF_LENGTH
        for j in range(n):
            if pside[j] != opp:
                continue
            sj = psize[j]
            x, y = pos[1 + j, 0], pos[1 + j, 1]
            gl, gr, gt, gb = left - sj, right + sj, -PEN_Y - sj, PEN_Y + sj
            if gl <= x <= gr and gt <= y <= gb:  # RArea.nearest_edge of the grown area
                if min(abs(x - gl), abs(x - gr)) < min(abs(y - gt), abs(y - gb)):
                    nx = gl if abs(x - gl) < abs(x - gr) else gr
                    ny = min(max(y, gt), gb)
                else:
                    ny = gt if abs(y - gt) < abs(y - gb) else gb
                    nx = min(max(x, gl), gr)
                if nx * opp >= HALF_LENGTH:
                    nx = (HALF_LENGTH - PENALTY_AREA_LENGTH - sj) * opp
                placed[j, 0] = nx
                placed[j, 1] = ny
        return True
    if vel[0, 0] != 0.0 or vel[0, 1] != 0.0:  # FreeKickRef: the ball moves, play on
        return False
    if use_offside and q == QUIET_KICK_OFF and kick_off_offside:
        for j in range(n):  # placePlayersInTheirField
            side = pside[j]
            size = psize[j]
            x, y = pos[1 + j, 0], pos[1 + j, 1]
            if side * x > 0:
                x = -size * side
            if side != kick_off_side:
                r = CENTER_CIRCLE_R + size
                if math.sqrt(x * x + y * y) <= r:
                    x, y = _circle_edge(0.0, 0.0, r, x, y)
            placed[j, 0] = x
            placed[j, 1] = y
    return True


@njit(cache=True)
def settle_fast(
    slow,
    cls,
    ints,
    flts,
    catch_touched,
    overlap,
    touched,
    kicked,
    collided,
    pos,
    vel,
    acc,
    size,
    prev_ball,
    kickable,
    cand,
    area2,
    quiet_kind,
    referee_fast,
    ht,
    normal,
    out_x,
    out_y,
    stuck_on,
    stuck_area2,
    drop_time,
    field_x,
    field_y,
    use_offside,
    kick_off_offside,
    proper_goal_kicks,
    ball_size,
    psize,
    pside,
    max_ball_step2,
    max_cycles,
    side,
    term_codes,
    weights,
    kernel_rewards,
    rewards,
    terms,
    truncated,
    events,
    score,
    goal_fast,
    goal_width,
    goal_codes,
    event_player,
    kick_off_codes,
    touches_fast,
    free_kick_faults,
    dash_count,
    cand_x,
    cand_y,
    unum,
):
    """The referee's analysis and the env's bookkeeping of a quiet cycle, for every
    match still ``FAST`` after the moving (:func:`cycle_motion`).

    Quiet: the mode class is PLAYING, the mode one of ``quiet_kind`` (per mode code:
    play_on, or a set play waiting for its kick — kick-off, kick-in, free kick, corner
    kick, indirect free kick; or, mode class STOPPAGE, the waits after a goal, a
    free-kick fault, an offside, a back pass, a catch fault and a foul:
    :func:`_stoppage_cycle`) and unchanged by the commands, nobody holds the ball, the
    ball touched nobody, it is inside the field lines, no half or time is due
    (``TimeRef``), and the referee is one this kernel knows (``referee_fast``: on, no illegal
    defence). In play_on, the ball is not stuck for the last cycle (``BallStuckRef``);
    players beyond the field's margin are put back on its edge here
    (``placePlayersInField``). In a set play, nobody is beyond that margin, the ball is at rest (``FreeKickRef``: else play_on), nobody of the
    other side is within the centre-circle radius of it (``clearPlayersFromBall`` has
    nobody to move), its drop-ball timer does not run out, and offside has nothing to
    do: at a kick-off (``kick_off_offside``) every player in his half and the other side
    out of the centre circle (``placePlayersInTheirField`` moves nobody), else no
    offside candidates to forget (``cand``). Then what the referee's parts do in such a
    cycle is done here — the clock, ``BallStuckRef``'s counter and last ball,
    ``FreeKickRef``'s timer, ``TouchRef``'s previous ball, ``CatchRef``'s touches — and
    what ``SoccerParallelEnv._settle`` does (the step count, kickable flags, the restart
    test; no goal, no touch, no end but truncation), and the reward terms ``term_codes``
    (all of them when ``kernel_rewards``). Any other match gets ``slow[m] =
    SLOW_REFEREE``; the caller runs the single env's code for it.

    One event runs here too: in play_on, the stuck ball's drop ball (``BallStuckRef``'s
    counter reaching ``drop_time``; :func:`_drop_ball`, unless its clearing has
    collisions to resolve), with ``events[m] = EV_DROP_BALL``: the caller adds what the
    referee's Python state keeps of it (its messages, the hooks' attributes). And,
    where ``goal_fast`` (episodes that do not end at a goal or when play stops, no
    golden goal), a goal in play_on (``TouchRef._check_goal``: the ball over a goal line
    between the posts, not in an indirect free kick's play, nobody holding it, no drop
    ball in the cycle), with ``events[m] = EV_GOAL`` and ``event_player[m]`` the last
    toucher: ``score``, the ball at rest where it is, the goal mode and its hooks, the
    scoring reward term; the caller adds the mode's name, the message and the goals
    list. Where ``goal_fast`` and ``kick_off_offside``, the end of the wait after a goal
    too (:func:`_stoppage_cycle`), with ``events[m] = EV_KICK_OFF``: the kick-off mode
    (``kick_off_codes``: left, right) and its placing; the caller adds the mode's name and
    the message. Where ``touches_fast``, a touch in play_on too: the ball ran into one
    player (``touched``) who is no offside candidate and commits no set-play taker's
    fault, no goal or drop ball in the cycle; his hooks run here at the cycle's old
    time, as the simulator's collisions call them (``OffsideRef._mark`` with no
    acceleration, ``FreeKickRef.ball_touched``, ``TouchRef.kick_taken``,
    ``CatchRef._touch``; ``cand_x``, ``cand_y``, ``unum``: the marks' line, y and shirt
    numbers), and the
    possession goes to the player nearest the ball of those who collided
    (``possession.toucher``), with ``events[m] = EV_TOUCH`` (nothing for the caller to
    add). Every other match gets ``events[m] = NO_EVENT``.
    """
    n = side.shape[0]
    end_fast = goal_fast and kick_off_offside  # the after-goal wait may end here
    placed = np.empty((n, 2))
    scratch = np.empty((n + 1, 2))
    moved = np.zeros(n, dtype=np.bool_)
    for m in range(pos.shape[0]):
        events[m] = NO_EVENT
        if slow[m] != FAST:
            continue
        q = quiet_kind[ints[m, vector_match.MODE]]
        if (
            q == QUIET_AFTER_GOAL
            or q == QUIET_FAULT_L
            or q == QUIET_FAULT_R
            or q >= QUIET_OFFSIDE_L
        ):
            if referee_fast and cls[m] == STOPPAGE:
                _stoppage_cycle(
                    q,
                    m,
                    slow,
                    ints,
                    flts,
                    catch_touched,
                    overlap,
                    touched,
                    collided,
                    pos,
                    prev_ball,
                    kickable,
                    cand,
                    area2,
                    stuck_on,
                    field_x,
                    field_y,
                    use_offside,
                    psize,
                    pside,
                    max_ball_step2,
                    max_cycles,
                    truncated,
                    out_x,
                    out_y,
                    goal_fast,
                    end_fast,
                    drop_time,
                    kick_off_codes,
                    events,
                    vel,
                    acc,
                    size,
                )
            else:
                slow[m] = SLOW_REFEREE
            if slow[m] == FAST and kernel_rewards:
                pbx, pby = prev_ball[m, 0], prev_ball[m, 1]
                dx, dy = pos[m, 0, 0] - pbx, pos[m, 0, 1] - pby
                restarted = events[m] == EV_KICK_OFF  # the mode changed
                restarted = restarted or dx * dx + dy * dy > max_ball_step2
                _rewards(
                    m,
                    pos[m, 0, 0] - pbx,
                    restarted,
                    ints[m, vector_match.POSSESSION],
                    -1,
                    False,
                    0,
                    side,
                    term_codes,
                    weights,
                    rewards,
                    terms,
                )
            continue
        quiet = referee_fast and cls[m] == PLAYING and q != NOT_QUIET
        quiet = quiet and ints[m, vector_match.HOLDER] < 0
        tch = -1  # the one player the ball touched (his hooks run below)
        if quiet and overlap[m]:
            for i in range(n):
                if touched[m, i] > 0:
                    if tch >= 0 or not touches_fast or q != QUIET_PLAY_ON:
                        quiet = False
                    tch = i
        if quiet and collided[m, 0] and tch < 0:
            quiet = False  # the ball collided but touched nobody: the referee's code
        if quiet and tch >= 0:
            if use_offside and cand[m, tch]:
                quiet = False  # OffsideRef._mark: the offside is called
            if (
                ints[m, vector_match.FK_TAKEN] != 0
                and ints[m, vector_match.FK_TAKER] == tch
                and free_kick_faults
                and dash_count[m, tch] > ints[m, vector_match.FK_TAKER_DASHES]
            ):
                quiet = False  # FreeKickRef.ball_touched: the taker's fault
        t = ints[m, vector_match.TIME] + 1
        if (
            quiet
            and ht > 0
            and (t >= ht * (ints[m, vector_match.HALF_COUNT] + 1) or t >= normal)
        ):
            quiet = False
        bx, by = pos[m, 0, 0], pos[m, 0, 1]
        goal = 0
        if abs(bx) > out_x or abs(by) > out_y:
            if (
                quiet
                and goal_fast
                and q == QUIET_PLAY_ON
                and abs(bx) > out_x
                and ints[m, vector_match.INDIRECT_MODE] == 0
            ):  # TouchRef._check_goal
                goal = _goal_scored(
                    flts[m, vector_match.PREV_X],
                    flts[m, vector_match.PREV_Y],
                    bx,
                    by,
                    ball_size,
                    goal_width,
                    pside,
                )
            if goal == 0 or tch >= 0:
                quiet = False
        near = False
        drop = False
        if quiet and q == QUIET_PLAY_ON and stuck_on:
            dx = bx - flts[m, vector_match.STUCK_X]
            dy = by - flts[m, vector_match.STUCK_Y]
            near = dx * dx + dy * dy <= stuck_area2
            if near and ints[m, vector_match.STUCK_COUNT] + 1 >= drop_time:
                drop = True  # BallStuckRef: award_drop_ball
                if goal != 0 or tch >= 0:
                    quiet = False  # the drop ball before TouchRef: the Python code
        if q == QUIET_PLAY_ON:
            outside = kernels.any_outside(pos[m], field_x, field_y)
        else:
            if quiet:
                quiet = _set_play_quiet(
                    q,
                    pos[m],
                    vel[m],
                    cand[m],
                    ints[m, vector_match.KICK_OFF_SIDE],
                    ints[m, vector_match.KICK_TIMER],
                    use_offside,
                    kick_off_offside,
                    psize,
                    pside,
                    ints[m, vector_match.FK_TAKEN] != 0,
                    proper_goal_kicks,
                    ball_size,
                    placed,
                )
            if quiet:  # FreeKickRef's placePlayersInField would move somebody
                for j in range(n):
                    if abs(placed[j, 0]) > field_x or abs(placed[j, 1]) > field_y:
                        quiet = False
            cleared = 0
            if quiet and q != QUIET_GOAL_KICK_L and q != QUIET_GOAL_KICK_R:
                # FreeKickRef clears the defending side from around the ball
                for j in range(n + 1):
                    scratch[j, 0] = pos[m, j, 0]
                    scratch[j, 1] = pos[m, j, 1]
                for j in range(n):
                    scratch[1 + j, 0] = placed[j, 0]
                    scratch[1 + j, 1] = placed[j, 1]
                    moved[j] = False
                cleared = _clear_players(
                    scratch,
                    pos[m, 0, 0],
                    pos[m, 0, 1],
                    -ints[m, vector_match.KICK_OFF_SIDE],
                    q == QUIET_INDIRECT,
                    pside,
                    psize,
                    size,
                    field_x,
                    field_y,
                    moved,
                )
                quiet = cleared >= 0
            if quiet and (q == QUIET_GOAL_KICK_L or q == QUIET_GOAL_KICK_R):
                for j in range(n):  # _place_players_for_goal_kick: moveTo
                    pos[m, 1 + j, 0] = placed[j, 0]
                    pos[m, 1 + j, 1] = placed[j, 1]
            if quiet and (q == QUIET_KICK_OFF or cleared > 0):  # the players placed
                _commit_placed(
                    scratch, moved, cleared, pos[m], vel[m], acc[m], collided[m]
                )
            outside = False
        if not quiet:
            slow[m] = SLOW_REFEREE
            continue
        if tch >= 0:  # the touch's hooks (the collisions', at the old time)
            if use_offside:
                _offside_marks(
                    m, tch, 0.0, False, ints, flts, cand, cand_x, cand_y, pos, side,
                    unum,
                )  # fmt: skip
            if ints[m, vector_match.FK_TAKEN] != 0 and not (
                ints[m, vector_match.FK_TAKER] == tch and free_kick_faults
            ):
                ints[m, vector_match.FK_TAKEN] = 0  # FreeKickRef.ball_touched
            _touch_ref_kick(m, tch, 0.0, ints, flts, pos, out_x)
            _catch_ref_touch(m, side[tch], catch_touched, ints)
            events[m] = EV_TOUCH
        # Simulator.step: the clock; Referee.analyse: the parts that act in the cycle
        if drop:  # BallStuckRef: the drop ball (its own placePlayersInField)
            if not _drop_ball(
                pos[m], vel[m], acc[m], collided[m], size, psize, field_x, field_y
            ):
                slow[m] = SLOW_REFEREE
                continue
        elif outside:  # FreeKickRef: placePlayersInField
            _place_in_field(pos[m], field_x, field_y)
        ints[m, vector_match.TIME] = t
        ints[m, vector_match.STOPPAGE] = 0
        if q != QUIET_PLAY_ON and ints[m, vector_match.KICK_TIMER] > -1:
            ints[m, vector_match.KICK_TIMER] -= 1
        if stuck_on:
            if near and not drop:
                ints[m, vector_match.STUCK_COUNT] += 1
            else:  # moved, or dropped where it stuck
                flts[m, vector_match.STUCK_X] = bx
                flts[m, vector_match.STUCK_Y] = by
                ints[m, vector_match.STUCK_COUNT] = 0
        if drop:  # the drop_ball and play_on modes' hooks
            ints[m, vector_match.KICK_TIMER] = -1
            ints[m, vector_match.KICK_OFF_SIDE] = 0  # NEUTRAL
            for j in range(n):
                cand[m, j] = False
            events[m] = EV_DROP_BALL
            bx, by = pos[m, 0, 0], pos[m, 0, 1]
        if goal != 0:  # TouchRef: the goal, place_ball_only, the goal mode's hooks
            score[m, 0 if goal > 0 else 1] += 1
            events[m] = EV_GOAL
            event_player[m] = ints[m, vector_match.LAST_TOUCHED]
            ints[m, vector_match.AFTER_GOAL_TIME] = 0
            vel[m, 0, 0] = vel[m, 0, 1] = 0.0
            acc[m, 0, 0] = acc[m, 0, 1] = 0.0
            ints[m, vector_match.KICK_OFF_SIDE] = -goal  # the side conceding
            ints[m, vector_match.MODE] = goal_codes[0 if goal > 0 else 1]
            for j in range(n):  # OffsideRef: no candidates
                cand[m, j] = False
            ints[m, vector_match.FK_TAKEN] = 0  # FreeKickRef
            ints[m, vector_match.KICK_TIMER] = -1
            ints[m, vector_match.LAST_TOUCHED] = -1  # TouchRef
            ints[m, vector_match.LAST_INDIRECT] = -1
            ints[m, vector_match.INDIRECT_MODE] = 0
            ints[m, vector_match.LAST_PASSER] = -1  # CatchRef
            ints[m, vector_match.BEFORE_LAST_PASSER] = -1
        flts[m, vector_match.PREV_X] = bx
        flts[m, vector_match.PREV_Y] = by
        catch_touched[m, 0] = False
        catch_touched[m, 1] = False
        ints[m, vector_match.CYCLE] += 1
        # SoccerParallelEnv._settle
        c = ints[m, vector_match.ENV_CYCLE] + 1
        ints[m, vector_match.ENV_CYCLE] = c
        obs_kernels.kickable(pos[m], area2, -1, kickable[m])
        # possession (SoccerParallelEnv._update_possession, nobody holds the ball): of
        # the players who collided in a cycle whose ball collided, the nearest to it;
        # else the kick take_kicks took
        toucher = -1
        if collided[m, 0]:
            best = math.inf
            for j in range(n):
                if collided[m, 1 + j]:
                    dx = pos[m, 1 + j, 0] - pos[m, 0, 0]
                    dy = pos[m, 1 + j, 1] - pos[m, 0, 1]
                    d2 = dx * dx + dy * dy
                    if d2 < best:
                        best, toucher = d2, j
        else:
            for j in range(n):
                if kicked[m, j]:
                    toucher = j
        won = False
        if toucher >= 0:
            poss = int(side[toucher])
            won = poss != ints[m, vector_match.POSSESSION]
            ints[m, vector_match.POSSESSOR] = toucher
            ints[m, vector_match.POSSESSION] = poss
        pbx, pby = prev_ball[m, 0], prev_ball[m, 1]
        dx = bx - pbx
        dy = by - pby
        restarted = goal != 0 or dx * dx + dy * dy > max_ball_step2
        truncated[m] = c >= max_cycles
        if kernel_rewards:
            _rewards(
                m,
                bx - pbx,
                restarted,
                ints[m, vector_match.POSSESSION],
                toucher,
                won,
                goal,
                side,
                term_codes,
                weights,
                rewards,
                terms,
            )


@njit(cache=True)
def _goal_scored(px, py, bx, by, ball_size, goal_width, pside):
    """The side that scored (``TouchRef._check_goal`` with nobody holding the ball:
    ``referee.cross_goal_line`` for the left goal, then the right), 0 for none or where
    the scoring side has no players (its goal does not count: the Python code)."""
    line = HALF_LENGTH + ball_size
    post_y = goal_width / 2 + GOAL_POST_RADIUS
    for goal_side in (1, -1):
        if px == bx or abs(bx) <= line or abs(px) > line or goal_side * bx >= 0:
            continue
        if abs(py) > post_y and abs(px) > HALF_LENGTH:
            continue
        gradient = (by - py) / (bx - px)
        offset = py - gradient * px
        if abs(gradient * (line * -goal_side) + offset) <= post_y:
            scorer = -goal_side
            for j in range(pside.shape[0]):
                if pside[j] == scorer:
                    return scorer
            return 0
    return 0


@njit(cache=True)
def _after_goal_cycle(
    m, end, ints, cand, collided, pos, vel, acc, size, psize, pside, field_x, field_y,
    drop_time, kick_off_codes,
):  # fmt: skip
    """The referee's moves of a cycle of the wait after a goal on match ``m``
    (:func:`_stoppage_cycle`'s docs): ``FreeKickRef`` clears the scoring side from the
    ball, and where ``end``, ``TouchRef``'s kick-off follows. On a copy, committed only
    if all of it runs here: False (nothing changed) where a clearing would resolve
    collisions."""
    n = psize.shape[0]
    kicker = ints[m, vector_match.KICK_OFF_SIDE]  # the side that conceded
    p = pos[m].copy()
    placed = np.zeros(n, dtype=np.bool_)
    # FreeKickRef.analyse: clearPlayersFromBall(-kick_off_side), the ball where it is
    cleared = _clear_players(
        p, p[0, 0], p[0, 1], -kicker, False, pside, psize, size, field_x, field_y,
        placed,
    )  # fmt: skip
    if cleared < 0:
        return False
    if not end:
        if cleared > 0:
            _commit_placed(p, placed, cleared, pos[m], vel[m], acc[m], collided[m])
        return True
    p[0, 0] = 0.0  # TouchRef, place_ball_only: the centre spot
    p[0, 1] = 0.0
    # the kick-off mode's hook FreeKickRef.play_mode_change: clearPlayersFromBall(-kicker)
    again = _clear_players(
        p, 0.0, 0.0, -kicker, False, pside, psize, size, field_x, field_y, placed
    )
    if again < 0:
        return False
    cleared = max(cleared, again)
    for j in range(n):  # placePlayersInTheirField (forbid_kick_off_offside)
        s = pside[j]
        x, y = p[1 + j, 0], p[1 + j, 1]
        if s * x > 0:  # in the other half
            x = -psize[j] * s
        if s != kicker:
            r = CENTER_CIRCLE_R + psize[j]
            if math.sqrt(x * x + y * y) <= r:
                x, y = _circle_edge(0.0, 0.0, r, x, y)
        p[1 + j, 0] = x
        p[1 + j, 1] = y
    _commit_placed(p, placed, cleared, pos[m], vel[m], acc[m], collided[m])
    vel[m, 0, 0] = vel[m, 0, 1] = 0.0  # the ball at rest
    acc[m, 0, 0] = acc[m, 0, 1] = 0.0
    # the mode and its hooks
    ints[m, vector_match.MODE] = kick_off_codes[0 if kicker > 0 else 1]
    for j in range(n):  # OffsideRef: no candidates
        cand[m, j] = False
    ints[m, vector_match.FK_TAKEN] = 0  # FreeKickRef
    ints[m, vector_match.KICK_TIMER] = drop_time
    ints[m, vector_match.LAST_TOUCHED] = -1  # TouchRef
    ints[m, vector_match.LAST_INDIRECT] = -1
    ints[m, vector_match.INDIRECT_MODE] = 0
    ints[m, vector_match.LAST_PASSER] = -1  # CatchRef
    ints[m, vector_match.BEFORE_LAST_PASSER] = -1
    return True


@njit(cache=True)
def _stoppage_cycle(
    q,
    m,
    slow,
    ints,
    flts,
    catch_touched,
    overlap,
    touched,
    collided,
    pos,
    prev_ball,
    kickable,
    cand,
    area2,
    stuck_on,
    field_x,
    field_y,
    use_offside,
    psize,
    pside,
    max_ball_step2,
    max_cycles,
    truncated,
    out_x,
    out_y,
    wait_fast,
    end_fast,
    drop_time,
    kick_off_codes,
    events,
    vel,
    acc,
    size,
):
    """A cycle of a stoppage's wait (:func:`settle_fast`) — after a goal, a free-kick
    fault, an offside, a back pass, a catch fault or a foul — if the referee only
    counts: the ball touched nobody, nobody to clear from it, no offside candidates to
    forget, the wait not over. After a goal nobody to put back in the field
    (``FreeKickRef``: clearing the side that did not score, every cycle). After a fault
    the ball inside the field lines (``TouchRef``), and nobody of the side at fault to
    clear in the wait's last ``CLEAR_PLAYER_TIME`` cycles (the part that waits: within
    the centre-circle radius of the ball; after a back pass the goal area's length; a
    foul's radius depends on where it was, so the larger one). After an offside or a
    foul nobody beyond the field's margin (``FreeKickRef.place_players_in_field``);
    after an offside, every cycle, the offending side out of the circle around the
    offence (``OffsideRef._check_players_after_offside``: ``OFFSIDE_CIRCLE_R``) and
    inside the area behind its offside line, so that nobody is moved. Else ``slow[m] =
    SLOW_REFEREE``.

    Where ``wait_fast``, a cycle of the wait after a goal whose clearing moves players
    runs here too (``FreeKickRef``: the scoring side onto the circle around the ball, at
    rest; :func:`_after_goal_cycle`). Where ``end_fast`` as well (the kick-off placement
    without random draws: ``forbid_kick_off_offside``), the wait may end here, in
    ``TouchRef``'s order: ``place_ball(KICK_OFF.of(kicker), kicker, 0, 0)`` — the ball
    at rest on the centre spot, the kick-off mode (``kick_off_codes``) and its hooks (no
    offside candidates; ``FreeKickRef``: no kick taken, the other side cleared from the
    ball, the timer at ``drop_time``; ``TouchRef``: no last toucher, no indirect play;
    ``CatchRef``: no passers) — then ``placePlayersInTheirField`` (``moveTo``: each
    player out of the other half onto its own side of the line, the other side out of
    the centre circle); the mode changed in a stoppage, so the clock runs
    (``Simulator.step``), and ``events[m] = EV_KICK_OFF``. A clearing that would
    resolve collisions leaves the cycle to the referee's code."""
    n = psize.shape[0]
    bx, by = pos[m, 0, 0], pos[m, 0, 1]
    offside = False
    end = False
    if q == QUIET_AFTER_GOAL:
        counter = vector_match.AFTER_GOAL_TIME
        t = ints[m, counter] + 1
        end = t > AFTER_GOAL_WAIT
        quiet = (not end or end_fast) and not kernels.any_outside(
            pos[m], field_x, field_y
        )
        clearing = True
        clear = -ints[m, vector_match.KICK_OFF_SIDE]
        radius = CENTER_CIRCLE_R
    else:
        radius = CENTER_CIRCLE_R
        in_field = False
        if q == QUIET_FAULT_L or q == QUIET_FAULT_R:  # FreeKickRef's wait
            counter, wait = vector_match.FAULT_TIME, AFTER_FREE_KICK_FAULT_WAIT
            clear = 1 if q == QUIET_FAULT_L else -1
        else:
            clear = 1 if (q - QUIET_OFFSIDE_L) % 2 == 0 else -1  # the _L of each pair
            if q <= QUIET_OFFSIDE_R:  # OffsideRef's
                counter, wait = vector_match.OFFSIDE_TIME, AFTER_OFFSIDE_WAIT
                in_field = True
                offside = True
            elif q <= QUIET_BACK_PASS_R:  # CatchRef's
                counter, wait = vector_match.BACK_PASS_TIME, AFTER_BACKPASS_WAIT
                radius = GOAL_AREA_LENGTH
            elif q <= QUIET_CATCH_FAULT_R:  # CatchRef's
                counter, wait = vector_match.CATCH_FAULT_TIME, AFTER_CATCH_FAULT_WAIT
            else:  # FoulRef's
                counter, wait = vector_match.FOUL_TIME, AFTER_FOUL_WAIT
                in_field = True
        t = ints[m, counter] + 1
        quiet = t <= wait and abs(bx) <= out_x and abs(by) <= out_y
        if quiet and in_field:
            quiet = not kernels.any_outside(pos[m], field_x, field_y)
        clearing = t > wait - CLEAR_PLAYER_TIME
    quiet = quiet and not collided[m, 0]
    if quiet and overlap[m]:
        for i in range(n):
            if touched[m, i] > 0:
                quiet = False
    if quiet and use_offside:
        for j in range(n):
            if cand[m, j]:
                quiet = False
    goal_wait = q == QUIET_AFTER_GOAL and wait_fast  # its moves run here (below)
    if quiet and clearing and not goal_wait:  # clearPlayersFromBall: nobody to move
        for j in range(n):
            if clear != 0 and pside[j] != clear:
                continue
            dx, dy = bx - pos[m, 1 + j, 0], by - pos[m, 1 + j, 1]
            if not math.sqrt(dx * dx + dy * dy) > radius + psize[j]:
                quiet = False
    if quiet and offside:  # checkPlayerAfterOffside: nobody to move
        ox, oy = flts[m, vector_match.OFFSIDE_X], flts[m, vector_match.OFFSIDE_Y]
        if clear == 1:  # RArea.centred, as the referee builds it
            cx, sx = -PITCH_LENGTH / 4 + ox / 2, PITCH_LENGTH / 2 + ox
        else:
            cx, sx = PITCH_LENGTH / 4 + ox / 2, PITCH_LENGTH / 2 - ox
        left, right = cx - sx / 2, cx + sx / 2
        top, bottom = 0.0 - PITCH_WIDTH / 2, 0.0 + PITCH_WIDTH / 2
        for j in range(n):
            if pside[j] != clear:
                continue
            x, y = pos[m, 1 + j, 0], pos[m, 1 + j, 1]
            dx, dy = ox - x, oy - y
            if math.sqrt(dx * dx + dy * dy) <= OFFSIDE_CIRCLE_R:
                quiet = False
            if not (left <= x <= right and top <= y <= bottom):
                quiet = False
    if quiet and goal_wait:  # FreeKickRef's clearing; at the end TouchRef's kick-off
        quiet = _after_goal_cycle(
            m, end, ints, cand, collided, pos, vel, acc, size, psize, pside, field_x,
            field_y, drop_time, kick_off_codes,
        )  # fmt: skip
    if not quiet:
        slow[m] = SLOW_REFEREE
        return
    if end:  # the mode changed: the clock runs
        ints[m, vector_match.TIME] += 1
        ints[m, vector_match.STOPPAGE] = 0
        events[m] = EV_KICK_OFF
    else:
        ints[m, vector_match.STOPPAGE] += 1  # the clock stands
    if stuck_on:  # BallStuckRef, before TouchRef: the ball where the cycle left it
        flts[m, vector_match.STUCK_X] = bx
        flts[m, vector_match.STUCK_Y] = by
        ints[m, vector_match.STUCK_COUNT] = 0
    ints[m, counter] = t
    flts[m, vector_match.PREV_X] = pos[m, 0, 0]  # TouchRef's last ball
    flts[m, vector_match.PREV_Y] = pos[m, 0, 1]
    catch_touched[m, 0] = False
    catch_touched[m, 1] = False
    ints[m, vector_match.CYCLE] += 1
    c = ints[m, vector_match.ENV_CYCLE] + 1
    ints[m, vector_match.ENV_CYCLE] = c
    obs_kernels.kickable(pos[m], area2, -1, kickable[m])
    truncated[m] = c >= max_cycles


@njit(cache=True)
def _rewards(
    m,
    ball_dx,
    restarted,
    poss,
    toucher,
    won,
    goal,
    side,
    term_codes,
    weights,
    rewards,
    terms,
):
    """``Rewards.compute`` of a compiled cycle (``goal``: the side that scored, 0 none;
    a touch only by ``toucher``, who ``won`` possession or not; −1: nobody): the terms
    in order, those with a value summed."""
    n = side.shape[0]
    first = True
    for k in range(term_codes.shape[0]):
        code = term_codes[k]
        has = False
        if code == TERM_BALL_PROGRESS and not restarted:
            has = True
            progress = ball_dx / HALF_LENGTH
            for i in range(n):
                terms[k, m, i] = side[i] * progress
        elif code == TERM_POSSESSION and poss != 0:
            has = True
            for i in range(n):
                terms[k, m, i] = side[i] * float(poss)
        elif code == TERM_FIRST_TOUCH and toucher >= 0 and won:
            has = True
            for i in range(n):
                terms[k, m, i] = 0.0
            terms[k, m, toucher] = 1.0
        elif code == TERM_SCORING and goal != 0:
            has = True
            for i in range(n):
                terms[k, m, i] = side[i] * float(goal)
        else:  # scoring: no goal; first_touch: no touch that won the ball
            for i in range(n):
                terms[k, m, i] = 0.0
        if has:
            w = weights[k]
            for i in range(n):
                if first:
                    rewards[m, i] = w * terms[k, m, i]
                else:
                    rewards[m, i] = rewards[m, i] + w * terms[k, m, i]
            first = False
    if first:
        for i in range(n):
            rewards[m, i] = 0.0


@njit(cache=True)
def cycle_stamina(
    active,
    stamina,
    effort,
    recovery,
    capacity,
    catch_ban,
    effort_min,
    effort_max,
    stamina_inc_max,
    stamina_max,
    recover_dec_thr,
    recover_dec,
    recover_min,
    effort_dec_thr,
    effort_dec,
    effort_inc_thr,
    effort_inc,
    stamina_capacity,
):
    """Step 3 of ``Simulator.step`` for every active match: stamina, effort, recovery,
    capacity (``kernels.update_stamina``), then the goalie catch bans count down."""
    for m in range(stamina.shape[0]):
        if not active[m]:
            continue
        kernels.update_stamina(
            stamina[m],
            effort[m],
            recovery[m],
            capacity[m],
            effort_min,
            effort_max,
            stamina_inc_max,
            stamina_max,
            recover_dec_thr,
            recover_dec,
            recover_min,
            effort_dec_thr,
            effort_dec,
            effort_inc_thr,
            effort_inc,
            stamina_capacity,
        )
        for i in range(catch_ban.shape[1]):
            if catch_ban[m, i] > 0:
                catch_ban[m, i] -= 1


@njit(cache=True)
def full_obs_batch(
    out,
    pos,
    vel,
    body,
    stamina,
    goalie,
    tackle_cycles,
    foul_cycles,
    kick,
    side,
    mate_idx,
    opp_idx,
    holder,
    mode_l,
    mode_r,
    mode_off,
    score,
    t_episode,
    t_match,
    consts,
):
    """The "full" observations of every match (per match: ``obs_kernels.full_obs``)."""
    cos_b = np.empty(out.shape[1])
    sin_b = np.empty(out.shape[1])
    for m in range(out.shape[0]):
        obs_kernels.full_obs(
            out[m],
            pos[m],
            vel[m],
            body[m],
            stamina[m],
            goalie,
            tackle_cycles[m],
            foul_cycles[m],
            kick[m],
            side,
            mate_idx,
            opp_idx,
            holder[m],
            mode_l[m],
            mode_r[m],
            mode_off,
            score[m, 0],
            score[m, 1],
            t_episode[m],
            t_match[m],
            consts,
            cos_b,
            sin_b,
        )


__all__ = [
    "BEFORE_KICK_OFF",
    "FAST",
    "NOT_QUIET",
    "PLAYING",
    "QUIET_INDIRECT",
    "QUIET_KICK_OFF",
    "QUIET_PLAY_ON",
    "QUIET_FAULT_L",
    "QUIET_FAULT_R",
    "QUIET_SET_PLAY",
    "SLOW_COMMAND",
    "SLOW_KICK",
    "SLOW_REFEREE",
    "STOPPAGE",
    "TERM_BALL_PROGRESS",
    "TERM_FIRST_TOUCH",
    "TERM_POSSESSION",
    "TERM_SCORING",
    "TIME_OVER",
    "act_basic",
    "act_extra",
    "cycle_motion",
    "cycle_stamina",
    "decode_commands",
    "decode_table",
    "full_obs_batch",
    "next_double_address",
    "settle_fast",
    "state_address",
]


@njit(cache=True)
def quiet_cycle(
    kind,
    a0,
    a1,
    ints,
    flts,
    catch_touched,
    cand,
    prev_ball,
    kick_allowed,
    kicks,
    extra,
    slow,
    resume,
    cls,
    play_on,
    holder,
    touched,
    overlap,
    active,
    rewards,
    terms,
    truncated,
    events,
    kickable,
    addr,
    next_double,
    pos,
    vel,
    acc,
    body,
    body_c,
    neck,
    neck_c,
    stamina,
    effort,
    recovery,
    capacity,
    leg_on,
    leg_busy,
    leg_power,
    leg_dir,
    leg_rate,
    dash_cycles,
    tackle_cycles,
    foul_cycles,
    command_done,
    dash_count,
    collided,
    post_collided,
    turn_neck_done,
    catch_ban,
    kick_accel,
    kick_state,
    inertia,
    rand,
    kickable_area,
    psize,
    kick_power_rate,
    kickable_margin,
    kick_rand,
    dash_limits,
    turn_limits,
    kick_limits,
    goalie,
    catch_stretch,
    extra_stamina,
    dash_power_rate,
    slowness,
    accel_max,
    speed_max,
    size,
    decays,
    post_x,
    post_y,
    pside,
    effort_min,
    effort_max,
    stamina_inc_max,
    area2,
    player_rand,
    any_kick_rand,
    any_rand,
    kick_refused,
    mode_class,
    play_on_code,
    catch_mode_ok,
    move_mode,
    free_kick_mode,
    quiet_kind,
    side,
    term_codes,
    weights,
    kernel_rewards,
    ball_size,
    ball_speed_max,
    ball_decay,
    side_dash_rate,
    back_dash_rate,
    use_offside,
    offside_area,
    tackle_dist,
    tackle_back_dist,
    tackle_width,
    tackle_exponent,
    tackle_cycles_p,
    catch_ban_cycle,
    min_catch_angle,
    max_catch_angle,
    catchable_l,
    catchable_w,
    post_radius,
    min_power,
    max_power,
    ht,
    normal,
    out_x,
    out_y,
    stuck_on,
    stuck_area2,
    drop_time,
    field_x,
    field_y,
    kick_off_offside,
    proper_goal_kicks,
    max_ball_step2,
    max_cycles,
    stamina_max,
    recover_dec_thr,
    recover_dec,
    recover_min,
    effort_dec_thr,
    effort_dec,
    effort_inc_thr,
    effort_inc,
    stamina_capacity,
    turn_kind,
    kick_kind,
    dash_kind,
    tackle_kind,
    catch_kind,
    move_kind,
):
    """The single env's cycle (``vector_env.QuietCycle``) as far as it is quiet, in one
    call on a batch of one: :func:`act_basic` and :func:`act_extra` (the ball's position
    before them into ``prev_ball``), then — if the commands were quiet — the mode class
    and the held ball as ``SoccerVectorEnv.step`` sets them, :func:`cycle_motion` and
    :func:`settle_fast`, then — if the cycle was quiet — :func:`cycle_stamina`. Returns
    ``slow[0]``: ``FAST`` (the whole cycle ran here), ``SLOW_KICK`` / ``SLOW_COMMAND``
    (the commands stopped being quiet: nothing after them ran) or ``SLOW_REFEREE`` (the
    moving ran; the referee, the clock and stamina are the caller's)."""
    code = ints[0, vector_match.MODE]
    kick_allowed[0] = not kick_refused[code]
    prev_ball[0, 0] = pos[0, 0, 0]
    prev_ball[0, 1] = pos[0, 0, 1]
    act_basic(
        kind,
        a0,
        a1,
        kick_allowed,
        addr,
        next_double,
        command_done,
        leg_on,
        leg_busy,
        leg_power,
        leg_dir,
        leg_rate,
        dash_cycles,
        pos,
        vel,
        acc,
        body,
        body_c,
        kick_accel,
        kick_state,
        kicks,
        extra,
        inertia,
        rand,
        kickable_area,
        psize,
        kick_power_rate,
        kickable_margin,
        kick_rand,
        dash_limits,
        turn_limits,
        kick_limits,
        ball_size,
        ball_speed_max,
        ball_decay,
        side_dash_rate,
        back_dash_rate,
        player_rand,
        any_kick_rand,
        turn_kind,
        kick_kind,
        dash_kind,
        tackle_kind,
    )
    act_extra(
        kind,
        a0,
        kicks,
        kick_state,
        cand,
        ints,
        catch_mode_ok,
        move_mode,
        free_kick_mode,
        command_done,
        leg_busy,
        tackle_cycles,
        catch_ban,
        pos,
        body_c,
        goalie,
        catch_stretch,
        use_offside,
        offside_area,
        tackle_dist,
        tackle_back_dist,
        tackle_width,
        tackle_exponent,
        tackle_cycles_p,
        catch_ban_cycle,
        min_catch_angle,
        max_catch_angle,
        catchable_l,
        catchable_w,
        tackle_kind,
        catch_kind,
        move_kind,
        slow,
        resume,
        False,  # tackles with a chance: the simulator's code (no take_kicks here)
        np.zeros(command_done.shape, dtype=np.bool_),
        np.zeros(1, dtype=np.bool_),
        addr,  # the rest unread on that path: the arguments at hand of their types
        next_double,
        vel,
        acc,
        flts,
        body,
        body,
        catch_touched,
        dash_count,
        pside,
        quiet_kind,
        kick_refused,
        out_x,
        kickable_area,
        kick_rand,
        False,
        play_on_code,
        catch_mode_ok,
        kick_refused,
        pside,
    )
    if slow[0] != FAST:
        return slow[0]
    c = mode_class[code]
    cls[0] = c
    if c == STOPPAGE:
        ints[0, vector_match.HOLDER] = -1  # Simulator.release_ball
    play_on[0] = code == play_on_code
    holder[0] = ints[0, vector_match.HOLDER]
    cycle_motion(
        cls,
        play_on,
        holder,
        addr,
        next_double,
        pos,
        vel,
        acc,
        body,
        body_c,
        neck,
        neck_c,
        stamina,
        effort,
        leg_on,
        leg_power,
        leg_dir,
        leg_rate,
        leg_busy,
        turn_neck_done,
        dash_cycles,
        tackle_cycles,
        foul_cycles,
        command_done,
        dash_count,
        collided,
        post_collided,
        touched,
        overlap,
        extra_stamina,
        dash_power_rate,
        psize,
        slowness,
        rand,
        accel_max,
        speed_max,
        size,
        decays,
        post_radius,
        post_x,
        post_y,
        min_power,
        max_power,
        player_rand,
        any_rand,
    )
    unused_xy = np.zeros((1, side.shape[0]))  # touches are not compiled here
    settle_fast(
        slow,
        cls,
        ints,
        flts,
        catch_touched,
        overlap,
        touched,
        np.zeros(touched.shape, dtype=np.bool_),  # no kicks here (take_kicks)
        collided,
        pos,
        vel,
        acc,
        size,
        prev_ball,
        kickable,
        cand,
        area2,
        quiet_kind,
        True,
        ht,
        normal,
        out_x,
        out_y,
        stuck_on,
        stuck_area2,
        drop_time,
        field_x,
        field_y,
        use_offside,
        kick_off_offside,
        proper_goal_kicks,
        ball_size,
        psize,
        pside,
        max_ball_step2,
        max_cycles,
        side,
        term_codes,
        weights,
        kernel_rewards,
        rewards,
        terms,
        truncated,
        events,
        np.zeros((1, 2), dtype=np.int64),
        False,  # goals: the single env's own code (SoccerParallelEnv._settle)
        0.0,
        np.zeros(2, dtype=np.int64),
        np.zeros(1, dtype=np.int64),
        np.zeros(2, dtype=np.int64),
        False,  # touches: the single env's own code
        False,
        np.zeros((1, side.shape[0]), dtype=np.int64),
        unused_xy,
        unused_xy,
        np.zeros(side.shape[0], dtype=np.int64),
    )
    if slow[0] != FAST:
        return slow[0]
    cycle_stamina(
        active,
        stamina,
        effort,
        recovery,
        capacity,
        catch_ban,
        effort_min,
        effort_max,
        stamina_inc_max,
        stamina_max,
        recover_dec_thr,
        recover_dec,
        recover_min,
        effort_dec_thr,
        effort_dec,
        effort_inc_thr,
        effort_inc,
        stamina_capacity,
    )
    return FAST
