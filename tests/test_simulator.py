from __future__ import annotations

import math

import numpy as np
import pytest

from soccer_env import LEFT, RIGHT, ServerParams, Simulator
from soccer_env import commands
from soccer_env.simulator import DASH, KICK, NOOP, TURN

QUIET = ServerParams().noise_off()


def sim1(params: ServerParams = QUIET, **kw) -> Simulator:
    kw.setdefault("play_mode", "play_on")
    sim = Simulator(params, n_left=1, n_right=1, goalies=(None, None), rng=0, **kw)
    sim.trainer(
        "(move (ball) 0 -20)"
    )  # first, or the player would collide with it at (0, 0)
    sim.trainer("(move (player left 1) 0 0 0 0 0)")
    sim.trainer("(move (player right 1) 30 20 180 0 0)")
    return sim


def test_free_ball_rolls_with_decay_and_is_not_capped_without_accel():
    sim = sim1()
    sim.trainer("(move (ball) 0 0 0 4.0 0)")  # above ball_speed_max
    x, v = 0.0, 4.0
    for _ in range(20):
        sim.step()
        x, v = x + v, v * 0.94
        assert sim.ball_pos[0] == pytest.approx(x, abs=1e-12)
        assert sim.ball_vel[0] == pytest.approx(v, abs=1e-12)


def test_kick_is_capped_at_ball_speed_max():
    sim = sim1()
    sim.trainer("(move (ball) 0.5 0 0 2.5 0)")
    sim.command(0, "(kick 100 0)")
    sim.step()
    assert math.hypot(*sim.ball_vel) == pytest.approx(3.0 * 0.94)


def test_dash_accelerates_from_the_next_step_and_uses_stamina():
    sim = sim1()
    sim.command(0, commands.Dash(100))
    assert sim.player_vel[0, 0] == 0.0  # nothing before the step
    sim.step()
    assert sim.player_vel[0, 0] == pytest.approx(0.6 * 0.4)
    assert sim.player_pos[0, 0] == pytest.approx(0.6)
    assert sim.stamina[0] == pytest.approx(8000 - 100 + 45)


def test_second_main_command_is_dropped_turn_neck_beside_it_is_taken():
    sim = sim1()
    sim.command(0, "(turn 30)(dash 100)(turn_neck 20)")
    sim.command(0, "(kick 100 0)")
    sim.step()
    assert sim.body_deg[0] == pytest.approx(30.0)
    assert sim.neck_deg[0] == pytest.approx(20.0)
    assert np.all(sim.player_vel[0] == 0.0)


@pytest.mark.parametrize(
    "cmd, check",
    [
        ("(turn 270)", lambda s: s.body_deg[0] == pytest.approx(180.0)),
        ("(turn_neck 200)", lambda s: s.neck_deg[0] == pytest.approx(90.0)),
        ("(dash 150)", lambda s: s.player_vel[0, 0] == pytest.approx(0.6 * 0.4)),
        ("(dash -50)", lambda s: s.stamina[0] == 8000 and s.player_vel[0, 0] == 0.0),
        (
            "(dash 100 33.4)",
            lambda s: (
                math.degrees(math.atan2(*s.player_vel[0][::-1])) == pytest.approx(33.0)
            ),
        ),
    ],
)
def test_values_are_clipped_as_the_server_clips_them(cmd, check):
    sim = sim1()
    sim.command(0, cmd)
    sim.step()
    assert check(sim)


def test_tackle_freezes_main_commands_for_ten_cycles():
    sim = sim1()
    sim.trainer("(move (ball) 0.5 0)")
    sim.command(0, "(tackle 0)")
    accepted = []
    for _k in range(1, 13):
        sim.step()
        before = sim.leg_on[0].copy()
        sim.command(0, "(dash 100)")
        accepted.append(bool(sim.leg_on[0, 0] and not before[0]))
    assert accepted == [False] * 9 + [True] * 3


