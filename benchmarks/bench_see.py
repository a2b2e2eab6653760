"""The cost of the senses: env steps/s with ``obs_kind="see"`` beside ``"full"``, same run.

For 1v1 and 11v11 (referee on, as the scenarios ship) this prints the steps per second of
``SoccerParallelEnv.step`` with random actions (drawn before the timed loop) for the
``"full"`` and the ``"see"`` observation kinds, measured alternately (run by run) in the
same process,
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
from bench_env import REPEATS

import soccer_env

SCENARIOS = ("1v1", "11v11")
TARGET = 0.5  # see rate / full rate


def _runner(scenario: str, steps: int, seed: int, **overrides):
    """A function timing n env steps with pre-drawn random actions (warmed up)."""
    env = soccer_env.parallel_env(scenario, **overrides)
    agents = env.possible_agents
    space = env.action_space(agents[0])
    space.seed(seed)
    actions = [[space.sample() for _ in agents] for _ in range(min(steps, 4096))]
    env.reset(seed=seed)
    for t in range(200):  # warm-up: numba's compiled kernels are loaded on first use
        env.step(dict(zip(agents, actions[t % len(actions)], strict=True)))
        if not env.agents:
            env.reset()
    env.reset(seed=seed)

    def run(n: int) -> float:
        t0 = time.perf_counter()
        for t in range(n):
            env.step(dict(zip(agents, actions[t % len(actions)], strict=True)))
            if not env.agents:
                env.reset()
        return time.perf_counter() - t0

    return run


def bench_pair(scenario: str, steps: int, seed: int, **kw) -> tuple[float, float]:
    """(full, see) env steps/s: the best of REPEATS runs each, the two kinds alternating
    run by run so that a shared machine's load falls on both alike."""
    full = _runner(scenario, steps, seed, obs_kind="full", **kw)
    see = _runner(scenario, steps, seed, obs_kind="see", **kw)
    chunk = max(steps // REPEATS, 1)
    best_f = best_s = 0.0
    for _ in range(REPEATS):
        best_f = max(best_f, chunk / full(chunk))
        best_s = max(best_s, chunk / see(chunk))
    return best_f, best_s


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
    print(
        f"{'scenario':<10}{'full steps/s':>14}{'see steps/s':>14}{'see/full':>10}{'target':>9}"
        f"{'visual ms':>11}{'see text ms':>13}"
    )
    for sc in SCENARIOS:
        full, see = bench_pair(sc, args.steps, args.seed, **kw)
        vis, text = bench_sensor(sc, args.seed)
        verdict = "met" if see / full >= TARGET else "MISSED"
        print(
            f"{sc:<10}{full:>14,.0f}{see:>14,.0f}{see / full:>10.0%}{verdict:>9}"
            f"{vis:>11.3f}{text:>13.3f}"
        )
    print(
        f"(target: see/full >= {TARGET:.0%}, i.e. 'see' costs at most 2x 'full'; visual: "
        "Senses.visual of every player at once; see text: one (see ...) message)"
    )


if __name__ == "__main__":
    main()
