"""Scenarios and configuration: the shipped files, overrides, validation, start states."""

from __future__ import annotations

import dataclasses
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import soccer_env
from soccer_env import commands
from soccer_env.config import ENV_KEYS, EnvConfig, StartConfig, make_config, read_toml
from soccer_env.params import ServerParams
from soccer_env.scenarios import CONFIG_DIR, formation, list_scenarios, scenario_path

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

SCENARIOS = [
    "11v11",
    "5v5",
    "3v3",
    "1v1",
    "academy_empty_goal",
    "academy_run_to_score",
    "academy_run_to_score_with_keeper",
    "academy_3_vs_1_with_keeper",
    "academy_penalty",
]


def test_the_scenarios_are_all_there_and_documented():
    assert sorted(SCENARIOS) == list_scenarios()
    for name in SCENARIOS:
        text = scenario_path(name).read_text()
        header = text.split("\n[")[0]
        for word in ("Teams:", "Start:", "Episode end:"):
            assert word in header, (name, word)
        cfg = make_config(name)
        assert cfg.scenario == name and cfg.description


def test_default_toml_lists_the_defaults():
    data = tomllib.loads((CONFIG_DIR / "env" / "default.toml").read_text())
    d = EnvConfig()
    listed = [k for k in ENV_KEYS if k not in ("scenario", "description")]
    assert data["env"] == {k: getattr(d, k) for k in listed}
    assert data["server"] == dict(d.server) == {}
    assert data["rewards"] == dict(d.rewards)
    start = {
        k: (list(v) if isinstance(v, tuple) else v)
        for k, v in dataclasses.asdict(StartConfig()).items()
        if v is not None
    }
    assert data["start"] == start
    assert (
        make_config(CONFIG_DIR / "env" / "default.toml").replace(scenario="default")
        == d
    )


def test_full_match_scenario():
    cfg = make_config("11v11")
    p = cfg.params()
    assert (cfg.team_size_left, cfg.team_size_right, cfg.goalies) == (11, 11, (1, 1))
    assert (
        p.half_time_cycles == 3000 and p.nr_normal_halfs == 2 and p.nr_extra_halfs == 0
    )
    assert cfg.referee and cfg.start.mode == "kick_off"


@pytest.mark.parametrize("name", ["11v11", "5v5", "3v3", "1v1"])
def test_kick_off_start(name):
    e = soccer_env.parallel_env(name)
    e.reset(seed=0)
    sim = e.sim
    assert sim.play_mode == "kick_off_l" and sim.pos[0].tolist() == [0.0, 0.0]
    xs = sim.pos[1:, 0]
    assert (xs[: sim.n_left] < 0).all() and (xs[sim.n_left :] > 0).all()  # own halves
    dist = np.hypot(sim.pos[1:, 0], sim.pos[1:, 1])
    assert dist[: sim.n_left].min() < e.params.kickable_area  # the taker is at the ball
    assert dist[sim.n_left :].min() > 9.15  # the others are out of the centre circle
    assert np.allclose(np.cos(sim.body[: sim.n_left]), 1)
    assert np.allclose(np.cos(sim.body[sim.n_left :]), -1)


def test_drill_start_states():
    e = soccer_env.parallel_env("academy_penalty")
    e.reset(seed=0)
    sim = e.sim
    assert sim.play_mode == "play_on"
    assert sim.pos[0].tolist() == [41.5, 0.0]
    assert sim.pos[1].tolist() == [40.5, 0.0] and sim.pos[2].tolist() == [52.0, 0.0]
    assert sim.goalie.tolist() == [False, True]
    assert e._possession == 1  # the kicker has the ball at his feet
    e = soccer_env.parallel_env("academy_empty_goal")
    _obs, _ = e.reset(seed=0)
    assert e.possible_agents == ["left_1"] and e.sim.n_right == 0
    e = soccer_env.parallel_env("academy_3_vs_1_with_keeper")
    e.reset(seed=0)
    np.testing.assert_allclose(e.sim.pos[4:], [[50.0, 0.0], [39.4, 0.0]])
    np.testing.assert_allclose(np.cos(e.sim.body[3:]), [-1.0, -1.0])
    e = soccer_env.parallel_env("academy_run_to_score")
    e.reset(seed=0)
    assert (e.sim.pos[2:, 0] < 0).all()  # the chasers start behind the attacker
    assert np.allclose(np.cos(e.sim.body), 1.0)  # ... running the same way


