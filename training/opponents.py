"""Policy specs: a registered team policy by name, or a saved SB3 model ``"sb3:PATH"``.

:func:`make_team_policy` turns a spec into an object with the team-policy interface of
:mod:`agents.base` (``reset(seed)``, ``act(observations)``), so scripted teams and
learned ones are interchangeable as opponents, teammates and in ``soccer eval``.

A model saved by ``soccer train`` is a zip (``model.zip``) with a sidecar
``model.json`` (:func:`save_model_meta`) naming the algorithm and the prior (with its
settings ``prior_maps`` and ``prior_goalie_hands``, defaults ``"fast"`` and ``false``
where the sidecar has none); without a sidecar the algorithm is guessed (MaskablePPO,
then PPO) and the prior is ``"raw"``.
SB3 is imported only for ``sb3:`` specs.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

import agents
from training.priors import make_prior, prior_kwargs


def meta_path(model_path: str | Path) -> Path:
    """The sidecar JSON of a saved model (``x.zip`` → ``x.json``)."""
    p = Path(model_path)
    return (
        p.with_suffix(".json") if p.suffix == ".zip" else p.with_name(p.name + ".json")
    )


def save_model_meta(model_path: str | Path, **meta: Any) -> None:
    """Write the sidecar of a saved model: ``algo``, ``prior``, ``scenario``, ..."""
    meta_path(model_path).write_text(json.dumps(meta, indent=2, sort_keys=True))


def load_model_meta(model_path: str | Path) -> dict[str, Any]:
    """The sidecar of a saved model (``{}`` if there is none)."""
    p = meta_path(model_path)
    return json.loads(p.read_text()) if p.is_file() else {}


def resolve_model_path(path: str | Path) -> Path:
    """``path``, or ``path.zip`` if only that exists.

    Raises:
        FileNotFoundError: neither exists (the message says what was looked for).
    """
    p = Path(path)
    if p.is_file():
        return p
    if p.with_suffix(".zip").is_file():
        return p.with_suffix(".zip")
    raise FileNotFoundError(
        f"no saved model at {str(p)!r} (nor {p!s}.zip); train one with "
        "'soccer train' or give the path of a model.zip"
    )


_MODELS: dict[tuple[str, int, str | None], Any] = {}


def load_sb3_model(path: str | Path, algo: str | None = None) -> Any:
    """Load a saved PPO or MaskablePPO model on the CPU (cached by path and mtime:
    prediction is stateless, so one loaded model serves every match)."""
    path = resolve_model_path(path)
    algo = algo or load_model_meta(path).get("algo")
    key = (str(path.resolve()), path.stat().st_mtime_ns, algo)
    if key not in _MODELS:
        _MODELS[key] = _load(path, algo)
    return _MODELS[key]


def _load(path: Path, algo: str | None) -> Any:
    from stable_baselines3 import PPO

    if algo == "PPO":
        return PPO.load(path, device="cpu")
    from sb3_contrib import MaskablePPO

    if algo == "MaskablePPO":
        return MaskablePPO.load(path, device="cpu")
    try:
        return MaskablePPO.load(path, device="cpu")
    except Exception:  # noqa: BLE001 - not a MaskablePPO zip: try the plain one
        return PPO.load(path, device="cpu")


class SB3TeamPolicy:
    """A saved SB3 model playing every agent of one side (parameter sharing).

    Args:
        env: the ParallelEnv.
        side: ``"left"`` or ``"right"``.
        path: the model zip (its sidecar names the prior).
        seed: kept for the interface (the model acts deterministically unless
            ``deterministic=False``, then it samples from torch's generator).
        deterministic: take the most likely action.
        model: an already loaded model (``path`` then only names it, but where it is
            a saved zip with a sidecar, the sidecar's prior settings apply).
        prior: the prior, if the sidecar is missing or to override it.
        prior_maps, prior_goalie_hands: the prior's settings
            (:func:`training.priors.prior_kwargs`); ``None``: the sidecar's where it
            names the same prior, else the defaults (``"fast"``, ``False``).
    """

    def __init__(
        self,
        env: Any,
        side: str,
        path: str | Path,
        seed: int | None = None,
        deterministic: bool = True,
        model: Any = None,
        prior: str | None = None,
        prior_maps: str | None = None,
        prior_goalie_hands: bool | None = None,
    ) -> None:
        self.path = str(path)
        if model is None:
            meta = load_model_meta(resolve_model_path(path))
        else:
            meta = load_model_meta(path) if Path(path).is_file() else {}
        self.model = (
            model if model is not None else load_sb3_model(path, meta.get("algo"))
        )
        name = prior or meta.get("prior", "raw")
        # the sidecar's settings belong to the sidecar's prior
        own = meta if meta.get("prior", "raw") == name else {}
        try:
            kwargs = prior_kwargs(
                name,
                prior_maps if prior_maps is not None else own.get("prior_maps", "fast"),
                prior_goalie_hands
                if prior_goalie_hands is not None
                else own.get("prior_goalie_hands", False),
            )
        except ValueError as exc:
            raise ValueError(f"{self.path}: {exc}") from None
        self.prior = make_prior(name, env, side, **kwargs)
        self.side = side
        self.agents = list(self.prior.agents)
        self.name = f"sb3:{Path(self.path).stem}"
        self.deterministic = deterministic
        self.seed = seed
        self._maskable = type(self.model).__name__ == "MaskablePPO"
        if self.model.observation_space.shape != self.prior.observation_space.shape:
            raise ValueError(
                f"{self.path}: the model observes {self.model.observation_space.shape} but "
                f"the {self.prior.name!r} prior in this scenario gives "
                f"{self.prior.observation_space.shape}; evaluate it in the scenario (team "
                "size) it was trained in"
            )

    def reset(self, seed: int | None = None) -> None:
        """Start an episode (the prior's team memory is cleared)."""
        self.prior.reset()

    def act(self, observations: Mapping[str, np.ndarray]) -> dict[str, Any]:
        """Actions of this side's agents present in ``observations``."""
        own = [a for a in self.agents if a in observations]
        if not own:
            return {}
        self.prior.begin(observations)
        obs = np.stack([self.prior.observe(a, observations[a]) for a in own])
        kw: dict[str, Any] = {"deterministic": self.deterministic}
        if self._maskable:
            masks = [self.prior.mask(a) for a in own]
            if any(m is None for m in masks):
                raise ValueError(
                    f"the MaskablePPO model needs action masks, but the {self.prior.name!r} "
                    "prior masks nothing; load it with a prior that has masks (e.g. options)"
                )
            kw["action_masks"] = np.stack([m for m in masks if m is not None])
        actions, _ = self.model.predict(obs, **kw)
        return {a: self.prior.to_env(a, act) for a, act in zip(own, actions)}


def sb3_policy(
    path: str, *, env: Any, side: str, seed: int | None = None, **kw: Any
) -> SB3TeamPolicy:
    """The ``sb3:`` prefix of ``agents.make_policy`` (entry point in pyproject.toml)."""
    return SB3TeamPolicy(env, side, path, seed=seed, **kw)


agents.register_prefix("sb3", sb3_policy)  # also without the installed entry point


def make_team_policy(
    spec: str, *, env: Any, side: str, seed: int | None = None, **kw: Any
) -> Any:
    """A team policy from a spec: a registered name (``agents.list_policies()``) or
    ``"sb3:PATH"`` (a saved model)."""
    if not isinstance(spec, str) or not spec:
        raise ValueError(f"a policy spec must be a name or 'sb3:PATH', got {spec!r}")
    return agents.make_policy(spec, env=env, side=side, seed=seed, **kw)


__all__ = [
    "SB3TeamPolicy",
    "load_model_meta",
    "load_sb3_model",
    "make_team_policy",
    "meta_path",
    "resolve_model_path",
    "save_model_meta",
    "sb3_policy",
]
