"""Observations: the team-frame mirror, the "full" layout, decoding, bounds, kinds."""

from __future__ import annotations

import math

import gymnasium
import numpy as np
import pytest

import soccer_env
from soccer_env.commands import PLAY_MODES
from soccer_env.observations import (
    MODE_REL,
    OBSERVATION_KINDS,
    REL_MODES,
    FullObservation,
    relative_mode,
)


def _place(sim, left, right, ball, ball_vel=(0.0, 0.0), vel=None, body=None):
    """Put players (global frame) and the ball; velocities and bodies optional."""
    n_l = len(left)
    sim.pos[1 : 1 + n_l] = left
    sim.pos[1 + n_l :] = right
    sim.pos[0] = ball
    sim.vel[0] = ball_vel
    if vel is not None:
        sim.vel[1:] = vel
    if body is not None:
        sim.body[:] = body
        sim.body_c[:] = body


def _obs(env):
    """Observations of the env's current state (as a step would return them)."""
    from soccer_env import obs_kernels

    m = env._match
    obs_kernels.kickable(env.sim.pos, env._area2, env.sim.ball_holder, m.kickable)
    return dict(zip(env.possible_agents, env.observation_kind.observe(env.sim, m)))


def test_right_team_sees_the_world_turned_half_a_turn():
    """A world and its 180° turn with the teams swapped look the same to each player."""
    rng = np.random.default_rng(0)
    a = soccer_env.parallel_env(team_size=2, goalies=True, referee=False)
    b = soccer_env.parallel_env(team_size=2, goalies=True, referee=False)
    a.reset(seed=0)
    b.reset(seed=0)
    left = rng.uniform(-40, 40, (2, 2))
    right = rng.uniform(-40, 40, (2, 2))
    ball = rng.uniform(-40, 40, 2)
    bvel = rng.uniform(-2, 2, 2)
    vel = rng.uniform(-1, 1, (4, 2))
    body = rng.uniform(-math.pi, math.pi, 4)
    _place(a.sim, left, right, ball, bvel, vel, body)
    turned = np.concatenate([vel[2:], vel[:2]])
    tbody = np.concatenate([body[2:], body[:2]]) + math.pi
    _place(b.sim, -right, -left, -ball, -bvel, -turned, tbody)
    a.sim.stamina[:] = [8000, 7000, 6000, 5000]
    b.sim.stamina[:] = [6000, 5000, 8000, 7000]
    a.sim.play_mode, b.sim.play_mode = "kick_in_l", "kick_in_r"
    a._match.score, b._match.score = (2, 1), (1, 2)
    oa, ob = _obs(a), _obs(b)
    for u in (1, 2):
        np.testing.assert_allclose(oa[f"left_{u}"], ob[f"right_{u}"], atol=1e-6)
        np.testing.assert_allclose(oa[f"right_{u}"], ob[f"left_{u}"], atol=1e-6)
    view = a.decode_observation(oa["left_1"])
    assert view.play_mode == "kick_in_us"
    assert a.decode_observation(oa["right_1"]).play_mode == "kick_in_them"
    assert (view.score_us, view.score_them) == (2, 1)


