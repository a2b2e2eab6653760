"""``soccer experiment``: the priors experiment, from training to ``docs/results.md``.

::

    soccer experiment --config configs/experiments/priors.toml [--stage all|train|eval|report]
                      [--jobs N] [--out DIR] [--doc docs/results.md]

One TOML config (:class:`ExperimentConfig`) names a grid of runs: every scenario × prior ×
seed trains ``configs/train/{scenario}_{prior}.toml`` for the scenario's number of
timesteps (same budget for every prior), with the experiment's ``[train]`` overrides.
The stages, each skipping what is already on disk (so an interrupted experiment
continues where it stopped):

1. **train** — ``soccer train`` per run, ``--jobs`` at a time, each in its own process
   with its log in ``OUT/NAME__sSEED/train.log``. Learning curves come from the runs'
   ``eval.jsonl`` (periodic matches of the deterministic policy against the action-map
   team) and ``train.jsonl`` (the training episodes).
2. **eval** — ``soccer eval --json`` of every ``final.zip`` against the opponent, into
   ``final_eval.json`` next to it.
3. **report** — per scenario a figure of win rate and goal difference over env steps
   (mean over seeds, one line per prior, the seeds' range shaded), a table of the final
   scores, and the targets (a prior reaching the raw baseline's final win rate and goal
   difference in ≤ 1/5 of its steps; a 1v1 policy whose goal-difference CI is above 0),
   written between the ``priors`` markers of ``--doc``.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from agents.ablations import write_section
from soccer_env.config import load_toml
from soccer_env.scenarios import CONFIG_DIR
from training.evaluate import mean_ci95, progress_bar

REPO = CONFIG_DIR.parent
PRIOR_LABELS = {
    "raw": "raw commands",
    "options": "options",
    "grid": "masked grid",
    "maps_obs": "maps as obs.",
    "bc_options": "options, warm-started (cloning)",
}


@dataclass
class ExperimentConfig:
    """The grid of runs and how they are evaluated (``configs/experiments/*.toml``)."""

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
    """final ``soccer eval`` matches per run, per scenario"""
    eval_seed: int = 100_000
    fifth: float = 0.2
    """the target's fraction of the raw baseline's steps"""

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
        return cfg

    def runs(self) -> list[tuple[str, str, int]]:
        """(scenario, prior, seed), seeds outermost (an early stop leaves whole seeds)."""
        return [
            (s, p, k) for k in self.seeds for s in self.scenarios for p in self.priors
        ]

    def run_dir(self, scenario: str, prior: str, seed: int) -> Path:
        return Path(self.out) / f"{scenario}_{prior}__s{seed}"


# ------------------------------------------------------------------------------ stages
def _train_one(cfg: ExperimentConfig, scenario: str, prior: str, seed: int) -> str:
    run_dir = cfg.run_dir(scenario, prior, seed)
    if (run_dir / "final.zip").is_file():
        return f"{run_dir}: trained"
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


def _pool(fn: Any, cfg: ExperimentConfig, jobs: int, desc: str = "runs") -> None:
    """``fn`` over every run, ``jobs`` at a time, with a progress bar (ETA) on stderr."""
    runs = cfg.runs()
    bar = progress_bar(len(runs), True, f"soccer experiment: {desc}", "run")
    with ThreadPoolExecutor(max_workers=max(1, jobs)) as ex:  # each job is a subprocess
        for line in ex.map(lambda r: fn(cfg, *r), runs):
            if bar is not None:
                bar.write(line)
                bar.update(1)
            else:
                print(line, flush=True)
    if bar is not None:
        bar.close()


def _read_jsonl(path: Path) -> list[dict[str, Any]]:
    if not path.is_file():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def _curves(cfg: ExperimentConfig, scenario: str, prior: str) -> dict[str, np.ndarray]:
    """Periodic evaluations of every seed on common steps: ``steps`` (T,), ``win``
    and ``gd`` (seeds, T). Seeds with fewer points are cut to the shortest."""
    rows = [
        _read_jsonl(cfg.run_dir(scenario, prior, k) / "eval.jsonl") for k in cfg.seeds
    ]
    rows = [r for r in rows if r]
    if not rows:
        return {}
    n = min(len(r) for r in rows)
    steps = np.array([row["timesteps"] for row in rows[0][:n]], dtype=np.float64)
    return {
        "steps": steps,
        "win": np.array([[row["win_rate"] for row in r[:n]] for r in rows]),
        "gd": np.array([[row["goal_diff"] for row in r[:n]] for r in rows]),
    }


def _finals(cfg: ExperimentConfig, scenario: str, prior: str) -> list[dict[str, Any]]:
    out = []
    for k in cfg.seeds:
        p = cfg.run_dir(scenario, prior, k) / "final_eval.json"
        if p.is_file():
            out.append({"seed": k, **json.loads(p.read_text())})
    return out


def _first_reach(steps: np.ndarray, curve: np.ndarray, level: float) -> float | None:
    hit = np.nonzero(curve >= level - 1e-12)[0]
    return float(steps[hit[0]]) if hit.size else None


def _plot(cfg: ExperimentConfig, scenario: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    for prior in cfg.priors:
        c = _curves(cfg, scenario, prior)
        if not c:
            continue
        for ax, key in zip(axes, ("win", "gd")):
            y = c[key]
            line = ax.plot(
                c["steps"],
                y.mean(0),
                marker="o",
                ms=3,
                label=f"{PRIOR_LABELS.get(prior, prior)} ({len(y)} seeds)",
            )
            ax.fill_between(
                c["steps"], y.min(0), y.max(0), alpha=0.15, color=line[0].get_color()
            )
    axes[0].set_ylabel(f"win rate vs {cfg.eval_opponent}")
    axes[1].set_ylabel(f"goal difference per match vs {cfg.eval_opponent}")
    axes[1].axhline(0.0, color="grey", lw=0.8)
    for ax in axes:
        ax.xaxis.set_major_formatter(lambda x, _: f"{x / 1000:.0f}k")
        ax.set_xlabel("env steps (all learning players)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle(
        f"{scenario}: PPO against the action-map team, mean over seeds "
        "(shaded: the seeds' range)",
        fontsize=10,
    )
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _ov(cfg: ExperimentConfig, scenario: str, key: str) -> Any:
    """A train-config field as the experiment's runs of ``scenario`` use it."""
    if key in cfg.train.get(scenario, {}):
        return cfg.train[scenario][key]
    if key in cfg.train:
        return cfg.train[key]
    from training.train import TrainConfig

    path = CONFIG_DIR / "train" / f"{scenario}_{cfg.priors[0]}.toml"
    return getattr(TrainConfig.from_toml(path), key)


def report(cfg: ExperimentConfig, doc: Path) -> str:
    """The results section (markdown) and its figures next to ``doc``."""
    fig_dir = doc.parent / "results"
    lines = [
        f"Generated by `soccer experiment --config configs/experiments/{cfg.name}.toml` "
        f"(runs in `{cfg.out}`). Budgets: "
        + ", ".join(
            f"{s} {cfg.timesteps[s]:,} env steps per run" for s in cfg.scenarios
        )
        + f"; seeds {cfg.seeds}; final scores: `soccer eval` against `{cfg.eval_opponent}` "
        + ", ".join(
            f"{cfg.eval_episodes.get(s, 10)} matches ({s})" for s in cfg.scenarios
        )
        + ", sides swapping. Learning curves: the runs' periodic evaluations "
        "(`eval.jsonl`: "
        + "; ".join(
            f"{s} every {_ov(cfg, s, 'eval_every'):,} steps, "
            f"{_ov(cfg, s, 'eval_episodes')} matches"
            for s in cfg.scenarios
        )
        + ").",
        "",
    ]
    for scenario in cfg.scenarios:
        fig = fig_dir / f"{cfg.name}_{scenario}.png"
        _plot(cfg, scenario, fig)
        lines += [
            f"### {scenario}",
            "",
            f"![{scenario} learning curves](results/{fig.name})",
            "",
        ]
        lines += [
            (
                "| prior | seeds | final win rate | final GD per match [95% CI] "
                "| W/D/L (all seeds) | best seed GD [95% CI] |"
            ),
            "|---|---|---|---|---|---|",
        ]
        summary: dict[str, dict[str, float]] = {}
        for prior in cfg.priors:
            fin = _finals(cfg, scenario, prior)
            if not fin:
                lines.append(
                    f"| {PRIOR_LABELS.get(prior, prior)} | 0 | – | – | – | – |"
                )
                continue
            gd = np.concatenate(
                [
                    [m["goals_for"] - m["goals_against"] for m in f["matches"]]
                    for f in fin
                ]
            )
            m, (lo, hi) = mean_ci95(gd)
            w = sum(f["wins"] for f in fin)
            d = sum(f["draws"] for f in fin)
            lo_ = sum(f["losses"] for f in fin)
            best = max(fin, key=lambda f: f["goal_diff_ci95"][0])
            win = float(np.mean([f["win_rate"] for f in fin]))
            summary[prior] = {"win": win, "gd": m, "best_lo": best["goal_diff_ci95"][0]}
            b_lo, b_hi = best["goal_diff_ci95"]
            lines.append(
                f"| {PRIOR_LABELS.get(prior, prior)} | {len(fin)} | {win:.2f} | {m:+.2f} "
                f"[{lo:+.2f}, {hi:+.2f}] | {w}/{d}/{lo_} | seed {best['seed']}: "
                f"{best['goal_diff_mean']:+.2f} [{b_lo:+.2f}, {b_hi:+.2f}] |"
            )
        lines.append("")
        lines += _targets(cfg, scenario, summary)
        lines.append("")
    return "\n".join(lines)


def _reach(s: float | None, first: float, budget: int) -> str:
    """A first-reach step for the targets table ("≤": by the first evaluation)."""
    if s is None:
        return "not reached"
    at = "≤ " if s == first else ""
    return f"{at}{s:,.0f} ({s / budget:.2f})"


def _targets(
    cfg: ExperimentConfig, scenario: str, summary: dict[str, dict[str, float]]
) -> list[str]:
    """The ≤ 1/5-steps target per prior, on win rate and on goal difference."""
    if "raw" not in summary:
        return ["(no raw baseline yet)"]
    raw = summary["raw"]
    budget = cfg.timesteps[scenario]
    out = [
        (
            f"Raw baseline's final scores: win rate {raw['win']:.2f}, goal difference "
            f"{raw['gd']:+.2f}. Steps at which a prior's seed-mean evaluation curve first "
            f"reaches them (target: ≤ {cfg.fifth:g} × {budget:,} = {cfg.fifth * budget:,.0f}):"
        ),
        "",
        "| prior | reaches raw's win rate at | reaches raw's GD at | target met |",
        "|---|---|---|---|",
    ]
    for prior in cfg.priors:
        if prior == "raw" or prior not in summary:
            continue
        c = _curves(cfg, scenario, prior)
        if not c:
            continue
        sw = _first_reach(c["steps"], c["win"].mean(0), raw["win"])
        sg = _first_reach(c["steps"], c["gd"].mean(0), raw["gd"])

        first, limit = float(c["steps"][0]), cfg.fifth * budget

        needed = [sg] + ([sw] if raw["win"] > 0 else [])
        if any(x is None or x > limit and x > first for x in needed):
            met = "no"
        elif all(x is not None and x <= limit for x in needed):
            met = "yes"
        else:  # reached by the first evaluation, which comes after the limit
            met = f"undetermined (first evaluation at {first / budget:.2f})"
        out.append(
            f"| {PRIOR_LABELS.get(prior, prior)} | {_reach(sw, first, budget)} | "
            f"{_reach(sg, first, budget)} | {met} |"
        )
    if raw["win"] == 0:
        out += [
            "",
            (
                "The raw baseline won no final match, so reaching its win rate is "
                "trivial; the goal difference decides the target."
            ),
        ]
    if scenario == "1v1":
        beat = [p for p, s in summary.items() if s["best_lo"] > 0]
        out += [
            "",
            "A learned 1v1 policy with a goal-difference CI above 0 against "
            f"{cfg.eval_opponent}: " + (", ".join(beat) if beat else "none"),
        ]
    return out


# ---------------------------------------------------------------------------- the CLI
def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="soccer experiment", description=__doc__.split("\n\n")[0]
    )
    p.add_argument("--config", required=True, help="configs/experiments/NAME.toml")
    p.add_argument("--stage", default="all", choices=["all", "train", "eval", "report"])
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


__all__ = ["ExperimentConfig", "main", "report"]
