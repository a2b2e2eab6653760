"""The cost of the senses: env steps/s with ``obs_kind="see"`` beside ``"full"``, same run.

For 1v1 and 11v11 (referee on, as the scenarios ship) this prints the steps per second of
``SoccerParallelEnv.step`` with random actions (drawn before the timed loop) for the
``"full"`` and the ``"see"`` observation kinds, measured alternately in the same process,
and their ratio against the target (``"see"`` costs at most 2× ``"full"``, i.e. its rate
is at least 50 % of full's). It also times the sensor alone: ``Senses.visual`` for every
player at once, and the text of one ``(see ...)``. Each figure is the best of seven timed
runs (see ``bench_env.py``). Single process, one core. Usage::

    python benchmarks/bench_see.py [--steps 6000] [--seed 0] [--action-kind commands]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_env import REPEATS, bench_env

import soccer_env

SCENARIOS = ("1v1", "11v11")
TARGET = 0.5  # see rate / full rate


def bench_sensor(scenario: str, seed: int, n: int = 400) -> tuple[float, float]:
    """(ms per ``visual`` of every player, ms per see text) in a running match."""
    env = soccer_env.parallel_env(scenario, obs_kind="see")
    env.reset(seed=seed)
    for _ in range(20):
        env.step({a: env.action_space(a).sample() for a in env.agents})
    se = env.observation_kind.senses
    players = np.arange(env.sim.n_players)
    se.visual(players)
    best_v = best_t = float("inf")
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        for _ in range(n // REPEATS):
            se.visual(players)
        best_v = min(best_v, (time.perf_counter() - t0) / (n // REPEATS))
        frame = se.visual(players)
        t0 = time.perf_counter()
        for _ in range(n // REPEATS):
            se.see(0, frame, 0)
        best_t = min(best_t, (time.perf_counter() - t0) / (n // REPEATS))
    return best_v * 1e3, best_t * 1e3


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=6000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--action-kind", default="commands", choices=("commands", "discrete")
    )
    args = ap.parse_args()
    kw = {"action_kind": args.action_kind}
    print(
        f"python {os.sys.version.split()[0]}, numpy {np.__version__}, {args.steps} steps, "
        f"action kind {args.action_kind!r}"
    )
    print(f"{'scenario':<10}{'full steps/s':>14}{'see steps/s':>14}{'see/full':>10}{'target':>9}"
          f"{'visual ms':>11}{'see text ms':>13}")  # fmt: skip
    for sc in SCENARIOS:
        full = bench_env(sc, args.steps, args.seed, obs_kind="full", **kw)
        see = bench_env(sc, args.steps, args.seed, obs_kind="see", **kw)
        vis, text = bench_sensor(sc, args.seed)
        verdict = "met" if see / full >= TARGET else "MISSED"
        print(f"{sc:<10}{full:>14,.0f}{see:>14,.0f}{see / full:>10.0%}{verdict:>9}"
              f"{vis:>11.3f}{text:>13.3f}")  # fmt: skip
    print(
        f"(target: see/full >= {TARGET:.0%}, i.e. 'see' costs at most 2x 'full'; visual: "
        "Senses.visual of every player at once; see text: one (see ...) message)"
    )


if __name__ == "__main__":
    main()
