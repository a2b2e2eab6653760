"""Cloning a 3v3 team with one shared policy (``options`` prior): what the labels can
and cannot express."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("sb3_contrib")

from training.imitation import play_demo  # noqa: E402
from training.train import TrainConfig  # noqa: E402


def _demo(cycles: int = 300):
    cfg = TrainConfig(scenario="3v3", prior="options", n_envs=1, bc_max_cycles=cycles)
    cfg.check()
    return play_demo(cfg, 0, 10**6, "action_map")


def _goalie(obs: np.ndarray) -> bool:
    return bool(obs[7] > 0.5)  # the self block's goalie flag (soccer_env.observations)


def test_the_shared_policy_sees_who_it_is_and_its_own_pass_is_masked():
    """One policy for three players: the goalie flag is in the observation, and a
    player's pass to its own slot is never legal, so a Pass_j logit that means "the
    other field player" picks the right teammate for either field player."""
    demos = _demo(200)
    masks = np.stack(demos.mask)
    goalie = np.asarray([_goalie(o) for o in demos.obs])
    assert goalie.sum() == len(demos) // 3  # left_1 of three players
    # states are stored player by player, in the order left_1, left_2, left_3
    own = np.tile(np.arange(3), len(demos) // 3)
    assert not masks[np.arange(len(demos)), 1 + own].any()  # Pass_own never legal


def test_the_goalies_choices_are_legal_options():
    """The options mask gives the goalie its own enter conditions (the arbiter's
    GOALIE_TASKS: enter_goalie_catch_ball, enter_goalie_defloc); with the field players'
    ones 163 of 300 cycles' goalie labels were illegal options."""
    demos = _demo(300)
    # every task the action-map team's players choose is an option the mask allows
    # (the goalie's hand catch aside, which the options cannot express)
    assert demos.fallbacks == 0, demos.fallbacks
