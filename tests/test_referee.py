"""One or more tests per referee rule: set up with trainer commands, run, check the
sequence of play modes, the ball placement and the timing."""

from __future__ import annotations

import math

import numpy as np
import pytest

from soccer_env import ServerParams, Simulator
from soccer_env.referee import Referee

QUIET = ServerParams().noise_off()


def match(n_left=2, n_right=2, params=QUIET, goalies=(None, None), park=True):
    """A referee'd match in play_on with every player parked off the ball's way."""
    sim = Simulator(
        params,
        n_left=n_left,
        n_right=n_right,
        goalies=goalies,
        rng=0,
        team_names=("L", "R"),
        play_mode="before_kick_off",
    )
    ref = Referee(sim)
    sim.trainer("(move (ball) 0 -20)")
    if park:
        for u in range(1, n_left + 1):
            sim.trainer(f"(move (player L {u}) {-10 * u} 30 0 0 0)")
        for u in range(1, n_right + 1):
            sim.trainer(f"(move (player R {u}) {10 * u} 30 180 0 0)")
    sim.trainer("(change_mode play_on)")
    return sim, ref


def run(sim, n, each=None):
    modes = []
    for _ in range(n):
        if each:
            each()
        sim.step()
        modes.append(sim.play_mode)
    return modes


def transitions(modes):
    out = []
    for k, m in enumerate(modes):
        if not out or out[-1][1] != m:
            out.append((k + 1, m))
    return out


# --- kick-off ---------------------------------------------------------------------------
def test_kick_off_places_players_and_drops_the_ball_after_100_cycles():
    sim = Simulator(QUIET, n_left=2, n_right=2, rng=0, play_mode="before_kick_off")
    ref = Referee(sim)
    sim.trainer("(move (player left 1) 5 0 0)")  # in the opponent half
    sim.trainer("(move (player right 1) 2 1 180)")  # inside the centre circle
    sim.trainer("(start)")
    assert sim.play_mode == "kick_off_l" and tuple(sim.ball_pos) == (0.0, 0.0)
    modes = run(sim, 1)
    assert sim.player_pos[0, 0] == pytest.approx(-0.3)  # kept out of the other half
    r1 = sim.player_pos[sim.index("r", 1)]
    assert math.hypot(*r1) >= 9.15 + 0.3 - 1e-9
    modes += run(sim, 99)
    assert transitions(modes) == [(1, "kick_off_l"), (100, "play_on")]
    assert (100, "drop_ball") in ref.messages


def test_first_kick_of_the_kick_off_starts_play():
    sim = Simulator(QUIET, n_left=1, n_right=1, rng=0, play_mode="before_kick_off")
    Referee(sim)
    sim.trainer("(start)")
    sim.trainer("(move (player left 1) -0.5 0 0)")
    sim.command(0, "(kick 50 0)")
    assert sim.play_mode == "play_on"


# --- goals --------------------------------------------------------------------------------
@pytest.mark.parametrize("model", ["rcss", "pymunk"])
def test_goal_then_50_cycle_wait_then_kick_off_for_the_conceding_side(model):
    sim, ref = match(params=QUIET.replace(collision_model=model))
    sim.trainer("(move (ball) 45 0 0 3.0 0)")
    t0 = sim.time
    modes = run(sim, 60)
    k_goal = modes.index("goal_l") + 1
    assert ref.score == [1, 0]
    assert transitions(modes) == [
        (1, "play_on"),
        (k_goal, "goal_l"),
        (k_goal + 51, "kick_off_r"),
    ]
    assert sim.time == t0 + k_goal + 1 + (60 - k_goal - 51)  # frozen during the wait
    assert tuple(sim.ball_pos) == (0.0, 0.0)
    assert (t0 + k_goal, "goal_l_1") in ref.messages


