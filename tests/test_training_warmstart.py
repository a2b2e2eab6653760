"""Fine-tuning a warm-started policy (training.train): ``init_policy`` loads a saved
policy, ``bc_temperature`` softens it, ``vf_warmup_steps`` freezes the actor while the
critic learns, ``target_kl`` reaches PPO."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch

pytest.importorskip("sb3_contrib")

from training import train as TR  # noqa: E402

CLONE = Path(__file__).resolve().parents[1] / "checkpoints" / "1v1_clone.zip"


def _cfg(tmp_path: Path, **kw) -> TR.TrainConfig:
    base = dict(
        name="ws",
        scenario="1v1",
        prior="options",
        n_envs=2,
        n_steps=64,
        batch_size=64,
        n_epochs=2,
        total_timesteps=256,
        eval_every=0,
        checkpoint_every=0,
        out=str(tmp_path),
        init_policy=str(CLONE),
        env={"max_cycles": 100},
        learning_rate=1e-3,
    )
    cfg = TR.TrainConfig(**(base | kw))
    cfg.check()
    return cfg


def _params(path: Path) -> dict[str, torch.Tensor]:
    from sb3_contrib import MaskablePPO

    policy = MaskablePPO.load(path, device="cpu").policy
    return {k: v.detach().clone() for k, v in policy.named_parameters()}


def _changed(a: dict[str, torch.Tensor], b: dict[str, torch.Tensor]) -> set[str]:
    return {k for k in a if not torch.equal(a[k], b[k])}


ACTOR = {
    "mlp_extractor.policy_net.0.weight",
    "mlp_extractor.policy_net.0.bias",
    "mlp_extractor.policy_net.2.weight",
    "mlp_extractor.policy_net.2.bias",
    "action_net.weight",
    "action_net.bias",
}


def test_critic_warmup_freezes_the_actor_and_trains_the_critic(tmp_path):
    src = _params(CLONE)
    frozen = _params(TR.train(_cfg(tmp_path, vf_warmup_steps=257), progress_bar=False))
    assert not _changed(src, frozen) & ACTOR  # the actor is the clone's, bit for bit
    assert _changed(src, frozen) - ACTOR  # the critic learned
    # without the warm-up (or once it is over) the actor moves too
    free = _params(TR.train(_cfg(tmp_path, seed=1), progress_bar=False))
    assert _changed(src, free) & ACTOR
    after = _params(
        TR.train(_cfg(tmp_path, seed=2, vf_warmup_steps=128), progress_bar=False)
    )
    assert _changed(src, after) & ACTOR


def test_temperature_softens_the_policy_and_keeps_its_choice(tmp_path):
    from sb3_contrib import MaskablePPO

    model = MaskablePPO.load(CLONE, device="cpu")
    obs = torch.as_tensor(
        np.random.default_rng(0).normal(size=(64, *model.observation_space.shape)),
        dtype=torch.float32,
    )
    with torch.no_grad():
        before = model.policy.get_distribution(obs).distribution.logits
        TR.temper(model.policy, 3.0)
        after = model.policy.get_distribution(obs).distribution.logits
    assert torch.equal(before.argmax(1), after.argmax(1))
    p_before, p_after = before.softmax(1).max(1).values, after.softmax(1).max(1).values
    assert (p_after <= p_before + 1e-6).all() and (p_after < p_before).any()


def test_init_policy_and_target_kl_reach_the_model(tmp_path):
    src = _params(CLONE)
    cfg = _cfg(tmp_path, target_kl=0.02, learning_rate=1e-12, total_timesteps=128)
    model_path = TR.train(cfg, progress_bar=False)
    got = _params(model_path)
    for k in ACTOR:  # a learning rate of 1e-12 leaves the loaded weights (to 1e-6)
        assert torch.allclose(src[k], got[k], atol=1e-6), k
    from sb3_contrib import MaskablePPO

    assert MaskablePPO.load(model_path, device="cpu").target_kl == 0.02


def test_bad_warm_start_values_are_clear_errors(tmp_path):
    with pytest.raises(ValueError, match="init_policy .*no such model zip"):
        _cfg(tmp_path, init_policy=str(tmp_path / "missing.zip"))
    with pytest.raises(ValueError, match="start from one of them"):
        _cfg(tmp_path, bc_matches=2)
    for key, value in (
        ("bc_temperature", 0.0),
        ("vf_warmup_steps", -1),
        ("target_kl", -0.1),
    ):
        with pytest.raises(ValueError, match=key):
            _cfg(tmp_path, **{key: value})
    # a raw-prior model does not fit an options run
    raw = TR.TrainConfig(name="raw", prior="raw", n_envs=1, out=str(tmp_path))
    from stable_baselines3 import PPO

    venv = TR.make_vec_env(raw)
    PPO("MlpPolicy", venv, device="cpu").save(tmp_path / "raw.zip")
    venv.close()
    with pytest.raises(ValueError, match="spaces"):
        TR.train(
            _cfg(tmp_path, init_policy=str(tmp_path / "raw.zip")), progress_bar=False
        )
