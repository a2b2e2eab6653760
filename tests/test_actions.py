"""Actions: the "commands" Box and the "discrete" table, typed commands, the mirror, fuzzing."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import soccer_env
from soccer_env import commands
from soccer_env.actions import (
    ACTION_KINDS,
    COMMANDS_LAYOUT,
    DISCRETE_TABLE,
    CommandsAction,
    DiscreteAction,
)

SYMMETRIC_1V1 = {
    "mode": "play_on",
    "ball": [0.0, 0.0],
    "left": [[-10.0, 3.0, 20.0]],
    "right": [[-10.0, 3.0, 20.0]],
}


def _env(**kw):
    e = soccer_env.parallel_env("1v1", **kw)
    e.reset(seed=0)
    return e


def test_layout_and_space():
    e = _env()
    space = e.action_space("left_1")
    assert COMMANDS_LAYOUT[:6] == ("noop", "dash", "turn", "kick", "tackle", "catch")
    assert space.shape == (13,) and space.dtype == np.float32
    assert (space.low == -1).all() and (space.high == 1).all()
    assert isinstance(e.action_kind, CommandsAction)
    assert set(ACTION_KINDS) >= {"commands", "discrete"}


@pytest.mark.parametrize(
    "cmd",
    [
        None,
        commands.Dash(100.0, 0.0),
        commands.Dash(37.5, -90.0),
        commands.Turn(-45.0),
        commands.Turn(180.0),
        commands.Kick(60.0, 30.0),
        commands.Kick(0.0, -180.0),
        commands.Tackle(15.0),
        commands.Catch(-60.0),
    ],
)
def test_encode_decode_round_trip(cmd):
    kind = _env().action_kind
    a = kind.encode(cmd)
    assert kind.space.contains(a)
    back = kind.decode(a)
    if cmd is None:
        assert back is None
        return
    assert type(back) is type(cmd)
    for name in ("power", "direction", "moment"):
        if hasattr(cmd, name):
            assert getattr(back, name) == pytest.approx(getattr(cmd, name), abs=1e-4)


def test_encode_clips_and_refuses_what_it_cannot_express():
    kind = _env().action_kind
    assert kind.decode(kind.encode(commands.Dash(250.0, 400.0))) == commands.Dash(
        100.0, 180.0
    )
    assert kind.decode(kind.encode(commands.Catch(170.0))) == commands.Catch(90.0)
    for cmd in (
        commands.Tackle(0.0, foul=True),
        commands.TurnNeck(10.0),
        commands.Move(1.0, 2.0),
        commands.LegDash(left=(50.0, 0.0)),
    ):
        with pytest.raises(ValueError):
            kind.encode(cmd)
    with pytest.raises(ValueError):
        kind.decode(np.full(13, np.nan))
    with pytest.raises(ValueError):
        kind.decode(np.zeros(12))


def test_the_largest_score_picks_the_command_and_ties_go_first():
    kind = _env().action_kind
    a = np.zeros(13, dtype=np.float32)
    assert kind.decode(a) is None  # all tied: the no-op
    a[3] = 0.5
    a[9], a[10] = 1.0, 0.5  # kick power 100, direction 90
    assert kind.decode(a) == commands.Kick(100.0, 90.0)


@pytest.mark.parametrize(
    "cmd",
    [
        commands.Dash(100.0, 0.0),
        commands.Dash(60.0, 45.0),
        commands.Turn(90.0),
        commands.Kick(80.0, -20.0),
        commands.Tackle(0.0),
    ],
)
@pytest.mark.parametrize("noise", [False, True])
def test_the_env_applies_what_sim_command_applies(cmd, noise):
    """An action has exactly the effect of its decoded command given to the simulator."""
    start = {
        "mode": "play_on",
        "ball": [0.5, 0.2],
        "left": [[0.0, 0.0, 10.0]],
        "right": [[-20.0, 0.0, 0.0]],
    }
    a = soccer_env.parallel_env("1v1", noise=noise, start=start)
    b = soccer_env.parallel_env("1v1", noise=noise, start=start)
    a.reset(seed=3)
    b.reset(seed=3)
    action = a.action_kind.encode(cmd)
    typed = a.action_kind.decode(action)  # cmd, up to float32 rounding of the action
    for _ in range(3):
        a.step({"left_1": action})
        b.sim.command(0, typed)
        b.step({})
        for name in ("pos", "vel", "body", "stamina"):
            assert np.array_equal(getattr(a.sim, name), getattr(b.sim, name)), name


def test_catch_is_a_noop_for_field_players():
    a, b = _env(noise=False), _env(noise=False)
    a.step({"left_1": a.action_kind.encode(commands.Catch(0.0))})
    b.step({})
    assert np.array_equal(a.sim.pos, b.sim.pos)
    assert a.sim.catch_ban[0] == 0


def test_the_right_team_acts_in_its_mirrored_frame():
    """Both players in mirror-image spots giving the same actions stay mirror images."""
    e = soccer_env.parallel_env("1v1", referee=False, noise=False, start=SYMMETRIC_1V1)
    obs, _ = e.reset(seed=0)
    kind = e.action_kind
    plan = (
        [commands.Dash(100.0, 0.0)] * 5
        + [commands.Turn(-60.0)]
        + [commands.Dash(80.0, 30.0)] * 5
    )
    for cmd in plan:
        a = kind.encode(cmd)
        obs = e.step({"left_1": a, "right_1": a})[0]
        np.testing.assert_allclose(obs["left_1"], obs["right_1"], atol=1e-9)
    # and they really moved: both ran towards the opponent goal
    v = e.decode_observation(obs["left_1"])
    assert v.pos[0] > -8.0
    assert e.sim.pos[1, 0] > -8.0 and e.sim.pos[2, 0] < 8.0


def test_discrete_table_ids_are_stable():
    assert len(DISCRETE_TABLE) == 56
    e = _env(action_kind="discrete")
    kind = e.action_kind
    assert isinstance(kind, DiscreteAction) and e.action_space("left_1").n == 56
    expected = {
        0: None,
        1: commands.Dash(50.0, 0.0),
        9: commands.Dash(100.0, 0.0),
        16: commands.Dash(100.0, -45.0),
        17: commands.Turn(-90.0),
        23: commands.Turn(180.0),
        24: commands.Kick(30.0, 0.0),
        34: commands.Kick(60.0, 0.0),
        53: commands.Kick(100.0, 180.0),
        54: commands.Tackle(0.0),
        55: commands.Catch(0.0),
    }
    for i, cmd in expected.items():
        assert kind.decode(i) == cmd
        assert kind.encode(cmd) == i
    with pytest.raises(ValueError):
        kind.encode(commands.Dash(99.0, 0.0))


def test_discrete_actions_move_players_like_their_commands():
    a = soccer_env.parallel_env("1v1", action_kind="discrete", noise=False)
    b = soccer_env.parallel_env("1v1", noise=False)
    a.reset(seed=1)
    b.reset(seed=1)
    for i in (9, 9, 20, 9, 40, 54):
        a.step({"left_1": i, "right_1": 3})
        b.step(
            {
                "left_1": b.action_kind.encode(a.action_kind.decode(i)),
                "right_1": b.action_kind.encode(a.action_kind.decode(3)),
            }
        )
    np.testing.assert_allclose(a.sim.pos, b.sim.pos, atol=1e-5)


_values = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=32),
    st.floats(min_value=-1.5, max_value=1.5),
)


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(st.lists(_values, min_size=13, max_size=13), min_size=2, max_size=2),
    st.booleans(),
)
def test_fuzz_actions_never_let_a_nan_in(rows, as_list):
    e = _fuzz_env()
    before = e.sim.cycle
    acts = {
        a: (row if as_list else np.array(row, dtype=np.float32))
        for a, row in zip(e.possible_agents, rows)
    }
    finite = all(np.isfinite(np.float32(v)) for row in rows for v in row)
    if finite:
        obs = e.step(acts)[0]
        assert all(e.observation_space(a).contains(o) for a, o in obs.items())
    else:
        bad = next(
            a
            for a, row in zip(e.possible_agents, rows)
            if not all(np.isfinite(np.float32(v)) for v in row)
        )
        with pytest.raises(ValueError, match=bad):
            e.step(acts)
        assert e.sim.cycle == before
    sim = e.sim
    for name in (
        "pos",
        "vel",
        "acc",
        "body",
        "stamina",
        "effort",
        "leg_power",
        "leg_dir",
    ):
        assert np.isfinite(getattr(sim, name)).all(), name
    if not e.agents:
        e.reset()


_FUZZ: dict = {}


def _fuzz_env():
    if "env" not in _FUZZ:
        e = soccer_env.parallel_env("1v1", max_cycles=100000)
        e.reset(seed=0)
        _FUZZ["env"] = e
    return _FUZZ["env"]


@settings(max_examples=60, deadline=None)
@given(
    st.one_of(
        st.integers(-5, 60), st.floats(), st.none(), st.text(max_size=2), st.booleans()
    )
)
def test_fuzz_discrete_ids(value):
    if "d" not in _FUZZ:
        _FUZZ["d"] = soccer_env.parallel_env(
            "1v1", action_kind="discrete", max_cycles=10**6
        )
        _FUZZ["d"].reset(seed=0)
    e = _FUZZ["d"]
    ok = value is None or (type(value) is int and 0 <= value < 56)
    if ok:
        e.step({"left_1": value})
    else:
        with pytest.raises(ValueError, match="left_1"):
            e.step({"left_1": value})
    assert np.isfinite(e.sim.pos).all()
