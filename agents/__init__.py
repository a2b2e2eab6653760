"""Team policies for ``soccer_env``: the CAT Finland action-map team and baselines.

``make_policy(name, *, env, side, seed=None, **kw)`` builds a team policy by name (the
interface: :mod:`agents.base`); :func:`play_match` plays two of them against each other.

Registered policies:

* ``"action_map"`` — the action-map team of Riekki et al. (1998), :mod:`agents.action_map`;
* ``"chaser"`` — everybody runs to the ball and kicks it at the goal;
* ``"random"`` — uniform random actions;
* ``"action_map:see"`` — the action-map team playing from its own see / sense_body
  senses with a world model (:mod:`agents.world_see`), whatever the env's obs_kind.

Register more with :func:`register_policy`. A name ``PREFIX:ARG`` is built by the factory
registered for ``PREFIX`` (:func:`register_prefix`, or an installed package's entry point
in the group ``soccer_env.policy_prefixes``): ``training`` provides ``sb3:PATH``, a saved
Stable-Baselines3 model, without ``agents`` importing it.
"""

from __future__ import annotations

from collections.abc import Callable
from importlib.metadata import entry_points
from typing import Any

from agents.base import Policy, TeamPolicy

_REGISTRY: dict[str, Callable[..., Policy]] = {}
_PREFIXES: dict[str, Callable[..., Policy]] = {}
PREFIX_GROUP = "soccer_env.policy_prefixes"


def register_policy(name: str, factory: Callable[..., Policy]) -> None:
    """Make ``factory(env=..., side=..., seed=..., **kw)`` available as ``name``."""
    if not isinstance(name, str) or not name:
        raise ValueError(f"a policy name must be a non-empty string, got {name!r}")
    _REGISTRY[name] = factory


def register_prefix(prefix: str, factory: Callable[..., Policy]) -> None:
    """Make ``factory(arg, env=..., side=..., seed=..., **kw)`` build ``"prefix:arg"``."""
    if not isinstance(prefix, str) or not prefix.isidentifier():
        raise ValueError(f"a policy prefix must be an identifier, got {prefix!r}")
    _PREFIXES[prefix] = factory


def _prefix_factory(prefix: str) -> Callable[..., Policy]:
    if prefix not in _PREFIXES:
        for ep in entry_points(group=PREFIX_GROUP):
            if ep.name == prefix:
                _PREFIXES[prefix] = ep.load()
    if prefix not in _PREFIXES:
        known = sorted(
            {*_PREFIXES, *(ep.name for ep in entry_points(group=PREFIX_GROUP))}
        )
        hint = (
            " (sb3: needs the train extra: pip install -e '.[train]')"
            if prefix == "sb3"
            else ""
        )
        raise ValueError(
            f"unknown policy prefix {prefix + ':'!r}; known: {known}{hint}"
        )
    return _PREFIXES[prefix]


def list_policies() -> list[str]:
    """Names of the registered policies."""
    _builtin()
    return sorted(_REGISTRY)


def make_policy(
    name: str, *, env: Any, side: str, seed: int | None = None, **kw: Any
) -> Policy:
    """Build the team policy ``name`` for ``side`` ("left"/"right") of ``env``.

    Raises:
        ValueError: an unknown name (the message lists the known ones) or side.
    """
    _builtin()
    if isinstance(name, str) and ":" in name:
        prefix, arg = name.split(":", 1)
        return _prefix_factory(prefix)(arg, env=env, side=side, seed=seed, **kw)
    if name not in _REGISTRY:
        raise ValueError(
            f"unknown policy {name!r}; known: {sorted(_REGISTRY)} "
            "(or PREFIX:ARG, e.g. sb3:PATH)"
        )
    return _REGISTRY[name](env=env, side=side, seed=seed, **kw)


def _builtin() -> None:
    if "action_map" in _REGISTRY:
        return
    from agents.action_map import ActionMapPolicy
    from agents.baselines import ChaserPolicy, RandomPolicy

    _REGISTRY.setdefault("action_map", ActionMapPolicy)
    _REGISTRY.setdefault("chaser", ChaserPolicy)
    _REGISTRY.setdefault("random", RandomPolicy)
    from agents.world_see import see_policy

    _PREFIXES.setdefault(
        "action_map", see_policy
    )  # action_map:see, from its own senses


def play_match(*args: Any, **kwargs: Any) -> dict[str, Any]:
    """Play one match (see :func:`agents.match.play_match`)."""
    from agents.match import play_match as _play

    return _play(*args, **kwargs)


__all__ = [
    "Policy",
    "TeamPolicy",
    "list_policies",
    "make_policy",
    "play_match",
    "register_policy",
    "register_prefix",
]
