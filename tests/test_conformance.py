from __future__ import annotations

import json
import subprocess
import sys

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
    assert out[-1] == "conformance: 0/9 scenarios match" and out[0].startswith("FAIL bad.json:")
    out = subprocess.run(
        [sys.executable, "-m", "soccer_env.cli", "conformance", str(physics_files[3])],
        capture_output=True, text=True, check=False,
    )
    assert out.returncode == 0
    assert out.stdout.strip().splitlines()[-1] == "conformance: 17/17 scenarios match"
