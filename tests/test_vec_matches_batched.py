"""A MatchGroup stepped by one batched env (the default where it runs the
configuration) returns exactly what one ``parallel_env`` per match returns:
observations, rewards, dones, infos, masks and opponents at every step, through
episode ends and resets, for the raw and the options prior."""

from __future__ import annotations

import numpy as np
import pytest

from training.vec_matches import MatchGroup


def _same(a, b):
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return type(a) is type(b) and a == b


@pytest.mark.parametrize(
    "scenario,prior,learners,pool,cycles",
    [
        ("1v1", "raw", "left", ["action_map", "random"], 60),
        ("1v1", "options", "left", ["action_map"], 50),
        ("3v3", "raw", "right", ["action_map"], 40),
        ("1v1", "raw", "both", [], 40),
    ],
)
def test_batched_group_is_the_per_match_envs(scenario, prior, learners, pool, cycles):
    kw = dict(
        scenario=scenario,
        n=3,
        learners=learners,
        prior=prior,
        prior_kwargs=None,
        overrides={
            "max_cycles": cycles,
            "rewards": {"scoring": 1.0, "ball_progress": 0.1},
        },
    )
    groups = [MatchGroup(**kw), MatchGroup(**kw, batched=False)]
    assert groups[0]._venv is not None and groups[1]._venv is None
    for g in groups:
        if pool:
            g.set_pool(pool, [1.0] * len(pool))
    outs = [g.reset([11, 12, 13], [None, None, None]) for g in groups]
    assert _same(outs[0], outs[1])
    rng = np.random.default_rng(0)
    g0 = groups[0]
    ends = 0
    for _ in range(2 * cycles + 5):
        n = 3 * g0.n_learners
        if g0.maskable:
            masks = g0.masks()
            acts = np.array([rng.choice(np.flatnonzero(m)) for m in masks])
        else:
            space = g0.priors[0][g0.sides[0]].action_space
            acts = rng.uniform(space.low, space.high, (n, *space.shape)).astype(
                space.dtype
            )
        outs = [g.step(acts) for g in groups]
        assert _same(outs[0], outs[1])
        ends += int(outs[0][2].sum())
    assert ends > 0  # the episodes ended and the matches were reset
    for g in groups:
        g.close()
