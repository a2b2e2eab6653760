"""The env's judge (``soccer_env.referee.Judge``): one goal test for both referee modes,
the referee-off restarts, reading the referee's decisions, half time; and the possession
rule (``soccer_env.possession``)."""

from __future__ import annotations

import numpy as np
import pytest

import soccer_env
from soccer_env import possession
from soccer_env import referee as referee_module
from soccer_env.params import ServerParams
from soccer_env.referee import (
    LEFT,
    NEUTRAL,
    RIGHT,
    Judge,
    Referee,
    Verdict,
    cross_goal_line,
    goal_scored,
)
from soccer_env.simulator import Simulator

BALL, GOAL_WIDTH = 0.085, 14.02


def server_cross_goal_line(side, prev, ball) -> bool:
    """``Referee::crossGoalLine`` transcribed from the server (src/referee.cpp)."""
    line = 105.0 * 0.5 + BALL
    if (
        prev[0] == ball[0]
        or abs(ball[0]) <= line
        or abs(prev[0]) > line
        or side * ball[0] >= 0
    ):
        return False
    if abs(prev[1]) > GOAL_WIDTH * 0.5 + 0.06 and abs(prev[0]) > 105.0 * 0.5:
        return False
    gradient = (ball[1] - prev[1]) / (ball[0] - prev[0])
    offset = prev[1] - gradient * prev[0]
    return abs(gradient * (line * -side) + offset) <= GOAL_WIDTH * 0.5 + 0.06


def test_the_goal_test_is_the_servers_on_random_crossings():
    rng = np.random.default_rng(7)
    n = 0
    for _ in range(20000):
        px = rng.uniform(49.0, 52.6) * rng.choice((-1, 1))
        prev = (px, rng.uniform(-9.0, 9.0))
        ball = (
            px + np.sign(px) * rng.uniform(0.0, 3.0),
            prev[1] + rng.uniform(-2.0, 2.0),
        )
        for side in (LEFT, RIGHT):
            want = server_cross_goal_line(side, prev, ball)
            assert cross_goal_line(side, prev, ball, BALL, GOAL_WIDTH) is want
            n += want
    assert n > 1000  # many real goals among them


def test_goal_scored_names_the_scoring_side():
    assert goal_scored((52.0, 0.0), (53.0, 0.0), BALL, GOAL_WIDTH) == LEFT
    assert goal_scored((-52.0, 1.0), (-53.0, 1.0), BALL, GOAL_WIDTH) == RIGHT
    assert goal_scored((52.0, 7.0), (53.0, 7.2), BALL, GOAL_WIDTH) == NEUTRAL  # wide
    assert goal_scored((52.6, 10.0), (52.6, 0.0), BALL, GOAL_WIDTH) == NEUTRAL


def test_both_referee_modes_share_the_goal_test(monkeypatch):
    """With the one test disabled, neither the referee nor the referee-off judge scores."""

    def shoot(referee: bool) -> tuple[int, int]:
        e = soccer_env.parallel_env(
            "1v1", referee=referee, noise=False, max_cycles=30, end_on_goal=True
        )
        e.reset(seed=0)
        e.sim.change_mode("play_on")
        e.sim.move_ball(50.0, 3.0, 2.0, 0.0)  # beside the right goalie (50, 0)
        while e.agents:
            e.step({})
        return e.score

    assert shoot(True) == shoot(False) == (1, 0)
    monkeypatch.setattr(referee_module, "cross_goal_line", lambda *a: False)
    assert shoot(True) == shoot(False) == (0, 0)


def _sim(referee: bool) -> Simulator:
    sim = Simulator(ServerParams(), n_left=2, n_right=2, rng=0, play_mode="play_on")
    if referee:
        Referee(sim)
    return sim


def test_referee_off_a_goal_restarts_from_the_kick_off_spots():
    placed = []
    judge = Judge(ServerParams(), lambda sim, side: placed.append(side))
    sim = _sim(referee=False)
    sim.move_ball(53.0, 0.0, 1.0, 0.0)
    v = judge.judge(sim, "play_on", (52.0, 0.0), (53.0, 0.0), restart_after_goal=True)
    assert v == Verdict(goal=LEFT, restarted=True, out_of_play=True)
    assert placed == [RIGHT]  # the conceding team kicks off
    assert sim.pos[0].tolist() == [0.0, 0.0] and sim.vel[0].tolist() == [0.0, 0.0]
    # the episode ends at the goal: nothing is moved
    sim.move_ball(-53.0, 1.0)
    v = judge.judge(
        sim, "play_on", (-52.0, 1.0), (-53.0, 1.0), restart_after_goal=False
    )
    assert v == Verdict(goal=RIGHT, restarted=False, out_of_play=True)
    assert placed == [RIGHT] and sim.pos[0].tolist() == [-53.0, 1.0]


