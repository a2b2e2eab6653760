"""Rewards: scoring (with and without the referee), shaped terms, their reporting."""

from __future__ import annotations

import numpy as np
import pytest

import soccer_env
from soccer_env import commands
from soccer_env.rewards import REWARD_TERMS

ALL_TERMS = {
    "scoring": 1.0,
    "ball_progress": 0.5,
    "possession": 0.01,
    "first_touch": 0.2,
    "checkpoints": 1.0,
}


def _shot(env, x=51.0, y=0.0, vx=2.0, vy=0.0):
    """The ball rolling from (x, y) at (vx, vy) m/cycle, play on."""
    sim = env.sim
    sim.place_ball(x, y)
    sim.vel[0] = (vx, vy)
    if sim.play_mode != "play_on":
        sim.change_mode("play_on")


def _run_until_goal(env, limit=10):
    for _ in range(limit):
        out = env.step({})
        if any(r != 0 for r in out[1].values()):
            return out
    raise AssertionError("no goal")


@pytest.mark.parametrize("referee", [True, False])
@pytest.mark.parametrize("side", [1, -1])
def test_a_goal_gives_plus_one_to_the_scorers_and_minus_one_to_the_others(
    referee, side
):
    e = soccer_env.parallel_env("3v3", referee=referee, noise=False, max_cycles=100)
    e.reset(seed=0)
    _shot(e, x=51.0 * side, vx=2.0 * side)
    obs, rew, term, _trunc, info = _run_until_goal(e)
    scorers = "left" if side > 0 else "right"
    for agent, r in rew.items():
        expected = 1.0 if agent.startswith(scorers) else -1.0
        assert r == expected and info[agent]["reward_terms"] == {"scoring": expected}
    assert e.score == ((1, 0) if side > 0 else (0, 1))
    assert all(i["score"] == e.score for i in info.values())
    assert not any(term.values())  # end_on_goal is off
    v = e.decode_observation(obs[f"{scorers}_2"])
    assert (v.score_us, v.score_them) == (1, 0)
    if referee:
        assert e.sim.play_mode == ("goal_l" if side > 0 else "goal_r")
        assert v.play_mode == "goal_us"
    else:  # the env restarts from the kick-off spots, the ball at the centre
        assert e.sim.pos[0].tolist() == [0.0, 0.0] and e.sim.play_mode == "play_on"


@pytest.mark.parametrize("referee", [True, False])
def test_end_on_goal_terminates(referee):
    e = soccer_env.parallel_env("3v3", referee=referee, end_on_goal=True)
    e.reset(seed=0)
    _shot(e)
    _obs, _rew, term, trunc, _info = _run_until_goal(e)
    assert all(term.values()) and not any(trunc.values()) and e.agents == []


@pytest.mark.parametrize("referee", [True, False])
def test_a_shot_wide_of_the_posts_is_no_goal(referee):
    e = soccer_env.parallel_env(
        "3v3", referee=referee, noise=False, end_on_out_of_play=True
    )
    e.reset(seed=0)
    _shot(e, y=7.3)  # the posts' outer edges are at |y| = 7.01 + 0.06 ... plus the ball
    for _ in range(5):
        _obs, rew, term, _trunc, _info = e.step({})
        assert all(r == 0 for r in rew.values())
        if not e.agents:
            break
    assert e.score == (0, 0) and all(term.values())  # ended: the ball went out
    assert abs(e.sim.pos[0, 1]) > 7.0 or e.sim.play_mode.startswith("goal_kick")


def test_the_goal_line_test_is_the_servers():
    e = soccer_env.parallel_env("1v1", referee=False)
    cross = e._crossed_goal_line
    gx = 52.5 + 0.085
    assert cross(52.0, 0.0, 53.0, 0.0) == 1
    assert cross(-52.0, 1.0, -53.0, 1.0) == -1
    assert cross(52.0, 0.0, 52.5, 0.0) == 0  # not over the line yet
    assert cross(53.0, 0.0, 54.0, 0.0) == 0  # already over it
    assert cross(52.0, 7.0, 53.0, 7.07) == 1  # in off the post's centre line
    assert cross(52.0, 7.0, 53.0, 7.2) == 0
    assert cross(50.0, 0.0, gx + 1e-9, 20.0) == 0  # crosses the line far wide
    assert cross(52.6, 10.0, 52.6, 0.0) == 0  # moved along y only


def test_ball_progress_is_zero_sum_and_points_at_the_opponent_goal():
    e = soccer_env.parallel_env(
        "3v3",
        referee=False,
        noise=False,
        rewards={"scoring": 0.0, "ball_progress": 1.0},
    )
    e.reset(seed=0)
    _shot(e, x=0.0, vx=-1.0)
    before = e.sim.pos[0, 0]
    _obs, rew, *_, info = e.step({})
    dx = e.sim.pos[0, 0] - before
    assert dx < 0
    assert rew["left_1"] == pytest.approx(dx / 52.5)
    assert rew["right_2"] == pytest.approx(-dx / 52.5)
    assert sum(rew.values()) == pytest.approx(0.0, abs=1e-12)
    assert info["left_1"]["reward_terms"] == {"ball_progress": rew["left_1"]}


