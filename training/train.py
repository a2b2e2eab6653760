"""``soccer train``: PPO / MaskablePPO on soccer matches, one TOML config per run.

::

    soccer train --config configs/train/1v1_raw.toml [--total-timesteps N] [--seed S]
                 [--out DIR] [--resume CHECKPOINT.zip | --overwrite] [--no-progress]
                 [--set KEY=VALUE ...]

Read top to bottom (CleanRL style): the config dataclass :class:`TrainConfig` (one
field per knob, documented), the env (:class:`training.vec_env.SoccerVecEnv`, one slot
per learning player, opponents from a pool), the algorithm (``PPO`` for ``prior="raw"``
and ``"maps_obs"``, ``MaskablePPO`` for the masked ``"options"`` and ``"grid"``), the
callbacks, and :func:`train`.

A run writes to ``OUT/NAME__sSEED/``: ``config.json`` (the resolved config),
``tb/`` (TensorBoard: SB3's ``rollout/``, ``train/``, plus ``team/`` win rate and goal
difference of the finished training episodes and ``eval/`` of the periodic matches
against ``eval_opponent``), ``train.jsonl`` (the ``team/`` figures, one line per
rollout), ``eval.jsonl`` (one line per evaluation),
``checkpoints/step_N.zip``, ``snapshots/`` (self-play), ``final.zip``, and on Ctrl-C
``interrupted.zip``. Every saved zip has a ``.json`` sidecar (algorithm, prior,
scenario), so ``soccer eval --left sb3:OUT/.../final.zip`` works. ``--resume`` continues
from a checkpoint, counting its timesteps towards ``total_timesteps``. ``--set`` overrides
any config field with a TOML value (``--set eval_every=20_000 --set 'net_arch=[64, 64]'``).

A run never writes into a run folder that already holds a run (a ``config.json``):
it stops with a one-line error unless ``--resume`` continues that run or
``--overwrite`` deletes the folder first. Bad values (``--total-timesteps 0``, ``--set
n_envs=two``, a negative learning rate, ...) stop it before anything is written, with
a one-line error naming the key (exit status 2). The console shows where the logs go
and, at each periodic evaluation, one line: steps, W/D/L and the goal difference per
match with its 95% CI (Student t) over the evaluation matches.

Imitation warm start (``bc_matches > 0``, the ``[imitation]`` table): before PPO the
policy clones the action-map team's own decisions (:mod:`training.imitation`; the
arbiter's task choice for the ``options`` prior, the command it sends for ``raw`` and
``maps_obs``), with DAgger rounds if ``bc_dagger_rounds > 0``; the run folder gets
``imitation.jsonl``, ``imitation_loss.png`` and the cloned policy ``imitation.zip``.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import json
import math
import shutil
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.vec_env import VecMonitor

from soccer_env.config import load_toml
from soccer_env.scenarios import CONFIG_DIR
from agents.stats import ci_text, mean_ci_t
from training.evaluate import evaluate
from training.imitation import BC_PRIORS, pretrain
from training.opponents import SB3TeamPolicy, load_model_meta, save_model_meta
from training.priors import PRIOR_NAMES, prior_kwargs
from training.batched_vec_env import BATCHED_MIN_ENVS, BatchedSoccerVecEnv
from training.vec_env import SoccerVecEnv

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

MASKED_PRIORS = ("options", "grid")


@dataclass
class TrainConfig:
    """One training run. TOML: the keys of every table but ``[env]`` map to these
    fields (the tables only group them); ``[env]`` is passed to the env."""

    name: str = "run"
    """run name; the run directory is ``out/NAME__sSEED``"""
    scenario: str = "1v1"
    """env scenario (``configs/scenarios``)"""
    prior: str = "raw"
    """action-map prior: raw, options, grid, maps_obs"""
    prior_maps: str = "fast"
    """the map priors' grids: fast (the reduced grids) or team (the action-map team's
    own MapConfig, its full grids); kept in every saved model's sidecar"""
    prior_goalie_hands: bool = False
    """options prior: the goalie's CatchBall option catches with the hands where the
    arbiter's Catch may run, its Dribble option is Clear (the action-map goalie's tasks);
    kept in every saved model's sidecar"""
    algo: str = ""
    """PPO or MaskablePPO; empty: MaskablePPO for options/grid, else PPO"""
    learners: str = "left"
    """left, right (that team learns, all its players share the policy) or both"""
    n_envs: int = 4
    """matches played side by side"""
    workers: int = 0
    """worker processes stepping the matches (0: in the training process)"""
    opponent_worker: float = 0.0
    """with workers = 0: the share of the matches (0 to 1) whose opponents decide in a
    worker process, while the learner's policy runs (the same trajectories; 2 cores)"""
    total_timesteps: int = 1_000_000
    """env steps of all slots together (SB3's count)"""
    seed: int = 0
    """seeds torch, numpy, the env and the opponents"""
    out: str = "runs"
    """where run directories go"""
    torch_threads: int = 1
    """torch CPU threads (1: reproducible and fast for small MLPs)"""
    env: dict[str, Any] = field(default_factory=dict)
    """env overrides (``max_cycles``, ``rewards``, server parameters, ...)"""
    # opponents
    opponents: list[str] = field(default_factory=lambda: ["action_map"])
    """opponent pool (policy specs: action_map, chaser, random, sb3:PATH)"""
    opponent_weights: list[float] = field(default_factory=list)
    """draw weights of the pool (empty: uniform)"""
    self_play: bool = False
    """add snapshots of the learner to the opponent pool"""
    snapshot_every: int = 100_000
    """timesteps between self-play snapshots"""
    max_snapshots: int = 5
    """snapshots kept in the pool (the oldest are dropped)"""
    # PPO
    learning_rate: float = 3e-4
    n_steps: int = 512
    """steps per slot per rollout"""
    batch_size: int = 256
    n_epochs: int = 5
    gamma: float = 0.99
    gae_lambda: float = 0.95
    clip_range: float = 0.2
    ent_coef: float = 0.01
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    net_arch: list[int] = field(default_factory=lambda: [128, 128])
    target_kl: float = 0.0
    """stop a PPO update's epochs once the approximate KL exceeds 1.5 × this (0: never)"""
    vf_warmup_steps: int = 0
    """critic warm-up: for the first N timesteps of PPO only the value function learns
    (the policy's layers are frozen), so a warm-started policy meets a critic fitted to
    its own behaviour before it moves (0: no warm-up)"""
    init_policy: str = ""
    """a saved model zip (e.g. a run's ``imitation.zip``) whose policy and value
    parameters start PPO instead of a fresh network; this config's PPO settings apply"""
    # evaluation and checkpoints
    eval_every: int = 50_000
    """timesteps between evaluation matches (0: never)"""
    eval_episodes: int = 4
    eval_opponent: str = "action_map"
    eval_max_cycles: int = 0
    """truncate evaluation matches (0: the scenario's max_cycles)"""
    checkpoint_every: int = 100_000
    """timesteps between checkpoints (0: never)"""
    # imitation warm start (training.imitation)
    bc_matches: int = 0
    """matches of the action-map team to clone before PPO (0: no warm start)"""
    bc_epochs: int = 10
    """cloning epochs per round"""
    bc_batch_size: int = 256
    bc_learning_rate: float = 1e-3
    bc_value: bool = True
    """also fit the value head to the demonstrations' discounted returns"""
    bc_dagger_rounds: int = 0
    """DAgger rounds after plain cloning (the cloned policy plays, the team relabels)"""
    bc_dagger_matches: int = 4
    """matches per DAgger round"""
    bc_opponents: list[str] = field(default_factory=list)
    """opponents of the demonstration matches (empty: ``opponents`` without sb3: specs)"""
    bc_max_cycles: int = 0
    """truncate demonstration matches (0: the scenario's max_cycles)"""
    bc_temperature: float = 1.0
    """after cloning (or loading ``init_policy``) divide the action logits by this
    (> 1: a softer, more exploring policy; the most likely action stays the same)"""

    @classmethod
    def from_toml(cls, path: str | Path) -> TrainConfig:
        """Read a config; unknown keys are an error that lists the known ones."""
        path = Path(path)
        if not path.is_file() and path.suffix != ".toml":  # a name in configs/train
            path = CONFIG_DIR / "train" / f"{path}.toml"
        if not path.is_file():
            raise ValueError(
                f"config {str(path)!r} does not exist (see configs/train/)"
            )
        data = load_toml(path)
        flat: dict[str, Any] = {}
        for key, value in data.items():
            if isinstance(value, dict) and key != "env":
                flat.update(value)
            else:
                flat[key] = value
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(flat) - known)
        if unknown:
            raise ValueError(f"{path}: unknown keys {unknown}; known: {sorted(known)}")
        cfg = cls(**flat)
        cfg.check()
        return cfg

    def check(self) -> None:
        """Raise ``ValueError`` for values that cannot work, saying what to use."""
        check_types(self)
        for key in POSITIVE:
            if getattr(self, key) <= 0:
                raise ValueError(f"{key} = {getattr(self, key)!r}: must be > 0")
        for key in NON_NEGATIVE:
            if getattr(self, key) < 0:
                raise ValueError(f"{key} = {getattr(self, key)!r}: must be >= 0")
        for key in ("gamma", "gae_lambda"):
            if not 0.0 < getattr(self, key) <= 1.0:
                raise ValueError(f"{key} = {getattr(self, key)!r}: must be in (0, 1]")
        if self.learners not in ("left", "right", "both"):
            raise ValueError(f"learners = {self.learners!r}: use left, right or both")
        if self.opponent_weights and len(self.opponent_weights) != len(self.opponents):
            raise ValueError(
                f"opponent_weights = {self.opponent_weights}: one weight per opponent "
                f"({len(self.opponents)}: {self.opponents}), or leave it empty"
            )
        if self.bc_matches and self.prior not in BC_PRIORS:
            raise ValueError(
                f"bc_matches = {self.bc_matches}: imitation labels exist for priors "
                f"{list(BC_PRIORS)}, not {self.prior!r}; set bc_matches = 0"
            )
        if self.prior not in PRIOR_NAMES:
            raise ValueError(f"prior {self.prior!r}: use one of {list(PRIOR_NAMES)}")
        self.prior_kwargs()  # prior_maps, prior_goalie_hands: a one-line error
        if self.algo not in ("", "PPO", "MaskablePPO"):
            raise ValueError(
                f"algo {self.algo!r}: use PPO or MaskablePPO (or leave it empty)"
            )
        if self.resolved_algo == "MaskablePPO" and self.prior not in MASKED_PRIORS:
            raise ValueError(
                f"MaskablePPO needs a masked prior {MASKED_PRIORS}, got {self.prior!r}"
            )
        if self.init_policy and self.bc_matches:
            raise ValueError(
                f"init_policy = {self.init_policy!r} and bc_matches = {self.bc_matches}: "
                "start from one of them (set bc_matches = 0 or init_policy = '')"
            )
        if self.init_policy and not Path(self.init_policy).is_file():
            raise ValueError(f"init_policy = {self.init_policy!r}: no such model zip")
        if not 0.0 <= self.opponent_worker <= 1.0:
            raise ValueError(
                f"opponent_worker = {self.opponent_worker!r}: must be in [0, 1] (the "
                "share of the matches whose opponents decide in a worker process)"
            )
        if self.opponent_worker and self.workers:
            raise ValueError(
                f"opponent_worker = {self.opponent_worker} needs workers = 0 (got "
                f"{self.workers}): the match workers decide their opponents themselves"
            )
        if self.self_play and self.learners == "both":
            raise ValueError(
                "self_play snapshots need one learning side (learners = 'left')"
            )

    def prior_kwargs(self) -> dict[str, Any]:
        """The prior's settings (``prior_maps``, ``prior_goalie_hands``) as keyword
        arguments of :func:`training.priors.make_prior`."""
        return prior_kwargs(self.prior, self.prior_maps, self.prior_goalie_hands)

    @property
    def resolved_algo(self) -> str:
        return self.algo or ("MaskablePPO" if self.prior in MASKED_PRIORS else "PPO")

    def run_dir(self) -> Path:
        return Path(self.out) / f"{self.name}__s{self.seed}"

    def ppo_kwargs(self) -> dict[str, Any]:
        """The PPO settings of this run as keyword arguments of SB3's ``PPO`` /
        sb3-contrib's ``MaskablePPO`` (the policy, env and logging aside)."""
        return {
            "learning_rate": self.learning_rate,
            "n_steps": self.n_steps,
            "batch_size": self.batch_size,
            "n_epochs": self.n_epochs,
            "gamma": self.gamma,
            "gae_lambda": self.gae_lambda,
            "clip_range": self.clip_range,
            "ent_coef": self.ent_coef,
            "vf_coef": self.vf_coef,
            "max_grad_norm": self.max_grad_norm,
            "target_kl": self.target_kl or None,
            "policy_kwargs": {"net_arch": list(self.net_arch)},
            "seed": self.seed,
            "device": "cpu",
        }


