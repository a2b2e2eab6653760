"""Batched decisions and worker processes give exactly the one-player results.

* :func:`agents.action_map.decide_many` (the action-map teams of several matches decided
  in one call, their observations decoded together) returns, bit for bit, the actions
  of each team's own ``act`` on recorded situations: 1v1, 3v3 with goalies and set
  pieces, both sides, the commands and the discrete action kinds.
* :class:`training.vec_env.SoccerVecEnv` with worker processes returns the same
  observations, rewards, dones, infos and masks as in-process.
"""

from __future__ import annotations

import numpy as np
import pytest

import agents
import soccer_env
from agents.action_map import decide_many


def _record(scenario: str, seed: int, cycles: int, **overrides) -> list[dict]:
    """The observation dicts of an action_map v chaser match (the recorded situations)."""
    env = soccer_env.parallel_env(scenario, max_cycles=cycles, **overrides)
    left = agents.make_policy("action_map", env=env, side="left", seed=seed)
    right = agents.make_policy("chaser", env=env, side="right", seed=seed + 1)
    obs, _ = env.reset(seed=seed)
    out = []
    while env.agents:
        out.append({a: o.copy() for a, o in obs.items()})
        acts = left.act(obs)
        acts.update(right.act(obs))
        obs, *_ = env.step(acts)
    return out


def _same(a: dict, b: dict) -> bool:
    return a.keys() == b.keys() and all(
        np.asarray(a[k]).dtype == np.asarray(b[k]).dtype
        and np.array_equal(np.asarray(a[k]), np.asarray(b[k]))
        for k in a
    )


CASES = [  # (scenario, seed, cycles, overrides)
    ("1v1", 0, 250, {}),
    ("1v1", 1, 200, {"action_kind": "discrete"}),
    ("3v3", 2, 160, {}),
]


@pytest.fixture(scope="module")
def recorded() -> list[list[dict]]:
    return [_record(sc, s, n, **ov) for sc, s, n, ov in CASES]


@pytest.mark.parametrize("side", ["left", "right"])
def test_decide_many_is_the_one_player_path(side, recorded):
    recs = recorded
    envs = [soccer_env.parallel_env(sc, max_cycles=n, **ov) for sc, _, n, ov in CASES]

    def team(env):
        p = agents.make_policy("action_map", env=env, side=side, seed=0)
        p.reset(0)
        return p

    single = [team(env) for env in envs]
    batched = [team(env) for env in envs]
    # a non-batchable policy and an empty slot in the same call
    extra_env = soccer_env.parallel_env("1v1")
    chaser = agents.make_policy("chaser", env=extra_env, side=side, seed=0)
    kicks = tasks = 0
    for t in range(max(len(r) for r in recs)):
        live = [i for i, r in enumerate(recs) if t < len(r)]
        obs = [recs[i][t] for i in live]
        want = [single[i].act(o) for i, o in zip(live, obs)]
        got = decide_many(
            [batched[i] for i in live] + [chaser, None],
            obs + [recs[0][min(t, len(recs[0]) - 1)], {}],
        )
        assert got[-1] == {} and len(got) == len(live) + 2
        for i, w, g in zip(live, want, got):
            assert _same(w, g), (CASES[i], t, w, g)
            assert [d.task for d in single[i].last.values()] == [
                d.task for d in batched[i].last.values()
            ]
            kicks += sum(
                d.task in ("MakeGoal", "Pass", "Dribble", "Clear")
                for d in single[i].last.values()
            )
            tasks += len(single[i].last)
    assert kicks > 10 and tasks > 500  # the situations include kicks, not only runs


