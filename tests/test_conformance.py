from __future__ import annotations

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


def test_referee_files_count_as_not_matching_without_a_referee():
    lines: list[str] = []
    report = run_conformance([REFERENCE / "catch.json.gz"], out=lines.append)
    assert report.n_matched == 0 and len(report.results) == 15
    assert lines[-1] == "conformance: 0/15 scenarios match"
    assert all("referee" in line for line in lines[:-1])


def test_a_wrong_physics_is_detected(physics_files):
    rec = load_recording(physics_files[0])  # ball_roll
    rec = dict(rec, server_param=dict(rec["server_param"], ball_decay=0.95))
    res = replay_scenario(rec, rec["scenarios"][0])
    assert not res.matched
    assert res.worst is not None and res.worst.field.startswith("ball.")
    assert "FAIL" in res.line() and "cycle" in res.line()


def test_cli_exit_codes(physics_files):
    assert main([str(physics_files[0])]) == 0
    assert main([str(REFERENCE / "catch.json.gz")]) == 1
    out = subprocess.run(
        [sys.executable, "-m", "soccer_env.cli", "conformance", str(physics_files[3])],
        capture_output=True, text=True, check=False,
    )
    assert out.returncode == 0
    assert out.stdout.strip().splitlines()[-1] == "conformance: 17/17 scenarios match"
