"""``soccer experiment`` (training/experiment.py): config, statistics, stages' skip
logic and the report, on synthetic run folders with known per-seed scores."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

import training.experiment as ex
from training.experiment import ExperimentConfig, main, report
from training.train import TrainConfig, apply_overrides

T975 = {1: 12.706204736174704, 2: 4.302652729911275, 3: 3.182446305284263}
"""Student-t 0.975 quantiles by degrees of freedom (tables)"""


def _summary(gds, episodes=None):
    n = len(gds)
    gdm = sum(gds) / n
    return {
        "episodes": episodes or n,
        "wins": sum(g > 0 for g in gds),
        "draws": sum(g == 0 for g in gds),
        "losses": sum(g < 0 for g in gds),
        "goals_for": sum(max(g, 0) for g in gds),
        "goals_against": sum(max(-g, 0) for g in gds),
        "win_rate": sum(g > 0 for g in gds) / n,
        "goal_diff_mean": gdm,
        "goal_diff_ci95": [gdm - 0.5, gdm + 0.5],
        "matches": [{"goals_for": max(g, 0), "goals_against": max(-g, 0)} for g in gds],
    }


def _fake_run(cfg, prior, seed, final_gd=None, curve=(), posthoc=None, zips=()):
    """A run folder: ``eval.jsonl`` from ``curve`` [(win, gd)] at 1000, 2000, ...,
    ``final_eval.json`` from the per-match ``final_gd`` (None: unfinished),
    ``posthoc`` {steps: per-match GDs} files and empty checkpoint ``zips`` (steps)."""
    d = cfg.run_dir("1v1", prior, seed)
    d.mkdir(parents=True)
    with (d / "eval.jsonl").open("w") as f:
        for k, (win, gd) in enumerate(curve, start=1):
            row = {"timesteps": 1000 * k, "win_rate": win, "goal_diff": gd}
            f.write(json.dumps({**row, "episodes": 6}) + "\n")
    if final_gd is not None:
        (d / "final_eval.json").write_text(json.dumps(_summary(final_gd)))
    for steps, gds in (posthoc or {}).items():
        p = cfg.posthoc_dir("1v1", prior, seed) / f"step_{steps}.json"
        p.parent.mkdir(parents=True, exist_ok=True)
        key = ex._posthoc_key(cfg)
        p.write_text(json.dumps({"timesteps": steps, "posthoc": key, **_summary(gds)}))
    for steps in zips:
        (d / "checkpoints").mkdir(exist_ok=True)
        (d / "checkpoints" / f"step_{steps}.zip").write_bytes(b"")
    return d


def _cfg(tmp_path, priors=("raw", "options"), seeds=(0, 1, 2), **kw):
    return ExperimentConfig(
        out=str(tmp_path / "runs"),
        scenarios=["1v1"],
        priors=list(priors),
        seeds=list(seeds),
        timesteps={"1v1": 10_000},
        train={"eval_every": 1000, "eval_episodes": 6, "checkpoint_every": 1000},
        eval_episodes={"1v1": 4},
        **kw,
    )


# ------------------------------------------------------------------------ statistics
def test_seed_ci_is_t_based_across_seeds_and_na_below_two():
    s = ex.seed_stats([-3.0, -2.0, -1.0])  # mean -2, sd 1, n 3
    h = T975[2] / math.sqrt(3)
    assert s["n"] == 3 and s["mean"] == pytest.approx(-2.0)
    assert s["ci"] == pytest.approx((-2.0 - h, -2.0 + h), abs=1e-9)
    one = ex.seed_stats([0.7])
    assert one["n"] == 1 and all(math.isnan(x) for x in one["ci"])
    m, lo, hi = ex.band(np.array([[0.0, 1.0], [2.0, 1.0]]))
    assert m.tolist() == [1.0, 1.0]
    h2 = T975[1] * math.sqrt(2.0) / math.sqrt(2)  # sd of (0, 2) is sqrt 2
    assert lo == pytest.approx([1.0 - h2, 1.0]) and hi == pytest.approx([1 + h2, 1])
    _, lo1, _ = ex.band(np.array([[0.0, 1.0]]))
    assert np.isnan(lo1).all()  # one seed: no band


def test_welch_and_holm_match_scipy_and_hand_values():
    stats = pytest.importorskip("scipy.stats")
    scores = {
        "raw": [-3.0, -2.0, -1.0],
        "options": [0.0, 1.0, 2.0, 3.0],
        "bc_options": [1.0, 1.5, 0.5],
        "grid": [0.5],  # one seed: not tested
    }
    pairs = ex.comparisons(["raw", "options", "bc_options", "grid", "maps_obs"])
    assert pairs == [
        ("options", "raw"),
        ("bc_options", "raw"),
        ("grid", "raw"),
        ("maps_obs", "raw"),
        ("bc_options", "options"),
    ]
    rows = {(r["a"], r["b"]): r for r in ex.welch_table(scores, pairs)}
    # hand: vx = 1/3, vy = (5/3)/4; t = -3.5 / sqrt(0.75); Welch-Satterthwaite df
    r = rows[("options", "raw")]
    vx, vy = (5 / 3) / 4, 1 / 3
    assert r["t"] == pytest.approx(3.5 / math.sqrt(vx + vy))
    assert r["df"] == pytest.approx((vx + vy) ** 2 / (vx**2 / 3 + vy**2 / 2))
    p = {}
    for a, b in [("options", "raw"), ("bc_options", "raw"), ("bc_options", "options")]:
        ref = stats.ttest_ind(scores[a], scores[b], equal_var=False)
        assert rows[(a, b)]["p"] == pytest.approx(ref.pvalue, rel=1e-6)
        assert rows[(a, b)]["t"] == pytest.approx(ref.statistic, rel=1e-9)
        p[(a, b)] = ref.pvalue
    # Holm over the three tests made (grid and maps_obs are not tested)
    order = sorted(p, key=p.get)
    running = 0.0
    for rank, k in enumerate(order):
        running = max(running, min(1.0, (3 - rank) * p[k]))
        assert rows[k]["p_holm"] == pytest.approx(running, rel=1e-6)
    assert (
        rows[("grid", "raw")]["p"] is None
        and "not tested" in (rows[("grid", "raw")]["verdict"])
    )
    assert rows[("maps_obs", "raw")]["n_a"] == 0
    assert rows[("options", "raw")]["verdict"] == "**higher**"  # p_holm ≈ 0.01
    assert rows[("bc_options", "options")]["verdict"] == "no evidence of an effect"


def test_first_reach_and_the_fifth_target():
    steps = np.array([1000.0, 2000.0, 3000.0])
    assert ex.first_reach(steps, np.array([-1.0, 0.0, 1.0]), 0.0) == 2000.0
    assert ex.first_reach(steps, np.array([-1.0, -0.5, -0.1]), 0.0) is None
    assert ex.fifth_target(1000.0, 6000.0, 1000.0, 10_000, 0.2) == "yes"
    assert ex.fifth_target(2000.0, 6000.0, 1000.0, 10_000, 0.2) == "no"
    assert ex.fifth_target(1000.0, 4000.0, 1000.0, 10_000, 0.2).startswith(
        "undetermined"
    )
    assert ex.fifth_target(None, 4000.0, 1000.0, 10_000, 0.2) == "no"
    assert ex.fifth_target(2000.0, None, 1000.0, 10_000, 0.2).startswith("yes (raw")


# ---------------------------------------------------------------------------- report
def test_report_states_seeds_cis_tests_and_partial_results(tmp_path):
    cfg = _cfg(tmp_path, priors=("raw", "options", "bc_options", "grid"))
    # per-seed final GDs: raw -3, -2, -1; options 0, 1, 2 (4 matches each)
    for s, gd in enumerate((-3, -2, -1)):
        _fake_run(cfg, "raw", s, [gd] * 4, [(0.0, -3.0)] * 3)
    for s, gd in enumerate((0, 1, 2)):
        _fake_run(cfg, "options", s, [gd] * 4, [(0.0, -1.0), (0.5, 0.0), (0.5, 1.0)])
    _fake_run(cfg, "bc_options", 0, [1] * 4, [(0.5, 1.0)] * 3)  # one finished seed
    _fake_run(cfg, "bc_options", 1, None, [(0.5, 1.0)])  # still training: not counted
    text = report(cfg, tmp_path / "doc" / "results.md")
    assert (tmp_path / "doc" / "results" / "priors_1v1.png").is_file()
    h = T975[2] / math.sqrt(3)
    assert (
        f"| raw commands | 3 | 4 | s0 -3.00, s1 -2.00, s2 -1.00 | -2.00 "
        f"[{-2 - h:+.2f}, {-2 + h:+.2f}] |"
    ) in text
    assert (
        f"| options | 3 | 4 | s0 +0.00, s1 +1.00, s2 +2.00 | +1.00 [{1 - h:+.2f}"
        in text
    )
    assert "| +1.00 [-1.48, +3.48] | 0.67 [0.00, 1.00] | 8/4/0 |" in text  # clipped
    assert "| options, warm-started (cloning) | 1 | 4 | s0 +1.00 | +1.00 n/a |" in text
    assert "| masked grid | 0 | – |" in text
    assert (
        "options, warm-started (cloning) has 1" in text and "masked grid has 0" in text
    )
    assert "Started but not finished (not counted): 1v1_bc_options__s1." in text
    # only options vs raw has >= 2 seeds a side: Holm over one test = its p
    assert "over the 1 test made" in text
    row = next(x for x in text.splitlines() if x.startswith("| options vs raw"))
    cells = [c.strip() for c in row.split("|")]
    assert cells[2] == "3 vs 3" and cells[3] == "+3.00" and cells[6] == cells[7]
    assert "not tested (1 and 3 seeds" in text  # bc_options vs raw
    assert "options, warm-started (cloning) vs options: not tested (1 and 3" in text
    # the runs' own CIs (fake: gd ± 0.5) above 0: options seeds 1, 2 and bc seed 0
    assert (
        "is above 0 against action_map: options seed 1 (+1.00 [+0.50, +1.50], "
        "4 matches); options seed 2"
    ) in text
    assert "options seed 0" not in text
    assert "(no post-hoc evaluations yet" in text


def test_report_sample_efficiency_against_the_posthoc_opponent(tmp_path):
    cfg = _cfg(tmp_path, priors=("raw", "options", "grid"), seeds=(0, 1))
    ref = ex.reference_path(cfg, "1v1")
    ref.parent.mkdir(parents=True)
    ref.write_text(json.dumps({"posthoc": ex._posthoc_key(cfg), **_summary([3, 4])}))
    steps = [1000, 2000, 4000, 6000, 10_000]
    # seed-mean GD: raw 0, 0, 0.5, 1, 1 (reaches +1 at 6,000); options +1 from the
    # first checkpoint (1,000 <= 0.2 x 6,000); grid -1 then 0 (never +1)
    raw = {0: [0, 0, 0, 1, 1], 1: [0, 0, 1, 1, 1]}
    for s in (0, 1):
        _fake_run(
            cfg, "raw", s, [-1] * 4, posthoc={t: [g, g] for t, g in zip(steps, raw[s])}
        )
        _fake_run(cfg, "options", s, [0] * 4, posthoc={t: [1, 1 + s] for t in steps})
        _fake_run(
            cfg,
            "grid",
            s,
            [-2] * 4,
            posthoc={t: [-1 if t < 4000 else 0] * 2 for t in steps},
        )
    text = report(cfg, tmp_path / "doc" / "results.md")
    assert (tmp_path / "doc" / "results" / "priors_1v1_random.png").is_file()
    assert "`random` can be beaten: `action_map` against it scores +3.50" in text
    assert "played 2 matches against `random`" in text
    assert "`random` scored 8 goals in these 60 matches." in text  # grid's -1s
    assert (
        "| raw commands | 2 | ≤ 1,000 | 6,000 | s0 6,000, s1 4,000 | +1.00 [+1.00, +1.00] "
        "at 10,000 | 1.00:0.00 | (baseline) |" in (text)
    )
    assert "| options | 2 | ≤ 1,000 | ≤ 1,000 | s0 ≤ 1,000, s1 ≤ 1,000 | +1.25 " in text
    line = next(x for x in text.splitlines() if x.startswith("| options | 2 | ≤"))
    assert line.endswith("| 1.25:0.00 | yes |")
    assert (
        "| masked grid | 2 | 4,000 | not within budget | s0 –, s1 – | +0.00 [+0.00, +0.00] "
        "at 10,000 | 0.00:0.00 | no |" in (text)
    )


# ------------------------------------------------------------------ stages' skip logic
def test_a_results_only_run_counts_as_trained_and_is_kept(tmp_path, monkeypatch):
    def no_training(*a, **k):
        raise AssertionError("a finished run must not be trained again")

    monkeypatch.setattr(ex.subprocess, "call", no_training)
    cfg = _cfg(tmp_path, seeds=(0,))
    d = _fake_run(cfg, "raw", 0, [1, -1], posthoc={1000: [0, 0]})
    assert ex.is_trained(d) and not (d / "final.zip").exists()
    assert ex._train_one(cfg, "1v1", "raw", 0).endswith("trained (results only)")
    assert ex._eval_one(cfg, "1v1", "raw", 0).endswith("done")
    assert (d / "final_eval.json").is_file() and (d / "eval.jsonl").is_file()
    unfinished = cfg.run_dir("1v1", "options", 0)
    unfinished.mkdir(parents=True)
    (unfinished / "config.json").write_text("{}")
    assert not ex.is_trained(unfinished)
    assert "not trained yet" in ex._posthoc_one(cfg, "1v1", "options", 0)
    assert "not trained yet" in ex._eval_one(cfg, "1v1", "options", 0)


def test_posthoc_plays_each_checkpoint_once_and_redoes_changed_settings(
    tmp_path, monkeypatch
):
    cfg = _cfg(tmp_path, seeds=(0,), posthoc_episodes=2)
    d = _fake_run(cfg, "raw", 0, [0, 0], zips=(1000, 2000))
    (d / "final.zip").write_bytes(b"")
    (d / "final.json").write_text(json.dumps({"timesteps": 2048, "algo": "PPO"}))
    played = []

    def fake_play(cfg_, a, scenario):
        played.append(a.name if hasattr(a, "name") else a)
        return _summary([1, 0])

    monkeypatch.setattr(ex, "_play", fake_play)
    assert [t for t, _ in ex.checkpoints(d)] == [1000, 2000, 2048]
    tie = _fake_run(cfg, "options", 0, [0], zips=(1000, 2000))
    (tie / "final.zip").write_bytes(b"")
    (tie / "final.json").write_text(json.dumps({"timesteps": 2000}))
    assert [p.name for _, p in ex.checkpoints(tie)] == ["step_1000.zip", "final.zip"]
    ex._posthoc_one(cfg, "1v1", "options", 0)
    (tie / "checkpoints" / "step_1000.zip").unlink()
    (tie / "checkpoints" / "step_2000.zip").unlink()
    row = json.loads(
        (cfg.posthoc_dir("1v1", "options", 0) / "step_2000.json").read_text()
    )
    row["checkpoint"] = "checkpoints/step_2000.zip"  # an older file of the other zip
    ex._write_json(cfg.posthoc_dir("1v1", "options", 0) / "step_2000.json", row)
    assert "0 checkpoints on disk, 1 played" in ex._posthoc_one(
        cfg, "1v1", "options", 0
    )
    played.clear()
    ex._posthoc_one(cfg, "1v1", "raw", 0)
    assert played == ["step_1000.zip", "step_2000.zip", "final.zip"]
    files = sorted(p.name for p in cfg.posthoc_dir("1v1", "raw", 0).iterdir())
    assert files == ["step_1000.json", "step_2000.json", "step_2048.json"]
    row = json.loads((cfg.posthoc_dir("1v1", "raw", 0) / "step_2048.json").read_text())
    assert row["timesteps"] == 2048 and row["checkpoint"] == "final.zip"
    played.clear()
    assert "3 checkpoints on disk, 0 played" in ex._posthoc_one(cfg, "1v1", "raw", 0)
    assert played == []
    cfg.posthoc_episodes = 4  # other settings: the files are stale, played again
    ex._posthoc_one(cfg, "1v1", "raw", 0)
    assert len(played) == 3
    # the zips removed (results only): the files stay and count
    for z in [d / "final.zip", *(d / "checkpoints").glob("*.zip")]:
        z.unlink()
    played.clear()
    msg = ex._posthoc_one(cfg, "1v1", "raw", 0)
    assert played == [] and "no checkpoints" in msg and "(3 files)" in msg
    assert len(ex.posthoc_curves(cfg, "1v1", "raw")["steps"]) == 3


def test_zip_timesteps_reads_the_sidecar_or_the_zip(tmp_path):
    import zipfile

    z = tmp_path / "m.zip"
    with zipfile.ZipFile(z, "w") as f:
        f.writestr("data", json.dumps({"num_timesteps": 4096}))
    assert ex.zip_timesteps(z) == 4096
    (tmp_path / "m.json").write_text(json.dumps({"timesteps": 8192}))
    assert ex.zip_timesteps(z) == 8192
    bad = tmp_path / "bad.zip"
    bad.write_bytes(b"nope")
    with pytest.raises(ValueError, match="bad.zip: no timesteps"):
        ex.zip_timesteps(bad)


# ---------------------------------------------------------------------------- config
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
    base = '[experiment]\nscenarios = ["1v1"]\npriors = ["raw"]\n'
    for line, match in [
        ('posthoc_opponent = "nobody"', "posthoc_opponent 'nobody'.*random"),
        ("posthoc_episodes = 0", "posthoc_episodes must be"),
        ("posthoc_levels = []", "posthoc_levels must be"),
        ("posthoc_max_cycles = -1", "posthoc_max_cycles must be"),
    ]:
        p.write_text(base + line + "\n[timesteps]\n1v1 = 10\n")
        with pytest.raises(ValueError, match=match):
            ExperimentConfig.from_toml(p)


def test_the_shipped_experiment_config_covers_the_grid():
    cfg = ExperimentConfig.from_toml("configs/experiments/priors.toml")
    assert len(cfg.seeds) >= 5 and cfg.scenarios == ["1v1"]
    assert set(cfg.priors) == {"raw", "options", "bc_options", "grid", "maps_obs"}
    assert cfg.timesteps["1v1"] >= 1_000_000 and cfg.eval_episodes["1v1"] >= 40
    assert cfg.posthoc_opponent == "random" and cfg.posthoc_episodes >= 2
    assert len(cfg.runs()) == len(cfg.seeds) * len(cfg.scenarios) * len(cfg.priors)
    assert ("bc_options", "options") in ex.comparisons(cfg.priors)


def test_train_set_overrides():
    cfg = apply_overrides(
        TrainConfig(), ["eval_every=20_000", "net_arch=[64, 64]", "name=abc"]
    )
    assert cfg.eval_every == 20_000 and cfg.net_arch == [64, 64] and cfg.name == "abc"
    with pytest.raises(ValueError, match="KEY=VALUE"):
        apply_overrides(TrainConfig(), ["eval_evry=3"])
    with pytest.raises(ValueError, match="prior"):
        apply_overrides(TrainConfig(), ["prior=fancy"])
