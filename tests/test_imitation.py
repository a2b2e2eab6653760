"""The imitation warm start (training.imitation, issue 10 items 2 and 7): cloning the
action-map team lowers the loss, and the cloned policy reproduces the arbiter's task
choice on most states of a held-out match."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("sb3_contrib")

from training.imitation import Expert, agreement, fit, play_demo  # noqa: E402
from training.train import TrainConfig, algo_class, make_vec_env  # noqa: E402


def _cfg(prior: str, **kw) -> TrainConfig:
    kw = {"bc_epochs": 8, "bc_max_cycles": 400, **kw}
    cfg = TrainConfig(
        scenario="1v1", prior=prior, n_envs=1, net_arch=[64, 64], seed=3, **kw
    )
    cfg.check()
    return cfg


def _model(cfg: TrainConfig):
    venv = make_vec_env(cfg)
    return algo_class(cfg.resolved_algo)(
        "MlpPolicy",
        venv,
        seed=cfg.seed,
        device="cpu",
        policy_kwargs={"net_arch": cfg.net_arch},
    )


def test_cloning_the_options_prior_learns_the_arbiters_choices():
    cfg = _cfg("options")
    demos = play_demo(cfg, 0, 11, "action_map")
    for k, seed in ((1, 12), (2, 13)):
        demos.extend(play_demo(cfg, k, seed, "action_map"))
    assert len(demos) == 3 * 400 and demos.mask and len(demos.mask) == len(demos)
    labels = np.asarray(demos.act)
    masks = np.stack(demos.mask)
    assert masks[np.arange(len(labels)), labels].all()  # every label is legal
    assert len(set(labels.tolist())) >= 3  # real choices, not one task
    model = _model(cfg)
    held = np.flatnonzero(np.asarray(demos.match) == 2)
    before = agreement(model, demos, held, masked=True)
    log: list[dict] = []
    fit(model, demos, {2}, cfg, 0, log)
    assert log[-1]["train_nll"] < 0.5 * log[0]["train_nll"]
    assert log[-1]["holdout_nll"] < log[0]["holdout_nll"]
    after = agreement(model, demos, held, masked=True)
    assert after["accuracy"] >= 0.85, after  # on the held-out match
    assert after["accuracy_choice"] >= 0.6, after  # where more than one option is legal
    assert after["accuracy"] > before["accuracy"]


def test_raw_labels_are_the_commands_the_team_sends():
    cfg = _cfg("raw", bc_max_cycles=120)
    demos = play_demo(cfg, 0, 5, "chaser")
    assert len(demos) == 120 and not demos.mask
    acts = np.stack(demos.act)
    assert acts.shape == (120, 13) and np.abs(acts).max() <= 1.0
    assert np.abs(acts).sum() > 0  # the team does something
    model = _model(cfg)
    log: list[dict] = []
    fit(model, demos, set(), cfg, 0, log)
    assert log[-1]["train_nll"] < log[0]["train_nll"]


def test_the_grid_prior_says_it_has_no_labels():
    import soccer_env
    from training.priors import make_prior

    env = soccer_env.parallel_env("1v1")
    with pytest.raises(ValueError, match="grid"):
        Expert(make_prior("grid", env, "left"), env, "left")
    with pytest.raises(ValueError, match="bc_matches"):
        TrainConfig(prior="grid", bc_matches=2).check()
