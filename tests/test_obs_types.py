"""The full observation with heterogeneous types: each player's type in its block."""

from __future__ import annotations

import numpy as np
import pytest

import soccer_env
from soccer_env.obs_types import TYPE_FEATURES


def test_default_types_keep_the_plain_full_layout():
    e = soccer_env.parallel_env("3v3", max_cycles=5)
    obs, _ = e.reset(seed=0)
    assert type(e.observation_kind).__name__ == "FullObservation"
    assert obs["left_1"].shape == (124,)


def test_heterogeneous_types_are_observed():
    e = soccer_env.parallel_env("3v3", player_types="hetero", max_cycles=5)
    obs, _ = e.reset(seed=0)
    sim = e.sim
    assert obs["left_1"].shape == (124 + 6 * len(TYPE_FEATURES),)
    for agent in e.agents:
        assert e.observation_space(agent).contains(obs[agent])
    speed = TYPE_FEATURES.index("speed_max")
    dpr = TYPE_FEATURES.index("dash_power_rate")
    v = e.decode_observation(
        obs["left_2"]
    )  # left_2: itself, then left_1, left_3, the right team
    i = sim.index("left", 2)
    assert v.self_type[speed] == pytest.approx(
        sim.speed_max[1 + i] / sim.params.player_speed_max
    )
    assert v.self_type[dpr] == pytest.approx(
        sim.dash_power_rate[i] / sim.params.dash_power_rate
    )
    assert sim.player_type[i] != 0 and not np.allclose(v.self_type, 1.0)
    goalie = sim.index("left", 1)  # the goalie keeps the default type: all ones
    assert sim.player_type[goalie] == 0 and np.allclose(v.mates_type[0], 1.0)
    j = sim.index("right", 3)
    assert v.opps_type[2][dpr] == pytest.approx(
        sim.dash_power_rate[j] / sim.params.dash_power_rate
    )
    # the right team sees the same table for its own players
    w = e.decode_observation(obs["right_3"])
    assert np.allclose(w.self_type, v.opps_type[2], atol=1e-6)


def test_explicit_type_ids_and_empty_slots():
    e = soccer_env.parallel_env(
        "1v1", player_types=[0, 7], max_cycles=5, obs_team_slots=2
    )
    obs, _ = e.reset(seed=0)
    v = e.decode_observation(obs["left_1"])
    assert np.allclose(v.self_type, 1.0)
    assert not np.allclose(v.opps_type[0], 1.0)
    assert np.all(v.mates_type == 0.0) and np.all(v.opps_type[1] == 0.0)  # empty slots
