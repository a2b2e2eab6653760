"""The see / sense_body sensors against rcssserver 19 recordings and the spec's rules."""

from __future__ import annotations

import copy
import gzip
import json
import math
import re

import numpy as np
import pytest

from soccer_env.conformance import run_conformance
from soccer_env.conformance_see import parse_see, replay_see_scenario
from soccer_env.sensors import LANDMARK_NAMES, Senses
from soccer_env.simulator import Simulator
from tests.conftest import REFERENCE

SEE_FILE = REFERENCE / "see.json.gz"


@pytest.fixture(scope="module")
def see_recording() -> dict:
    with gzip.open(SEE_FILE, "rt", encoding="utf-8") as fh:
        return json.load(fh)


def _scenario(rec: dict, name: str) -> dict:
    return next(s for s in rec["scenarios"] if s["name"] == name)


def test_soccer_conformance_reproduces_every_recorded_see_and_sense_body():
    """``soccer conformance`` on the see file: all 21 scenarios (19 quantize, 2 Gaussian)."""
    lines: list[str] = []
    report = run_conformance([SEE_FILE], out=lines.append)
    failed = [r.line() for r in report.results if not r.matched]
    assert not failed, failed
    assert lines[-1] == "conformance: 21/21 scenarios match"


def _truncated(sc: dict, n: int) -> dict:
    """A static scenario cut to its first ``n`` samples (faster tampering tests)."""
    sc = copy.deepcopy(sc)
    sc["samples"] = [s for s in sc["samples"] if s["k"] < n]
    sc["n_steps"] = n - 1
    return sc


@pytest.mark.parametrize(
    ("scenario", "old", "new"),
    [
        ("view_normal", "((b) 8.2 20 0 0)", "((b) 8.3 20 0 0)"),  # a distance
        ("dir_round_dist_quant", " 10 ", " 11 "),  # a direction
        ("kick_tackle_point", " 180 180 k)", " 180 180)"),  # the kick marker
        ("flags_E_lines_parallel", "((l ", "((l x"),  # a line name
    ],
)
def test_a_changed_see_is_a_mismatch(see_recording, scenario, old, new):
    sc = copy.deepcopy(_scenario(see_recording, scenario))
    changed = False
    for st in sc["states"]:
        for key, text in st["see"].items():
            if not changed and old in text:
                st["see"][key] = text.replace(old, new, 1)
                changed = True
    assert changed, "the tampered text was not found"
    res = replay_see_scenario(see_recording, sc)
    assert not res.matched
    assert "see of" in res.reason


def test_a_changed_sense_body_is_a_mismatch(see_recording):
    sc = copy.deepcopy(_scenario(see_recording, "kick_tackle_point"))
    st = sc["states"][2]
    st["sense_body"]["r2"] = st["sense_body"]["r2"].replace(
        "(tackle (expires 8)", "(tackle (expires 7)"
    )
    res = replay_see_scenario(see_recording, sc)
    assert not res.matched and "sense_body of r2" in res.reason


def test_band_outcomes_that_never_drop_fail_the_statistical_check(see_recording):
    """Drop the velocity of every flag and the ball in the 20-40 m band: each single
    outcome is allowed (0 < p < 1) but their frequency no longer fits the model."""
    sc = _truncated(_scenario(see_recording, "band_21_37"), 30)
    assert replay_see_scenario(see_recording, sc).matched
    pattern = re.compile(r"\(\((f [^)]*|b)\) (\S+) (-?\d+) \S+ \S+\)")

    def drop(m: re.Match) -> str:
        d = float(m.group(2))
        return (
            f"(({m.group(1)}) {m.group(2)} {m.group(3)})"
            if 20.0 < d < 40.0
            else m.group(0)
        )

    for sample in sc["samples"]:
        for key, text in sample["see"].items():
            sample["see"][key] = pattern.sub(drop, text)
    res = replay_see_scenario(see_recording, sc)
    assert not res.matched
    assert "band drop-outs" in res.reason


