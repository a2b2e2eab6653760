"""Rules of the env step that the rest of the suite did not pin down: who kicks off after
a goal without the referee, ``ball_progress`` on restarts, and possession by the nearest
toucher. Each test sets a situation up by hand and fails if the rule is turned round."""

from __future__ import annotations

import numpy as np
import pytest

import soccer_env
from soccer_env import commands

FAR = {"left": [-30.0, 20.0], "right": [30.0, -20.0]}  # out of the ball's way


def _park(env, left=FAR["left"], right=FAR["right"]):
    sim = env.sim
    sim.pos[1] = left
    sim.pos[2] = right
    sim.vel[1:] = 0.0


def _shot_into(env, goal_side: int) -> None:
    """The ball rolling into the goal at x = goal_side * 52.5, play on."""
    sim = env.sim
    sim.place_ball(51.5 * goal_side, 0.0)
    sim.vel[0] = (2.0 * goal_side, 0.0)
    if sim.play_mode != "play_on":
        sim.change_mode("play_on")


def _kick_off_taker(env) -> str:
    """The side of the player nearest the ball (at the kick-off spot after a restart)."""
    sim = env.sim
    d = np.hypot(*(sim.pos[1:] - sim.pos[0]).T)
    return "left" if sim.side[int(np.argmin(d))] > 0 else "right"


@pytest.mark.parametrize("goal_side, conceding", [(1, "right"), (-1, "left")])
def test_the_conceding_team_kicks_off_without_the_referee(goal_side, conceding):
    env = soccer_env.parallel_env("1v1", referee=False, noise=False, max_cycles=50)
    env.reset(seed=0)
    _park(env)
    _shot_into(env, goal_side)
    for _ in range(5):
        _, rew, *_ = env.step({})
        if rew["left_1"] != 0:
            break
    assert rew["left_1"] == goal_side  # the goal was scored
    assert tuple(env.sim.pos[0]) == (0.0, 0.0)  # and play restarted at the centre
    assert _kick_off_taker(env) == conceding


@pytest.mark.parametrize("referee", [True, False])
def test_ball_progress_is_zero_when_the_ball_is_put_back(referee):
    """A goal, then the restart: the ball jumps ~52 m to the centre spot, which is
    no progress of anybody's; every term stays within what one cycle of play allows."""
    env = soccer_env.parallel_env(
        "1v1",
        referee=referee,
        noise=False,
        max_cycles=200,
        rewards={"scoring": 0.0, "ball_progress": 1.0},
    )
    env.reset(seed=0)
    _park(env)
    _shot_into(env, 1)
    max_step = 2.0 * env.params.ball_speed_max / 52.5  # half-pitch lengths per cycle
    jumped = False
    for _ in range(80):
        before = float(env.sim.pos[0, 0])
        _, _, term, trunc, info = env.step({})
        after = float(env.sim.pos[0, 0])
        progress = info["left_1"]["reward_terms"]["ball_progress"]
        if abs(after - before) > 10.0:  # the restart
            jumped = True
            assert progress == 0.0
        assert abs(progress) <= max_step
        if term["left_1"] or trunc["left_1"]:
            break
    assert jumped


def _both_kick(env, d_left: float, d_right: float) -> dict:
    """Ball at the centre, at rest; left_1 at distance d_left on its side, right_1 at
    d_right on the other; both kick in the same cycle. Returns the infos."""
    sim = env.sim
    sim.place_ball(0.0, 0.0)
    sim.pos[1] = (-d_left, 0.0)
    sim.pos[2] = (d_right, 0.0)
    sim.vel[1:] = 0.0
    sim.body[0] = sim.body_c[0] = 0.0
    sim.body[1] = sim.body_c[1] = np.pi
    kick = env.action_kind.encode(commands.Kick(30.0, 90.0))
    _, _, _, _, info = env.step({"left_1": kick, "right_1": kick})
    return info


@pytest.mark.parametrize("d_left, d_right, holder", [(0.5, 0.9, 1.0), (0.9, 0.5, -1.0)])
def test_possession_goes_to_the_nearest_of_two_touchers(d_left, d_right, holder):
    env = soccer_env.parallel_env(
        "1v1",
        referee=False,
        noise=False,
        max_cycles=20,
        action_kind="commands",
        rewards={"scoring": 0.0, "possession": 1.0},
    )
    env.reset(seed=0)
    env.sim.change_mode("play_on")
    info = _both_kick(env, d_left, d_right)
    # both were within the kickable area and kicked: the nearer one has the ball
    assert info["left_1"]["reward_terms"]["possession"] == holder
    assert info["right_1"]["reward_terms"]["possession"] == -holder


def test_every_agent_gets_its_info_when_no_reward_term_is_weighted():
    env = soccer_env.parallel_env("1v1", rewards={"scoring": 0.0}, max_cycles=3)
    env.reset(seed=0)
    _, rew, _, trunc, info = env.step({})
    assert set(info) == set(rew) == {"left_1", "right_1"}
    assert info["left_1"]["reward_terms"] == {} and info["left_1"]["score"] == (0, 0)
    env.step({})
    *_, trunc, info = env.step({})
    assert all(info[a]["TimeLimit.truncated"] for a in ("left_1", "right_1"))
