"""Benchmark of ``soccer train``'s rollout + update loop beside SB3 PPO on CartPole.

Usage::

    python benchmarks/bench_training.py                    # 3 interleaved rounds
    python benchmarks/bench_training.py --rounds 5 --rollouts 3
    python benchmarks/bench_training.py --workers 0        # matches in the training process

Prints, in one run, the env steps per second of PPO / MaskablePPO learning on
1v1 matches against the ``action_map`` team (``configs/train/1v1_raw.toml`` and
``1v1_options.toml``: raw commands and the ``options`` prior) and of SB3's PPO on
``CartPole-v1`` with the same PPO settings (the configs' n_envs, n_steps, batch_size,
n_epochs, learning rate, entropy coefficient and net_arch; one torch thread), and the
ratios. Each figure is the median over ``--rounds`` rounds; the three are measured in
turn within every round (interleaved), so a load from other processes hits them alike.
The load average is printed before and after. What is timed is ``model.learn`` over
``--rollouts`` full rollouts (collection with the opponents' decisions and env steps,
then the PPO epochs); env construction, worker start-up and a warm-up rollout are not.
Periodic evaluation matches and checkpoints (callbacks of ``soccer train``) are not part
of the loop and are left out.

Targets (the 2-core machine): raw >= 40 % and options >= 25 % of CartPole.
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

TARGETS = {"1v1_raw": 0.40, "1v1_options": 0.25}


def _load() -> str:
    try:
        return "load average %.2f %.2f %.2f" % os.getloadavg()
    except OSError:
        return "load average n/a"


def soccer_model(
    config: str, workers: int | None, opponent_worker: float | None = None
) -> tuple[Any, Any, int]:
    """The model of a ``soccer train`` config (as :func:`training.train.train` builds
    it), with ``workers`` / ``opponent_worker`` overridden where not ``None``."""
    from training.train import TrainConfig, algo_class, make_vec_env

    cfg = TrainConfig.from_toml(config)
    if workers is not None:
        cfg.workers = workers
    if opponent_worker is not None:
        cfg.opponent_worker = opponent_worker
        if opponent_worker:
            cfg.workers = 0
    cfg.check()
    venv = make_vec_env(cfg)
    model = algo_class(cfg.resolved_algo)(
        "MlpPolicy", venv, **cfg.ppo_kwargs(), verbose=0
    )
    return model, cfg, venv.num_envs * cfg.n_steps


def cartpole_model(cfg: Any) -> tuple[Any, int]:
    """SB3 PPO on CartPole-v1 with the PPO settings of ``cfg``."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env

    env = make_vec_env("CartPole-v1", n_envs=cfg.n_envs, seed=cfg.seed)
    model = PPO("MlpPolicy", env, **cfg.ppo_kwargs(), verbose=0)
    return model, cfg.n_envs * cfg.n_steps


def _cpu(pids: list[int]) -> float:
    """CPU seconds (user + system) of this process and of the processes ``pids``."""
    total = time.process_time()
    tick = os.sysconf("SC_CLK_TCK")
    for pid in pids:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        total += (int(fields[11]) + int(fields[12])) / tick
    return total


def _pids(model: Any) -> list[int]:
    venv = model.get_env()
    inner = getattr(venv, "venv", venv)
    pids = getattr(inner, "worker_pids", None)
    return list(pids if pids is not None else getattr(inner, "opponent_pids", []))


