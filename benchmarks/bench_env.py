"""Environment throughput: env steps/s with random actions, beside the bare simulator.

For the 1v1, 3v3 and 11v11 scenarios (referee on, as the scenarios ship) this prints the
steps per second of ``SoccerParallelEnv.step`` driven by random actions (uniform in the
action space, drawn before the timed loop; no rendering), and in the same run the cycles
per second of a bare ``Simulator`` of the same size (``act`` + ``step`` with random
commands of the same mix, no referee, no observations). The env runs its quiet cycles
with the batched env's compiled kernels (``soccer_env.vector_env.QuietCycle``; with
``referee=False`` it runs the Python cycle throughout); the bare simulator is the Python
``Simulator`` as it ships, so the env can pass it. Episodes that end are reset
inside the timed loop (the reset time counts). The three are timed interleaved (env,
env without referee, bare sim, repeated seven times, ``steps / 7`` steps each) and each
figure is the best of its seven runs, timed by this thread's CPU time
(``time.thread_time``: on a shared, overloaded machine wall time mostly measures the
other processes; ``--wall`` times by the wall clock instead). Single process, one core.
Usage::

    python benchmarks/bench_env.py [--steps 20000] [--seed 0] [--action-kind commands] [--wall]
    python benchmarks/bench_env.py --scenarios 1v1 11v11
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
CLOCK = (
    time.thread_time
)  # CPU time of this thread (main(): --wall switches to perf_counter)


def _clock() -> float:
    return CLOCK()


def best_rates(runs: list, steps: int) -> list[float]:
    """Steps/s of each runner, timed interleaved (one chunk of each in turn, REPEATS
    rounds), the fastest round of each: on a shared machine the others carry foreign load."""
    chunk = max(steps // REPEATS, 1)
    best = [0.0] * len(runs)
    for _ in range(REPEATS):
        for k, run in enumerate(runs):
            best[k] = max(best[k], chunk / run(chunk))
    return best


def _best_rate(run, steps: int) -> float:
    return best_rates([run], steps)[0]


def env_runner(scenario: str, seed: int, **overrides):
    """A warmed-up ``run(n) -> seconds`` of n env steps with pre-drawn random actions."""
    env = soccer_env.parallel_env(scenario, **overrides)
    agents = env.possible_agents
    space = env.action_space(agents[0])
    space.seed(seed)
    actions = [[space.sample() for _ in agents] for _ in range(4096)]
    env.reset(seed=seed)
    for t in range(200):  # warm-up: numba's compiled kernels are loaded on first use
        env.step(dict(zip(agents, actions[t % len(actions)])))
        if not env.agents:
            env.reset()
    env.reset(seed=seed)
    state = {"t": 0}

    def run(n: int) -> float:
        t, t0 = state["t"], _clock()
        for t in range(t, t + n):
            env.step(dict(zip(agents, actions[t % len(actions)])))
            if not env.agents:
                env.reset()
        state["t"] = t + 1
        return _clock() - t0

    return run


def bench_env(scenario: str, steps: int, seed: int, **overrides) -> float:
    """Env steps per second with pre-drawn random actions."""
    return _best_rate(env_runner(scenario, seed, **overrides), steps)


def sim_runner(scenario: str, seed: int, **overrides):
    """A warmed-up ``run(n) -> seconds`` of n bare simulator cycles (the same team sizes
    and command mix as the env's random actions)."""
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
    state = {"t": 0}

    def run(n: int) -> float:
        t, t0 = state["t"], _clock()
        for t in range(t, t + n):
            k = t % 4096
            sim.act(kind[k], a0[k], a1[k])
            sim.step()
        state["t"] = t + 1
        return _clock() - t0

    return run


def bench_sim(scenario: str, steps: int, seed: int, **overrides) -> float:
    """Bare simulator cycles per second, the same team sizes and command mix."""
    return _best_rate(sim_runner(scenario, seed, **overrides), steps)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--action-kind", default="commands", choices=("commands", "discrete")
    )
    ap.add_argument("--scenarios", nargs="+", default=list(SCENARIOS))
    ap.add_argument(
        "--wall", action="store_true", help="time by the wall clock, not CPU time"
    )
    args = ap.parse_args()
    global CLOCK
    CLOCK = time.perf_counter if args.wall else time.thread_time
    kw = {"action_kind": args.action_kind}
    print(
        f"python {os.sys.version.split()[0]}, numpy {np.__version__}, "
        f"{args.steps} steps, action kind {args.action_kind!r}, "
        f"{'wall' if args.wall else 'CPU'} time, load average "
        f"{', '.join(f'{x:.1f}' for x in os.getloadavg())}"
    )
    print(
        f"{'scenario':<10}{'env steps/s':>14}{'env, no referee':>18}{'bare sim c/s':>15}"
        f"{'env/sim':>9}"
    )
    for sc in args.scenarios:
        rate, rate_nr, sim = best_rates(
            [
                env_runner(sc, args.seed, **kw),
                env_runner(sc, args.seed, referee=False, **kw),
                sim_runner(sc, args.seed, **kw),
            ],
            args.steps,
        )
        print(f"{sc:<10}{rate:>14,.0f}{rate_nr:>18,.0f}{sim:>15,.0f}{rate / sim:>9.0%}")
    print(
        "(env: SoccerParallelEnv.step with the scenario's referee, quiet cycles "
        "compiled; bare sim: Simulator.act + step with the same commands, no referee, "
        "no observations)"
    )


if __name__ == "__main__":
    main()
