"""Determinism: same seed and actions → bitwise the same trajectory (in one process and
across processes, over a full 11v11 match); get_state()/set_state() continue exactly."""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import soccer_env

ROOT = Path(__file__).resolve().parents[1]


def random_actions(env, steps: int, seed: int) -> np.ndarray:
    """Actions for every agent and step, drawn once (float32, in the action space)."""
    rng = np.random.default_rng(seed)
    n = len(env.possible_agents)
    if env.config.action_kind == "discrete":
        return rng.integers(0, env.action_space("left_1").n, size=(steps, n))
    return rng.uniform(-1.0, 1.0, size=(steps, n, 13)).astype(np.float32)


class Recorder:
    """Folds a trajectory into a digest and keeps per-step values for comparisons."""

    def __init__(self) -> None:
        self.h = hashlib.sha256()
        self.steps: list[tuple] = []

    def add(self, env, out) -> None:
        obs, rew, term, trunc, info = out
        agents = sorted(obs)
        o = np.stack([obs[a] for a in agents])
        r = np.array([rew[a] for a in agents])
        flags = (tuple(term[a] for a in agents), tuple(trunc[a] for a in agents))
        terms = tuple(tuple(sorted(info[a]["reward_terms"].items())) for a in agents)
        sim = env.sim
        for arr in (o, r, sim.pos, sim.vel, sim.body, sim.stamina):
            self.h.update(np.ascontiguousarray(arr).tobytes())
        self.h.update(repr((flags, terms, sim.play_mode, sim.time, env.score)).encode())
        self.steps.append((o, r, flags, terms, sim.play_mode, sim.time))

    def digest(self) -> str:
        return self.h.hexdigest()


def play(
    env, actions, seed: int | None, steps: int | None = None, rec=None
) -> Recorder:
    """Play from reset(seed) (or from the current state if seed is None)."""
    rec = rec or Recorder()
    if seed is not None:
        env.reset(seed=seed)
    agents = env.possible_agents
    t = 0
    while env.agents and (steps is None or t < steps):
        rec.add(env, env.step(dict(zip(agents, actions[t % len(actions)]))))
        t += 1
    return rec


def test_two_envs_same_seed_same_trajectory_over_a_full_11v11_match():
    e1 = soccer_env.parallel_env("11v11")
    e2 = soccer_env.parallel_env("11v11")
    actions = random_actions(e1, 2000, seed=11)
    r1 = play(e1, actions, seed=2026)
    r2 = play(e2, actions, seed=2026)
    assert len(r1.steps) == len(r2.steps) >= 6000
    for t, (s1, s2) in enumerate(zip(r1.steps, r2.steps)):
        assert np.array_equal(s1[0], s2[0]), f"[{t}] observations differ"
        assert np.array_equal(s1[1], s2[1]), f"[{t}] rewards differ"
        assert s1[2:] == s2[2:], f"[{t}] {s1[2:]} != {s2[2:]}"
    assert r1.digest() == r2.digest()
    # it was a whole match: the second half began with the right team's kick-off, and
    # the match ended at time_over after 6000 cycles of the clock
    modes = [s[4] for s in r1.steps]
    assert "kick_off_r" in modes
    assert modes[-1] == "time_over" and r1.steps[-1][5] == 6000
    assert r1.steps[-1][2][0][0] is True  # terminated


def test_same_env_reset_with_the_same_seed_repeats_itself():
    e = soccer_env.parallel_env("3v3", max_cycles=400)
    actions = random_actions(e, 400, seed=1)
    assert play(e, actions, seed=5).digest() == play(e, actions, seed=5).digest()


def test_different_seeds_differ():
    e = soccer_env.parallel_env("3v3", max_cycles=50)
    actions = random_actions(e, 50, seed=1)
    assert play(e, actions, seed=5).digest() != play(e, actions, seed=6).digest()


def test_noise_off_is_independent_of_the_seed():
    """Without actuator noise the physics draws nothing: a check that the digest
    really follows the simulation, not only the seed."""
    e = soccer_env.parallel_env("3v3", noise=False, max_cycles=100)
    actions = random_actions(e, 100, seed=1)
    assert play(e, actions, seed=5).digest() == play(e, actions, seed=6).digest()


