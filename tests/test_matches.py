"""Whole scripted matches of the real server, replayed with the referee on.

``tests/data/rcss_reference/matches`` holds matches recorded from rcssserver 19.0.0 (3v3
and 5v5, every player running a seeded scripted policy, referee on, noise off), all four
in full (300 to 1,500 cycles). Each rule these replays pass through — a fresh server's
``before_kick_off``, ``(start)``, kick-offs after goals, goal kicks, catches, the
recorded tackle draws, players cleared from the kick-off circle — is checked here at
every cycle against the server's own numbers.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from soccer_env.conformance import (
    initial_play_mode,
    load_recording,
    replay_scenario,
    run_conformance,
)
from soccer_env.referee import Referee
from soccer_env.simulator import Simulator

from .conftest import REFERENCE

MATCHES = sorted((REFERENCE / "matches").glob("*.json.gz"))


def test_the_match_files_are_there():
    assert [p.name for p in MATCHES] == [
        "match_3v3_kickoff_s5.json.gz",
        "match_3v3_s1.json.gz",
        "match_3v3_s2.json.gz",
        "match_5v5_s4.json.gz",
    ]


@pytest.mark.parametrize("path", MATCHES, ids=lambda p: p.name.split(".")[0])
def test_whole_match_replays_exactly(path: Path):
    lines: list[str] = []
    report = run_conformance([path], out=lines.append)
    assert report.all_matched, lines
    assert report.results[0].cycles >= 143


def test_a_fresh_server_starts_before_kick_off():
    rec = load_recording(REFERENCE / "matches" / "match_3v3_kickoff_s5.json.gz")
    sc = rec["scenarios"][0]
    assert sc["states"][0]["pm"] == "before_kick_off"
    assert initial_play_mode(rec, sc) == "before_kick_off"
    # a referee-free recording keeps the mode its first state shows
    physics = load_recording(REFERENCE / "kick.json.gz")
    assert initial_play_mode(physics, physics["scenarios"][0]) == "play_on"


def test_replaying_the_kick_off_match_from_play_on_fails_at_once():
    """The replay must take the starting mode from the recording: from play_on the
    very first state (before_kick_off, clock at 0) disagrees."""
    import soccer_env.conformance as conformance

    rec = load_recording(REFERENCE / "matches" / "match_3v3_kickoff_s5.json.gz")
    original = conformance.initial_play_mode
    try:
        conformance.initial_play_mode = lambda recording, scenario: "play_on"
        res = replay_scenario(rec, rec["scenarios"][0])
    finally:
        conformance.initial_play_mode = original
    assert not res.matched
    assert res.worst is not None and res.worst.field == "play_mode"
    assert res.worst.cycle <= 1


def test_the_recorded_tackle_draw_decides_the_replay():
    """5v5 cycle 132: the goal-kick taker tackles and the server's draw fails
    (``tackle`` + ``tackle_fault``), so the goal kick goes on; drawing from the
    simulator's own generator instead calls a free-kick fault there."""
    import soccer_env.conformance as conformance

    rec = load_recording(REFERENCE / "matches" / "match_5v5_s4.json.gz")
    original = conformance.recorded_tackles
    try:
        conformance.recorded_tackles = lambda sim, players, state: {}
        res = replay_scenario(rec, rec["scenarios"][0])
    finally:
        conformance.recorded_tackles = original
    assert not res.matched
    assert res.worst is not None and res.worst.cycle == 133


def test_the_parse_order_of_a_think_phase_is_found_from_the_next_state():
    """5v5 think phase 143: l1 catches (free_kick_l: r4 is cleared from the ball, at
    rest) and r4 turns. The server parsed r4's turn first (its clients are shuffled
    before every read); parsing in the file's order turns r4 by the full 45 degrees."""
    import soccer_env.conformance as conformance

    rec = load_recording(REFERENCE / "matches" / "match_5v5_s4.json.gz")
    players = {"l1": ["(catch -126)"], "l2": ["(turn 173)"], "r4": ["(turn 45)"]}
    orders = conformance.parse_orders(players)
    assert orders[0] == ["l1", "l2", "r4"] and ["l2", "r4", "l1"] in orders
    assert conformance.parse_orders({"l1": ["(dash 50)"], "r1": ["(turn 3)"]}) == [
        ["l1", "r1"]
    ]
    original = conformance.parse_orders
    try:
        conformance.parse_orders = lambda players: [list(players)]
        res = replay_scenario(rec, dict(rec["scenarios"][0], n_steps=144))
    finally:
        conformance.parse_orders = original
    assert not res.matched
    assert (
        res.worst is not None
        and res.worst.cycle == 144
        and res.worst.field == "r4.body"
    )
    assert replay_scenario(rec, dict(rec["scenarios"][0], n_steps=144)).matched


def _fresh_match() -> Simulator:
    sim = Simulator(n_left=1, n_right=1, rng=0)  # the server's default: before_kick_off
    sim.referee = Referee(sim)
    sim.trainer("(move (player left 1) -0.6 0 0 0 0)")
    sim.trainer("(move (player right 1) 10 0 180 0 0)")
    return sim


def test_before_kick_off_holds_the_clock_and_the_players():
    sim = _fresh_match()
    assert sim.play_mode == "before_kick_off" and sim.time == 0
    sim.command(0, "(dash 100)")
    for _ in range(5):
        sim.step()
    assert sim.play_mode == "before_kick_off"
    assert sim.time == 0  # the clock does not run before the kick-off
    assert sim.pos[1, 0] == pytest.approx(-0.6)  # dashes have no effect


def test_start_gives_kick_off_l_and_the_first_kick_play_on():
    sim = _fresh_match()
    sim.trainer("(move (ball) 5 5 0 1 1)")
    sim.trainer("(start)")
    assert sim.play_mode == "kick_off_l"
    assert tuple(sim.pos[0]) == (0.0, 0.0) and tuple(sim.vel[0]) == (0.0, 0.0)
    sim.step()
    assert sim.play_mode == "kick_off_l" and sim.time == 1
    sim.command(0, "(kick 50 0)")
    assert sim.play_mode == "play_on"


def test_an_untaken_kick_off_becomes_a_drop_ball_after_drop_ball_time():
    sim = _fresh_match()
    sim.trainer("(start)")
    modes = []
    for _ in range(sim.params.drop_ball_time + 2):
        sim.step()
        modes.append(sim.play_mode)
    # kick_off_l for drop_ball_time - 1 analyses, then the drop ball (-> play_on)
    first_play_on = modes.index("play_on") + 1
    assert first_play_on == sim.params.drop_ball_time
    assert any("drop_ball" in m for m in sim.referee.messages)


def test_the_reference_game_replays_exactly():
    """game.json: five players connect to a fresh server (facing +x, the right team
    too), move themselves in before_kick_off, (start), a kick-off, a chase, a shot and a
    goal, with the referee on; every cycle matches."""
    lines: list[str] = []
    report = run_conformance([REFERENCE / "game.json.gz"], out=lines.append)
    assert report.all_matched, lines
    assert lines[-1] == "conformance: 1/1 scenarios match"
    sim = Simulator(n_left=2, n_right=2)
    assert list(sim.body_deg) == [0.0, 0.0, 0.0, 0.0]