def test_moves_are_mirrored_for_the_right_team_and_refused_in_play_on():
    sim = sim1(play_mode="before_kick_off")
    sim.command(1, "(move -10 5)")
    assert tuple(sim.player_pos[1]) == (10.0, -5.0)
    sim.change_mode("play_on")
    sim.command(0, "(move -20 0)")
    assert tuple(sim.player_pos[0]) == (0.0, 0.0)
    sim.command(0, "(dash 100)")  # a refused move does not use up the cycle
    assert sim.leg_on[0, 0]


def test_before_kick_off_dashes_use_stamina_but_do_not_move():
    sim = sim1(play_mode="before_kick_off")
    sim.command(0, "(dash 100)")
    sim.step()
    assert np.all(sim.player_pos[0] == 0.0)
    assert sim.stamina[0] == pytest.approx(8000 - 100 + 45)


def test_goalie_catch_geometry_ban_and_refusals():
    sim = Simulator(
        QUIET, n_left=1, n_right=1, goalies=(1, None), rng=0, play_mode="play_on"
    )
    sim.trainer("(move (player left 1) -40 0 0 0 0)")
    sim.trainer("(move (player right 1) 40 0 180 0 0)")
    sim.trainer("(move (ball) -39 0.45)")
    sim.command(1, "(catch 0)")  # not a goalie: refused, no ban
    assert sim.catch_ban[1] == 0
    sim.command(0, "(catch 0)")
    assert sim.catch_ban[0] == 5
    d = sim.ball_pos - sim.player_pos[0]
    assert math.hypot(*d) == pytest.approx(0.385)
    sim.trainer("(move (ball) -39 0.55)")
    for _ in range(4):
        sim.step()
        assert sim.catch_ban[0] > 0
    sim.step()
    assert sim.catch_ban[0] == 0


def test_ball_is_held_in_front_of_the_goalie_in_free_kick():
    sim = Simulator(
        QUIET, n_left=1, n_right=0, goalies=(1, None), rng=0, play_mode="free_kick_l"
    )
    sim.trainer("(move (player left 1) -45 0 30 0 0)")
    sim.ball_holder = 0
    sim.step()
    expect = sim.player_pos[0] + 0.385 * np.array(
        [math.cos(math.radians(30)), math.sin(math.radians(30))]
    )
    assert sim.ball_pos == pytest.approx(expect)
    sim.command(0, "(move -40 5)")
    sim.step()
    sim.command(0, "(move -41 5)")
    sim.step()
    sim.command(0, "(move -42 5)")  # the third move is refused
    assert sim.player_pos[0, 0] == -41.0


def test_bad_commands_raise_valueerror_quoting_them():
    sim = sim1()
    with pytest.raises(ValueError, match=r"\(dash abc\)"):
        sim.command(0, "(dash abc)")
    with pytest.raises(ValueError, match="power"):
        commands.Dash(float("nan"))
    with pytest.raises(ValueError, match="player index 7"):
        sim.command(7, "(dash 10)")
    with pytest.raises(ValueError, match="no player 3"):
        sim.trainer("(move (player left 3) 0 0)")
    assert np.isfinite(sim.pos).all()


def test_trainer_move_keeps_body_and_velocity_when_omitted():
    sim = sim1()
    sim.trainer("(move (player left 1) 0 0 45 0.3 0)")
    sim.trainer("(move (player left 1) 5 5)")
    assert sim.body_deg[0] == pytest.approx(45.0)
    assert tuple(sim.player_vel[0]) == (0.3, 0.0)


def _random_play(seed: int, params: ServerParams, cycles: int = 300) -> Simulator:
    sim = Simulator(params, n_left=3, n_right=3, rng=seed, play_mode="play_on")
    rng = np.random.default_rng(1234)
    sim.pos[1:] = rng.uniform(-5, 5, size=(6, 2))
    for _ in range(cycles):
        kind = rng.choice([NOOP, DASH, TURN, KICK], size=6)
        sim.act(kind, rng.uniform(-100, 100, 6), rng.uniform(-180, 180, 6))
        sim.step()
    return sim


