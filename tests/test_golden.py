"""Golden digests pinned before the architecture refactor (issue 16): the same seeds and
actions must give bitwise the same trajectories after any change that claims "no
behaviour change" — the env under random actions (11v11, referee on, 3,000 cycles) and
whole matches of the action-map team (its decisions included).

A digest here changes only with a deliberate change of behaviour; then say so in the
commit and pin the new value.
"""

from __future__ import annotations

import hashlib

import numpy as np

import soccer_env
from agents import play_match


def _fold(h, env) -> None:
    sim = env.sim
    for arr in (sim.pos, sim.vel, sim.body, sim.stamina):
        h.update(np.ascontiguousarray(arr).tobytes())
    h.update(repr((str(sim.play_mode), int(sim.time), tuple(env.score))).encode())


def env_digest(scenario: str, cycles: int, seed: int, action_seed: int) -> str:
    env = soccer_env.parallel_env(scenario, max_cycles=cycles)
    rng = np.random.default_rng(action_seed)
    obs, _ = env.reset(seed=seed)
    h = hashlib.sha256()
    agents = list(env.possible_agents)
    while env.agents:
        acts = rng.uniform(-1.0, 1.0, size=(len(agents), 13)).astype(np.float32)
        obs, rew, term, trunc, info = env.step(dict(zip(agents, acts)))
        for a in agents:
            h.update(np.ascontiguousarray(obs[a]).tobytes())
            h.update(np.float64(rew[a]).tobytes())
        _fold(h, env)
    return h.hexdigest()


def match_digest(
    left: str, right: str, scenario: str, cycles: int, seed: int
) -> tuple[str, tuple]:
    h = hashlib.sha256()
    res = play_match(
        left,
        right,
        scenario=scenario,
        seed=seed,
        max_cycles=cycles,
        render=lambda env: _fold(h, env),
    )
    return h.hexdigest(), tuple(res["score"])


def test_env_11v11_random_actions_3000_cycles():
    assert env_digest("11v11", 3000, seed=2026, action_seed=11) == GOLDEN["env_11v11"]


def test_action_map_vs_action_map_3v3():
    assert (
        match_digest("action_map", "action_map", "3v3", 1500, seed=3)
        == GOLDEN["am_3v3"]
    )


def test_action_map_vs_chaser_1v1():
    assert match_digest("action_map", "chaser", "1v1", 3000, seed=4) == GOLDEN["am_1v1"]


GOLDEN: dict = {
    "env_11v11": "0592e88c0110861f3fde799f1c75e13d5ce10f80217abb3ee5ba179210429a08",
    "am_3v3": (
        "e8009d0a5d71bc5af7762f409e3e7e630251e38929bf2bd355f449dc362e2354",
        (1, 0),
    ),
    "am_1v1": (
        "8b7502971bc530c8f540b41888bfdd0319df56d027990b1680f6c3c1d8789517",
        (2, 1),
    ),
}
