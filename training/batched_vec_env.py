"""SB3 ``VecEnv`` over the batched soccer env (:func:`soccer_env.vector_env`).

:class:`BatchedSoccerVecEnv` is :class:`training.vec_env.SoccerVecEnv` (same slots, same
contract, same seeding) for the ``"raw"`` prior, with the matches stepped by one
``SoccerVectorEnv`` instead of one ``parallel_env`` each: slot ``i * L + j`` is learner
j of match i; the other side is an opponent drawn from the pool for each episode, and
every match's opponent decides in one call (``agents.action_map.decide_many`` batches
the action-map teams of all matches; with ``opponent_worker`` > 0 that share of the
matches in a worker process, while the learner's policy runs:
:mod:`training.opponent_host`). Given the same seed, scenario, pool and actions,
its observations, rewards, dones and infos are exactly ``SoccerVecEnv``'s
(``tests/test_vector_env_sb3.py``): match i's first episode is seeded ``s + i·L``, later
episodes and opponent draws come from a generator seeded with that number.

SB3 contract (as ``SoccerVecEnv``): ``reset()`` returns the observations; when a match
ends every slot of it gets ``terminal_observation``, ``TimeLimit.truncated`` (truncated
and not terminated), ``score`` (ours, theirs), ``outcome`` and ``opponent``; the
returned observation is the next episode's first.

Limits: the ``"raw"`` prior only (the others keep per-match map state: use
``SoccerVecEnv``), in this process (no workers), and the batched env's own limits
(``collision_model="rcss"``, ``obs_kind="full"``, no wind).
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

from soccer_env.vector_env import vector_env
from training.opponent_host import make_opponents

#: ``soccer train`` uses this env when ``n_envs`` is at least this (and the prior is raw
#: and there are no workers). Env steps per CPU second of the two vec envs against a
#: random opponent (so that the env's cost shows; 1v1, load 3.6-4.7): 2 matches about
#: alike (SoccerVecEnv 5.8k-8.2k, this one 7.6k-8.9k), 4 matches 1.4x (8.5k-9.2k v
#: 11.0k-14.6k), 8 matches 2x (5.8k-9.5k v 11.8k-21.9k)
BATCHED_MIN_ENVS = 4


class BatchedSoccerVecEnv(VecEnv):
    """Parameter-sharing SB3 vector env over one batched soccer env (module docs).

    Args:
        scenario: the env scenario.
        n_envs: matches (the batched env's ``num_envs``).
        learners: ``"left"``, ``"right"`` or ``"both"``.
        opponents: the opponent pool (policy specs), ignored with ``learners="both"``.
        opponent_weights: draw probabilities of the pool (default: uniform).
        prior: only ``"raw"``.
        opponent_worker: the share of the matches (0 to 1) whose opponents decide in
            a worker process, overlapping the learner's forward pass and this process's
            share (:func:`~training.opponent_host.make_opponents`; the same
            trajectories).
        **overrides: env configuration.

    Raises:
        ValueError: another prior, a bad ``learners`` or ``n_envs``, an empty pool, or a
            configuration the batched env does not run.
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
        opponent_worker: float = 0.0,
        **overrides: Any,
    ) -> None:
        if prior != "raw":
            raise ValueError(
                f"BatchedSoccerVecEnv runs the 'raw' prior only, got {prior!r}; use "
                "training.vec_env.SoccerVecEnv for the map priors"
            )
        if learners not in ("left", "right", "both"):
            raise ValueError(
                f"learners must be 'left', 'right' or 'both', got {learners!r}"
            )
        if isinstance(n_envs, bool) or not isinstance(n_envs, int) or n_envs < 1:
            raise ValueError(f"n_envs must be an integer >= 1, got {n_envs!r}")
        self.scenario = scenario
        self.n_matches = n_envs
        self.venv = vector_env(scenario, num_envs=n_envs, autoreset=False, **overrides)
        agents = self.venv.agents
        sides = ("left", "right") if learners == "both" else (learners,)
        self.learner_sides = sides
        self.opponent_side = (
            None if learners == "both" else ("right" if learners == "left" else "left")
        )
        self.learners = [a for a in agents if a.split("_")[0] in sides]
        if not self.learners:
            raise ValueError(
                f"scenario {scenario!r} has no {learners} players to learn"
            )
        self.n_learners = len(self.learners)
        self.prior_name = prior
        self.maskable = False
        self._agents = agents
        self._index = {a: k for k, a in enumerate(agents)}
        self._lidx = np.array([self._index[a] for a in self.learners], dtype=np.int64)
        self._left = np.array([a.startswith("left") for a in self.learners])
        self.pool: list[str] = []
        self.pool_weights: list[float] = []
        self._pool_p = np.ones(0)
        if self.opponent_side is not None:
            self.set_opponent_pool(opponents, opponent_weights)
        self.opponent_spec: list[str | None] = [None] * n_envs
        self._opponents = (
            None
            if self.opponent_side is None
            else make_opponents(
                opponent_worker,
                envs=self.venv.envs,
                side=self.opponent_side,
                agents=agents,
                scenario=scenario,
                overrides=overrides,
            )
        )
        self._rngs = [np.random.default_rng() for _ in range(n_envs)]
        obs_space, act_space = self.venv.observation_space, self.venv.action_space
        assert obs_space.shape is not None and act_space.shape is not None  # Box, MD
        self._obs = np.zeros(obs_space.shape, dtype=np.float32)
        self._actions: np.ndarray | None = None
        self._act_buf = np.zeros(act_space.shape, act_space.dtype)
        super().__init__(
            n_envs * self.n_learners,
            self.venv.single_observation_space,
            self.venv.single_action_space,
        )

    # ------------------------------------------------------------------ opponent pool
    def set_opponent_pool(
        self, specs: Sequence[str], weights: Sequence[float] | None = None
    ) -> None:
        """Replace the opponent pool (takes effect at each match's next reset)."""
        specs = list(specs)
        if not specs:
            raise ValueError(
                "the opponent pool is empty; give at least one policy spec"
            )
        w = list(weights) if weights is not None else [1.0] * len(specs)
        if len(w) != len(specs) or min(w) < 0 or sum(w) <= 0:
            raise ValueError(f"opponent_weights {w} do not fit the pool {specs}")
        self.pool, self.pool_weights = specs, w
        p = np.asarray(w, dtype=np.float64)
        self._pool_p = p / p.sum()

    def add_opponent(self, spec: str, weight: float = 1.0) -> None:
        """Add a policy spec (e.g. ``"sb3:runs/x/snap_1.zip"``) to the pool."""
        self.set_opponent_pool([*self.pool, spec], [*self.pool_weights, weight])

    @property
    def opponent_pids(self) -> list[int]:
        """Process ids of the opponents' worker (for CPU accounting; ``[]``: none)."""
        return [] if self._opponents is None else self._opponents.pids

    def _pick_opponent(self, i: int) -> None:
        if self._opponents is None:
            return
        rng = self._rngs[i]
        spec = self.pool[int(rng.choice(len(self.pool), p=self._pool_p))]
        self.opponent_spec[i] = spec
        self._opponents.pick(i, spec, int(rng.integers(0, 2**31 - 1)))

    # ------------------------------------------------------------------ episodes
    def _reset_match(self, i: int, seed: int | None, options: dict | None) -> None:
        if seed is not None:
            self._rngs[i] = np.random.default_rng(seed)
            env_seed = int(seed)
        else:
            env_seed = int(self._rngs[i].integers(0, 2**31 - 1))
        self._obs[i] = self.venv.reset_match(i, seed=env_seed, options=options or None)
        self._pick_opponent(i)

    def _learner_obs(self) -> np.ndarray:
        return self._obs[:, self._lidx].reshape(self.num_envs, -1)

    def reset(self, seed: int | None = None, options: dict | None = None) -> VecEnvObs:  # type: ignore[override]
        """Reset every match (``seed``: as :meth:`seed` first). Returns the observations."""
        if seed is not None:
            self.seed(seed)
        if options is not None:
            self.set_options(options)
        L = self.n_learners
        if not self.venv._ready:
            self.venv.reset()
        self.reset_infos = [{} for _ in range(self.num_envs)]
        for i in range(self.n_matches):
            self._reset_match(i, self._seeds[i * L], self._options[i * L])
        self._reset_seeds()
        self._reset_options()
        if self._opponents is not None:
            self._opponents.submit(self._obs)
        return self._learner_obs()

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self) -> VecEnvStepReturn:
        if self._actions is None:
            raise RuntimeError("step_wait() without step_async(); call step(actions)")
        n, L = self.n_matches, self.n_learners
        acts = self._act_buf
        acts[...] = (
            0  # agents nobody commands: the no-op (score 0 ties go to no-op, id 0)
        )
        index = self._index
        if self._opponents is not None:
            for i, decided in enumerate(self._opponents.collect()):
                for a, v in decided.items():
                    acts[i, index[a]] = v
        if self._actions is None:
            raise RuntimeError("step_wait() without step_async(actions) first")
        acts[:, self._lidx] = self._actions.reshape((n, L) + acts.shape[2:])
        self._actions = None
        obs, rew, term, trunc, info = self.venv.step(acts)
        self._obs = obs
        rewards = rew[:, self._lidx].astype(np.float32).reshape(-1)
        done = term | trunc
        dones = np.repeat(done, L)
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        if done.any():
            lobs = obs[:, self._lidx]
            for i in np.flatnonzero(done).tolist():
                left, right = (int(v) for v in info["score"][i])
                for j in range(L):
                    ours, theirs = (left, right) if self._left[j] else (right, left)
                    infos[i * L + j] = {
                        "terminal_observation": lobs[i, j].copy(),
                        "TimeLimit.truncated": bool(trunc[i] and not term[i]),
                        "score": (ours, theirs),
                        "outcome": int(np.sign(ours - theirs)),
                        "opponent": self.opponent_spec[i],
                    }
                self._reset_match(int(i), None, None)
        if self._opponents is not None:
            self._opponents.submit(self._obs)  # decided while the learner's policy runs
        return self._learner_obs(), rewards, dones, infos

    # ------------------------------------------------------------------ attributes
    def action_masks(self) -> np.ndarray:
        """(num_envs, n) all true: the raw prior masks nothing."""
        n = (
            int(self.action_space.n)
            if isinstance(self.action_space, gymnasium.spaces.Discrete)
            else 0
        )
        return np.ones((self.num_envs, n), dtype=bool)

    def _matches(self, indices: VecEnvIndices) -> list[int]:
        return [int(k) // self.n_learners for k in self._get_indices(indices)]

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        return [getattr(self.venv.envs[i], attr_name) for i in self._matches(indices)]

    def set_attr(
        self, attr_name: str, value: Any, indices: VecEnvIndices = None
    ) -> None:
        for i in sorted(set(self._matches(indices))):
            setattr(self.venv.envs[i], attr_name, value)

    def env_method(
        self,
        method_name: str,
        *method_args: Any,
        indices: VecEnvIndices = None,
        **method_kwargs: Any,
    ) -> list[Any]:
        if method_name == "action_masks":
            masks = self.action_masks()
            return [masks[k] for k in self._get_indices(indices)]
        return [
            getattr(self.venv.envs[i], method_name)(*method_args, **method_kwargs)
            for i in self._matches(indices)
        ]

    def has_attr(self, attr_name: str) -> bool:
        return hasattr(self.venv.envs[0], attr_name)

    def env_is_wrapped(
        self, wrapper_class: type[gymnasium.Wrapper], indices: VecEnvIndices = None
    ) -> list[bool]:
        return [False for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [None] * self.n_matches

    def close(self) -> None:
        if self._opponents is not None:
            self._opponents.close()
        self.venv.close()


__all__ = ["BATCHED_MIN_ENVS", "BatchedSoccerVecEnv"]