def test_noise_is_on_by_default_seeded_and_off_when_rand_is_zero():
    a, b = _random_play(1, ServerParams()), _random_play(1, ServerParams())
    assert np.array_equal(a.pos, b.pos) and np.array_equal(a.body, b.body)
    c = _random_play(2, ServerParams())
    assert not np.array_equal(a.pos, c.pos)
    q1, q2 = _random_play(1, QUIET), _random_play(2, QUIET)
    assert np.array_equal(q1.pos, q2.pos)  # no noise: the seed does not matter
    assert np.isfinite(a.pos).all() and np.isfinite(a.vel).all()


def test_ball_noise_spreads_a_roll():
    ends = []
    for seed in range(20):
        sim = Simulator(
            ServerParams(), n_left=0, n_right=0, rng=seed, play_mode="play_on"
        )
        sim.trainer("(move (ball) 0 0 0 2 0)")
        for _ in range(10):
            sim.step()
        ends.append(sim.ball_pos.copy())
    ends = np.array(ends)
    assert ends[:, 1].std() > 0.01


def test_the_pymunk_space_holds_ball_players_and_posts():
    sim = Simulator(QUIET, n_left=11, n_right=11, rng=0)
    space = sim.space
    assert len(space.bodies) == 23
    assert len(space.shapes) == 23 + 4
    ball = next(s.body for s in space.shapes if s.radius == QUIET.ball_size)
    assert tuple(ball.position) == tuple(sim.ball_pos)
    player = next(s.body for s in space.shapes if s.radius == QUIET.player_size)
    assert player.mass == QUIET.player_weight
    # looking at the Space does not switch the "rcss" model to pymunk's solver
    sim.change_mode("play_on")
    sim.pos[0] = (20.0, 20.0)
    sim.pos[1] = (0.0, 0.0)
    sim.pos[2] = (0.5, 0.0)
    sim.collisions()
    assert math.hypot(*(sim.pos[1] - sim.pos[2])) == pytest.approx(0.6, abs=1e-6)
    assert sim._pymunk is None


# --- the pymunk collision model -------------------------------------------------------
PYMUNK = QUIET.replace(collision_model="pymunk")


@pytest.mark.parametrize("target", ["player", "post"])
def test_pymunk_a_fast_ball_never_passes_through(target):
    radius = 0.085 + (0.3 if target == "player" else 0.06)
    centre = np.array([0.0, 0.0]) if target == "player" else np.array([52.44, 7.07])
    for offset in np.linspace(-radius, radius, 49)[1:-1]:
        sim = Simulator(
            PYMUNK,
            n_left=1,
            n_right=0,
            goalies=(None, None),
            rng=0,
            play_mode="play_on",
        )
        sim.pos[1] = (0.0, -30.0) if target == "post" else centre
        start = centre + (-4.4, offset)
        sim.trainer(f"(move (ball) {start[0]} {start[1]} 0 3.0 0)")
        hit = False
        for _ in range(3):
            sim.step()
            hit |= bool(sim.collided[0] or sim.post_collided[0])
        assert hit, f"{target}: no contact at offset {offset:+.4f}"
        # deflected: the ball's path is no longer the straight line at that offset
        assert abs(sim.ball_pos[1] - start[1]) > 1e-6 or sim.ball_pos[0] < centre[0]


def test_pymunk_respects_masses():
    sim = Simulator(
        PYMUNK, n_left=1, n_right=0, goalies=(None, None), rng=0, play_mode="play_on"
    )
    sim.pos[1] = (0.0, 0.0)
    sim.trainer("(move (ball) -2 0 0 2.0 0)")
    for _ in range(3):
        sim.step()
    assert abs(sim.vel[1, 0]) < 0.01  # a 0.2 kg ball barely moves a 60 kg player
    assert sim.ball_vel[0] < 0.0  # and bounces back


