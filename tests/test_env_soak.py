"""Random and scripted play over many cycles: no NaN, no overlaps, every goal a goal.

The long soak (≥ 100,000 cycles across team sizes) is marked slow
(``pytest -m slow tests/test_env_soak.py``); a short one runs with the suite. The scripted
``chaser`` acts from decoded observations only (it is also the proof that the decode
helper is enough for a scripted agent) and makes goals happen, so that the goal check
has something to check.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import soccer_env
from soccer_env import commands
from soccer_env.params import GOAL_DEPTH, GOAL_POST_RADIUS, PITCH_LENGTH

GOAL = (52.5, 0.0)  # the opponent goal in every team's own frame


def _angle(dx: float, dy: float, body: float) -> float:
    """Degrees from the body direction to (dx, dy), in [-180, 180)."""
    return (math.degrees(math.atan2(dy, dx) - body) + 180.0) % 360.0 - 180.0


def chaser(view, kind, rng: np.random.Generator | None = None):
    """Run at the ball, turn to it when it is behind, kick it at the opponent goal.

    ``view`` is a decoded "full" observation (team frame): the policy sees nothing else.
    With ``rng`` the shot aims anywhere between the posts.
    """
    x, y = (float(v) for v in view.pos)
    body = float(view.body)
    if view.kickable:
        gy = GOAL[1] if rng is None else rng.uniform(-6.0, 6.0)
        return kind.encode(commands.Kick(100.0, _angle(GOAL[0] - x, gy - y, body)))
    bx, by = (float(v) for v in view.ball_pos)
    d = _angle(bx - x, by - y, body)
    if abs(d) > 30.0:
        return kind.encode(commands.Turn(d))
    return kind.encode(commands.Dash(100.0, d))


def crossed_between_the_posts(prev, cur, goal_width: float, ball_size: float) -> bool:
    """The ball's path of the cycle crosses a goal line between the posts (checked here
    independently of the env's and the referee's own tests)."""
    line = PITCH_LENGTH / 2.0 + ball_size
    (x0, y0), (x1, y1) = prev, cur
    if not (abs(x0) <= line < abs(x1)) or x0 * x1 < 0:
        return False
    t = (math.copysign(line, x1) - x0) / (x1 - x0)
    return abs(y0 + t * (y1 - y0)) <= goal_width / 2.0 + GOAL_POST_RADIUS


PAIR_TOL = {"rcss": 1e-6, "pymunk": 0.02}  # metres, two bodies alone
PILEUP_TOL = 0.1  # metres, three or more bodies pressed together
NEAR = 0.05  # metres: bodies closer than this to a third one count as a pile-up


def check_cycle(env, physics: bool) -> None:
    """No NaN anywhere in the state; and, in cycles the physics is in charge of (play on,
    this cycle and the last), no object in a goal post and no two objects overlapping.

    Tolerances, and why: two bodies on their own are separated exactly by the "rcss"
    model (``PAIR_TOL``; pymunk's solver leaves up to a centimetre). Three or more
    bodies pressed together (within ``NEAR`` of each other) are separated in at most
    ten passes, by the server's model as by the server, which can leave a few
    centimetres (``PILEUP_TOL``). In the pymunk model a player who kicked or tackled the
    ball this cycle may end it overlapping the ball (the kick is the interaction; see
    docs/physics.md). Outside play on the referee places players
    (``placePlayersInTheirField``, goal kicks, clearing the ball's surroundings) without
    resolving collisions, and the server's collisions do not know the posts, so a
    cleared player can be pushed into one: only NaN is checked then.
    """
    sim = env.sim
    for name in (
        "pos",
        "vel",
        "acc",
        "body",
        "body_c",
        "neck",
        "stamina",
        "effort",
        "recovery",
        "capacity",
        "leg_power",
        "leg_dir",
    ):
        assert np.isfinite(getattr(sim, name)).all(), (name, sim.cycle)
    if not physics:
        return
    pos, size = sim.pos, sim.size
    posts = np.asarray(sim.posts)
    dp = np.sqrt(((pos[:, None, :] - posts[None, :, :]) ** 2).sum(-1))
    post_gap = dp - (size[:, None] + GOAL_POST_RADIUS)
    worst_post = float(post_gap.min())
    where = np.unravel_index(post_gap.argmin(), post_gap.shape)
    assert worst_post >= -1e-6, (sim.cycle, sim.play_mode, "post", where, worst_post)
    d = np.sqrt(((pos[:, None, :] - pos[None, :, :]) ** 2).sum(-1))
    gap = d - (size[:, None] + size[None, :])
    np.fill_diagonal(gap, np.inf)
    near = (gap < NEAR).sum(axis=1)  # how many bodies are (nearly) touching each one
    exempt = {sim.ball_holder} if sim.ball_holder >= 0 else set()
    if sim.params.collision_model == "pymunk":
        exempt |= set(env._events.kicked)
    for i in exempt:
        gap[0, 1 + i] = gap[1 + i, 0] = np.inf
    pair_tol = PAIR_TOL[sim.params.collision_model]
    for a, b in zip(*np.nonzero(np.triu(gap < -pair_tol))):
        alone = near[a] == 1 and near[b] == 1
        tol = pair_tol if alone else PILEUP_TOL
        assert gap[a, b] >= -tol, (
            sim.cycle,
            sim.play_mode,
            int(a),
            int(b),
            float(gap[a, b]),
            "alone" if alone else "pile-up",
        )


def soak(scenario: str, cycles: int, seed: int, scripted: float, **overrides) -> dict:
    """Play ``cycles`` steps (resetting as episodes end); a share ``scripted`` of the
    agents chase the ball, the others act at random. Returns counts."""
    env = soccer_env.parallel_env(scenario, **overrides)
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    p = env.params
    kind = env.action_kind
    space = env.action_space(env.possible_agents[0])
    space.seed(seed)
    goals = episodes = 0
    script = {a: rng.random() < scripted for a in env.possible_agents}
    for _ in range(cycles):
        acts = {
            a: (
                chaser(env.decode_observation(obs[a]), kind, rng)
                if script[a]
                else space.sample()
            )
            for a in env.agents
        }
        score = env.score
        prev_ball = tuple(env.sim.pos[0])
        prev_mode = env.sim.play_mode
        obs, rew, _term, _trunc, _info = env.step(acts)
        check_cycle(env, physics=prev_mode == env.sim.play_mode == "play_on")
        space_ = env.observation_space(env.possible_agents[0])
        assert all(space_.contains(o) for o in obs.values())
        if env.score != score:
            goals += 1
            assert sum(env.score) == sum(score) + 1
            scorers = "left" if env.score[0] > score[0] else "right"
            assert env._events.goal == (1 if scorers == "left" else -1)
            ball = env._events.ball
            assert crossed_between_the_posts(
                prev_ball, ball, p.goal_width, p.ball_size
            ), (prev_ball, ball)
            assert all(
                r == (1.0 if a.startswith(scorers) else -1.0)
                for a, r in rew.items()
                if "scoring" in env.config.rewards
            )
        if not env.agents:
            episodes += 1
            obs, _ = env.reset()
            script = {a: rng.random() < scripted for a in env.possible_agents}
    return {"goals": goals, "episodes": episodes}


def test_short_soak_3v3_with_the_referee():
    counts = soak("3v3", 3000, seed=1, scripted=0.6)
    assert counts["goals"] >= 1


def test_short_soak_without_the_referee_and_the_pymunk_model():
    counts = soak(
        "1v1", 1500, seed=2, scripted=1.0, referee=False, collision_model="pymunk"
    )
    assert counts["goals"] >= 1


def test_the_chaser_scores_into_the_empty_goal_from_observations_alone():
    env = soccer_env.parallel_env("academy_empty_goal")
    obs, _ = env.reset(seed=0)
    while env.agents:
        obs, rew, term, _trunc, _ = env.step(
            {"left_1": chaser(env.decode_observation(obs["left_1"]), env.action_kind)}
        )
    assert rew["left_1"] == 1.0 and term["left_1"] and env.score == (1, 0)


SOAK = [
    # (scenario, cycles, overrides): 103,000 cycles in all
    ("1v1", 20000, {}),
    ("3v3", 20000, {}),
    ("5v5", 15000, {}),
    ("11v11", 20000, {}),
    ("3v3", 8000, {"referee": False}),
    ("5v5", 8000, {"collision_model": "pymunk"}),
    ("academy_3_vs_1_with_keeper", 4000, {}),
    ("academy_run_to_score_with_keeper", 4000, {}),
    ("academy_penalty", 4000, {}),
]


@pytest.mark.slow
@pytest.mark.parametrize("scenario, cycles, overrides", SOAK)
def test_soak(scenario, cycles, overrides):
    counts = soak(scenario, cycles, seed=cycles, scripted=0.5, **overrides)
    assert counts["episodes"] >= 1 or cycles < 8000
    if not scenario.startswith("academy"):
        assert counts["goals"] >= 1


def test_soak_plan_covers_100k_cycles_and_every_team_size():
    assert sum(c for _, c, _ in SOAK) >= 100_000
    sizes = {soccer_env.parallel_env(s, **o).config.team_size_left for s, _, o in SOAK}
    assert {1, 3, 5, 11} <= sizes
    assert GOAL_DEPTH > 0  # the goal's depth is drawn; goals still count at the line
