"""``soccer train --engine rllib``: multi-agent PPO with Ray RLlib, locally or on a cluster.

::

    soccer train --engine rllib --config configs/train/rllib_3v3.toml
                 [--total-timesteps N] [--seed S] [--out DIR] [--address ADDR]
                 [--resume CHECKPOINT | --overwrite] [--no-progress] [--set KEY=VALUE ...]

Read top to bottom: :func:`build_config` (the ``PPOConfig``: the env
:class:`training.rllib_env.SoccerMultiAgentEnv`, one module per learning side mapped
by agent name, the env runners, PPO's coefficients), the callback that counts the
training matches' outcomes, and :func:`train` (iterations until ``total_timesteps``
agent steps, with evaluation, self-play snapshots and checkpoints on the way).

Ray: ``--address`` (or the config's ``address``, or ``RAY_ADDRESS``) connects to an
existing cluster; otherwise a local instance is started with the config's
``num_cpus`` and shut down at the end. A run writes to ``OUT/NAME__sSEED/``:
``config.json``, ``train.jsonl`` (one line per iteration: timesteps, env steps, the
training matches' win rate and goal difference, the losses), ``eval.jsonl`` (the
periodic matches against ``eval_opponent``, played in the driver),
``checkpoints/step_N/`` (algorithm checkpoints), ``snapshots/snap_N/`` (self-play) and
``final/`` — on Ctrl-C ``interrupted/`` (exit status 130). Every checkpoint folder holds a
sidecar (:data:`training.rllib_policy.SIDECAR`), so ``rllib:OUT/NAME__sSEED/final``
plays in ``soccer eval`` and ``soccer rollout``. A run folder that already holds a run
is never written into unless ``--resume`` continues it or ``--overwrite`` deletes it.

The RLlib engine is these modules, one job each (only they import ``ray``; the
``rllib`` extra: ``pip install -e ".[rllib]"``): :mod:`training.rllib_config` (the
TOML config), :mod:`training.rllib_env` (the ParallelEnv as a ``MultiAgentEnv``, the
fixed opponent inside it), :mod:`training.rllib_module` (the masked PPO ``RLModule``),
:mod:`training.rllib_policy` (a checkpoint as a team policy, ``rllib:PATH``) and this
one (the run).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import shutil
import sys
import time
from pathlib import Path
from typing import Any

import ray
import torch
from ray.rllib.algorithms.algorithm import Algorithm
from ray.rllib.algorithms.ppo import PPOConfig
from ray.rllib.callbacks.callbacks import RLlibCallback
from ray.rllib.core.rl_module.multi_rl_module import MultiRLModuleSpec
from ray.rllib.core.rl_module.rl_module import RLModuleSpec
from ray.rllib.utils.metrics import (
    ENV_RUNNER_RESULTS,
    LEARNER_RESULTS,
    NUM_AGENT_STEPS_SAMPLED,
    NUM_ENV_STEPS_SAMPLED,
)
from ray.tune.registry import register_env

from training.evaluate import evaluate
from training.rllib_config import RLlibTrainConfig, apply_overrides
from training.rllib_env import SoccerMultiAgentEnv, make_env, policy_mapping_fn
from training.rllib_module import module_spec, torch_module
from training.rllib_policy import (
    RLlibTeamPolicy,
    load_module,
    resolve_checkpoint,
    write_sidecar,
)

ENV_NAME = "soccer_env_multiagent"
"""the name the env creator is registered under with Ray"""
MODULES_DIR = Path("learner_group") / "learner" / "rl_module"
"""where an algorithm checkpoint keeps its modules"""


# ---------------------------------------------------------------------------- callbacks
class TeamStatsCallback(RLlibCallback):
    """Counts each finished training match once (from the first learner's info):
    ``team/episodes``, ``team/wins``, ``team/goal_diff_sum`` and per opponent spec
    ``team/opponents/SPEC`` (summed per iteration, under ``env_runners``)."""

    def on_episode_end(
        self, *, episode: Any, metrics_logger: Any = None, **kwargs: Any
    ) -> None:
        infos = episode.get_infos(-1)
        info = next((v for v in infos.values() if "outcome" in v), None)
        if info is None or metrics_logger is None:
            return
        ours, theirs = info["score"]
        log = metrics_logger.log_value
        log(("team", "episodes"), 1, reduce="sum")
        log(("team", "wins"), int(info["outcome"] > 0), reduce="sum")
        log(("team", "goal_diff_sum"), ours - theirs, reduce="sum")
        log(("team", "opponents", str(info["opponent"])), 1, reduce="sum")


# ---------------------------------------------------------------------------- the config
def module_ids(cfg: RLlibTrainConfig) -> list[str]:
    """One module per learning side, named after it."""
    return ["left", "right"] if cfg.learners == "both" else [cfg.learners]


def build_config(cfg: RLlibTrainConfig) -> PPOConfig:
    """The ``PPOConfig`` of a run (new API stack, module docs)."""
    probe = SoccerMultiAgentEnv(cfg.env_config())  # the spaces of each side's module
    specs: dict[str, RLModuleSpec] = {}
    for mid in module_ids(cfg):
        specs[mid] = module_spec(
            probe.team_observation_space(mid),
            probe.priors[mid].action_space,
            cfg.net_arch,
        )
    probe.close()
    return (
        PPOConfig()
        .environment(ENV_NAME, env_config=cfg.env_config())
        .env_runners(
            num_env_runners=cfg.num_env_runners,
            num_envs_per_env_runner=cfg.num_envs_per_env_runner,
            num_cpus_per_env_runner=1,
            rollout_fragment_length="auto",
        )
        .learners(num_learners=0)
        .multi_agent(
            policies=set(specs),
            policy_mapping_fn=policy_mapping_fn,
            policies_to_train=sorted(specs),
            count_steps_by="agent_steps",
        )
        .rl_module(rl_module_spec=MultiRLModuleSpec(rl_module_specs=specs))
        .training(
            lr=cfg.learning_rate,
            train_batch_size_per_learner=cfg.train_batch_size,
            minibatch_size=cfg.minibatch_size,
            num_epochs=cfg.num_epochs,
            gamma=cfg.gamma,
            lambda_=cfg.gae_lambda,
            clip_param=cfg.clip_range,
            entropy_coeff=cfg.ent_coef,
            vf_loss_coeff=cfg.vf_coef,
            vf_clip_param=cfg.vf_clip,
            grad_clip=cfg.max_grad_norm,
            grad_clip_by="global_norm",
            use_kl_loss=False,
        )
        .callbacks(TeamStatsCallback)
        .debugging(seed=cfg.seed, log_level="WARN")
        .reporting(metrics_num_episodes_for_smoothing=20)
    )


# ---------------------------------------------------------------------------- Ray
def start_ray(cfg: RLlibTrainConfig, address: str | None) -> bool:
    """Connect to ``address`` / ``RAY_ADDRESS`` or start a local instance. Returns
    whether this process started it (and so shuts it down)."""
    addr = address or cfg.address or os.environ.get("RAY_ADDRESS") or None
    if ray.is_initialized():
        return False
    if addr:
        ray.init(address=addr, include_dashboard=False, log_to_driver=False)
        return False
    kw: dict[str, Any] = {}
    if cfg.num_cpus:
        kw["num_cpus"] = cfg.num_cpus
    if cfg.object_store_mb:
        kw["object_store_memory"] = cfg.object_store_mb * 2**20
    ray.init(include_dashboard=False, log_to_driver=False, **kw)
    return True


# ---------------------------------------------------------------------------- checkpoints
def save_checkpoint(
    algo: Algorithm, path: Path, cfg: RLlibTrainConfig, timesteps: int
) -> Path:
    """An algorithm checkpoint with its sidecar (so ``rllib:PATH`` plays it)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    algo.save_to_path(str(path.resolve()))
    write_sidecar(
        path,
        engine="rllib",
        algo="PPO",
        modules={mid: str(MODULES_DIR / mid) for mid in module_ids(cfg)},
        prior=cfg.prior,
        scenario=cfg.scenario,
        learners=cfg.learners,
        net_arch=list(cfg.net_arch),
        timesteps=int(timesteps),
        seed=cfg.seed,
        name=cfg.name,
    )
    return path


def save_snapshot(
    algo: Algorithm,
    path: Path,
    cfg: RLlibTrainConfig,
    timesteps: int,
) -> dict[str, Any]:
    """Save the learner's module (a playable folder) and return its weights."""
    mid = module_ids(cfg)[0]
    module = torch_module(algo.get_module(mid), f"the learner's module {mid!r}")
    path.mkdir(parents=True, exist_ok=True)
    module.save_to_path(str((path / "module").resolve()))
    write_sidecar(
        path,
        engine="rllib",
        algo="PPO",
        modules={mid: "module"},
        prior=cfg.prior,
        scenario=cfg.scenario,
        learners=cfg.learners,
        net_arch=list(cfg.net_arch),
        timesteps=int(timesteps),
        seed=cfg.seed,
        name=f"{cfg.name}/{path.name}",
    )
    return {k: v.detach().cpu().clone() for k, v in module.state_dict().items()}


def load_snapshots(run_dir: Path, cfg: RLlibTrainConfig) -> dict[str, dict[str, Any]]:
    """The last ``max_snapshots`` snapshots saved in ``run_dir`` (a resumed run's pool)."""
    paths = sorted(
        (run_dir / "snapshots").glob("snap_*"), key=lambda p: int(p.name.split("_")[1])
    )[-cfg.max_snapshots :]
    out = {}
    for p in paths:
        _, meta = resolve_checkpoint(p)
        module = load_module(p, meta, module_ids(cfg)[0])
        out[p.name] = {
            k: v.detach().cpu().clone() for k, v in module.state_dict().items()
        }
    return out


def push_snapshots(
    algo: Algorithm, cfg: RLlibTrainConfig, snapshots: dict[str, dict[str, Any]]
) -> None:
    """Send the snapshot weights to every env runner's envs (through Ray)."""
    base, weights = list(cfg.opponents), list(cfg.opponent_weights) or None

    def update(runner: Any) -> int:
        env = getattr(runner, "env", None)
        n = 0
        for sub in getattr(env, "envs", []) or []:
            sub.unwrapped.set_snapshots(snapshots, base, weights)
            n += 1
        return n

    runners = algo.env_runner_group
    if runners is None:
        raise RuntimeError("the algorithm has no env runners to send the snapshots to")
    runners.foreach_env_runner(update, local_env_runner=True)


# ---------------------------------------------------------------------------- evaluation
def run_eval(algo: Algorithm, cfg: RLlibTrainConfig, timesteps: int) -> dict[str, Any]:
    """``eval_episodes`` matches of the current modules against ``eval_opponent``
    (sides swap), played in the driver."""
    mids = module_ids(cfg)

    def learner(env: Any, side: str) -> RLlibTeamPolicy:
        mid = side if side in mids else mids[0]
        module = torch_module(algo.get_module(mid), f"the learner's module {mid!r}")
        return RLlibTeamPolicy(
            env, side, module=module, prior=cfg.prior, name="learner"
        )

    overrides = dict(cfg.env)
    if cfg.eval_max_cycles:
        overrides["max_cycles"] = cfg.eval_max_cycles
    s = evaluate(
        learner,
        cfg.eval_opponent,
        cfg.scenario,
        cfg.eval_episodes,
        seed=10_000 + cfg.seed,
        a_name="learner",
        b_name=cfg.eval_opponent,
        **overrides,
    )
    return {
        "timesteps": int(timesteps),
        "win_rate": s.win_rate,
        "goal_diff": s.goal_diff_mean,
        "goal_diff_ci95": list(s.goal_diff_ci95),
        "wdl": [s.wins, s.draws, s.losses],
        "opponent": cfg.eval_opponent,
    }


def _total(x: Any) -> int:
    """A count of RLlib's results: a number, or a dict of them (per agent); a metric
    with no values in this iteration (NaN, as after a restore) counts 0."""
    if isinstance(x, dict):
        return sum(_total(v) for v in x.values())
    return 0 if x is None or math.isnan(float(x)) else int(x)


def iteration_row(result: dict[str, Any], cfg: RLlibTrainConfig) -> dict[str, Any]:
    """The ``train.jsonl`` line of one iteration (``agent_steps``, ``env_steps``: those
    sampled in this iteration; the caller adds the running ``timesteps``)."""
    er = result.get(ENV_RUNNER_RESULTS, {})
    team = er.get("team", {})
    n = _total(team.get("episodes"))
    row: dict[str, Any] = {
        "iteration": int(result.get("training_iteration", 0)),
        "agent_steps": _total(er.get(NUM_AGENT_STEPS_SAMPLED)),
        "env_steps": _total(er.get(NUM_ENV_STEPS_SAMPLED)),
        "episodes": n,
        "win_rate": _total(team.get("wins")) / n if n else None,
        "goal_diff": _total(team.get("goal_diff_sum")) / n if n else None,
        "episode_return_mean": er.get("episode_return_mean"),
        "opponents": {
            k: _total(v) for k, v in team.get("opponents", {}).items() if _total(v)
        },
    }
    learners = result.get(LEARNER_RESULTS, {})
    for mid in module_ids(cfg):
        stats = learners.get(mid, {})
        for key in ("total_loss", "policy_loss", "vf_loss", "entropy", "mean_kl_loss"):
            if key in stats:
                row[f"{mid}/{key}"] = float(stats[key])
    return row


def _next(t: int, every: int) -> int | None:
    return (t // every + 1) * every if every else None


# ---------------------------------------------------------------------------- the run
def train(
    cfg: RLlibTrainConfig,
    resume: str | None = None,
    address: str | None = None,
    progress: bool = True,
    overwrite: bool = False,
) -> Path:
    """Train (or resume) one run; returns its ``final`` (or ``interrupted``) folder."""
    cfg.check()
    run_dir = cfg.run_dir()
    if (run_dir / "config.json").exists() and not resume:
        if not overwrite:
            raise ValueError(
                f"{run_dir} already holds a run; continue it with --resume "
                f"{run_dir}/final (or a checkpoint), delete it with --overwrite, or "
                "choose another --out / --seed"
            )
        shutil.rmtree(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / "config.json").write_text(json.dumps(dataclasses.asdict(cfg), indent=2))
    torch.set_num_threads(cfg.torch_threads)
    owns_ray = start_ray(cfg, address)
    register_env(ENV_NAME, make_env)
    algo = build_config(cfg).build_algo()
    try:
        return _loop(algo, cfg, run_dir, resume, progress)
    finally:
        algo.stop()
        if owns_ray:
            ray.shutdown()


def _loop(
    algo: Algorithm,
    cfg: RLlibTrainConfig,
    run_dir: Path,
    resume: str | None,
    progress: bool,
) -> Path:
    t = 0
    if resume:
        checkpoint, meta = resolve_checkpoint(resume)
        algo.restore_from_path(str(checkpoint.resolve()))
        t = int(meta["timesteps"])
    next_eval, next_ckpt = _next(t, cfg.eval_every), _next(t, cfg.checkpoint_every)
    next_snap = _next(t, cfg.snapshot_every) if cfg.self_play else None
    snapshots = load_snapshots(run_dir, cfg) if resume and cfg.self_play else {}
    if snapshots:
        push_snapshots(algo, cfg, snapshots)
    t0 = time.perf_counter()
    try:
        while t < cfg.total_timesteps:
            result = algo.train()
            row = iteration_row(result, cfg)
            if row["agent_steps"] < 1:
                raise RuntimeError(f"iteration {row['iteration']} sampled no steps")
            t += row[
                "agent_steps"
            ]  # counted here: a resumed run goes on from its count
            row["timesteps"], row["seconds"] = t, round(time.perf_counter() - t0, 2)
            with (run_dir / "train.jsonl").open("a") as f:
                f.write(json.dumps(row) + "\n")
            if progress:
                wr = row["win_rate"]
                print(
                    f"iter {row['iteration']:>4}  timesteps {t:>9}  matches "
                    f"{row['episodes']:>3}  win rate "
                    f"{'-' if wr is None else f'{wr:.2f}'}  {row['seconds']:.0f} s",
                    file=sys.stderr,
                )
            if next_snap is not None and t >= next_snap:
                next_snap = _next(t, cfg.snapshot_every)
                name = f"snap_{t}"
                snapshots[name] = save_snapshot(
                    algo, run_dir / "snapshots" / name, cfg, t
                )
                while len(snapshots) > cfg.max_snapshots:
                    snapshots.pop(next(iter(snapshots)))
                push_snapshots(algo, cfg, snapshots)
            if next_ckpt is not None and t >= next_ckpt:
                next_ckpt = _next(t, cfg.checkpoint_every)
                save_checkpoint(algo, run_dir / "checkpoints" / f"step_{t}", cfg, t)
            if next_eval is not None and t >= next_eval:
                next_eval = _next(t, cfg.eval_every)
                ev = run_eval(algo, cfg, t)
                with (run_dir / "eval.jsonl").open("a") as f:
                    f.write(json.dumps(ev) + "\n")
    except KeyboardInterrupt:
        path = save_checkpoint(algo, run_dir / "interrupted", cfg, t)
        print(
            f"\ninterrupted at {t} timesteps; saved {path} (continue with --resume "
            f"{path})",
            file=sys.stderr,
        )
        return path
    path = save_checkpoint(algo, run_dir / "final", cfg, t)
    print(f"trained {t} timesteps in {time.perf_counter() - t0:.0f} s; saved {path}")
    return path


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="soccer train --engine rllib", description=__doc__.split("\n\n")[0]
    )
    p.add_argument(
        "--config", required=True, help="a TOML file (configs/train/rllib_*.toml)"
    )
    p.add_argument("--total-timesteps", type=int, help="override total_timesteps")
    p.add_argument("--seed", type=int, help="override seed")
    p.add_argument("--out", help="override out (the parent of the run directory)")
    p.add_argument(
        "--address", help="an existing Ray cluster (else RAY_ADDRESS, else local)"
    )
    p.add_argument("--resume", help="continue from a checkpoint folder of this run")
    p.add_argument(
        "--overwrite",
        action="store_true",
        help="delete an existing run folder of the same name first",
    )
    p.add_argument("--no-progress", action="store_true", help="no line per iteration")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a config field with a TOML value",
    )
    return p


def main(argv: list[str] | None = None) -> int:
    """``soccer train --engine rllib`` (module docs). Returns the exit status."""
    args = build_parser().parse_args(argv)
    try:
        cfg = RLlibTrainConfig.from_toml(args.config)
        for key in ("total_timesteps", "seed", "out"):
            if getattr(args, key) is not None:
                setattr(cfg, key, getattr(args, key))
        apply_overrides(cfg, args.set)
        path = train(
            cfg,
            resume=args.resume,
            address=args.address,
            progress=not args.no_progress,
            overwrite=args.overwrite,
        )
    except (ValueError, FileNotFoundError) as exc:
        print(f"soccer train: {exc}", file=sys.stderr)
        return 2
    return 130 if path.name == "interrupted" else 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())


__all__ = ["RLlibTrainConfig", "TeamStatsCallback", "build_config", "main", "train"]
