"""The batched env: N matches in lockstep are bitwise N single envs (same seeds, same
actions), through automatic resets, with the referee on; Gymnasium vector spaces; clear
errors. The long comparisons are marked slow (``python -m pytest -q -m slow
tests/test_vector_env.py``)."""

from __future__ import annotations

import functools
from collections import Counter

import numpy as np
import pytest

import soccer_env
from soccer_env import commands, referee, vector_kernels, vector_match
from soccer_env.vector_env import STATE_ARRAYS, vector_env


def reference_env(scenario: str, **overrides):
    """A single env that steps by its Python phases throughout: the reference. (A plain
    ``parallel_env`` runs its quiet cycles through the batched env's compiled kernels,
    so a comparison with it would not see a kernel that breaks a rule of the Python
    code.)"""
    env = soccer_env.parallel_env(scenario, **overrides)._python_cycle()
    assert env._quiet is False
    return env


def compare(
    scenario: str,
    n_envs: int,
    cycles: int,
    seed: int = 100,
    policy=None,
    events: set[str] | None = None,
    venvs: list | None = None,
    **overrides,
) -> set[str]:
    """Step a vector env and ``n_envs`` single envs with the same actions (uniform random,
    or ``policy(venv, rng)``); assert every output and the whole simulator state agree
    bitwise at every cycle. Returns the play modes seen; ``events`` gets the kinds of
    the single envs' referee messages (``kick_in_l``, ``goal_l``, ``drop_ball``, ...;
    a ``Counter`` counts them), ``venvs`` the vector env."""
    venv = vector_env(scenario, num_envs=n_envs, **overrides)
    if venvs is not None:
        venvs.append(venv)
    singles = [reference_env(scenario, **overrides) for _ in range(n_envs)]
    agents = venv.agents
    obs, info = venv.reset(seed=seed)
    for m, e in enumerate(singles):
        o, _ = e.reset(seed=seed + m)
        assert np.array_equal(obs[m], np.stack([o[a] for a in agents]))
    rng = np.random.default_rng(seed)
    discrete = venv.config.action_kind == "discrete"
    modes: set[str] = set()
    ends = 0
    for t in range(cycles):
        if policy is not None:
            act = policy(venv, rng)
        elif discrete:
            act = rng.integers(
                0, venv.single_action_space.n, size=(n_envs, len(agents))
            )
        else:
            act = rng.uniform(-1, 1, size=(n_envs, len(agents), 13)).astype(np.float32)
        obs, rew, term, trunc, info = venv.step(act)
        for m, e in enumerate(singles):
            o, r, te, tr, inf = e.step(dict(zip(agents, act[m])))
            done = te[agents[0]] or tr[agents[0]]
            last = info["final_obs"][m] if done else obs[m]
            where = f"cycle {t}, match {m}"
            assert np.array_equal(last, np.stack([o[a] for a in agents])), where
            assert np.array_equal(rew[m], [r[a] for a in agents]), where
            assert (term[m], trunc[m]) == (te[agents[0]], tr[agents[0]]), where
            assert tuple(info["score"][m]) == inf[agents[0]]["score"], where
            for k, v in info["reward_terms"].items():
                assert np.array_equal(
                    v[m], [inf[a]["reward_terms"][k] for a in agents]
                ), where
            if done:
                ends += 1
                assert info["_final_obs"][m]
                _messages(e, events)
                o, _ = e.reset()
                assert np.array_equal(obs[m], np.stack([o[a] for a in agents])), where
                _same_new_match(venv.envs[m], e, f"reset at {where}")
            vs, ss = venv.envs[m].sim, e.sim
            for name in STATE_ARRAYS:
                assert np.array_equal(getattr(vs, name), getattr(ss, name)), (
                    f"{where}: {name}"
                )
            assert (vs.play_mode, vs.time, vs.stoppage, vs.ball_holder) == (
                ss.play_mode,
                ss.time,
                ss.stoppage,
                ss.ball_holder,
            ), where
            assert vs.rng.bit_generator.state == ss.rng.bit_generator.state, where
            _same_referee(vs.referee, ss.referee, where)
            va = venv.envs[m]
            assert (va._possession, va._match.possessor) == (
                e._possession,
                e._match.possessor,
            ), where
            assert np.shares_memory(
                vs.pos, venv.state["pos"]
            )  # the state is the batch's
            modes.add(vs.play_mode)
    assert ends > 0 or "max_cycles" not in overrides
    for e in singles:
        _messages(e, events)
        assert e._quiet is False  # the reference stayed on the Python phases
    return modes


def _same_new_match(a, b, where: str) -> None:
    """The batched match just reset (``SoccerVectorEnv._autoreset``) is the single
    env's new match: every attribute of its Simulator, and the env's bookkeeping."""
    va, vb = a.sim, b.sim
    for k, v in vars(vb).items():
        x = getattr(va, k)
        if isinstance(v, np.ndarray):
            assert x.dtype == v.dtype and x.tobytes() == v.tobytes(), f"{where}: {k}"
        elif k == "rng":
            assert x.bit_generator.state == v.bit_generator.state, where
        elif k == "_default_types":
            assert x.keys() == v.keys(), where
            assert all(np.array_equal(x[t], v[t]) for t in v), where
        elif k not in ("referee", "params"):
            assert repr(x) == repr(v), f"{where}: {k}"
    assert set(vars(va)) - {"_vi", "_vmode"} <= set(vars(vb)), where
    assert (a._cycle, a._possession, a._match.possessor, a._score) == (
        b._cycle,
        b._possession,
        b._match.possessor,
        b._score,
    ), where
    assert a._episode_config is b._episode_config or (
        a._episode_config == b._episode_config
    ), where
    assert a.agents == b.agents, where