def test_gaussian_distances_off_the_model_fail(see_recording):
    sc = _truncated(_scenario(see_recording, "gauss_static_near"), 30)
    assert replay_see_scenario(see_recording, sc).matched
    pattern = re.compile(r"\(\((f [^)]*)\) (\S+) ")
    for sample in sc["samples"]:
        for key, text in sample["see"].items():
            sample["see"][key] = pattern.sub(
                lambda m: f"(({m.group(1)}) {float(m.group(2)) * 1.002:g} ", text
            )
    res = replay_see_scenario(see_recording, sc)
    assert not res.matched


# ----------------------------------------------------------------------------------------
def _scene(**kw) -> tuple[Simulator, Senses]:
    sim = Simulator(
        n_left=2,
        n_right=1,
        goalies=(None, None),
        rng=kw.pop("seed", 0),
        play_mode="play_on",
    )
    senses = Senses(sim, **kw)
    sim.trainer("(move (ball) 30 30 0 0 0)")
    sim.trainer("(move (player left 1) -40 0 0 0 0)")
    sim.trainer("(move (player left 2) 0 0 0 0 0)")
    sim.trainer("(move (player right 1) 10 0 180 0 0)")
    sim.trainer("(move (ball) 5 0 0 0 0)")
    return sim, senses


def _objects(text: str) -> dict[str, list[str]]:
    return {name: toks for name, toks in parse_see(text)[1]}


def test_see_interval_follows_the_view_width():
    _sim, se = _scene()
    pattern = {}
    for view in ("narrow", "normal", "wide"):
        se.change_view(1, view)
        due = []
        for _ in range(6):
            se.step()
            due.append(bool(se.due[1]))
        pattern[view] = sum(due)
    assert pattern == {"narrow": 6, "normal": 3, "wide": 2}


def test_view_cone_and_close_forms():
    sim, se = _scene(view="narrow")  # 60 degrees
    i = 1  # left 2 at the origin, body 0
    sim.trainer("(move (player right 1) 10 0 180 0 0)")
    sim.trainer("(move (ball) -2 0 0 0 0)")  # behind, within 3 m
    obj = _objects(se.see(i))
    assert obj['p "right" 1'][:2] == ["10", "0"]
    assert obj["B"] == ["2", "180"]
    assert "b" not in obj
    # 29.6 deg is inside the 30 deg half angle, 30.4 is not
    for ang, seen in ((29.6, True), (30.4, False)):
        a = math.radians(ang)
        sim.trainer(
            f"(move (player right 1) {10 * math.cos(a)} {10 * math.sin(a)} 180 0 0)"
        )
        assert ('p "right" 1' in _objects(se.see(i))) is seen
    se.change_view(i, "wide")
    assert 'p "right" 1' in _objects(se.see(i))


def test_low_quality_is_ignored_and_not_counted():
    _sim, se = _scene()
    before = se.counts.copy()
    se.command(1, "(change_view wide low)")
    assert se.view[1] == 1 and (se.counts == before).all()
    se.command(1, "(change_view wide)")
    assert se.view[1] == 2 and "(change_view 1)" in se.sense_body(1)


def test_turn_neck_is_clipped_and_counted():
    _sim, se = _scene()
    se.command(1, "(turn_neck 150)")
    se.step()
    body = se.sense_body(1)
    assert "(head_angle 90)" in body and "(turn_neck 1)" in body


def test_unum_drop_frequency_matches_the_band_probability():
    sim, se = _scene(view="wide", seed=7)
    sim.trainer("(move (player right 1) 30 0 180 0 0)")
    n = 4000
    frame = se.visual(np.full(n, 1))  # 4000 looks of the same player, one draw each
    kept = int(frame.pl_unum[:, 2].sum())
    d_obs = frame.pl_dist[0, 2]
    p_keep = 1.0 - (d_obs - 20.0) / 20.0
    sd = math.sqrt(n * p_keep * (1 - p_keep))
    assert abs(kept - n * p_keep) < 4 * sd


def test_gaussian_distance_has_the_model_spread():
    _sim, se = _scene(view="wide", seed=3, gaussian=True)
    d = se.visual(np.full(3000, 1)).pl_dist[:, 2]
    sd = 10 * 0.0125 + 10 * 0.0125  # d·rate + f·rate, focus at the observer: f = d
    assert abs(d.mean() - 10.0) < 4 * sd / math.sqrt(len(d))
    assert abs(d.std() / sd - 1.0) < 0.06


