"""Game logs: the simulator's ``.rcg`` / ``.rcl`` against the server's own (game.rcg)."""

from __future__ import annotations

import gzip
import json
import re
from collections import Counter

import numpy as np
import pytest

from soccer_env import rcg
from soccer_env.simulator import Simulator

from .conftest import REFERENCE

RESULT = re.compile(r'^\(msg (\d+) 1 "\(result \d{12} (\S+)\)"\)$')


def _read(name: str) -> str:
    with gzip.open(REFERENCE / name, "rt", encoding="utf-8") as fh:
        return fh.read()


@pytest.fixture(scope="module")
def game() -> dict:
    return json.loads(_read("game.json.gz"))


@pytest.fixture(scope="module")
def replayed(game, tmp_path_factory) -> tuple[list[str], list[str]]:
    out = tmp_path_factory.mktemp("rcg") / "game.rcg"
    rcg.log_recording(game, out, rcl=True)
    return out.read_text().splitlines(), out.with_suffix(
        ".rcl"
    ).read_text().splitlines()


def test_replayed_game_log_equals_the_servers_line_for_line(replayed):
    ours, _ = replayed
    theirs = _read("game.rcg.gz").splitlines()
    assert len(ours) == len(theirs) == 105
    for n, (a, b) in enumerate(zip(theirs, ours, strict=True), start=1):
        ma, mb = RESULT.match(a), RESULT.match(b)
        if ma:  # the time-stamped result: same time and result, another clock
            assert mb is not None and mb.groups() == ma.groups(), f"line {n}: {b!r}"
            continue
        assert a == b, f"line {n} differs:\n server: {a[:300]}\n ours:   {b[:300]}"


def test_header_records(replayed):
    ours, _ = replayed
    assert ours[0] == "ULG6"
    assert ours[1].startswith("(server_param (audio_cut_dist 50)")
    assert ours[2].startswith("(player_param (allow_mult_default_type 1)")
    assert [ln.split(")")[0] for ln in ours[3:21]] == [
        f"(player_type (id {i}" for i in range(18)
    ]
    assert ours[21:24] == ["(playmode 1 kick_off_l)", "(team 1 TL TR 0 0)", ours[23]]
    assert ours[23].startswith(
        "(show 1 ((b) 0 0 0 0) ((l 1) 0 0x9 -50 0 0 0 0 0 (v h 120)"
    )


def test_text_log_has_the_servers_records(replayed):
    _, ours = replayed
    skip = ("(done)", "(init", "(eye ", "(ear ", "(look)", "(bye)")
    theirs = [
        ln for ln in _read("game.rcl.gz").splitlines() if not any(s in ln for s in skip)
    ]
    assert len(ours) == len(theirs)

    def split(
        lines,
    ):  # (time, stoppage, text); in-cycle order is arrival order in the server
        return [(*ln.split("\t")[0].split(","), ln.split("\t", 1)[1]) for ln in lines]

    a, b = split(theirs), split(ours)
    # before the kick-off the server's stoppage counter also ran through the connection cycles
    assert Counter(t for tm, _, t in a if tm == "0") == Counter(
        t for tm, _, t in b if tm == "0"
    )
    assert Counter(x for x in a if x[0] != "0") == Counter(x for x in b if x[0] != "0")


def test_gzip_log_equals_the_plain_one(game, tmp_path):
    rcg.log_recording(game, tmp_path / "a.rcg")
    rcg.log_recording(game, tmp_path / "b.rcg.gz")
    with gzip.open(tmp_path / "b.rcg.gz", "rt") as fh:
        zipped = fh.read().splitlines()
    plain = (tmp_path / "a.rcg").read_text().splitlines()
    strip = [ln for ln in plain if not ln.startswith("(msg ")]
    assert [ln for ln in zipped if not ln.startswith("(msg ")] == strip


def test_an_existing_log_is_not_overwritten(game, tmp_path):
    path = tmp_path / "x.rcg"
    path.write_text("keep")
    with pytest.raises(ValueError, match="exists"):
        rcg.log_recording(game, path)
    assert path.read_text() == "keep"