def test_drills_end_on_possession_change_and_out_of_play():
    e = soccer_env.parallel_env("academy_3_vs_1_with_keeper")
    e.reset(seed=0)
    # the defender takes the ball (and kicks it away to his side): the episode ends
    e.sim.pos[5] = e.sim.pos[0] + (0.6, 0.0)
    kick = e.action_kind.encode(commands.Kick(50.0, 90.0))
    out = e.step({"right_2": kick})
    assert all(out[2].values()) and e.agents == []
    e.reset(seed=0)
    e.sim.pos[1] = (32.0, 25.0)  # left_1 near the touch line, the ball at his feet
    e.sim.pos[0] = (32.5, 25.0)
    back = e.action_kind.encode(
        commands.Kick(100.0, 90.0)
    )  # he kicks it over the touch line
    for _ in range(60):
        out = e.step({"left_1": back} if e.sim.cycle == 0 else {})
        if not e.agents:
            break
    assert all(out[2].values()) and e.sim.play_mode == "kick_in_r"


def test_no_referee_out_of_play_ends_the_episode():
    e = soccer_env.parallel_env(
        "1v1",
        referee=False,
        end_on_out_of_play=True,
        noise=False,
        start={"mode": "play_on", "ball": [0.0, 33.0], "ball_vel": [0.0, 2.0]},
    )
    e.reset(seed=0)
    out = e.step({})
    assert all(out[2].values()) and e.sim.play_mode == "play_on"


def test_half_time_and_time_over_with_the_referee():
    """A short two-half match: the right team kicks off the second half, then time over."""
    e = soccer_env.parallel_env(
        "3v3", half_time=10.0, nr_normal_halfs=2, max_cycles=1000
    )
    e.reset(seed=0)
    rng = np.random.default_rng(0)
    modes, at_second_half = [], None
    while e.agents:
        out = e.step({a: rng.uniform(-1, 1, 13) for a in e.agents})
        modes.append((e.sim.time, e.sim.play_mode))
        if e.sim.play_mode == "kick_off_r" and at_second_half is None:
            at_second_half = e.sim.pos.copy()
    assert (100, "kick_off_r") in modes
    assert modes[-1] == (200, "time_over") and all(out[2].values())
    # the env put the players back at their spots for the second half, the right team's
    # taker at the ball
    assert at_second_half is not None and at_second_half[0].tolist() == [0.0, 0.0]
    assert (at_second_half[1:4, 0] < 0).all() and (at_second_half[4:, 0] > 0).all()
    dist = np.hypot(at_second_half[1:, 0], at_second_half[1:, 1])
    assert dist[3:].min() < 1.085 and dist[:3].min() > 9.15


def test_overrides_reach_the_simulator():
    e = soccer_env.parallel_env(
        "3v3",
        use_offside=True,
        back_passes=False,
        collision_model="pymunk",
        drop_ball_time=50,
        team_size=4,
        goalies=False,
    )
    e.reset(seed=0)
    p = e.sim.params
    assert p.use_offside and not p.back_passes and p.drop_ball_time == 50
    assert p.collision_model == "pymunk" and e.sim.n_left == e.sim.n_right == 4
    assert not e.sim.goalie.any()
    e = soccer_env.parallel_env("1v1", noise=False)
    assert e.params.ball_rand == e.params.player_rand == e.params.kick_rand == 0.0
    e = soccer_env.parallel_env("1v1", team_size_left=3, goalie_right=True)
    assert e.config.team_size_left == 3 and e.config.team_size_right == 1
    assert e.config.goalies == (None, 1)
    e = soccer_env.parallel_env(
        "1v1", server={"ball_decay": 0.9}, rewards={"possession": 0.1}
    )
    assert e.params.ball_decay == 0.9 and e.config.rewards == {
        "scoring": 1.0,
        "possession": 0.1,
    }