def test_decode_gives_metres_in_the_team_frame():
    e = soccer_env.parallel_env(team_size=3, referee=False, noise=False)
    e.reset(seed=1)
    sim = e.sim
    sim.vel[1:] = np.linspace(-1, 1, 12).reshape(6, 2)
    sim.vel[0] = (1.5, -0.5)
    obs = _obs(e)
    kind = e.observation_kind
    for i, agent in enumerate(e.possible_agents):
        v = e.decode_observation(obs[agent])
        s = 1.0 if i < 3 else -1.0
        np.testing.assert_allclose(v.pos, s * sim.pos[1 + i], atol=1e-4)
        np.testing.assert_allclose(v.vel, s * sim.vel[1 + i], atol=1e-5)
        np.testing.assert_allclose(v.ball_pos, s * sim.pos[0], atol=1e-4)
        np.testing.assert_allclose(v.ball_vel, s * sim.vel[0], atol=1e-5)
        np.testing.assert_allclose(
            v.ball_rel, s * (sim.pos[0] - sim.pos[1 + i]), atol=1e-4
        )
        turned = sim.body[i] + (0.0 if s > 0 else math.pi)
        assert abs(math.remainder(float(v.body) - turned, 2 * math.pi)) < 1e-5
        assert bool(v.goalie) == bool(sim.goalie[i])
        mates = [j for j in (range(3) if s > 0 else range(3, 6)) if j != i]
        opps = list(range(3, 6) if s > 0 else range(3))
        assert v.mates_present.all() and v.opps_present.all()
        np.testing.assert_allclose(
            v.mates_pos, s * sim.pos[1 + np.array(mates)], atol=1e-4
        )
        np.testing.assert_allclose(
            v.opps_pos, s * sim.pos[1 + np.array(opps)], atol=1e-4
        )
        np.testing.assert_allclose(v.opps_stamina, sim.stamina[opps], rtol=1e-6)
        assert v.play_mode == "play_on"
    # the index helper points at the features decode reads
    o = obs["left_2"]
    assert o[kind.index("self", "x")] * 52.5 == pytest.approx(sim.pos[2, 0], abs=1e-4)
    assert o[kind.index("opp", "y", 2)] * 34 == pytest.approx(sim.pos[6, 1], abs=1e-4)
    assert o[kind.index("mode", "play_on")] == 1.0
    assert o[kind.index("match", "episode_time")] == 0.0
    with pytest.raises(ValueError):
        kind.index("opp", "y", 3)
    # a batch decodes with its leading axis
    batch = e.decode_observation(np.stack(list(obs.values())))
    assert batch.pos.shape == (6, 2) and batch.opps_pos.shape == (6, 3, 2)
    with pytest.raises(ValueError, match="values"):
        e.decode_observation(o[:-1])


def test_layout_sizes_and_padding():
    e = soccer_env.parallel_env("11v11")
    assert e.observation_space("left_1").shape == (10 + 8 + 9 * 21 + 57 + 4,)
    e = soccer_env.parallel_env("academy_3_vs_1_with_keeper")  # 3 v 2: slots of 3
    assert e.observation_kind.slots == 3
    obs, _ = e.reset(seed=0)
    right = e.decode_observation(obs["right_1"])
    assert right.mates_present.tolist() == [True, False]
    assert right.opps_present.tolist() == [True, True, True]
    left = e.decode_observation(obs["left_1"])
    assert left.mates_present.tolist() == [True, True]
    assert left.opps_present.tolist() == [True, True, False]
    assert (left.opps_pos[2] == 0).all() and left.opps_goalie.tolist() == [
        True,
        False,
        False,
    ]
    e11 = soccer_env.parallel_env("3v3", obs_team_slots=11)
    assert e11.observation_space("left_1").shape == (268,)
    with pytest.raises(ValueError, match="obs_team_slots"):
        soccer_env.parallel_env("3v3", obs_team_slots=2)


def test_relative_play_modes():
    assert len(REL_MODES) == len(PLAY_MODES) == 57
    assert relative_mode("kick_in_l", 1) == "kick_in_us"
    assert relative_mode("kick_in_l", -1) == "kick_in_them"
    assert relative_mode("goal_r", -1) == "goal_us"
    assert relative_mode("play_on", -1) == "play_on"
    for code, mode in enumerate(PLAY_MODES):
        assert REL_MODES[MODE_REL[0, code]] == relative_mode(mode, 1)
        assert REL_MODES[MODE_REL[1, code]] == relative_mode(mode, -1)
    with pytest.raises(ValueError):
        relative_mode("half_time", 1)


