"""The arbiter's task choice in constructed situations (spec §6, §7, §12.8)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from agents.action_map import designated_kicker
from agents.arbiter import Arbiter, ArbiterConfig, TeamShared, specloc
from agents.formation import Formation, formation_roles, goalie_location
from agents.motion import make_model
from agents.primitives import MapContext
from agents.world import make_world
from soccer_env import commands
from soccer_env.observations import RelativeMode

MODEL = make_model()


def decide(world, k=0, prev=None, cfg=None, **team):
    formation = Formation(world.us_goalie, MODEL.goal_half_width)
    shared = TeamShared(
        world=world,
        formation=formation,
        kicker=team.pop("kicker", designated_kicker(world)),
        deflocs=team.pop("deflocs", formation.locations(world.focus_point())),
        **team,
    )
    return Arbiter(cfg).decide(MapContext(world, k), shared, k, prev)


def test_kickable_in_front_of_an_open_goal_shoots():
    w = make_world(
        MODEL, ball=(40.5, 2.0), us=[(40.0, 2.0, 0.0)], them=[(10.0, 0.0, 0.0)]
    )
    d = decide(w)
    assert d.task == "MakeGoal" and isinstance(d.command, commands.Kick)
    assert d.cell is not None and d.cell.weight >= math.exp(-3.0)


def test_goalie_in_the_way_no_shot_but_a_pass_to_the_free_mate():
    w = make_world(
        MODEL,
        ball=(20.5, 0.0),
        us=[(20.0, 0.0, 0.0), (32.0, 15.0, 180.0)],
        them=[(45.0, 0.0, 180.0), (21.5, -2.0, 90.0), (35.0, -4.0, 180.0)],
        them_goalie=0,
    )
    d = decide(w)
    assert d.task == "Pass" and isinstance(d.command, commands.Kick)


def test_nobody_to_pass_to_dribbles_towards_the_goal():
    w = make_world(
        MODEL, ball=(-9.5, 0.0), us=[(-10.0, 0.0, 0.0)], them=[(30.0, 20.0, 0.0)]
    )
    d = decide(w)
    assert d.task == "Dribble" and isinstance(d.command, commands.Kick)
    ctx = MapContext(w, 0)
    t = ctx.impulse()["reach"][0, d.cell.i, d.cell.j]
    at = ctx.ball_at(np.full(ctx.igrid.shape, t))[d.cell.i, d.cell.j]
    assert at[0] > w.ball[0]  # the ball is got back nearer the goal


def test_nearest_to_a_free_ball_chases_it_others_hold_position():
    w = make_world(
        MODEL,
        ball=(5.0, 5.0),
        ball_vel=(0.3, 0.0),
        us=[(0.0, 0.0, 0.0), (-20.0, -20.0, 0.0)],
        them=[(30.0, 0.0, 0.0)],
    )
    assert decide(w, 0).task == "CatchBall"
    far = decide(w, 1)
    assert far.task in ("MovetoDefloc", "TurntoBall")
    at_home = decide(w, 1, deflocs=np.array([[0.0, 0.0], [-20.0, -20.0]]))
    assert at_home.task == "TurntoBall"
    away = decide(w, 1, deflocs=np.array([[0.0, 0.0], [-5.0, 10.0]]))
    assert away.task == "MovetoDefloc"


def test_set_piece_kicker_goes_behind_the_ball_others_clear_off():
    w = make_world(
        MODEL,
        ball=(10.0, -34.0),
        mode=RelativeMode.KICK_IN_US,
        us=[(0.0, -20.0, 0.0), (-10.0, 0.0, 0.0)],
        them=[(12.0, -30.0, 0.0)],
    )
    assert designated_kicker(w) == 0
    d = decide(w, 0)
    assert d.task == "SpecialSituation" and d.subtask == "MovetoSpecloc"
    spot = specloc(w)
    assert np.hypot(*(spot - w.ball)) < MODEL.kickable_area
    # their kick-in: our defender's target is at least 9.15 m from the ball
    w2 = make_world(
        MODEL,
        ball=(-10.0, -34.0),
        mode=RelativeMode.KICK_IN_THEM,
        us=[(-10.0, -30.0, 0.0)],
        them=[(-12.0, -33.0, 0.0)],
    )
    d2 = decide(w2, 0, deflocs=np.array([[-10.0, -30.0]]))
    assert d2.task == "SpecialSituation" and d2.subtask == "MovetoDefloc"


def test_set_piece_kick_when_at_the_ball():
    w = make_world(
        MODEL,
        ball=(0.0, 0.0),
        mode=RelativeMode.KICK_OFF_US,
        us=[(-0.6, 0.0, 0.0), (-10.0, 8.0, 0.0)],
        them=[(10.0, 0.0, 180.0)],
    )
    early = decide(w, 0, mode_cycles=0)
    assert early.subtask == "SetPieceKick" and not isinstance(
        early.command, commands.Kick
    )
    d = decide(w, 0, mode_cycles=10)
    assert d.subtask == "SetPieceKick" and isinstance(d.command, commands.Kick)


def test_goalie_catches_unless_it_would_be_a_back_pass():
    w = make_world(
        MODEL,
        ball=(-50.0, 1.0),
        ball_vel=(-0.5, 0.0),
        us=[(-51.0, 1.0, 0.0)],
        them=[(-40.0, 0.0, 0.0)],
        us_goalie=0,
    )
    d = decide(w)
    assert d.task == "Catch" and isinstance(d.command, commands.Catch)
    assert abs(d.command.direction) <= 90.0
    back = decide(w, last_touch_us=True)
    assert back.task in ("Pass", "Clear") and isinstance(back.command, commands.Kick)
    banned = decide(w, catch_ban=3)
    assert banned.task != "Catch"


def test_goalie_positions_between_ball_and_goal():
    loc = goalie_location(np.array([-30.0, 20.0]), MODEL.goal_half_width)
    assert -52.5 < loc[0] < -47.0 and 0.0 < loc[1] <= MODEL.goal_half_width + 1.0
    w = make_world(
        MODEL,
        ball=(-30.0, 20.0),
        us=[(-52.0, -5.0, 0.0)],
        them=[(-29.0, 21.0, 0.0)],
        us_goalie=0,
    )
    d = decide(w)
    assert d.task == "MovetoDefloc"


def test_formations_for_every_team_size():
    for n in range(11):
        roles = formation_roles(n)
        assert len(roles) == n
        xs = [r.home[0] for r in roles]
        assert xs == sorted(xs)  # defenders first
    with pytest.raises(ValueError):
        formation_roles(11)
    f = Formation(np.array([True] + [False] * 10), MODEL.goal_half_width)
    ahead = f.locations(np.array([40.0, 0.0]))
    behind = f.locations(np.array([-40.0, 0.0]))
    assert (ahead[1:, 0] > behind[1:, 0]).all()  # default locations shift with the ball


def test_hysteresis_prevents_switching_when_intercepts_oscillate():
    """§12.8: self_min − mate_min alternating 0, 1, 0, 1 keeps CatchBall active."""
    cfg = ArbiterConfig()
    base = make_world(
        MODEL,
        ball=(5.0, 0.0),
        us=[(0.0, 0.0, 0.0), (0.0, 10.0, 0.0)],
        them=[(40.0, 0.0, 0.0)],
    )
    tasks_sticky, tasks_plain = [], []
    prev = None
    for diff in (0, 1, 0, 1, 0, 1):
        w = make_world(
            MODEL,
            ball=(5.0, 0.0),
            us=[(0.0, 0.0, 0.0), (0.0, 10.0, 0.0)],
            them=[(40.0, 0.0, 0.0)],
        )
        w._cache["icpt"] = np.array([6.0 + diff, 6.0, 40.0])
        d = decide(w, 0, prev, cfg, deflocs=np.array([[-8.0, 0.0], [0.0, 10.0]]))
        prev = d.task
        tasks_sticky.append(d.task)
        tasks_plain.append(
            decide(w, 0, None, cfg, deflocs=np.array([[-8.0, 0.0], [0.0, 10.0]])).task
        )
    assert set(tasks_sticky) == {"CatchBall"}
    assert "CatchBall" in tasks_plain and len(set(tasks_plain)) > 1
    assert base.n_us == 2


def test_strict_sticky_keeps_the_active_task():
    w = make_world(
        MODEL, ball=(40.5, 2.0), us=[(40.0, 2.0, 0.0)], them=[(10.0, 0.0, 0.0)]
    )
    cfg = ArbiterConfig(strict_sticky=True)
    d = decide(w, 0, "Dribble", cfg)
    assert d.task == "Dribble"
    assert decide(w, 0, "Dribble").task == "MakeGoal"


@pytest.mark.parametrize("gap", [0.3, 0.6, 0.81, 0.9])
def test_players_standing_close_together_do_not_freeze(gap):
    """Two teammates within (or just outside) each other's avoid radius: moving away
    stays possible (regression: both stood still for the rest of a match)."""
    w = make_world(
        MODEL,
        ball=(-30.0, 0.0),
        ball_vel=(-1.7, 0.0),
        us=[(-51.8, -8.8, 0.0), (-51.8 + gap, -8.8, 0.0), (-10.0, 5.0, 0.0)],
        them=[(-23.0, 0.0, 180.0)],
        us_goalie=0,
    )
    for k in (0, 1):
        d = decide(w, k)
        assert d.task in ("CatchBall", "MovetoDefloc")
        assert isinstance(d.command, (commands.Dash, commands.Turn))


def test_low_stamina_caps_the_speed():
    w = make_world(
        MODEL,
        ball=(20.0, 0.0),
        us=[(0.0, 0.0, 0.0)],
        them=[(40.0, 0.0, 0.0)],
        stamina=0.2 * MODEL.stamina_max,
    )
    ctx = MapContext(w, 0)
    cap = ctx.speed_cap()
    assert 0.4 < cap < 0.5  # the dash the recovery can sustain
    d = decide(w)
    assert d.task == "CatchBall" and d.cell.value <= cap + 1e-9
