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

import soccer_env
from training.opponents import make_team_policy
from training.priors import Prior, make_prior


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
        **overrides: env configuration (``max_cycles=...``, ``rewards={...}``).

    Raises:
        ValueError: a bad ``learners``, an empty pool, or an unknown prior/policy.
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
        **overrides: Any,
    ) -> None:
        if learners not in ("left", "right", "both"):
            raise ValueError(
                f"learners must be 'left', 'right' or 'both', got {learners!r}"
            )
        if n_envs < 1:
            raise ValueError(f"n_envs must be >= 1, got {n_envs}")
        self.scenario = scenario
        self.envs = [
            soccer_env.parallel_env(scenario, **overrides) for _ in range(n_envs)
        ]
        sides = ("left", "right") if learners == "both" else (learners,)
        self.learner_sides = sides
        self.opponent_side = (
            None if learners == "both" else ("right" if learners == "left" else "left")
        )
        e0 = self.envs[0]
        self.learners = [a for a in e0.possible_agents if a.split("_")[0] in sides]
        if not self.learners:
            raise ValueError(
                f"scenario {scenario!r} has no {learners} players to learn"
            )
        self.n_learners = len(self.learners)
        self.priors: list[dict[str, Prior]] = [
            {s: make_prior(prior, env, s, **(prior_kwargs or {})) for s in sides}
            for env in self.envs
        ]
        self.prior_name = prior
        p0 = self.priors[0][sides[0]]
        self.maskable = p0.maskable
        self.pool: list[str] = []
        self.pool_weights: list[float] = []
        if self.opponent_side is not None:
            self.set_opponent_pool(opponents, opponent_weights)
        self._policies: list[dict[str, Any]] = [{} for _ in range(n_envs)]
        self.opponent: list[Any] = [None] * n_envs
        self.opponent_spec: list[str | None] = [None] * n_envs
        self._rngs = [np.random.default_rng() for _ in range(n_envs)]
        self._obs: list[dict[str, np.ndarray]] = [{} for _ in range(n_envs)]
        self._actions: np.ndarray | None = None
        super().__init__(
            n_envs * self.n_learners, p0.observation_space, p0.action_space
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

    def add_opponent(self, spec: str, weight: float = 1.0) -> None:
        """Add a policy spec (e.g. a snapshot ``"sb3:runs/x/snap_1.zip"``) to the pool."""
        self.set_opponent_pool([*self.pool, spec], [*self.pool_weights, weight])

    def _pick_opponent(self, i: int) -> None:
        if self.opponent_side is None:
            return
        rng = self._rngs[i]
        p = np.asarray(self.pool_weights, dtype=np.float64)
        spec = self.pool[int(rng.choice(len(self.pool), p=p / p.sum()))]
        cache = self._policies[i]
        if spec not in cache:
            cache[spec] = make_team_policy(
                spec, env=self.envs[i], side=self.opponent_side
            )
        self.opponent[i] = cache[spec]
        self.opponent_spec[i] = spec
        self.opponent[i].reset(int(rng.integers(0, 2**31 - 1)))

    # ------------------------------------------------------------------ episodes
    def _reset_env(self, i: int, seed: int | None) -> dict[str, np.ndarray]:
        if seed is not None:
            self._rngs[i] = np.random.default_rng(seed)
            env_seed = int(seed)
        else:
            env_seed = int(self._rngs[i].integers(0, 2**31 - 1))
        obs, _ = self.envs[i].reset(
            seed=env_seed, options=self._options[i * self.n_learners] or None
        )
        self._pick_opponent(i)
        for pr in self.priors[i].values():
            pr.reset()
            pr.begin(obs)
        self._obs[i] = obs
        return obs

    def _observe(self, i: int, obs: dict[str, np.ndarray]) -> np.ndarray:
        pri = self.priors[i]
        return np.stack(
            [pri[a.split("_")[0]].observe(a, obs[a]) for a in self.learners]
        )

    def reset(  # type: ignore[override]
        self, seed: int | None = None, options: dict | None = None
    ) -> VecEnvObs:
        """Reset every match (``seed``: as :meth:`seed` first). Returns the observations."""
        if seed is not None:
            self.seed(seed)
        if options is not None:
            self.set_options(options)
        out = []
        self.reset_infos = [{} for _ in range(self.num_envs)]
        for i in range(len(self.envs)):
            obs = self._reset_env(i, self._seeds[i * self.n_learners])
            out.append(self._observe(i, obs))
        self._reset_seeds()
        self._reset_options()
        return np.concatenate(out).astype(np.float32)

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self) -> VecEnvStepReturn:
        if self._actions is None:
            raise RuntimeError("step_wait() without step_async(); call step(actions)")
        L = self.n_learners
        obs_out, rew_out = [], np.zeros(self.num_envs, dtype=np.float32)
        done_out = np.zeros(self.num_envs, dtype=bool)
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        for i, env in enumerate(self.envs):
            obs = self._obs[i]
            pri = self.priors[i]
            actions: dict[str, Any] = {}
            if self.opponent[i] is not None:
                actions.update(self.opponent[i].act(obs))
            for j, a in enumerate(self.learners):
                actions[a] = pri[a.split("_")[0]].to_env(a, self._actions[i * L + j])
            obs, rewards, terms, truncs, env_infos = env.step(actions)
            first = self.learners[0]
            terminated, truncated = bool(terms[first]), bool(truncs[first])
            done = terminated or truncated
            for pr in pri.values():  # also at the end: the terminal observation's maps
                pr.begin(obs)
            o = self._observe(i, obs)
            score = tuple(env_infos[first]["score"])
            for j, a in enumerate(self.learners):
                k = i * L + j
                rew_out[k] = rewards[a]
                done_out[k] = done
                if done:
                    ours, theirs = score if a.startswith("left") else score[::-1]
                    infos[k] = {
                        "terminal_observation": o[j],
                        "TimeLimit.truncated": truncated and not terminated,
                        "score": (int(ours), int(theirs)),
                        "outcome": int(np.sign(ours - theirs)),
                        "opponent": self.opponent_spec[i],
                    }
            if done:
                o = self._observe(i, self._reset_env(i, None))
            else:
                self._obs[i] = obs
            obs_out.append(o)
        self._actions = None
        return np.concatenate(obs_out).astype(np.float32), rew_out, done_out, infos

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
        rows = []
        for i in range(len(self.envs)):
            pri = self.priors[i]
            rows.extend(pri[a.split("_")[0]].mask(a) for a in self.learners)
        return np.stack(rows)

    def _env_indices(self, indices: VecEnvIndices) -> list[int]:
        slots = self._get_indices(indices)
        return sorted({int(k) // self.n_learners for k in slots})

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        slots = list(self._get_indices(indices))
        return [getattr(self.envs[k // self.n_learners], attr_name) for k in slots]

    def set_attr(
        self, attr_name: str, value: Any, indices: VecEnvIndices = None
    ) -> None:
        for i in self._env_indices(indices):
            setattr(self.envs[i], attr_name, value)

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
            getattr(self.envs[k // self.n_learners], method_name)(
                *method_args, **method_kwargs
            )
            for k in slots
        ]

    def has_attr(self, attr_name: str) -> bool:
        if attr_name == "action_masks":
            return self.maskable
        return hasattr(self.envs[0], attr_name)

    def env_is_wrapped(
        self, wrapper_class: type[gymnasium.Wrapper], indices: VecEnvIndices = None
    ) -> list[bool]:
        return [False for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [env.render() for env in self.envs]

    def close(self) -> None:
        for env in self.envs:
            env.close()


__all__ = ["SoccerVecEnv"]
