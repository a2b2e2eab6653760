"""``PlayMode``: the server's play modes as a string enum — its text is the server's (the
command language, logs, JSON), a misspelt mode is an error, the simulator holds members,
and the modules of the environment name modes only through it."""

from __future__ import annotations

import ast
import json
from pathlib import Path

import pytest

from soccer_env import play_modes
from soccer_env.commands import (
    PLAY_MODES,
    ChangeMode,
    format_command,
    parse_trainer_command,
)
from soccer_env.params import ServerParams
from soccer_env.play_modes import (
    FREE_KICK,
    GOAL,
    LEFT,
    NEUTRAL,
    RIGHT,
    PlayMode,
    SidedMode,
)
from soccer_env.referee import Referee
from soccer_env.simulator import Simulator

ROOT = Path(__file__).resolve().parents[1]

#: rcssserver 19's PlayModeString, in its order (the observation's one-hot follows it)
SERVER_ORDER = """before_kick_off time_over play_on kick_off_l kick_off_r kick_in_l kick_in_r
    free_kick_l free_kick_r corner_kick_l corner_kick_r goal_kick_l goal_kick_r goal_l
    goal_r drop_ball offside_l offside_r penalty_kick_l penalty_kick_r first_half_over
    pause human_judge foul_charge_l foul_charge_r foul_push_l foul_push_r
    foul_multiple_attack_l foul_multiple_attack_r foul_ballout_l foul_ballout_r
    back_pass_l back_pass_r free_kick_fault_l free_kick_fault_r catch_fault_l
    catch_fault_r indirect_free_kick_l indirect_free_kick_r penalty_setup_l
    penalty_setup_r penalty_ready_l penalty_ready_r penalty_taken_l penalty_taken_r
    penalty_miss_l penalty_miss_r penalty_score_l penalty_score_r illegal_defense_l
    illegal_defense_r penalty_onfield_l penalty_onfield_r penalty_foul_l penalty_foul_r
    goalie_catch_ball_l goalie_catch_ball_r""".split()

#: the modules that name play modes only through PlayMode (config.py's start modes
#: ``"kick_off"`` / ``"play_on"`` are start states, not play modes)
MODULES = (
    "simulator.py", "referee.py", "env.py", "scenarios.py", "commands.py", "conformance.py",
    "rcg.py", "replay.py", "pymunk_world.py", "observations.py", "rewards.py", "actions.py",
    "possession.py", "kernels.py", "obs_kernels.py",
)  # fmt: skip


def test_the_modes_are_the_servers_in_its_order():
    assert [m.value for m in PlayMode] == SERVER_ORDER
    assert PLAY_MODES == tuple(PlayMode) and len(PLAY_MODES) == 57
    assert all(m.name == m.value.upper() for m in PlayMode)


@pytest.mark.parametrize("mode", list(PlayMode))
def test_each_mode_round_trips_the_command_language(mode):
    text = f"(change_mode {mode.value})"
    (cmd,) = parse_trainer_command(text)
    assert cmd == ChangeMode(mode.value) and cmd.mode is mode
    assert str(cmd) == format_command(cmd) == text


def test_the_text_of_a_member_is_its_server_name():
    m = PlayMode.FREE_KICK_L
    assert (
        m == "free_kick_l" and str(m) == f"{m}" == "free_kick_l" and type(str(m)) is str
    )
    assert json.dumps({"pm": m}) == '{"pm": "free_kick_l"}'
    assert {"free_kick_l": 1}[m] == 1 and hash(m) == hash("free_kick_l")


