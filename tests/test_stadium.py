"""The stadium API of the simulator (``Simulator.place_ball``, ``move_player``, ...): what
each operation changes and keeps, and that the referee, the scenarios and the env change
the simulator only through it (no direct writes to its arrays or attributes)."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

from soccer_env.params import HALF_LENGTH, HALF_WIDTH, PITCH_MARGIN, ServerParams
from soccer_env.referee import Referee
from soccer_env.simulator import Simulator

ROOT = Path(__file__).resolve().parents[1]
#: modules that may change a match only through the simulator's methods
CLIENTS = (
    "soccer_env/referee.py",
    "soccer_env/scenarios.py",
    "soccer_env/env.py",
    "soccer_env/replay.py",
    "soccer_env/conformance.py",
    "soccer_env/conformance_see.py",
    "soccer_env/sensors.py",
    "soccer_env/obs_see.py",
    "agents/match.py",
)


def moving_sim() -> Simulator:
    """A 2v2 match where every object moves and accelerates."""
    sim = Simulator(ServerParams(), n_left=2, n_right=2, rng=1, play_mode="play_on")
    rng = np.random.default_rng(0)
    sim.pos[:] = rng.uniform(-20, 20, size=sim.pos.shape)
    sim.vel[:] = rng.uniform(-1, 1, size=sim.vel.shape)
    sim.acc[:] = rng.uniform(-0.1, 0.1, size=sim.acc.shape)
    sim.body[:] = sim.body_c[:] = rng.uniform(-3, 3, size=sim.n_players)
    return sim


# --- each operation ------------------------------------------------------------------------
def test_place_ball_at_rest_and_with_a_velocity_keeps_the_holder():
    sim = moving_sim()
    sim.ball_holder = 0
    sim.place_ball(1.5, -2.0)
    assert sim.pos[0].tolist() == [1.5, -2.0]
    assert sim.vel[0].tolist() == [0.0, 0.0] and sim.acc[0].tolist() == [0.0, 0.0]
    assert sim.ball_holder == 0  # Stadium::placeBall leaves the catcher alone
    sim.place_ball(3.0, 4.0, 0.5, -0.25)
    assert sim.pos[0].tolist() == [3.0, 4.0] and sim.vel[0].tolist() == [0.5, -0.25]


def test_move_ball_releases_it_and_equals_the_trainer_command():
    a, b = moving_sim(), moving_sim()
    a.ball_holder = b.ball_holder = 1
    a.move_ball(10.0, 5.0, 1.0, -1.0)
    b.trainer("(move (ball) 10 5 0 1 -1)")
    assert a.ball_holder == b.ball_holder == -1
    for name in ("pos", "vel", "acc"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name


def test_move_player_to_keeps_velocity_acceleration_and_angles():
    sim = moving_sim()
    vel, acc, body = sim.vel.copy(), sim.acc.copy(), sim.body.copy()
    sim.move_player_to(2, 7.0, -8.0)
    assert sim.pos[3].tolist() == [7.0, -8.0]
    assert np.array_equal(sim.vel, vel) and np.array_equal(sim.acc, acc)
    assert np.array_equal(sim.body, body)


def test_place_player_puts_him_at_rest_and_turns_him_if_asked():
    sim = moving_sim()
    body = sim.body.copy()
    sim.place_player(1, -3.0, 2.0)
    assert sim.pos[2].tolist() == [-3.0, 2.0]
    assert sim.vel[2].tolist() == [0.0, 0.0] and sim.acc[2].tolist() == [0.0, 0.0]
    assert np.array_equal(sim.body, body)
    sim.place_player(1, -3.0, 2.0, body=1.0)
    assert sim.body[1] == sim.body_c[1] == 1.0


def test_move_player_is_the_trainer_command_and_resolves_collisions():
    a, b = moving_sim(), moving_sim()
    acc = a.acc.copy()
    a.move_player(a.index("r", 2), 1.0, 2.0, body=math.radians(45.0), vel=(0.3, 0.1))
    b.trainer("(move (player right 2) 1 2 45 0.3 0.1)")
    for name in ("pos", "vel", "acc", "body", "body_c"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert np.array_equal(
        a.acc[4], acc[4]
    )  # Stadium::movePlayer keeps the acceleration
    # omitted: the committed body angle and the velocity stay
    c = moving_sim()
    vel, body_c = c.vel[1].copy(), c.body_c[0]
    c.move_player(0, 30.0, 30.0)
    assert c.body[0] == body_c and np.array_equal(c.vel[1], vel)
    # onto another player: the collisions separate them at once
    d = Simulator(ServerParams(), n_left=2, n_right=0, rng=1, play_mode="play_on")
    d.move_player(0, 0.0, 0.0)
    d.move_player(1, 0.1, 0.0)
    assert math.dist(d.pos[1], d.pos[2]) > 0.5  # they overlapped by 0.5 m


def test_place_players_in_field_moves_only_the_players_outside():
    sim = moving_sim()
    max_x, max_y = HALF_LENGTH + PITCH_MARGIN, HALF_WIDTH + PITCH_MARGIN
    sim.pos[1] = (max_x + 3.0, 10.0)
    sim.pos[2] = (5.0, -max_y - 1.0)
    vel = sim.vel.copy()
    before = sim.pos.copy()
    sim.place_players_in_field()
    assert sim.pos[1].tolist() == [max_x, 10.0] and sim.pos[2].tolist() == [5.0, -max_y]
    assert np.array_equal(sim.pos[3:], before[3:]) and np.array_equal(sim.vel, vel)


def test_change_mode_tells_the_referee_and_refuses_an_unknown_mode():
    sim = Simulator(ServerParams(), n_left=1, n_right=1, rng=1)
    ref = Referee(sim)
    assert sim.referee is ref  # attach_referee
    sim.change_mode("kick_in_l")
    assert sim.play_mode == "kick_in_l" and ref.messages[-1] == (0, "kick_in_l")
    with pytest.raises(ValueError, match="unknown play mode"):
        sim.change_mode("kick_in_x")


def test_the_clock_stands_advances_and_is_set():
    sim = Simulator(ServerParams(), n_left=1, n_right=1, rng=1)
    sim.hold_clock()
    sim.hold_clock()
    assert (sim.time, sim.stoppage) == (0, 2)
    sim.advance_clock()
    assert (sim.time, sim.stoppage) == (1, 0)
    sim.set_time(3000)
    assert sim.time == 3000 and isinstance(sim.time, int)


def test_stamina_recovery_and_capacity():
    sim = moving_sim()
    p = sim.params
    sim.stamina[:] = 100.0
    sim.effort[:] = 0.7
    sim.recovery[:] = 0.6
    sim.capacity[:] = 5.0
    sim.recover_capacity()
    assert (sim.capacity == p.stamina_capacity).all() and (sim.stamina == 100.0).all()
    sim.capacity[:] = 5.0
    sim.recover_all()
    assert (sim.stamina == p.stamina_max).all() and (sim.effort == sim.effort_max).all()
    assert (sim.recovery == 1.0).all() and (sim.capacity == p.stamina_capacity).all()


def test_set_foul_charged_freezes_the_player():
    sim = moving_sim()
    sim.set_foul_charged(3)
    assert sim.foul_cycles[3] == sim.params.foul_cycles and sim.command_done[3]
    assert not sim.command_done[:3].any()


def test_release_ball_and_the_type_table():
    sim = moving_sim()
    sim.ball_holder = 2
    sim.release_ball()
    assert sim.ball_holder == -1
    from soccer_env import hetero

    table = hetero.generate_player_types(
        hetero.server_values(sim.params), {"random_seed": 3}
    )
    sim.set_type_table(table)
    sim.change_player_type(0, 5)
    assert sim.player_type[0] == 5 and sim.decay[1] == table[5]["player_decay"]


# --- nobody else writes the simulator ---------------------------------------------------------
def _is_sim(node: ast.AST) -> bool:
    """``sim`` or ``<anything>.sim``: an expression naming a simulator."""
    return (isinstance(node, ast.Name) and node.id == "sim") or (
        isinstance(node, ast.Attribute) and node.attr == "sim"
    )


def _base(node: ast.AST) -> ast.AST:
    """The object a subscript or attribute chain starts from (``sim.pos[1][0]`` → ``sim``)."""
    while isinstance(node, (ast.Subscript, ast.Attribute)):
        if isinstance(node, ast.Attribute) and _is_sim(node):
            return node
        node = node.value
    return node


def _flat(targets: list[ast.AST]) -> list[ast.AST]:
    """Assignment targets with tuples and lists unpacked (``a, b[0] = ...``)."""
    out: list[ast.AST] = []
    for t in targets:
        if isinstance(t, (ast.Tuple, ast.List)):
            out.extend(_flat(list(t.elts)))
        elif isinstance(t, ast.Starred):
            out.extend(_flat([t.value]))
        else:
            out.append(t)
    return out


def _pairs(targets: list[ast.AST], value: ast.AST) -> list[tuple[ast.AST, ast.AST]]:
    """(target, value) pairs of an assignment, unpacking ``a, b = x, y``."""
    out = []
    for t in targets:
        if isinstance(t, (ast.Tuple, ast.List)) and isinstance(
            value, (ast.Tuple, ast.List)
        ):
            out.extend(zip(t.elts, value.elts))
        else:
            out.append((t, value))
    return out


def simulator_writes(source: str) -> list[str]:
    """Every statement of ``source`` that writes a simulator's attribute or array: an
    assignment to ``sim.x``, ``sim.x[...]``, to a local bound to ``sim.x`` (``pos =
    sim.pos; pos[0] = ...``), an ``out=`` into one, or a ``setattr(sim, ...)``."""
    tree = ast.parse(source)
    found: list[str] = []
    for func in ast.walk(tree):
        if not isinstance(func, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Module)):
            continue
        aliases: set[str] = set()
        for node in ast.walk(func):  # local names bound to a simulator's attribute
            if isinstance(node, ast.Assign):
                for t, v in _pairs(node.targets, node.value):
                    if (
                        isinstance(t, ast.Name)
                        and isinstance(v, ast.Attribute)
                        and _is_sim(v.value)
                    ):
                        aliases.add(t.id)
        for node in ast.walk(func):
            targets: list[ast.AST] = []
            if isinstance(node, ast.Assign):
                targets = list(node.targets)
            elif isinstance(node, (ast.AugAssign, ast.AnnAssign)):
                targets = [node.target]
            elif isinstance(node, ast.Call):
                for kw in node.keywords:
                    if kw.arg == "out" and (
                        _is_sim(_base(kw.value)) or _is_sim(kw.value)
                    ):
                        found.append(
                            f"line {node.lineno}: out= into {ast.unparse(kw.value)}"
                        )
                if (
                    isinstance(node.func, ast.Name)
                    and node.func.id == "setattr"
                    and node.args
                ):
                    if _is_sim(node.args[0]):
                        found.append(f"line {node.lineno}: {ast.unparse(node)}")
            for t in _flat(targets):
                if isinstance(t, (ast.Attribute, ast.Subscript)):
                    base = _base(t)
                    hit = (isinstance(t, ast.Attribute) and _is_sim(t.value)) or (
                        isinstance(t, ast.Subscript)
                        and (
                            _is_sim(base)
                            or (isinstance(base, ast.Name) and base.id in aliases)
                        )
                    )
                    if hit:
                        found.append(f"line {node.lineno}: {ast.unparse(t)} = ...")
    return sorted(set(found))


@pytest.mark.parametrize("path", CLIENTS)
def test_no_module_but_the_simulator_writes_its_state(path):
    writes = simulator_writes((ROOT / path).read_text())
    assert not writes, (
        f"{path} writes the simulator directly (use its stadium methods): {writes}"
    )


def test_the_write_detector_finds_every_kind_of_write():
    source = """
def f(self, sim):
    sim.pos[1 + j] = (x, y)
    self.sim.ball_holder = -1
    sim.time += 1
    pos = sim.pos
    pos[3] = 0.0
    np.subtract(a, 1, out=sim.catch_ban)
    setattr(sim, "time", 3)
    sim.vel[1:, 0] = 0.0
    a, sim.cycle = 1, 2
    body, vel = sim.body, sim.vel
    vel[0] = 1.0
    x = sim.pos[0, 0]          # a read
    sim.place_ball(0.0, 0.0)   # a method
    self.counter = 1           # the referee's own state
    self.touched[0 if self.sim.side[i] == 1 else 1] = True
"""
    writes = simulator_writes(source)
    assert len(writes) == 9, writes
