"""Action-map core: motion models, maps and their operations (spec §12, tests 1–7)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from agents import control
from agents.maps import (
    ActionMap,
    ImpulseGrid,
    VelocityGrid,
    avoid_map,
    best_action,
    bin_penalties,
    filter_mask,
    filter_time,
    goto_map,
    mav,
    propagate,
    propagate_reference,
    reach_times,
    reach_times_reference,
    signed_times,
    weights_from_times,
)
from agents.motion import ball_path, make_model, trajectory_table, turn_cycles
from agents.primitives import MapContext
from agents.world import make_world
from soccer_env import commands
from soccer_env.params import ServerParams
from soccer_env.simulator import Simulator

MODEL = make_model()
GRID = VelocityGrid(72, 11, MODEL.v_max)


def _sim(p, u, body_deg):
    sim = Simulator(
        ServerParams().noise_off(), n_left=1, n_right=0, play_mode="play_on"
    )
    sim.pos[1] = p
    sim.vel[1] = u
    sim.body[0] = sim.body_c[0] = math.radians(body_deg)
    sim.pos[0] = (50.0, 30.0)
    return sim


def _run_cell(sim, theta, v, cycles):
    """Execute velocity cell (θ, v) in the simulator: turns until the body points along
    θ, then dashes towards along-track speed v (the controller of agents.control)."""
    target = float(sim.body[0]) + theta
    path = [sim.pos[1].copy()]
    for _ in range(cycles):
        body = float(sim.body[0])
        rel = math.remainder(target - body, 2 * math.pi)
        u = sim.vel[1]
        if abs(rel) > 1e-9:
            sim.command(
                0, commands.Turn(control.turn_moment(rel, float(math.hypot(*u)), MODEL))
            )
        elif v > 0:
            cell = control.Cell(0, 1, 0.0, v, 1.0)
            cmd = control.velocity_command(cell, u, body, 1.0, MODEL)
            sim.command(0, cmd)
        sim.step()
        path.append(sim.pos[1].copy())
    return np.array(path)


# ----------------------------------------------------------------------------- §12.1
@pytest.mark.parametrize(
    "u, body, theta, v",
    [
        ((0.0, 0.0), 0.0, 0.0, 1.0),
        ((0.0, 0.0), 30.0, math.radians(-75.0), 0.6),
        ((0.3, 0.1), 10.0, math.radians(120.0), 0.9),
        ((0.38, 0.0), 0.0, math.radians(180.0), 1.0),  # 3 turn cycles at full speed
        ((0.0, 0.9), 0.0, 0.0, 1.0),  # the server's speed clip acts
    ],
)
def test_trajectory_table_matches_the_simulator(u, body, theta, v):
    """M1 reproduces the server update (turn inertia, dash, decay, speed clip) to 1e-6."""
    p = np.array([1.0, -2.0])
    T = 20
    table = trajectory_table(
        p, np.array(u), math.radians(body), np.array([theta]), np.array([v]), T, MODEL
    )
    sim_path = _run_cell(_sim(p, u, body), theta, v, T)
    assert np.abs(table[0, 0] - sim_path).max() < 1e-6


def test_turn_cycles():
    assert turn_cycles(np.radians([0.0, 5.0, 180.0]), 0.0, MODEL).tolist() == [0, 1, 1]
    # running (reported speed 0.4): ≤ 60° in one turn, 90° two, 180° three
    assert turn_cycles(np.radians([60.0, 90.0, 180.0]), 0.4, MODEL).tolist() == [
        1,
        2,
        3,
    ]


def test_reach_kernel_matches_the_numpy_reference():
    rng = np.random.default_rng(3)
    hits = 0
    for _ in range(25):
        p = rng.uniform(-5, 5, 2)
        u = rng.uniform(-0.3, 0.3, 2)
        body = rng.uniform(-3, 3)
        b0 = p + rng.uniform(-12, 12, 2)
        path = ball_path(b0, rng.uniform(-1.2, 1.2, 2), 40, MODEL.ball_decay)
        fast = reach_times(p, u, body, GRID, path, 0.985, MODEL)
        ref = reach_times_reference(p, u, body, GRID, path, 0.985, MODEL)
        assert (np.isfinite(fast) == np.isfinite(ref)).all()
        both = np.isfinite(fast)
        hits += both.sum()
        if both.any():
            assert np.abs(fast[both] - ref[both]).max() < 1e-6
    assert hits > 100


# ----------------------------------------------------------------------------- §12.2
def _fig1_times():
    target = np.array(
        [8.0, 5.0]
    )  # ahead-left (+y is the agent's left in the body frame)
    path = np.broadcast_to(target, (101, 2))
    return target, reach_times(np.zeros(2), np.zeros(2), 0.0, GRID, path, 1.0, MODEL)


def test_fig1_goto_map_of_a_stationary_target():
    target, t = _fig1_times()
    reach = np.isfinite(t)
    rows = np.flatnonzero(reach.any(axis=1))
    bearing = math.atan2(target[1], target[0])
    # a thin wedge of directions around the bearing, across all speeds > 0
    assert len(rows) <= 4
    assert all(
        abs(math.remainder(GRID.dirs[i] - bearing, 2 * math.pi)) < math.radians(10)
        for i in rows
    )
    fast_enough = GRID.speeds * 100 >= math.hypot(*target)  # within the horizon
    assert reach[rows][:, fast_enough].all() and not reach[:, ~fast_enough].any()
    m = goto_map(t, GRID)
    best = best_action(m)
    assert best.i in rows
    # the heaviest cell is the fastest speed that still shortens the arrival
    times = t[best.i]
    assert times[best.j] == pytest.approx(
        np.nanmin(np.where(reach[best.i], times, np.nan))
    )
    assert all(
        times[j] > times[best.j] + 1e-6 for j in range(best.j) if reach[best.i, j]
    )
    # propagation: positive everywhere, decreasing away from the wedge
    assert (m.weights > 0).all()
    i0 = best.i
    ring = [m.weights[(i0 + d) % GRID.n_dir, best.j] for d in range(12)]
    assert all(a > b for a, b in zip(ring, ring[1:]))


def test_executing_the_best_goto_action_reaches_the_object():
    """Closed loop in the (noise-free) simulator: re-deciding every cycle from the Goto
    map reaches the target about when the map said."""
    sim = _sim(np.zeros(2), (0.0, 0.0), 0.0)
    target = np.array([14.0, -9.0])
    path = np.broadcast_to(target, (101, 2))
    t0 = reach_times(sim.pos[1], sim.vel[1], float(sim.body[0]), GRID, path, 1.0, MODEL)
    predicted = best_action(goto_map(t0, GRID))
    t_pred = signed_times(np.array(predicted.weight))
    for cycle in range(1, 60):
        p, u, body = sim.pos[1].copy(), sim.vel[1].copy(), float(sim.body[0])
        t = reach_times(p, u, body, GRID, path, 1.0, MODEL)
        cell = best_action(goto_map(t, GRID))
        cmd = control.velocity_command(cell, u, body, 1.0, MODEL)
        if cmd is not None:
            sim.command(0, cmd)
        sim.step()
        if math.hypot(*(sim.pos[1] - target)) <= 1.0:
            break
    assert math.hypot(*(sim.pos[1] - target)) <= 1.0
    assert abs(cycle - float(t_pred)) <= 3


# ----------------------------------------------------------------------------- §12.3
def _fig3(obstacle):
    """A moving target (the ball) and a stationary obstacle (an opponent)."""
    w = make_world(
        MODEL,
        ball=(12.0, -8.0),
        ball_vel=(0.0, 0.8),
        us=[(0.0, 0.0, 0.0)],
        them=[obstacle],
    )
    ctx = MapContext(w, 0)
    goto = ctx.goto_ball()
    avoid = filter_time(ctx.avoid_opp(0), 30.0)
    return ctx, goto, avoid, mav(goto, avoid)


def test_fig3_mav_obstacle_in_front_forbids_the_intercept_directions():
    ctx, goto, _, m = _fig3((6.0, -1.0, 0.0))  # on the way to the interception
    t_goto = ctx.times_ball()
    best_unobstructed = best_action(goto)
    assert m.weights[best_unobstructed.i, best_unobstructed.j] < 0
    # the winning action goes around: its direction differs from the blocked one
    best = best_action(m)
    assert best is not None and best.weight > 0
    assert best.i != best_unobstructed.i
    assert t_goto.shape == m.weights.shape


def test_fig3_mav_obstacle_behind_forbids_nothing_that_matters():
    ctx, goto, _, m = _fig3((-6.0, 3.0, 0.0))  # behind the agent
    b_goto, b_mav = best_action(goto), best_action(m)
    assert (b_goto.i, b_goto.j) == (b_mav.i, b_mav.j)
    reach = np.isfinite(ctx.times_ball())
    assert (m.weights[reach] > 0).all()


# ----------------------------------------------------------------------------- §12.4
def test_fig4_time_filter_removes_exactly_the_slower_cells():
    _, t = _fig1_times()
    m = goto_map(t, GRID)
    f = filter_time(m, 11.0)
    times = signed_times(m.weights)
    kept = f.weights != 0
    assert (times[kept] <= 11.0 + 1e-9).all()
    assert (kept == (times <= 11.0 + 1e-9)).all()
    assert kept.any() and not kept.all()


# ----------------------------------------------------------------------------- §12.5
def test_fig5_forbidden_sector():
    """Ball 0.8 m behind the agent, rolling towards it at 0.5 m/cycle."""
    w = make_world(MODEL, ball=(-0.8, 0.0), ball_vel=(0.5, 0.0), us=[(0.0, 0.0, 0.0)])
    ctx = MapContext(w, 0)
    fs = ctx.forbidden_sector()
    g = ctx.igrid
    fwd = np.flatnonzero(np.abs(g.dirs) <= math.radians(20))  # kicks through the agent
    assert (fs[fwd] == 0).all()
    weak = g.mags < 0.2
    assert (
        fs[:, weak] == 0
    ).all()  # weak impulses leave the ball running into the agent
    assert (fs[:, g.mags <= 0.3 + 1e-9] == 0).mean() > 0.6
    back = int(np.argmin(np.abs(np.abs(g.dirs) - math.pi)))
    allowed = g.mags[fs[back] > 0]
    assert allowed.size and allowed.min() >= 0.45 - 1e-9  # backwards, hard enough
    assert fs[back, -1] == 1
    side = int(np.argmin(np.abs(g.dirs - math.pi / 2)))
    assert fs[side, -1] == 1  # a strong sideways kick clears the agent too


def test_feasible_mask_and_kick_inversion_give_the_intended_ball_velocity():
    sim = Simulator(
        ServerParams().noise_off(), n_left=1, n_right=0, play_mode="play_on"
    )
    sim.pos[1] = (0.0, 0.0)
    sim.body[0] = sim.body_c[0] = math.radians(20.0)
    sim.pos[0] = (0.5, 0.4)
    sim.vel[0] = (0.3, -0.2)
    w = make_world(
        MODEL, ball=tuple(sim.pos[0]), ball_vel=tuple(sim.vel[0]), us=[(0.0, 0.0, 20.0)]
    )
    ctx = MapContext(w, 0)
    feas = ctx.feasible()
    g = ctx.igrid
    k = int(np.flatnonzero(feas[0])[-1])  # the hardest feasible impulse
    i = 9  # 45° left of the body
    cell = control.Cell(i, k, float(g.dirs[i]), float(g.mags[k]), 1.0)
    cmd = control.impulse_command(cell, ctx.kick_factor(), MODEL)
    assert cmd.power <= MODEL.maxpower + 1e-9
    before = sim.vel[0].copy()
    sim.command(0, cmd)
    sim.step()
    expected = before + g.mags[k] * np.array(
        [math.cos(math.radians(20) + g.dirs[i]), math.sin(math.radians(20) + g.dirs[i])]
    )
    # the stored velocity is after the cycle's decay
    assert np.allclose(sim.vel[0] / MODEL.ball_decay, expected, atol=1e-9)
    assert not feas[0, k + 1 :].any()


# ----------------------------------------------------------------------------- §12.6
def test_propagation_equals_brute_force_and_only_raises_weights():
    rng = np.random.default_rng(0)
    for _ in range(20):
        t = np.where(
            rng.random(GRID.shape) < 0.05, rng.uniform(0, 60, GRID.shape), np.inf
        )
        pd, ps = bin_penalties(GRID, 2.0, 2.0)
        fast = propagate(t, GRID)
        assert np.allclose(fast, propagate_reference(t, pd, ps))
        reach = np.isfinite(t)
        assert (fast[reach] == t[reach]).all()
        w0, w1 = weights_from_times(t), weights_from_times(fast)
        assert (w1 >= w0).all()
        if reach.any():
            # the maximum stays on a reaching cell
            assert reach.flat[int(np.argmax(w1))]


def test_avoid_is_negated_goto_and_alone_triggers_nothing():
    _, t = _fig1_times()
    g = goto_map(t, GRID)
    a = avoid_map(g)
    assert (a.weights == -g.weights).all() and (a.weights <= 0).all()
    assert best_action(a) is None


# ----------------------------------------------------------------------------- §12.7
def test_mav_gives_sign_and_time_of_the_earliest_event():
    rng = np.random.default_rng(1)
    g = ImpulseGrid(36, 9)
    times = [
        np.where(rng.random(g.shape) < 0.6, rng.uniform(0, 40, g.shape), np.inf)
        for _ in range(4)
    ]
    signs = [1, -1, -1, 1]
    maps = [
        ActionMap(s * weights_from_times(t), g, f"m{k}")
        for k, (s, t) in enumerate(zip(signs, times))
    ]
    m = mav(*maps)
    stack = np.stack(times)
    first = stack.min(axis=0)
    who = stack.argmin(axis=0)
    st = signed_times(m.weights)
    finite = np.isfinite(first)
    assert np.allclose(np.abs(st[finite]), first[finite])
    assert (np.sign(st[finite]) == np.array(signs)[who[finite]]).all()
    assert (m.weights[~finite] == 0).all()
    # a tie goes to the obstacle
    tie = mav(ActionMap(np.full(g.shape, 0.5), g), ActionMap(np.full(g.shape, -0.5), g))
    assert (tie.weights == -0.5).all()


def test_filter_mask_and_readout_rules():
    g = VelocityGrid(8, 3)
    w = np.zeros(g.shape)
    w[2, 1] = w[2, 2] = 0.5  # a tie: the lower speed wins
    assert (best_action(ActionMap(w, g)).i, best_action(ActionMap(w, g)).j) == (2, 1)
    w[0, 2] = 0.495  # within the dither guard: no turn
    assert best_action(ActionMap(w, g)).i == 0
    mask = np.ones(g.shape)
    mask[0] = 0
    assert best_action(filter_mask(ActionMap(w, g), mask)).i == 2
    all_zero = np.zeros(g.shape)
    assert best_action(ActionMap(all_zero, g)) is None
    # the velocity command of a cell
    assert control.velocity_command(None, np.zeros(2), 0.0, 1.0, MODEL) is None
    turn = control.velocity_command(
        control.Cell(2, 1, math.radians(90), 0.5, 1), np.zeros(2), 0, 1, MODEL
    )
    assert isinstance(turn, commands.Turn) and turn.moment == pytest.approx(90.0)
    dash = control.velocity_command(
        control.Cell(0, 1, 0.0, 0.6, 1), np.zeros(2), 0.0, 1.0, MODEL
    )
    assert isinstance(dash, commands.Dash) and dash.power == pytest.approx(100.0)


def test_fused_velocity_composites_equal_the_operator_form():
    """The compiled composites are MAV(Goto, F(AvoidOpp_all), F(AvoidTeam_all), ...) ⊙
    stamina, cell for cell."""
    from agents import composites

    rng = np.random.default_rng(7)
    for trial in range(12):
        us = [
            tuple(rng.uniform(-20, 20, 2))
            + (rng.uniform(-180, 180), *rng.uniform(-0.3, 0.3, 2))
            for _ in range(4)
        ]
        them = [
            tuple(rng.uniform(-20, 20, 2))
            + (rng.uniform(-180, 180), *rng.uniform(-0.3, 0.3, 2))
            for _ in range(4)
        ]
        # crowd the first player
        them[0] = (us[0][0] + 2.0, us[0][1] + 1.0, 0.0, 0.0, 0.0)
        w = make_world(
            MODEL,
            ball=tuple(rng.uniform(-15, 15, 2)),
            ball_vel=tuple(rng.uniform(-1, 1, 2)),
            us=us,
            them=them,
            stamina=MODEL.stamina_max * (0.3 if trial % 3 == 0 else 1.0),
        )
        ctx = MapContext(w, 0)
        loc = np.array(rng.uniform(-25, 25, 2))
        for fused, ref in (
            (composites.catch_ball(ctx), composites.catch_ball(ctx, fused=False)),
            (
                composites.moveto_defloc(ctx, loc),
                composites.moveto_defloc(ctx, loc, fused=False),
            ),
            (
                composites.moveto_specloc(ctx, loc),
                composites.moveto_specloc(ctx, loc, fused=False),
            ),
        ):
            assert np.allclose(fused.weights, ref.weights, rtol=1e-9, atol=1e-12)


# ------------------------------------------------------------------ ablation switches
def _crowded_world(rng):
    us = [
        tuple(rng.uniform(-20, 20, 2)) + (rng.uniform(-180, 180), 0.0, 0.0)
        for _ in range(3)
    ]
    them = [
        tuple(rng.uniform(-20, 20, 2)) + (rng.uniform(-180, 180), 0.0, 0.0)
        for _ in range(3)
    ]
    them[0] = (us[0][0] + 2.0, us[0][1] + 1.0, 0.0, 0.0, 0.0)
    us[1] = (us[0][0] - 1.5, us[0][1] - 2.0, 0.0, 0.0, 0.0)
    return make_world(
        MODEL,
        ball=tuple(rng.uniform(-15, 15, 2)),
        ball_vel=tuple(rng.uniform(-1, 1, 2)),
        us=us,
        them=them,
    )


@pytest.mark.parametrize(
    "switch",
    [
        {"avoid_opp": False},
        {"avoid_team": False},
        {"avoid_opp": False, "avoid_team": False},
        {"propagate": False},
    ],
)
def test_switched_fused_composites_equal_the_operator_form(switch):
    from agents import composites
    from agents.primitives import MapConfig

    rng = np.random.default_rng(11)
    for _ in range(6):
        w = _crowded_world(rng)
        ctx = MapContext(w, 0, MapConfig(**switch))
        assert ctx.cfg.fusable
        loc = np.array(rng.uniform(-25, 25, 2))
        for fused, ref in (
            (composites.catch_ball(ctx), composites.catch_ball(ctx, fused=False)),
            (
                composites.moveto_defloc(ctx, loc),
                composites.moveto_defloc(ctx, loc, fused=False),
            ),
        ):
            assert np.allclose(fused.weights, ref.weights, rtol=1e-9, atol=1e-12)


def test_without_avoid_opp_the_opponent_leaves_no_negative_cell():
    from agents import composites
    from agents.primitives import MapConfig

    w = make_world(
        MODEL,
        ball=(12.0, -8.0),
        ball_vel=(0.0, 0.8),
        us=[(0.0, 0.0, 0.0)],
        them=[(6.0, -1.0, 0.0)],
    )
    with_avoid = composites.catch_ball(MapContext(w, 0))
    without = composites.catch_ball(MapContext(w, 0, MapConfig(avoid_opp=False)))
    assert (with_avoid.weights < 0).any()
    assert not (without.weights < 0).any()
    assert np.allclose(without.weights, MapContext(w, 0).goto_ball().weights)


def test_without_propagation_only_reaching_cells_have_weight():
    from agents.primitives import MapConfig

    w = make_world(MODEL, ball=(12.0, -8.0), ball_vel=(0.0, 0.8), us=[(0.0, 0.0, 0.0)])
    ctx = MapContext(w, 0, MapConfig(propagate=False))
    reach = np.isfinite(ctx.times_ball())
    g = ctx.goto_ball().weights
    assert reach.any() and not reach.all()
    assert (g[reach] > 0).all() and (g[~reach] == 0).all()
    assert (
        MapContext(w, 0).goto_ball().weights[~reach] > 0
    ).any()  # the default propagates


def test_summed_votes_are_the_sum_of_the_maps():
    from agents import composites
    from agents.primitives import MapConfig

    w = _crowded_world(np.random.default_rng(3))
    ctx = MapContext(w, 0, MapConfig(combine="sum"))
    assert not ctx.cfg.fusable
    c = ctx.cfg
    total = (
        ctx.goto_ball().weights
        + ctx.avoid_group("them", c.t_avoid_opp).weights
        + ctx.avoid_group("us", c.t_avoid_team).weights
    )
    expect = total * ctx.stamina_mask()
    assert np.allclose(composites.catch_ball(ctx).weights, expect)
    with pytest.raises(ValueError, match="combine"):
        MapConfig(combine="max")


def test_forbidden_sector_switch():
    from agents import composites
    from agents.primitives import MapConfig

    # the ball just behind a player who faces the goal: shots go through the player
    w = make_world(MODEL, ball=(39.5, 0.0), ball_vel=(0.0, 0.0), us=[(40.0, 0.0, 0.0)])
    ctx = MapContext(w, 0)
    fs = ctx.forbidden_sector()
    assert (fs == 0).any()
    off = composites.make_goal(MapContext(w, 0, MapConfig(use_forbidden_sector=False)))
    on = composites.make_goal(ctx)
    assert (on.weights[fs == 0] == 0).all()
    assert (off.weights[fs == 0] != 0).any()


def test_boundary_avoid_maps_push_away_from_the_touch_line():
    from agents import composites
    from soccer_env.params import HALF_WIDTH
    from agents.primitives import MapConfig

    # a player 1 m inside the touch line, the ball beyond it (a chase out of the pitch)
    w = make_world(
        MODEL,
        ball=(0.0, HALF_WIDTH + 3.0),
        ball_vel=(0.0, 0.0),
        us=[(0.0, HALF_WIDTH - 1.0, 90.0)],
    )
    ctx = MapContext(w, 0, MapConfig(avoid_boundary=True))
    b = ctx.avoid_boundary()
    g = ctx.vgrid
    out = int(
        np.argmin(np.abs(g.dirs - 0.0))
    )  # body faces +y: direction 0 runs outwards
    assert (b.weights[out, 1:] < 0).any()
    back = int(np.argmin(np.abs(np.abs(g.dirs) - math.pi)))
    assert (b.weights[back] == 0).all()
    m = composites.catch_ball(ctx)
    assert (m.weights[out] < 0).any()
    assert not (composites.catch_ball(MapContext(w, 0)).weights[out] < 0).any()