def test_quantize_and_print_as_the_server():
    assert rcg.fmt(rcg.quantize(38.65093, rcg.PREC)) == "38.6509"
    assert rcg.fmt(rcg.quantize(-0.00004, rcg.PREC)) == "-0"  # rint keeps the sign
    assert (
        rcg.fmt(rcg.quantize(100.12341, rcg.PREC)) == "100.123"
    )  # 6 significant digits
    assert (
        rcg.quantize(2.5, 1.0) == 2.0 and rcg.quantize(3.5, 1.0) == 4.0
    )  # rint: ties to even
    assert rcg.fmt(130599.5) == "130600"


def test_counts_and_command_bits_of_a_match(tmp_path):
    sim = Simulator(
        n_left=2, n_right=1, rng=0, play_mode="play_on", team_names=("A", "B")
    )
    sim.trainer("(move (ball) 0 0)")
    sim.trainer("(move (player A 2) -0.5 0 0)")
    log = rcg.GameLog(tmp_path / "m.rcg", sim, rcl=True)
    sim.command(1, "(kick 50 0)")
    sim.command(0, "(turn 30)")
    sim.command(0, "(turn_neck 20)")
    kind = np.array([0, 0, 1])  # the right player dashes through the vectorised path
    sim.act(kind, np.array([0.0, 0.0, 80.0]), np.zeros(3))
    sim.step()
    sim.step()
    log.close()
    lines = (tmp_path / "m.rcg").read_text().splitlines()
    shows = [ln for ln in lines if ln.startswith("(show")]
    assert len(shows) == 2
    first = shows[0]
    assert "((l 2) 0 0x3 " in first and "(c 1 0 0 0 0 0 0 0 0 0 0 0)" in first
    assert re.search(
        r"\(\(l 1\) 0 0x9 [^(]*\(v h 120\) \(fp 0 0\) \(s [^)]*\) \(c 0 0 1 0 0 1 0",
        first,
    )
    assert re.search(r"\(\(r 1\) 0 0x9 [^(]*\(v h 120\).*?\(c 0 1 0 ", first)
    assert (
        "((l 3) 0 0 -9 -37 0 0 0 0 (v h 90)" in first
    )  # not fielded: the server's idle spot
    assert "((l 2) 0 0x1 " in shows[1]  # the kick bit lasts one cycle
    text = (tmp_path / "m.rcl").read_text().splitlines()
    assert [ln.split("\t")[1] for ln in text] == [
        "Recv A_2: (kick 50 0)",
        "Recv A_1: (turn 30)",
        "Recv A_1: (turn_neck 20)",
        "Recv B_1: (dash 80)",
    ]
    assert sim.__dict__.get("step") is None  # detached after close


def test_bad_team_name_is_refused(tmp_path):
    sim = Simulator(n_left=1, n_right=1, rng=0, team_names=("my team", "b"))
    with pytest.raises(ValueError, match="team name 'my team'"):
        rcg.GameLog(tmp_path / "m.rcg", sim)


# ----------------------------------------------------------------------------- reading
from soccer_env.replay import ReplayLog  # noqa: E402


def test_read_the_servers_log():
    log = ReplayLog(REFERENCE / "game.rcg.gz")
    assert (log.version, len(log), log.team_names, log.final_score) == (
        6,
        77,
        ("TL", "TR"),
        (1, 0),
    )
    assert log.roster() == (3, 2, (1, 1))
    assert len(log.player_types) == 18 and log.server_param["ball_decay"] == 0.94
    modes = [f.mode for f in log.frames]
    assert modes[0] == "kick_off_l" and modes[1] == "play_on" and modes[-1] == "goal_l"
    sims = list(log)
    sim = log.apply(log.frames[-1])
    assert sim.time == 67 and sim.play_mode == "goal_l"
    assert tuple(sim.pos[0]) == (52.9594, -2.2856)
    assert tuple(sim.pos[1 + sim.index("l", 3)]) == (38.6513, -4.5283)
    assert sim.stamina[sim.index("l", 3)] == 7025 and sims


