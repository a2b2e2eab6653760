"""The batched env: N matches in lockstep are bitwise N single envs (same seeds, same
actions), through automatic resets, with the referee on; Gymnasium vector spaces; clear
errors. The long comparisons are marked slow (``python -m pytest -q -m slow
tests/test_vector_env.py``)."""

from __future__ import annotations

import numpy as np
import pytest

import soccer_env
from soccer_env.vector_env import STATE_ARRAYS, vector_env


def compare(scenario: str, n_envs: int, cycles: int, seed: int = 100, **overrides) -> set[str]:
    """Step a vector env and ``n_envs`` single envs with the same random actions; assert
    every output and the whole simulator state agree bitwise at every cycle. Returns
    the play modes seen."""
    venv = vector_env(scenario, num_envs=n_envs, **overrides)
    singles = [soccer_env.parallel_env(scenario, **overrides) for _ in range(n_envs)]
    agents = venv.agents
    obs, info = venv.reset(seed=seed)
    for m, e in enumerate(singles):
        o, _ = e.reset(seed=seed + m)
        assert np.array_equal(obs[m], np.stack([o[a] for a in agents]))
    rng = np.random.default_rng(seed)
    discrete = venv.config.action_kind == "discrete"
    modes: set[str] = set()
    ends = 0
    for t in range(cycles):
        if discrete:
            act = rng.integers(0, venv.single_action_space.n, size=(n_envs, len(agents)))
        else:
            act = rng.uniform(-1, 1, size=(n_envs, len(agents), 13)).astype(np.float32)
        obs, rew, term, trunc, info = venv.step(act)
        for m, e in enumerate(singles):
            o, r, te, tr, inf = e.step(dict(zip(agents, act[m])))
            done = te[agents[0]] or tr[agents[0]]
            last = info["final_obs"][m] if done else obs[m]
            where = f"cycle {t}, match {m}"
            assert np.array_equal(last, np.stack([o[a] for a in agents])), where
            assert np.array_equal(rew[m], [r[a] for a in agents]), where
            assert (term[m], trunc[m]) == (te[agents[0]], tr[agents[0]]), where
            assert tuple(info["score"][m]) == inf[agents[0]]["score"], where
            for k, v in info["reward_terms"].items():
                assert np.array_equal(v[m], [inf[a]["reward_terms"][k] for a in agents]), where
            if done:
                ends += 1
                assert info["_final_obs"][m]
                o, _ = e.reset()
                assert np.array_equal(obs[m], np.stack([o[a] for a in agents])), where
            vs, ss = venv.envs[m].sim, e.sim
            for name in STATE_ARRAYS:
                assert np.array_equal(getattr(vs, name), getattr(ss, name)), f"{where}: {name}"
            assert (vs.play_mode, vs.time, vs.stoppage, vs.ball_holder) == (
                ss.play_mode, ss.time, ss.stoppage, ss.ball_holder), where  # fmt: skip
            assert vs.rng.bit_generator.state == ss.rng.bit_generator.state, where
            assert np.shares_memory(vs.pos, venv.state["pos"])  # the state is the batch's
            modes.add(vs.play_mode)
    assert ends > 0 or "max_cycles" not in overrides
    return modes


def test_1v1_bitwise_through_resets():
    modes = compare("1v1", 3, 700, max_cycles=300)
    assert {"play_on", "kick_off_l"} <= modes


def test_11v11_bitwise_with_half_time():
    modes = compare("11v11", 2, 400, max_cycles=350, half_time=15)  # 150-cycle halves
    assert "play_on" in modes and len(modes) >= 3


def test_discrete_actions_bitwise():
    compare("3v3", 2, 300, action_kind="discrete", max_cycles=200)


@pytest.mark.slow
def test_1v1_bitwise_over_thousands_of_cycles():
    modes = compare("1v1", 4, 4000, max_cycles=900)
    assert len(modes) >= 4, modes  # set pieces as well as play_on and kick-offs


@pytest.mark.slow
def test_11v11_bitwise_over_thousands_of_cycles():
    modes = compare("11v11", 2, 3000, max_cycles=1300, half_time=60)  # 600-cycle halves
    assert {"kick_off_l", "kick_off_r", "play_on"} <= modes, modes


def test_spaces_and_shapes():
    venv = vector_env("3v3", num_envs=4)
    n, dim = len(venv.agents), venv.single_observation_space.shape[0]
    assert venv.observation_space.shape == (4, n, dim)
    assert venv.action_space.shape == (4, n, 13)
    assert venv.single_action_space.shape == (13,)
    obs, info = venv.reset(seed=0)
    assert obs.shape == (4, n, dim) and obs.dtype == np.float32
    assert info["score"].shape == (4, 2)
    assert obs in venv.observation_space
    obs, rew, term, trunc, info = venv.step(venv.action_space.sample())
    assert rew.shape == (4, n) and term.shape == trunc.shape == (4,)
    assert info["reward_terms"]["scoring"].shape == (4, n)
    assert np.isfinite(obs).all() and obs in venv.observation_space
    d = vector_env("1v1", num_envs=3, action_kind="discrete")
    d.reset(seed=1)
    assert d.action_space.shape == (3, 2)
    d.step(d.action_space.sample())


def test_per_match_seeds():
    venv = vector_env("1v1", num_envs=2)
    a, _ = venv.reset(seed=[7, 7])
    assert np.array_equal(a[0], a[1])
    b, _ = venv.reset(seed=7)  # seeds 7 and 8
    assert np.array_equal(b[0], a[0])
    one = soccer_env.parallel_env("1v1")
    o, _ = one.reset(seed=8)
    assert np.array_equal(b[1], np.stack([o[x] for x in one.possible_agents]))


def test_clear_errors():
    with pytest.raises(ValueError, match="num_envs"):
        vector_env("1v1", num_envs=0)
    with pytest.raises(ValueError, match="pymunk"):
        vector_env("1v1", num_envs=2, collision_model="pymunk")
    with pytest.raises(ValueError, match="obs_kind"):
        vector_env("1v1", num_envs=2, obs_kind="see")
    venv = vector_env("1v1", num_envs=2)
    with pytest.raises(RuntimeError, match="reset"):
        venv.step(np.zeros((2, 2, 13), np.float32))
    venv.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        venv.step(np.zeros((2, 13), np.float32))
    bad = np.zeros((2, 2, 13), np.float32)
    bad[1, 0, 3] = np.nan
    with pytest.raises(ValueError, match="match 1, agent 'left_1'"):
        venv.step(bad)
    with pytest.raises(ValueError, match="2 seeds"):
        venv.reset(seed=[1, 2, 3])


GOAL_START = {"mode": "play_on", "ball": [50.0, 1.0], "ball_vel": [2.4, 0.0],
              "left": [[45.0, 5.0, 0.0]], "right": [[-30.0, 0.0, 180.0]]}  # fmt: skip


def test_stoppages_bitwise():
    """Each episode opens with a goal: the after-goal stoppage (time frozen, the
    referee's wait), the kick-off, play; then episodes end and restart."""
    modes = compare("1v1", 2, 400, max_cycles=130, start=GOAL_START)
    assert {"goal_l", "kick_off_r", "play_on"} <= modes, modes


def test_11v11_set_pieces_bitwise():
    """The ball runs over the goal line beside the goal: goal kicks (the players are
    cleared from the penalty area), then play."""
    start = {"mode": "play_on", "ball": [44.0, 25.0], "ball_vel": [2.0, 2.2], "ball_jitter": 3.0}
    modes = compare("11v11", 2, 250, max_cycles=100, start=start)
    assert "goal_kick_r" in modes, modes