def test_vec_env_workers_match_in_process():
    from training.vec_env import SoccerVecEnv

    def run(workers: int, prior: str) -> list:
        venv = SoccerVecEnv(
            "1v1",
            3,
            prior=prior,
            opponents=["action_map", "chaser"],
            workers=workers,
            start_method="fork",
            max_cycles=25,
        )
        out = [venv.reset(seed=5)]
        rng = np.random.default_rng(0)
        for _ in range(55):  # across two auto-resets
            if venv.maskable:
                masks = venv.action_masks()
                out.append(masks.copy())
                acts = np.array([rng.choice(np.flatnonzero(m)) for m in masks])
            else:
                acts = rng.uniform(-1, 1, (venv.num_envs, *venv.action_space.shape))
            obs, rew, done, infos = venv.step(acts.astype(np.float32))
            out += [obs, rew, done, [sorted(i.items(), key=str) for i in infos]]
        out.append(list(venv.opponent_spec))
        assert venv.get_attr("max_cycles", [0]) == [25]
        venv.close()
        return out

    for prior in ("raw", "options"):
        a, b = run(0, prior), run(2, prior)
        assert len(a) == len(b)
        for x, y in zip(a, b):
            if isinstance(x, np.ndarray):
                assert np.array_equal(x, y)
            else:
                assert repr(x) == repr(y)


def test_worker_errors_are_reported():
    from training.vec_env import SoccerVecEnv

    with pytest.raises(ValueError, match="workers"):
        SoccerVecEnv("1v1", 2, workers=-1)
    venv = SoccerVecEnv(
        "1v1", 2, opponents=["no_such_policy"], workers=1, start_method="fork"
    )
    with pytest.raises(RuntimeError, match="no_such_policy"):
        venv.reset(seed=0)
    venv.close()


def test_compiled_obstacle_paths_are_the_numpy_reference():
    from agents import kernels
    from agents.motion import coast_steps, make_model, obstacle_path

    m = make_model()
    rng = np.random.default_rng(0)
    for _ in range(100):
        n = int(rng.integers(1, 8))
        pos = rng.uniform(-50, 50, (n, 2))
        vel = rng.uniform(-1.3, 1.3, (n, 2)) * rng.choice([0.0, 0.05, 0.3, 1.0], (n, 1))
        h = int(rng.choice([13, 100]))
        t, f = coast_steps(h, m.player_decay)
        out = np.empty((n, h + 1, 2))
        kernels.obstacle_paths(pos, vel, t, f, m.player_decay, m.player_speed_max, out)
        assert np.array_equal(out, obstacle_path(pos, vel, h, m))


def test_effort_memory_is_the_server_rule():
    """The effort follows Player::updateStamina from the observed stamina (the numpy
    formulation the team used before, element for element)."""
    from agents.action_map import ActionMapPolicy
    from agents.world import make_world

    env = soccer_env.parallel_env("3v3")
    team = ActionMapPolicy(env, "left")
    m = team.model
    rng = np.random.default_rng(1)
    effort, last = team.effort.copy(), team.last_stamina.copy()
    seen = set()
    for _ in range(400):
        w = make_world(
            m, (0.0, 0.0), [(-10, 0, 0), (-5, 5, 0), (-5, -5, 0)], [(10, 0, 0)]
        )
        st = rng.choice(
            [
                rng.uniform(0, 0.3 * m.stamina_max),
                rng.uniform(0, m.stamina_max),
                last[0] + m.stamina_inc_max + 2.0,
                m.stamina_max,
            ],
            size=3,
            p=[0.6, 0.2, 0.1, 0.1],
        )
        w.us_stamina = np.minimum(st, m.stamina_max)
        s = w.us_stamina
        rec = s > last + m.stamina_inc_max + 1.0
        effort = np.where(
            s <= m.effort_dec_thr * m.stamina_max,
            np.maximum(m.effort_min, effort - m.effort_dec),
            effort,
        )
        effort = np.where(
            s >= m.effort_inc_thr * m.stamina_max,
            np.minimum(m.effort_max, effort + m.effort_inc),
            effort,
        )
        effort = np.where(rec, m.effort_max, effort)
        last = s.copy()
        team._update_memory(w)
        team.prev_world = w
        assert np.array_equal(team.effort, effort)
        seen |= {float(e) for e in effort}
    assert len(seen) > 5  # the effort did fall and recover