_SCRIPT = """
import sys, numpy as np
sys.path.insert(0, {tests!r})
import soccer_env
from test_env_determinism import play, random_actions
e = soccer_env.parallel_env("11v11")
print(play(e, random_actions(e, 2000, seed=11), seed=2026).digest())
"""


def test_across_processes_a_full_11v11_match_is_bitwise_identical():
    script = _SCRIPT.format(tests=str(ROOT / "tests"))
    procs = []
    for hash_seed in ("1", "2"):  # different string hashing in each process
        env = {**os.environ, "PYTHONHASHSEED": hash_seed}
        procs.append(
            subprocess.Popen(
                [sys.executable, "-c", script],
                cwd=ROOT,
                env=env,
                stdout=subprocess.PIPE,
                stderr=subprocess.PIPE,
                text=True,
            )
        )
    outs = [p.communicate(timeout=600) for p in procs]
    for p, (out, err) in zip(procs, outs):
        assert p.returncode == 0, err
    d1, d2 = (out.strip().splitlines()[-1] for out, _ in outs)
    here = play(
        soccer_env.parallel_env("11v11"),
        random_actions(soccer_env.parallel_env("11v11"), 2000, seed=11),
        seed=2026,
    ).digest()
    assert d1 == d2 == here


@pytest.mark.parametrize(
    "scenario, overrides",
    [
        ("3v3", {}),
        ("3v3", {"collision_model": "pymunk"}),
        ("1v1", {"referee": False, "start": {"jitter": 2.0}}),
        (
            "academy_3_vs_1_with_keeper",
            {
                "rewards": {"checkpoints": 1.0, "possession": 0.1},
                "end_on_possession_change": False,
            },
        ),
    ],
)
def test_get_state_set_state_continue_bitwise(scenario, overrides):
    e = soccer_env.parallel_env(scenario, max_cycles=600, **overrides)
    actions = random_actions(e, 600, seed=3)
    play(e, actions, seed=8, steps=150)
    snap = e.get_state()
    tail = actions[150:]

    def continuation(env):
        rec = play(env, tail, seed=None, steps=200)
        env.reset()  # no seed: the next episode's draws come from the restored np_random
        return play(env, tail, seed=None, steps=20, rec=rec).digest()

    first = continuation(e)
    # restore twice into the same env (the snapshot stays reusable) ...
    for _ in range(2):
        e.set_state(snap)
        assert continuation(e) == first
    # ... and into a fresh env that never ran
    fresh = soccer_env.parallel_env(scenario, max_cycles=600, **overrides)
    fresh.set_state(snap)
    assert continuation(fresh) == first


def test_set_state_restores_the_referee_mid_stoppage():
    """A snapshot taken while the referee waits after a goal restores its counters."""
    e = soccer_env.parallel_env("1v1", max_cycles=400)
    e.reset(seed=0)
    # put the ball on the goal line, rolling in: the referee calls goal_l
    e.sim.place_ball(52.0, 0.0)
    e.sim.vel[0] = (1.0, 0.0)
    e.sim.change_mode("play_on")
    noop = {a: None for a in e.agents}
    for _ in range(3):
        e.step(noop)
    assert e.sim.play_mode == "goal_l" and e.score == (1, 0)
    snap = e.get_state()
    actions = random_actions(e, 200, seed=4)
    first = play(e, actions, seed=None, steps=120)
    assert "kick_off_r" in [s[4] for s in first.steps]  # the referee's wait ran out
    e.set_state(snap)
    assert e.score == (1, 0) and e.sim.play_mode == "goal_l"
    assert play(e, actions, seed=None, steps=120).digest() == first.digest()


def test_get_state_before_reset_and_bad_snapshots():
    e = soccer_env.parallel_env("1v1")
    with pytest.raises(RuntimeError):
        e.get_state()
    with pytest.raises(ValueError):
        e.set_state({"nothing": 1})
    e.reset(seed=0)
    snap = e.get_state()
    with pytest.raises(ValueError, match="roster"):
        soccer_env.parallel_env("3v3").set_state(snap)