def test_pymunk_without_contact_moves_exactly_like_rcss():
    sim_r = Simulator(
        QUIET, n_left=1, n_right=0, goalies=(None, None), play_mode="play_on"
    )
    sim_p = Simulator(
        PYMUNK, n_left=1, n_right=0, goalies=(None, None), play_mode="play_on"
    )
    for s in (sim_r, sim_p):
        s.trainer("(move (player left 1) -10 0 30)")
        s.trainer("(move (ball) 10 0 0 1.5 0.5)")
        for _ in range(20):
            s.command(0, "(dash 80)")
            s.step()
    assert np.array_equal(sim_r.pos, sim_p.pos) and np.array_equal(sim_r.vel, sim_p.vel)


def test_pymunk_conformance_of_contact_free_scenarios(physics_files):
    from soccer_env.conformance import run_conformance

    report = run_conformance(physics_files, collision_model="pymunk", out=None)
    free = [r for r in report.results if not r.contact]
    assert len(free) > 150
    assert all(r.matched for r in free), [r.line() for r in free if not r.matched]


def test_sides_and_indexing():
    sim = Simulator(QUIET, n_left=2, n_right=3)
    assert (
        sim.index(LEFT, 2) == 1 and sim.index(RIGHT, 1) == 2 and sim.index("r", 3) == 4
    )
    with pytest.raises(ValueError, match="side"):
        sim.index("middle", 1)
    with pytest.raises(ValueError, match="n_left"):
        Simulator(QUIET, n_left=12)


def test_snapshot_restores_and_continues_bitwise():
    sim = _random_play(5, ServerParams(), cycles=50)
    snap = sim.get_state()
    rng = np.random.default_rng(9)
    cmds = [
        (
            rng.choice([NOOP, DASH, TURN, KICK], size=6),
            rng.uniform(-100, 100, 6),
            rng.uniform(-180, 180, 6),
        )
        for _ in range(100)
    ]

    def run():
        for kind, a0, a1 in cmds:
            sim.act(kind, a0, a1)
            sim.step()
        return sim.pos.copy(), sim.vel.copy(), sim.body.copy(), sim.stamina.copy()

    first = run()
    sim.set_state(snap)
    second = run()
    for a, b in zip(first, second):
        assert np.array_equal(a, b)
    other = Simulator(ServerParams(), n_left=2, n_right=3)
    with pytest.raises(ValueError, match="shape"):
        other.set_state(snap)


def test_pymunk_snapshot_restores_and_continues_bitwise():
    sim = Simulator(PYMUNK, n_left=3, n_right=3, rng=0, play_mode="play_on")
    sim.pos[1:] = np.array(
        [[0, 0], [0.5, 0.2], [1.0, -0.3], [0.3, 0.6], [-0.4, 0.1], [2, 2]]
    )
    sim.pos[0] = (0.0, -0.5)
    rng = np.random.default_rng(4)
    cmds = [
        (
            rng.choice([DASH, TURN, KICK], size=6),
            rng.uniform(0, 100, 6),
            rng.uniform(-180, 180, 6),
        )
        for _ in range(60)
    ]
    for kind, a0, a1 in cmds[:20]:
        sim.act(kind, a0, a1)
        sim.step()
    snap = sim.get_state()

    def run():
        for kind, a0, a1 in cmds[20:]:
            sim.act(kind, a0, a1)
            sim.step()
        return sim.pos.copy(), sim.vel.copy()

    first = run()
    assert sim._pymunk.solver_cycles > 0
    sim.set_state(snap)
    second = run()
    assert np.array_equal(first[0], second[0]) and np.array_equal(first[1], second[1])


def test_a_snapshot_keeps_the_player_types():
    sim = Simulator(n_left=2, n_right=1, team_names=("TL", "TR"), rng=0)
    plain = sim.get_state()
    sim.trainer("(change_player_type TL 2 7)")
    typed = sim.get_state()
    inertia, size = sim.inertia[1], sim.psize[1]
    sim.set_state(plain)  # back to the default type: its constants come back
    assert sim.player_type[1] == 0 and sim.inertia[1] == sim.inertia[0]
    assert sim.psize[1] == sim.params.player_size
    sim.set_state(typed)
    assert (
        sim.player_type[1] == 7 and sim.inertia[1] == inertia and sim.psize[1] == size
    )