POSITIVE = ("total_timesteps", "n_envs", "n_steps", "batch_size", "n_epochs",
            "learning_rate", "eval_episodes", "torch_threads", "max_snapshots",
            "snapshot_every", "bc_epochs", "bc_batch_size", "bc_learning_rate",
            "bc_dagger_matches", "bc_temperature")  # fmt: skip
NON_NEGATIVE = ("eval_every", "checkpoint_every", "eval_max_cycles", "clip_range",
                "ent_coef", "vf_coef", "max_grad_norm", "bc_matches", "bc_dagger_rounds",
                "bc_max_cycles", "target_kl", "vf_warmup_steps")  # fmt: skip


def _type_ok(value: Any, default: Any) -> bool:
    if isinstance(default, bool):
        return isinstance(value, bool)
    if isinstance(default, int):
        return isinstance(value, int) and not isinstance(value, bool)
    if isinstance(default, float):
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    return isinstance(value, type(default))


def check_types(cfg: Any) -> None:
    """Every field has the type of its default (an int is a fine float); a
    ``ValueError`` names the first field that does not, and what it should be."""
    for f in dataclasses.fields(cfg):
        factory: Any = f.default_factory
        default = f.default if f.default is not dataclasses.MISSING else factory()
        value = getattr(cfg, f.name)
        if not _type_ok(value, default):
            want = {
                bool: "true or false",
                int: "an integer",
                float: "a number",
                str: "a string",
                list: "a list",
                dict: "a table",
            }[type(default)]
            raise ValueError(f"{f.name} = {value!r}: must be {want}")
        if isinstance(default, float) and not math.isfinite(float(value)):
            raise ValueError(f"{f.name} = {value!r}: must be a finite number")
    for key in ("opponents", "bc_opponents"):
        bad = [x for x in getattr(cfg, key) if not isinstance(x, str) or not x]
        if bad:
            raise ValueError(
                f"{key} = {getattr(cfg, key)!r}: must be a list of policy specs"
            )
    if not all(
        isinstance(x, int) and not isinstance(x, bool) and x > 0 for x in cfg.net_arch
    ):
        raise ValueError(
            f"net_arch = {cfg.net_arch!r}: must be a list of layer widths > 0"
        )