def test_same_seed_same_messages():
    texts = []
    for _ in range(2):
        sim, se = _scene(view="wide", seed=11)
        sim.trainer("(move (player right 1) 30 2 180 0 0)")
        texts.append([se.see(1) for _ in range(20)])
    assert texts[0] == texts[1]


def test_landmark_table_is_the_servers():
    assert len(LANDMARK_NAMES) == 55 and len(set(LANDMARK_NAMES)) == 55


@pytest.mark.parametrize(
    "bad",
    [
        "(change_view superwide)",
        "(change_focus 1)",
        "(pointto 1 2 3)",
        "(change_focus nan 0)",
    ],
)
def test_bad_sensor_commands_raise(bad):
    _sim, se = _scene()
    with pytest.raises(ValueError, match="sensor command|view width|finite"):
        se.command(1, bad)


def test_referee_messages_are_heard():
    from soccer_env.referee import Referee

    sim = Simulator(n_left=1, n_right=1, rng=0)
    sim.referee = Referee(sim)
    se = Senses(sim)
    sim.trainer("(start)")
    heard = se.hear()
    assert heard and heard[0].startswith("(hear 0 referee kick_off_l")
    assert se.hear() == []


def test_pointing_direction_has_the_model_noise_in_the_quantize_model():
    _sim, se = _scene(view="wide", seed=5)
    se.command(2, "(pointto 10 30)")  # right 1 at (10, 0) body 180: global -150 deg
    frame = se.visual(np.full(4000, 1))
    assert frame.pl_pointing[0, 2]
    dirs = frame.pl_point_dir[:, 2]
    sigma = math.degrees(frame.pl_point_sigma[0, 2])
    mean = (math.degrees(frame.pl_point_mean[0, 2]) + 180.0) % 360.0 - 180.0
    # 10 m away: sigma ~ 1.25 deg; rounding to whole degrees adds 1/12 deg^2
    assert abs(dirs.mean() - mean) < 4 * sigma / math.sqrt(len(dirs)) + 0.05
    assert abs(dirs.std() - math.sqrt(sigma**2 + 1 / 12)) < 0.1 * sigma


def test_sense_body_counts_what_the_server_counts():
    sim, se = _scene()
    sim.trainer("(move (ball) 0.7 0 0 0 0)")  # kickable for left 2 at the origin
    se.command(1, "(kick 50 0)")
    se.command(0, "(kick 50 0)")  # left 1 at (-40, 0): not kickable, not counted
    se.command(2, "(dash 50)")
    se.step()
    assert "(kick 1)" in se.sense_body(1) and "(kick 0)" in se.sense_body(0)
    assert "(dash 1)" in se.sense_body(2)
    se.command(2, "(turn 30)")
    se.command(2, "(turn 30)")  # a second main command in one cycle is dropped
    se.command(1, "(tackle 0)")
    se.step()
    assert "(turn 1)" in se.sense_body(2)
    assert "(tackle (expires 9) (count 1))" in se.sense_body(1)
    # the seen kick marker: left 2 kicked in the cycle before the first step
    sim2, se2 = _scene(view="wide")
    sim2.trainer("(move (ball) 9.3 0 0 0 0)")  # kickable for right 1 at (10, 0)
    se2.command(2, "(kick 20 0)")
    se2.step()
    assert re.search(r'\(\(p "right" 1\) [^)]* k\)', se2.see(1))


def test_vectorised_act_keeps_the_counts_too():
    from soccer_env.simulator import DASH, KICK, NOOP

    sim, se = _scene()
    sim.trainer("(move (ball) 0.7 0 0 0 0)")
    se.act(np.array([KICK, KICK, DASH]), np.array([50.0, 50.0, 80.0]), np.zeros(3))
    se.step()
    assert "(kick 0)" in se.sense_body(0)  # not kickable
    assert "(kick 1)" in se.sense_body(1)
    assert "(dash 1)" in se.sense_body(2)
    se.act(np.array([NOOP, NOOP, NOOP]), np.zeros(3), np.zeros(3))
    se.step()
    assert "(dash 1)" in se.sense_body(2)
