"""The single env's compiled quiet cycle (``soccer_env.vector_env.QuietCycle``) is bitwise
its Python cycle: the same env with the compiled path switched off (``env._python_cycle()``)
gives the same observations, rewards, reward terms, ends, infos, simulator
state, referee state and random stream at every cycle, through resets, set plays,
stoppages, goals and half time; snapshots restore into it; configurations it does not
run take the Python cycle. The long comparisons are marked slow."""

from __future__ import annotations

import functools
from types import SimpleNamespace

import numpy as np
import pytest

import soccer_env
from soccer_env import vector_kernels
from soccer_env.vector_env import STATE_ARRAYS, QuietCycle
from tests.test_vector_env import (
    BACK_PASS_START,
    GOAL_LINE_START,
    GOAL_START,
    SET_PIECES,
    STOPPAGE_WAITS,
    busy_actions,
    scripted,
)

KERNEL_TERMS = {
    "scoring": 1.0,
    "ball_progress": 0.5,
    "possession": 0.01,
    "first_touch": 0.2,
}


def _batch_of_one(env) -> SimpleNamespace:
    """What the batched env's test policies read, for one single env."""
    sim = env.sim
    n = len(env.possible_agents)
    return SimpleNamespace(
        state={"pos": sim.pos[None], "body": sim.body[None]},
        _tables=SimpleNamespace(side=env.roster.side.astype(np.float64)),
        _probe=SimpleNamespace(goalie=sim.goalie),
        action_space=SimpleNamespace(shape=(1, n, 13)),
        envs=[env],
    )


def _same_step(a: tuple, b: tuple, where: str) -> None:
    for x, y in zip(a, b, strict=True):
        assert x.keys() == y.keys(), where
        for k in x:
            if isinstance(x[k], np.ndarray):
                assert x[k].dtype == y[k].dtype, where
                assert x[k].tobytes() == y[k].tobytes(), f"{where}: {k}"
            else:
                assert repr(x[k]) == repr(y[k]), f"{where}: {k}: {x[k]!r} {y[k]!r}"


def _same_match(a, b, where: str) -> None:
    sa, sb = a.sim, b.sim
    for name in STATE_ARRAYS:
        x, y = getattr(sa, name), getattr(sb, name)
        assert x.tobytes() == y.tobytes(), f"{where}: {name}"
    assert (sa.play_mode, sa.time, sa.stoppage, sa.cycle, sa.ball_holder) == (
        sb.play_mode,
        sb.time,
        sb.stoppage,
        sb.cycle,
        sb.ball_holder,
    ), where
    assert sa.kicked_by == sb.kicked_by and sa.recorded_tackles == sb.recorded_tackles
    assert sa.rng.bit_generator.state == sb.rng.bit_generator.state, where
    assert repr(sa.referee.get_state()) == repr(sb.referee.get_state()), where
    assert (a._cycle, a._possession, a._match.possessor) == (
        b._cycle,
        b._possession,
        b._match.possessor,
    ), where
    assert a._match.kickable.tobytes() == b._match.kickable.tobytes(), where


def compare(
    scenario: str,
    cycles: int,
    seed: int = 7,
    policy=None,
    events: set[str] | None = None,
    **overrides,
) -> tuple[list[int], set[str]]:
    """Step the env and its Python twin with the same actions (uniform random, or
    ``policy(batch_of_one, rng)[0]``) and assert they agree bitwise at every cycle.
    Returns the cycles by path (``QuietCycle.paths``) and the play modes seen."""
    fast = soccer_env.parallel_env(scenario, **overrides)
    slow = soccer_env.parallel_env(scenario, **overrides)._python_cycle()
    agents = fast.possible_agents
    _same_step(fast.reset(seed=seed), slow.reset(seed=seed), "reset")
    discrete = fast.config.action_kind == "discrete"
    rng = np.random.default_rng(seed)
    modes: set[str] = set()
    for t in range(cycles):
        if policy is not None:
            act = list(policy(_batch_of_one(fast), rng)[0])
        elif discrete:
            act = list(rng.integers(0, 56, size=len(agents)))
        else:
            act = list(rng.uniform(-1, 1, (len(agents), 13)).astype(np.float32))
        a = fast.step(dict(zip(agents, act)))
        b = slow.step(dict(zip(agents, act)))
        where = f"cycle {t}"
        _same_step(a, b, where)
        _same_match(fast, slow, where)
        modes.add(str(fast.sim.play_mode))
        if not fast.agents:
            assert not slow.agents
            _messages(fast, events)
            _same_step(fast.reset(), slow.reset(), f"reset at {where}")
    _messages(fast, events)
    assert isinstance(fast._quiet, QuietCycle) and slow._quiet is False
    return fast._quiet.paths, modes


