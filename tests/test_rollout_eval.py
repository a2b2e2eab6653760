"""``soccer rollout`` and ``soccer eval`` agree with the video and with statistics: the
scoreboard names the policies in their colours, printed cycles are server cycles (the
clock), the progress bar's total is the match length, and the one CI is Student-t
with "n/a" for a single match."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

import agents
from agents import cli as agents_cli
from agents.match import mean_ci95
from agents.stats import ci_text
from soccer_env.config import make_config, match_cycles
from soccer_env.render import LEFT_COLOUR, RIGHT_COLOUR, TEAM_COLOUR_NAMES, Renderer

ROOT = Path(__file__).resolve().parents[1]


def test_the_video_scoreboard_names_the_two_policies(monkeypatch, tmp_path, capsys):
    pytest.importorskip("PIL")
    seen = []
    frame = Renderer.frame

    def spy(self, sim, **kw):
        seen.append(kw.get("team_names"))
        return frame(self, sim, **kw)

    monkeypatch.setattr(Renderer, "frame", spy)
    video = tmp_path / "m.gif"
    assert (
        agents_cli.rollout_main(
            [
                "--scenario",
                "1v1",
                "--left",
                "action_map",
                "--right",
                "random",
                "--cycles",
                "3",
                "--quiet",
                "--video",
                str(video),
            ]
        )
        == 0
    )
    assert seen and all(names == ("action_map", "random") for names in seen)
    out = capsys.readouterr().out
    assert (
        f"action_map ({TEAM_COLOUR_NAMES[0]}) 0 - 0 random ({TEAM_COLOUR_NAMES[1]})"
        in out
    )
    assert video.stat().st_size > 0


def test_the_colour_names_are_the_drawn_colours():
    yellow, red = np.array(LEFT_COLOUR), np.array(RIGHT_COLOUR)
    assert TEAM_COLOUR_NAMES == ("yellow", "red")
    assert (
        yellow[0] > 200 and yellow[1] > 150 and yellow[2] < 100
    )  # red + green, no blue
    assert red[0] > 200 and red[1] < 100 and red[2] < 100


def test_a_saved_model_is_shown_by_its_file_name():
    assert (
        agents_cli._short("sb3:checkpoints/1v1_options_maskable_ppo.zip")
        == "sb3:1v1_options_maskable_ppo"
    )
    assert agents_cli._short("action_map") == "action_map"


def test_cycles_are_server_cycles_and_stand_after_a_goal():
    """3v3, seed 0: action_map scores early; while play stands after the goal the clock
    stands, so server cycles and steps part; goals and progress are told in cycles."""
    clocks, progress = [], []
    res = agents.play_match(
        "action_map",
        "random",
        scenario="3v3",
        seed=0,
        max_cycles=160,
        render=lambda env: clocks.append(int(env.sim.time)),
        progress=lambda c, s: progress.append(c),
    )
    assert res["goals"], "the test needs a goal"
    assert progress == clocks and res["clock"] == clocks[-1]
    assert res["cycles"] == len(clocks) == 160
    assert res["clock"] < res["cycles"]  # the clock stood after the goal
    for cycle, _ in res["goals"]:
        assert cycle in clocks


def test_rollout_prints_server_cycles(capsys):
    assert (
        agents_cli.rollout_main(
            [
                "--scenario",
                "3v3",
                "--left",
                "action_map",
                "--right",
                "random",
                "--cycles",
                "160",
                "--quiet",
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    clock, steps = map(
        int, re.search(r"\((\d+) server cycles, (\d+) steps", out).groups()
    )
    assert steps == 160 and clock < steps
    goals = [int(c) for c in re.findall(r"goal \w+ at cycle (\d+)", out)]
    assert goals and all(g <= clock for g in goals)


def test_the_progress_bar_total_is_the_match_length(monkeypatch):
    """The bar counts server cycles up to the match's length (3v3: the 2000 cycles of
    its one period, not the 3000 steps of max_cycles)."""
    totals = []

    def fake_progress(total, label):
        totals.append(total)
        return (lambda c, s: None), (lambda: None)

    def fake_match(left, right, **kw):  # the bar's total is known before the match
        return {
            "score": (0, 0),
            "goals": [],
            "cycles": 0,
            "clock": 0,
            "left": left,
            "right": right,
            "seed": 0,
            "seconds": 0.0,
        }

    monkeypatch.setattr(agents_cli, "_progress", fake_progress)
    monkeypatch.setattr(agents, "play_match", fake_match)
    assert agents_cli.rollout_main(["--scenario", "3v3"]) == 0
    assert agents_cli.rollout_main(["--scenario", "3v3", "--cycles", "500"]) == 0
    cfg = make_config("3v3")
    p = cfg.params()
    length = p.half_time_cycles * p.nr_normal_halfs
    assert length < cfg.max_cycles
    assert totals == [length, 500]
    assert match_cycles(cfg) == length
    assert match_cycles(cfg.replace(referee=False)) == cfg.max_cycles


def test_one_ci_from_the_t_distribution():
    stats = pytest.importorskip("scipy.stats")
    x = np.array([1.0, -1.0, 1.0, -1.0, 2.0])
    m, (lo, hi) = mean_ci95(x)
    h = stats.t.ppf(0.975, x.size - 1) * x.std(ddof=1) / math.sqrt(x.size)
    assert m == pytest.approx(x.mean())
    assert (lo, hi) == pytest.approx((x.mean() - h, x.mean() + h), rel=1e-9)


def test_a_single_match_has_no_interval():
    m, ci = mean_ci95([3.0])
    assert m == 3.0 and all(math.isnan(v) for v in ci)
    assert ci_text(ci) == "n/a"
    assert ci_text((-0.5, 1.25)) == "[-0.50, +1.25]"


def test_soccer_eval_says_n_a_for_one_match(capsys):
    from training.evaluate import main

    assert (
        main(
            [
                "--left",
                "chaser",
                "--right",
                "random",
                "--scenario",
                "1v1",
                "--episodes",
                "1",
                "--max-cycles",
                "5",
            ]
        )
        == 0
    )
    assert "95% CI n/a" in capsys.readouterr().out


def test_one_match_loop_and_no_normal_approximation():
    assert not (ROOT / "scripts" / "eval_action_map.py").exists()
    for top in ("agents", "training", "soccer_env", "scripts", "benchmarks"):
        for path in (ROOT / top).rglob("*.py"):
            code = path.read_text()
            assert not re.search(r"1\.96\s*\*", code), path  # a normal-approximation CI
            assert "def t_quantile" not in code, path