def algo_class(name: str) -> Any:
    """SB3's ``PPO`` or sb3-contrib's ``MaskablePPO``: the same constructor and
    ``load`` (typed ``Any``: MaskablePPO is no subclass of PPO)."""
    if name == "MaskablePPO":
        from sb3_contrib import MaskablePPO

        return MaskablePPO
    return PPO


def make_vec_env(cfg: TrainConfig) -> VecMonitor:
    """The training env under SB3's ``VecMonitor``: ``SoccerVecEnv``, or for
    ``n_envs >= BATCHED_MIN_ENVS`` with the raw prior and no workers
    ``BatchedSoccerVecEnv`` (the same trajectories, on the batched env) where the
    batched env runs the configuration."""
    if cfg.n_envs >= BATCHED_MIN_ENVS and cfg.prior == "raw" and cfg.workers == 0:
        try:
            return VecMonitor(
                BatchedSoccerVecEnv(
                    cfg.scenario,
                    cfg.n_envs,
                    learners=cfg.learners,
                    opponents=cfg.opponents,
                    opponent_weights=cfg.opponent_weights or None,
                    opponent_worker=cfg.opponent_worker,
                    **cfg.env,
                )
            )
        except ValueError:  # not batched (pymunk, see, wind) or a bad value: said below
            pass
    venv = SoccerVecEnv(
        cfg.scenario,
        cfg.n_envs,
        learners=cfg.learners,
        opponents=cfg.opponents,
        opponent_weights=cfg.opponent_weights or None,
        prior=cfg.prior,
        prior_kwargs=cfg.prior_kwargs(),
        workers=cfg.workers,
        opponent_worker=cfg.opponent_worker,
        **cfg.env,
    )
    return VecMonitor(venv)


