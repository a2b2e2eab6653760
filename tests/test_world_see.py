"""``action_map:see``: the action-map team from its own senses (agents/world_see.py)."""

from __future__ import annotations

import numpy as np
import pytest

import agents
import soccer_env
from agents.formation import Formation
from agents.world import World, build_world
from agents.world_see import LOST, SeeActionMapPolicy
from soccer_env.obs_see import MAX_AGE

EPS = 1e-6  # an estimate this close to the true position is the true position


def _truth(sim, side: str) -> tuple[np.ndarray, np.ndarray]:
    """Ball (2,) and players (n, 2) in the team frame of ``side``."""
    s = 1.0 if side == "left" else -1.0
    return sim.pos[0] * s, sim.pos[1:] * s


def assert_no_unseen_truth(
    policy: SeeActionMapPolicy, worlds: dict[int, World], sim
) -> None:
    """No player's world holds the true position of an object it does not see now, and
    none holds an object it does not remember."""
    ball, players = _truth(sim, policy.side)
    mem = policy.senses
    mine = policy._gidx
    theirs = policy._others
    for k, w in worlds.items():
        g = mine[k]
        if mem.ball_age[g] > 0:  # not seen this cycle
            assert np.linalg.norm(w.ball - ball) > EPS, ("ball", k)
        if mem.ball_age[g] > MAX_AGE:
            assert w.ball_pos_count == LOST
        known = [j for j in theirs if mem.pl_age[g, j] <= MAX_AGE]
        assert w.n_them == len(known), (k, w.n_them, known)
        for j in theirs:
            if mem.pl_age[g, j] > 0 and w.n_them:
                assert np.min(np.linalg.norm(w.them_pos - players[j], axis=1)) > EPS, (
                    k,
                    j,
                )
        for kk, j in enumerate(mine):
            if kk != k and mem.pl_age[g, j] > 0:
                assert np.linalg.norm(w.us_pos[kk] - players[j]) > EPS, (k, j)


def _match(seed: int, cycles: int, check=None, scenario: str = "3v3", see_side="left"):
    env = soccer_env.parallel_env(scenario, max_cycles=cycles)
    other = "right" if see_side == "left" else "left"
    see = agents.make_policy("action_map:see", env=env, side=see_side, seed=seed)
    opp = agents.make_policy("chaser", env=env, side=other, seed=seed + 1)
    obs, _ = env.reset(seed=seed)
    see.reset(seed)
    opp.reset(seed + 1)
    trace = []
    while env.agents:
        acts = see.act(obs)
        if check is not None:
            check(see, env, obs)
        trace.append(
            tuple(sorted((a, np.asarray(x).tobytes()) for a, x in acts.items()))
        )
        acts.update(opp.act(obs))
        obs, *_ = env.step(acts)
    return trace, env.score


def test_the_see_world_never_holds_an_unseen_objects_true_position():
    seen_any = []

    def check(policy, env, obs):
        assert_no_unseen_truth(policy, policy.worlds, env.sim)
        seen_any.append(int((policy.senses.ball_age[policy._gidx] > 0).sum()))

    _match(2, 150, check)
    _match(3, 150, check, see_side="right")
    assert sum(seen_any) > 50  # the check ran on many unseen balls


def test_the_check_fails_on_the_true_state():
    """The full-state world (the true state) is caught by the same check."""
    caught = []

    def check(policy, env, obs):
        view = env.observation_kind.decode(np.stack([obs[a] for a in policy.agents]))
        full = build_world(
            view, list(range(len(policy.agents))), policy.agents, policy.model, True
        )
        worlds = dict.fromkeys(policy.worlds, full)
        try:
            assert_no_unseen_truth(policy, worlds, env.sim)
        except AssertionError:
            caught.append(True)

    _match(2, 40, check)
    assert len(caught) >= 30


def test_players_localise_and_see_the_ball_near_the_truth():
    errs, balls = [], []

    def check(policy, env, obs):
        ball, players = _truth(env.sim, policy.side)
        for k, w in policy.worlds.items():
            g = policy._gidx[k]
            if w.self_pos_count < 2:
                errs.append(np.linalg.norm(w.us_pos[k] - players[g]))
            if policy.senses.ball_age[g] == 0:
                d = np.linalg.norm(ball - players[g])
                balls.append(np.linalg.norm(w.ball - ball) / (d + 1.0))

    for side in ("left", "right"):
        _match(4, 120, check, see_side=side)
    assert len(errs) > 300 and len(balls) > 100
    assert np.median(errs) < 0.5 and max(errs) < 3.0
    assert np.median(balls) < 0.05