def _same_referee(a, b, where: str) -> None:
    """The batched match's referee (its counters partly in the batch's tables) is the
    single env's: score, goals, messages, kick-off side and every attribute of every
    part."""
    if b is None:
        assert a is None, where
        return
    assert list(a.score) == list(b.score) and a.goals == b.goals, where
    assert a.messages == b.messages, where
    assert a.kick_off_side == b.kick_off_side, where
    for pa, pb in zip(a.parts, b.parts, strict=True):
        for k, v in vars(pb).items():
            if k not in ("ref", "sim"):
                va = getattr(pa, k)
                va = va.tolist() if isinstance(va, np.ndarray) else va  # a table's row
                assert repr(va) == repr(v), f"{where}: {type(pb).__name__}.{k}"


def _messages(env, events: set[str] | None) -> None:
    """The kinds of the referee's messages of ``env``'s episode (numbers dropped)."""
    if events is not None and env.sim.referee is not None:
        events.update(
            msg.rstrip("0123456789").rstrip("_") for _, msg in env.sim.referee.messages
        )


def test_1v1_bitwise_through_resets():
    modes = compare("1v1", 3, 700, max_cycles=300)
    assert {"play_on", "kick_off_l"} <= modes


def test_11v11_bitwise_with_half_time():
    modes = compare("11v11", 2, 400, max_cycles=350, half_time=15)  # 150-cycle halves
    assert "play_on" in modes and len(modes) >= 3


def test_discrete_actions_bitwise():
    compare("3v3", 2, 300, action_kind="discrete", max_cycles=200)


@pytest.mark.slow
def test_1v1_bitwise_over_thousands_of_cycles():
    modes = compare("1v1", 4, 4000, max_cycles=900)
    assert len(modes) >= 4, modes  # set pieces as well as play_on and kick-offs


@pytest.mark.slow
def test_11v11_bitwise_over_thousands_of_cycles():
    modes = compare("11v11", 2, 3000, max_cycles=1300, half_time=60)  # 600-cycle halves
    assert {"kick_off_l", "kick_off_r", "play_on"} <= modes, modes


def test_reset_match_bitwise():
    """``reset_match`` (how the SB3 wrapper resets, ``autoreset=False``) renews a match
    in place: with a seed or without, it is the single env's ``reset``, and play goes on
    bitwise."""
    venv = vector_env("1v1", num_envs=2, autoreset=False, max_cycles=60)
    singles = [reference_env("1v1", max_cycles=60) for _ in range(2)]
    agents = venv.agents
    venv.reset(seed=5)
    for m, e in enumerate(singles):
        e.reset(seed=5 + m)
    rng = np.random.default_rng(5)
    for episode, seed in enumerate((11, None, 12)):
        for t in range(60):
            act = rng.uniform(-1, 1, size=(2, len(agents), 13)).astype(np.float32)
            obs, rew, term, trunc, info = venv.step(act)
            for m, e in enumerate(singles):
                o, r, *_ = e.step(dict(zip(agents, act[m])))
                where = f"episode {episode}, cycle {t}, match {m}"
                assert np.array_equal(obs[m], np.stack([o[a] for a in agents])), where
                assert np.array_equal(rew[m], [r[a] for a in agents]), where
                _same_referee(venv.envs[m].sim.referee, e.sim.referee, where)
        assert (trunc | term).all()
        for m, e in enumerate(singles):
            o = venv.reset_match(m, seed=None if seed is None else seed + m)
            so, _ = e.reset(seed=None if seed is None else seed + m)
            assert np.array_equal(o, np.stack([so[a] for a in agents]))
            _same_new_match(venv.envs[m], e, f"reset_match after episode {episode}")


def test_spaces_and_shapes():
    venv = vector_env("3v3", num_envs=4)
    n, dim = len(venv.agents), venv.single_observation_space.shape[0]
    assert venv.observation_space.shape == (4, n, dim)
    assert venv.action_space.shape == (4, n, 13)
    assert venv.single_action_space.shape == (13,)
    obs, info = venv.reset(seed=0)
    assert obs.shape == (4, n, dim) and obs.dtype == np.float32
    assert info["score"].shape == (4, 2)
    assert obs in venv.observation_space
    obs, rew, term, trunc, info = venv.step(venv.action_space.sample())
    assert rew.shape == (4, n) and term.shape == trunc.shape == (4,)
    assert info["reward_terms"]["scoring"].shape == (4, n)
    assert np.isfinite(obs).all() and obs in venv.observation_space
    d = vector_env("1v1", num_envs=3, action_kind="discrete")
    d.reset(seed=1)
    assert d.action_space.shape == (3, 2)
    d.step(d.action_space.sample())


def test_per_match_seeds():
    venv = vector_env("1v1", num_envs=2)
    a, _ = venv.reset(seed=[7, 7])
    assert np.array_equal(a[0], a[1])
    b, _ = venv.reset(seed=7)  # seeds 7 and 8
    assert np.array_equal(b[0], a[0])
    one = reference_env("1v1")
    o, _ = one.reset(seed=8)
    assert np.array_equal(b[1], np.stack([o[x] for x in one.possible_agents]))