@pytest.mark.parametrize("model", ["rcss", "pymunk"])
@pytest.mark.parametrize(
    "y, goal", [(6.9, True), (7.0, False), (-6.9, True), (7.3, False)]
)
def test_posts_deflect_before_the_line_counts(model, y, goal):
    sim, ref = match(params=QUIET.replace(collision_model=model))
    sim.trainer(f"(move (ball) 45 {y} 0 2.0 0)")
    modes = run(sim, 30)
    assert ("goal_l" in modes) == goal
    if not goal:
        assert ref.score == [0, 0]


def test_a_fast_ball_cannot_skip_the_goal_line():
    sim, ref = match()
    sim.trainer("(move (ball) 51.0 0 0 4.0 0)")  # crosses x = 52.585 within one cycle
    sim.step()
    assert sim.play_mode == "goal_l" and ref.score == [1, 0]


def test_own_goal_counts_for_the_other_side():
    sim, ref = match()
    sim.trainer("(move (player L 1) -50 0 180 0 0)")
    sim.trainer("(move (ball) -50.8 0)")
    sim.command(sim.index("l", 1), "(kick 100 0)")
    modes = run(sim, 5)
    assert "goal_r" in modes and ref.score == [0, 1]


# --- ball out of play ---------------------------------------------------------------------
def test_kick_in_for_the_opponents_and_drop_ball_100_cycles_later():
    sim, ref = match()
    sim.trainer("(move (player L 1) 10 33 90 0 0)")
    sim.trainer("(move (ball) 10 33.5)")
    sim.command(0, "(kick 60 0)")
    modes = run(sim, 105)
    t = transitions(modes)
    assert t[0][1] == "kick_in_r"
    assert t[1] == (t[0][0] + 100, "play_on")
    drops = [m for m in ref.messages if m[1] == "drop_ball"]
    assert len(drops) == 1


def test_kick_in_position_is_truncated_and_opponents_are_cleared():
    sim, ref = match()
    sim.trainer("(move (player R 1) 20 30 180 0 0)")
    sim.trainer("(move (player L 1) 21 33.7 90 0 0)")
    sim.trainer("(move (ball) 20.5 33.95)")
    sim.command(0, "(kick 40 0)")
    run(sim, 3)
    assert sim.play_mode == "kick_in_r"
    assert sim.ball_pos[1] == 34.0
    d = sim.player_pos[0] - sim.ball_pos
    assert (
        math.hypot(*d) >= 9.15 + 0.3
    )  # the left player (opponent of the taker) cleared


def test_corner_kick_when_the_defenders_touched_it_last():
    sim, ref = match()
    sim.trainer("(move (player R 1) 50 -20 0 0 0)")
    sim.trainer("(move (ball) 50.5 -20)")
    sim.command(sim.index("r", 1), "(kick 100 0)")
    modes = run(sim, 5)
    assert "corner_kick_l" in modes
    assert tuple(sim.ball_pos) == (51.5, -33.0)


def test_goal_kick_placement_play_on_when_it_leaves_the_area():
    sim, ref = match()
    sim.trainer("(move (player L 1) 50 20 0 0 0)")
    sim.trainer("(move (ball) 50.5 20)")
    sim.command(0, "(kick 100 0)")
    modes = run(sim, 5)
    assert "goal_kick_r" in modes and tuple(sim.ball_pos) == (47.0, 9.16)
    sim.trainer("(move (player R 1) 47.5 9.16 180 0 0)")
    sim.command(sim.index("r", 1), "(kick 100 0)")
    assert sim.play_mode == "goal_kick_r"  # a kick alone does not switch
    modes = run(sim, 10)
    assert "play_on" in modes


def test_goal_kick_never_taken_becomes_a_drop_ball_outside_the_area():
    sim, ref = match()
    sim.trainer(
        "(move (ball) 53 9 0 0 0)"
    )  # out over the right goal line, nobody touched
    modes = run(sim, 102)
    t = transitions(modes)
    assert t[0] == (1, "goal_kick_r")
    assert t[1] == (101, "play_on")
    assert sim.ball_pos[0] == pytest.approx(36.0) and sim.ball_pos[1] == pytest.approx(
        20.16
    )