def timed_learn(model: Any, steps: int) -> tuple[float, float]:
    """Env steps per wall second and per CPU second (all processes) of
    ``model.learn(steps)`` (continuing its count)."""
    pids = _pids(model)
    c0, t0 = _cpu(pids), time.perf_counter()
    model.learn(steps, reset_num_timesteps=False)
    wall, cpu = time.perf_counter() - t0, _cpu(pids) - c0
    return steps / wall, steps / cpu


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--rounds", type=int, default=3, help="interleaved rounds (median)")
    p.add_argument("--rollouts", type=int, default=2, help="rollouts timed per figure")
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        help="override the configs' workers (0: in-process)",
    )
    p.add_argument(
        "--opponent-worker",
        type=float,
        default=None,
        help="override the configs' opponent_worker (the share of the matches whose "
        "opponents decide in a worker process, 0 to 1; > 0 sets workers 0)",
    )
    p.add_argument("--configs", nargs="+", default=["1v1_raw", "1v1_options"])
    args = p.parse_args(argv)
    if args.rounds < 1 or args.rollouts < 1:
        p.error("--rounds and --rollouts must be >= 1")

    import torch

    torch.set_num_threads(1)
    print(
        f"python {platform.python_version()}, torch {torch.__version__}, "
        f"{os.cpu_count()} CPUs, {platform.machine()}"
    )
    print(f"before: {_load()}")
    models: dict[str, tuple[Any, int]] = {}
    first_cfg = None
    for name in args.configs:
        t0 = time.perf_counter()
        model, cfg, per_rollout = soccer_model(name, args.workers, args.opponent_worker)
        first_cfg = first_cfg or cfg
        model.learn(per_rollout, reset_num_timesteps=False)  # warm-up rollout
        models[name] = (model, per_rollout)
        venv = model.get_env()
        inner = getattr(venv, "venv", venv)
        batched = getattr(getattr(inner, "_local", None), "_venv", None) is not None
        kind = type(inner).__name__ + (" (batched matches)" if batched else "")
        print(
            f"  {name}: prior {cfg.prior}, {cfg.resolved_algo}, {cfg.n_envs} envs, "
            f"workers {cfg.workers}, opponent worker {cfg.opponent_worker}, {kind}, vs "
            f"{cfg.opponents}; set up + warm-up "
            f"{time.perf_counter() - t0:.1f} s"
        )
    c = first_cfg
    print(
        f"PPO settings: n_envs {c.n_envs}, n_steps {c.n_steps}, batch {c.batch_size}, "
        f"epochs {c.n_epochs}, lr {c.learning_rate}, ent_coef {c.ent_coef}, "
        f"net_arch {list(c.net_arch)}, torch threads 1"
    )
    cart, per_cart = cartpole_model(c)
    cart.learn(per_cart, reset_num_timesteps=False)
    order = ["CartPole-v1", *models]
    rates: dict[str, list[float]] = {k: [] for k in order}
    cpu_rates: dict[str, list[float]] = {k: [] for k in order}
    for r in range(args.rounds):
        for name in order:
            model, per = (cart, per_cart) if name == "CartPole-v1" else models[name]
            wall, cpu = timed_learn(model, per * args.rollouts)
            rates[name].append(wall)
            cpu_rates[name].append(cpu)
        print(
            f"  round {r + 1}: "
            + "  ".join(f"{k} {rates[k][-1]:7.0f}" for k in order)
            + f"   ({_load()})"
        )
    print(f"after: {_load()}")
    base = statistics.median(rates["CartPole-v1"])
    cpu_base = statistics.median(cpu_rates["CartPole-v1"])
    print(
        "\nenv steps per wall second (the target) and per CPU second of all the run's "
        "processes (workers included; independent of the parallelism)"
    )
    print(
        f"{'loop':<14}{'steps/s':>9}{'of CartPole':>13}{'target':>8}  {'result':<14}"
        f"{'steps/CPU-s':>12}{'of CartPole':>13}  per-round ratios (wall)"
    )
    print(
        f"{'CartPole-v1':<14}{base:>9.0f}{'100 %':>13}{'':>8}  {'':<14}{cpu_base:>12.0f}"
        f"{'100 %':>13}"
    )
    for name in models:
        med = statistics.median(rates[name])
        ratio = med / base
        cmed = statistics.median(cpu_rates[name])
        per_round = [a / b for a, b in zip(rates[name], rates["CartPole-v1"])]
        target = TARGETS.get(name)
        verdict = (
            "" if target is None else ("met" if ratio >= target else "target missed")
        )
        tgt = f"{100 * target:.0f} %" if target is not None else "-"
        print(
            f"{name:<14}{med:>9.0f}{100 * ratio:>11.1f} %{tgt:>8}  {verdict:<14}"
            f"{cmed:>12.0f}{100 * cmed / cpu_base:>11.1f} %  "
            f"{', '.join(f'{100 * x:.0f} %' for x in per_round)}"
        )
    for model, _ in models.values():
        model.get_env().close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