def test_extreme_states_are_clipped_into_the_space():
    e = soccer_env.parallel_env("1v1", referee=False)
    e.reset(seed=0)
    e.sim.pos[0] = (1e6, -1e6)
    e.sim.vel[0] = (50.0, -50.0)
    e.sim.pos[1] = (-300.0, 200.0)
    e._match.score = (2000, 0)
    obs = _obs(e)
    space = e.observation_space("left_1")
    assert all(space.contains(o) for o in obs.values())
    e._match.cycle = e._match.max_cycles
    assert e.state_space.contains(e.state())


def test_state_is_the_global_frame():
    e = soccer_env.parallel_env("3v3", referee=False)
    e.reset(seed=2)
    s = e.state()
    assert s.shape == e.state_space.shape and s.dtype == np.float32
    np.testing.assert_allclose(s[:2] * [52.5, 34], e.sim.pos[0], atol=1e-4)
    np.testing.assert_allclose(
        s[4 + 9 * 4 : 4 + 9 * 4 + 2] * [52.5, 34], e.sim.pos[5], atol=1e-4
    )
    mode = s[4 + 9 * 6 : 4 + 9 * 6 + 57]
    assert PLAY_MODES[int(np.argmax(mode))] == "play_on" and mode.sum() == 1


def test_a_new_observation_kind_plugs_in_without_touching_the_env(monkeypatch):
    class BallOnly:
        """The ball in the team frame, and a noisy copy drawn from the episode's rng."""

        def __init__(self, roster, params):
            self.roster = roster
            self.space = gymnasium.spaces.Box(-200, 200, (4,), np.float32)
            self.rng = None

        def reset(self, sim, rng):
            self.rng = np.random.default_rng(rng.integers(2**32))

        def observe(self, sim, match):
            s = self.roster.side[:, None].astype(np.float64)
            ball = s * sim.pos[0]
            noisy = ball + self.rng.normal(0, 0.1, ball.shape)
            return np.concatenate([ball, noisy], axis=1).astype(np.float32)

        def decode(self, obs):
            return {"ball": obs[:2]}

    monkeypatch.setitem(OBSERVATION_KINDS, "ball_only", BallOnly)
    e = soccer_env.parallel_env("1v1", obs_kind="ball_only")
    obs, _ = e.reset(seed=0)
    assert e.observation_space("left_1").shape == (4,)
    out = e.step({})[0]
    assert out["left_1"][0] == -out["right_1"][0]
    assert e.decode_observation(out["left_1"])["ball"].shape == (2,)
    with pytest.raises(ValueError, match="obs_kind"):
        soccer_env.parallel_env("1v1", obs_kind="sensor")


def test_full_observation_is_registered():
    assert OBSERVATION_KINDS["full"] is FullObservation


def test_decoding_atan2_is_the_compiled_one():
    """Decoded angles come from the compiled ``math.atan2`` (the action-map team's
    world builder's), in the inputs' float type, broadcast like ``np.arctan2``; within
    an ulp of numpy's (which runs a SIMD version with other last bits on AVX-512)."""
    from soccer_env.kernels import njit
    from soccer_env.obs_kernels import atan2

    @njit
    def scalar(y, x):
        return math.atan2(y, x)

    rng = np.random.default_rng(0)
    a = rng.uniform(-math.pi, math.pi, 2000)
    y, x = np.sin(a).astype(np.float32), np.cos(a).astype(np.float32)
    got = atan2(y, x)
    assert got.dtype == np.float32
    assert all(got[i] == scalar(y[i], x[i]) for i in range(0, 2000, 7))
    assert np.allclose(got, np.arctan2(y, x), rtol=0, atol=4e-7)
    assert atan2(y.astype(np.float64), x.astype(np.float64)).dtype == np.float64
    assert atan2(y[:6].reshape(2, 3), np.float32(1.0)).shape == (2, 3)
    assert atan2(np.float32(0.0), np.float32(-1.0)) == np.float32(math.pi)
