"""``RelativeMode``: the play modes in a team's own frame as a string enum — its text is
the observation's (``kick_in_us``), a misspelt mode is an error, the world model holds
members, and the agents and training packages name team-frame modes only through it."""

from __future__ import annotations

import ast
import json
from pathlib import Path

import numpy as np
import pytest

from agents.motion import make_model
import soccer_env
from agents.world import build_world, build_worlds, make_world
from soccer_env.commands import PLAY_MODES
from soccer_env.observations import (
    REL_MODES,
    RelativeMode,
    _relative,
    relative_mode,
)
from soccer_env.params import ServerParams
from soccer_env.play_modes import PlayMode

ROOT = Path(__file__).resolve().parents[1]
MODEL = make_model(ServerParams())  # for make_world

#: the packages that name team-frame modes only through RelativeMode
PACKAGES = ("agents", "training")


def test_the_members_are_the_server_modes_in_the_team_frame_in_its_order():
    derived = list(dict.fromkeys(_relative(m, 1) for m in PLAY_MODES))
    assert [m.value for m in RelativeMode] == derived and len(derived) == 57
    assert REL_MODES == tuple(RelativeMode)
    assert all(m.name == m.value.upper() for m in RelativeMode)


def test_the_text_of_a_member_is_its_name():
    m = RelativeMode.KICK_IN_US
    assert m == "kick_in_us" and str(m) == f"{m}" == "kick_in_us"
    assert type(str(m)) is str and json.dumps({"pm": m}) == '{"pm": "kick_in_us"}'
    assert {"kick_in_us": 1}[m] == 1 and hash(m) == hash("kick_in_us")
    # a mode of no side is the same text as the server's mode
    assert RelativeMode.PLAY_ON == PlayMode.PLAY_ON and RelativeMode.PLAY_ON in {
        PlayMode.PLAY_ON
    }


def test_relative_mode_gives_members():
    assert relative_mode(PlayMode.FREE_KICK_L, 1) is RelativeMode.FREE_KICK_US
    assert relative_mode("free_kick_l", -1) is RelativeMode.FREE_KICK_THEM
    assert relative_mode(PlayMode.DROP_BALL, -1) is RelativeMode.DROP_BALL


def test_a_misspelt_mode_is_an_error():
    with pytest.raises(AttributeError):
        _ = RelativeMode.KICK_IN_USS  # type: ignore[attr-defined]
    with pytest.raises(ValueError, match="unknown team-frame play mode 'kick_in_l'"):
        RelativeMode.parse("kick_in_l")  # the server's name, not the team's frame
    with pytest.raises(ValueError, match="unknown team-frame play mode 'kick_of_us'"):
        make_world(MODEL, ball=(0.0, 0.0), us=[(0.0, 0.0, 0.0)], mode="kick_of_us")
    w = make_world(MODEL, ball=(0.0, 0.0), us=[(0.0, 0.0, 0.0)], mode="kick_in_us")
    assert w.mode is RelativeMode.KICK_IN_US


def test_the_world_holds_members():
    """Both world builders (one team's decoded view, the compiled batch) give members."""
    env = soccer_env.parallel_env("3v3")
    obs, _ = env.reset(seed=2)
    model = make_model(env.params)
    stacked = np.stack([obs[a] for a in env.possible_agents])
    teams = []
    for side, expected in (
        ("left", RelativeMode.KICK_OFF_US),
        ("right", RelativeMode.KICK_OFF_THEM),
    ):
        names = [a for a in env.possible_agents if a.startswith(side)]
        view = env.observation_kind.decode(np.stack([obs[a] for a in names]))
        w = build_world(view, list(range(len(names))), names, model, True)
        assert w.mode is expected
        teams.append(([env.possible_agents.index(a) for a in names], names))
    worlds = build_worlds(stacked, teams, env.observation_kind, model, True)
    assert [w.mode for w in worlds] == [
        RelativeMode.KICK_OFF_US,
        RelativeMode.KICK_OFF_THEM,
    ]
    assert all(type(w.mode) is RelativeMode for w in worlds)


def _mode_literals(path: Path) -> list[str]:
    """String constants of ``path`` that name a team-frame mode (``"kick_in_us"``, a
    neutral one like ``"play_on"``), the prefix of sided ones (``"free_kick_"``) or
    their suffix (``"_us"``, ``"_them"``); docstrings left out."""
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
    names = {m.value for m in RelativeMode}
    pieces = {"_us", "_them"} | {
        m.value.rsplit("_", 1)[0] + "_"
        for m in RelativeMode
        if m.value.endswith(("_us", "_them"))
    }
    found = []
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Constant)
            and isinstance(node.value, str)
            and id(node) not in docstrings
            and (node.value in names or node.value in pieces)
        ):
            found.append(f"line {node.lineno}: {node.value!r}")
    return found


@pytest.mark.parametrize(
    "path",
    sorted(
        p.relative_to(ROOT).as_posix()
        for pkg in PACKAGES
        for p in (ROOT / pkg).glob("*.py")
    ),
)
def test_modules_name_team_frame_modes_through_the_enum(path):
    found = _mode_literals(ROOT / path)
    assert not found, (
        f"{path} names play modes as bare strings (use RelativeMode): {found}"
    )


def test_the_literal_finder_finds_literals(tmp_path):
    src = tmp_path / "m.py"
    src.write_text(
        '"""kick_in_us in a docstring is fine."""\n'
        'A = "kick_in_us"\n'
        'B = f"{m}_them"\n'
        'C = f"free_kick_{side}"\n'
        'D = w.mode != "play_on"\n'
        'E = {"out_us": 0, "us": 1}\n'
    )
    assert _mode_literals(src) == [
        "line 2: 'kick_in_us'",
        "line 3: '_them'",
        "line 4: 'free_kick_'",
        "line 5: 'play_on'",
    ]
