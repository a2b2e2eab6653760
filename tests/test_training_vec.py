"""The ParallelEnv → SB3 VecEnv adapter (training.vec_env): slots, truncation, seeding,
reproducible training."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecMonitor

from training.vec_env import SoccerVecEnv


def _actions(venv: SoccerVecEnv, rng: np.random.Generator) -> np.ndarray:
    return rng.uniform(-1, 1, (venv.num_envs, *venv.action_space.shape)).astype(
        np.float32
    )


def test_slots_are_players():
    venv = SoccerVecEnv("3v3", 2, opponents=["chaser"], max_cycles=5)
    obs = venv.reset(seed=0)
    assert venv.num_envs == 6 and obs.shape == (6, venv.observation_space.shape[0])
    both = SoccerVecEnv("1v1", 3, learners="both", max_cycles=5)
    assert both.num_envs == 6 and both.reset(seed=0).shape[0] == 6


def test_truncation_is_flagged_and_auto_resets():
    venv = SoccerVecEnv("1v1", 2, opponents=["random"], max_cycles=5)
    venv.reset(seed=0)
    rng = np.random.default_rng(0)
    for t in range(5):
        obs, _, done, infos = venv.step(_actions(venv, rng))
        assert done.all() == (t == 4)
    for info in infos:
        assert info["TimeLimit.truncated"] is True
        assert info["terminal_observation"].shape == venv.observation_space.shape
        assert info["score"] == (0, 0) and info["outcome"] == 0
    # the returned observation is the first of the next match (clock back to 0)
    assert not np.array_equal(obs[0], infos[0]["terminal_observation"])
    obs, _, done, infos = venv.step(_actions(venv, rng))
    assert not done.any() and infos[0] == {}


def test_termination_is_not_a_timeout():
    # a 1 s (10-cycle) period: the referee ends the match by time_over before max_cycles
    venv = SoccerVecEnv("1v1", 1, opponents=["random"], max_cycles=100, half_time=1.0)
    venv.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(100):
        _, _, done, infos = venv.step(_actions(venv, rng))
        if done.any():
            break
    assert done.all()
    assert infos[0]["TimeLimit.truncated"] is False


def test_seed_and_reset_seed():
    a = SoccerVecEnv("1v1", 2, opponents=["random"], max_cycles=20)
    b = SoccerVecEnv("1v1", 2, opponents=["random"], max_cycles=20)
    a.seed(7)
    oa = a.reset()
    ob = b.reset(seed=7)
    assert np.array_equal(oa, ob)
    rng_a, rng_b = np.random.default_rng(1), np.random.default_rng(1)
    for _ in range(25):  # across an auto-reset
        ra = a.step(_actions(a, rng_a))
        rb = b.step(_actions(b, rng_b))
        assert np.array_equal(ra[0], rb[0]) and np.array_equal(ra[1], rb[1])
    # another seed: the (kick-off) start is the same, the random opponents are not
    c = SoccerVecEnv("1v1", 2, opponents=["random"], max_cycles=20)
    a.reset(seed=7)
    c.reset(seed=8)
    rng_a, rng_c = np.random.default_rng(1), np.random.default_rng(1)
    for _ in range(10):
        oa, oc = a.step(_actions(a, rng_a))[0], c.step(_actions(c, rng_c))[0]
    assert not np.array_equal(oa, oc)


def test_opponent_pool_draws_and_grows():
    venv = SoccerVecEnv("1v1", 4, opponents=["chaser", "random"], max_cycles=3)
    venv.reset(seed=0)
    assert set(venv.opponent_spec) <= {"chaser", "random"}
    venv.add_opponent("action_map", weight=100.0)
    rng = np.random.default_rng(0)
    for _ in range(3):
        venv.step(_actions(venv, rng))
    assert venv.opponent_spec.count("action_map") >= 3
    with pytest.raises(ValueError, match="empty"):
        venv.set_opponent_pool([])


def test_action_masks_per_slot():
    venv = SoccerVecEnv("3v3", 2, prior="options", opponents=["chaser"], max_cycles=5)
    venv.reset(seed=0)
    masks = np.stack(venv.env_method("action_masks"))
    assert masks.shape == (6, venv.action_space.n) and masks.any(axis=1).all()
    assert venv.has_attr("action_masks")


def _train(seed: int, prior: str = "raw") -> torch.Tensor:
    venv = VecMonitor(
        SoccerVecEnv(
            "1v1", 2, prior=prior, opponents=["chaser", "random"], max_cycles=40
        )
    )
    if prior == "raw":
        algo = PPO
    else:
        from sb3_contrib import MaskablePPO as algo
    model = algo(
        "MlpPolicy",
        venv,
        n_steps=32,
        batch_size=32,
        n_epochs=1,
        seed=seed,
        device="cpu",
        policy_kwargs={"net_arch": [16]},
    )
    model.learn(128)
    return torch.cat([p.detach().flatten() for p in model.policy.parameters()])


def test_ppo_seed_gives_identical_weights():
    a, b, c = _train(0), _train(0), _train(1)
    assert torch.equal(a, b)
    assert not torch.equal(a, c)


def test_maskable_ppo_seed_gives_identical_weights():
    pytest.importorskip("sb3_contrib")
    assert torch.equal(_train(0, "options"), _train(0, "options"))


def test_a_maskable_prior_without_masks_is_a_clear_error():
    venv = SoccerVecEnv("1v1", 1, prior="options", opponents=["chaser"], max_cycles=5)
    venv.reset(seed=0)
    group = venv._local
    for priors in group.priors:
        for prior in priors.values():
            # a broken prior: says maskable, masks nothing
            prior.mask = lambda agent: None
    with pytest.raises(RuntimeError, match="maskable returned no mask"):
        group.masks()