def _messages(env, events: set[str] | None) -> None:
    if events is not None:
        events.update(
            msg.rstrip("0123456789").rstrip("_") for _, msg in env.sim.referee.messages
        )


def test_1v1_random_bitwise_through_resets():
    paths, modes = compare("1v1", 900, max_cycles=300, rewards=KERNEL_TERMS)
    assert {"play_on", "kick_off_l"} <= modes, modes
    # most cycles compiled, the Python code taking over where something happens
    assert paths[vector_kernels.FAST] > 0.8 * sum(paths), paths
    assert paths[vector_kernels.SLOW_REFEREE] > 0, paths


def test_busy_11v11_bitwise_with_half_time():
    events: set[str] = set()
    paths, _ = compare(
        "11v11",
        400,
        policy=busy_actions,
        events=events,
        max_cycles=350,
        half_time=15,
    )
    assert len(events & SET_PIECES) >= 2 and "half_time" in events, events
    assert paths[vector_kernels.SLOW_KICK] > 0 and paths[vector_kernels.FAST] > 0


def test_back_passes_and_catches_bitwise():
    events: set[str] = set()
    home = functools.partial(busy_actions, back=0.5)
    for seed in (101, 110, 115):  # 110 and 115: back passes
        compare(
            "3v3",
            360,
            seed=seed,
            policy=home,
            events=events,
            max_cycles=120,
            start=BACK_PASS_START,
        )
    assert {"goalie_catch_ball_l", "back_pass_l", "indirect_free_kick_r"} <= events, (
        events
    )


@pytest.mark.parametrize(
    ("name", "scenario", "start", "cmds", "server"), STOPPAGE_WAITS
)
def test_stoppage_waits_bitwise(name, scenario, start, cmds, server):
    """The waits after a foul, a catch fault and an offside, compiled, bitwise."""
    seen: set[str] = set()
    fast = 0
    for seed in (3, 4, 5, 6):
        paths, modes = compare(
            scenario,
            160,
            seed=seed,
            policy=scripted(cmds),
            max_cycles=80,
            start=start,
            server=server,
        )
        seen |= modes
        fast += paths[vector_kernels.FAST]
    assert name in seen and fast > 0.8 * 4 * 160, (seen, fast)


def test_goal_kick_placement_bitwise():
    """A goal kick with the other side's players at the goal line in the penalty area:
    the compiled cycle moves them to the area's front edge, as the referee does."""
    events: set[str] = set()
    idle = lambda venv, rng: np.zeros(venv.action_space.shape, np.float32)  # noqa: E731
    for seed in (1, 2):
        paths, _ = compare(
            "3v3",
            120,
            seed=seed,
            policy=idle,
            events=events,
            max_cycles=60,
            start=GOAL_LINE_START,
        )
        assert paths[vector_kernels.FAST] > 100, paths
    assert "goal_kick_l" in events, events


def test_set_play_waits_and_after_goal_bitwise():
    events: set[str] = set()
    idle = lambda venv, rng: np.zeros(venv.action_space.shape, np.float32)  # noqa: E731
    paths, _ = compare("1v1", 260, policy=idle, events=events, max_cycles=250)
    assert "drop_ball" in events and paths[vector_kernels.FAST] > 200, (events, paths)
    compare("1v1", 200, policy=idle, events=events, max_cycles=100, start=GOAL_START)
    assert {"goal_l", "kick_off_r"} <= events, events