def test_a_log_read_back_gives_the_states_written(tmp_path):
    import soccer_env

    env = soccer_env.parallel_env(
        "3v3", max_cycles=40, record_rcg=str(tmp_path / "m.rcg")
    )
    env.reset(seed=3)
    states = []
    while env.agents:
        env.step({a: env.action_space(a).sample() for a in env.agents})
        sim = env.sim
        states.append((sim.time, sim.play_mode, sim.pos.copy(), np.degrees(sim.body_c)))
    log = ReplayLog(tmp_path / "m.rcg")
    assert len(log) == len(states) == 40
    for (t, mode, pos, body), replayed in zip(states, log, strict=True):
        assert (replayed.time, replayed.play_mode) == (t, mode)
        assert np.abs(replayed.pos - pos).max() <= 0.5e-4 + 1e-9
        assert (
            np.abs((np.degrees(replayed.body_c) - body + 180) % 360 - 180).max()
            <= 0.5e-3 + 1e-9
        )
    assert (tmp_path / "m.rcg").read_text().splitlines()[
        -1
    ] == f"(team {states[-1][0]} left right 0 0)"


def test_env_writes_one_log_per_episode(tmp_path):
    import soccer_env

    env = soccer_env.parallel_env(
        "3v3", max_cycles=5, record_rcg=str(tmp_path / "ep.rcg.gz"), record_rcl=True
    )
    for seed in (0, 1):
        env.reset(seed=seed)
        while env.agents:
            env.step({})
    env.close()
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["ep-1.rcg.gz", "ep-1.rcl.gz", "ep.rcg.gz", "ep.rcl.gz"]
    assert len(ReplayLog(tmp_path / "ep-1.rcg.gz")) == 5


def _downgrade(lines: list[str], version: int) -> list[str]:
    """A ULG6 log as ULG5 (no focus point, 11 counters) or ULG4 (also no capacity), as
    the monitor serializers v4 and v3 write it."""
    out = [f"ULG{version}"]
    for ln in lines[1:]:
        if ln.startswith("(show"):
            ln = re.sub(r" \(fp [^)]*\)", "", ln)
            ln = re.sub(r"\(c((?: \d+){11}) \d+\)", r"(c\1)", ln)
            if version == 4:
                ln = re.sub(r"\(s (\S+) (\S+) (\S+) \S+\)", r"(s \1 \2 \3)", ln)
        out.append(ln)
    return out


@pytest.mark.parametrize("version", [5, 4])
def test_older_text_formats(tmp_path, version):
    lines = _read("game.rcg.gz").splitlines()
    path = tmp_path / f"v{version}.rcg"
    path.write_text("\n".join(_downgrade(lines, version)) + "\n")
    old, new = ReplayLog(path), ReplayLog(REFERENCE / "game.rcg.gz")
    assert old.version == version and len(old) == len(new)
    a, b = old.frames[-1].players[("l", 3)], new.frames[-1].players[("l", 3)]
    assert (a.pos, a.body, a.counts) == (b.pos, b.body, b.counts[:11])
    assert len(a.stamina) == (4 if version == 5 else 3)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("ULG6\n(show 1 ((b) 0 0 0 0)\n", r"x.rcg:2: 1 unclosed '\('"),
        (
            "ULG6\n(show 1 ((b) 0 zero 0 0))\n",
            r"x.rcg:2: ball value is not a number: 'zero'",
        ),
        (
            "ULG6\n(playmode 1 play_on)\n(kick 3)\n",
            r"x.rcg:3: unknown record \(kick ...\)",
        ),
        ("ULG6\n(playmode 1 silly_mode)\n", r"x.rcg:2: bad \(playmode T mode\)"),
        ("ULG3\n", r"x.rcg:1: ULG3 is not read"),
        ("hello\n", r"x.rcg:1: not a text game log"),
        (
            "ULG6\n(show 1 ((b) 0 0 0 0) ((l 1) 0 0x1 1 2 3))\n",
            r"x.rcg:2: a player entry must be",
        ),
        (
            "ULG6\n(show 1 ((b) nan 0 0 0))\n",
            r"x.rcg:2: ball value is not finite: 'nan'",
        ),
        (
            "ULG6\n(show 1 ((b) 0 0 0 0) ((l 1) 0 0x1 1 2 3 4 5 inf (v h 90) (s 1 1 1) (c 0)))\n",
            r"x.rcg:2: player l 1 value is not finite: 'inf'",
        ),
    ],
)
def test_malformed_logs_name_the_line(tmp_path, text, message):
    path = tmp_path / "x.rcg"
    path.write_text(text)
    with pytest.raises(ValueError, match=message):
        ReplayLog(path)


