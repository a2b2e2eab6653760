"""``soccer train`` as users expect it (issue 10, item 6): the run-folder guard, one-line
errors naming the key, the evaluation line; ``soccer plot`` writes a PNG."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

pytest.importorskip("sb3_contrib")

from training import plot as PL  # noqa: E402
from training import train as TR  # noqa: E402

SMOKE = str(Path(__file__).resolve().parents[1] / "configs" / "train" / "smoke.toml")
TINY = [
    "--no-progress",
    "--total-timesteps",
    "512",
    "--set",
    "eval_every=0",
    "--set",
    "checkpoint_every=0",
    "--set",
    "self_play=false",
]


def test_an_existing_run_folder_is_not_overwritten(tmp_path, capsys):
    run = tmp_path / "smoke__s0"
    run.mkdir()
    (run / "config.json").write_text("{}")
    (run / "eval.jsonl").write_text('{"old": 1}\n')
    assert TR.main(["--config", SMOKE, "--out", str(tmp_path), *TINY]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--resume" in err and "--overwrite" in err
    assert (run / "eval.jsonl").read_text() == '{"old": 1}\n'  # untouched
    assert not (run / "final.zip").exists()
    assert (
        TR.main(["--config", SMOKE, "--out", str(tmp_path), *TINY, "--overwrite"]) == 0
    )
    assert (run / "final.zip").is_file() and not (run / "eval.jsonl").exists()
    assert json.loads((run / "config.json").read_text())["total_timesteps"] == 512
    capsys.readouterr()
    assert (
        TR.main(
            [
                "--config",
                SMOKE,
                "--out",
                str(tmp_path),
                *TINY,
                "--overwrite",
                "--resume",
                str(run / "final.zip"),
            ]
        )
        == 2
    )
    assert "exclude" in capsys.readouterr().err


@pytest.mark.parametrize(
    "args, key",
    [
        (["--total-timesteps", "0"], "total_timesteps"),
        (["--total-timesteps", "-5"], "total_timesteps"),
        (["--set", "n_envs=two"], "n_envs"),
        (["--set", "n_envs=0"], "n_envs"),
        (["--set", "learning_rate=-1e-3"], "learning_rate"),
        (["--set", "gamma=1.5"], "gamma"),
        (["--set", "self_play=3"], "self_play"),
        (["--set", "net_arch=[64, -1]"], "net_arch"),
        (["--set", "opponents=action_map"], "opponents"),
        (["--set", "bc_matches=-2"], "bc_matches"),
        (["--set", "no_such_key=1"], "no_such_key"),
    ],
)
def test_bad_values_are_one_line_errors_naming_the_key(tmp_path, capsys, args, key):
    assert (
        TR.main(["--config", SMOKE, "--out", str(tmp_path), "--no-progress", *args])
        == 2
    )
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("soccer train:") and key in err
    assert not any(tmp_path.iterdir())  # nothing written


def test_the_evaluation_line_says_steps_wdl_and_the_ci(tmp_path, capsys):
    args = [
        "--config",
        SMOKE,
        "--out",
        str(tmp_path),
        "--no-progress",
        "--total-timesteps",
        "1024",
        "--set",
        "checkpoint_every=0",
        "--set",
        "self_play=false",
    ]
    assert TR.main(args) == 0
    out = capsys.readouterr().out
    assert "run folder" in out and "tensorboard --logdir" in out
    (line,) = [x for x in out.splitlines() if x.startswith("eval @")]
    assert "1,024 steps" in line and "W/D/L" in line and "95% CI" in line
    row = json.loads(
        (tmp_path / "smoke__s0" / "eval.jsonl").read_text().splitlines()[0]
    )
    assert line == TR.eval_line(row)


def _fake_run(root: Path, name: str, gds: list[float]) -> Path:
    d = root / name
    d.mkdir(parents=True)
    with (d / "eval.jsonl").open("w") as f:
        for k, gd in enumerate(gds):
            f.write(
                json.dumps(
                    {
                        "timesteps": 1000 * (k + 1),
                        "goal_diff": gd,
                        "win_rate": max(0.0, min(1.0, 0.5 + gd / 4)),
                        "opponent": "action_map",
                    }
                )
                + "\n"
            )
    return d


def test_soccer_plot_writes_a_png(tmp_path, capsys):
    runs = [
        _fake_run(tmp_path, f"a__s{k}", [-1.0 + k * 0.1, 0.0, 0.5 + k])
        for k in range(3)
    ]
    runs.append(_fake_run(tmp_path, "b__s0", [-2.0, -1.0]))
    out = tmp_path / "figs" / "curves.png"
    assert PL.main([*map(str, runs), "--out", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 5000
    band = PL.arm_curves([PL.read_evals(r) for r in runs[:3]], "goal_diff")
    assert list(band["steps"]) == [1000.0, 2000.0, 3000.0]
    assert band["lo"][2] < band["mean"][2] < band["hi"][2]
    assert (
        PL.main([str(runs[3]), "--out", str(tmp_path / "one.png"), "--by", "run"]) == 0
    )
    capsys.readouterr()
    assert PL.main([str(tmp_path), "--out", str(tmp_path / "x.png")]) == 2
    assert "eval.jsonl" in capsys.readouterr().err