def test_referee_off_out_of_play_and_a_placed_ball():
    judge = Judge(ServerParams(), lambda sim, side: None)
    sim = _sim(referee=False)
    assert judge.judge(sim, "play_on", (0.0, 33.9), (0.0, 34.2), True) == Verdict(
        0, False, True
    )
    assert judge.judge(sim, "play_on", (0.0, 0.0), (1.0, 0.0), True) == Verdict(
        0, False, False
    )
    jump = 2.0 * ServerParams().ball_speed_max + 0.01
    assert judge.judge(sim, "play_on", (0.0, 0.0), (jump, 0.0), True) == Verdict(
        0, True, False
    )


@pytest.mark.parametrize(
    "prev_mode, mode, verdict",
    [
        ("play_on", "play_on", Verdict(NEUTRAL, False, False)),
        ("play_on", "goal_l", Verdict(LEFT, True, True)),
        ("play_on", "goal_r", Verdict(RIGHT, True, True)),
        ("play_on", "kick_in_r", Verdict(NEUTRAL, True, True)),
        ("kick_in_r", "play_on", Verdict(NEUTRAL, False, False)),
        ("goal_l", "kick_off_r", Verdict(NEUTRAL, True, False)),
        ("goal_l", "goal_l", Verdict(NEUTRAL, False, False)),
    ],
)
def test_referee_on_the_judge_reads_the_mode_change(prev_mode, mode, verdict):
    judge = Judge(ServerParams(), lambda sim, side: None)
    sim = _sim(referee=True)
    sim.change_mode(mode)
    assert judge.judge(sim, prev_mode, (0.0, 0.0), (0.0, 0.0), True) == verdict


def test_referee_on_half_time_puts_the_players_back_and_kicks_off():
    placed = []
    params = ServerParams()
    judge = Judge(params, lambda sim, side: placed.append(side))
    sim = _sim(referee=True)
    sim.set_time(params.half_time_cycles)
    sim.change_mode("before_kick_off")
    v = judge.judge(sim, "play_on", (0.0, 0.0), (0.0, 0.0), True)
    assert v.restarted and placed == [RIGHT] and sim.play_mode == "kick_off_r"


# --- possession -------------------------------------------------------------------------------
def test_the_toucher_is_the_holder_then_the_nearest_collider_then_the_nearest_kicker():
    sim = _sim(referee=False)
    sim.place_ball(0.0, 0.0)
    for i, x in enumerate((0.5, 0.4, -0.3, 3.0)):
        sim.place_player(i, x, 0.0)
    sim.collided[:] = False
    assert possession.toucher(sim, frozenset()) == -1
    assert possession.toucher(sim, frozenset({0, 1})) == 1  # the nearer kicker
    assert possession.toucher(sim, frozenset({3})) == 3
    sim.collided[[0, 1, 4]] = True  # the ball collided with players 0 and 3
    assert possession.toucher(sim, frozenset({1, 2})) == 0  # a collision beats a kick
    sim.ball_holder = 3
    assert possession.toucher(sim, frozenset({1})) == 3  # the goalie's hands beat all


def test_possession_is_the_possessors_side():
    sides = np.array([1, 1, -1, -1])
    assert [possession.side_of(i, sides) for i in (-1, 0, 3)] == [0, 1, -1]


def test_env_step_reads_in_phases():
    """step() is short: the phases are named methods (act, settle, infos, end)."""
    import inspect

    from soccer_env.env import SoccerParallelEnv

    src = inspect.getsource(SoccerParallelEnv.step)
    body = src.split('"""')[-1]
    assert len(body.strip().splitlines()) <= 25, body
    for phase in (
        "_act()",
        "sim.step()",
        "_settle(",
        "observe(",
        "compute(",
        "_infos(",
    ):
        assert phase in body, phase
