"""Benchmark: RLlib training throughput with 1 and 2 env runners beside SB3, one run.

Usage::

    python benchmarks/bench_rllib.py                      # 3v3 raw vs action_map, 3 rounds
    python benchmarks/bench_rllib.py --rounds 2 --iters 1 --scenario 1v1

Prints, measured in one run on one scenario (default ``3v3``, the ``raw`` prior, the
left team learning against the ``action_map`` team, ``max_cycles`` 600), the training
throughput of:

* SB3 ``PPO`` on :class:`training.vec_env.SoccerVecEnv` in this process
  (``workers=0``) and with 2 worker processes (``workers=2``), 4 matches;
* RLlib PPO (``soccer train --engine rllib``'s :func:`training.rllib_train.build_config`)
  with 1 and with 2 env runners, 2 matches per runner, the learner in this process.

All four learn from the same rollout size (``--batch`` agent steps per update: SB3's
``n_steps × n_envs × players``), minibatch 1024, 5 epochs, a [128, 128] MLP, one torch
thread per process. A figure is env steps (cycles) per second and agent (slot) steps per
second of whole iterations — sampling with the opponent's decisions, then the PPO
epochs — the median over ``--rounds`` rounds; the four are timed in turn in every round
(interleaved) so a load from other processes hits them alike. Not timed: start-up (Ray,
actors, env construction; printed separately) and one warm-up iteration each. The load
average is printed before and after. The Ray instance is local and given 3 logical CPUs
so that the 1- and 2-runner algorithms (3 runner actors) coexist; only the runners of
the algorithm being timed are busy.
"""

from __future__ import annotations

import os

for _var in (
    "NUMBA_NUM_THREADS",
    "OMP_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
):
    os.environ.setdefault(_var, "1")

import argparse
import platform
import statistics
import sys
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def _load() -> str:
    try:
        return "load average %.2f %.2f %.2f" % os.getloadavg()
    except OSError:
        return "load average n/a"


class SB3Case:
    """SB3 PPO on SoccerVecEnv; one iteration is one rollout and its update."""

    def __init__(self, args: argparse.Namespace, workers: int) -> None:
        import torch
        from stable_baselines3 import PPO
        from stable_baselines3.common.vec_env import VecMonitor

        from training.vec_env import SoccerVecEnv

        torch.set_num_threads(1)
        t0 = time.perf_counter()
        self.venv = VecMonitor(
            SoccerVecEnv(
                args.scenario,
                args.sb3_envs,
                learners="left",
                opponents=["action_map"],
                prior="raw",
                workers=workers,
                max_cycles=args.max_cycles,
            )
        )
        self.players = self.venv.venv.n_learners
        n_steps = args.batch // (args.sb3_envs * self.players)
        self.model = PPO(
            "MlpPolicy",
            self.venv,
            n_steps=n_steps,
            batch_size=1024,
            n_epochs=5,
            learning_rate=3e-4,
            ent_coef=0.01,
            policy_kwargs={"net_arch": [128, 128]},
            seed=0,
            device="cpu",
            verbose=0,
        )
        self.per_iter = n_steps * args.sb3_envs * self.players
        self.setup_s = time.perf_counter() - t0
        self.name = f"SB3 PPO, {args.sb3_envs} matches, workers={workers}"

    def run(self, iters: int) -> tuple[int, int, float]:
        t0 = time.perf_counter()
        self.model.learn(self.per_iter * iters, reset_num_timesteps=False)
        dt = time.perf_counter() - t0
        agent = self.per_iter * iters
        return agent // self.players, agent, dt

    def close(self) -> None:
        self.venv.close()


class RLlibCase:
    """RLlib PPO (the engine's config); one iteration is ``algo.train()``."""

    def __init__(self, args: argparse.Namespace, runners: int) -> None:
        from training.rllib_config import RLlibTrainConfig
        from training.rllib_train import ENV_NAME, build_config, iteration_row
        from ray.tune.registry import register_env
        from training.rllib_env import make_env

        t0 = time.perf_counter()
        register_env(ENV_NAME, make_env)
        self.cfg = RLlibTrainConfig(
            name="bench",
            scenario=args.scenario,
            prior="raw",
            learners="left",
            opponents=["action_map"],
            train_batch_size=args.batch,
            minibatch_size=1024,
            num_epochs=5,
            net_arch=[128, 128],
            num_env_runners=runners,
            num_envs_per_env_runner=args.rllib_envs,
            env={"max_cycles": args.max_cycles},
            seed=0,
        )
        self.algo = build_config(self.cfg).build_algo()
        self._row = iteration_row
        self.setup_s = time.perf_counter() - t0
        self.name = (
            f"RLlib PPO, {runners} env runner{'s' if runners > 1 else ''} x "
            f"{args.rllib_envs} matches"
        )

    def run(self, iters: int) -> tuple[int, int, float]:
        env = agent = 0
        t0 = time.perf_counter()
        for _ in range(iters):
            row = self._row(self.algo.train(), self.cfg)
            env += row["env_steps"]
            agent += row["agent_steps"]
        return env, agent, time.perf_counter() - t0

    def close(self) -> None:
        self.algo.stop()


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--scenario", default="3v3")
    p.add_argument("--max-cycles", type=int, default=600)
    p.add_argument("--batch", type=int, default=6144, help="agent steps per update")
    p.add_argument("--sb3-envs", type=int, default=4)
    p.add_argument("--rllib-envs", type=int, default=2, help="matches per env runner")
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--iters", type=int, default=1, help="timed iterations per round")
    args = p.parse_args(argv)

    import ray
    import torch

    torch.set_num_threads(1)
    print(
        f"{platform.node()} {platform.processor() or platform.machine()}, "
        f"{os.cpu_count()} CPUs, python {platform.python_version()}, ray {ray.__version__}, "
        f"torch {torch.__version__}"
    )
    print(
        f"scenario {args.scenario} raw vs action_map, max_cycles {args.max_cycles}, "
        f"{args.batch} agent steps per update; {_load()}"
    )
    ray.init(
        num_cpus=3,
        include_dashboard=False,
        log_to_driver=False,
        object_store_memory=256 * 2**20,
    )
    cases: list[Any] = [
        SB3Case(args, 0),
        SB3Case(args, 2),
        RLlibCase(args, 1),
        RLlibCase(args, 2),
    ]
    for c in cases:
        c.run(1)  # warm-up (compilation, first resets)
    env_rates: list[list[float]] = [[] for _ in cases]
    agent_rates: list[list[float]] = [[] for _ in cases]
    for _ in range(args.rounds):
        for k, c in enumerate(cases):
            env, agent, dt = c.run(args.iters)
            env_rates[k].append(env / dt)
            agent_rates[k].append(agent / dt)
    base = statistics.median(env_rates[0])
    print(
        f"\n{'engine':<42}{'env steps/s':>12}{'agent steps/s':>15}{'vs SB3 w=0':>12}"
        f"{'setup s':>9}"
    )
    for k, c in enumerate(cases):
        e, a = statistics.median(env_rates[k]), statistics.median(agent_rates[k])
        print(f"{c.name:<42}{e:>12.0f}{a:>15.0f}{e / base:>11.2f}x{c.setup_s:>9.1f}")
    print(f"\nmedians of {args.rounds} rounds x {args.iters} iteration(s); {_load()}")
    for c in cases:
        c.close()
    ray.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
