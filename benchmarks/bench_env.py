"""Environment throughput: env steps/s with random actions, beside the bare simulator.

For the 1v1, 3v3 and 11v11 scenarios (referee on, as the scenarios ship) this prints the
steps per second of ``SoccerParallelEnv.step`` driven by random actions (uniform in the
action space, drawn before the timed loop; no rendering), and in the same run the cycles
per second of a bare ``Simulator`` of the same size (``act`` + ``step`` with random
commands of the same mix, no referee, no observations). Episodes that end are reset
inside the timed loop (the reset time counts). Each figure is the best of seven timed
runs of ``steps / 7`` steps (on a shared machine the slower runs carry foreign load).
Single process, one core. Usage::

    python benchmarks/bench_env.py [--steps 20000] [--seed 0] [--action-kind commands]
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import soccer_env
from soccer_env.simulator import Simulator

SCENARIOS = ("1v1", "3v3", "11v11")


REPEATS = 7  # each figure is the best of this many timed runs of steps/REPEATS


def _best_rate(run, steps: int) -> float:
    """Steps/s of the fastest run: on a shared machine the others carry foreign load."""
    chunk = max(steps // REPEATS, 1)
    return max(chunk / run(chunk) for _ in range(REPEATS))


def bench_env(scenario: str, steps: int, seed: int, **overrides) -> float:
    """Env steps per second with pre-drawn random actions."""
    env = soccer_env.parallel_env(scenario, **overrides)
    agents = env.possible_agents
    space = env.action_space(agents[0])
    space.seed(seed)
    actions = [[space.sample() for _ in agents] for _ in range(min(steps, 4096))]
    env.reset(seed=seed)
    for t in range(200):  # warm-up: numba's compiled kernels are loaded on first use
        env.step(dict(zip(agents, actions[t % len(actions)])))
        if not env.agents:
            env.reset()
    env.reset(seed=seed)

    def run(n: int) -> float:
        t0 = time.perf_counter()
        for t in range(n):
            env.step(dict(zip(agents, actions[t % len(actions)])))
            if not env.agents:
                env.reset()
        return time.perf_counter() - t0

    return _best_rate(run, steps)


def bench_sim(scenario: str, steps: int, seed: int, **overrides) -> float:
    """Bare simulator cycles per second, the same team sizes and command mix."""
    env = soccer_env.parallel_env(scenario, referee=False, **overrides)
    env.reset(seed=seed)
    sim: Simulator = env.sim
    agents = env.possible_agents
    space = env.action_space(agents[0])
    space.seed(seed)
    n = len(agents)
    kind = np.zeros((4096, n), dtype=np.int64)
    a0, a1 = np.zeros((4096, n)), np.zeros((4096, n))
    buf = env.action_kind.new_buffer()
    for t in range(4096):  # the same random actions, turned into commands beforehand
        env.action_kind.fill(dict(zip(agents, (space.sample() for _ in agents))), buf)
        env.action_kind.to_sim(buf, kind[t], a0[t], a1[t])
    for t in range(200):
        sim.act(kind[t], a0[t], a1[t])
        sim.step()

    def run(n: int) -> float:
        t0 = time.perf_counter()
        for t in range(n):
            k = t % 4096
            sim.act(kind[k], a0[k], a1[k])
            sim.step()
        return time.perf_counter() - t0

    return _best_rate(run, steps)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--action-kind", default="commands", choices=("commands", "discrete"))
    args = ap.parse_args()
    kw = {"action_kind": args.action_kind}
    print(f"python {os.sys.version.split()[0]}, numpy {np.__version__}, "
          f"{args.steps} steps, action kind {args.action_kind!r}")  # fmt: skip
    print(f"{'scenario':<10}{'env steps/s':>14}{'env, no referee':>18}{'bare sim c/s':>15}"
          f"{'env/sim':>9}")  # fmt: skip
    for sc in SCENARIOS:
        rate = bench_env(sc, args.steps, args.seed, **kw)
        rate_nr = bench_env(sc, args.steps, args.seed, referee=False, **kw)
        sim = bench_sim(sc, args.steps, args.seed, **kw)
        print(f"{sc:<10}{rate:>14,.0f}{rate_nr:>18,.0f}{sim:>15,.0f}{rate / sim:>9.0%}")
    print("(env: SoccerParallelEnv.step with the scenario's referee; bare sim: "
          "Simulator.act + step with the same commands, no referee, no observations)")


if __name__ == "__main__":
    main()
