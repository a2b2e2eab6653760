"""Strength of the action-map team against the baselines (issue 5, point 8).

Plays ``--matches`` matches per pairing with fixed seeds (0, 1, 2, ...), from kick-off,
``--cycles`` env steps each, in 3v3 and 11v11, action_map against ``random`` and
against ``chaser``; the action-map team plays left with even seeds and right with odd
ones. Prints per pairing W/D/L, goals for and against, and the mean goal difference
with its 95% confidence interval (Student t over the matches).

The 3v3 scenario's clock stops at 2000 cycles (one period of 200 s); the script sets
``half_time = 300`` there so that a match lasts the full 3000 cycles. 11v11 keeps its
two halves of 3000 cycles, so 3000 steps are its first half.

Usage::

    python scripts/eval_action_map.py                       # 20 matches x 4 pairings
    python scripts/eval_action_map.py --matches 40 --jobs 2 --out results.json
    python scripts/eval_action_map.py --scenarios 3v3 --opponents chaser
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

OVERRIDES = {"3v3": {"half_time": 300.0}}


def t_quantile(p: float, dof: int) -> float:
    """Student t quantile (Cornish–Fisher expansion around the normal; |error| < 1e-3
    for dof ≥ 5)."""
    # inverse normal (Acklam's rational approximation)
    a = [-3.969683028665376e01, 2.209460984245205e02, -2.759285104469687e02,
         1.383577518672690e02, -3.066479806614716e01, 2.506628277459239e00]
    b = [-5.447609879822406e01, 1.615858368580409e02, -1.556989798598866e02,
         6.680131188771972e01, -1.328068155288572e01]
    c = [-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e00,
         -2.549732539343734e00, 4.374664141464968e00, 2.938163982698783e00]
    d = [7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e00,
         3.754408661907416e00]  # fmt: skip
    if p < 0.02425:
        q = math.sqrt(-2 * math.log(p))
        z = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) / (
            (((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1)
    elif p > 1 - 0.02425:
        return -t_quantile(1 - p, dof)
    else:
        q = p - 0.5
        r = q * q
        z = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q / (
            ((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1)
    n = float(dof)
    g1 = (z**3 + z) / 4
    g2 = (5 * z**5 + 16 * z**3 + 3 * z) / 96
    g3 = (3 * z**7 + 19 * z**5 + 17 * z**3 - 15 * z) / 384
    g4 = (79 * z**9 + 776 * z**7 + 1482 * z**5 - 1920 * z**3 - 945 * z) / 92160
    return z + g1 / n + g2 / n**2 + g3 / n**3 + g4 / n**4


def play(job: tuple[str, str, int, int]) -> dict:
    """One match; the action-map team is left for even seeds, right for odd ones."""
    import agents

    scenario, opponent, seed, cycles = job
    am_left = seed % 2 == 0
    left, right = ("action_map", opponent) if am_left else (opponent, "action_map")
    res = agents.play_match(left, right, scenario=scenario, seed=seed, max_cycles=cycles,
                            **OVERRIDES.get(scenario, {}))  # fmt: skip
    ours, theirs = res["score"] if am_left else res["score"][::-1]
    return {"scenario": scenario, "opponent": opponent, "seed": seed,
            "side": "left" if am_left else "right", "for": ours, "against": theirs,
            "cycles": res["cycles"], "seconds": res["seconds"]}  # fmt: skip


def summary(rows: list[dict]) -> dict:
    n = len(rows)
    gd = [r["for"] - r["against"] for r in rows]
    mean = sum(gd) / n
    sd = math.sqrt(sum((g - mean) ** 2 for g in gd) / (n - 1)) if n > 1 else 0.0
    half = t_quantile(0.975, n - 1) * sd / math.sqrt(n) if n > 1 else math.inf
    return {
        "matches": n, "wins": sum(g > 0 for g in gd), "draws": sum(g == 0 for g in gd),
        "losses": sum(g < 0 for g in gd), "goals_for": sum(r["for"] for r in rows),
        "goals_against": sum(r["against"] for r in rows), "gd_mean": mean,
        "gd_ci95": (mean - half, mean + half), "seconds": sum(r["seconds"] for r in rows),
    }  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description="action_map v baselines, fixed seeds")
    p.add_argument("--matches", type=int, default=20, help="matches per pairing")
    p.add_argument("--cycles", type=int, default=3000)
    p.add_argument("--scenarios", nargs="+", default=["3v3", "11v11"])
    p.add_argument("--opponents", nargs="+", default=["random", "chaser"])
    p.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1))
    p.add_argument("--out", default=None, help="write every match and the summary (JSON)")
    args = p.parse_args(argv)
    jobs = [(s, o, seed, args.cycles) for s in args.scenarios for o in args.opponents
            for seed in range(args.matches)]  # fmt: skip
    t0 = time.perf_counter()
    rows: list[dict] = []
    if args.jobs > 1:
        with ProcessPoolExecutor(args.jobs) as pool:
            for r in pool.map(play, jobs):
                rows.append(r)
                _progress(r)
    else:
        for j in jobs:
            rows.append(play(j))
            _progress(rows[-1])
    print()
    print(f"action_map v baselines: {args.matches} matches per pairing, kick-off, "
          f"{args.cycles} cycles, seeds 0..{args.matches - 1} (action_map left on even "
          f"seeds, right on odd)")  # fmt: skip
    print(f"{'scenario':<8} {'opponent':<8} {'W':>3} {'D':>3} {'L':>3} {'GF':>5} {'GA':>5} "
          f"{'GD/match':>9}  95% CI")  # fmt: skip
    out = {"matches": rows, "summary": []}
    for s in args.scenarios:
        for o in args.opponents:
            sel = [r for r in rows if r["scenario"] == s and r["opponent"] == o]
            m = summary(sel)
            out["summary"].append({"scenario": s, "opponent": o, **m})
            lo, hi = m["gd_ci95"]
            print(f"{s:<8} {o:<8} {m['wins']:>3} {m['draws']:>3} {m['losses']:>3} "
                  f"{m['goals_for']:>5} {m['goals_against']:>5} {m['gd_mean']:>9.2f}  "
                  f"[{lo:.2f}, {hi:.2f}]")  # fmt: skip
    print(f"total {time.perf_counter() - t0:.0f} s wall")
    if args.out:
        Path(args.out).write_text(json.dumps(out, indent=1))
    return 0


def _progress(r: dict) -> None:
    print(f"  {r['scenario']:<6} v {r['opponent']:<7} seed {r['seed']:>3} ({r['side']:<5}) "
          f"{r['for']}-{r['against']}  {r['seconds']:.0f} s", flush=True)


if __name__ == "__main__":
    sys.exit(main())
