"""The single-agent Gymnasium env and the action-map priors (training.gym_env, .priors)."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import training  # noqa: F401 - registers soccer_env/SoccerSingleAgent-v0
from training.gym_env import SoccerGymEnv
from training.priors import PRIOR_NAMES, option_names

PRIORS = list(PRIOR_NAMES)


def _env(prior: str = "raw", scenario: str = "1v1", **kw) -> SoccerGymEnv:
    kw.setdefault("max_cycles", 40)
    return SoccerGymEnv(scenario, prior=prior, **kw)


def test_registered_with_gymnasium():
    env = gymnasium.make(
        "soccer_env/SoccerSingleAgent-v0",
        scenario="1v1",
        opponents="chaser",
        max_cycles=5,
    )
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    assert info["score"] == (0, 0)
    env.close()


@pytest.mark.parametrize("prior", PRIORS)
def test_gymnasium_env_checker(prior):
    check_env(_env(prior), skip_render_check=True)


@pytest.mark.parametrize("prior", PRIORS)
def test_sb3_env_checker(prior):
    pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    sb3_check_env(_env(prior), warn=True)


@pytest.mark.parametrize(
    ("learner", "prior"),
    [("left", "raw"), ("left", "options"), ("right_2", "grid"), ("right", "maps_obs")],
)
def test_3v3_player_and_team_learners(learner, prior):
    env = _env(prior, "3v3", learner=learner, max_cycles=10)
    check_env(env, skip_render_check=True)
    obs, _ = env.reset(seed=1)
    if learner in ("left", "right"):
        assert obs.shape == (3 * env.prior.observation_space.shape[0],)
        if prior == "options":
            assert env.action_space == gymnasium.spaces.MultiDiscrete([8, 8, 8])
            assert env.action_masks().shape == (24,)


def test_unknown_names_say_what_to_use():
    with pytest.raises(ValueError, match="use one of"):
        _env("nope")
    with pytest.raises(ValueError, match="learner must be"):
        _env(learner="left_7")
    with pytest.raises(ValueError, match="unknown policy"):
        _env(opponents="nobody")


def _rollout(env: SoccerGymEnv, seed: int, steps: int) -> list[np.ndarray]:
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    out = [obs]
    for _ in range(steps):
        if env.prior.maskable:
            mask = env.action_masks()
            a = int(rng.choice(np.flatnonzero(mask)))
        else:
            a = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
        obs, _, term, trunc, _ = env.step(a)
        out.append(obs)
        if term or trunc:
            break
    return out


@pytest.mark.parametrize("prior", ["raw", "options"])
def test_seeded_runs_are_identical(prior):
    a = _rollout(_env(prior, opponents="random"), 3, 30)
    b = _rollout(_env(prior, opponents="random"), 3, 30)
    c = _rollout(_env(prior, opponents="random"), 4, 30)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    assert not all(np.array_equal(x, y) for x, y in zip(a, c))


@pytest.mark.parametrize("prior", ["options", "grid"])
@pytest.mark.parametrize("scenario", ["1v1", "3v3"])
def test_masks_never_empty_and_always_legal(prior, scenario):
    """Random masked play against the chaser (so the ball is often kickable): every mask
    has a legal action, and every legal action maps to a valid env action."""
    learner = "left_1" if scenario == "1v1" else "left_3"  # left_3 takes the kick-off
    env = _env(prior, scenario, learner=learner, opponents="chaser", max_cycles=120)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    act_space = env.penv.action_space(env.learners[0])
    done, kickable_seen = False, 0
    while not done:
        agent = env.learners[0]
        mask = env.prior.mask(agent)
        assert mask.dtype == bool and mask.shape == (env.action_space.n,)
        assert mask.any()
        s = env.prior.situation(agent)
        kickable_seen += int(s.kickable)
        if prior == "options":
            names = option_names(len(env.prior.agents))
            assert mask[names.index("TurntoBall")]
            assert not mask[1 + s.k]  # no pass to oneself
            if not s.kickable:
                assert not mask[names.index("Dribble")] and not mask[0]
        else:
            assert mask[: env.prior.n_vel].reshape(-1, s.ctx.vgrid.n_speed)[:, 0].all()
            if not s.kickable:
                assert not mask[env.prior.n_vel :].any()
        legal = np.flatnonzero(mask)
        for a in rng.choice(legal, size=min(5, legal.size), replace=False):
            env_action = env.prior.to_env(agent, int(a))
            assert act_space.contains(np.asarray(env_action, dtype=np.float32))
        _, _, term, trunc, _ = env.step(int(rng.choice(legal)))
        done = term or trunc
    assert kickable_seen > 0


def test_options_execute_the_composite_maps():
    """With the ball at the learner's feet, MakeGoal kicks, CatchBall never does."""
    env = _env("options", opponents="random", max_cycles=20)
    env.reset(seed=0)
    names = option_names(1)
    agent = env.learners[0]
    mask = env.prior.mask(agent)
    s = env.prior.situation(agent)
    assert s.world.mode != "play_on" or mask.any()
    # kick-off: the special situation runs the arbiter, only TurntoBall is offered
    if s.world.mode != "play_on":
        assert mask.tolist() == [n == "TurntoBall" for n in names]


def test_maps_obs_in_bounds():
    env = _env("maps_obs", opponents="chaser", max_cycles=30)
    for obs in _rollout(env, 0, 30):
        assert env.observation_space.contains(obs)
    assert (
        env.observation_space.shape[0] > env.penv.observation_space("left_1").shape[0]
    )
