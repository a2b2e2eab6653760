"""``soccer experiment`` (training/experiment.py): config, report and targets."""

from __future__ import annotations

import json

import pytest

pytest.importorskip("stable_baselines3")

from training.experiment import ExperimentConfig, main, report
from training.train import TrainConfig, apply_overrides


def _fake_run(cfg, scenario, prior, seed, curve, final_gd):
    d = cfg.run_dir(scenario, prior, seed)
    d.mkdir(parents=True)
    with (d / "eval.jsonl").open("w") as f:
        for k, (win, gd) in enumerate(curve, start=1):
            f.write(
                json.dumps({"timesteps": 1000 * k, "win_rate": win, "goal_diff": gd})
                + "\n"
            )
    matches = [{"goals_for": max(g, 0), "goals_against": max(-g, 0)} for g in final_gd]
    gdm = sum(final_gd) / len(final_gd)
    (d / "final_eval.json").write_text(
        json.dumps(
            {
                "wins": sum(g > 0 for g in final_gd),
                "draws": sum(g == 0 for g in final_gd),
                "losses": sum(g < 0 for g in final_gd),
                "win_rate": sum(g > 0 for g in final_gd) / len(final_gd),
                "goal_diff_mean": gdm,
                "goal_diff_ci95": [gdm - 0.5, gdm + 0.5],
                "matches": matches,
            }
        )
    )


def test_report_finds_when_a_prior_reaches_the_raw_baseline(tmp_path):
    cfg = ExperimentConfig(
        out=str(tmp_path / "runs"),
        scenarios=["1v1"],
        priors=["raw", "options"],
        seeds=[0, 1],
        timesteps={"1v1": 10_000},
    )
    for s in (0, 1):
        _fake_run(
            cfg, "1v1", "raw", s, [(0.0, -4.0)] * 9 + [(0.0, -2.0)], [-2, -2, -2, -2]
        )
        # options reaches GD -2 at its second evaluation (2,000 steps = 0.2 of 10,000)
        _fake_run(
            cfg,
            "1v1",
            "options",
            s,
            [(0.0, -3.0), (0.5, -1.0)] + [(0.5, 1.0)] * 8,
            [1, 2, 1, 2],
        )
    text = report(cfg, tmp_path / "doc" / "results.md")
    assert (tmp_path / "doc" / "results" / "priors_1v1.png").is_file()
    assert "| options | ≤ 1,000 (0.10) | 2,000 (0.20) | yes |" in text  # raw never won
    assert "CI above 0 against action_map: options" in text
    assert "| raw commands | 2 | 0.00 | -2.00" in text


def test_config_errors_name_what_is_wrong(tmp_path):
    p = tmp_path / "e.toml"
    p.write_text('[experiment]\nscenarios = ["1v1"]\npriors = ["raw"]\n')
    with pytest.raises(ValueError, match=r"\[timesteps\].*1v1"):
        ExperimentConfig.from_toml(p)
    p.write_text(
        '[experiment]\nscenarios = ["1v1"]\npriors = ["nope"]\n[timesteps]\n1v1 = 10\n'
    )
    with pytest.raises(ValueError, match="1v1_nope.toml"):
        ExperimentConfig.from_toml(p)
    assert main(["--config", str(p), "--stage", "report"]) == 2


def test_the_shipped_experiment_config_covers_the_grid():
    cfg = ExperimentConfig.from_toml("configs/experiments/priors.toml")
    assert len(cfg.seeds) >= 3 and {"1v1", "3v3"} <= set(cfg.scenarios)
    assert set(cfg.priors) == {"raw", "options", "grid", "maps_obs"}
    assert len(cfg.runs()) == len(cfg.seeds) * len(cfg.scenarios) * len(cfg.priors)


def test_train_set_overrides():
    cfg = apply_overrides(
        TrainConfig(), ["eval_every=20_000", "net_arch=[64, 64]", "name=abc"]
    )
    assert cfg.eval_every == 20_000 and cfg.net_arch == [64, 64] and cfg.name == "abc"
    with pytest.raises(ValueError, match="KEY=VALUE"):
        apply_overrides(TrainConfig(), ["eval_evry=3"])
    with pytest.raises(ValueError, match="prior"):
        apply_overrides(TrainConfig(), ["prior=fancy"])