def save(model: Any, path: Path, cfg: TrainConfig) -> Path:
    """Save a model zip and its sidecar (so ``sb3:PATH`` can load and play it)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    model.save(path)
    zip_path = path if path.suffix == ".zip" else path.with_suffix(".zip")
    save_model_meta(
        zip_path,
        algo=cfg.resolved_algo,
        prior=cfg.prior,
        prior_maps=cfg.prior_maps,
        prior_goalie_hands=cfg.prior_goalie_hands,
        scenario=cfg.scenario,
        timesteps=int(model.num_timesteps),
        seed=cfg.seed,
        name=cfg.name,
    )
    return zip_path


# ---------------------------------------------------------------------------- callbacks
class TeamStatsCallback(BaseCallback):
    """Logs ``team/win_rate``, ``team/goal_diff`` of the training episodes that ended
    in each rollout (one entry per match, from the first learning slot)."""

    def __init__(self, n_learners: int, path: Path | None = None) -> None:
        super().__init__()
        self.n_learners = n_learners
        self.path = path
        self._outcomes: list[int] = []
        self._gd: list[int] = []

    def _on_step(self) -> bool:
        for k, info in enumerate(self.locals.get("infos", [])):
            if k % self.n_learners == 0 and "outcome" in info:
                self._outcomes.append(info["outcome"])
                self._gd.append(info["score"][0] - info["score"][1])
        return True

    def _on_rollout_end(self) -> None:
        if self._outcomes:
            row = {
                "timesteps": int(self.num_timesteps),
                "win_rate": float(np.mean(np.array(self._outcomes) > 0)),
                "goal_diff": float(np.mean(self._gd)),
                "episodes": len(self._outcomes),
            }
            for key in ("win_rate", "goal_diff", "episodes"):
                self.logger.record(f"team/{key}", row[key])
            if self.path is not None:
                with self.path.open("a") as f:
                    f.write(json.dumps(row) + "\n")
            self._outcomes, self._gd = [], []


class MatchEvalCallback(BaseCallback):
    """Every ``every`` timesteps: ``episodes`` matches of the current policy against
    ``cfg.eval_opponent`` (sides swap), logged to ``eval/`` and ``eval.jsonl``."""

    def __init__(self, cfg: TrainConfig, run_dir: Path) -> None:
        super().__init__()
        self.cfg = cfg
        self.path = run_dir / "eval.jsonl"
        self._next = cfg.eval_every

    def _init_callback(self) -> None:
        # the model's count: a resumed run continues from its checkpoint's timesteps
        t = self.model.num_timesteps
        self._next = (t // self.cfg.eval_every + 1) * self.cfg.eval_every

    def _on_step(self) -> bool:
        if self.num_timesteps >= self._next:
            every = self.cfg.eval_every
            self._next = (self.num_timesteps // every + 1) * every
            self.run_eval()
        return True

    def run_eval(self) -> dict[str, Any]:
        cfg = self.cfg
        model = self.model

        def learner(env: Any, side: str) -> SB3TeamPolicy:
            return SB3TeamPolicy(
                env,
                side,
                "current",
                model=model,
                prior=cfg.prior,
                prior_maps=cfg.prior_maps,
                prior_goalie_hands=cfg.prior_goalie_hands,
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
        gd = [m["goals_for"] - m["goals_against"] for m in s.matches]
        _, ci = mean_ci_t(gd)
        self.logger.record("eval/win_rate", s.win_rate)
        self.logger.record("eval/goal_diff", s.goal_diff_mean)
        self.logger.record("eval/goals_for", s.goals_for / s.episodes)
        self.logger.record("eval/goals_against", s.goals_against / s.episodes)
        row = {
            "timesteps": int(self.num_timesteps),
            "win_rate": s.win_rate,
            "goal_diff": s.goal_diff_mean,
            "goal_diff_ci95": list(ci),
            "wdl": [s.wins, s.draws, s.losses],
            "episodes": s.episodes,
            "opponent": cfg.eval_opponent,
        }
        with self.path.open("a") as f:
            f.write(json.dumps(row) + "\n")
        print(eval_line(row), flush=True)
        return row


def eval_line(row: dict[str, Any]) -> str:
    """The console line of one periodic evaluation."""
    w, d, l = row["wdl"]
    return (
        f"eval @ {row['timesteps']:,} steps vs {row['opponent']}: W/D/L {w}/{d}/{l}, "
        f"goal difference {row['goal_diff']:+.2f} per match, 95% CI "
        f"{ci_text(row['goal_diff_ci95'])} "
        f"({row.get('episodes', w + d + l)} matches)"
    )


class CheckpointAndSnapshotCallback(BaseCallback):
    """Checkpoints (with sidecars) every ``checkpoint_every`` timesteps and, for
    self-play, snapshots added to the opponent pool every ``snapshot_every``."""

    def __init__(self, cfg: TrainConfig, run_dir: Path, venv: SoccerVecEnv) -> None:
        super().__init__()
        self.cfg, self.run_dir, self.venv = cfg, run_dir, venv
        self.snapshots: list[str] = []

    def _init_callback(self) -> None:
        c, t = self.cfg, self.model.num_timesteps
        self._next_ckpt = (
            (t // c.checkpoint_every + 1) * c.checkpoint_every
            if c.checkpoint_every
            else None
        )
        self._next_snap = (
            (t // c.snapshot_every + 1) * c.snapshot_every if c.self_play else None
        )

    def _on_step(self) -> bool:
        t = self.num_timesteps
        if self._next_ckpt is not None and t >= self._next_ckpt:
            self._next_ckpt += self.cfg.checkpoint_every
            save(self.model, self.run_dir / "checkpoints" / f"step_{t}.zip", self.cfg)
        if self._next_snap is not None and t >= self._next_snap:
            self._next_snap += self.cfg.snapshot_every
            path = save(
                self.model, self.run_dir / "snapshots" / f"snap_{t}.zip", self.cfg
            )
            self.snapshots = [*self.snapshots, f"sb3:{path}"][-self.cfg.max_snapshots :]
            base = list(self.cfg.opponents)
            w = list(self.cfg.opponent_weights or [1.0] * len(base)) + [1.0] * len(
                self.snapshots
            )
            self.venv.set_opponent_pool(base + self.snapshots, w)
            self.logger.record("self_play/pool_size", len(base) + len(self.snapshots))
        return True


def policy_parameters(policy: Any) -> list[torch.nn.Parameter]:
    """The parameters of the actor (policy layers, action head, ``log_std``), not
    the critic's; the features extractor counts as the actor's only when it is not
    shared with the critic."""
    params = [
        *policy.mlp_extractor.policy_net.parameters(),
        *policy.action_net.parameters(),
    ]
    if isinstance(getattr(policy, "log_std", None), torch.nn.Parameter):
        params.append(policy.log_std)
    if not policy.share_features_extractor:
        params.extend(policy.pi_features_extractor.parameters())
    return params


class CriticWarmupCallback(BaseCallback):
    """Critic warm-up: the actor's parameters are frozen (``requires_grad = False``)
    until ``steps`` timesteps are collected, so PPO's first updates fit only the value
    function to the (warm-started) policy's own returns; the update after the rollout
    that reaches ``steps`` trains both. Logs ``train/critic_warmup`` (1 while frozen)."""

    def __init__(self, steps: int) -> None:
        super().__init__()
        self.steps = steps
        self.frozen = False

    def _set(self, frozen: bool) -> None:
        for p in policy_parameters(self.model.policy):
            p.requires_grad_(not frozen)
        self.frozen = frozen

    def _on_training_start(self) -> None:
        self._set(self.model.num_timesteps < self.steps)

    def _on_rollout_end(self) -> None:  # before the update of this rollout
        if self.frozen and self.num_timesteps >= self.steps:
            self._set(False)
        self.logger.record("train/critic_warmup", int(self.frozen))

    def _on_training_end(self) -> None:
        self._set(False)

    def _on_step(self) -> bool:
        return True


def load_policy(model: Any, path: str) -> None:
    """Copy the policy (actor and critic) parameters of the model zip at ``path`` into
    ``model``; a ``ValueError`` says when its spaces or layers do not fit."""
    from sb3_contrib import MaskablePPO

    meta = load_model_meta(path) or {}
    name = meta.get("algo") or type(model).__name__
    order: list[Any] = (
        [MaskablePPO, PPO] if name == "MaskablePPO" else [PPO, MaskablePPO]
    )
    try:
        src = order[0].load(path, device="cpu")
    except ValueError:  # a zip without a sidecar, saved by the other algorithm
        src = order[1].load(path, device="cpu")
    if (src.observation_space.shape, src.action_space) != (
        model.observation_space.shape,
        model.action_space,
    ):
        raise ValueError(
            f"init_policy = {path!r}: its spaces ({src.observation_space.shape}, "
            f"{src.action_space}) differ from the run's ({model.observation_space.shape}, "
            f"{model.action_space}); use a model of the same scenario and prior"
        )
    try:
        model.policy.load_state_dict(src.policy.state_dict())
    except RuntimeError as exc:
        raise ValueError(
            f"init_policy = {path!r}: its layers do not fit this config's net_arch "
            f"{model.policy.net_arch} ({str(exc).splitlines()[0]})"
        ) from None


def temper(policy: Any, temperature: float) -> None:
    """Soften the policy by ``temperature``: categorical logits divided by it (the
    action head's weights and bias), a Gaussian's standard deviation multiplied by it."""
    with torch.no_grad():
        if isinstance(getattr(policy, "log_std", None), torch.nn.Parameter):
            policy.log_std.add_(math.log(temperature))
        else:
            policy.action_net.weight.div_(temperature)
            policy.action_net.bias.div_(temperature)


# ---------------------------------------------------------------------------- the run
def prepare_run_dir(cfg: TrainConfig, resume: str | None, overwrite: bool) -> Path:
    """The run folder, refusing to write into an existing run (module docs)."""
    if resume and overwrite:
        raise ValueError("--resume and --overwrite exclude each other: pick one")
    run_dir = cfg.run_dir()
    if (run_dir / "config.json").exists():
        if overwrite:
            shutil.rmtree(run_dir)
        elif not resume:
            raise ValueError(
                f"run folder {run_dir} already holds a run; continue it with --resume "
                f"{run_dir / 'final.zip'} (or a checkpoint), replace it with --overwrite, "
                "or pick another --out, --seed or name"
            )
    run_dir.mkdir(parents=True, exist_ok=True)
    return run_dir


def train(
    cfg: TrainConfig,
    resume: str | None = None,
    progress_bar: bool = True,
    overwrite: bool = False,
) -> Path:
    """Train (or resume) one run; returns the path of the final (or interrupted) model."""
    cfg.check()
    if resume and not Path(resume).is_file():
        raise FileNotFoundError(f"--resume {resume}: no such checkpoint zip")
    run_dir = prepare_run_dir(cfg, resume, overwrite)
    (run_dir / "config.json").write_text(json.dumps(dataclasses.asdict(cfg), indent=2))
    print(
        f"soccer train: run folder {run_dir} (config.json, train.jsonl, eval.jsonl, "
        f"checkpoints/; TensorBoard: tensorboard --logdir {run_dir / 'tb'})",
        flush=True,
    )

    # TRY NOT TO MODIFY: seeding (PPO(seed=) seeds random, numpy, torch and the env)
    torch.set_num_threads(cfg.torch_threads)
    torch.backends.cudnn.deterministic = True

    venv = make_vec_env(cfg)
    Algo = algo_class(cfg.resolved_algo)
    if resume:
        meta = load_model_meta(resume)
        if meta and (meta.get("prior"), meta.get("algo")) != (
            cfg.prior,
            cfg.resolved_algo,
        ):
            raise ValueError(
                f"{resume} was trained with prior {meta.get('prior')!r} / "
                f"{meta.get('algo')}, the config says {cfg.prior!r} / "
                f"{cfg.resolved_algo}; resume with the run's own config"
            )
        for key, default in (("prior_maps", "fast"), ("prior_goalie_hands", False)):
            if meta and meta.get(key, default) != getattr(cfg, key):
                raise ValueError(
                    f"{resume} was trained with {key} = {meta.get(key, default)!r}, "
                    f"the config says {getattr(cfg, key)!r}; resume with the run's own "
                    "config"
                )
        model = Algo.load(
            resume, env=venv, device="cpu", tensorboard_log=str(run_dir / "tb")
        )
        model.set_random_seed(cfg.seed)
        reset = False
    else:
        model = Algo(
            "MlpPolicy",
            venv,
            **cfg.ppo_kwargs(),
            tensorboard_log=str(run_dir / "tb"),
            verbose=0,
        )
        reset = True
        if cfg.bc_matches:
            t_bc = time.perf_counter()
            res = pretrain(model, cfg, run_dir, progress=progress_bar)
            path = save(model, run_dir / "imitation.zip", cfg)
            fit = (
                f"held-out accuracy {res['holdout_accuracy']:.2f}"
                if "holdout_accuracy" in res
                else f"held-out NLL {res.get('holdout_nll', float('nan')):.3f}"
            )
            print(
                f"imitation: {res['states']:,} states ({res['label_fallbacks']:,} labels "
                f"the prior's mask forbids, taken as TurntoBall), {fit}, "
                f"{time.perf_counter() - t_bc:.0f} s; saved {path} "
                f"(loss curve {run_dir / 'imitation_loss.png'})",
                flush=True,
            )
        if cfg.init_policy:
            load_policy(model, cfg.init_policy)
            print(f"policy and value parameters from {cfg.init_policy}", flush=True)
        if cfg.bc_temperature != 1.0:
            temper(model.policy, cfg.bc_temperature)
    inner: SoccerVecEnv = venv.venv  # type: ignore[assignment]
    callbacks: list[BaseCallback] = [
        TeamStatsCallback(inner.n_learners, run_dir / "train.jsonl"),
        CheckpointAndSnapshotCallback(cfg, run_dir, inner),
    ]
    if cfg.vf_warmup_steps:
        callbacks.append(CriticWarmupCallback(cfg.vf_warmup_steps))
    if cfg.eval_every:
        callbacks.append(MatchEvalCallback(cfg, run_dir))
    if progress_bar and not all(importlib.util.find_spec(m) for m in ("tqdm", "rich")):
        print(
            "soccer train: the progress bar needs tqdm and rich "
            "(pip install tqdm rich); training without it",
            file=sys.stderr,
        )
        progress_bar = False
    remaining = max(0, cfg.total_timesteps - (0 if reset else int(model.num_timesteps)))
    t0 = time.perf_counter()
    try:
        model.learn(
            remaining,
            callback=CallbackList(callbacks),
            progress_bar=progress_bar,
            reset_num_timesteps=reset,
            tb_log_name="ppo",
        )
    except KeyboardInterrupt:
        path = save(model, run_dir / "interrupted.zip", cfg)
        print(
            f"\ninterrupted at {model.num_timesteps} timesteps; saved {path} "
            f"(continue with --resume {path})",
            file=sys.stderr,
        )
        venv.close()
        return path
    path = save(model, run_dir / "final.zip", cfg)
    print(
        f"trained {model.num_timesteps} timesteps in {time.perf_counter() - t0:.0f} s; "
        f"saved {path}"
    )
    venv.close()
    return path


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="soccer train", description=__doc__.split("\n\n")[0]
    )
    p.add_argument("--config", required=True, help="a TOML file (configs/train/*.toml)")
    p.add_argument(
        "--engine",
        choices=("sb3", "rllib"),
        default="sb3",
        help="sb3 (default) or rllib: Ray RLlib with configs/train/rllib_*.toml",
    )
    p.add_argument("--total-timesteps", type=int, help="override total_timesteps")
    p.add_argument("--seed", type=int, help="override seed")
    p.add_argument("--out", help="override out (the parent of the run directory)")
    p.add_argument("--resume", help="continue from a checkpoint zip")
    p.add_argument(
        "--overwrite", action="store_true", help="delete an existing run folder first"
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a config field with a TOML value, e.g. --set eval_every=20_000",
    )
    return p


def apply_overrides(cfg: TrainConfig, items: list[str]) -> TrainConfig:
    """Apply ``KEY=VALUE`` overrides (VALUE in TOML syntax; a bare word is a string);
    a ``ValueError`` names the key whose value does not fit."""
    known = {f.name for f in dataclasses.fields(TrainConfig)}
    for item in items:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or key not in known:
            raise ValueError(
                f"--set {item!r}: use KEY=VALUE with KEY one of {sorted(known)}"
            )
        try:
            value = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            value = text.strip()
        setattr(cfg, key, value)
        try:
            check_types(cfg)
        except ValueError as exc:
            raise ValueError(f"--set {key}: {exc}") from None
    cfg.check()
    return cfg


def load_config(args: argparse.Namespace) -> TrainConfig:
    """The run's config: the TOML file, then the flags, then ``--set`` (checked)."""
    cfg = TrainConfig.from_toml(args.config)
    for key in ("total_timesteps", "seed", "out"):
        if getattr(args, key) is not None:
            setattr(cfg, key, getattr(args, key))
    return apply_overrides(cfg, args.set)


def main(argv: list[str] | None = None) -> int:
    """``soccer train`` (module docs). Returns the exit status (130 after Ctrl-C)."""
    engine = argparse.ArgumentParser(add_help=False)
    engine.add_argument("--engine", choices=("sb3", "rllib"), default="sb3")
    chosen, argv = engine.parse_known_args(argv)
    if chosen.engine == "rllib":  # Ray RLlib (docs/training.md): its own parser
        from training.rllib_train import main as rllib_main

        return rllib_main(argv)
    args = build_parser().parse_args(argv)
    try:
        cfg = load_config(args)
        path = train(
            cfg,
            resume=args.resume,
            progress_bar=not args.no_progress,
            overwrite=args.overwrite,
        )
    except (ValueError, FileNotFoundError) as exc:
        print(f"soccer train: {exc}", file=sys.stderr)
        return 2
    return 130 if path.stem == "interrupted" else 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())


__all__ = [
    "TrainConfig",
    "apply_overrides",
    "check_types",
    "eval_line",
    "load_config",
    "main",
    "make_vec_env",
    "prepare_run_dir",
    "save",
    "train",
]