def test_replay_command_line(tmp_path, capsys):
    from soccer_env.cli import main

    assert (
        main(
            [
                "replay",
                str(REFERENCE / "game.rcg.gz"),
                "--video",
                str(tmp_path / "g.gif"),
                "--width",
                "210",
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "ULG6, TL 1 - 0 TR, 77 shows, time 1..67" in out and "(77 frames)" in out
    assert (tmp_path / "g.gif").stat().st_size > 1000
    bad = tmp_path / "bad.rcg"
    bad.write_text("ULG6\n(show 1 ((b) 0 0 0 0)\n")
    assert main(["replay", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bad.rcg:2:" in err[0]


def test_fast_and_full_show_parsers_agree(monkeypatch, tmp_path):
    from soccer_env import replay

    sim = Simulator(n_left=2, n_right=2, rng=1, play_mode="play_on")
    log = rcg.GameLog(tmp_path / "m.rcg", sim)
    for k in range(30):
        sim.command(k % 4, "(dash 100 30)" if k % 3 else "(turn 40)")
        sim.step()
    log.close()
    paths = [REFERENCE / "game.rcg.gz", tmp_path / "m.rcg"]
    fast = [replay.ReplayLog(p).frames for p in paths]
    monkeypatch.setattr(replay, "_fast_show", lambda *a: None)
    assert [replay.ReplayLog(p).frames for p in paths] == fast


def test_play_match_and_rollout_write_game_logs(tmp_path):
    from agents import play_match
    from agents.cli import rollout_main

    res = play_match(
        "chaser",
        "random",
        scenario="1v1",
        seed=0,
        max_cycles=12,
        rcg=str(tmp_path / "m.rcg"),
    )
    log = ReplayLog(tmp_path / "m.rcg")
    assert len(log) == res["cycles"] == 12 and log.final_score == tuple(res["score"])
    assert (
        rollout_main(
            [
                "--scenario",
                "1v1",
                "--cycles",
                "8",
                "--rcg",
                str(tmp_path / "r.rcg.gz"),
                "--rcl",
                "--quiet",
            ]
        )
        == 0
    )
    assert len(ReplayLog(tmp_path / "r.rcg.gz")) == 8
    with gzip.open(tmp_path / "r.rcl.gz", "rt") as fh:
        assert fh.read().count("Recv left_1: ") >= 1


def test_a_ulg5_show_as_rcssserver_15_to_16_writes_it(tmp_path):
    """The shape of a real ULG5 show (a helios test game): wide view, capacity, 11 counters."""
    path = tmp_path / "v5.rcg"
    path.write_text(
        "ULG5\n(playmode 1 kick_off_l)\n(team 1 HELIOS null 0 0)\n"
        "(show 1 ((b) 0 0 0 0) ((l 1) 0 0x9 -49 0 0 0 2.327 0 (v h 180) (s 8000 1 1 130600)"
        " (c 0 0 906 0 1 907 1 0 0 0 0)) ((l 2) 3 0x1 -10.5 2 0.1 0 -90 45 12.5 -4 (v l 60)"
        " (s 7000.5 0.9 1 100000) (f l 1) (c 1 2 3 4 5 6 7 8 9 10 11)))\n"
    )
    log = ReplayLog(path)
    assert log.version == 5 and log.team_names == ("HELIOS", "null")
    (f,) = log.frames
    g, p = f.players[("l", 1)], f.players[("l", 2)]
    assert (
        g.goalie and g.body == 2.327 and g.view == ("h", 180.0) and g.counts[2] == 906
    )
    assert (p.type, p.point, p.view, p.focus, p.stamina) == (
        3,
        (12.5, -4.0),
        ("l", 60.0),
        ("l", 1),
        (7000.5, 0.9, 1.0, 100000.0),
    )
    sim = log.apply(f)
    assert (
        sim.team_names == ("HELIOS", "right") and sim.n_left == 2 and sim.n_right == 0
    )
