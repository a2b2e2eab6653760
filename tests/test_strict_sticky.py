"""Strict stickiness (the paper's "remains active as long as its valid conditions are
fulfilled"): a task with real conditions holds the player; the always-true fallback
TurntoBall does not (issue 10, item 5)."""

from __future__ import annotations

from agents.action_map import designated_kicker
from agents.arbiter import Arbiter, ArbiterConfig, TeamShared
from agents.formation import Formation
from agents.motion import make_model
from agents.primitives import MapContext
from agents.world import make_world

MODEL = make_model()
STRICT = ArbiterConfig(strict_sticky=True)


def decide(world, prev, cfg):
    formation = Formation(world.us_goalie, MODEL.goal_half_width)
    shared = TeamShared(
        world=world,
        formation=formation,
        kicker=designated_kicker(world),
        deflocs=formation.locations(world.focus_point()),
    )
    return Arbiter(cfg).decide(MapContext(world, 0), shared, 0, prev)


def kickable_at_goal():
    return make_world(
        MODEL, ball=(40.5, 2.0), us=[(40.0, 2.0, 0.0)], them=[(10.0, 0.0, 0.0)]
    )


def test_a_task_with_valid_conditions_stays_active():
    assert decide(kickable_at_goal(), "Dribble", STRICT).task == "Dribble"
    assert decide(kickable_at_goal(), "Dribble", ArbiterConfig()).task == "MakeGoal"


def test_the_always_true_fallback_does_not_hold_the_player():
    """Regression: TurntoBall's keep condition is always true, so strict stickiness
    kept every player turning to the ball for the rest of the match."""
    assert decide(kickable_at_goal(), "TurntoBall", STRICT).task == "MakeGoal"
    far = make_world(
        MODEL, ball=(5.0, 0.0), us=[(0.0, 0.0, 0.0)], them=[(40.0, 0.0, 0.0)]
    )
    assert decide(far, "TurntoBall", STRICT).task == "CatchBall"
