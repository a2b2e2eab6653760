"""``soccer plot``: learning curves of training runs from their ``eval.jsonl``.

::

    soccer plot runs/1v1_options__s0 runs/1v1_raw__s0 --out curves.png
    soccer plot runs/exp/1v1_options__s* runs/exp/1v1_raw__s* --out arms.png [--by arm]

Two panels against env steps: the goal difference per match and the win rate of the
periodic evaluations (``soccer train``'s ``eval.jsonl``: the deterministic policy
against ``eval_opponent``). ``--by run`` draws one line per run; ``--by arm`` groups
runs whose folder names differ only in the seed suffix (``NAME__sSEED``) and draws the
mean over seeds with a band: the 95% CI across seeds (Student t) on the steps that
every seed of the arm reached. The default is ``arm`` when some arm has several seeds,
else ``run``. A folder without an ``eval.jsonl`` is a one-line error (exit status 2).
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path
from typing import Any

import numpy as np

from agents.stats import mean_ci_t

SEED_SUFFIX = re.compile(r"__s\d+$")


def read_evals(run_dir: str | Path) -> list[dict[str, Any]]:
    """The rows of ``RUN_DIR/eval.jsonl`` (``ValueError`` if there are none)."""
    path = Path(run_dir) / "eval.jsonl"
    if not path.is_file():
        raise ValueError(
            f"{run_dir}: no eval.jsonl (is it a 'soccer train' run folder with eval_every > 0?)"
        )
    rows = [json.loads(x) for x in path.read_text().splitlines() if x.strip()]
    if not rows:
        raise ValueError(f"{path} is empty: the run has not evaluated yet")
    return rows


def arm_name(run_dir: str | Path) -> str:
    """The run's folder name without its ``__sSEED`` suffix."""
    return SEED_SUFFIX.sub("", Path(run_dir).resolve().name)


def arm_curves(
    rows_per_seed: list[list[dict[str, Any]]], key: str
) -> dict[str, np.ndarray]:
    """Mean and t-CI band across seeds on the steps that every seed reached."""
    common = sorted(
        set.intersection(*[{r["timesteps"] for r in rows} for rows in rows_per_seed])
    )
    if not common:
        return {}
    y = np.array(
        [
            [next(r[key] for r in rows if r["timesteps"] == t) for t in common]
            for rows in rows_per_seed
        ],
        dtype=np.float64,
    )
    stats = [mean_ci_t(y[:, j]) for j in range(y.shape[1])]
    return {
        "steps": np.asarray(common, dtype=np.float64),
        "mean": np.array([m for m, _ in stats]),
        "lo": np.array([ci[0] for _, ci in stats]),
        "hi": np.array([ci[1] for _, ci in stats]),
    }


def plot(
    run_dirs: list[str],
    out: str | Path,
    by: str | None = None,
    title: str | None = None,
) -> Path:
    """Draw the learning curves of ``run_dirs`` into the PNG ``out`` (module docs)."""
    if not run_dirs:
        raise ValueError("give at least one run folder")
    data = {str(d): read_evals(d) for d in run_dirs}
    arms: dict[str, list[str]] = {}
    for d in run_dirs:
        arms.setdefault(arm_name(d), []).append(str(d))
    if by is None:
        by = "arm" if any(len(v) > 1 for v in arms.values()) else "run"
    if by not in ("run", "arm"):
        raise ValueError(f"--by {by!r}: use run or arm")
    out = Path(out)
    if out.suffix.lower() != ".png":
        raise ValueError(f"--out {out}: give a .png file name")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    opponents = sorted({r.get("opponent", "?") for rows in data.values() for r in rows})
    for ax, key in zip(axes, ("goal_diff", "win_rate")):
        if by == "run":
            for d, rows in data.items():
                ax.plot(
                    [r["timesteps"] for r in rows],
                    [r[key] for r in rows],
                    marker="o",
                    ms=3,
                    label=Path(d).name,
                )
        else:
            for arm, dirs in arms.items():
                c = arm_curves([data[d] for d in dirs], key)
                if not c:
                    continue
                line = ax.plot(
                    c["steps"],
                    c["mean"],
                    marker="o",
                    ms=3,
                    label=f"{arm} ({len(dirs)} seed{'s' * (len(dirs) > 1)})",
                )
                if len(dirs) > 1:
                    ax.fill_between(
                        c["steps"],
                        c["lo"],
                        c["hi"],
                        alpha=0.2,
                        color=line[0].get_color(),
                    )
        ax.set_xlabel("env steps")
        ax.grid(alpha=0.3)
        ax.xaxis.set_major_formatter(lambda x, _: f"{x / 1000:.0f}k")
    axes[0].axhline(0.0, color="grey", lw=0.8)
    vs = ", ".join(opponents)
    axes[0].set_ylabel(f"goal difference per match vs {vs}")
    axes[1].set_ylabel(f"win rate vs {vs}")
    axes[1].set_ylim(-0.02, 1.02)
    axes[0].legend(fontsize=8)
    band = (
        " (band: 95% CI across seeds)"
        if by == "arm" and any(len(v) > 1 for v in arms.values())
        else ""
    )
    fig.suptitle(title or f"periodic evaluations{band}", fontsize=10)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="soccer plot", description=__doc__.split("\n\n")[0]
    )
    p.add_argument(
        "runs", nargs="+", metavar="RUN_DIR", help="soccer train run folders"
    )
    p.add_argument("--out", required=True, help="the PNG to write")
    p.add_argument(
        "--by", choices=["run", "arm"], help="one line per run, or a band per arm"
    )
    p.add_argument("--title", help="figure title")
    return p


def main(argv: list[str] | None = None) -> int:
    """``soccer plot`` (module docs). Returns the exit status."""
    args = build_parser().parse_args(argv)
    try:
        path = plot(args.runs, args.out, args.by, args.title)
    except (ValueError, FileNotFoundError, json.JSONDecodeError, KeyError) as exc:
        print(f"soccer plot: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())


__all__ = ["arm_curves", "arm_name", "main", "plot", "read_evals"]
