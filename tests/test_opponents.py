"""training.opponents: the SB3 team policy's errors."""

from __future__ import annotations

import pytest

import soccer_env
from training.opponents import SB3TeamPolicy


def test_a_maskable_model_with_a_prior_that_masks_nothing_is_a_clear_error():
    env = soccer_env.parallel_env("1v1", max_cycles=5)
    obs, _ = env.reset(seed=0)

    class MaskablePPO:  # the class name is what SB3TeamPolicy checks
        observation_space = env.observation_space("left_1")

    team = SB3TeamPolicy(env, "left", "fake.zip", model=MaskablePPO(), prior="raw")
    with pytest.raises(ValueError, match="prior masks nothing"):
        team.act(obs)