def test_clear_errors():
    with pytest.raises(ValueError, match="num_envs"):
        vector_env("1v1", num_envs=0)
    with pytest.raises(ValueError, match="pymunk"):
        vector_env("1v1", num_envs=2, collision_model="pymunk")
    with pytest.raises(ValueError, match="obs_kind"):
        vector_env("1v1", num_envs=2, obs_kind="see")
    venv = vector_env("1v1", num_envs=2)
    with pytest.raises(RuntimeError, match="reset"):
        venv.step(np.zeros((2, 2, 13), np.float32))
    venv.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        venv.step(np.zeros((2, 13), np.float32))
    bad = np.zeros((2, 2, 13), np.float32)
    bad[1, 0, 3] = np.nan
    with pytest.raises(ValueError, match="match 1, agent 'left_1'"):
        venv.step(bad)
    with pytest.raises(ValueError, match="2 seeds"):
        venv.reset(seed=[1, 2, 3])


GOAL_START = {
    "mode": "play_on",
    "ball": [50.0, 1.0],
    "ball_vel": [2.4, 0.0],
    "left": [[45.0, 5.0, 0.0]],
    "right": [[-30.0, 0.0, 180.0]],
}


def test_stoppages_bitwise():
    """Each episode opens with a goal: the after-goal stoppage (time frozen, the
    referee's wait), the kick-off, play; then episodes end and restart."""
    modes = compare("1v1", 2, 400, max_cycles=130, start=GOAL_START)
    assert {"goal_l", "kick_off_r", "play_on"} <= modes, modes


def test_11v11_set_pieces_bitwise():
    """The ball runs over the goal line beside the goal: goal kicks (the players are
    cleared from the penalty area), then play."""
    start = {
        "mode": "play_on",
        "ball": [44.0, 25.0],
        "ball_vel": [2.0, 2.2],
        "ball_jitter": 3.0,
    }
    modes = compare("11v11", 2, 250, max_cycles=100, start=start)
    assert "goal_kick_r" in modes, modes


def busy_actions(
    venv, rng: np.random.Generator, explore: float = 0.2, back: float = 0.0
) -> np.ndarray:
    """ "commands" actions that make things happen: the three players of each team nearest
    the ball dash to it and kick it from up to 1.6 m (beyond the kickable area the kick
    fails) towards the other goal, give or take 30° or 180° (a share ``back`` to their
    own goal), or, within 2 m, tackle it now and then; goalies try to catch it within
    2 m; the others wander, mostly forwards; a share ``explore`` of all actions is
    uniform random (tackles, turns, catches anywhere). Computed from the batched state,
    which is the single envs' state."""
    st = venv.state
    pos, body = st["pos"], st["body"]
    n_envs, n = body.shape
    side = venv._tables.side
    goalie = venv._probe.goalie
    act = np.zeros((n_envs, n, 13), np.float32)
    rel = pos[:, :1, :] - pos[:, 1:, :]  # (N, n, 2) ball relative to each player
    dist = np.hypot(rel[..., 0], rel[..., 1])
    to_ball = np.degrees(np.arctan2(rel[..., 1], rel[..., 0]) - body)
    to_ball = (to_ball + 180.0) % 360.0 - 180.0
    rank = np.zeros((n_envs, n), dtype=np.int64)
    for s in (1.0, -1.0):
        team = np.flatnonzero(side == s)
        order = np.argsort(dist[:, team], axis=1)
        rank[:, team] = np.argsort(order, axis=1)
    goal = np.stack([52.5 * side + 0.0 * dist, 0.0 * dist], axis=-1) - pos[:, 1:, :]
    to_goal = np.degrees(np.arctan2(goal[..., 1], goal[..., 0]) - body)
    spread = np.where(rng.random(dist.shape) < 0.5, 30.0, 180.0)
    aim = to_goal + spread * rng.uniform(-1, 1, dist.shape)
    home = (
        rng.random(dist.shape) < back
    )  # a share ``back`` of the kicks to the own goal
    aim = np.where(home, to_goal + 180.0 + rng.uniform(-20, 20, dist.shape), aim)
    kick_dir = (aim + 180.0) % 360.0 - 180.0
    chase = rank < 3
    kick = dist < 1.6  # beyond the kickable area (1.085 m) the kick fails
    catch = goalie[None, :] & (dist < 2.0)
    act[..., 1] = np.where(chase | (rng.random(dist.shape) < 0.3), 1.0, 0.0)  # dash
    act[..., 6] = 1.0
    wander = (to_goal + rng.uniform(-120, 120, dist.shape) + 180.0) % 360.0 - 180.0
    act[..., 7] = np.where(chase, to_ball, wander) / 180.0
    act[..., 3] = np.where(kick, 2.0, 0.0)
    act[..., 9] = rng.uniform(0.2, 1.0, dist.shape)
    act[..., 10] = kick_dir / 180.0
    act[..., 5] = np.where(catch & (rng.random(dist.shape) < 0.5), 3.0, 0.0)
    act[..., 12] = np.clip(to_ball / 90.0, -1, 1)
    tackle = chase & (dist < 2.0) & (rng.random(dist.shape) < 0.3)
    act[..., 4] = np.where(tackle, 4.0, 0.0)
    act[..., 11] = to_goal / 180.0
    wild = rng.random(dist.shape) < explore
    act[wild] = rng.uniform(-1, 1, size=(int(wild.sum()), 13))
    return act


