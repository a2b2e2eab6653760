"""The PettingZoo API of the soccer env: PettingZoo's own test helpers, registry, errors."""

from __future__ import annotations

import os
import pickle
import warnings

import numpy as np
import pettingzoo
import pytest
from pettingzoo.test import (
    api_test,
    max_cycles_test,
    parallel_api_test,
    render_test,
    seed_test,
)
from pettingzoo.utils.conversions import parallel_to_aec

import soccer_env
from soccer_env.commands import Dash
from soccer_env.env import SoccerParallelEnv
from soccer_env.scenarios import list_scenarios

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")  # render_test opens a "human" window

SMALL = {"scenario": "3v3", "max_cycles": 200}


def test_parallel_api_test_passes():
    parallel_api_test(soccer_env.parallel_env("3v3"), num_cycles=300)


@pytest.mark.parametrize("kind", ["commands", "discrete"])
def test_parallel_api_test_without_referee(kind):
    parallel_api_test(
        soccer_env.parallel_env("1v1", referee=False, action_kind=kind), num_cycles=200
    )


def test_api_test_on_the_aec_form():
    api_test(soccer_env.env("3v3", max_cycles=150), num_cycles=150)


def test_api_test_with_unequal_teams():
    api_test(soccer_env.env("academy_3_vs_1_with_keeper"), num_cycles=100)


def test_seed_test_on_the_aec_form():
    seed_test(lambda: soccer_env.env("1v1", max_cycles=100), num_cycles=100)


def test_seed_test_catches_a_different_seed():
    """The seed test can fail: two envs that differ only in their noise draw diverge."""
    e1 = soccer_env.parallel_env("1v1", max_cycles=50)
    e2 = soccer_env.parallel_env("1v1", max_cycles=50)
    e1.reset(seed=1)
    e2.reset(seed=2)
    a = {agent: e1.action_kind.encode(Dash(100.0, 0.0)) for agent in e1.agents}
    o1, o2 = e1.step(a)[0], e2.step(a)[0]
    assert not np.array_equal(o1["left_1"], o2["left_1"])


def test_max_cycles_test_on_the_module():
    max_cycles_test(soccer_env)


def test_render_test_when_the_renderer_is_there():
    pytest.importorskip("PIL")
    pytest.importorskip("pygame")
    render_test(lambda render_mode=None: soccer_env.env("1v1", render_mode=render_mode))


def test_rgb_array_frame():
    pytest.importorskip("PIL")
    e = soccer_env.parallel_env("1v1", render_mode="rgb_array")
    e.reset(seed=0)
    frame = e.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.std() > 0  # not a blank image


def test_render_without_mode_warns_and_returns_none():
    e = soccer_env.parallel_env("1v1")
    e.reset(seed=0)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert e.render() is None
    assert caught


def test_bad_render_mode():
    with pytest.raises(ValueError, match="render_mode"):
        soccer_env.parallel_env("1v1", render_mode="ansi")


@pytest.mark.parametrize("kind", ["parallel", "aec"])
def test_registry_make(kind):
    e = pettingzoo.make(kind, "soccer_env/Soccer-v0", scenario="3v3", max_cycles=7)
    if kind == "parallel":
        assert isinstance(e, pettingzoo.ParallelEnv)
        e.reset(seed=0)
        for _ in range(7):
            out = e.step({a: e.action_space(a).sample() for a in e.agents})
        assert all(out[3].values()) and e.agents == []
    else:
        assert isinstance(e, pettingzoo.AECEnv)
        e.reset(seed=0)
    assert e.unwrapped.max_cycles == 7
    assert e.unwrapped.possible_agents == [f"left_{u}" for u in (1, 2, 3)] + [
        f"right_{u}" for u in (1, 2, 3)
    ]


def test_factories_and_raw_env():
    assert isinstance(soccer_env.parallel_env("1v1"), SoccerParallelEnv)
    raw = soccer_env.raw_env("1v1")
    assert isinstance(raw, pettingzoo.AECEnv)
    assert isinstance(soccer_env.env("1v1"), pettingzoo.AECEnv)
    assert raw.unwrapped is not raw and isinstance(raw.unwrapped, SoccerParallelEnv)


