"""The config of an RLlib run: :class:`RLlibTrainConfig`, one TOML per run.

A TOML (``configs/train/rllib_*.toml``) groups the fields in tables (``[run]``,
``[opponents]``, ``[ppo]``, ``[ray]``, ``[eval]``); every key of a table but ``[env]``
is a field below, ``[env]`` goes to the env. The names follow
:class:`training.train.TrainConfig` where the knob is the same (``total_timesteps``,
``seed``, ``out``, ``prior``, ``learners``, the opponent pool and self-play, the PPO
coefficients, evaluation and checkpoints), so ``--total-timesteps``, ``--seed``,
``--out`` and ``--set`` mean what they mean for SB3. Steps are counted as SB3 counts
them: one per learning player per cycle (RLlib's agent steps); the rollout size is RLlib's
(``train_batch_size`` agent steps per iteration, gathered by ``num_env_runners`` runners
of ``num_envs_per_env_runner`` matches each).
"""

from __future__ import annotations

import dataclasses
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from soccer_env.scenarios import CONFIG_DIR
from training.priors import PRIOR_NAMES

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


@dataclass
class RLlibTrainConfig:
    """One RLlib training run (module docs)."""

    name: str = "rllib_run"
    """run name; the run directory is ``out/NAME__sSEED``"""
    scenario: str = "3v3"
    """env scenario (``configs/scenarios``)"""
    prior: str = "raw"
    """action-map prior: raw, options, grid, maps_obs"""
    learners: str = "left"
    """left, right (that team learns, one shared module) or both (a module per side)"""
    total_timesteps: int = 1_000_000
    """agent steps of all learning players together (SB3's count)"""
    seed: int = 0
    """seeds RLlib (torch, numpy, the env runners' envs) and the opponents"""
    out: str = "runs"
    """where run directories go"""
    torch_threads: int = 1
    """torch CPU threads of the learner and of every env runner"""
    env: dict[str, Any] = field(default_factory=dict)
    """env overrides (``max_cycles``, ``rewards``, ``action_kind``, ...)"""
    # opponents
    opponents: list[str] = field(default_factory=lambda: ["action_map"])
    """opponent pool (policy specs: action_map, chaser, random, sb3:PATH, rllib:PATH)"""
    opponent_weights: list[float] = field(default_factory=list)
    """draw weights of the pool (empty: uniform)"""
    self_play: bool = False
    """add snapshots of the learner's module to the opponent pool"""
    snapshot_every: int = 100_000
    """timesteps between self-play snapshots"""
    max_snapshots: int = 5
    """snapshots kept in the pool (the oldest are dropped)"""
    # PPO
    learning_rate: float = 3e-4
    train_batch_size: int = 4096
    """agent steps per training iteration (all env runners together)"""
    minibatch_size: int = 256
    num_epochs: int = 5
    gamma: float = 0.99
    gae_lambda: float = 0.95
    clip_range: float = 0.2
    ent_coef: float = 0.01
    vf_coef: float = 0.5
    vf_clip: float = 10.0
    """RLlib's value-function loss clip (``vf_clip_param``)"""
    max_grad_norm: float = 0.5
    net_arch: list[int] = field(default_factory=lambda: [128, 128])
    # Ray
    num_env_runners: int = 2
    """remote env runners (Ray actors, one CPU each); 0: sample in the driver"""
    num_envs_per_env_runner: int = 1
    """matches each env runner steps side by side"""
    address: str = ""
    """an existing Ray cluster (``ray://...`` or ``auto``); empty: ``RAY_ADDRESS`` or
    a new local instance"""
    num_cpus: int = 0
    """CPUs of a new local instance (0: all of this machine's)"""
    object_store_mb: int = 0
    """object store of a new local instance, MiB (0: Ray's default)"""
    # evaluation and checkpoints
    eval_every: int = 50_000
    """timesteps between evaluation matches in the driver (0: never)"""
    eval_episodes: int = 4
    eval_opponent: str = "action_map"
    eval_max_cycles: int = 0
    """truncate evaluation matches (0: the scenario's max_cycles)"""
    checkpoint_every: int = 100_000
    """timesteps between checkpoints (0: never)"""

    @classmethod
    def from_toml(cls, path: str | Path) -> RLlibTrainConfig:
        """Read a config; unknown keys are an error that lists the known ones."""
        path = Path(path)
        if not path.is_file() and path.suffix != ".toml":  # a name in configs/train
            path = CONFIG_DIR / "train" / f"{path}.toml"
        if not path.is_file():
            raise ValueError(
                f"config {str(path)!r} does not exist (see configs/train/)"
            )
        with path.open("rb") as f:
            data = tomllib.load(f)
        flat: dict[str, Any] = {}
        for key, value in data.items():
            if isinstance(value, dict) and key != "env":
                flat.update(value)
            else:
                flat[key] = value
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(flat) - known)
        if unknown:
            raise ValueError(
                f"{path}: unknown keys {unknown} for --engine rllib (an SB3 config? "
                f"use configs/train/rllib_*.toml); known: {sorted(known)}"
            )
        cfg = cls(**flat)
        cfg.check()
        return cfg

    def check(self) -> None:
        """Raise ``ValueError`` for values that cannot work, saying what to use."""
        if self.prior not in PRIOR_NAMES:
            raise ValueError(f"prior {self.prior!r}: use one of {list(PRIOR_NAMES)}")
        if self.learners not in ("left", "right", "both"):
            raise ValueError(f"learners {self.learners!r}: use left, right or both")
        if self.self_play and self.learners == "both":
            raise ValueError(
                "self_play snapshots need one learning side (learners = 'left')"
            )
        positive = (
            "total_timesteps",
            "train_batch_size",
            "minibatch_size",
            "num_epochs",
            "num_envs_per_env_runner",
            "eval_episodes",
            "torch_threads",
        )
        for key in positive:
            if int(getattr(self, key)) < 1:
                raise ValueError(f"{key} must be >= 1, got {getattr(self, key)}")
        if self.minibatch_size > self.train_batch_size:
            raise ValueError(
                f"minibatch_size {self.minibatch_size} exceeds train_batch_size "
                f"{self.train_batch_size}; lower it"
            )
        for key in (
            "num_env_runners",
            "num_cpus",
            "object_store_mb",
            "eval_every",
            "checkpoint_every",
            "eval_max_cycles",
        ):
            if int(getattr(self, key)) < 0:
                raise ValueError(f"{key} must be >= 0, got {getattr(self, key)}")
        if self.self_play and self.snapshot_every < 1:
            raise ValueError("self_play needs snapshot_every >= 1")
        if not self.net_arch or min(self.net_arch) < 1:
            raise ValueError(f"net_arch must be layer sizes >= 1, got {self.net_arch}")

    def run_dir(self) -> Path:
        return Path(self.out) / f"{self.name}__s{self.seed}"

    def env_config(self) -> dict[str, Any]:
        """The ``env_config`` of :class:`training.rllib_env.SoccerMultiAgentEnv`."""
        return {
            "scenario": self.scenario,
            "learners": self.learners,
            "prior": self.prior,
            "opponents": list(self.opponents),
            "opponent_weights": list(self.opponent_weights),
            "hiddens": list(self.net_arch),
            "torch_threads": self.torch_threads,
            "env": dict(self.env),
        }


def apply_overrides(cfg: RLlibTrainConfig, items: list[str]) -> RLlibTrainConfig:
    """Apply ``KEY=VALUE`` overrides (VALUE in TOML syntax; a bare word is a string)."""
    known = {f.name for f in dataclasses.fields(RLlibTrainConfig)}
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
    cfg.check()
    return cfg


__all__ = ["RLlibTrainConfig", "apply_overrides"]