def test_an_opponent_touch_retakes_the_goal_kick():
    sim, ref = match()
    sim.trainer("(move (ball) 53 9 0 0 0)")
    run(sim, 2)
    assert sim.play_mode == "goal_kick_r"
    sim.trainer("(move (player L 1) 46.5 9.16 0 0 0)")
    sim.command(0, "(kick 50 180)")
    assert sim.play_mode == "goal_kick_r"
    assert tuple(sim.ball_pos) == (47.0, 9.16)


# --- offside --------------------------------------------------------------------------------
def test_offside_pass_placement_wait_and_free_kick():
    sim, ref = match(n_left=2, n_right=2)
    sim.trainer("(move (player R 1) 5 0 180 0 0)")
    sim.trainer("(move (player R 2) 40 10 180 0 0)")
    sim.trainer("(move (player L 2) 10 5 0 0 0)")  # beyond the second-last defender (5)
    sim.trainer("(move (player L 1) -1 -2 0 0 0)")
    sim.trainer("(move (ball) -0.5 -2)")
    sim.command(0, "(kick 100 33.7)")
    modes = run(sim, 10, each=lambda: sim.command(1, "(kick 10 0)"))
    assert "offside_l" in modes
    k = modes.index("offside_l")
    assert sim.ball_pos[0] == pytest.approx(5.0) and sim.ball_pos[1] == pytest.approx(
        5.0
    )
    modes += run(sim, 35)
    t = transitions(modes)
    assert t[-1][1] == "free_kick_r"
    assert t[-1][0] - k == 31  # called before step k + 1; 31 frozen steps
    assert sim.player_pos[1, 0] <= 5.0 - 9.15 + 1e-6  # the offender moved back


def test_offside_moves_the_offending_side_in_the_cycle_of_the_call():
    """checkPlayerAfterOffside runs in every cycle of offside_x, the first included:
    after the step of the call the offender is behind the offside line by
    offside_kick_margin and nobody of its side is within 2.5 m of the offence point."""
    sim, ref = match(n_left=3, n_right=2)
    sim.trainer("(move (player R 1) 5 0 180 0 0)")
    sim.trainer("(move (player R 2) 40 10 180 0 0)")
    sim.trainer("(move (player L 2) 10 5 0 0 0)")  # offside: beyond the second-last (5)
    sim.trainer("(move (player L 1) -1 -2 0 0 0)")
    sim.trainer("(move (ball) -0.5 -2)")
    sim.command(0, "(kick 100 33.7)")
    for _ in range(10):
        if sim.play_mode == "play_on":
            sim.command(1, "(kick 10 0)")
            sim.trainer(
                "(move (player L 3) 4.5 5.5 0 0 0)"
            )  # onside, by the offence point
        sim.step()
        if sim.play_mode == "offside_l":
            break
    assert sim.play_mode == "offside_l"
    line_x = 5.0  # the second-last defender, R 1
    margin = sim.params.offside_kick_margin
    assert sim.player_pos[1, 0] <= line_x - margin + 1e-9  # the offender, moved at once
    for j in range(3):  # the whole offending side is out of the 2.5 m circle
        assert np.hypot(*(sim.player_pos[j] - (line_x, 5.0))) >= 2.5 - 1e-9


def test_no_offside_with_use_offside_off():
    sim, ref = match(params=QUIET.replace(use_offside=False))
    sim.trainer("(move (player R 1) 5 0 180 0 0)")
    sim.trainer("(move (player R 2) 40 10 180 0 0)")
    sim.trainer("(move (player L 2) 10 5 0 0 0)")
    sim.trainer("(move (player L 1) -1 -2 0 0 0)")
    sim.trainer("(move (ball) -0.5 -2)")
    sim.command(0, "(kick 100 33.7)")
    modes = run(sim, 10, each=lambda: sim.command(1, "(kick 10 0)"))
    assert not any(m.startswith("offside") for m in modes)


