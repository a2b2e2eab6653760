"""ParallelEnv → SB3 ``VecEnv`` with parameter sharing (style guide §4, recipe B).

:class:`SoccerVecEnv` holds ``n_envs`` matches. Every *learning* player is one slot:
slot ``i * L + j`` is learner j of match i (L learners per match), so one SB3 policy is
shared by all of them. The other side is played by an opponent drawn from a *pool* of
policy specs (``"action_map"``, ``"chaser"``, ``"random"``, ``"sb3:PATH"``) at the start
of each episode; :meth:`SoccerVecEnv.add_opponent` grows the pool (self-play against
past snapshots). With ``learners="both"`` both sides learn (pure self-play; the
observation is in each team's own frame, so one policy plays either side).

The SB3 ``VecEnv`` contract, explicitly:

* ``reset()`` returns the observations only; infos go to ``reset_infos``.
* Auto-reset: when a match ends, every slot of it gets
  ``info["terminal_observation"]`` (its last observation) and
  ``info["TimeLimit.truncated"] = truncated and not terminated`` (so PPO bootstraps a
  timeout with ``gamma * V(terminal_obs)``), plus ``info["score"]`` (ours, theirs) and
  ``info["outcome"]`` (+1 win, 0 draw, −1 loss); the returned observation is the first
  one of the next match.
* Seeding: ``seed(s)`` (called by ``PPO(seed=s)``) or ``reset(seed=s)`` makes match i
  use seed ``s + i·L`` for its first episode; later episodes, opponent draws and the
  opponents' seeds come from a generator seeded with the same number. Same seed →
  same trajectories → (with ``PPO(seed=)``) identical weights.
* ``env_method("action_masks")`` returns one mask per slot (sb3-contrib's
  ``MaskablePPO``); ``get_attr``/``set_attr``/``env_method`` address the matches of
  the given slots.
* Worker processes: ``workers=k`` (k ≥ 1) splits the matches into k contiguous groups,
  each stepped by its own process (:mod:`training.vec_matches`), in parallel; the
  trajectories are the same as in-process (``workers=0``) for any k, since every
  match has its own seed and generator. ``opponent_worker`` (with ``workers=0``) moves
  only the opponents' decisions of that share of the matches to a worker process, where
  they run while the learner's policy does its forward pass
  (:mod:`training.opponent_host`); the trajectories are the same again.

SuperSuit (``pettingzoo_env_to_vec_env_v1`` + ``concat_vec_envs_v1``) is the documented
alternative (``docs/training.md``); this adapter avoids its seeding and truncation bugs
(style guide A12, A13, A15).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium
import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import (
    VecEnv,
    VecEnvIndices,
    VecEnvObs,
    VecEnvStepReturn,
)

from training.vec_matches import MatchGroup
from training.workers import Worker, context


class SoccerVecEnv(VecEnv):
    """Parameter-sharing vector env over soccer matches (module docs).

    Args:
        scenario: the env scenario, e.g. ``"1v1"`` or ``"3v3"``.
        n_envs: matches played side by side.
        learners: ``"left"``, ``"right"`` (that team learns) or ``"both"``.
        opponents: the opponent pool (policy specs), ignored with ``learners="both"``.
        opponent_weights: draw probabilities of the pool (default: uniform).
        prior: the action-map prior of the learners (:mod:`training.priors`).
        prior_kwargs: extra arguments of the prior.
        workers: worker processes stepping the matches (0: all in this process).
        opponent_worker: with ``workers=0``, the share of the matches (0 to 1) whose
            opponents decide in a worker process (module docs).
        start_method: multiprocessing start method of the workers (default
            ``"forkserver"`` where available, else ``"spawn"``).
        **overrides: env configuration (``max_cycles=...``, ``rewards={...}``).

    Raises:
        ValueError: a bad ``learners``, ``n_envs`` or ``workers``, an empty pool, or an
            unknown prior/policy.
    """

    def __init__(
        self,
        scenario: str = "1v1",
        n_envs: int = 1,
        *,
        learners: str = "left",
        opponents: Sequence[str] = ("action_map",),
        opponent_weights: Sequence[float] | None = None,
        prior: str = "raw",
        prior_kwargs: dict[str, Any] | None = None,
        workers: int = 0,
        opponent_worker: float = 0.0,
        start_method: str | None = None,
        **overrides: Any,
    ) -> None:
        if learners not in ("left", "right", "both"):
            raise ValueError(
                f"learners must be 'left', 'right' or 'both', got {learners!r}"
            )
        if n_envs < 1:
            raise ValueError(f"n_envs must be >= 1, got {n_envs}")
        if not isinstance(workers, int) or workers < 0:
            raise ValueError(f"workers must be an int >= 0, got {workers!r}")
        if opponent_worker and workers:
            raise ValueError(
                f"opponent_worker needs workers=0 (got workers={workers}): the match "
                "workers decide their opponents themselves"
            )
        self.scenario = scenario
        self.n_matches = n_envs
        kwargs: dict[str, Any] = dict(
            scenario=scenario,
            learners=learners,
            prior=prior,
            prior_kwargs=prior_kwargs,
            overrides=overrides,
        )
        # in-process: one group of all matches; with workers a one-match probe here
        # (spaces, checks) and the matches in the workers
        self._local = MatchGroup(
            n=n_envs if workers == 0 else 1,
            opponent_worker=opponent_worker,
            **kwargs,
        )
        self.learner_sides = self._local.sides
        self.opponent_side = self._local.opponent_side
        self.learners = self._local.learners
        self.n_learners = self._local.n_learners
        self.prior_name = prior
        p0 = self._local.priors[0][self.learner_sides[0]]
        self.maskable = p0.maskable
        self.pool: list[str] = []
        self.pool_weights: list[float] = []
        if self.opponent_side is not None:
            self._check_pool(opponents, opponent_weights)
        self.opponent_spec: list[str | None] = [None] * n_envs
        self._masks: np.ndarray | None = None
        self._actions: np.ndarray | None = None
        self._workers: list[Worker] = []
        # match i lives in group _where[i][0] at local index _where[i][1]
        self._where: list[tuple[int, int]] = [(0, i) for i in range(n_envs)]
        self._bounds = [(0, n_envs)]
        if workers:
            ctx = context(start_method)
            chunks = [
                c for c in np.array_split(np.arange(n_envs), min(workers, n_envs))
            ]
            self._bounds = [(int(c[0]), int(c[-1]) + 1) for c in chunks]
            self._where = [
                (g, i - lo)
                for g, (lo, hi) in enumerate(self._bounds)
                for i in range(lo, hi)
            ]
            try:
                for lo, hi in self._bounds:
                    self._workers.append(
                        Worker(ctx, MatchGroup, dict(n=hi - lo, **kwargs))
                    )
            except BaseException:
                self.close()
                raise
        if self.opponent_side is not None:
            self._broadcast("set_pool", self.pool, self.pool_weights)
        super().__init__(
            n_envs * self.n_learners, p0.observation_space, p0.action_space
        )

    # ------------------------------------------------------------------ the groups
    @property
    def envs(self) -> list[Any]:
        """The matches' ParallelEnvs (in-process vector envs only)."""
        if self._workers:
            raise AttributeError(
                "the envs live in the worker processes (workers > 0); use "
                "get_attr/env_method, or workers=0"
            )
        return self._local.envs

    @property
    def priors(self) -> list[dict[str, Any]]:
        """The learners' priors of every match (in-process vector envs only)."""
        if self._workers:
            raise AttributeError(
                "the priors live in the worker processes (workers > 0)"
            )
        return self._local.priors

    @property
    def workers(self) -> int:
        """The number of worker processes (0: in-process)."""
        return len(self._workers)

    @property
    def worker_pids(self) -> list[int]:
        """Process ids of the workers (for CPU accounting)."""
        return [int(w.process.pid) for w in self._workers] + self._local.opponent_pids

    def _broadcast(self, cmd: str, *args: Any) -> list[Any]:
        """Run a group method in every group (in parallel with workers)."""
        if not self._workers:
            return [getattr(self._local, cmd)(*args)]
        for w in self._workers:
            w.send(cmd, *args)
        return [w.receive() for w in self._workers]

    def _scatter(self, cmd: str, per_group: list[tuple]) -> list[Any]:
        """Run a group method with each group's own arguments."""
        if not self._workers:
            return [getattr(self._local, cmd)(*per_group[0])]
        for w, args in zip(self._workers, per_group):
            w.send(cmd, *args)
        return [w.receive() for w in self._workers]

    def _on_match(self, i: int, cmd: str, *args: Any) -> Any:
        g, j = self._where[i]
        if not self._workers:
            return getattr(self._local, cmd)(j, *args)
        return self._workers[g].call(cmd, j, *args)

    # ------------------------------------------------------------------ opponent pool
    def _check_pool(
        self, specs: Sequence[str], weights: Sequence[float] | None = None
    ) -> None:
        specs = list(specs)
        if not specs:
            raise ValueError(
                "the opponent pool is empty; give at least one policy spec"
            )
        w = list(weights) if weights is not None else [1.0] * len(specs)
        if len(w) != len(specs) or min(w) < 0 or sum(w) <= 0:
            raise ValueError(f"opponent_weights {w} do not fit the pool {specs}")
        self.pool, self.pool_weights = specs, w

    def set_opponent_pool(
        self, specs: Sequence[str], weights: Sequence[float] | None = None
    ) -> None:
        """Replace the opponent pool (takes effect at each match's next reset)."""
        self._check_pool(specs, weights)
        self._broadcast("set_pool", self.pool, self.pool_weights)

    def add_opponent(self, spec: str, weight: float = 1.0) -> None:
        """Add a policy spec (e.g. a snapshot ``"sb3:runs/x/snap_1.zip"``) to the pool."""
        self.set_opponent_pool([*self.pool, spec], [*self.pool_weights, weight])

    # ------------------------------------------------------------------ episodes
    def reset(  # type: ignore[override]
        self, seed: int | None = None, options: dict | None = None
    ) -> VecEnvObs:
        """Reset every match (``seed``: as :meth:`seed` first). Returns the observations."""
        if seed is not None:
            self.seed(seed)
        if options is not None:
            self.set_options(options)
        L = self.n_learners
        self.reset_infos = [{} for _ in range(self.num_envs)]
        per_group = [
            (
                [self._seeds[i * L] for i in range(lo, hi)],
                [self._options[i * L] for i in range(lo, hi)],
            )
            for lo, hi in self._bounds
        ]
        results = self._scatter("reset", per_group)
        self._reset_seeds()
        self._reset_options()
        obs = np.concatenate([r[0] for r in results])
        self._masks = self._join_masks([r[1] for r in results])
        self.opponent_spec = [s for r in results for s in r[2]]
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self) -> VecEnvStepReturn:
        if self._actions is None:
            raise RuntimeError("step_wait() without step_async(); call step(actions)")
        L = self.n_learners
        acts = self._actions
        results = self._scatter(
            "step", [(acts[lo * L : hi * L],) for lo, hi in self._bounds]
        )
        self._actions = None
        if len(results) == 1:
            obs, rew, done, infos, masks, specs = results[0]
        else:
            obs = np.concatenate([r[0] for r in results])
            rew = np.concatenate([r[1] for r in results])
            done = np.concatenate([r[2] for r in results])
            infos = [info for r in results for info in r[3]]
            masks = self._join_masks([r[4] for r in results])
            specs = [s for r in results for s in r[5]]
        self._masks = masks
        self.opponent_spec = list(specs)
        return obs, rew, done, infos

    @staticmethod
    def _join_masks(parts: list[np.ndarray | None]) -> np.ndarray | None:
        arrays = [p for p in parts if p is not None]
        if len(arrays) < len(parts):  # some matches mask nothing
            return None
        return arrays[0] if len(arrays) == 1 else np.concatenate(arrays)

    # ------------------------------------------------------------------ masks and attributes
    def action_masks(self) -> np.ndarray:
        """(num_envs, n) legal actions of every slot (all true for unmasked priors)."""
        if not self.maskable:
            n = (
                int(self.action_space.n)
                if isinstance(self.action_space, gymnasium.spaces.Discrete)
                else 0
            )
            return np.ones((self.num_envs, n), dtype=bool)
        if self._masks is None:
            raise RuntimeError("action_masks() before reset(); reset the env first")
        return self._masks

    def _env_indices(self, indices: VecEnvIndices) -> list[int]:
        slots = self._get_indices(indices)
        return sorted({int(k) // self.n_learners for k in slots})

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        slots = list(self._get_indices(indices))
        return [
            self._on_match(k // self.n_learners, "get_attr", attr_name) for k in slots
        ]

    def set_attr(
        self, attr_name: str, value: Any, indices: VecEnvIndices = None
    ) -> None:
        for i in self._env_indices(indices):
            self._on_match(i, "set_attr", attr_name, value)

    def env_method(
        self,
        method_name: str,
        *method_args: Any,
        indices: VecEnvIndices = None,
        **method_kwargs: Any,
    ) -> list[Any]:
        slots = list(self._get_indices(indices))
        if method_name == "action_masks":
            masks = self.action_masks()
            return [masks[k] for k in slots]
        return [
            self._on_match(
                k // self.n_learners, "call", method_name, method_args, method_kwargs
            )
            for k in slots
        ]

    def has_attr(self, attr_name: str) -> bool:
        if attr_name == "action_masks":
            return self.maskable
        return self._local.has_attr(attr_name)

    def env_is_wrapped(
        self, wrapper_class: type[gymnasium.Wrapper], indices: VecEnvIndices = None
    ) -> list[bool]:
        return [False for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [img for r in self._broadcast("render") for img in r]

    def close(self) -> None:
        for w in self._workers:
            w.close()
        self._workers = []
        self._local.close()


__all__ = ["SoccerVecEnv"]
