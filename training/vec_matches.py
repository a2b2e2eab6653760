"""The matches of a :class:`training.vec_env.SoccerVecEnv`, in one process or a worker.

:class:`MatchGroup` holds some of the vector env's matches: their envs, the learners'
priors, the opponents drawn from the pool and one random generator per match. It does
the per-match work of the vector env (reset, step with auto-reset, masks, attributes)
and returns plain arrays, so the same object serves the in-process vector env and a
worker process (:class:`training.workers.Worker`, one :class:`MatchGroup` per worker,
driven over a pipe). Every match's trajectory depends only on its own seed and generator, so how the
matches are split over workers does not change any result.

The scripted opponents of all matches of a group are decided together
(:func:`agents.action_map.decide_many`): the action-map team's observations of all its
matches are decoded in one batched call. With ``opponent_worker`` > 0 (an in-process
group only) that share of the matches' opponents decide in a worker process on each
step's observations while the learner's policy runs (:mod:`training.opponent_host`);
the trajectories are the same.

Where the batched env runs the configuration (``batched=True``, the default: "full"
observations, "rcss" collisions, no wind; :func:`soccer_env.vector_env`), the group's
matches are stepped by one ``SoccerVectorEnv`` (``autoreset=False``; a match is reset
with ``reset_match``) instead of one ``parallel_env`` each: the same observations,
rewards and ends (the batched env is bitwise N single envs), in about half the env's
time at 8 matches. ``envs`` are then the batched env's per-match envs.

This module imports neither torch nor SB3 (a worker starts fast).
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from typing import Any

import numpy as np

import soccer_env
from soccer_env.vector_env import vector_env
from training.opponent_host import make_opponents
from training.priors import Prior, begin_many, make_prior


class MatchGroup:
    """``n`` matches of a vector env (module docs).

    Args:
        scenario: the env scenario.
        n: number of matches in this group.
        learners: ``"left"``, ``"right"`` or ``"both"``.
        prior: the learners' prior; ``prior_kwargs`` its extra arguments.
        overrides: env configuration.
        batched: step the matches with one batched env where it runs the configuration
            (module docs); ``False``: one ``parallel_env`` per match.
        opponent_worker: the share of the matches whose opponents decide in a worker
            process (module docs).

    Raises:
        ValueError: the scenario has no players on the learning side, or an unknown
            prior.
    """

    def __init__(
        self,
        scenario: str,
        n: int,
        learners: str,
        prior: str,
        prior_kwargs: dict[str, Any] | None,
        overrides: dict[str, Any],
        batched: bool = True,
        opponent_worker: float = 0.0,
    ) -> None:
        self._venv: Any = None
        if batched:
            try:
                self._venv = vector_env(
                    scenario, num_envs=n, autoreset=False, **overrides
                )
            except ValueError:  # not batched (pymunk, see, wind): one env per match
                self._venv = None
        if self._venv is not None:
            self.envs = list(self._venv.envs)
            self._agents = list(self._venv.agents)
            self._aidx = {a: k for k, a in enumerate(self._agents)}
            space = self._venv.action_space
            self._act_buf = np.zeros(space.shape, space.dtype)
        else:
            self.envs = [
                soccer_env.parallel_env(scenario, **overrides) for _ in range(n)
            ]
        sides = ("left", "right") if learners == "both" else (learners,)
        self.sides = sides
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
        self._learner_side = [a.split("_")[0] for a in self.learners]
        self.priors: list[dict[str, Prior]] = [
            {s: make_prior(prior, env, s, **(prior_kwargs or {})) for s in sides}
            for env in self.envs
        ]
        self.maskable = self.priors[0][sides[0]].maskable
        self.pool: list[str] = []
        self.pool_p = np.ones(0)
        self.opponent_spec: list[str | None] = [None] * n
        self._agents_all = list(e0.possible_agents)
        self._opponents = (
            None
            if self.opponent_side is None
            else make_opponents(
                opponent_worker,
                envs=self.envs,
                side=self.opponent_side,
                agents=self._agents_all,
                scenario=scenario,
                overrides=overrides,
            )
        )
        self._rngs = [np.random.default_rng() for _ in range(n)]
        self._obs: list[dict[str, np.ndarray]] = [{} for _ in range(n)]
        self._stepped: np.ndarray | None = None  # the batched env's last observations

    # ------------------------------------------------------------------ opponents
    def set_pool(self, specs: Sequence[str], weights: Sequence[float]) -> None:
        """The opponent pool and its (checked, positive-sum) draw weights."""
        p = np.asarray(weights, dtype=np.float64)
        self.pool, self.pool_p = list(specs), p / p.sum()

    @property
    def opponent_pids(self) -> list[int]:
        """Process ids of the opponents' worker (for CPU accounting; ``[]``: none)."""
        return [] if self._opponents is None else self._opponents.pids

    def _pick_opponent(self, i: int) -> None:
        if self._opponents is None:
            return
        rng = self._rngs[i]
        spec = self.pool[int(rng.choice(len(self.pool), p=self.pool_p))]
        self.opponent_spec[i] = spec
        self._opponents.pick(i, spec, int(rng.integers(0, 2**31 - 1)))

    def _submit_opponents(
        self, stepped: np.ndarray | None = None, new: Collection[int] = ()
    ) -> None:
        """Give the opponents the matches' current observations to decide on
        (``stepped``: the batched env's observations of the step, whose rows are
        current except those of the matches ``new`` that started an episode)."""
        if self._opponents is None:
            return
        agents = self._agents_all
        if stepped is None:
            obs = np.stack([np.stack([o[a] for a in agents]) for o in self._obs])
        else:
            obs = stepped.copy()  # its rows are the terminal observations' views
            for i in new:
                obs[i] = np.stack([self._obs[i][a] for a in agents])
        self._opponents.submit(obs)

    # ------------------------------------------------------------------ episodes
    def _reset_env(
        self, i: int, seed: int | None, options: dict | None
    ) -> dict[str, np.ndarray]:
        obs = self._new_episode(i, seed, options)
        self._begin_priors(i, obs)
        return obs

    def _new_episode(
        self, i: int, seed: int | None, options: dict | None
    ) -> dict[str, np.ndarray]:
        """Match ``i``'s next episode: its env reset and its opponent drawn (the
        learners' priors are left to :meth:`_begin_priors`)."""
        if seed is not None:
            self._rngs[i] = np.random.default_rng(seed)
            env_seed = int(seed)
        else:
            env_seed = int(self._rngs[i].integers(0, 2**31 - 1))
        venv = self._venv
        if venv is None:
            obs, _ = self.envs[i].reset(seed=env_seed, options=options or None)
        else:
            if not venv._ready:
                venv.reset()
            rows = venv.reset_match(i, seed=env_seed, options=options or None)
            obs = dict(zip(self._agents, rows))
        self._pick_opponent(i)
        self._obs[i] = obs
        return obs

    def _begin_priors(self, i: int, obs: dict[str, np.ndarray]) -> None:
        """The learners' priors of match ``i`` start an episode at ``obs``."""
        for pr in self.priors[i].values():
            pr.reset()
            pr.begin(obs)

    def _observe(self, i: int, obs: dict[str, np.ndarray]) -> np.ndarray:
        pri = self.priors[i]
        return np.stack(
            [
                pri[s].observe(a, obs[a])
                for a, s in zip(self.learners, self._learner_side)
            ]
        )

    def reset(
        self, seeds: Sequence[int | None], options: Sequence[dict | None]
    ) -> tuple[np.ndarray, np.ndarray | None, list]:
        """Reset every match (``seeds[i]``, ``options[i]``: of match i). Returns the
        observations (n·L, dim), the masks (or ``None``) and the opponents' specs."""
        out = [
            self._observe(i, self._reset_env(i, seeds[i], options[i]))
            for i in range(len(self.envs))
        ]
        self._submit_opponents()
        return (
            np.concatenate(out).astype(np.float32),
            self.masks(),
            list(self.opponent_spec),
        )

    def step(self, actions: np.ndarray) -> tuple:
        """One step of every match with the learners' ``actions`` (n·L rows).

        Returns:
            ``(obs, rewards, dones, infos, masks, opponent_specs)`` in the vector env's
            slot order (module docs of :mod:`training.vec_env`).
        """
        L = self.n_learners
        n = len(self.envs)
        rew_out = np.zeros(n * L, dtype=np.float32)
        done_out = np.zeros(n * L, dtype=bool)
        infos: list[dict[str, Any]] = [{} for _ in range(n * L)]
        obs_out = []
        # the learners' env actions (their priors act on this step's world) need
        # nothing from the opponents: made while an opponent worker may still decide
        learner = [
            [
                pri[s].to_env(a, actions[i * L + j])
                for j, (a, s) in enumerate(zip(self.learners, self._learner_side))
            ]
            for i, pri in enumerate(self.priors)
        ]
        opp_actions = (
            [{} for _ in range(n)]
            if self._opponents is None
            else self._opponents.collect()
        )
        # per match: observations, the learners' rewards, terminated, truncated, score
        stepped = (
            self._step_single(learner, opp_actions)
            if self._venv is None
            else self._step_batched(learner, opp_actions)
        )
        # the ended matches' next episodes start (env reset, opponent drawn), and the
        # opponents get every match's next observations before the priors' work below
        ended = {
            i: self.opponent_spec[i] for i, r in enumerate(stepped) if r[2] or r[3]
        }
        first_obs = {i: self._new_episode(i, None, None) for i in ended}
        for i, r in enumerate(stepped):
            if i not in ended:
                self._obs[i] = r[0]
        # decided while the priors and the learner's policy run
        self._submit_opponents(self._stepped if self._venv is not None else None, ended)
        # the priors of every match see the new observations (also at the end: the
        # terminal observation's maps), their world models built in one call
        begin_many(
            [pr for pri in self.priors for pr in pri.values()],
            [r[0] for r, pri in zip(stepped, self.priors) for _ in pri],
        )
        for i, (obs, rewards, terminated, truncated, score) in enumerate(stepped):
            done = terminated or truncated
            o = self._observe(i, obs)
            if done:
                for j, a in enumerate(self.learners):
                    ours, theirs = score if a.startswith("left") else score[::-1]
                    infos[i * L + j] = {
                        "terminal_observation": o[j],
                        "TimeLimit.truncated": truncated and not terminated,
                        "score": (int(ours), int(theirs)),
                        "outcome": int(np.sign(ours - theirs)),
                        "opponent": ended[i],
                    }
                self._begin_priors(i, first_obs[i])
                o = self._observe(i, first_obs[i])
            for j in range(L):
                rew_out[i * L + j] = rewards[j]
                done_out[i * L + j] = done
            obs_out.append(o)
        obs_arr = np.concatenate(obs_out).astype(np.float32)
        return obs_arr, rew_out, done_out, infos, self.masks(), list(self.opponent_spec)

    def _step_single(self, learner: list[list], opp_actions: list) -> list[tuple]:
        """One step of every match's own env with the learners' env actions
        (``learner[i][j]``) and the opponents' (``step``'s per-match results)."""
        first = self.learners[0]
        out = []
        for i, env in enumerate(self.envs):
            acts: dict[str, Any] = dict(opp_actions[i]) if opp_actions[i] else {}
            for a, v in zip(self.learners, learner[i]):
                acts[a] = v
            obs, rewards, terms, truncs, env_infos = env.step(acts)
            out.append(
                (
                    obs,
                    [rewards[a] for a in self.learners],
                    bool(terms[first]),
                    bool(truncs[first]),
                    tuple(env_infos[first]["score"]),
                )
            )
        return out

    def _step_batched(self, learner: list[list], opp_actions: list) -> list[tuple]:
        """One step of the batched env (as :meth:`_step_single`); agents nobody
        commands get the no-op (0), as a ``parallel_env`` step without their action."""
        idx = self._aidx
        acts = self._act_buf
        acts[...] = 0
        for i in range(len(self.envs)):
            if opp_actions[i]:
                for a, v in opp_actions[i].items():
                    acts[i, idx[a]] = v
            for a, v in zip(self.learners, learner[i]):
                acts[i, idx[a]] = v
        obs, rew, term, trunc, info = self._venv.step(acts)
        obs = obs.copy()  # the rows outlive the next step (the matches' last views)
        self._stepped = obs
        lidx = [idx[a] for a in self.learners]
        rows = rew[:, lidx].tolist()
        agents = self._agents
        score = info["score"].tolist()
        return [
            (
                dict(zip(agents, obs[i])),
                rows[i],
                bool(term[i]),
                bool(trunc[i]),
                tuple(score[i]),
            )
            for i in range(len(self.envs))
        ]

    def masks(self) -> np.ndarray | None:
        """(n·L, n_actions) legal actions of every slot now (``None``: not masked)."""
        if not self.maskable:
            return None
        masks = [
            self.priors[i][s].mask(a)
            for i in range(len(self.envs))
            for a, s in zip(self.learners, self._learner_side)
        ]
        arrays = [m for m in masks if m is not None]
        if len(arrays) < len(masks):
            raise RuntimeError(
                "a prior that says it is maskable returned no mask; give its class a "
                "mask() that returns the legal actions, or maskable = False"
            )
        return np.stack(arrays)

    # ------------------------------------------------------------------ attributes
    def get_attr(self, i: int, name: str) -> Any:
        return getattr(self.envs[i], name)

    def set_attr(self, i: int, name: str, value: Any) -> None:
        setattr(self.envs[i], name, value)

    def call(self, i: int, name: str, args: tuple, kwargs: dict) -> Any:
        return getattr(self.envs[i], name)(*args, **kwargs)

    def has_attr(self, name: str) -> bool:
        return hasattr(self.envs[0], name)

    def render(self) -> list[np.ndarray | None]:
        return [env.render() for env in self.envs]

    def close(self) -> None:
        if self._opponents is not None:
            self._opponents.close()
        if self._venv is not None:
            self._venv.close()
            return
        for env in self.envs:
            env.close()


__all__ = ["MatchGroup"]