@pytest.mark.parametrize(
    "overrides, words",
    [
        ({"team_sise": 3}, ["team_sise"]),
        ({"team_size": 12}, ["team_size", "12"]),
        ({"team_size": 0}, ["team_size"]),
        ({"team_size_left": -1}, ["team_size_left"]),
        ({"team_size_left": 0, "team_size_right": 0}, ["team_size"]),
        ({"team_size": 2.5}, ["team_size"]),
        ({"goalies": "yes"}, ["goalies"]),
        ({"max_cycles": 0}, ["max_cycles"]),
        ({"max_cycles": True}, ["max_cycles"]),
        ({"noise": 1}, ["noise"]),
        ({"collision_model": "box2d"}, ["collision_model", "box2d"]),
        ({"obs_kind": "pixels"}, ["obs_kind", "pixels"]),
        ({"action_kind": "keyboard"}, ["action_kind", "keyboard"]),
        ({"rewards": {"style": 1.0}}, ["style"]),
        ({"rewards": 1.0}, ["rewards"]),
        ({"use_offside": "no"}, ["use_offside"]),
        ({"ball_decay": 1.5}, ["ball_decay", "1.5"]),
        ({"half_time": float("nan")}, ["half_time"]),
        ({"server": {"nonsense": 1}}, ["nonsense"]),
        ({"start": {"mode": "penalty"}}, ["start.mode", "penalty"]),
        ({"start": {"kickoff": True}}, ["kickoff"]),
        ({"start": {"ball": [1.0]}}, ["start.ball"]),
        ({"start": {"jitter": -1.0}}, ["start.jitter"]),
        ({"start": {"left": [[0.0, 0.0, 0.0], [1.0, 1.0, 0.0]]}}, ["start.left", "1"]),
        ({"start": {"right": [[0.0, "x"]]}}, ["start.right"]),
        ({"end_on_goal": None}, ["end_on_goal"]),
        ({"obs_team_slots": 12}, ["obs_team_slots"]),
        ({"ball_decay": 0.0}, ["ball_decay"]),
        ({"maxpower": 0.0}, ["maxpower"]),
    ],
)
def test_bad_keys_and_values_raise_value_error_naming_them(overrides, words):
    with pytest.raises(ValueError) as err:
        soccer_env.parallel_env("1v1", **overrides)
    for w in words:
        assert w in str(err.value), (w, str(err.value))


def test_unknown_scenario_and_scenario_files(tmp_path: Path):
    with pytest.raises(ValueError, match="unknown scenario 'seven_a_side'.*3v3"):
        soccer_env.parallel_env("seven_a_side")
    with pytest.raises(ValueError, match="does not exist"):
        soccer_env.parallel_env(str(tmp_path / "none.toml"))
    f = tmp_path / "mine.toml"
    f.write_text(
        'description = "mine"\n[env]\nteam_size = 2\n[server]\nuse_offside = false\n'
    )
    e = soccer_env.parallel_env(str(f), max_cycles=9)
    assert e.config.scenario == "mine" and e.config.team_size_left == 2
    assert e.max_cycles == 9 and not e.params.use_offside
    f.write_text("[env]\nteam_size = 2\nfrobnicate = 1\n")
    with pytest.raises(ValueError, match="mine.toml.*frobnicate"):
        soccer_env.parallel_env(str(f))
    f.write_text("[env\n")
    with pytest.raises(ValueError, match="TOML"):
        read_toml(f)
    f.write_text("env = 3\n")
    with pytest.raises(ValueError, match=r"\[env\]"):
        read_toml(f)


def test_formations():
    for n in range(12):
        for goalie in (False, True):
            spots = formation(n, goalie, kick_off=True)
            assert spots.shape == (n, 3)
            if n:
                assert (spots[:, 0] < 0).all()
                dx = spots[:, 0, None] - spots[None, :, 0]
                d = np.hypot(dx, spots[:, 1, None] - spots[None, :, 1])
                assert d[np.triu_indices(n, 1)].min() > 1.0 if n > 1 else True
            if n > goalie:
                assert math.hypot(*spots[-1, :2]) < 1.085  # the kick-off taker
            if goalie and n:
                assert spots[0, 0] == -50.0


