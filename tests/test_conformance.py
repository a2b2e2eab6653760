from __future__ import annotations

import json
import subprocess
import sys

import pytest

from soccer_env.conformance import (
    load_recording,
    main,
    replay_scenario,
    run_conformance,
)

from .conftest import REFERENCE


def test_all_referee_free_scenarios_match_with_rcss(physics_files):
    lines: list[str] = []
    report = run_conformance(physics_files, out=lines.append)
    assert len(report.results) == 209
    assert report.all_matched, lines
    assert lines == ["conformance: 209/209 scenarios match"]


def test_catch_file_matches_in_full_with_the_referee():
    lines: list[str] = []
    report = run_conformance([REFERENCE / "catch.json.gz"], out=lines.append)
    assert len(report.results) == 15
    assert report.all_matched, lines
    assert lines[-1] == "conformance: 15/15 scenarios match"


def test_a_wrong_referee_is_detected():
    rec = load_recording(REFERENCE / "catch.json.gz")
    rec = dict(rec, server_param=dict(rec["server_param"], drop_ball_time=90))
    sc = next(s for s in rec["scenarios"] if s["name"] == "free_kick_timeout")
    res = replay_scenario(rec, sc)
    assert not res.matched
    assert res.worst is not None and res.worst.cycle == 90


def test_a_wrong_physics_is_detected(physics_files):
    rec = load_recording(physics_files[0])  # ball_roll
    rec = dict(rec, server_param=dict(rec["server_param"], ball_decay=0.95))
    res = replay_scenario(rec, rec["scenarios"][0])
    assert not res.matched
    assert res.worst is not None and res.worst.field.startswith("ball.")
    assert "FAIL" in res.line() and "cycle" in res.line()


def test_cli_exit_codes(physics_files, tmp_path, capsys):
    assert main([str(physics_files[0])]) == 0
    assert main([str(REFERENCE / "catch.json.gz")]) == 0
    rec = load_recording(physics_files[0])
    rec["server_param"]["ball_decay"] = 0.9
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(rec))
    capsys.readouterr()
    assert main([str(bad)]) == 1
    out = capsys.readouterr().out.strip().splitlines()
    assert out[-1] == "conformance: 0/9 scenarios match" and out[0].startswith(
        "FAIL bad.json:"
    )
    out = subprocess.run(
        [sys.executable, "-m", "soccer_env.cli", "conformance", str(physics_files[3])],
        capture_output=True,
        text=True,
        check=False,
    )
    assert out.returncode == 0
    assert out.stdout.strip().splitlines()[-1] == "conformance: 17/17 scenarios match"


def test_hetero_types_and_their_dynamics_replay(tmp_path):
    """hetero.json: the generated type table equals the server's (player_types) and the
    45 per-type scenarios, which switch types with (change_player_type ...), replay."""
    lines: list[str] = []
    report = run_conformance([REFERENCE / "hetero.json.gz"], out=lines.append)
    assert lines == ["conformance: 46/46 scenarios match"]
    rec = load_recording(REFERENCE / "hetero.json.gz")
    rec["player_types"][3] = dict(rec["player_types"][3], inertia_moment=9.0)
    bad = tmp_path / "hetero.json"
    bad.write_text(json.dumps(rec))
    lines.clear()
    report = run_conformance([bad], out=lines.append)
    assert not report.all_matched
    assert (
        lines[0].startswith("FAIL hetero.json:player_types")
        and "inertia_moment" in lines[0]
    )


def test_change_player_type_is_a_trainer_command():
    from soccer_env import Simulator
    from soccer_env import commands

    (cmd,) = commands.parse_trainer_command("(change_player_type TL 2 5)")
    assert cmd == commands.ChangePlayerType("TL", 2, 5)
    assert commands.format_command(cmd) == "(change_player_type TL 2 5)"
    sim = Simulator(n_left=2, n_right=1, team_names=("TL", "TR"))
    sim.trainer(cmd)
    assert list(sim.player_type) == [0, 5, 0]
    assert sim.inertia[1] == sim.player_types[5]["inertia_moment"] != sim.inertia[0]
    for text in (
        "(change_player_type TL 2)",
        "(change_player_type TL x 5)",
        "(change_player_type TL 12 5)",
        "(change_player_type TL 2 -1)",
    ):
        with pytest.raises(ValueError):
            commands.parse_trainer_command(text)
    with pytest.raises(ValueError, match="no player type 18"):
        sim.trainer("(change_player_type TL 2 18)")