def dribble_actions(venv, rng: np.random.Generator) -> np.ndarray:
    """:func:`busy_actions` (a twentieth random) with soft kicks (a tenth to a quarter
    of the power) from within the kickable area, and chasers that slow down as they
    come near the ball instead of running into it: most cycles someone kicks."""
    act = busy_actions(venv, rng, explore=0.05)
    pos = venv.state["pos"]
    rel = pos[:, :1, :] - pos[:, 1:, :]
    dist = np.hypot(rel[..., 0], rel[..., 1])
    kick = act[..., 3] == 2.0
    near = kick & (dist < 1.0)
    act[..., 3] = np.where(kick & ~near, 0.0, act[..., 3])
    act[..., 9] = np.where(near, rng.uniform(0.1, 0.25, dist.shape), act[..., 9])
    act[..., 6] = np.where(dist < 3.0, np.clip(dist / 3.0, 0.1, 1.0), act[..., 6])
    return act


#: what the referee says in every kind of event (message kinds, ``compare(events=)``)
SET_PIECES = {
    "kick_in_l",
    "kick_in_r",
    "corner_kick_l",
    "corner_kick_r",
    "goal_kick_l",
    "goal_kick_r",
    "free_kick_l",
    "free_kick_r",
}
BACK_PASS_START = {
    "mode": "play_on",
    "ball": [-40.0, 0.0],
    "ball_jitter": 4.0,
    "jitter": 2.0,
    "left": [[-50.0, 0.0, 0.0], [-39.0, 0.0, 180.0], [-20.0, 10.0, 0.0]],
    "right": [[-50.0, 0.0, 0.0], [10.0, 0.0, 180.0], [20.0, 5.0, 180.0]],
}


def test_busy_11v11_bitwise():
    """Players that chase, kick, tackle and catch: set pieces, stoppages and goalies'
    catches leave the compiled cycle and come back, bitwise."""
    events: set[str] = set()
    compare(
        "11v11",
        2,
        400,
        policy=busy_actions,
        events=events,
        max_cycles=350,
        half_time=15,
    )
    assert len(events & SET_PIECES) >= 2 and "half_time" in events, events


def test_back_passes_and_catches_bitwise():
    """3v3 from the defence, half the kicks going home: goalies catch (free kicks), back
    passes (indirect free kicks), own goals, catch faults."""
    events: set[str] = set()
    home = functools.partial(busy_actions, back=0.5)
    compare(
        "3v3",
        6,
        360,
        seed=101,
        policy=home,
        events=events,
        max_cycles=120,
        start=BACK_PASS_START,
    )
    assert {"goalie_catch_ball_l", "back_pass_l", "indirect_free_kick_r"} <= events, (
        events
    )
    assert "goal_r" in events, events


def test_set_play_timeout_bitwise():
    """Nobody kicks off: the kick-off's drop-ball timer runs out (a drop ball, play on);
    then the after-goal waits of GOAL_START's goals."""
    events: set[str] = set()
    idle = lambda venv, rng: np.zeros(venv.action_space.shape, np.float32)  # noqa: E731
    compare("1v1", 2, 260, policy=idle, events=events, max_cycles=250)
    assert "drop_ball" in events, events
    compare("1v1", 2, 200, policy=idle, events=events, max_cycles=100, start=GOAL_START)
    assert {"goal_l", "kick_off_r"} <= events, events


def _idle(venv, rng):
    return np.zeros(venv.action_space.shape, np.float32)


#: a stuck ball in a corner, players around it: the drop ball clears them onto the
#: centre-circle radius, mirrored at the corner, kept in the field's margin
CORNER_DROP_START = {
    "mode": "play_on",
    "ball": [50.0, 32.0],
    "left": [[52.0, 33.6, 0.0], [56.0, 30.0, 0.0], [44.0, 31.0, 90.0]],
    "right": [[-50.0, -26.0, 180.0], [-47.5, -35.5, 180.0], [30.0, 0.0, 180.0]],
}


def test_stuck_ball_drop_balls_run_compiled():
    """The stuck ball's drop ball (``BallStuckRef``, every ``drop_ball_time`` cycles of
    a still ball) runs in the compiled cycle, bitwise the referee's: the ball placed,
    players cleared from it (at the corner: mirrored, kept in the margin), the modes'
    hooks and messages. Every match-step stays on the fast path."""
    drops: Counter[str] = Counter()
    venvs: list = []
    kw = {"start": CORNER_DROP_START, "drop_ball_time": 20, "max_cycles": 100}
    compare("3v3", 2, 150, policy=_idle, events=drops, venvs=venvs, **kw)
    venv = venvs[0]
    assert drops["drop_ball"] == 12, drops  # cycles 21, 41, 61, 81 of each episode
    assert venv.compiled_events["drop_ball"] == drops["drop_ball"]
    assert venv.fallbacks[0] == venv.fallbacks.sum() == 300, venv.fallbacks
    # the clearing moved players: beyond the corner, mirrored; beyond the margin, kept
    venv.reset(seed=100)
    for _ in range(21):
        venv.step(_idle(venv, None))
    pos = venv.state["pos"][0]
    r = 9.15 + 0.3
    assert np.allclose(np.hypot(*(pos[1:6] - pos[0]).T), r, atol=1e-4), pos
    assert pos[2, 0] == 52.5 + 5.0  # on the margin's edge
    assert (venv.state["vel"][0, 1:6] == 0.0).all()
    # the kernel's constants are the referee's
    assert (vector_kernels.PEN_X, vector_kernels.PEN_Y) == (
        referee.PEN_X,
        referee.PEN_Y,
    )


