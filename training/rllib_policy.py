"""An RLlib checkpoint as a team policy: the ``rllib:PATH`` policy spec.

``soccer train --engine rllib`` writes algorithm checkpoints (``OUT/RUN/final``,
``OUT/RUN/checkpoints/step_N``) with a sidecar :data:`SIDECAR` naming the prior, the
scenario and, per module id, the folder of its ``RLModule``. :class:`RLlibTeamPolicy`
loads one module (``RLModule.from_checkpoint``, no Ray instance needed) and plays every
agent of one side with it through the run's prior, like
:class:`training.opponents.SB3TeamPolicy` does for SB3 zips. ``PATH`` may be the
checkpoint folder, a run folder (its ``final``) or a module folder inside a checkpoint.

:func:`rllib_policy` is the ``rllib`` entry point of the ``soccer_env.policy_prefixes``
group (pyproject.toml), so ``soccer eval --left rllib:runs/x__s0/final --right
action_map`` and ``soccer rollout`` play it. A side takes the module of the same name
when the run trained one (``learners = "both"``), otherwise the run's only module
(observations are in each team's own frame, so a left-trained team plays on the right).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np
import torch
from ray.rllib.core.columns import Columns
from ray.rllib.core.rl_module.rl_module import RLModule
from ray.rllib.core.rl_module.torch.torch_rl_module import TorchRLModule

import agents
from training.priors import make_prior
from training.rllib_module import MASK_KEY, OBS_KEY, legal_actions, torch_module

SIDECAR = "soccer_policy.json"
"""the sidecar file inside a checkpoint folder"""


def write_sidecar(checkpoint: Path, **meta: Any) -> None:
    """Write the sidecar of an algorithm checkpoint (``modules``: id → module folder
    relative to the checkpoint, ``prior``, ``scenario``, ...)."""
    (checkpoint / SIDECAR).write_text(json.dumps(meta, indent=2, sort_keys=True))


def resolve_checkpoint(path: str | Path) -> tuple[Path, dict[str, Any]]:
    """The checkpoint folder of ``path`` and its sidecar.

    Raises:
        FileNotFoundError: no sidecar at ``path``, ``path/final`` or above a module
            folder (the message says what was looked for).
    """
    p = Path(path)
    for cand in (p, p / "final", *p.parents[:4]):
        if (cand / SIDECAR).is_file():
            return cand, json.loads((cand / SIDECAR).read_text())
    raise FileNotFoundError(
        f"no RLlib checkpoint at {str(p)!r} (looked for {SIDECAR} in it, in "
        f"{p / 'final'} and above it); train one with 'soccer train --engine rllib' "
        "and give its run folder or a checkpoint folder (OUT/RUN/final)"
    )


_MODULES: dict[tuple[str, int], TorchRLModule] = {}


def load_module(checkpoint: Path, meta: Mapping[str, Any], side: str) -> TorchRLModule:
    """The module that plays ``side`` (module docs), loaded once per folder and mtime."""
    modules: dict[str, str] = dict(meta["modules"])
    module_id = side if side in modules else sorted(modules)[0]
    folder = checkpoint / modules[module_id]
    if not folder.is_dir():
        raise FileNotFoundError(
            f"{checkpoint}: module folder {folder} is missing; is the checkpoint complete?"
        )
    key = (str(folder.resolve()), folder.stat().st_mtime_ns)
    if key not in _MODULES:
        module = torch_module(RLModule.from_checkpoint(folder), str(folder))
        module.eval()
        _MODULES[key] = module
    return _MODULES[key]


def actions_from_module(
    module: RLModule,
    obs: np.ndarray,
    mask: np.ndarray | None,
    action_space: gymnasium.spaces.Space,
    deterministic: bool = True,
    generator: np.random.Generator | None = None,
) -> np.ndarray:
    """One forward pass of ``module`` over a batch of observations (and masks): the
    most likely actions (``deterministic``) or samples, clipped to a ``Box`` space.

    The pass runs on one torch thread (the previous count is restored): a team's batch
    is a few rows, and torch's thread pool on a loaded machine made it 100x slower
    (213 ms against 1.2 ms per call, 3v3, measured on the 2-core VM)."""
    x: Any = torch.as_tensor(obs, dtype=torch.float32)
    if mask is not None:
        x = {OBS_KEY: x, MASK_KEY: torch.as_tensor(mask, dtype=torch.float32)}
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        with torch.no_grad():
            out = module.forward_inference({Columns.OBS: x})
            dist = module.get_inference_action_dist_cls().from_logits(
                out[Columns.ACTION_DIST_INPUTS]
            )
            if deterministic:
                act = dist.to_deterministic().sample()
            else:
                if generator is not None:
                    torch.manual_seed(int(generator.integers(0, 2**31 - 1)))
                act = dist.sample()
    finally:
        torch.set_num_threads(threads)
    if not isinstance(act, torch.Tensor):  # Ray types a sample as any framework's array
        raise TypeError(
            f"the module's action distribution sampled a {type(act).__name__}, "
            "not a torch tensor; the RLlib engine plays torch modules"
        )
    a = act.cpu().numpy()
    if isinstance(action_space, gymnasium.spaces.Box):
        a = np.clip(a, action_space.low, action_space.high).astype(np.float32)
    return a


class RLlibTeamPolicy:
    """An RLlib module playing every agent of one side (parameter sharing).

    Args:
        env: the ParallelEnv.
        side: ``"left"`` or ``"right"``.
        path: a checkpoint (module docs); ignored when ``module`` is given.
        seed: seeds the sampling generator (``deterministic=False`` only).
        deterministic: take the most likely action.
        module: an already built module (the learner's, a snapshot) to play instead.
        prior: the prior; required with ``module``, else the sidecar's.
        name: the name shown in results.
    """

    def __init__(
        self,
        env: Any,
        side: str,
        path: str | Path | None = None,
        seed: int | None = None,
        deterministic: bool = True,
        module: RLModule | None = None,
        prior: str | None = None,
        name: str | None = None,
    ) -> None:
        if module is None:
            if path is None:
                raise ValueError("RLlibTeamPolicy needs a checkpoint path or a module")
            checkpoint, meta = resolve_checkpoint(path)
            module = load_module(checkpoint, meta, side)
            prior = prior or meta.get("prior", "raw")
            name = (
                name
                or f"rllib:{meta.get('name', checkpoint.parent.name)}/{checkpoint.name}"
            )
        elif prior is None:
            raise ValueError("RLlibTeamPolicy(module=...) needs the module's prior")
        self.module = module
        self.prior = make_prior(prior, env, side)
        self.side = side
        self.agents = list(self.prior.agents)
        self.name = name or "rllib:module"
        self.deterministic = deterministic
        self._rng = np.random.default_rng(seed)
        inner = module.observation_space
        if inner is None:
            raise ValueError(f"{self.name}: the module has no observation space")
        if isinstance(inner, gymnasium.spaces.Dict):
            inner = inner[OBS_KEY]
        if inner.shape != self.prior.observation_space.shape:
            raise ValueError(
                f"{self.name}: the module observes {inner.shape} but the "
                f"{self.prior.name!r} prior in this scenario gives "
                f"{self.prior.observation_space.shape}; evaluate it in the scenario (team "
                "size) it was trained in"
            )

    def reset(self, seed: int | None = None) -> None:
        """Start an episode (the prior's team memory is cleared)."""
        self.prior.reset()
        if seed is not None:
            self._rng = np.random.default_rng(seed)

    def act(self, observations: Mapping[str, np.ndarray]) -> dict[str, Any]:
        """Actions of this side's agents present in ``observations``."""
        own = [a for a in self.agents if a in observations]
        if not own:
            return {}
        self.prior.begin(observations)
        obs = np.stack([self.prior.observe(a, observations[a]) for a in own])
        mask = (
            np.stack([legal_actions(self.prior, a) for a in own])
            if self.prior.maskable
            else None
        )
        acts = actions_from_module(
            self.module,
            obs,
            mask,
            self.prior.action_space,
            self.deterministic,
            self._rng,
        )
        return {a: self.prior.to_env(a, act) for a, act in zip(own, acts)}


def rllib_policy(
    path: str, *, env: Any, side: str, seed: int | None = None, **kw: Any
) -> RLlibTeamPolicy:
    """The ``rllib:`` prefix of ``agents.make_policy`` (entry point in pyproject.toml)."""
    return RLlibTeamPolicy(env, side, path, seed=seed, **kw)


agents.register_prefix("rllib", rllib_policy)  # also without the installed entry point

__all__ = [
    "SIDECAR",
    "RLlibTeamPolicy",
    "actions_from_module",
    "load_module",
    "resolve_checkpoint",
    "rllib_policy",
    "write_sidecar",
]