# --- goalie: free kick, back pass ---------------------------------------------------------------
def test_goalie_catch_free_kick_holds_the_ball_and_times_out():
    sim, ref = match(n_left=1, n_right=1, goalies=(1, None))
    sim.trainer("(move (player L 1) -45 0 0 0 0)")
    sim.trainer("(move (ball) -44 0)")
    sim.command(0, "(catch 0)")
    assert sim.play_mode == "free_kick_l" and sim.ball_holder == 0
    modes = run(sim, 101)
    assert transitions(modes)[-1] == (100, "play_on")
    assert sim.ball_pos[0] == pytest.approx(-36.0)


def test_back_pass_then_indirect_free_kick():
    sim, ref = match(n_left=2, n_right=1, goalies=(1, None))
    sim.trainer("(move (player L 1) -45 0 0 0 0)")
    sim.trainer("(move (player L 2) -40 0 180 0 0)")
    sim.trainer("(move (ball) -40.6 0)")
    sim.command(1, "(kick 40 0)")
    modes = []
    for _ in range(10):
        sim.step()
        d = sim.ball_pos - sim.player_pos[0]
        if math.hypot(*d) < 1.1 and sim.play_mode == "play_on":
            sim.command(0, f"(catch {math.degrees(math.atan2(d[1], d[0])):.3f})")
        modes.append(sim.play_mode)
        if sim.play_mode.startswith("back_pass"):
            break
    assert sim.play_mode == "back_pass_l"
    modes = run(sim, 31)
    assert modes[-1] == "indirect_free_kick_r" and modes[-2] == "back_pass_l"


def test_back_pass_switch_off_gives_a_free_kick():
    sim, ref = match(
        n_left=2, n_right=1, goalies=(1, None), params=QUIET.replace(back_passes=False)
    )
    sim.trainer("(move (player L 1) -45 0 0 0 0)")
    sim.trainer("(move (player L 2) -43.5 0 180 0 0)")
    sim.trainer("(move (ball) -44.1 0)")
    sim.command(1, "(kick 10 0)")
    sim.step()
    sim.command(0, "(catch 0)")
    assert sim.play_mode == "free_kick_l"


# --- set-play faults, ball stuck, field limits ---------------------------------------------------
def test_free_kick_fault_taker_kicks_again_after_dashing():
    sim, ref = match()
    sim.trainer("(change_mode free_kick_l)")
    sim.trainer("(move (player L 1) -0.6 0 0 0 0)")
    sim.trainer("(move (ball) 0 0)")
    sim.command(0, "(kick 10 0)")
    assert sim.play_mode == "play_on"
    sim.step()
    sim.command(0, "(dash 50)")
    sim.step()
    sim.step()
    assert sim.kickable(0)
    sim.command(0, "(kick 10 0)")
    assert sim.play_mode == "free_kick_fault_l"
    modes = run(sim, 31)
    assert modes[-1] == "free_kick_r"


def test_free_kick_faults_switch_off():
    sim, ref = match(params=QUIET.replace(free_kick_faults=False))
    sim.trainer("(change_mode free_kick_l)")
    sim.trainer("(move (player L 1) -0.6 0 0 0 0)")
    sim.trainer("(move (ball) 0 0)")
    sim.command(0, "(kick 10 0)")
    sim.step()
    sim.command(0, "(dash 50)")
    sim.step()
    sim.step()
    sim.command(0, "(kick 10 0)")
    assert sim.play_mode == "play_on"


def test_ball_stuck_for_drop_ball_time_is_dropped():
    sim, ref = match(params=QUIET.replace(drop_ball_time=40))
    sim.trainer("(move (ball) 10 10)")
    modes = run(sim, 45)
    assert "drop_ball" in [m for _, m in ref.messages]
    assert modes.count("play_on") == 45  # the drop ball passes through at once


def test_players_beyond_pitch_plus_5_are_put_on_its_edge():
    sim, ref = match()
    sim.trainer("(move (player L 1) -70 50 0 0 0)")
    sim.step()
    assert tuple(sim.player_pos[0]) == (-57.5, 39.0)


