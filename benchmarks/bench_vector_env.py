"""Batched env throughput: env-steps/s of ``soccer_env.vector_env`` beside the single env.

For each scenario (referee on, as the scenarios ship) this times, interleaved in one
process on one core, (a) the single ``parallel_env`` stepped with pre-drawn random actions
(``benchmarks/bench_env.py``'s runner: dict actions, resets inside the loop) and (b) the
batched env of N matches stepped with pre-drawn random action arrays (N, agents, 13)
(automatic resets inside the loop). An env-step is one cycle of one match, so the batched
figure is N × vector steps/s. Each figure is the best of ``--repeats`` rounds, timed by
this thread's CPU time (``--wall``: the wall clock), because the machine is shared.
It also prints the memory per match: the batched state arrays, and everything a match
holds (``tracemalloc`` over building and resetting ``--memory-n`` matches). Usage::

    python benchmarks/bench_vector_env.py [--n 512] [--steps 20000] [--scenarios 1v1 11v11]
    python benchmarks/bench_vector_env.py --memory-only --memory-n 4096 --scenarios 11v11
    python benchmarks/bench_vector_env.py --ppo 64 --scenarios 1v1   # PPO steps/s, both VecEnvs

``--ppo N`` adds PPO's throughput (SB3 ``PPO.learn``, MlpPolicy, one torch thread,
rollouts of 32 steps, one epoch) on ``training.vec_env.SoccerVecEnv`` and on
``training.batched_vec_env.BatchedSoccerVecEnv`` with N matches against the action-map
team (raw prior), interleaved, best of three learns each.
"""

from __future__ import annotations

import argparse
import gc
import os
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_env  # noqa: E402  (the single env's runner)

from soccer_env.vector_env import vector_env  # noqa: E402