def test_agents_goalies_and_roster():
    e = soccer_env.parallel_env("11v11")
    assert e.possible_agents == [f"left_{u}" for u in range(1, 12)] + [
        f"right_{u}" for u in range(1, 12)
    ]
    e.reset(seed=0)
    assert e.sim.goalie.tolist() == [True] + [False] * 10 + [True] + [False] * 10
    e = soccer_env.parallel_env(team_size_left=2, team_size_right=4, goalies=False)
    assert e.possible_agents == ["left_1", "left_2"] + [
        f"right_{u}" for u in range(1, 5)
    ]
    e.reset(seed=0)
    assert not e.sim.goalie.any()


@pytest.mark.parametrize("scenario", list_scenarios())
def test_every_scenario_runs_with_observations_in_space(scenario):
    e = soccer_env.parallel_env(scenario, max_cycles=60)
    obs, infos = e.reset(seed=3)
    space = e.observation_space(e.possible_agents[0])
    assert set(obs) == set(e.possible_agents) == set(infos)
    assert all(space.contains(o) for o in obs.values())
    for a in e.possible_agents:
        e.action_space(a).seed(7)
    steps = 0
    while e.agents:
        obs, rew, term, trunc, _info = e.step(
            {a: e.action_space(a).sample() for a in e.agents}
        )
        steps += 1
        for a, o in obs.items():
            assert o.dtype == np.float32 and space.contains(o), (scenario, steps, a)
            assert isinstance(rew[a], float) and np.isfinite(rew[a])
        assert len(set(term.values())) == 1 and len(set(trunc.values())) == 1
    assert steps <= 60
    assert e.state_space.contains(e.state())


def test_spaces_are_shared_and_the_same_object():
    e = soccer_env.parallel_env("3v3")
    spaces = {id(e.observation_space(a)) for a in e.possible_agents}
    assert len(spaces) == 1
    assert e.observation_space("left_1") is e.observation_space("left_1")
    assert e.action_space("right_3") is e.action_space("left_1")
    assert np.isfinite(e.observation_space("left_1").low).all()
    assert np.isfinite(e.observation_space("left_1").high).all()
    with pytest.raises(ValueError, match="left_9"):
        e.observation_space("left_9")


def test_truncation_at_max_cycles():
    e = soccer_env.parallel_env("3v3", max_cycles=5)
    e.reset(seed=0)
    for t in range(5):
        _obs, _rew, term, trunc, info = e.step({})
        if t < 4:
            assert not any(trunc.values()) and e.agents
            assert all("TimeLimit.truncated" not in i for i in info.values())
    assert all(trunc.values()) and not any(term.values())
    assert all(i["TimeLimit.truncated"] is True for i in info.values())
    assert e.agents == []


def test_step_before_reset_and_after_the_end():
    e = soccer_env.parallel_env("1v1", max_cycles=2)
    with pytest.raises(RuntimeError, match="reset"):
        e.step({})
    e.reset(seed=0)
    e.step({})
    e.step({})
    with pytest.raises(RuntimeError, match="ended"):
        e.step({})
    e.reset()
    e.step({})  # usable again


def test_unknown_agent_nan_and_wrong_shape_name_the_agent():
    e = soccer_env.parallel_env("1v1")
    e.reset(seed=0)
    ok = e.action_space("left_1").sample()
    with pytest.raises(ValueError, match="left_7"):
        e.step({"left_1": ok, "left_7": ok})
    bad = ok.copy()
    bad[7] = np.nan
    with pytest.raises(ValueError, match="right_1"):
        e.step({"left_1": ok, "right_1": bad})
    bad[7] = np.inf
    with pytest.raises(ValueError, match="left_1"):
        e.step({"left_1": bad})
    with pytest.raises(ValueError, match="right_1.*shape"):
        e.step({"left_1": ok, "right_1": ok[:5]})
    with pytest.raises(ValueError, match="right_1"):
        e.step({"left_1": ok, "right_1": "dash"})
    with pytest.raises(ValueError, match="dict"):
        e.step([ok, ok])
    assert np.isfinite(e.sim.pos).all() and e.sim.cycle == 0  # nothing was applied
    e.step({"left_1": ok, "right_1": ok})


