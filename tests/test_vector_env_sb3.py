"""The SB3 VecEnv over the batched env is SoccerVecEnv (raw prior), exactly: same
observations, rewards, dones and infos for the same seed, pool and actions, with
action-map opponents decided in one batched call; PPO learns on it."""

from __future__ import annotations

import numpy as np
import pytest

from training.batched_vec_env import BatchedSoccerVecEnv
from training.vec_env import SoccerVecEnv


def _same_steps(kw: dict, steps: int, seed: int = 3) -> int:
    ref = SoccerVecEnv(**kw)
    new = BatchedSoccerVecEnv(**kw)
    assert new.num_envs == ref.num_envs
    assert new.observation_space == ref.observation_space
    assert np.array_equal(ref.reset(seed=seed), new.reset(seed=seed))
    rng = np.random.default_rng(seed)
    ends = 0
    for t in range(steps):
        act = (
            np.stack([ref.action_space.sample() for _ in range(ref.num_envs)])
            if t % 2
            else rng.uniform(-1, 1, size=(ref.num_envs,) + ref.action_space.shape)
        )
        act = act.astype(ref.action_space.dtype)
        o1, r1, d1, i1 = ref.step(act)
        o2, r2, d2, i2 = new.step(act)
        assert np.array_equal(o1, o2), t
        assert np.array_equal(r1, r2), t
        assert np.array_equal(d1, d2), t
        for a, b in zip(i1, i2):
            assert a.keys() == b.keys(), t
            for k in a:
                assert np.array_equal(a[k], b[k]), (t, k)
        ends += int(d1.sum())
        assert ref.opponent_spec == new.opponent_spec
    ref.close()
    new.close()
    return ends


def test_same_as_soccer_vec_env_with_action_map_opponents():
    ends = _same_steps(
        dict(
            scenario="1v1", n_envs=3, opponents=["action_map", "random"], max_cycles=60
        ),
        steps=200,
    )
    assert ends > 0


def test_same_as_soccer_vec_env_3v3_both_learn():
    _same_steps(
        dict(scenario="3v3", n_envs=2, learners="both", max_cycles=50), steps=120
    )


def test_ppo_runs_on_it():
    from stable_baselines3 import PPO

    venv = BatchedSoccerVecEnv("1v1", 8, opponents=["action_map"], max_cycles=40)
    model = PPO(
        "MlpPolicy", venv, n_steps=16, batch_size=64, n_epochs=1, seed=0, device="cpu"
    )
    model.learn(256)
    assert model.num_timesteps >= 256


def test_refuses_map_priors():
    with pytest.raises(ValueError, match="raw"):
        BatchedSoccerVecEnv("1v1", 2, prior="options")


def test_soccer_train_picks_it_for_many_matches():
    from training.batched_vec_env import BATCHED_MIN_ENVS
    from training.train import TrainConfig, make_vec_env

    many = make_vec_env(
        TrainConfig(scenario="1v1", n_envs=BATCHED_MIN_ENVS, prior="raw")
    )
    assert isinstance(many.venv, BatchedSoccerVecEnv)
    few = make_vec_env(TrainConfig(scenario="1v1", n_envs=2, prior="raw"))
    assert isinstance(few.venv, SoccerVecEnv)
    mapped = make_vec_env(
        TrainConfig(scenario="1v1", n_envs=BATCHED_MIN_ENVS, prior="options")
    )
    assert isinstance(mapped.venv, SoccerVecEnv)  # the map priors stay on SoccerVecEnv
    pym = make_vec_env(
        TrainConfig(
            scenario="1v1",
            n_envs=BATCHED_MIN_ENVS,
            prior="raw",
            env={"collision_model": "pymunk"},
        )
    )
    assert isinstance(pym.venv, SoccerVecEnv)
    for v in (many, few, mapped, pym):
        v.close()