# --- half time and the end -------------------------------------------------------------------------
def test_half_time_and_alternating_kick_off_and_time_over():
    p = QUIET.replace(half_time=2.0)  # 20 cycles per half
    sim = Simulator(p, n_left=1, n_right=1, rng=0, play_mode="before_kick_off")
    ref = Referee(sim)
    sim.trainer("(start)")
    sim.trainer("(move (player left 1) -0.5 0 0)")
    sim.command(0, "(kick 20 90)")
    modes = run(sim, 20)
    assert sim.play_mode == "before_kick_off" and sim.time == 20
    sim.trainer("(start)")
    assert sim.play_mode == "kick_off_r"
    ref.score[0] = 1  # a decided match ends at the end of normal time
    sim.trainer("(move (player right 1) 0.5 0 180)")
    sim.command(1, "(kick 20 90)")
    run(sim, 25)
    assert sim.play_mode == "time_over" and sim.time == 40
    assert "play_on" in modes  # the kick-off kick started play in the first half


def test_referee_snapshot_round_trip():
    sim, ref = match()
    sim.trainer("(move (ball) 45 0 0 3.0 0)")
    run(sim, 3)
    snap = sim.get_state()
    a = run(sim, 60)
    sim.set_state(snap)
    b = run(sim, 60)
    assert a == b and ref.score == [1, 0]


def test_intentional_foul_is_charged_with_the_detect_probability():
    charged = 0
    for seed in range(20):
        sim, ref = match()
        sim.rng = np.random.default_rng(seed)
        sim.trainer("(move (player L 1) 0 0 0 0 0)")
        sim.trainer("(move (player R 1) 0.9 0 180 0 0)")
        sim.trainer("(move (ball) 0.5 0)")
        sim.command(sim.index("r", 1), "(dash 10)")
        sim.step()
        sim.trainer("(move (ball) 0.5 0)")
        sim.command(0, "(tackle 0 on)")
        if sim.play_mode.startswith("foul_charge"):
            charged += 1
            assert sim.play_mode == "foul_charge_l"
    assert 3 <= charged <= 17


# --- illegal defence ----------------------------------------------------------------------
def test_illegal_defense_is_called_after_the_duration_and_gives_a_free_kick():
    """illegal_defense_number = 2: after the left team's kick, with the ball in the right
    half, two right defenders within illegal_defense_dist_x of their goal line for more
    than illegal_defense_duration cycles: illegal_defense_r, 30 cycles later free_kick_l
    at (41.5, 0)."""
    params = QUIET.replace(illegal_defense_number=2, illegal_defense_duration=20)
    sim, ref = match(n_left=1, n_right=3, params=params)
    sim.trainer("(move (player R 2) 45 5 180 0 0)")
    sim.trainer("(move (player R 3) 45 -5 180 0 0)")  # both within 16.5 m of x = 52.5
    sim.trainer("(move (player L 1) 9.4 0 0 0 0)")
    sim.trainer("(move (ball) 10 0)")
    sim.command(0, "(kick 10 0)")
    modes = run(sim, 60)
    t = transitions(modes)
    assert "illegal_defense_r" in modes, t
    k = modes.index("illegal_defense_r") + 1
    assert k == params.illegal_defense_duration + 1  # counted from the first analyse
    assert tuple(sim.ball_pos) == (41.5, 0.0)
    assert t[-1] == (k + 31, "free_kick_l")


def test_illegal_defense_needs_the_number_of_defenders_and_is_off_by_default():
    for params, defenders in ((QUIET.replace(illegal_defense_number=3), 2), (QUIET, 2)):
        sim, ref = match(n_left=1, n_right=3, params=params)
        sim.trainer("(move (player R 2) 45 5 180 0 0)")
        sim.trainer("(move (player R 3) 45 -5 180 0 0)")
        sim.trainer("(move (player L 1) 9.4 0 0 0 0)")
        sim.trainer("(move (ball) 10 0)")
        sim.command(0, "(kick 10 0)")
        modes = run(sim, 60)
        assert not any(m.startswith("illegal_defense") for m in modes), (
            params,
            defenders,
        )