_VALUES = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-3, 20),
    st.floats(allow_nan=True),
    st.text(max_size=6),
    st.lists(st.floats(-60, 60), max_size=3),
)
_KEYS = st.sampled_from(
    [k for k in ENV_KEYS if k != "scenario"]
    + [
        "team_size",
        "goalies",
        "use_offside",
        "half_time",
        "ball_decay",
        "collision_model",
        "drop_ball_time",
        "kickable_margin",
    ]
)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.dictionaries(_KEYS, _VALUES, max_size=3))
def test_fuzz_config_values_either_work_or_raise_value_error(overrides):
    try:
        e = soccer_env.parallel_env("1v1", **overrides)
    except ValueError:
        return
    e.max_cycles = min(e.max_cycles, 5)
    obs, _ = e.reset(seed=0)
    for _ in range(3):
        if not e.agents:
            break
        obs = e.step({a: e.action_space(a).sample() for a in e.agents})[0]
    assert np.isfinite(e.sim.pos).all()
    assert all(e.observation_space(a).contains(o) for a, o in obs.items())


def test_server_param_names_all_pass_through():
    default = ServerParams()
    for name in ServerParams.names():
        cfg = make_config(None, **{name: getattr(default, name)})
        assert cfg.server == {name: getattr(default, name)}
        assert getattr(cfg.params(), name) == getattr(default, name)


@pytest.mark.parametrize("name", SCENARIOS)
def test_to_dict_round_trips_through_the_overrides(name):
    cfg = make_config(name)
    d = cfg.to_dict()
    flat = {
        **d["env"],
        "server": d["server"],
        "rewards": d["rewards"],
        "start": d["start"],
    }
    assert make_config(None, **flat) == cfg


def test_env_config_files_layer_over_a_scenario():
    extra = read_toml(CONFIG_DIR / "env" / "checkpoints.toml")
    e = soccer_env.parallel_env("academy_3_vs_1_with_keeper", **extra)
    assert e.config.rewards == {"scoring": 1.0, "checkpoints": 1.0}
    assert e.config.team_size_left == 3  # the scenario is kept


def test_integer_parameters_fit_a_c_int():
    """An integer parameter beyond the server's C int is refused by name (the fuzz test
    once found ``drop_ball_time = 2**63``, which overflowed the compiled cycle's
    tables); the largest C int works."""
    with pytest.raises(ValueError, match="drop_ball_time must be an integer that fits"):
        soccer_env.parallel_env("1v1", drop_ball_time=9.223372036854776e18)
    e = soccer_env.parallel_env("1v1", drop_ball_time=2**31 - 1)
    e.reset(seed=0)
    e.step({})


def test_half_times_fit_a_c_int_of_cycles():
    """``half_time`` is seconds, so a value the float check passes can still make more
    cycles than the server's C int (the fuzz test found ``half_time = 9.2e17``); it is
    refused by name, and the longest half that fits works."""
    for name in ("half_time", "extra_half_time"):
        with pytest.raises(ValueError, match=f"{name} = .* cycles, more than"):
            soccer_env.parallel_env("1v1", **{name: 9.223372036854776e17})
    e = soccer_env.parallel_env("1v1", half_time=(2**31 - 1) / 10)
    e.reset(seed=0)
    e.step({})


def test_max_cycles_out_of_range_is_refused_by_name():
    """A ``max_cycles`` beyond the server's C int gets a clear error (it reached the
    compiled cycle as a numba typing error before)."""
    for bad in (0, 2**31, 10**30):
        with pytest.raises(ValueError, match="max_cycles must be an integer from 1"):
            soccer_env.parallel_env("1v1", max_cycles=bad)
    e = soccer_env.parallel_env("1v1", max_cycles=2**31 - 1)
    e.reset(seed=0)
    e.step({})
