"""``soccer train`` and ``soccer eval`` (training.train, training.evaluate)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from training import evaluate

CONFIGS = sorted(  # the SB3 configs (rllib_*.toml are --engine rllib's: test_rllib.py)
    p
    for p in (Path(__file__).resolve().parent.parent / "configs" / "train").glob(
        "*.toml"
    )
    if not p.name.startswith("rllib_")
)


def test_eval_json_and_text(capsys):
    assert (
        evaluate.main(
            [
                "--left",
                "chaser",
                "--right",
                "random",
                "--scenario",
                "1v1",
                "--episodes",
                "2",
                "--max-cycles",
                "60",
                "--json",
            ]
        )
        == 0
    )
    out = json.loads(capsys.readouterr().out)
    assert out["wins"] + out["draws"] + out["losses"] == 2
    assert [m["a_side"] for m in out["matches"]] == ["left", "right"]
    lo, hi = out["goal_diff_ci95"]
    assert lo <= out["goal_diff_mean"] <= hi
    assert (
        evaluate.main(
            [
                "--left",
                "chaser",
                "--right",
                "random",
                "--episodes",
                "1",
                "--max-cycles",
                "20",
            ]
        )
        == 0
    )
    assert "W/D/L" in capsys.readouterr().out


def test_league_table(capsys):
    assert (
        evaluate.main(
            [
                "--league",
                "chaser",
                "random",
                "action_map",
                "--episodes",
                "1",
                "--max-cycles",
                "30",
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert out.splitlines()[0].split()[:2] == ["policy", "elo"]
    rows = evaluate.league(["chaser", "random"], episodes=2, max_cycles=20)
    assert sum(r["elo"] for r in rows) == pytest.approx(3000.0)


def test_eval_errors_say_what_to_do(capsys):
    assert (
        evaluate.main(["--left", "nobody", "--right", "random", "--episodes", "1"]) == 2
    )
    assert "unknown policy" in capsys.readouterr().err
    assert evaluate.main(["--left", "sb3:/does/not/exist", "--right", "random"]) == 2
    assert "soccer train" in capsys.readouterr().err


def test_mean_ci95():
    m, (lo, hi) = evaluate.mean_ci95(np.array([1, -1, 1, -1]))
    assert m == 0 and lo < 0 < hi


@pytest.mark.parametrize("path", CONFIGS, ids=[p.stem for p in CONFIGS])
def test_train_configs_parse(path):
    pytest.importorskip("stable_baselines3")
    from training.train import TrainConfig

    cfg = TrainConfig.from_toml(path)
    assert cfg.resolved_algo == (
        "MaskablePPO" if cfg.prior in ("options", "grid") else "PPO"
    )


def test_train_config_unknown_key(tmp_path):
    pytest.importorskip("stable_baselines3")
    from training.train import TrainConfig

    p = tmp_path / "bad.toml"
    p.write_text("[run]\nlearning_rat = 1.0\n")
    with pytest.raises(ValueError, match="unknown keys"):
        TrainConfig.from_toml(p)


def test_smoke_train_save_reload_evaluate_resume(tmp_path, capsys):
    """A few thousand steps of MaskablePPO with self-play snapshots, checkpoints and
    evaluation; then the saved model plays in ``soccer eval`` and the run resumes."""
    pytest.importorskip("sb3_contrib")
    from training import train

    cfg_path = str(CONFIGS[0].parent / "smoke.toml")
    assert (
        train.main(["--config", cfg_path, "--out", str(tmp_path), "--no-progress"]) == 0
    )
    run = tmp_path / "smoke__s0"
    for name in (
        "final.zip",
        "final.json",
        "config.json",
        "eval.jsonl",
        "checkpoints/step_1024.zip",
        "snapshots/snap_1024.zip",
    ):
        assert (run / name).is_file(), name
    assert len((run / "eval.jsonl").read_text().splitlines()) == 2
    assert list((run / "tb").iterdir())
    capsys.readouterr()
    assert (
        evaluate.main(
            [
                "--left",
                f"sb3:{run / 'final.zip'}",
                "--right",
                "chaser",
                "--scenario",
                "1v1",
                "--episodes",
                "2",
                "--max-cycles",
                "50",
                "--json",
            ]
        )
        == 0
    )
    assert json.loads(capsys.readouterr().out)["episodes"] == 2
    assert (
        train.main(
            [
                "--config",
                cfg_path,
                "--out",
                str(tmp_path),
                "--no-progress",
                "--total-timesteps",
                "2560",
                "--resume",
                str(run / "checkpoints" / "step_1024.zip"),
            ]
        )
        == 0
    )
    assert json.loads((run / "final.json").read_text())["timesteps"] >= 2560
    # the resumed run evaluates on its own schedule, counted from the checkpoint's steps
    rows = [json.loads(x) for x in (run / "eval.jsonl").read_text().splitlines()]
    assert [r["timesteps"] for r in rows[2:]] == [2048]  # eval_every 1024: 2048, (3072)


def test_ctrl_c_saves_a_resumable_model(tmp_path, monkeypatch):
    pytest.importorskip("sb3_contrib")
    from training import train

    calls = {"n": 0}

    def interrupt(self) -> bool:
        calls["n"] += 1
        if calls["n"] > 300:
            raise KeyboardInterrupt
        return True

    monkeypatch.setattr(train.TeamStatsCallback, "_on_step", interrupt)
    cfg_path = str(CONFIGS[0].parent / "smoke.toml")
    assert (
        train.main(["--config", cfg_path, "--out", str(tmp_path), "--no-progress"])
        == 130
    )
    saved = tmp_path / "smoke__s0" / "interrupted.zip"
    assert saved.is_file() and saved.with_suffix(".json").is_file()
    meta = json.loads(saved.with_suffix(".json").read_text())
    assert meta["prior"] == "options" and meta["algo"] == "MaskablePPO"
    # the saved model plays as an opponent of the Gymnasium env
    from training.gym_env import SoccerGymEnv

    env = SoccerGymEnv("1v1", opponents=f"sb3:{saved}", max_cycles=10)
    env.reset(seed=0)
    for _ in range(10):
        _, _, term, trunc, _ = env.step(env.action_space.sample())
    assert term or trunc


def test_the_shipped_checkpoint_plays_against_the_action_map_team(capsys):
    pytest.importorskip("sb3_contrib")
    ckpt = (
        Path(__file__).resolve().parents[1]
        / "checkpoints"
        / "1v1_options_maskable_ppo.zip"
    )
    assert ckpt.exists()
    code = evaluate.main(
        [
            "--left",
            "action_map",
            "--right",
            f"sb3:{ckpt}",
            "--scenario",
            "1v1",
            "--episodes",
            "2",
            "--seed",
            "0",
            "--max-cycles",
            "60",
            "--json",
        ]
    )
    assert code == 0
    result = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert result["episodes"] == 2 and len(result["matches"]) == 2
    assert all(m["cycles"] == 60 for m in result["matches"])


def test_soccer_rollout_plays_a_saved_model_through_the_sb3_prefix(capsys):
    pytest.importorskip("sb3_contrib")
    from agents.cli import rollout_main

    ckpt = (
        Path(__file__).resolve().parents[1]
        / "checkpoints"
        / "1v1_options_maskable_ppo.zip"
    )
    code = rollout_main(
        [
            "--scenario",
            "1v1",
            "--left",
            f"sb3:{ckpt}",
            "--right",
            "action_map",
            "--cycles",
            "40",
            "--quiet",
        ]
    )
    assert code == 0
    assert "sb3:1v1_options_maskable_ppo" in capsys.readouterr().out


def test_an_unknown_policy_prefix_is_a_clear_error():
    import agents
    import soccer_env

    env = soccer_env.parallel_env("1v1")
    with pytest.raises(ValueError, match=r"unknown policy prefix 'xyz:'.*sb3"):
        agents.make_policy("xyz:thing", env=env, side="left")
    with pytest.raises(FileNotFoundError, match="no saved model"):
        agents.make_policy("sb3:/nonexistent/model.zip", env=env, side="left")