def test_drop_ball_with_collisions_takes_the_referee_code():
    """A drop ball whose clearing puts two players on the same spot (collisions, random
    draws) is left to the referee's code; later drop balls run compiled again."""
    start = {
        **CORNER_DROP_START,
        "ball": [0.0, 0.0],
        "left": [[0.0, -3.0, 0.0], [0.0, -5.0, 0.0], [-20.0, 0.0, 0.0]],
        "right": [[-20.0, 5.0, 180.0], [-30.0, 0.0, 180.0], [30.0, 0.0, 180.0]],
    }
    drops: Counter[str] = Counter()
    venvs: list = []
    kw = {"start": start, "drop_ball_time": 20, "max_cycles": 100}
    compare("3v3", 2, 100, policy=_idle, events=drops, venvs=venvs, **kw)
    venv = venvs[0]
    assert drops["drop_ball"] == 10, drops  # cycles 20, 40, 60, 80, 100
    assert venv.compiled_events["drop_ball"] == 8, venv.compiled_events
    assert venv.fallbacks[vector_kernels.SLOW_REFEREE] >= 2, venv.fallbacks


def test_random_play_drop_balls_run_compiled():
    """Under random actions most match-steps that left the compiled cycle were the stuck
    ball's drop balls; they run compiled now, bitwise, 1v1 and 11v11 (players cleared
    around the ball)."""
    for scenario, n, cycles in (("1v1", 4, 600), ("11v11", 2, 400)):
        drops: Counter[str] = Counter()
        venvs: list = []
        compare(scenario, n, cycles, events=drops, venvs=venvs, max_cycles=cycles)
        venv = venvs[0]
        done = venv.compiled_events["drop_ball"]
        assert done >= 0.7 * drops["drop_ball"] > 0, (scenario, done, drops)
        if scenario == "1v1":  # they were most of the Python path; now under half
            assert venv.fallbacks[1:].sum() < done, (venv.fallbacks, done)


def test_players_beyond_the_field_bitwise():
    """Players running out of the field, put back on the margin's edge every cycle
    (``placePlayersInField``), sideways and over the goal line; a few random actions."""
    start = {
        "mode": "play_on",
        "ball": [0.0, 0.0],
        "jitter": 1.0,
        "left": [[-56.0, 10.0, 180.0], [-20.0, 37.0, 95.0], [0.0, -36.0, -60.0]],
        "right": [[-56.0, -3.0, 200.0], [30.0, 38.0, 80.0], [10.0, 0.0, 0.0]],
    }

    def run_out(venv, rng):
        act = np.zeros(venv.action_space.shape, np.float32)
        act[..., 1], act[..., 6] = 1.0, 1.0  # dash ahead at full power
        wild = rng.random(act.shape[:2]) < 0.1
        act[wild] = rng.uniform(-1, 1, size=(int(wild.sum()), 13))
        return act

    compare("3v3", 2, 150, policy=run_out, max_cycles=120, start=start)


def test_reward_terms_bitwise():
    """The terms the compiled cycle computes (ball_progress, possession, first_touch,
    scoring), and checkpoints, which it leaves to the terms' own code."""
    terms = {
        "scoring": 1.0,
        "ball_progress": 0.5,
        "possession": 0.01,
        "first_touch": 0.2,
    }
    compare("1v1", 2, 300, policy=busy_actions, rewards=terms, max_cycles=200)
    compare(
        "1v1",
        2,
        200,
        policy=busy_actions,
        rewards={**terms, "checkpoints": 1.0},
        max_cycles=150,
    )


def test_kicks_run_compiled_bitwise():
    """Kicks taken in play_on run in the compiled cycle (``vector_kernels.take_kicks``):
    what the referee's hooks keep of them (the offside marks included), the ball
    released, the possession and the reward terms that read it, bitwise the single
    env's code."""
    terms = {"ball_progress": 0.5, "possession": 0.01, "first_touch": 0.2}
    venvs: list = []
    compare("1v1", 4, 800, policy=dribble_actions, venvs=venvs, rewards=terms)
    compare("11v11", 4, 1200, policy=dribble_actions, venvs=venvs, rewards=terms)
    for venv in venvs:
        assert venv.compiled_events["kick"] >= 30, venv.compiled_events
        # the ball running into a player: his hooks, the possession
        assert venv.compiled_events["touch"] >= 5, venv.compiled_events


def test_tackles_run_compiled_bitwise():
    """Tackles with a chance run in the compiled cycle where the referee's answer is
    known before the draw (``vector_kernels._take_tackle``): the draw, the tackle's kick
    and noise, a kick's hooks — a set play's tackle starts play, and a goalie's catch
    after it in the same cycle sees play_on —, bitwise the single env's code."""
    venvs: list = []
    compare("1v1", 4, 800, policy=busy_actions, venvs=venvs)
    compare("3v3", 4, 800, policy=busy_actions, venvs=venvs)
    for venv in venvs:
        assert venv.compiled_events["tackle"] >= 10, venv.compiled_events


#: the ball runs over the left goal line beside the goal, the left player near it, the
#: right one far out of the penalty area: goal kicks for the left
GOAL_KICK_START = {
    "mode": "play_on",
    "ball": [-50.0, 20.0],
    "ball_vel": [-1.5, 0.0],
    "ball_jitter": 1.0,
    "left": [[-44.0, 12.0, 0.0]],
    "right": [[-20.0, 0.0, 0.0]],
    "jitter": 2.0,
}