def vector_runner(scenario: str, n_envs: int, seed: int, clock, spread: int = 1000):
    """A warmed-up ``run(env_steps) -> seconds`` of the batched env (random actions).

    The warm-up spreads the matches over the first ``spread`` cycles of an episode (match
    m is reset at warm-up step ``m * spread // n_envs``), so that the timed steps see
    the play modes in their proportions of an episode, not N kick-offs at once."""
    venv = vector_env(scenario, num_envs=n_envs)
    venv.reset(seed=seed)
    rng = np.random.default_rng(seed)
    shape = (n_envs, len(venv.agents)) + venv.single_action_space.shape
    actions = [rng.uniform(-1, 1, size=shape).astype(np.float32) for _ in range(16)]
    due = [m * spread // n_envs for m in range(n_envs)]
    for t in range(max(spread, 20)):  # warm-up: kernels compile on first use; phases
        for m in range(n_envs):
            if due[m] == t:
                venv.reset_match(m)
        venv.step(actions[t % 16])
    venv.fallbacks[:] = 0
    for k in getattr(venv, "compiled_events", {}):
        venv.compiled_events[k] = 0
    state = {"t": 0}

    def run(env_steps: int) -> float:
        k = max(env_steps // n_envs, 1)
        t0 = clock()
        for t in range(state["t"], state["t"] + k):
            venv.step(actions[t % 16])
        state["t"] += k
        return (clock() - t0) * env_steps / (k * n_envs)  # seconds for env_steps

    run.venv = venv  # type: ignore[attr-defined]  (its fallback counts)
    return run


def fallback_share(venv) -> str:
    """The share of match-steps that ran the single env's Python code, by reason."""
    f = venv.fallbacks
    total = max(int(f.sum()), 1)
    compiled = "".join(  # the referee's events the compiled cycle ran
        f", {k} compiled {100 * v / total:.1f}"
        for k, v in getattr(venv, "compiled_events", {}).items()
    )
    return (
        f"{100 * (total - f[0]) / total:.1f} % (kick {100 * f[1] / total:.1f}, "
        f"command {100 * f[2] / total:.1f}, referee/mode {100 * f[3] / total:.1f}"
        f"{compiled})"
    )


def memory_per_match(scenario: str, n_envs: int) -> tuple[float, float]:
    """(batched state bytes, all bytes) per match, for ``n_envs`` matches built and reset."""
    gc.collect()
    tracemalloc.start()
    venv = vector_env(scenario, num_envs=n_envs)
    venv.reset(seed=0)
    current, _ = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    state = sum(a.nbytes for a in venv.state.values())
    return state / n_envs, current / n_envs


def ppo_rates(scenario: str, n_envs: int, clock) -> tuple[float, float]:
    """PPO timesteps/s (rollout + update) on SoccerVecEnv and on BatchedSoccerVecEnv."""
    import torch
    from stable_baselines3 import PPO

    from training.batched_vec_env import BatchedSoccerVecEnv
    from training.vec_env import SoccerVecEnv

    torch.set_num_threads(1)
    models = []
    for cls in (SoccerVecEnv, BatchedSoccerVecEnv):
        venv = cls(scenario, n_envs, opponents=["action_map"], max_cycles=400)
        model = PPO(
            "MlpPolicy",
            venv,
            n_steps=32,
            batch_size=1024,
            n_epochs=1,
            seed=0,
            device="cpu",
        )
        model.learn(venv.num_envs * 32)  # warm-up
        models.append(model)
    best = [0.0, 0.0]
    for _ in range(3):
        for k, model in enumerate(models):
            steps = model.env.num_envs * 32 * 2
            t0 = clock()
            model.learn(steps, reset_num_timesteps=False)
            best[k] = max(best[k], steps / (clock() - t0))
    return best[0], best[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=512, help="matches in the batched env")
    ap.add_argument("--steps", type=int, default=20000, help="env-steps per figure")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--scenarios", nargs="+", default=["1v1", "11v11"])
    ap.add_argument(
        "--spread",
        type=int,
        default=1000,
        help="the batched matches' episode phases spread over this many cycles",
    )
    ap.add_argument(
        "--memory-n", type=int, default=256, help="matches for the memory figure"
    )
    ap.add_argument(
        "--wall", action="store_true", help="time by the wall clock, not CPU time"
    )
    ap.add_argument(
        "--ppo", type=int, default=0, help="matches for the PPO figure (0: none)"
    )
    ap.add_argument(
        "--memory-only", action="store_true", help="only the memory figures"
    )
    args = ap.parse_args()
    clock = time.perf_counter if args.wall else time.thread_time
    bench_env.CLOCK = clock
    print(
        f"python {sys.version.split()[0]}, numpy {np.__version__}, N = {args.n}, "
        f"{args.steps} env-steps per round, best of {args.repeats}, "
        f"{'wall' if args.wall else 'CPU'} time, load average "
        f"{', '.join(f'{x:.1f}' for x in os.getloadavg())}"
    )
    print(
        f"{'scenario':<10}{'single steps/s':>16}{'batched env-steps/s':>21}{'ratio':>8}"
        f"{'state B/match':>15}{'all kB/match':>14}   Python path"
    )
    for sc in args.scenarios:
        if args.memory_only:
            t0 = time.perf_counter()
            state_b, all_b = memory_per_match(sc, args.memory_n)
            print(
                f"{sc:<10}{'-':>16}{'-':>21}{'-':>8}{state_b:>15,.0f}{all_b / 1024:>14,.1f}"
                f"   ({args.memory_n} matches: {args.memory_n * all_b / 2**30:.2f} GiB, "
                f"built in {time.perf_counter() - t0:.0f} s)"
            )
            continue
        single = bench_env.env_runner(sc, args.seed)
        batched = vector_runner(sc, args.n, args.seed, clock, args.spread)
        chunk = max(args.steps // args.repeats, 1)
        best_s = best_b = 0.0
        for _ in range(args.repeats):  # interleaved: one round of each in turn
            best_s = max(best_s, chunk / single(chunk))
            best_b = max(best_b, chunk / batched(chunk))
        state_b, all_b = memory_per_match(sc, args.memory_n)
        print(
            f"{sc:<10}{best_s:>16,.0f}{best_b:>21,.0f}{best_b / best_s:>7.1f}x"
            f"{state_b:>15,.0f}{all_b / 1024:>14,.1f}   {fallback_share(batched.venv)}"
        )
    print(
        f"(single: SoccerParallelEnv.step with dict actions; batched: vector_env(N={args.n})"
        f".step with (N, agents, 13) arrays; memory: {args.memory_n} matches built and "
        "reset, tracemalloc; Python path: the match-steps of the timed rounds that left "
        "the compiled cycle, vector_env.fallbacks)"
    )
    if args.ppo:
        print(
            f"{'scenario':<10}{'PPO steps/s SoccerVecEnv':>26}{'BatchedSoccerVecEnv':>21}"
            f"{'ratio':>8}   ({args.ppo} matches, action-map opponents)"
        )
        for sc in args.scenarios:
            ref, new = ppo_rates(sc, args.ppo, clock)
            print(f"{sc:<10}{ref:>26,.0f}{new:>21,.0f}{new / ref:>7.1f}x")


if __name__ == "__main__":
    main()
