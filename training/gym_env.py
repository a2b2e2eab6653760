"""A single-agent Gymnasium view of a ``soccer_env`` match: ``soccer_env/SoccerSingleAgent-v0``.

::

    import gymnasium, soccer_env         # importing soccer_env (or training) registers it
    env = gymnasium.make("soccer_env/SoccerSingleAgent-v0", scenario="1v1", opponents="action_map")

The learner controls one player (``learner="left_1"``) or a whole team through one
joint action (``learner="left"``); every other player is driven by a team policy spec
(:func:`training.opponents.make_team_policy`): a registered name (``"action_map"``,
``"chaser"``, ``"random"``) or a saved model (``"sb3:PATH"``). ``teammates`` drives the
learner's own side when it controls one player of several.

Spaces (``prior``: :mod:`training.priors`):

* one player: the prior's observation and action space;
* a team of n: observations concatenated in uniform order (a ``Box``), actions as a
  ``Box`` of n·13 (``"raw"`` commands) or ``MultiDiscrete([N]·n)`` (discrete priors,
  masks concatenated as sb3-contrib expects).

Reward: the mean of the learner's players' env rewards. ``terminated``/``truncated``
are the env's (all agents end together). ``info["score"]`` is (ours, theirs) from the
learner's side. ``action_masks()`` gives the legal actions for ``MaskablePPO``.

Seeding: ``reset(seed=s)`` reseeds ``self.np_random``; every episode's env seed and the
other players' policy seeds are drawn from it, so a seeded first reset fixes the run.
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np

import soccer_env
from training.opponents import make_team_policy
from training.priors import Prior, make_prior

ENV_ID = "soccer_env/SoccerSingleAgent-v0"


class SoccerGymEnv(gymnasium.Env):
    """One player or one team of a soccer match as a Gymnasium env (module docs).

    Args:
        scenario: the env scenario (``configs/scenarios``), e.g. ``"1v1"``.
        learner: an agent (``"left_1"``) or a side (``"left"``/``"right"``: the team).
        opponents: policy spec of the other side.
        teammates: policy spec of the learner's other players (one-player learner).
        prior: ``"raw"``, ``"options"``, ``"grid"`` or ``"maps_obs"``.
        prior_kwargs: extra arguments of the prior.
        render_mode: passed to the ParallelEnv.
        **overrides: env configuration (``max_cycles=...``, ``rewards={...}``, ...).

    Raises:
        ValueError: an unknown scenario, learner, policy or prior.
    """

    metadata: dict[str, Any] = {  # an instance variable of gymnasium.Env
        "render_modes": ["rgb_array", "human"],
        "render_fps": 10,
    }

    def __init__(
        self,
        scenario: str = "1v1",
        *,
        learner: str = "left_1",
        opponents: str = "action_map",
        teammates: str = "action_map",
        prior: str = "raw",
        prior_kwargs: dict[str, Any] | None = None,
        render_mode: str | None = None,
        **overrides: Any,
    ) -> None:
        self.penv = soccer_env.parallel_env(
            scenario, render_mode=render_mode, **overrides
        )
        self.render_mode = render_mode
        agents = self.penv.possible_agents
        if learner in ("left", "right"):
            side = learner
            self.learners = [a for a in agents if a.startswith(f"{side}_")]
        elif learner in agents:
            side = learner.split("_")[0]
            self.learners = [learner]
        else:
            raise ValueError(
                f"learner must be 'left', 'right' or one of {agents}, got {learner!r}"
            )
        if not self.learners:
            raise ValueError(f"scenario {scenario!r} has no {learner} players to learn")
        self.side = side
        self.other = "right" if side == "left" else "left"
        self.prior: Prior = make_prior(prior, self.penv, side, **(prior_kwargs or {}))
        self.specs = {"opponents": opponents, "teammates": teammates}
        self.opponent = self._policy(opponents, self.other)
        rest = [
            a for a in agents if a.startswith(f"{side}_") and a not in self.learners
        ]
        self.teammate = self._policy(teammates, side) if rest else None
        n = len(self.learners)
        po, pa = self.prior.observation_space, self.prior.action_space
        self.team_mode = learner in ("left", "right")
        if not self.team_mode:
            self.observation_space = po
            self.action_space = pa
        else:
            self.observation_space = gymnasium.spaces.Box(
                np.tile(po.low, n), np.tile(po.high, n), dtype=np.float32
            )
            if isinstance(pa, gymnasium.spaces.Discrete):
                self.action_space = gymnasium.spaces.MultiDiscrete([int(pa.n)] * n)
            elif isinstance(pa, gymnasium.spaces.Box):
                self.action_space = gymnasium.spaces.Box(
                    np.tile(pa.low, n), np.tile(pa.high, n), dtype=np.float32
                )
            else:
                raise ValueError(
                    f"a team learner needs a Discrete or Box action, got {pa}"
                )
        self._obs: dict[str, np.ndarray] = {}

    def _policy(self, spec: str, side: str) -> Any:
        if not any(a.startswith(f"{side}_") for a in self.penv.possible_agents):
            return None
        return make_team_policy(spec, env=self.penv, side=side)

    # ------------------------------------------------------------------------ episode
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """A new match; the episode's env and policy seeds come from ``np_random``."""
        super().reset(seed=seed)
        seeds = self.np_random.integers(0, 2**31 - 1, size=3)
        self._obs, infos = self.penv.reset(seed=int(seeds[0]), options=options)
        for pol, s in ((self.opponent, seeds[1]), (self.teammate, seeds[2])):
            if pol is not None:
                pol.reset(int(s))
        self.prior.reset()
        self.prior.begin(self._obs)
        info = {"score": self._score(infos)}
        return self._observe(), info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """One cycle: the learner's action, the others' policies."""
        if not self.penv.agents:
            raise RuntimeError("step() after the episode ended; call reset()")
        actions: dict[str, Any] = {}
        for pol in (self.teammate, self.opponent):
            if pol is not None:
                actions.update(pol.act(self._obs))
        actions.update(self._env_actions(action))
        obs, rewards, terms, truncs, infos = self.penv.step(actions)
        self._obs = obs
        first = self.learners[0]
        reward = float(np.mean([rewards[a] for a in self.learners]))
        terminated = bool(terms[first])
        truncated = bool(truncs[first]) and not terminated
        self.prior.begin(obs)  # also at the end: the last observation's maps
        info = {"score": self._score(infos)}
        return self._observe(), reward, terminated, truncated, info

    def _env_actions(self, action: Any) -> dict[str, Any]:
        if not self.team_mode:
            return {self.learners[0]: self.prior.to_env(self.learners[0], action)}
        a = np.asarray(action)
        if isinstance(self.action_space, gymnasium.spaces.MultiDiscrete):
            parts = list(a.reshape(len(self.learners)))
        else:
            parts = list(a.reshape(len(self.learners), -1))
        return {ag: self.prior.to_env(ag, p) for ag, p in zip(self.learners, parts)}

    def _observe(self) -> np.ndarray:
        parts = [self.prior.observe(a, self._obs[a]) for a in self.learners]
        return (
            parts[0] if not self.team_mode else np.concatenate(parts).astype(np.float32)
        )

    def _score(self, infos: dict[str, dict[str, Any]]) -> tuple[int, int]:
        info = infos.get(self.learners[0]) or next(iter(infos.values()), {})
        left, right = info.get("score", self.penv.score)
        return (
            (int(left), int(right)) if self.side == "left" else (int(right), int(left))
        )

    def action_masks(self) -> np.ndarray:
        """Legal actions for ``MaskablePPO`` (all true for an unmasked prior)."""
        if not self.prior.maskable or not self.penv.agents:
            if isinstance(self.action_space, gymnasium.spaces.Discrete):
                return np.ones(int(self.action_space.n), dtype=bool)
            if isinstance(self.action_space, gymnasium.spaces.MultiDiscrete):
                return np.ones(int(self.action_space.nvec.sum()), dtype=bool)
            raise AttributeError(
                "action_masks: the raw prior has a continuous action space"
            )
        return np.concatenate([self.prior.mask(a) for a in self.learners])

    def render(self) -> Any:
        """The ParallelEnv's frame (``render_mode``)."""
        return self.penv.render()

    def close(self) -> None:
        self.penv.close()


def register() -> None:
    """Register ``soccer_env/SoccerSingleAgent-v0`` with Gymnasium (a string entry point)."""
    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point="training.gym_env:SoccerGymEnv")


__all__ = ["ENV_ID", "SoccerGymEnv", "register"]