#: the ball runs over the left goal line; two right players stand at that line inside
#: the penalty area (the right team's frame: global (-52, 5) and (-51.5, -8))
GOAL_LINE_START = {
    "mode": "play_on",
    "ball": [-51.0, 15.0],
    "ball_vel": [-1.5, 0.0],
    "left": [[-48.0, 0.0, 0.0], [-40.0, 10.0, 0.0], [-30.0, -5.0, 0.0]],
    "right": [[-50.0, 0.0, 0.0], [52.0, -5.0, 0.0], [51.5, 8.0, 0.0]],
    "jitter": 0.3,
}


def test_goal_kick_waits_run_compiled_bitwise():
    """A goal kick's waiting cycles run compiled (the ball in the penalty area, the
    other side's players who run into it moved to its edge — the front edge from the
    goal line); the taker kicks it softly out of the area, which rolls for a few
    cycles before play goes on, bitwise the single env's referee."""

    def soft(venv, rng):
        act = dribble_actions(venv, rng)
        kick = act[..., 3] == 2.0
        act[..., 9] = np.where(kick, rng.uniform(0.25, 0.4, kick.shape), act[..., 9])
        return act

    events: Counter = Counter()
    venvs: list = []
    start = GOAL_KICK_START
    compare(
        "1v1",
        4,
        300,
        policy=soft,
        events=events,
        venvs=venvs,
        max_cycles=150,
        start=start,
    )
    assert events["goal_kick_l"] >= 4 and events["play_on"] >= 4, events
    assert venvs[0].fallbacks[vector_kernels.FAST] > 0.8 * 4 * 300, venvs[0].fallbacks
    events.clear()
    compare(
        "3v3", 3, 120, policy=_idle, events=events, max_cycles=60, start=GOAL_LINE_START
    )
    assert events["goal_kick_l"] >= 3, events


#: without ball noise the ball reaches (52.55, 7.2) — between the right goal line and
#: the line a ball size beyond it, outside the posts — then crosses that line on a course
#: that meets it between the posts: no goal (it came from behind the goal line)
BEHIND_GOAL_START = {
    "mode": "play_on",
    "ball": [52.25, 10.1],
    "ball_vel": [0.3, -2.9],
    "left": [[30.0, 0.0, 0.0]],
    "right": [[-40.0, 0.0, 180.0]],
}


#: a goal by the left: its first player stands near the ball in the goal (the wait's
#: clearing moves him), so does the right goalie (not cleared: not of the scoring side),
#: its second player near the centre spot; a right player in the left half (the right
#: team's frame: global (-10, 12))
GOAL_CLEAR_START = {
    "mode": "play_on",
    "ball": [50.0, 1.0],
    "ball_vel": [2.4, 0.0],
    "left": [[48.0, 3.0, 0.0], [3.0, 2.0, 90.0], [-20.0, -10.0, 0.0]],
    "right": [[-51.0, -3.0, 180.0], [10.0, -12.0, 180.0], [-30.0, 20.0, 180.0]],
}


def test_goals_run_compiled_bitwise():
    """A goal in play_on runs compiled (the score, the ball at rest, the goal mode and
    its hooks, the scoring reward), bitwise the referee's; a ball that comes from behind
    the goal line outside the posts is no goal (it touches the post on its way, which
    sends that cycle to the referee's own code: the kernel's test of this case is a
    guard no env action reaches)."""
    events: Counter = Counter()
    venvs: list = []
    terms = {"scoring": 1.0, "ball_progress": 0.5, "possession": 0.01}
    kw = {"policy": _idle, "events": events, "venvs": venvs, "rewards": terms}
    compare("1v1", 2, 200, max_cycles=100, start=GOAL_START, **kw)
    assert events["goal_l"] >= 4, events
    assert venvs[0].compiled_events["goal"] == events["goal_l"], venvs[
        0
    ].compiled_events
    # the wait after the goal ends compiled too: the kick-off, its placing
    assert events["kick_off_r"] == events["goal_l"], events
    assert venvs[0].compiled_events["kick_off"] == events["kick_off_r"], venvs[
        0
    ].compiled_events
    events.clear()
    venvs.clear()
    # the wait's clearing moves a scorer near the ball (compiled too); the scorers'
    # second player waits near the centre spot: the kick-off's clearing moves him (at
    # rest), then placePlayersInTheirField puts him back in his half and out of the
    # centre circle; a right player stands in the left half
    compare("3v3", 2, 140, max_cycles=70, start=GOAL_CLEAR_START, **kw)
    assert events["kick_off_r"] >= 2, events
    assert venvs[0].fallbacks[vector_kernels.FAST] == 2 * 140, venvs[0].fallbacks
    assert venvs[0].compiled_events["kick_off"] == events["kick_off_r"], venvs[
        0
    ].compiled_events
    events.clear()
    server = {"ball_rand": 0.0}
    compare("1v1", 2, 20, max_cycles=10, start=BEHIND_GOAL_START, server=server, **kw)
    assert events["goal_kick_r"] >= 2 and "goal_l" not in events, events


def scripted(cmds: dict[int, commands.PlayerCommand]):
    """A policy: player ``i`` sends ``cmds[i]`` every cycle, everyone else nothing."""

    def policy(venv, rng):
        kind = venv.envs[0].action_kind
        act = np.tile(kind.encode(None), (*venv.action_space.shape[:2], 1))
        for i, cmd in cmds.items():
            act[:, i] = kind.encode(cmd)
        return act

    return policy