def test_a_misspelt_mode_is_an_error():
    with pytest.raises(AttributeError):
        _ = PlayMode.FRE_KICK_L  # type: ignore[attr-defined]
    with pytest.raises(AttributeError):
        _ = play_modes.FRE_KICK  # type: ignore[attr-defined]
    with pytest.raises(ValueError, match="unknown play mode 'free_kik_l'"):
        PlayMode.parse("free_kik_l")
    sim = Simulator(ServerParams(), n_left=1, n_right=1, rng=0)
    with pytest.raises(ValueError, match="unknown play mode"):
        sim.change_mode("free_kik_l")
    with pytest.raises(ValueError, match="unknown play mode"):
        sim.set_play_mode("playon")
    with pytest.raises(ValueError, match="unknown play mode"):
        Simulator(ServerParams(), n_left=1, n_right=1, play_mode="playon")
    with pytest.raises(ValueError, match="ChangeMode.mode must be a play mode"):
        ChangeMode("playon")
    with pytest.raises(ValueError):
        parse_trainer_command("(change_mode playon)")


def test_sided_modes_and_the_side_of_a_mode():
    assert FREE_KICK == SidedMode(PlayMode.FREE_KICK_L, PlayMode.FREE_KICK_R)
    assert (
        FREE_KICK.of(LEFT) is PlayMode.FREE_KICK_L
        and FREE_KICK.of(RIGHT) is PlayMode.FREE_KICK_R
    )
    assert "free_kick_r" in FREE_KICK and PlayMode.FREE_KICK_FAULT_L not in FREE_KICK
    assert PlayMode.GOAL_L.side == LEFT and PlayMode.OFFSIDE_R.side == RIGHT
    assert PlayMode.PLAY_ON.side == PlayMode.DROP_BALL.side == NEUTRAL
    for name in play_modes.__all__:  # every pair is the _l and _r member of its name
        pair = getattr(play_modes, name)
        if isinstance(pair, SidedMode):
            assert pair == (PlayMode[f"{name}_L"], PlayMode[f"{name}_R"]), name
    assert play_modes.PENALTY_MODES == {m for m in PlayMode if m.startswith("penalty_")}
    assert GOAL.of(RIGHT) == "goal_r"


def test_the_simulator_holds_members():
    sim = Simulator(ServerParams(), n_left=1, n_right=1, rng=0, play_mode="play_on")
    assert sim.play_mode is PlayMode.PLAY_ON
    ref = Referee(sim)
    sim.trainer("(change_mode kick_in_r)")
    assert sim.play_mode is PlayMode.KICK_IN_R
    assert ref.messages[-1] == (0, "kick_in_r") and type(ref.messages[-1][1]) is str
    state = sim.get_state()
    state["play_mode"] = "corner_kick_l"  # a snapshot of an older version: plain text
    sim.set_state(state)
    assert sim.play_mode is PlayMode.CORNER_KICK_L
    sim.set_play_mode("goal_l")
    assert sim.play_mode is PlayMode.GOAL_L


def _mode_literals(path: Path) -> list[str]:
    """String constants of ``path`` that are a play mode or the prefix of sided ones
    (``"free_kick_"``), docstrings left out."""
    tree = ast.parse(path.read_text())
    docstrings = {
        id(node.body[0].value)
        for node in ast.walk(tree)
        if isinstance(
            node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)
        )
        and node.body
        and isinstance(node.body[0], ast.Expr)
        and isinstance(node.body[0].value, ast.Constant)
    }
    prefixes = {m.value[:-1] for m in PlayMode if m.side != NEUTRAL}
    found = []
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Constant)
            and isinstance(node.value, str)
            and id(node) not in docstrings
        ):
            if node.value in PLAY_MODES or node.value in prefixes:
                found.append(f"line {node.lineno}: {node.value!r}")
    return found


@pytest.mark.parametrize("name", MODULES)
def test_modules_name_modes_through_the_enum(name):
    path = ROOT / "soccer_env" / name
    found = _mode_literals(path)
    assert not found, f"{name} names play modes as bare strings (use PlayMode): {found}"


def test_the_literal_finder_finds_literals(tmp_path):
    src = tmp_path / "m.py"
    src.write_text(
        '"""free_kick_l in a docstring is fine."""\nA = "offside_l"\nB = f"free_kick_{x}"\n'
    )
    assert _mode_literals(src) == ["line 2: 'offside_l'", "line 3: 'free_kick_'"]
