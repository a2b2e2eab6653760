"""The PPO ``RLModule`` of a learning team, and the masked variant of the priors.

The ``raw`` and ``maps_obs`` priors use RLlib's own ``DefaultPPOTorchRLModule`` (an
MLP actor and critic; a diagonal Gaussian over the ``Box`` commands, a categorical over
a ``Discrete`` action kind). The masked priors (``options``, ``grid``) observe a
``Dict`` space ``{"observations": Box, "action_mask": Box(0, 1, (n,))}``
(:func:`masked_space`); :class:`MaskedPPOTorchRLModule` runs the default networks on
``"observations"`` and adds ``log(mask)`` (clamped to ``FLOAT_MIN``) to the logits, so
an illegal action has probability 0 when sampling, in the PPO loss and when acting
deterministically — what sb3-contrib's ``MaskablePPO`` does for the SB3 engine.

:func:`module_spec` builds the ``RLModuleSpec`` of one team from the prior's spaces;
the same spec rebuilds a module from its weights in an env runner (self-play
snapshots) and from a checkpoint (:mod:`training.rllib_policy`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import gymnasium
import numpy as np
import torch
from ray.rllib.algorithms.ppo.torch.default_ppo_torch_rl_module import (
    DefaultPPOTorchRLModule,
)
from ray.rllib.core.columns import Columns
from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig
from ray.rllib.core.rl_module.rl_module import RLModule, RLModuleSpec
from ray.rllib.core.rl_module.torch.torch_rl_module import TorchRLModule
from ray.rllib.utils.torch_utils import FLOAT_MIN

if TYPE_CHECKING:
    from training.priors import Prior

OBS_KEY = "observations"
MASK_KEY = "action_mask"


def mask_width(space: gymnasium.spaces.Space) -> int:
    """The width of a masked prior's mask: the number of actions of its space.

    Raises:
        TypeError: ``space`` is not ``Discrete`` (a mask needs a list of actions).
    """
    if not isinstance(space, gymnasium.spaces.Discrete):
        raise TypeError(
            f"a masked prior needs a Discrete action space to mask, got {space}"
        )
    return int(space.n)


def legal_actions(prior: Prior, agent: str) -> np.ndarray:
    """The mask of ``agent``'s legal actions from a masked ``prior``.

    Raises:
        ValueError: the prior says it is maskable but gives no mask.
    """
    mask = prior.mask(agent)
    if mask is None:
        raise ValueError(
            f"the {prior.name!r} prior says it is maskable but gave no mask for "
            f"{agent}; give its class a mask() that returns the legal actions, or "
            "maskable = False"
        )
    return mask


def torch_module(module: RLModule | None, what: str) -> TorchRLModule:
    """``module`` as the torch module every module of this engine is (``what`` names
    where it came from in the error).

    Raises:
        ValueError: there is no module (``None``).
        TypeError: it is not a torch module (its weights are read as torch tensors).
    """
    if module is None:
        raise ValueError(f"{what}: no such RLModule")
    if not isinstance(module, TorchRLModule):
        raise TypeError(
            f"{what}: a {type(module).__name__}, not a torch RLModule; the RLlib engine "
            "trains and plays torch modules (framework='torch')"
        )
    return module


def masked_space(
    obs_space: gymnasium.spaces.Box, n_actions: int
) -> gymnasium.spaces.Dict:
    """The observation space of a masked prior: the observation and the legal actions."""
    return gymnasium.spaces.Dict(
        {
            OBS_KEY: obs_space,
            MASK_KEY: gymnasium.spaces.Box(0.0, 1.0, (n_actions,), np.float32),
        }
    )


class MaskedPPOTorchRLModule(DefaultPPOTorchRLModule):
    """PPO actor-critic on ``obs["observations"]`` with ``obs["action_mask"]`` applied
    to the action logits (module docs). The networks are built for the inner space."""

    def __init__(
        self, *args: Any, observation_space: Any = None, **kwargs: Any
    ) -> None:
        if not isinstance(observation_space, gymnasium.spaces.Dict) or set(
            observation_space.spaces
        ) != {OBS_KEY, MASK_KEY}:
            raise ValueError(
                "MaskedPPOTorchRLModule needs a Dict observation space with keys "
                f"{OBS_KEY!r} and {MASK_KEY!r} (training.rllib_module.masked_space), "
                f"got {observation_space}"
            )
        self._space_with_mask = observation_space
        super().__init__(*args, observation_space=observation_space[OBS_KEY], **kwargs)

    def setup(self) -> None:
        super().setup()
        # the networks are built; the module itself observes the Dict space
        self.observation_space = self._space_with_mask

    @staticmethod
    def _split(batch: dict[str, Any]) -> tuple[Any, dict[str, Any]]:
        obs = batch[Columns.OBS]
        if not isinstance(obs, dict):
            raise ValueError(
                f"the masked module needs observations {{{OBS_KEY!r}, {MASK_KEY!r}}}; "
                "got a plain tensor (is the env built with a masked prior?)"
            )
        return obs[MASK_KEY], {**batch, Columns.OBS: obs[OBS_KEY]}

    @staticmethod
    def _mask(out: dict[str, Any], mask: torch.Tensor) -> dict[str, Any]:
        inf_mask = torch.clamp(torch.log(mask), min=FLOAT_MIN)
        out[Columns.ACTION_DIST_INPUTS] = out[Columns.ACTION_DIST_INPUTS] + inf_mask
        return out

    def _forward(self, batch: dict[str, Any], **kwargs: Any) -> dict[str, Any]:
        mask, inner = self._split(batch)
        return self._mask(super()._forward(inner, **kwargs), mask)

    def _forward_train(self, batch: dict[str, Any], **kwargs: Any) -> dict[str, Any]:
        mask, inner = self._split(batch)
        return self._mask(super()._forward_train(inner, **kwargs), mask)

    def compute_values(self, batch: dict[str, Any], embeddings: Any = None) -> Any:
        if embeddings is None:
            _, batch = self._split(batch)
        return super().compute_values(batch, embeddings)


def module_spec(
    observation_space: gymnasium.spaces.Space,
    action_space: gymnasium.spaces.Space,
    hiddens: Sequence[int] = (128, 128),
) -> RLModuleSpec:
    """The spec of one team's PPO module: masked when the observation is the Dict of a
    masked prior, RLlib's default otherwise; ``hiddens``: the MLP layers (actor and
    critic, separate networks, tanh as in SB3's ``MlpPolicy``)."""
    masked = isinstance(observation_space, gymnasium.spaces.Dict)
    return RLModuleSpec(
        module_class=MaskedPPOTorchRLModule if masked else DefaultPPOTorchRLModule,
        observation_space=observation_space,
        action_space=action_space,
        model_config=DefaultModelConfig(
            fcnet_hiddens=list(hiddens),
            fcnet_activation="tanh",
            head_fcnet_hiddens=[],
            vf_share_layers=False,
        ),
    )


__all__ = [
    "MASK_KEY",
    "OBS_KEY",
    "MaskedPPOTorchRLModule",
    "legal_actions",
    "mask_width",
    "masked_space",
    "module_spec",
    "torch_module",
]