def test_a_teammate_not_remembered_is_at_its_default_location():
    env = soccer_env.parallel_env("3v3", max_cycles=20)
    obs, _ = env.reset(seed=0)
    pol = agents.make_policy("action_map:see", env=env, side="left", seed=0)
    pol.reset(0)
    pol.act(obs)
    start = Formation(pol._goalie, pol.model.goal_half_width).locations(np.zeros(2))
    unknown = 0
    for k, w in pol.worlds.items():
        g = pol._gidx[k]
        for j, gj in enumerate(pol._gidx):
            if j != k and pol.senses.pl_age[g, gj] > MAX_AGE:
                unknown += 1
                assert np.allclose(w.us_pos[j], start[j]), (k, j, w.us_pos[j])
    assert unknown  # at kick-off the forwards do not see the players behind them
    # later cycles: the team's default locations of the last cycle
    prev = pol.team.deflocs.copy()
    obs, *_ = env.step({})
    pol.act(obs)
    for k, w in pol.worlds.items():
        g = pol._gidx[k]
        for j, gj in enumerate(pol._gidx):
            if j != k and pol.senses.pl_age[g, gj] > MAX_AGE:
                assert np.allclose(w.us_pos[j], prev[j])


def test_lookaround_fires_when_the_ball_has_not_been_seen_for_a_while():
    env = soccer_env.parallel_env("1v1", referee=False, max_cycles=200)
    obs, _ = env.reset(seed=0)
    sim = env.sim
    sim.trainer("(move (player left 1) 0 0 0 0 0)")  # facing +x
    sim.trainer("(move (ball) 6 0 0 0 0)")  # in front: seen
    sim.trainer("(move (player right 1) 40 25 0 0 0)")
    pol = agents.make_policy("action_map:see", env=env, side="left", seed=0)
    pol.reset(0)
    agent = pol.agents[0]
    acts = pol.act(obs)
    assert pol.worlds[0].ball_pos_count == 0
    sim.trainer("(move (ball) -30 0 0 0 0)")  # behind him, far: out of sight
    tasks, counts = [], []
    for _ in range(40):
        obs, *_ = env.step(acts)
        acts = pol.act(obs)
        tasks.append(pol.last[agent].task)
        counts.append(pol.worlds[0].ball_pos_count)
    first = tasks.index("LookAround")
    assert all(c < 10 for c in counts[:first])  # not before the ball is lost
    assert counts[first] >= 10
    # looking around finds the ball again
    assert 0 in counts[first:]
    again = first + counts[first:].index(0)
    assert np.linalg.norm(pol.worlds[0].ball - sim.pos[0]) < 3.0
    assert "LookAround" not in tasks[again + 1 : again + 2]


def test_same_seed_same_match():
    a = _match(5, 200)
    b = _match(5, 200)
    assert a == b


def test_the_see_draws_leave_the_match_generator_alone():
    """The team's see draws come from its own generator: the simulator's stream is the
    one a team that draws nothing leaves (same actions, same simulator state)."""
    env = soccer_env.parallel_env("3v3", max_cycles=30)
    obs, _ = env.reset(seed=6)
    pol = agents.make_policy("action_map:see", env=env, side="left", seed=6)
    pol.reset(6)
    before = env.sim.rng.bit_generator.state
    pol.act(obs)
    assert env.sim.rng.bit_generator.state == before


def test_a_short_match_against_chaser():
    r = agents.play_match(
        "action_map:see", "chaser", scenario="3v3", seed=0, max_cycles=1000
    )
    assert r["cycles"] == 1000
    assert r["left"] == "action_map:see"
    assert r["score"][0] >= r["score"][1]


def test_an_unknown_option_is_refused():
    env = soccer_env.parallel_env("1v1")
    with pytest.raises(ValueError, match="unknown action_map option 'x'"):
        agents.make_policy("action_map:x", env=env, side="left")