#: left_1 tackles right_1 from behind, who has the ball at his feet: a foul charge
FOUL_START = {
    "mode": "play_on",
    "ball": [1.5, 0.0],
    "left": [[0.0, 0.0, 0.0]],
    "right": [[-0.9, 0.0, 180.0]],  # the right team's frame: (0.9, 0) facing +x
    "jitter": 0.05,
}
#: the left goalie catches a ball outside his penalty area (a catch fault); a team-mate
#: stands between the goal area's length and the centre-circle radius from the ball
CATCH_FAULT_START = {
    "mode": "play_on",
    "ball": [-33.0, 0.0],
    "ball_vel": [-0.3, 0.0],
    "left": [[-34.2, 0.0, 0.0], [-26.5, 2.0, 0.0], [-10.0, -10.0, 0.0]],
    "right": [[-50.0, 0.0, 0.0], [10.0, 5.0, 0.0], [10.0, -5.0, 0.0]],
    "jitter": 0.1,
}
#: left_2 passes forward to left_3, who stands beyond the right defenders: offside
OFFSIDE_START = {
    "mode": "play_on",
    "ball": [10.7, 0.0],
    "left": [[-50.0, 0.0, 0.0], [10.0, 0.0, 0.0], [28.0, 0.3, 180.0]],
    "right": [[-50.0, 0.0, 0.0], [-20.0, 10.0, 0.0], [-20.0, -10.0, 0.0]],
    "jitter": 0.2,
}


#: (the wait's play mode, scenario, start, scripted commands, server overrides)
STOPPAGE_WAITS = [
    ("foul_charge_l", "1v1", FOUL_START, {0: commands.Tackle(0.0)}, {}),
    ("catch_fault_l", "3v3", CATCH_FAULT_START, {0: commands.Catch(0.0)}, {}),
    (
        "offside_l",
        "3v3",
        OFFSIDE_START,
        {1: commands.Kick(100.0, 0.0), 2: commands.Kick(100.0, 0.0)},
        {"use_offside": True},
    ),
]


@pytest.mark.parametrize(
    ("name", "scenario", "start", "cmds", "server"), STOPPAGE_WAITS
)
def test_stoppage_waits_run_compiled_bitwise(name, scenario, start, cmds, server):
    """The 30-cycle waits after a foul, a catch fault and an offside run compiled (the
    clock stands, the counter runs, nobody to clear or to put behind the offside line),
    bitwise the referee's: the clearing of the side at fault in the last cycles and the
    offside's moving of the offending side leave the compiled cycle."""
    events: Counter = Counter()
    venvs: list = []
    compare(
        scenario,
        4,
        160,
        policy=scripted(cmds),
        events=events,
        venvs=venvs,
        max_cycles=80,
        start=start,
        server=server,
    )
    waits = events[name]
    assert waits >= 3, events
    # a wait in Python is 30 match-steps; compiled, its first and its clearing ones
    assert venvs[0].fallbacks[vector_kernels.SLOW_REFEREE] < 4 * waits, venvs[
        0
    ].fallbacks


def test_kick_off_placement_runs_compiled_bitwise():
    """Offside on, nobody kicks off: the kicking side runs into the other half, the other
    side at the ball; the referee puts each team back into its half and the others out
    of the centre circle every cycle (``placePlayersInTheirField``, the clearing from
    the ball), compiled, bitwise."""

    def rush(venv, rng):
        act = busy_actions(venv, rng, explore=0.0)
        act[..., 3:6] = 0.0  # no kicks, tackles or catches
        act[..., 1] = 1.0  # everybody dashes
        left = venv._tables.side == 1.0
        act[:, left, 7] = act[:, left, 11]  # the left team towards the other goal
        return act

    venvs: list = []
    server = {"use_offside": True}
    compare("3v3", 3, 200, policy=rush, venvs=venvs, max_cycles=90, server=server)
    assert venvs[0].fallbacks[vector_kernels.FAST] > 0.5 * 3 * 200, venvs[0].fallbacks


def test_take_kicks_leaves_failed_kicks_of_offside_candidates():
    """A kick taken beside a failed one runs compiled, unless the failed kicker is an
    offside candidate (``OffsideRef._intentional`` may call the offside first: the
    simulator's code decides); a second kick taken leaves it too."""
    venv = vector_env("3v3", num_envs=3, server={"use_offside": True})
    venv.reset(seed=0)
    tb, pr, st = venv._tables, venv._probe, venv.state
    ints = venv._ints.copy()
    ints[:, vector_match.MODE] = tb.play_on
    kick_state = np.zeros_like(venv._kick_state)
    kick_state[:, 0] = 1  # left_1 kicks the ball
    kick_state[:, 1] = -1  # left_2's kick fails
    kick_state[2, 4] = 1  # match 2: right_2 kicks it too
    cand = np.zeros_like(venv._cand)
    cand[1, 1] = True  # match 1: left_2 is an offside candidate
    kicks = np.ones(3, bool)
    taken = np.zeros_like(venv._kicked)
    vector_kernels.take_kicks(
        kicks,
        kick_state,
        venv._kick_accel.copy(),
        ints,
        venv._flts.copy(),
        cand,
        venv._cand_x.copy(),
        venv._cand_y.copy(),
        venv._catch_touched.copy(),
        taken,
        st["pos"].copy(),
        st["dash_count"].copy(),
        tb.side,
        pr.unum,
        tb.play_on,
        tb.starts_play,
        tb.no_marks,
        True,
        True,
        pr.params.free_kick_faults,
        tb.out_x,
        np.zeros(3, bool),
    )
    assert kicks.tolist() == [False, True, True]
    assert taken.tolist()[0] == [True] + [False] * 5 and not taken[1:].any()


