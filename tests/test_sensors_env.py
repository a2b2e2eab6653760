"""obs_kind="see": the env's observation built from each player's own see and sense_body."""

from __future__ import annotations

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test, seed_test

import soccer_env
from soccer_env.obs_see import MAX_AGE
from soccer_env.sensors import Draws


def _env(scenario="3v3", **kw):
    return soccer_env.parallel_env(scenario, obs_kind="see", **kw)


@pytest.mark.parametrize("kind", ["commands", "discrete"])
def test_parallel_api_test_passes(kind):
    parallel_api_test(_env(action_kind=kind), num_cycles=200)


def test_seed_test():
    seed_test(
        lambda: soccer_env.env("1v1", obs_kind="see", max_cycles=60), num_cycles=60
    )


def _run(seed: int, steps: int = 40) -> list[np.ndarray]:
    env = _env()
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(5)
    out = [np.stack(list(obs.values()))]
    for _ in range(steps):
        acts = {
            a: rng.uniform(-1, 1, env.action_space(a).shape).astype(np.float32)
            for a in env.agents
        }
        obs, *_ = env.step(acts)
        out.append(np.stack(list(obs.values())))
    return out


def test_same_seed_same_observations_other_seed_others():
    a, b, c = _run(3), _run(3), _run(4)
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    assert not all(np.array_equal(x, y) for x, y in zip(a, c, strict=True))


def test_what_is_not_seen_is_not_in_the_observation():
    env = _env()
    obs, _ = env.reset(seed=1)
    kind = env.observation_kind
    sim = env.sim
    n = sim.n_players
    # at reset every player looks once: the players it can see (cone or close) are known,
    # all others are zero slots
    frame = kind.senses.visual(np.arange(n), draws=_keep_all(n))
    for i, agent in enumerate(env.agents):
        v = env.decode_observation(obs[agent])
        mates = [j for j in range(n) if sim.side[j] == sim.side[i] and j != i]
        opps = [j for j in range(n) if sim.side[j] != sim.side[i]]
        for known, players in ((v.mates_known, mates), (v.opps_known, opps)):
            for slot, j in enumerate(players):
                visible = frame.pl_seen[i, j] or frame.pl_close[i, j]
                if not visible:
                    assert not known[slot], (agent, j)
        assert v.ball_known == (frame.ball_seen[i] or frame.ball_close[i])


def _keep_all(n: int) -> Draws:
    return Draws.neutral(n, n)


def test_a_seen_ball_is_where_it_is_and_is_forgotten_by_age():
    env = _env("1v1", referee=False)
    obs, _ = env.reset(seed=2)
    sim = env.sim
    agent = env.agents[0]
    # turn the left player towards the ball, narrow view: a see every cycle
    a = env.action_kind.encode(None, view="narrow")
    for _ in range(3):
        obs, *_ = env.step({agent: a})
    v = env.decode_observation(obs[agent])
    if v.ball_seen:
        d = np.linalg.norm(sim.pos[0] - sim.pos[1])
        assert np.linalg.norm(v.ball_pos - sim.pos[0]) < 0.1 * d + 0.5
    # hide the ball behind him, far away: it ages and is forgotten after MAX_AGE cycles
    sim.trainer("(move (ball) -52 30 0 0 0)")
    sim.trainer("(move (player left 1) 40 0 0 0 0)")
    for _ in range(MAX_AGE + 2):
        obs, *_ = env.step({agent: a})
    v = env.decode_observation(obs[agent])
    assert not v.ball_known and not v.ball_seen


def test_self_localisation_from_flags():
    env = _env(referee=False)
    obs, _ = env.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(20):
        acts = {
            a: rng.uniform(-1, 1, env.action_space(a).shape).astype(np.float32)
            for a in env.agents
        }
        obs, *_ = env.step(acts)
    sim = env.sim
    for i, agent in enumerate(env.agents):
        v = env.decode_observation(obs[agent])
        if v.localised:
            true = sim.pos[1 + i] * (1 if sim.side[i] > 0 else -1)
            assert np.linalg.norm(v.pos - true) < 3.0, (agent, v.pos, true)


def test_view_and_neck_actions_reach_the_senses():
    env = _env("1v1", referee=False)
    env.reset(seed=0)
    agent = env.agents[0]
    env.step({agent: env.action_kind.encode(None, neck=45.0, view="wide")})
    se = env.observation_kind.senses
    assert se.view[0] == 2
    assert round(float(np.degrees(env.sim.neck_c[0]))) == 45
    d = soccer_env.parallel_env(
        "1v1", referee=False, obs_kind="see", action_kind="discrete"
    )
    d.reset(seed=0)
    d.step({agent: d.action_kind.encode("narrow")})
    assert d.observation_kind.senses.view[0] == 0


def test_bad_sensor_actions_are_refused():
    env = _env("1v1")
    env.reset(seed=0)
    agent = env.agents[0]
    bad = env.action_kind.encode(None)
    bad[13] = np.nan
    with pytest.raises(ValueError, match=agent):
        env.step({agent: bad})
    d = soccer_env.parallel_env("1v1", obs_kind="see", action_kind="discrete")
    d.reset(seed=0)
    with pytest.raises(ValueError, match="0..62"):
        d.step({agent: 63})


def test_state_stays_global_and_snapshots_continue_identically():
    env = _env()
    env.reset(seed=9)
    assert env.state().shape == env.state_space.shape
    rng = np.random.default_rng(1)
    acts = [
        {a: rng.uniform(-1, 1, (18,)).astype(np.float32) for a in env.agents}
        for _ in range(30)
    ]
    for a in acts[:10]:
        env.step(a)
    snap = env.get_state()
    first = [np.stack(list(env.step(a)[0].values())) for a in acts[10:]]
    env.set_state(snap)
    again = [np.stack(list(env.step(a)[0].values())) for a in acts[10:]]
    assert all(np.array_equal(x, y) for x, y in zip(first, again, strict=True))


def test_the_server_sensor_parameters_take_effect():
    """visible_distance / quantize_step set on the env reach the senses."""
    from soccer_env.sensors import Senses

    env = soccer_env.parallel_env(
        "1v1", obs_kind="see", visible_distance=5.0, quantize_step=0.2, max_cycles=3
    )
    env.reset(seed=0)
    p = Senses(env.sim).params
    assert (p.visible_distance, p.quantize_step, p.quantize_step_l) == (5.0, 0.2, 0.01)
