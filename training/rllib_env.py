"""The soccer ParallelEnv as an RLlib ``MultiAgentEnv``, the fixed opponent inside it.

:class:`SoccerMultiAgentEnv` wraps one match (``soccer_env.parallel_env``). Its RLlib
agents are the *learning* players (agent ids are the env's names, ``left_1`` ...); the
trainer maps them to one shared module per learning side by name
(:func:`policy_mapping_fn`: ``left_2`` → module ``"left"``). The other side, when it
does not learn, is played inside the env by an opponent drawn per episode from a pool
of policy specs (``action_map``, ``chaser``, ``random``, ``sb3:PATH``, ``rllib:PATH``)
and of self-play snapshots: module weights sent by the trainer with
:meth:`SoccerMultiAgentEnv.set_snapshots` (through Ray, so this works on a cluster
where the env runners do not share the trainer's disk).

Each learning side's observations and actions go through its action-map prior
(:mod:`training.priors`), as in :class:`training.vec_env.SoccerVecEnv`: the masked
priors (``options``, ``grid``) observe ``{"observations", "action_mask"}``
(:func:`training.rllib_module.masked_space`). Episode ends: the match's termination
(a golden goal, ...) is ``terminateds["__all__"]``, the time limit is
``truncateds["__all__"]`` (never both, so PPO bootstraps a timeout). On the last step
every learner's info holds ``score`` (ours, theirs), ``outcome`` (+1/0/−1) and
``opponent``. Seeding: ``reset(seed=s)`` seeds the match with ``s`` and reseeds the
generator of the later episodes' seeds, the opponent draws and the opponents' seeds.

``env_config`` keys (all optional): ``scenario`` (``"1v1"``), ``learners``
(``"left"``, ``"right"``, ``"both"``), ``prior`` (``"raw"``), ``opponents``
(``["action_map"]``), ``opponent_weights``, ``hiddens`` (the snapshots' module layers),
``torch_threads`` and ``env`` (env overrides: ``max_cycles``, ``rewards``, ...).
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from typing import Any

import gymnasium
import numpy as np
from ray.rllib.env.multi_agent_env import MultiAgentEnv
from ray.rllib.utils.typing import MultiAgentDict

import soccer_env
from training.opponents import make_team_policy
from training.priors import Prior, make_prior
from training.rllib_module import (
    MASK_KEY,
    OBS_KEY,
    legal_actions,
    mask_width,
    masked_space,
    module_spec,
    torch_module,
)
from training.rllib_policy import RLlibTeamPolicy

SNAPSHOT_PREFIX = "snapshot:"
"""pool entries that name a self-play snapshot (``snapshot:NAME``)"""

ENV_CONFIG_KEYS = (
    "scenario",
    "learners",
    "prior",
    "opponents",
    "opponent_weights",
    "hiddens",
    "torch_threads",
    "env",
)


def policy_mapping_fn(agent_id: Hashable, episode: Any = None, **kwargs: Any) -> str:
    """The module of an agent: its side (``left_3`` → ``"left"``)."""
    return str(agent_id).split("_", 1)[0]


class SoccerMultiAgentEnv(MultiAgentEnv):
    """One match as an RLlib multi-agent env (module docs).

    Args:
        config: the ``env_config`` (module docs); RLlib passes an ``EnvContext``.

    Raises:
        ValueError: an unknown key, a bad ``learners``, an empty pool or unknown
            prior/policy/scenario (the message names it).
    """

    def __init__(self, config: Mapping[str, Any] | None = None) -> None:
        super().__init__()
        cfg = dict(config or {})
        unknown = sorted(set(cfg) - set(ENV_CONFIG_KEYS))
        if unknown:
            raise ValueError(
                f"SoccerMultiAgentEnv: unknown env_config keys {unknown}; "
                f"known: {list(ENV_CONFIG_KEYS)}"
            )
        learners = cfg.get("learners", "left")
        if learners not in ("left", "right", "both"):
            raise ValueError(
                f"learners must be 'left', 'right' or 'both', got {learners!r}"
            )
        if cfg.get("torch_threads"):
            import torch

            torch.set_num_threads(int(cfg["torch_threads"]))
        self.scenario = str(cfg.get("scenario", "1v1"))
        self.env = soccer_env.parallel_env(self.scenario, **dict(cfg.get("env", {})))
        self.sides = ("left", "right") if learners == "both" else (learners,)
        self.opponent_side = (
            None if learners == "both" else ("right" if learners == "left" else "left")
        )
        self.prior_name = str(cfg.get("prior", "raw"))
        self.priors: dict[str, Prior] = {
            s: make_prior(self.prior_name, self.env, s) for s in self.sides
        }
        self.hiddens = list(cfg.get("hiddens", [128, 128]))
        # the learning agents (RLlib's agents: all of them take part every step)
        self.learners: list[str] = [
            a for a in self.env.possible_agents if policy_mapping_fn(a) in self.sides
        ]
        self.possible_agents = list(self.learners)
        self.agents = list(self.learners)
        self.observation_spaces = {
            a: self.team_observation_space(policy_mapping_fn(a)) for a in self.learners
        }
        self.action_spaces = {
            a: self.priors[policy_mapping_fn(a)].action_space for a in self.learners
        }
        self.pool: list[str] = []
        self.pool_weights: list[float] = []
        self._snapshots: dict[str, dict[str, Any]] = {}
        self._policies: dict[str, Any] = {}
        self.opponent: Any = None
        self.opponent_spec: str | None = None
        if self.opponent_side is not None:
            self.set_opponent_pool(
                cfg.get("opponents", ["action_map"]),
                cfg.get("opponent_weights") or None,
            )
        self._rng = np.random.default_rng()
        self._obs: dict[str, np.ndarray] = {}

    # ------------------------------------------------------------------ spaces
    def team_observation_space(self, side: str) -> gymnasium.spaces.Space:
        """What side's module observes (a ``Dict`` with the mask for masked priors)."""
        pr = self.priors[side]
        if pr.maskable:
            return masked_space(pr.observation_space, mask_width(pr.action_space))
        return pr.observation_space

    # ------------------------------------------------------------------ opponent pool
    def set_opponent_pool(
        self, specs: Sequence[str], weights: Sequence[float] | None = None
    ) -> None:
        """Replace the pool of policy specs (takes effect at the next reset)."""
        specs = [str(s) for s in specs]
        if not specs:
            raise ValueError(
                "the opponent pool is empty; give at least one policy spec"
            )
        w = [float(x) for x in weights] if weights is not None else [1.0] * len(specs)
        if len(w) != len(specs) or min(w) < 0 or sum(w) <= 0:
            raise ValueError(f"opponent_weights {w} do not fit the pool {specs}")
        self.pool, self.pool_weights = specs, w

    def set_snapshots(
        self,
        snapshots: Mapping[str, Mapping[str, Any]],
        base: Sequence[str],
        base_weights: Sequence[float] | None = None,
    ) -> None:
        """Self-play: the pool becomes ``base`` plus ``snapshot:NAME`` for every
        snapshot (``NAME`` → module state, weight 1 each). Old snapshots are dropped."""
        self._snapshots = {k: dict(v) for k, v in snapshots.items()}
        for key in [k for k in self._policies if k.startswith(SNAPSHOT_PREFIX)]:
            if key[len(SNAPSHOT_PREFIX) :] not in self._snapshots:
                del self._policies[key]
        bw = list(base_weights) if base_weights else [1.0] * len(base)
        names = [SNAPSHOT_PREFIX + k for k in self._snapshots]
        self.set_opponent_pool([*base, *names], [*bw, *([1.0] * len(names))])

    def _make_opponent(self, spec: str) -> Any:
        side = self.opponent_side
        assert side is not None
        if not spec.startswith(SNAPSHOT_PREFIX):
            return make_team_policy(spec, env=self.env, side=side)
        name = spec[len(SNAPSHOT_PREFIX) :]
        if name not in self._snapshots:
            raise ValueError(
                f"no self-play snapshot {name!r} (have {list(self._snapshots)})"
            )
        # the learner's module, rebuilt for the opponent's side (same spaces: own frame)
        prior = make_prior(self.prior_name, self.env, side)
        space = (
            masked_space(prior.observation_space, mask_width(prior.action_space))
            if prior.maskable
            else prior.observation_space
        )
        module = torch_module(
            module_spec(space, prior.action_space, self.hiddens).build(),
            f"the self-play snapshot {name!r}",
        )
        module.set_state(self._snapshots[name])
        module.eval()
        return RLlibTeamPolicy(
            self.env, side, module=module, prior=self.prior_name, name=spec
        )

    def _pick_opponent(self) -> None:
        if self.opponent_side is None:
            return
        p = np.asarray(self.pool_weights, dtype=np.float64)
        spec = self.pool[int(self._rng.choice(len(self.pool), p=p / p.sum()))]
        if spec not in self._policies:
            self._policies[spec] = self._make_opponent(spec)
        self.opponent, self.opponent_spec = self._policies[spec], spec
        self.opponent.reset(int(self._rng.integers(0, 2**31 - 1)))

    # ------------------------------------------------------------------ episodes
    def _observe(self, obs: Mapping[str, np.ndarray]) -> MultiAgentDict:
        out: MultiAgentDict = {}
        for a in self.learners:
            pr = self.priors[policy_mapping_fn(a)]
            o = pr.observe(a, obs[a])
            if pr.maskable:
                out[a] = {OBS_KEY: o, MASK_KEY: legal_actions(pr, a).astype(np.float32)}
            else:
                out[a] = o
        return out

    # reset and step: gymnasium.Env's signatures are a single agent's; RLlib's
    # MultiAgentEnv, our base, replaces them with per-agent dicts (and ignores the
    # override error in its own source), which mypy reports against gymnasium.Env
    def reset(  # type: ignore[override]
        self, *, seed: int | None = None, options: dict | None = None
    ) -> tuple[MultiAgentDict, MultiAgentDict]:
        """Start a match (module docs for the seeding)."""
        if seed is not None:
            self._rng = np.random.default_rng(seed)
            env_seed = int(seed)
        else:
            env_seed = int(self._rng.integers(0, 2**31 - 1))
        obs, _ = self.env.reset(seed=env_seed, options=options)
        self._pick_opponent()
        for pr in self.priors.values():
            pr.reset()
            pr.begin(obs)
        self._obs = obs
        self.agents = list(self.learners)
        return self._observe(obs), {a: {} for a in self.learners}

    def step(  # type: ignore[override]  # gymnasium.Env's signature: see reset
        self, action_dict: MultiAgentDict
    ) -> tuple[
        MultiAgentDict, MultiAgentDict, MultiAgentDict, MultiAgentDict, MultiAgentDict
    ]:
        """One cycle: the learners' actions (through their priors) and the opponent's."""
        missing = [a for a in self.learners if a not in action_dict]
        if missing:
            raise ValueError(f"no action for the learning agents {missing}")
        actions: dict[str, Any] = {}
        if self.opponent is not None:
            actions.update(self.opponent.act(self._obs))
        for a in self.learners:
            actions[a] = self.priors[policy_mapping_fn(a)].to_env(a, action_dict[a])
        obs, rewards, terms, truncs, env_infos = self.env.step(actions)
        first = self.learners[0]
        terminated = bool(terms[first])
        truncated = bool(truncs[first]) and not terminated
        for pr in self.priors.values():  # also at the end: the terminal observation
            pr.begin(obs)
        out = self._observe(obs)
        self._obs = obs
        rew: MultiAgentDict = {a: float(rewards[a]) for a in self.learners}
        infos: MultiAgentDict = {a: {} for a in self.learners}
        if terminated or truncated:
            score = tuple(int(x) for x in env_infos[first]["score"])
            for a in self.learners:
                ours, theirs = score if a.startswith("left") else score[::-1]
                infos[a] = {
                    "score": (ours, theirs),
                    "outcome": int(np.sign(ours - theirs)),
                    "opponent": self.opponent_spec,
                }
        terminateds: MultiAgentDict = {a: terminated for a in self.learners}
        truncateds: MultiAgentDict = {a: truncated for a in self.learners}
        terminateds["__all__"], truncateds["__all__"] = terminated, truncated
        return out, rew, terminateds, truncateds, infos

    def close(self) -> None:
        self.env.close()


def make_env(config: Mapping[str, Any]) -> SoccerMultiAgentEnv:
    """The env creator registered with Ray (``tune.register_env``)."""
    return SoccerMultiAgentEnv(config)


__all__ = [
    "ENV_CONFIG_KEYS",
    "SNAPSHOT_PREFIX",
    "SoccerMultiAgentEnv",
    "make_env",
    "policy_mapping_fn",
]