def test_discrete_bad_ids_name_the_agent():
    e = soccer_env.parallel_env("1v1", action_kind="discrete")
    e.reset(seed=0)
    for bad in (56, -1, 2.0, np.nan, True, "3"):
        with pytest.raises(ValueError, match="right_1"):
            e.step({"left_1": 0, "right_1": bad})
    e.step({"left_1": np.int64(5), "right_1": np.array(3)})


def test_missing_agents_do_nothing():
    """Leaving an agent out is the same as giving it the no-op."""
    e1 = soccer_env.parallel_env("3v3", max_cycles=100)
    e2 = soccer_env.parallel_env("3v3", max_cycles=100)
    e1.reset(seed=5)
    e2.reset(seed=5)
    noop = e1.action_kind.encode(None)
    dash = e1.action_kind.encode(Dash(100.0, 30.0))
    for _ in range(30):
        o1 = e1.step({"left_2": dash, "right_3": None})[0]
        o2 = e2.step({a: (dash if a == "left_2" else noop) for a in e2.agents})[0]
        for a in o1:
            assert np.array_equal(o1[a], o2[a])
    assert np.array_equal(e1.sim.pos, e2.sim.pos)
    assert not np.allclose(e1.sim.pos[2], e1.sim.pos[2] * 0)  # left_2 did move


def test_out_of_range_actions_are_clipped_like_the_server():
    e1 = soccer_env.parallel_env("1v1", noise=False, referee=False)
    e2 = soccer_env.parallel_env("1v1", noise=False, referee=False)
    e1.reset(seed=0)
    e2.reset(seed=0)
    big = e1.action_kind.encode(Dash(100.0, 0.0)).astype(np.float64)
    big[6] = 50.0  # far beyond +1: full power
    clipped = e2.action_kind.encode(Dash(100.0, 0.0))
    for _ in range(5):
        e1.step({"left_1": big})
        e2.step({"left_1": clipped})
    assert np.array_equal(e1.sim.pos, e2.sim.pos)


def test_pickle_round_trip():
    e = soccer_env.parallel_env("3v3", max_cycles=33, use_offside=True)
    e2 = pickle.loads(pickle.dumps(e))
    assert e2.max_cycles == 33 and e2.config == e.config
    o1, _ = e.reset(seed=4)
    o2, _ = e2.reset(seed=4)
    assert all(np.array_equal(o1[a], o2[a]) for a in o1)


def test_reset_options():
    e = soccer_env.parallel_env("1v1", referee=False)
    _obs, _ = e.reset(
        seed=0, options={"start": {"mode": "play_on", "ball": [10.0, 5.0]}}
    )
    assert e.sim.pos[0].tolist() == [10.0, 5.0]
    with warnings.catch_warnings(record=True):
        warnings.simplefilter("always")
        e.reset(seed=0, options={"nonsense": 1})
    assert e.sim.pos[0].tolist() == [0.0, 0.0]
    with pytest.raises(ValueError, match="start.ball"):
        e.reset(options={"start": {"ball": [np.nan, 0.0]}})


def test_aec_and_parallel_agree():
    par = soccer_env.parallel_env("1v1", max_cycles=20)
    aec = parallel_to_aec(soccer_env.parallel_env("1v1", max_cycles=20))
    par.reset(seed=9)
    aec.reset(seed=9)
    a = par.action_kind.encode(Dash(80.0, 10.0))
    for _ in range(20):
        obs = par.step(dict.fromkeys(par.agents, a))[0]
        for agent in list(aec.agents):
            aec.step(a)
        for agent in obs:
            assert np.array_equal(aec.observe(agent), obs[agent])