def test_possession_and_first_touch():
    start = {
        "mode": "play_on",
        "ball": [0.7, 0.0],
        "left": [[0.0, 0.0, 0.0]],
        "right": [[-20.0, 0.0, 0.0]],
    }
    e = soccer_env.parallel_env(
        "1v1",
        referee=False,
        noise=False,
        start=start,
        rewards={"possession": 1.0, "first_touch": 1.0, "scoring": 0.0},
    )
    e.reset(seed=0)
    kick = e.action_kind.encode(commands.Kick(50.0, 0.0))
    # left_1 starts with the ball at his feet: his team has it, nobody touched it yet
    *_, info = e.step({})
    assert info["left_1"]["reward_terms"] == {"possession": 1.0, "first_touch": 0.0}
    assert info["right_1"]["reward_terms"] == {"possession": -1.0, "first_touch": 0.0}
    *_, info = e.step({"left_1": kick})
    assert info["left_1"]["reward_terms"]["first_touch"] == 0.0  # his team had the ball
    # now right_1 goes to the ball and kicks it: possession changes, first touch to him
    e.sim.pos[2] = e.sim.pos[0] + (0.5, 0.0)
    e.sim.vel[0] = 0.0
    *_, info = e.step({"right_1": kick})
    assert info["right_1"]["reward_terms"] == {"possession": 1.0, "first_touch": 1.0}
    assert info["left_1"]["reward_terms"] == {"possession": -1.0, "first_touch": 0.0}
    *_, info = e.step({})
    assert info["right_1"]["reward_terms"] == {"possession": 1.0, "first_touch": 0.0}


def test_checkpoints_are_collected_once_and_paid_out_on_a_goal():
    start = {
        "mode": "play_on",
        "ball": [10.6, 0.0],
        "left": [[10.0, 0.0, 0.0]],
        "right": [[-40.0, 20.0, 0.0]],
    }
    e = soccer_env.parallel_env(
        "1v1",
        referee=False,
        noise=False,
        start=start,
        rewards={"checkpoints": 1.0, "scoring": 1.0},
    )
    e.reset(seed=0)
    total = {a: 0.0 for a in e.possible_agents}
    terms = []
    dribble = e.action_kind.encode(commands.Kick(20.0, 0.0))
    dash = e.action_kind.encode(commands.Dash(100.0, 0.0))
    shoot = e.action_kind.encode(commands.Kick(100.0, 0.0))
    for t in range(200):
        view = e.decode_observation(e.observation_kind.observe(e.sim, e._match)[0])
        if view.kickable:
            act = shoot if view.pos[0] > 25 else dribble
        else:
            act = dash
        _obs, rew, _term, _trunc, info = e.step({"left_1": act})
        for a in rew:
            total[a] += rew[a]
        terms.append(info["left_1"]["reward_terms"]["checkpoints"])
        if e.score != (0, 0):
            break
    assert e.score == (1, 0)
    # 0.1 per checkpoint, ten in all: the goal paid the ones not yet collected
    assert sum(terms) == pytest.approx(1.0)
    assert terms[0] == pytest.approx(0.3)  # 42.5 m from the goal: the first three
    assert 0.3 < sum(terms[:-1]) < 1.0 and terms[-1] > 0
    assert total["left_1"] == pytest.approx(1.0 + 1.0)
    assert total["right_1"] == pytest.approx(-1.0)  # no checkpoints for the other team


def test_the_reward_is_the_weighted_sum_of_the_reported_terms():
    from tests.test_env_soak import chaser

    e = soccer_env.parallel_env("3v3", rewards=ALL_TERMS, max_cycles=400)
    obs, _ = e.reset(seed=0)
    rng = np.random.default_rng(0)
    seen = set()
    while e.agents:
        acts = {
            a: chaser(e.decode_observation(obs[a]), e.action_kind, rng)
            for a in e.agents
        }
        obs, rew, _term, _trunc, info = e.step(acts)
        for a in rew:
            t = info[a]["reward_terms"]
            assert set(t) == set(ALL_TERMS)
            assert rew[a] == pytest.approx(sum(ALL_TERMS[k] * v for k, v in t.items()))
            seen |= {k for k, v in t.items() if v != 0}
        assert sum(info[a]["reward_terms"]["possession"] for a in rew) == 0.0
        assert sum(
            info[a]["reward_terms"]["ball_progress"] for a in rew
        ) == pytest.approx(0.0)
    assert {"ball_progress", "possession", "first_touch", "checkpoints"} <= seen


def test_zero_weight_terms_are_not_computed_nor_reported():
    e = soccer_env.parallel_env("1v1", rewards={"scoring": 0.0, "possession": 0.5})
    e.reset(seed=0)
    info = e.step({})[4]
    assert set(info["left_1"]["reward_terms"]) == {"possession"}


def test_unknown_term_or_bad_weight():
    assert set(REWARD_TERMS) == {
        "scoring",
        "ball_progress",
        "possession",
        "first_touch",
        "checkpoints",
    }
    with pytest.raises(ValueError, match="goals_scored"):
        soccer_env.parallel_env("1v1", rewards={"goals_scored": 1.0})
    with pytest.raises(ValueError, match="rewards.scoring"):
        soccer_env.parallel_env("1v1", rewards={"scoring": float("nan")})