def test_referee_off_and_illegal_defence_bitwise():
    """Configurations the compiled referee does not know run the single env's code."""
    compare("1v1", 2, 250, policy=busy_actions, referee=False, max_cycles=200)
    compare(
        "3v3",
        2,
        250,
        policy=busy_actions,
        illegal_defense_number=2,
        illegal_defense_duration=3,
        max_cycles=200,
    )


def test_fallback_counts():
    """Most match-steps of a match take the compiled cycle; the counts add up (half
    time, at cycle 100, runs the referee's own code)."""
    venv = vector_env("1v1", num_envs=8, half_time=10)
    venv.reset(seed=3)
    venv.action_space.seed(3)
    for _ in range(150):
        venv.step(venv.action_space.sample())
    f = venv.fallbacks
    assert f.sum() == 8 * 150 and f[0] > 0.8 * f.sum() and f[1:].sum() > 0, f


@pytest.mark.slow
def test_busy_11v11_bitwise_over_thousands_of_cycles():
    events: set[str] = set()
    modes = compare(
        "11v11",
        2,
        3000,
        policy=busy_actions,
        events=events,
        max_cycles=1300,
        half_time=60,
    )
    assert "play_on" in modes
    need = {
        "goal",
        "kick_in",
        "corner_kick",
        "goal_kick",
        "offside",
        "free_kick",
        "half_time",
        "goalie_catch_ball",
    }
    seen = {e.removesuffix("_l").removesuffix("_r") for e in events}
    assert need <= seen, need - seen


@pytest.mark.slow
def test_busy_1v1_bitwise_over_thousands_of_cycles():
    events: set[str] = set()
    compare("1v1", 4, 3000, policy=busy_actions, events=events, max_cycles=1200)
    seen = {e.removesuffix("_l").removesuffix("_r") for e in events}
    assert {"goal", "corner_kick", "goal_kick", "drop_ball", "time_up"} <= seen, seen


#: the left's kick-off, its taker at the ball
KICK_OFF_TOUCH_START = {
    "mode": "kick_off",
    "ball": [0.0, 0.0],
    "left": [[-0.6, 0.0, 0.0]],
    "right": [[-30.0, 0.0, 180.0]],
    "jitter": 0.05,
}


def test_touches_run_compiled_bitwise_and_a_takers_touch_is_a_fault():
    """The kick-off's taker kicks the ball softly, then dashes after it and runs into
    it: that touch is his second (a free-kick fault, the referee's own code); the
    touches in play_on that follow the fault's free kick run compiled (their hooks and
    the possession), bitwise the referee's."""
    from soccer_env.observations import MODE_CODE
    from soccer_env.play_modes import PlayMode

    set_plays = [MODE_CODE[PlayMode.KICK_OFF_L], MODE_CODE[PlayMode.FREE_KICK_R]]

    def kick_then_chase(venv, rng):
        kind = venv.envs[0].action_kind
        act = np.tile(kind.encode(None), (*venv.action_space.shape[:2], 1))
        modes = venv._ints[:, vector_match.MODE]
        for m in range(act.shape[0]):
            cmd = (
                commands.Kick(12.0, 0.0)
                if modes[m] in set_plays
                else commands.Dash(100.0, 0.0)
            )
            act[m, 0] = kind.encode(cmd)
        return act

    events: Counter = Counter()
    venvs: list = []
    terms = {"ball_progress": 0.5, "possession": 0.01, "first_touch": 0.2}
    compare(
        "1v1",
        3,
        120,
        policy=kick_then_chase,
        events=events,
        venvs=venvs,
        max_cycles=60,
        start=KICK_OFF_TOUCH_START,
        rewards=terms,
    )
    assert events["free_kick_fault_l"] >= 3, events


@pytest.mark.parametrize("how", ["kick", "touch"])
def test_a_possession_change_ends_a_drill_in_the_batched_env(how):
    """Drills that end when the other side wins the ball (``end_on_possession_change``)
    end there in the batched env too, whether the defender kicks the ball or it runs
    into him: the possession the compiled kicks and touches would change ends no
    episode there, so they take the single env's code in such drills."""
    scenario = "academy_3_vs_1_with_keeper"
    single = soccer_env.parallel_env(scenario)
    venv = vector_env(scenario, num_envs=1, autoreset=False)
    single.reset(seed=0)
    venv.reset(seed=0)
    kind = single.action_kind
    act = np.tile(kind.encode(None), (1, len(venv.agents), 1))
    for sim in (single.sim, venv.envs[0].sim):
        if how == "kick":  # the defender takes the ball and kicks it away
            sim.pos[5] = sim.pos[0] + (0.6, 0.0)
        else:  # the free ball at rest, the defender running into it
            sim.pos[0] = (20.0, 0.0)
            sim.vel[0] = (0.0, 0.0)
            sim.pos[5] = (21.0, 0.0)
            sim.vel[5] = (-0.8, 0.0)
    acts = {}
    if how == "kick":
        kick = kind.encode(commands.Kick(50.0, 90.0))
        acts = {"right_2": kick}
        act[0, venv.agents.index("right_2")] = kick
    out = single.step(acts)
    _, _, term, _, _ = venv.step(act)
    assert all(out[2].values()) and bool(term[0])


def test_reset_match_refuses_an_index_out_of_range():
    venv = vector_env("1v1", num_envs=2)
    venv.reset(seed=0)
    for bad in (2, -1, 1.0, True):
        with pytest.raises(ValueError, match="m must be a match index from 0 to 1"):
            venv.reset_match(bad)
    assert venv.reset_match(np.int64(1)).shape[0] == len(venv.agents)
