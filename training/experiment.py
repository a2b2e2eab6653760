"""``soccer experiment``: the priors experiment, from training to ``docs/results.md``.

::

    soccer experiment --config configs/experiments/priors.toml
                      [--stage all|train|eval|posthoc|report]
                      [--jobs N] [--out DIR] [--doc docs/results.md]

One TOML config (:class:`ExperimentConfig`) names a grid of runs: every scenario × prior ×
seed trains ``configs/train/{scenario}_{prior}.toml`` for the scenario's number of
timesteps (same budget for every prior), with the experiment's ``[train]`` overrides.
The stages, each skipping what is already on disk (so an interrupted experiment
continues where it stopped):

1. **train** — ``soccer train`` per run, ``--jobs`` at a time, each in its own process
   with its log in ``OUT/NAME__sSEED/train.log``. A run counts as trained when its
   folder holds ``final.zip`` *or* ``final_eval.json`` (a run kept as results only,
   without its zips, is never retrained); any other existing folder is an interrupted
   run and starts over. Learning curves come from the runs' ``eval.jsonl`` (periodic
   matches of the deterministic policy against ``eval_opponent``).
2. **eval** — ``soccer eval --json`` of every ``final.zip`` against ``eval_opponent``
   (``eval_episodes`` matches, sides swapping), into ``final_eval.json`` next to it;
   done when that file exists.
3. **posthoc** — sample efficiency against an opponent every arm can beat
   (``posthoc_opponent``, default ``random``): every saved checkpoint of a trained run
   (``checkpoints/step_N.zip`` and ``final.zip``) plays ``posthoc_episodes`` matches
   against it, one file per checkpoint, ``RUN/posthoc_OPPONENT/step_N.json`` (done when
   it exists with the same opponent, matches, seed and match length). Once per scenario
   ``eval_opponent`` plays it too (``OUT/reference_SCENARIO_A_vs_B.json``), to show that
   it can be beaten. The results-only files of a run are ``final_eval.json``,
   ``eval.jsonl`` and ``posthoc_OPPONENT/``.
4. **report** — per scenario (written between the ``NAME`` markers of ``--doc``):

   * final scores: one per seed (the run's final ``soccer eval`` goal difference per
     match), the arm's mean with a Student-t 95 % CI across seeds (n = seeds; ``n/a``
     for fewer than 2), the seeds and matches behind each figure;
   * Welch t tests on the per-seed scores between each arm and the raw baseline, and
     between a warm-started arm ``bc_X`` and ``X``, Holm-corrected over the tests made
     (an arm with < 2 seeds is not tested);
   * learning curves against ``eval_opponent`` (``eval.jsonl``): mean across seeds with
     its t-CI band, GD and win rate against env steps, one line per arm;
   * sample efficiency against ``posthoc_opponent``: per arm the first checkpoint at
     which the seed-mean GD reaches each of ``posthoc_levels`` ("not within budget"
     otherwise), and the target of reaching the raw baseline's step in ≤ ``fifth`` of
     it; a figure of those curves.

Only finished runs (with ``final_eval.json``) enter the report; each table says how many
seeds an arm has.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import shutil
import subprocess
import sys
import time
import zipfile
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from agents.ablations import write_section
from agents.stats import ci_text, holm, mean_ci_t, welch_t
from soccer_env.config import load_toml
from soccer_env.scenarios import CONFIG_DIR
from training.evaluate import progress_bar

REPO = CONFIG_DIR.parent
PRIOR_LABELS = {
    "raw": "raw commands",
    "options": "options",
    "grid": "masked grid",
    "maps_obs": "maps as obs.",
    "bc_options": "options, warm-started (cloning)",
}
ALPHA = 0.05
"""the significance level of the tests (after Holm's correction)"""


def _label(prior: str) -> str:
    return PRIOR_LABELS.get(prior, prior)


@dataclass
class ExperimentConfig:
    """The grid of runs and how they are evaluated (``configs/experiments/*.toml``:
    ``[experiment]`` holds the scalar keys and the lists, ``[timesteps]``, ``[train]``
    and ``[eval_episodes]`` the tables)."""

    name: str = "priors"
    out: str = "runs/experiments/priors"
    """where the run directories go"""
    scenarios: list[str] = field(default_factory=lambda: ["1v1", "3v3"])
    priors: list[str] = field(
        default_factory=lambda: ["raw", "options", "grid", "maps_obs"]
    )
    seeds: list[int] = field(default_factory=lambda: [0, 1, 2])
    timesteps: dict[str, int] = field(default_factory=dict)
    """env steps per run, per scenario (the same for every prior)"""
    train: dict[str, Any] = field(default_factory=dict)
    """overrides of every run's train config (``soccer train --set``); a sub-table named
    after a scenario (``[train.3v3]``) overrides for that scenario's runs"""
    jobs: int = 2
    """runs trained (and evaluated) side by side"""
    eval_opponent: str = "action_map"
    eval_episodes: dict[str, int] = field(default_factory=dict)
    """final ``soccer eval`` matches per run, per scenario (10 if missing)"""
    eval_seed: int = 100_000
    fifth: float = 0.2
    """the sample-efficiency target: an arm reaches the reference level (the last of
    ``posthoc_levels``) against ``posthoc_opponent`` in ≤ ``fifth`` × the raw
    baseline's steps to it"""
    posthoc_opponent: str = "random"
    """the opponent of the post-hoc stage (a registered policy every arm can beat; the
    stage also plays ``eval_opponent`` against it to show it can be beaten); ``""``
    switches the stage off"""
    posthoc_episodes: int = 4
    """matches per checkpoint in the post-hoc stage (sides swapping; the same match
    seeds for every checkpoint). Cost: about 2-7 s a 1v1 match on the 2-core machine,
    so 4 matches x 11 checkpoints x 25 runs is about an hour"""
    posthoc_seed: int = 200_000
    """the post-hoc matches' seed (match k: ``posthoc_seed + 2k``)"""
    posthoc_max_cycles: int = 0
    """truncate the post-hoc matches after this many cycles (0: the scenario's length)"""
    posthoc_levels: list[float] = field(default_factory=lambda: [0.0, 1.0])
    """seed-mean goal differences per match against ``posthoc_opponent`` whose first
    checkpoint is reported per arm (the last one is the ``fifth`` target's level)"""

    @classmethod
    def from_toml(cls, path: str | Path) -> ExperimentConfig:
        data = load_toml(path)
        flat = dict(data.get("experiment", {}))
        for key in ("timesteps", "train", "eval_episodes"):
            if key in data:
                flat[key] = data[key]
        known = set(cls.__dataclass_fields__)
        unknown = sorted(set(flat) - known)
        if unknown:
            raise ValueError(f"{path}: unknown keys {unknown}; known: {sorted(known)}")
        cfg = cls(**flat)
        for s in cfg.scenarios:
            if s not in cfg.timesteps:
                raise ValueError(f"{path}: [timesteps] has no entry for scenario {s!r}")
            for p in cfg.priors:
                if not (CONFIG_DIR / "train" / f"{s}_{p}.toml").is_file():
                    raise ValueError(f"no train config configs/train/{s}_{p}.toml")
        cfg.validate(str(path))
        return cfg

    def validate(self, where: str = "experiment config") -> None:
        """Check the post-hoc keys (errors name the key and the value)."""
        if self.posthoc_opponent:
            import agents

            known = agents.list_policies()
            if self.posthoc_opponent not in known:
                raise ValueError(
                    f"{where}: posthoc_opponent {self.posthoc_opponent!r} is not a "
                    f"registered policy; known: {known}"
                )
        if not isinstance(self.posthoc_episodes, int) or self.posthoc_episodes < 1:
            raise ValueError(
                f"{where}: posthoc_episodes must be an integer >= 1, "
                f"got {self.posthoc_episodes!r}"
            )
        if not isinstance(self.posthoc_max_cycles, int) or self.posthoc_max_cycles < 0:
            raise ValueError(
                f"{where}: posthoc_max_cycles must be an integer >= 0, "
                f"got {self.posthoc_max_cycles!r}"
            )
        levels = self.posthoc_levels
        if (
            not isinstance(levels, list)
            or not levels
            or not all(isinstance(x, int | float) for x in levels)
        ):
            raise ValueError(
                f"{where}: posthoc_levels must be a non-empty list of numbers, "
                f"got {levels!r}"
            )

    def runs(self) -> list[tuple[str, str, int]]:
        """(scenario, prior, seed), seeds outermost (an early stop leaves whole seeds)."""
        return [
            (s, p, k) for k in self.seeds for s in self.scenarios for p in self.priors
        ]

    def run_dir(self, scenario: str, prior: str, seed: int) -> Path:
        return Path(self.out) / f"{scenario}_{prior}__s{seed}"

    def posthoc_dir(self, scenario: str, prior: str, seed: int) -> Path:
        return self.run_dir(scenario, prior, seed) / f"posthoc_{self.posthoc_opponent}"


# ------------------------------------------------------------------------------ stages
def is_trained(run_dir: Path) -> bool:
    """A run counts as trained when it holds ``final.zip`` or, kept as results only,
    ``final_eval.json``."""
    return (run_dir / "final.zip").is_file() or (run_dir / "final_eval.json").is_file()


def _train_one(cfg: ExperimentConfig, scenario: str, prior: str, seed: int) -> str:
    run_dir = cfg.run_dir(scenario, prior, seed)
    if is_trained(run_dir):
        zips = "" if (run_dir / "final.zip").is_file() else " (results only)"
        return f"{run_dir}: trained{zips}"
    if run_dir.exists():  # an interrupted run starts over (soccer train keeps old runs)
        shutil.rmtree(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    cmd = [
        sys.executable,
        "-m",
        "training.train",
        "--config",
        str(CONFIG_DIR / "train" / f"{scenario}_{prior}.toml"),
        "--seed",
        str(seed),
        "--total-timesteps",
        str(cfg.timesteps[scenario]),
        "--out",
        cfg.out,
        "--no-progress",
    ]
    overrides = {k: v for k, v in cfg.train.items() if k not in cfg.scenarios}
    overrides.update(cfg.train.get(scenario, {}))  # [train.SCENARIO] wins
    for key, value in overrides.items():
        cmd += ["--set", f"{key}={json.dumps(value)}"]
    t0 = time.perf_counter()
    with (run_dir / "train.log").open("w") as log:
        rc = subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT, cwd=REPO)
    if rc != 0:
        raise RuntimeError(
            f"{' '.join(cmd)} failed ({rc}); see {run_dir / 'train.log'}"
        )
    return f"{run_dir}: trained in {time.perf_counter() - t0:.0f} s"


def _eval_one(cfg: ExperimentConfig, scenario: str, prior: str, seed: int) -> str:
    run_dir = cfg.run_dir(scenario, prior, seed)
    out = run_dir / "final_eval.json"
    if out.is_file():
        return f"{out}: done"
    if not (run_dir / "final.zip").is_file():
        return f"{run_dir}: not trained yet (run the train stage)"
    cmd = [
        sys.executable,
        "-m",
        "training.evaluate",
        "--left",
        f"sb3:{run_dir / 'final.zip'}",
        "--right",
        cfg.eval_opponent,
        "--scenario",
        scenario,
        "--episodes",
        str(cfg.eval_episodes.get(scenario, 10)),
        "--seed",
        str(cfg.eval_seed),
        "--json",
        "--no-progress",
    ]
    res = subprocess.run(cmd, check=False, capture_output=True, text=True, cwd=REPO)
    if res.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed: {res.stderr.strip()}")
    out.write_text(res.stdout)
    s = json.loads(res.stdout)
    return f"{out}: GD {s['goal_diff_mean']:+.2f} W/D/L {s['wins']}/{s['draws']}/{s['losses']}"


def zip_timesteps(path: Path) -> int:
    """The env steps a saved model was trained for: its sidecar's ``timesteps``, else
    the ``num_timesteps`` of the zip's SB3 ``data``.

    Raises:
        ValueError: neither names them.
    """
    meta = path.with_suffix(".json")
    if meta.is_file():
        t = json.loads(meta.read_text()).get("timesteps")
        if isinstance(t, int):
            return t
    try:
        with zipfile.ZipFile(path) as z:
            return int(json.loads(z.read("data"))["num_timesteps"])
    except (KeyError, ValueError, zipfile.BadZipFile) as exc:
        raise ValueError(
            f"{path}: no timesteps in its sidecar {meta.name} nor in the zip ({exc})"
        ) from exc


def checkpoints(run_dir: Path) -> list[tuple[int, Path]]:
    """The run's saved models by env steps: ``checkpoints/step_N.zip`` and
    ``final.zip``. A checkpoint with final.zip's step is dropped: it was saved while
    the last rollout was collected, before the last update, so final.zip (the model
    of ``final_eval.json``) stands for that step."""
    out: dict[int, Path] = {}
    for p in sorted((run_dir / "checkpoints").glob("step_*.zip")):
        m = re.fullmatch(r"step_(\d+)\.zip", p.name)
        if m:
            out[int(m.group(1))] = p
    final = run_dir / "final.zip"
    if final.is_file():
        out[zip_timesteps(final)] = final
    return sorted(out.items())


def _posthoc_key(cfg: ExperimentConfig) -> dict[str, Any]:
    return {
        "opponent": cfg.posthoc_opponent,
        "episodes": cfg.posthoc_episodes,
        "seed": cfg.posthoc_seed,
        "max_cycles": cfg.posthoc_max_cycles,
    }


def _posthoc_done(
    path: Path, key: dict[str, Any], checkpoint: str | None = None
) -> bool:
    """``path`` holds the matches of these settings (and of ``checkpoint``, if given)."""
    if not path.is_file():
        return False
    row = json.loads(path.read_text())
    if checkpoint is not None and row.get("checkpoint") != checkpoint:
        return False
    return all(row.get("posthoc", {}).get(k) == v for k, v in key.items())


def _play(cfg: ExperimentConfig, a: str | Path, scenario: str) -> dict[str, Any]:
    """``a`` (a registered policy, or the path of a saved model) against
    ``posthoc_opponent``: the ``soccer eval`` summary as a dict."""
    from training.evaluate import evaluate

    player: Any = a
    if isinstance(a, Path):  # loaded here, not in the sb3: cache (one model at a time)
        import torch
        from sb3_contrib import MaskablePPO
        from stable_baselines3 import PPO

        from training.opponents import SB3TeamPolicy, load_model_meta

        torch.set_num_threads(1)  # a small MLP: one thread is the fastest
        meta = load_model_meta(a)
        algo = meta.get("algo")
        if algo in ("PPO", "MaskablePPO"):
            model = (PPO if algo == "PPO" else MaskablePPO).load(a, device="cpu")
        else:  # no sidecar: as the sb3: prefix does, MaskablePPO first
            try:
                model = MaskablePPO.load(a, device="cpu")
            except Exception:  # noqa: BLE001 - not a MaskablePPO zip
                model = PPO.load(a, device="cpu")
        prior = meta.get("prior", "raw")

        def player(env: Any, side: str) -> SB3TeamPolicy:
            return SB3TeamPolicy(env, side, str(a), model=model, prior=prior)

    s = evaluate(
        player,
        cfg.posthoc_opponent,
        scenario,
        cfg.posthoc_episodes,
        cfg.posthoc_seed,
        cfg.posthoc_max_cycles or None,
        a_name=f"sb3:{a}" if isinstance(a, Path) else a,
        b_name=cfg.posthoc_opponent,
    )
    return asdict(s)


def _write_json(path: Path, obj: Any) -> None:
    """Write ``obj`` whole or not at all (a stop mid-write leaves no half file)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(obj))
    tmp.replace(path)


def _posthoc_one(cfg: ExperimentConfig, scenario: str, prior: str, seed: int) -> str:
    """Every checkpoint of one trained run against ``posthoc_opponent`` (module docs)."""
    run_dir = cfg.run_dir(scenario, prior, seed)
    if not is_trained(run_dir):
        return f"{run_dir}: not trained yet (run the train stage)"
    key, out_dir = _posthoc_key(cfg), cfg.posthoc_dir(scenario, prior, seed)
    new, kept, t0 = [], 0, time.perf_counter()
    for steps, path in checkpoints(run_dir):
        out, name = out_dir / f"step_{steps}.json", str(path.relative_to(run_dir))
        if _posthoc_done(out, key, name):
            kept += 1
            continue
        s = _play(cfg, path, scenario)
        row = {
            "timesteps": steps,
            "checkpoint": name,
            "posthoc": key,
            **s,
        }
        _write_json(out, row)
        new.append(f"{steps:,}: {s['goal_diff_mean']:+.2f}")
    if not new and not kept:
        n = len(list(out_dir.glob("step_*.json"))) if out_dir.is_dir() else 0
        return f"{run_dir}: no checkpoints to play {cfg.posthoc_opponent} ({n} files)"
    return (
        f"{run_dir}: vs {cfg.posthoc_opponent}, {kept} checkpoints on disk, "
        f"{len(new)} played in {time.perf_counter() - t0:.0f} s"
        + (f" (GD {', '.join(new)})" if new else "")
    )


def reference_path(cfg: ExperimentConfig, scenario: str) -> Path:
    return (
        Path(cfg.out)
        / f"reference_{scenario}_{cfg.eval_opponent}_vs_{cfg.posthoc_opponent}.json"
    )


def _reference(cfg: ExperimentConfig, scenario: str) -> str:
    """``eval_opponent`` against ``posthoc_opponent`` (is the latter beatable?)."""
    out, key = reference_path(cfg, scenario), _posthoc_key(cfg)
    if _posthoc_done(out, key):
        return f"{out}: done"
    s = _play(cfg, cfg.eval_opponent, scenario)
    _write_json(out, {"posthoc": key, **s})
    return f"{out}: GD {s['goal_diff_mean']:+.2f} W/D/L {s['wins']}/{s['draws']}/{s['losses']}"


def _call(job: tuple[Any, ExperimentConfig, tuple[str, str, int]]) -> str:
    fn, cfg, run = job
    return str(fn(cfg, *run))


def _pool(
    fn: Any,
    cfg: ExperimentConfig,
    jobs: int,
    desc: str = "runs",
    processes: bool = False,
) -> None:
    """``fn`` over every run, ``jobs`` at a time, with a progress bar (ETA) on stderr
    (``processes``: ``fn`` works in-process, so the jobs are worker processes)."""
    runs = cfg.runs()
    bar = progress_bar(len(runs), True, f"soccer experiment: {desc}", "run")
    work = [(fn, cfg, r) for r in runs]
    if processes and jobs > 1:
        ex: Any = ProcessPoolExecutor(max_workers=jobs)
    else:  # each job is a subprocess, or one job works here
        ex = ThreadPoolExecutor(max_workers=max(1, jobs))
    with ex:
        for line in ex.map(_call, work):
            if bar is not None:
                bar.write(line)
                bar.update(1)
            else:
                print(line, flush=True)
    if bar is not None:
        bar.close()


def _posthoc_stage(cfg: ExperimentConfig, jobs: int) -> None:
    if not cfg.posthoc_opponent:
        print("soccer experiment: posthoc_opponent is empty; no post-hoc stage")
        return
    for scenario in cfg.scenarios:
        print(_reference(cfg, scenario), flush=True)
    _pool(_posthoc_one, cfg, jobs, f"posthoc vs {cfg.posthoc_opponent}", True)


# ------------------------------------------------------------------- reading the runs
def _read_jsonl(path: Path) -> list[dict[str, Any]]:
    if not path.is_file():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def finals(cfg: ExperimentConfig, scenario: str, prior: str) -> list[dict[str, Any]]:
    """The final evaluations of an arm's finished runs, one per seed: ``seed``, ``gd``
    (the run's goal difference per match), ``win`` (its win rate), ``episodes`` and the
    ``final_eval.json`` fields."""
    out = []
    for k in cfg.seeds:
        p = cfg.run_dir(scenario, prior, k) / "final_eval.json"
        if p.is_file():
            s = json.loads(p.read_text())
            n = int(s.get("episodes", len(s.get("matches", []))))
            out.append(
                {
                    **s,
                    "seed": k,
                    "gd": float(s["goal_diff_mean"]),
                    "win": float(s["win_rate"]),
                    "episodes": n,
                }
            )
    return out


def _align(
    per_seed: dict[int, dict[int, dict[str, Any]]], keys: tuple[str, ...]
) -> dict[str, Any]:
    """Curves of several seeds (seed -> steps -> row) on the steps all of them have:
    ``steps`` (T,), ``seeds``, ``episodes`` (matches per point and seed, min/max) and
    per key a (seeds, T) array."""
    per_seed = {k: v for k, v in per_seed.items() if v}
    if not per_seed:
        return {}
    common = sorted(set.intersection(*(set(v) for v in per_seed.values())))
    if not common:
        return {}
    seeds = sorted(per_seed)
    eps = [int(per_seed[k][t].get("episodes", 0)) for k in seeds for t in common]
    out: dict[str, Any] = {
        "steps": np.array(common, dtype=np.float64),
        "seeds": seeds,
        "episodes": (min(eps), max(eps)),
    }
    for key in keys:
        out[key] = np.array(
            [[float(per_seed[k][t][key]) for t in common] for k in seeds]
        )
    return out


def curves(cfg: ExperimentConfig, scenario: str, prior: str) -> dict[str, Any]:
    """The periodic evaluations (``eval.jsonl``) of an arm's finished runs on the steps
    all of them have: ``steps``, ``seeds``, ``win`` and ``gd`` (seeds, T)."""
    per_seed: dict[int, dict[int, dict[str, Any]]] = {}
    for k in cfg.seeds:
        d = cfg.run_dir(scenario, prior, k)
        if (d / "final_eval.json").is_file():
            # a resumed run may repeat a step: the last row wins
            per_seed[k] = {
                int(r["timesteps"]): {**r, "gd": r["goal_diff"], "win": r["win_rate"]}
                for r in _read_jsonl(d / "eval.jsonl")
            }
    return _align(per_seed, ("win", "gd"))


def posthoc_curves(cfg: ExperimentConfig, scenario: str, prior: str) -> dict[str, Any]:
    """The post-hoc evaluations of an arm's finished runs on the checkpoint steps all of
    them have: ``steps``, ``seeds``, ``episodes``, ``win``, ``gd`` and the goals for
    and against, ``gf`` and ``ga`` (totals of the ``n`` matches of a point), each
    (seeds, T)."""
    per_seed: dict[int, dict[int, dict[str, Any]]] = {}
    for k in cfg.seeds:
        d = cfg.posthoc_dir(scenario, prior, k)
        if not (cfg.run_dir(scenario, prior, k) / "final_eval.json").is_file():
            continue
        rows = {}
        for p in d.glob("step_*.json") if d.is_dir() else []:
            r = json.loads(p.read_text())
            rows[int(r["timesteps"])] = {
                **r,
                "gd": r["goal_diff_mean"],
                "win": r["win_rate"],
                "gf": r["goals_for"],
                "ga": r["goals_against"],
                "n": r["episodes"],
            }
        per_seed[k] = rows
    return _align(per_seed, ("win", "gd", "gf", "ga", "n"))


# -------------------------------------------------------------------------- statistics
def seed_stats(x: Any) -> dict[str, Any]:
    """``n``, ``mean`` and the t-based 95 % ``ci`` across seeds (NaN bounds for n < 2)."""
    x = np.asarray(x, dtype=np.float64).ravel()
    m, ci = mean_ci_t(x, alpha=ALPHA)
    return {"n": int(x.size), "mean": m, "ci": ci}


def band(y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per column of ``y`` (seeds, T): the mean and its t-based 95 % CI across seeds
    (NaN bounds when there are fewer than 2 seeds)."""
    cols = [mean_ci_t(y[:, j], alpha=ALPHA) for j in range(y.shape[1])]
    m = np.array([c[0] for c in cols])
    lo = np.array([c[1][0] for c in cols])
    hi = np.array([c[1][1] for c in cols])
    return m, lo, hi


def comparisons(priors: list[str]) -> list[tuple[str, str]]:
    """The tests of the report: each arm against ``raw``, and a warm-started arm
    ``bc_X`` against ``X``."""
    out = [(p, "raw") for p in priors if p != "raw" and "raw" in priors]
    out += [
        (p, p[3:])
        for p in priors
        if p.startswith("bc_") and p[3:] in priors and p[3:] != "raw"
    ]
    return out


def welch_table(
    scores: dict[str, list[float]], pairs: list[tuple[str, str]]
) -> list[dict[str, Any]]:
    """Welch's t test of mean(a) = mean(b) per pair on the per-seed scores, with Holm's
    correction over the pairs tested (a pair with a side of < 2 seeds is not tested:
    ``p`` None). Each row: ``a``, ``b``, ``n_a``, ``n_b``, ``diff``, ``t``, ``df``,
    ``p``, ``p_holm``, ``verdict``."""
    rows: list[dict[str, Any]] = []
    for a, b in pairs:
        xa, xb = scores.get(a, []), scores.get(b, [])
        row: dict[str, Any] = {"a": a, "b": b, "n_a": len(xa), "n_b": len(xb)}
        row["diff"] = float(np.mean(xa) - np.mean(xb)) if xa and xb else math.nan
        if len(xa) >= 2 and len(xb) >= 2:
            row["t"], row["df"], row["p"] = welch_t(xa, xb)
        else:
            row["t"] = row["df"] = row["p"] = None
        rows.append(row)
    tested = [r for r in rows if r["p"] is not None]
    for r, ph in zip(tested, holm([r["p"] for r in tested])):
        r["p_holm"] = ph
    for r in rows:
        if r["p"] is None:
            r["p_holm"] = None
            r["verdict"] = "not tested (needs >= 2 seeds a side)"
        elif r["p_holm"] < ALPHA:
            r["verdict"] = "**higher**" if r["diff"] > 0 else "**lower**"
        else:
            r["verdict"] = "no evidence of an effect"
    return rows


def first_reach(steps: np.ndarray, curve: np.ndarray, level: float) -> float | None:
    """The first step at which ``curve`` is ≥ ``level`` (None: never)."""
    hit = np.nonzero(curve >= level - 1e-12)[0]
    return float(steps[hit[0]]) if hit.size else None


def fifth_target(
    s_arm: float | None, s_raw: float | None, first: float, budget: int, fifth: float
) -> str:
    """Does the arm reach the level in ≤ ``fifth`` × the raw baseline's steps? When raw
    never reaches it, its steps are taken as > ``budget``; an arm that reaches it at its
    first checkpoint (``first``), above the limit, is undetermined."""
    if s_arm is None:
        return "no"
    ref, above = (budget, " (raw: not within budget)") if s_raw is None else (s_raw, "")
    limit = fifth * ref
    if s_arm <= limit:
        return "yes" + above
    if s_arm == first:
        return f"undetermined (first checkpoint at {first:,.0f} > {limit:,.0f})"
    return "no"


def _p(x: float | None) -> str:
    if x is None:
        return "–"
    return "< 0.001" if x < 0.001 else f"{x:.3f}"


def _num(x: float, spec: str = "+.2f") -> str:
    return f"{x:{spec}}" if math.isfinite(x) else "n/a"


def _reach(s: float | None, first: float, never: str = "not within budget") -> str:
    """A first-reach step ("≤": by the first checkpoint, so maybe earlier)."""
    if s is None:
        return never
    return f"{'≤ ' if s == first else ''}{s:,.0f}"


# -------------------------------------------------------------------------- the report
def _plot_bands(
    cfg: ExperimentConfig,
    scenario: str,
    path: Path,
    get: Any,
    opponent: str,
    title: str,
    levels: list[float] | None = None,
) -> bool:
    """One figure: win rate and GD per match against env steps, one line per arm (the
    mean across seeds) with its t-based 95 % CI band. False: no curves to draw."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    drawn = False
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    for prior in cfg.priors:
        c = get(cfg, scenario, prior)
        if not c:
            continue
        drawn = True
        for ax, key in zip(axes, ("win", "gd")):
            m, lo, hi = band(c[key])
            if key == "win":  # a rate: its band clipped to [0, 1]
                lo, hi = np.clip(lo, 0.0, 1.0), np.clip(hi, 0.0, 1.0)
            n = len(c["seeds"])
            line = ax.plot(
                c["steps"],
                m,
                marker="o",
                ms=3,
                label=f"{_label(prior)} ({n} seed{'s' if n != 1 else ''})",
            )
            if n >= 2:
                ax.fill_between(
                    c["steps"], lo, hi, alpha=0.15, color=line[0].get_color()
                )
    if not drawn:
        plt.close(fig)
        return False
    axes[0].set_ylabel(f"win rate vs {opponent}")
    axes[0].set_ylim(-0.03, 1.03)
    axes[1].set_ylabel(f"goal difference per match vs {opponent}")
    axes[1].axhline(0.0, color="grey", lw=0.8)
    for lv in levels or []:
        if lv != 0.0:
            axes[1].axhline(lv, color="grey", lw=0.8, ls="--")
    for ax in axes:
        ax.xaxis.set_major_formatter(lambda x, _: f"{x / 1000:.0f}k")
        ax.set_xlabel("env steps (all learning players)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def _ov(cfg: ExperimentConfig, scenario: str, key: str) -> Any:
    """A train-config field as the experiment's runs of ``scenario`` use it."""
    if key in cfg.train.get(scenario, {}):
        return cfg.train[scenario][key]
    if key in cfg.train:
        return cfg.train[key]
    from training.train import TrainConfig

    path = CONFIG_DIR / "train" / f"{scenario}_{cfg.priors[0]}.toml"
    return getattr(TrainConfig.from_toml(path), key)


def _span(lo_hi: tuple[int, int]) -> str:
    lo, hi = lo_hi
    return f"{lo}" if lo == hi else f"{lo}–{hi}"


def _finals_section(
    cfg: ExperimentConfig, scenario: str
) -> tuple[list[str], dict[str, list[float]]]:
    lines = [
        (
            "| arm | seeds | matches per seed | per-seed GD per match | mean GD "
            "[95% CI across seeds] | mean win rate [95% CI, clipped to 0–1] "
            "| W/D/L (all seeds) |"
        ),
        "|---|---|---|---|---|---|---|",
    ]
    scores: dict[str, list[float]] = {}
    beat = []
    for prior in cfg.priors:
        fin = finals(cfg, scenario, prior)
        if not fin:
            lines.append(f"| {_label(prior)} | 0 | – | – | – | – | – |")
            continue
        scores[prior] = [f["gd"] for f in fin]
        g, w = seed_stats(scores[prior]), seed_stats([f["win"] for f in fin])
        w["ci"] = tuple(float(np.clip(x, 0.0, 1.0)) for x in w["ci"])  # NaN stays
        eps = sorted({f["episodes"] for f in fin})
        per_seed = ", ".join(f"s{f['seed']} {f['gd']:+.2f}" for f in fin)
        lines.append(
            f"| {_label(prior)} | {g['n']} | {_span((eps[0], eps[-1]))} | {per_seed} | "
            f"{g['mean']:+.2f} {ci_text(g['ci'])} | {w['mean']:.2f} "
            f"{ci_text(w['ci'], '.2f')} | {sum(f['wins'] for f in fin)}/"
            f"{sum(f['draws'] for f in fin)}/{sum(f['losses'] for f in fin)} |"
        )
        for f in fin:
            lo = f.get("goal_diff_ci95", [math.nan])[0]
            if lo is not None and math.isfinite(lo) and lo > 0:
                beat.append(
                    f"{_label(prior)} seed {f['seed']} ({f['gd']:+.2f} "
                    f"{ci_text(f['goal_diff_ci95'])}, {f['episodes']} matches)"
                )
    short = [p for p in cfg.priors if len(scores.get(p, [])) < len(cfg.seeds)]
    lines.append("")
    if short:
        unfinished = [
            cfg.run_dir(scenario, p, k).name
            for p in cfg.priors
            for k in cfg.seeds
            if cfg.run_dir(scenario, p, k).is_dir()
            and not (cfg.run_dir(scenario, p, k) / "final_eval.json").is_file()
        ]
        lines.append(
            f"Partial results: {len(cfg.seeds)} seeds planned; "
            + ", ".join(f"{_label(p)} has {len(scores.get(p, []))}" for p in short)
            + ". A CI needs at least 2 seeds (n/a otherwise)."
            + (
                f" Started but not finished (not counted): {', '.join(unfinished)}."
                if unfinished
                else ""
            )
        )
        lines.append("")
    if scenario == "1v1":
        lines += [
            "A learned 1v1 policy whose own goal-difference CI (over its final matches) "
            f"is above 0 against {cfg.eval_opponent}: "
            + ("; ".join(beat) if beat else "none"),
            "",
        ]
    return lines, scores


def _tests_section(scores: dict[str, list[float]], priors: list[str]) -> list[str]:
    pairs = comparisons(priors)
    if not pairs:
        return []
    rows = welch_table(scores, pairs)
    n_tested = sum(r["p"] is not None for r in rows)
    lines = [
        (
            "Welch's t test on the per-seed final scores (two-sided), Holm-corrected "
            f"over the {n_tested} test{'s' if n_tested != 1 else ''} made; an effect "
            f"needs p (Holm) < {ALPHA}."
        ),
        "",
        "| comparison | seeds | Δ mean GD | t | df | p | p (Holm) | verdict |",
        "|---|---|---|---|---|---|---|---|",
    ]
    prose = []
    for r in rows:
        t = "–" if r["t"] is None else f"{r['t']:+.2f}"
        df = "–" if r["df"] is None else f"{r['df']:.1f}"
        name = f"{_label(r['a'])} vs {_label(r['b'])}"
        lines.append(
            f"| {name} | {r['n_a']} vs {r['n_b']} | {_num(r['diff'])} | {t} | {df} | "
            f"{_p(r['p'])} | {_p(r['p_holm'])} | {r['verdict']} |"
        )
        if r["p"] is None:
            prose.append(
                f"- {name}: not tested ({r['n_a']} and {r['n_b']} seeds; "
                "a test needs at least 2 a side)."
            )
        elif r["p_holm"] < ALPHA:
            word = "higher" if r["diff"] > 0 else "lower"
            prose.append(
                f"- {_label(r['a'])} scores {word} than {_label(r['b'])}: "
                f"{r['diff']:+.2f} goals per match (p = {_p(r['p'])}, Holm "
                f"{_p(r['p_holm'])})."
            )
        else:
            prose.append(
                f"- {name}: no evidence of an effect ({_num(r['diff'])} goals per "
                f"match, p = {_p(r['p'])}, Holm {_p(r['p_holm'])})."
            )
    return lines + [""] + prose + [""]


def _posthoc_section(cfg: ExperimentConfig, scenario: str, fig: Path) -> list[str]:
    opp = cfg.posthoc_opponent
    if not opp:
        return []
    budget = cfg.timesteps[scenario]
    lines = [f"#### Sample efficiency against `{opp}`", ""]
    ref = reference_path(cfg, scenario)
    if ref.is_file():
        r = json.loads(ref.read_text())
        lines += [
            f"`{opp}` can be beaten: `{cfg.eval_opponent}` against it scores "
            f"{r['goal_diff_mean']:+.2f} goals per match {ci_text(r['goal_diff_ci95'])} "
            f"(W/D/L {r['wins']}/{r['draws']}/{r['losses']}, {r['episodes']} matches, "
            f"goals {r['goals_for']}:{r['goals_against']}).",
            "",
        ]
    cs = {p: posthoc_curves(cfg, scenario, p) for p in cfg.priors}
    if not any(cs.values()):
        return lines + [
            "(no post-hoc evaluations yet: run `--stage posthoc`)",
            "",
        ]
    drawn = _plot_bands(
        cfg,
        scenario,
        fig,
        posthoc_curves,
        opp,
        f"{scenario}: the saved checkpoints against {opp}, mean across seeds "
        "(band: 95% t-CI across seeds)",
        cfg.posthoc_levels,
    )
    if drawn:
        lines += [f"![{scenario} against {opp}](results/{fig.name})", ""]
    levels = cfg.posthoc_levels
    eps = [c["episodes"] for c in cs.values() if c]
    conceded = int(sum(c["ga"].sum() for c in cs.values() if c))
    played = int(sum(c["n"].sum() for c in cs.values() if c))
    lines += [
        (
            f"Every saved checkpoint (every {_ov(cfg, scenario, 'checkpoint_every'):,} "
            f"steps and the final model) played {_span((min(e[0] for e in eps), max(e[1] for e in eps)))} "
            f"matches against `{opp}` (sides swapping, the same match seeds for every "
            "checkpoint). Per arm the first checkpoint at which the seed-mean goal "
            "difference per match reaches each level (≤: already at the first "
            f"checkpoint); the target: the last level in ≤ {cfg.fifth:g} × the raw "
            f"baseline's steps to it. `{opp}` scored {conceded} goal"
            f"{'s' if conceded != 1 else ''} in these {played} matches."
        ),
        "",
        "| arm | seeds | "
        + " | ".join(f"GD ≥ {lv:+g} first at" for lv in levels)
        + f" | per seed, GD ≥ {levels[-1]:+g} first at | final seed-mean GD [95% CI] "
        "| final goals per match (for:against) | target met |",
        "|---|---|" + "---|" * len(levels) + "---|---|---|---|",
    ]
    raw = cs.get("raw") or {}
    s_raw = first_reach(raw["steps"], raw["gd"].mean(0), levels[-1]) if raw else None
    for prior in cfg.priors:
        c = cs[prior]
        if not c:
            lines.append(
                f"| {_label(prior)} | 0 | " + "– | " * len(levels) + "– | – | – | – |"
            )
            continue
        m = c["gd"].mean(0)
        first = float(c["steps"][0])
        reach = [first_reach(c["steps"], m, lv) for lv in levels]
        last = seed_stats(c["gd"][:, -1])
        each = ", ".join(
            f"s{k} {_reach(first_reach(c['steps'], y, levels[-1]), first, '–')}"
            for k, y in zip(c["seeds"], c["gd"])
        )
        if prior == "raw":
            met = "(baseline)"
        elif not raw:
            met = "– (no raw baseline yet)"
        else:
            met = fifth_target(reach[-1], s_raw, first, budget, cfg.fifth)
        lines.append(
            f"| {_label(prior)} | {len(c['seeds'])} | "
            + " | ".join(_reach(s, first) for s in reach)
            + f" | {each} | {last['mean']:+.2f} {ci_text(last['ci'])} at "
            f"{c['steps'][-1]:,.0f} | {c['gf'][:, -1].sum() / c['n'][:, -1].sum():.2f}:"
            f"{c['ga'][:, -1].sum() / c['n'][:, -1].sum():.2f} | {met} |"
        )
    return lines + [""]


def report(cfg: ExperimentConfig, doc: Path) -> str:
    """The results section (markdown) and its figures next to ``doc``."""
    fig_dir = doc.parent / "results"
    lines = [
        f"Generated by `soccer experiment --config configs/experiments/{cfg.name}.toml` "
        f"(runs in `{cfg.out}`). Budgets: "
        + ", ".join(
            f"{s} {cfg.timesteps[s]:,} env steps per run" for s in cfg.scenarios
        )
        + f"; seeds {cfg.seeds}. Final score of a run: its goal difference (GD) per "
        f"match in `soccer eval` against `{cfg.eval_opponent}` ("
        + ", ".join(
            f"{cfg.eval_episodes.get(s, 10)} matches ({s})" for s in cfg.scenarios
        )
        + ", sides swapping); an arm's figure is the mean of its seeds' scores with a "
        "Student-t 95% CI across seeds (n = seeds). Learning curves: the runs' "
        "periodic evaluations (`eval.jsonl`: "
        + "; ".join(
            f"{s} every {_ov(cfg, s, 'eval_every'):,} steps, "
            f"{_ov(cfg, s, 'eval_episodes')} matches"
            for s in cfg.scenarios
        )
        + "), mean across seeds, band: its 95% t-CI. Only finished runs (with "
        "`final_eval.json`) are counted.",
        "",
    ]
    for scenario in cfg.scenarios:
        fig = fig_dir / f"{cfg.name}_{scenario}.png"
        lines += [f"### {scenario}", ""]
        drawn = _plot_bands(
            cfg,
            scenario,
            fig,
            curves,
            cfg.eval_opponent,
            f"{scenario}: PPO against {cfg.eval_opponent}, mean across seeds "
            "(band: 95% t-CI across seeds)",
        )
        if drawn:
            lines += [f"![{scenario} learning curves](results/{fig.name})", ""]
        fin_lines, scores = _finals_section(cfg, scenario)
        lines += fin_lines
        lines += _tests_section(scores, cfg.priors)
        lines += _posthoc_section(
            cfg,
            scenario,
            fig_dir / f"{cfg.name}_{scenario}_{cfg.posthoc_opponent}.png",
        )
    return "\n".join(lines)


# ---------------------------------------------------------------------------- the CLI
def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="soccer experiment", description=__doc__.split("\n\n")[0]
    )
    p.add_argument("--config", required=True, help="configs/experiments/NAME.toml")
    p.add_argument(
        "--stage",
        default="all",
        choices=["all", "train", "eval", "posthoc", "report"],
        help="all: train, eval, posthoc, report in turn",
    )
    p.add_argument("--jobs", type=int, help="override jobs")
    p.add_argument("--out", help="override out")
    p.add_argument(
        "--doc",
        default=str(REPO / "docs" / "results.md"),
        help="the markdown file whose 'priors' section is (re)written",
    )
    return p


def main(argv: list[str] | None = None) -> int:
    """``soccer experiment`` (module docs). Returns the exit status."""
    args = build_parser().parse_args(argv)
    try:
        cfg = ExperimentConfig.from_toml(args.config)
        if args.out:
            cfg.out = args.out
        jobs = args.jobs or cfg.jobs
        if args.stage in ("all", "train"):
            _pool(_train_one, cfg, jobs, "train")
        if args.stage in ("all", "eval"):
            _pool(_eval_one, cfg, jobs, "eval")
        if args.stage in ("all", "posthoc"):
            _posthoc_stage(cfg, jobs)
        if args.stage in ("all", "report"):
            doc = Path(args.doc)
            write_section(doc, cfg.name, report(cfg, doc))
            print(f"wrote the {cfg.name!r} section of {doc}")
    except (ValueError, FileNotFoundError, RuntimeError) as exc:
        print(f"soccer experiment: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())


__all__ = [
    "ExperimentConfig",
    "band",
    "checkpoints",
    "comparisons",
    "curves",
    "fifth_target",
    "finals",
    "first_reach",
    "is_trained",
    "main",
    "posthoc_curves",
    "report",
    "seed_stats",
    "welch_table",
    "zip_timesteps",
]