def test_players_beyond_the_field_bitwise():
    start = {
        "mode": "play_on",
        "ball": [0.0, 0.0],
        "jitter": 1.0,
        "left": [[-56.0, 10.0, 180.0], [-20.0, 37.0, 95.0], [0.0, -36.0, -60.0]],
        "right": [[-56.0, -3.0, 200.0], [30.0, 38.0, 80.0], [10.0, 0.0, 0.0]],
    }

    def run_out(venv, rng):
        act = np.zeros(venv.action_space.shape, np.float32)
        act[..., 1], act[..., 6] = 1.0, 1.0
        wild = rng.random(act.shape[:2]) < 0.1
        act[wild] = rng.uniform(-1, 1, size=(int(wild.sum()), 13))
        return act

    compare("3v3", 150, policy=run_out, max_cycles=120, start=start)


def test_reward_terms_bitwise():
    """The four terms the kernels compute, and checkpoints, computed by its own code."""
    compare("1v1", 300, policy=busy_actions, rewards=KERNEL_TERMS, max_cycles=200)
    compare(
        "1v1",
        200,
        policy=busy_actions,
        rewards={**KERNEL_TERMS, "checkpoints": 1.0},
        max_cycles=150,
    )
    compare("1v1", 100, rewards={"scoring": 0.0}, max_cycles=80)  # no term at all


def test_discrete_actions_bitwise():
    compare("3v3", 300, action_kind="discrete", max_cycles=200)


def test_snapshots_restore_into_the_compiled_cycle():
    """``set_state`` gives the env a new Simulator: the compiled cycle follows it, and
    the restored run is the Python run restored from the same snapshot."""
    env = soccer_env.parallel_env("1v1", max_cycles=1000)
    twin = soccer_env.parallel_env("1v1", max_cycles=1000)._python_cycle()
    agents = env.possible_agents
    rng = np.random.default_rng(5)
    acts = [
        dict(zip(agents, rng.uniform(-1, 1, (2, 13)).astype(np.float32)))
        for _ in range(300)
    ]
    env.reset(seed=5)
    for a in acts[:150]:
        env.step(a)
    snap = env.get_state()
    first = [env.step(a) for a in acts[150:]]
    env.set_state(snap)
    twin.reset(seed=0)
    twin.set_state(snap)
    for t, a in enumerate(acts[150:]):
        x, y = env.step(a), twin.step(a)
        _same_step(x, first[t], f"replay {t}")
        _same_step(x, y, f"twin {t}")
        _same_match(env, twin, f"twin {t}")
    assert env._quiet.sim is env.sim


@pytest.mark.parametrize(
    "overrides",
    [
        {"referee": False},
        {"illegal_defense_number": 2},
        {"collision_model": "pymunk"},
        {"wind_none": False, "wind_force": 10.0, "wind_rand": 0.3},
    ],
)
def test_configurations_it_does_not_run_take_the_python_cycle(overrides):
    if overrides.get("collision_model") == "pymunk":
        pytest.importorskip("pymunk")
    env = soccer_env.parallel_env("1v1", **overrides)
    env.reset(seed=0)
    env.step({})
    assert env._quiet is False


@pytest.mark.slow
def test_busy_11v11_bitwise_over_thousands_of_cycles():
    events: set[str] = set()
    for seed in (7, 9):  # 9: offsides
        compare(
            "11v11",
            3000,
            seed=seed,
            policy=busy_actions,
            events=events,
            max_cycles=1300,
            half_time=60,
        )
    seen = {e.removesuffix("_l").removesuffix("_r") for e in events}
    need = {"goal", "kick_in", "corner_kick", "goal_kick", "offside", "free_kick"}
    assert need <= seen, need - seen


@pytest.mark.slow
def test_1v1_random_bitwise_over_thousands_of_cycles():
    compare("1v1", 5000, seed=11, max_cycles=1200, rewards=KERNEL_TERMS)
