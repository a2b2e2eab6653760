"""The team policy interface of ``agents``.

A *team policy* controls every agent of one side of a ``soccer_env`` match::

    env = soccer_env.parallel_env("3v3")
    policy = agents.make_policy("action_map", env=env, side="left", seed=0)
    observations, infos = env.reset(seed=0)
    policy.reset(seed=0)
    while env.agents:
        actions = policy.act(observations)            # {agent: action} of its own team
        actions |= other.act(observations)
        observations, rewards, terms, truncs, infos = env.step(actions)

* ``make_policy(name, *, env, side, seed=None, **kw)`` builds it (registry:
  :func:`agents.make_policy`, :func:`agents.list_policies`); ``side`` is ``"left"`` or
  ``"right"``; ``env`` is the (unwrapped) ParallelEnv it plays in — the policy reads
  only its public API: ``possible_agents``, ``observation_kind.decode`` (the "full"
  observation), ``action_kind.encode`` and ``params`` (the server parameters).
* ``reset(seed=None)`` starts a new episode: internal state cleared, the policy's own
  ``numpy.random.Generator`` reseeded (every random draw of a policy goes through it).
* ``act(observations)`` takes the env's observation dict (it uses the entries of its own
  team's agents and ignores the rest) and returns ``{agent: action}`` for those agents,
  in the env's action kind. Agents missing from ``observations`` get no action.

Policies act from observations alone: nothing reads the simulator, except
``action_map:see`` (:mod:`agents.world_see`), which computes its own players' see and
sense_body from it instead of using the observation.
:class:`TeamPolicy` is the common base: side and agent bookkeeping, batch decoding,
and :meth:`TeamPolicy.encode` from a typed command (``soccer_env.commands``) to an
action of either action kind.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from soccer_env import commands

SIDES = ("left", "right")


@runtime_checkable
class Policy(Protocol):
    """What a team policy provides (module docs)."""

    side: str
    agents: list[str]

    def reset(self, seed: int | None = None) -> None: ...
    def act(self, observations: Mapping[str, np.ndarray]) -> dict[str, Any]: ...


def unwrap(env: Any) -> Any:
    """The innermost env (PettingZoo wrappers expose ``unwrapped``)."""
    return getattr(env, "unwrapped", env)


class TeamPolicy:
    """Base of the team policies: the team's agents, decoding and encoding.

    Args:
        env: the ParallelEnv the team plays in.
        side: ``"left"`` or ``"right"``.
        seed: seed of the policy's random generator.

    Raises:
        ValueError: an unknown side, or an env whose side has no agents.
    """

    name: ClassVar[str] = "base"

    def __init__(self, env: Any, side: str, seed: int | None = None) -> None:
        if side not in SIDES:
            raise ValueError(f"side must be 'left' or 'right', got {side!r}")
        self.env = unwrap(env)
        self.side = side
        prefix = f"{side}_"
        self.agents: list[str] = [
            a for a in self.env.possible_agents if a.startswith(prefix)
        ]
        if not self.agents:
            raise ValueError(
                f"the env has no {side} agents ({self.env.possible_agents})"
            )
        self.params = self.env.params
        self.obs_kind = self.env.observation_kind
        self.action_kind = self.env.action_kind
        self._discrete = getattr(self.action_kind, "name", "") == "discrete"
        self._table: list[commands.PlayerCommand | None] | None = None
        self.seed = seed
        self.rng = np.random.default_rng(seed)

    def reset(self, seed: int | None = None) -> None:
        """Start an episode; reseed the generator (``None``: keep the constructor's seed)."""
        self.rng = np.random.default_rng(self.seed if seed is None else seed)

    def act(self, observations: Mapping[str, np.ndarray]) -> dict[str, Any]:
        raise NotImplementedError

    # ----------------------------------------------------------------------- helpers
    def own(self, observations: Mapping[str, np.ndarray]) -> list[str]:
        """This team's agents that have an observation, in uniform order."""
        return [a for a in self.agents if a in observations]

    def decode(self, observations: Mapping[str, np.ndarray], agents: list[str]) -> Any:
        """One batched decode of the agents' observations (leading axis: ``agents``)."""
        if getattr(self.obs_kind, "name", "full") != "full":
            raise ValueError(
                f"{type(self).__name__} needs obs_kind='full', got "
                f"{self.obs_kind.name!r}"
            )
        return self.obs_kind.decode(np.stack([observations[a] for a in agents]))

    def encode(self, cmd: commands.PlayerCommand | None) -> Any:
        """The env action of a typed command (``None``: the no-op). With the discrete
        action kind the nearest table entry is used."""
        if not self._discrete:
            return self.action_kind.encode(cmd)
        if self._table is None:
            n = self.action_kind.space.n
            self._table = [self.action_kind.decode(i) for i in range(n)]
        return nearest_discrete(cmd, self._table)


def nearest_discrete(
    cmd: commands.PlayerCommand | None, table: list[commands.PlayerCommand | None]
) -> int:
    """The id of the ``"discrete"`` table entry closest to ``cmd`` (same command kind).

    Args:
        cmd: a typed command (``None``: the no-op, id 0).
        table: the typed command of every id (``action_kind.decode(i)``).
    """
    if cmd is None or (isinstance(cmd, commands.Dash) and cmd.power < 25.0):
        return 0
    best, best_d = 0, np.inf
    for i, entry in enumerate(table):
        if type(entry) is not type(cmd):
            continue
        # (the isinstance checks of entry repeat the type test above, for mypy)
        if isinstance(cmd, commands.Turn) and isinstance(entry, commands.Turn):
            d = abs(cmd.moment - entry.moment)
        elif isinstance(cmd, (commands.Dash, commands.Kick)) and isinstance(
            entry, (commands.Dash, commands.Kick)
        ):
            da = ((cmd.direction - entry.direction + 180.0) % 360.0) - 180.0
            d = abs(cmd.power - entry.power) / 100.0 + abs(da) / 45.0
        elif isinstance(cmd, (commands.Tackle, commands.Catch)) and isinstance(
            entry, (commands.Tackle, commands.Catch)
        ):
            d = abs(cmd.direction - entry.direction)
        else:
            continue
        if d < best_d:
            best, best_d = i, d
    return best


__all__ = ["SIDES", "Policy", "TeamPolicy", "nearest_discrete", "unwrap"]
