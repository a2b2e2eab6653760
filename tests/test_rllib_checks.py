"""The RLlib engine's checks where Ray's types are wider than what the engine uses:
a masked prior's space and masks, torch modules, a module's observation space and the
algorithm's env runners are named errors instead of an ``AttributeError`` deep inside.

Skipped where the ``rllib`` extra is not installed (``pip install -e ".[rllib]"``).
"""

from __future__ import annotations

import types
from typing import Any

import gymnasium
import numpy as np
import pytest

pytest.importorskip(
    "ray.rllib", reason="needs the rllib extra: pip install -e '.[rllib]'"
)

from training.rllib_config import RLlibTrainConfig  # noqa: E402
from training.rllib_env import SoccerMultiAgentEnv  # noqa: E402
from training.rllib_module import (  # noqa: E402
    legal_actions,
    mask_width,
    module_spec,
    torch_module,
)
from training.rllib_policy import RLlibTeamPolicy  # noqa: E402
from training.rllib_train import push_snapshots  # noqa: E402

SMOKE = {"scenario": "1v1", "env": {"max_cycles": 30}}


def _no_mask(agent: str) -> Any:
    return None


def test_the_learners_are_the_env_agents_by_name() -> None:
    env = SoccerMultiAgentEnv({**SMOKE, "learners": "both"})
    assert env.learners == env.agents == env.possible_agents == ["left_1", "right_1"]
    obs, infos = env.reset(seed=0)
    assert list(obs) == list(infos) == env.learners


def test_a_mask_needs_a_discrete_space() -> None:
    assert mask_width(gymnasium.spaces.Discrete(7)) == 7
    with pytest.raises(TypeError, match="needs a Discrete action space.*Box"):
        mask_width(gymnasium.spaces.Box(-1.0, 1.0, (3,)))


def test_a_maskable_prior_without_a_mask_is_a_named_error() -> None:
    env = SoccerMultiAgentEnv({**SMOKE, "prior": "options"})
    prior = env.priors["left"]
    env.reset(seed=0)
    assert legal_actions(prior, "left_1").dtype == bool
    prior.mask = _no_mask  # type: ignore[method-assign]
    with pytest.raises(ValueError, match="'options' prior says it is maskable but"):
        env.reset(seed=0)
    spec = module_spec(env.observation_spaces["left_1"], env.action_spaces["left_1"])
    team = RLlibTeamPolicy(env.env, "left", module=spec.build(), prior="options")
    team.prior.mask = _no_mask  # type: ignore[method-assign]
    obs, _ = env.env.reset(seed=0)
    with pytest.raises(ValueError, match="gave no mask for left_1"):
        team.act(obs)


def test_modules_are_torch_modules() -> None:
    env = SoccerMultiAgentEnv(SMOKE)
    module = module_spec(
        env.observation_spaces["left_1"], env.action_spaces["left_1"]
    ).build()
    assert torch_module(module, "m") is module
    with pytest.raises(ValueError, match="the learner's module 'left': no such"):
        torch_module(None, "the learner's module 'left'")
    with pytest.raises(TypeError, match="ckpt: a SimpleNamespace, not a torch"):
        torch_module(types.SimpleNamespace(), "ckpt")  # type: ignore[arg-type]


def test_a_module_without_an_observation_space_is_a_named_error() -> None:
    env = SoccerMultiAgentEnv(SMOKE)
    module = module_spec(
        env.observation_spaces["left_1"], env.action_spaces["left_1"]
    ).build()
    module.observation_space = None
    with pytest.raises(ValueError, match="the module has no observation space"):
        RLlibTeamPolicy(env.env, "left", module=module, prior="raw")


def test_snapshots_need_env_runners() -> None:
    algo = types.SimpleNamespace(env_runner_group=None)
    with pytest.raises(RuntimeError, match="no env runners to send the snapshots"):
        push_snapshots(algo, RLlibTrainConfig(), {})  # type: ignore[arg-type]


def test_actions_from_a_module_are_torch_tensors() -> None:
    from training.rllib_policy import actions_from_module

    class Dist:
        @classmethod
        def from_logits(cls, logits: Any) -> Dist:
            return cls()

        def to_deterministic(self) -> Dist:
            return self

        def sample(self) -> np.ndarray:
            return np.zeros(1)

    fake = types.SimpleNamespace(
        forward_inference=lambda batch: {"action_dist_inputs": None},
        get_inference_action_dist_cls=lambda: Dist,
    )
    space = gymnasium.spaces.Discrete(3)
    with pytest.raises(TypeError, match="sampled a ndarray, not a torch tensor"):
        actions_from_module(fake, np.zeros((1, 4)), None, space)  # type: ignore[arg-type]
