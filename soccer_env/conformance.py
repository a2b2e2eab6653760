"""Replay recordings of the real rcssserver and compare every recorded value.

A recording (schema ``rcss-reference-trajectories/1``, see ``tests/data/rcss_reference``)
holds scenarios: set-up trainer commands, then per think phase ``k`` the trainer's and the
players' commands, and the state observed after every step. :func:`replay_scenario`
rebuilds the match from the file's own parameters, issues the same commands in the same
order (trainer first, then players), steps, and compares ball and player positions and
velocities, body and neck angles, stamina, effort, recovery and capacity, and the play
mode where the referee is active, each within the recording's printed precision.

Command line: ``soccer conformance FILE.json [FILE.json ...] [--collision-model pymunk]``.
"""

from __future__ import annotations

import gzip
import json
import math
import sys
import zlib
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from soccer_env.params import GOAL_POST_RADIUS, ServerParams
from soccer_env.pymunk_world import touch_interval
from soccer_env.play_modes import (
    BEFORE_KICK_OFF,
    PLAY_ON,
    TIME_OVER,
    PlayMode,
)
from soccer_env.simulator import LEFT, RIGHT, STOPPAGE_MODES, Simulator

SCHEMA = "rcss-reference-trajectories/1"
#: the second set of recordings; these families hold scenarios in the first schema's form
#: (``see`` recordings are replayed by :mod:`soccer_env.conformance_see`)
SCHEMA_2 = "rcss-reference-trajectories/2"
SCHEMA_2_TRAJECTORIES = frozenset({"game", "hetero"})
CONTACT_FLAGS = frozenset(
    {
        "ball_collide",
        "player_collide",
        "post_collide",
        "ball_to_player",
        "player_to_ball",
    }
)
_CLOCK_STOPPED = frozenset({BEFORE_KICK_OFF, TIME_OVER}) | STOPPAGE_MODES
ANGLE_TOL = 1.0e-3  # the monitor prints angles to 0.001 degree
ABS_FLOOR = 1.0e-6  # values printed near zero carry no more than this


@dataclass
class Mismatch:
    """The worst disagreement of one scenario."""

    cycle: int
    field: str
    error: float
    expected: Any
    got: Any


@dataclass
class ScenarioResult:
    """Outcome of one replayed scenario."""

    file: str
    name: str
    matched: bool
    cycles: int
    contact: bool
    worst: Mismatch | None = None
    reason: str = ""

    def line(self) -> str:
        """The one-line report of a failing scenario."""
        head = f"FAIL {self.file}:{self.name}"
        if self.reason:
            return f"{head} {self.reason}"
        w = self.worst
        assert w is not None
        return (
            f"{head} cycle {w.cycle} field {w.field} error {w.error:.3g} "
            f"(expected {w.expected!r}, got {w.got!r})"
        )


@dataclass
class _Worst:
    ratio: float = 0.0
    mismatch: Mismatch | None = None
    failed: bool = False

    def check(
        self, cycle: int, name: str, expected: Any, got: Any, err: float, tol: float
    ) -> None:
        ratio = err / tol if tol > 0 else math.inf
        if not math.isfinite(err):
            ratio = math.inf
        if ratio > 1.0:
            self.failed = True
        if ratio > self.ratio or (self.mismatch is None and ratio > 1.0):
            self.ratio = ratio
            self.mismatch = Mismatch(cycle, name, err, expected, got)


def printed_tolerance(value: float, digits: int = 6) -> float:
    """One unit of the last digit of ``value`` printed with ``digits`` significant digits."""
    if value == 0 or not math.isfinite(value):
        return ABS_FLOOR
    return max(10.0 ** (math.floor(math.log10(abs(value))) - digits + 1), ABS_FLOOR)


def load_recording(path: str | Path) -> dict[str, Any]:
    """Read a recording (``.json`` or ``.json.gz``) and check its schema."""
    path = Path(path)
    opener = gzip.open if path.suffix == ".gz" else open
    try:
        with opener(path, "rt", encoding="utf-8") as fh:
            data = json.load(fh)
    except (
        OSError,
        EOFError,
        zlib.error,
        ValueError,
    ) as exc:  # missing, not gzip, cut, not JSON
        raise ValueError(f"{path}: not a readable recording ({exc})") from None
    data = data if isinstance(data, dict) else {}
    schema, family = data.get("schema"), data.get("family")
    if schema != SCHEMA and not (
        schema == SCHEMA_2 and family in SCHEMA_2_TRAJECTORIES
    ):
        raise ValueError(
            f"{path}: schema is {schema!r} (family {family!r}), expected {SCHEMA!r} or "
            f"{SCHEMA_2!r} with a family of {sorted(SCHEMA_2_TRAJECTORIES)}"
        )
    for key in ("server_param", "players_connected", "scenarios"):
        if key not in data:
            raise ValueError(f"{path}: not a complete recording (no {key!r})")
    return data


def _player_key(key: str) -> tuple[int, int]:
    if len(key) < 2 or key[0] not in "lr" or not key[1:].isdigit():
        raise ValueError(f"bad player key {key!r} (expected l1..l11 or r1..r11)")
    return (LEFT if key[0] == "l" else RIGHT), int(key[1:])


def _has_contact(recording: Mapping[str, Any], scenario: Mapping[str, Any]) -> bool:
    """Whether anything touches in the scenario: a recorded contact flag, or two objects
    (or an object and a goal post) whose straight paths between recorded states meet.

    The geometric test catches what the server's own flags miss: its end-position overlap
    test lets a fast ball pass through a player unflagged, and it flags no ball–post bounce.
    """
    for state in scenario["states"]:
        for pl in state.get("players", {}).values():
            if CONTACT_FLAGS.intersection(pl.get("flags", ())):
                return True
            if pl.get("sb", {}).get("collision"):
                return True
    sp = recording["server_param"]
    params = ServerParams.from_server_messages(sp, recording.get("player_type_0"))
    posts = np.asarray(params.goal_post_positions)
    states = sorted(scenario["states"], key=lambda st: st["k"])
    for a, b in zip(states, states[1:], strict=False):
        keys = sorted(set(a.get("players", {})) & set(b.get("players", {})))
        p0, p1, v0 = (
            np.asarray(x, dtype=float)
            for x in (
                [a["ball"][:2]] + [a["players"][k]["pos"] for k in keys],
                [b["ball"][:2]] + [b["players"][k]["pos"] for k in keys],
                [a["ball"][2:]] + [a["players"][k]["vel"] for k in keys],
            )
        )
        size = np.array([params.ball_size] + [params.player_size] * len(keys))
        iu, ju = np.triu_indices(len(size), 1)
        for move in (
            p1 - p0,
            v0,
        ):  # the path taken, and the path a free object would take
            obj = touch_interval(
                p0[iu] - p0[ju], move[iu] - move[ju], size[iu] + size[ju]
            )
            dp = (p0[:, None, :] - posts[None]).reshape(-1, 2)
            dv = np.repeat(move, len(posts), axis=0)
            post = touch_interval(
                dp, dv, np.repeat(size, len(posts)) + GOAL_POST_RADIUS
            )
            if len(obj) or len(post):
                return True
    return False


def initial_play_mode(
    recording: Mapping[str, Any], scenario: Mapping[str, Any]
) -> PlayMode:
    """The play mode the recorded server was in before the scenario's set-up.

    A freshly started server with its referees on is in ``before_kick_off`` (a set-up
    that wants another mode says so with ``(change_mode ...)``); with the referees off
    the recording's first state tells the mode, which nothing changes afterwards.
    """
    if recording.get("referee_active"):
        return BEFORE_KICK_OFF
    states = scenario.get("states") or ()
    first: Mapping[str, Any] = min(states, key=lambda st: st["k"], default={})
    return PlayMode.parse(first.get("pm", PLAY_ON))


def recorded_tackles(
    sim: Simulator, players: Mapping[str, Any], state: Mapping[str, Any] | None
) -> dict[int, bool]:
    """The recorded outcome of each ``(tackle ...)`` in ``players`` (a think phase's
    commands): the state after the step carries ``tackle`` for an attempt whose draw
    was made and ``tackle_fault`` beside it when the draw failed."""
    out: dict[int, bool] = {}
    if state is None:
        return out
    for key, texts in players.items():
        if not any(t.lstrip("( ").startswith("tackle") for t in texts):
            continue
        flags = state.get("players", {}).get(key, {}).get("flags", ())
        if "tackle" in flags:
            out[sim.index(*_player_key(key))] = "tackle_fault" not in flags
    return out


#: Commands that act on the ball or the play mode when they are parsed.
_PARSE_TIME = ("kick", "tackle", "catch")


def parse_orders(players: Mapping[str, Any]) -> list[list[str]]:
    """The orders in which a think phase's player commands may have been parsed.

    The server shuffles its clients before reading them (``Stadium::recv`` calls
    ``std::random_shuffle``), so the parse order within a think phase is one of its
    random draws. It matters only when a command acts at parse time on what another
    player's command reads (a catch or kick that changes the play mode clears players
    before their turns are parsed, ...). Then the replay tries, after the recorded
    order, those commands last, first, and everything reversed, and keeps the first
    order whose step reproduces the next recorded state — as it takes the tackle
    draws from the recording.
    """
    keys = list(players)
    acting = [
        k
        for k in keys
        if any(t.lstrip("( ").startswith(_PARSE_TIME) for t in players[k])
    ]
    if len(keys) < 2 or not acting:
        return [keys]
    rest = [k for k in keys if k not in acting]
    out: list[list[str]] = []
    for order in (keys, rest + acting, acting + rest, keys[::-1]):
        if order not in out:
            out.append(order)
    return out


def _generated_types(recording: Mapping[str, Any]) -> list[dict[str, float]]:
    """The heterogeneous types the recorded server generated: its own generator run on
    the recording's parameters (``soccer_env.hetero``)."""
    from soccer_env import hetero

    return hetero.generate_player_types(
        recording["server_param"], recording.get("player_param")
    )


def check_player_types(recording: Mapping[str, Any], file: str = "") -> ScenarioResult:
    """The generated type table against the recorded ``(player_type ...)`` messages."""
    from soccer_env import hetero

    problems = hetero.check_player_types(
        recording["player_types"],
        recording["server_param"],
        recording.get("player_param") or {},
    )
    res = ScenarioResult(file, "player_types", not problems, 0, False)
    if problems:
        res.reason = f"{len(problems)} values differ, first: {problems[0]}"
    return res


def _think_and_step(
    sim: Simulator,
    players: Mapping[str, Any],
    order: list[str],
    state: Mapping[str, Any] | None,
) -> None:
    sim.recorded_tackles.update(recorded_tackles(sim, players, state))
    for key in order:
        i = sim.index(*_player_key(key))
        for text in players[key]:
            sim.command(i, text)
    sim.step()


def _state_matches(
    sim: Simulator, state: Mapping[str, Any] | None, referee: bool
) -> bool:
    if state is None:
        return True
    probe = _Worst()
    _compare_state(sim, state, probe, referee)
    return not probe.failed


def make_simulator(
    recording: Mapping[str, Any],
    collision_model: str = "rcss",
    play_mode: PlayMode | str = PLAY_ON,
) -> Simulator:
    """A simulator set up as the recorded server: its parameters, teams and goalies."""
    params = ServerParams.from_server_messages(
        recording["server_param"], recording.get("player_type_0")
    ).replace(collision_model=collision_model)
    teams: dict[int, str] = {}
    counts = {LEFT: 0, RIGHT: 0}
    goalies: dict[int, int | None] = {LEFT: None, RIGHT: None}
    for pc in recording["players_connected"]:
        side, unum = _player_key(pc["key"])
        teams[side] = pc["team"]
        counts[side] = max(counts[side], unum)
        if pc.get("goalie"):
            goalies[side] = unum
    return Simulator(
        params,
        n_left=counts[LEFT],
        n_right=counts[RIGHT],
        goalies=(goalies[LEFT], goalies[RIGHT]),
        team_names=(teams.get(LEFT, "left"), teams.get(RIGHT, "right")),
        rng=0,
        play_mode=play_mode,
    )


def _compare_state(
    sim: Simulator, state: Mapping[str, Any], worst: _Worst, referee: bool
) -> None:
    k = state["k"]
    ball = state["ball"]
    for j, name in enumerate(("ball.x", "ball.y", "ball.vx", "ball.vy")):
        got = float((sim.pos[0, 0], sim.pos[0, 1], sim.vel[0, 0], sim.vel[0, 1])[j])
        worst.check(
            k, name, ball[j], got, abs(got - ball[j]), printed_tolerance(ball[j])
        )
    for key, rec in state.get("players", {}).items():
        side, unum = _player_key(key)
        i = sim.index(side, unum)
        vals = {
            "pos.x": (rec["pos"][0], sim.pos[1 + i, 0]),
            "pos.y": (rec["pos"][1], sim.pos[1 + i, 1]),
            "vel.x": (rec["vel"][0], sim.vel[1 + i, 0]),
            "vel.y": (rec["vel"][1], sim.vel[1 + i, 1]),
            "stamina": (rec.get("stamina"), sim.stamina[i]),
            "effort": (rec.get("effort"), sim.effort[i]),
            "recovery": (rec.get("recovery"), sim.recovery[i]),
            "capacity": (rec.get("capacity"), sim.capacity[i]),
        }
        for name, (exp, got) in vals.items():
            if exp is None:
                continue
            got = float(got)
            worst.check(
                k, f"{key}.{name}", exp, got, abs(got - exp), printed_tolerance(exp)
            )
        for name, exp, got in (
            ("body", rec.get("body"), float(sim.body_deg[i])),
            ("neck", rec.get("neck"), float(sim.neck_deg[i])),
        ):
            if exp is None:
                continue
            err = abs((got - exp + 180.0) % 360.0 - 180.0)
            worst.check(k, f"{key}.{name}", exp, round(got, 4), err, ANGLE_TOL * 1.0001)
    if referee and "pm" in state:
        ok = state["pm"] == sim.play_mode
        worst.check(
            k, "play_mode", state["pm"], sim.play_mode, 0.0 if ok else math.inf, 1.0
        )


def replay_scenario(
    recording: Mapping[str, Any],
    scenario: Mapping[str, Any],
    *,
    collision_model: str = "rcss",
    file: str = "",
    referee_factory: Callable[[Simulator], Any] | None = None,
) -> ScenarioResult:
    """Replay one scenario of ``recording`` and compare each recorded state."""
    referee_on = bool(recording.get("referee_active"))
    contact = _has_contact(recording, scenario)
    name = scenario["name"]
    result = ScenarioResult(file, name, False, 0, contact)
    if referee_on and referee_factory is None:
        from soccer_env.referee import Referee

        referee_factory = Referee
    sim = make_simulator(
        recording, collision_model, initial_play_mode(recording, scenario)
    )
    if (
        "player_types" in recording
    ):  # the server's type table, for (change_player_type ...)
        sim.set_type_table(_generated_types(recording))
    if referee_on and referee_factory is not None:  # set above when the log's was on
        sim.attach_referee(referee_factory(sim))
    states = {s["k"]: s for s in scenario["states"]}
    commands = {c["k"]: c for c in scenario.get("commands", ())}
    worst = _Worst()
    try:
        for text in scenario.get("setup_trainer_commands", ()):
            sim.trainer(text)
        t0 = states[0]["time"] if 0 in states else None
        if (
            t0 is not None
        ):  # the server's clock at the set-up step (half time depends on it)
            sim.set_time(
                max(0, int(t0) - (0 if sim.play_mode in _CLOCK_STOPPED else 1))
            )
        sim.step()
        if 0 in states:
            _compare_state(sim, states[0], worst, referee_on)
        for k in range(int(scenario["n_steps"])):
            cmd = commands.get(k, {})
            for text in cmd.get("trainer", ()):
                sim.trainer(text)
            players = cmd.get("players", {})
            state = states.get(k + 1)
            orders = parse_orders(players) if state is not None else [list(players)]
            # restored only when there are several orders to try
            snapshot = sim.get_state() if len(orders) > 1 else {}
            for n, order in enumerate(orders):
                if n:
                    sim.set_state(snapshot)
                _think_and_step(sim, players, order, state)
                if len(orders) == n + 1 or _state_matches(sim, state, referee_on):
                    break
            if len(orders) > 1 and not _state_matches(sim, state, referee_on):
                sim.set_state(snapshot)  # no order explains it: report the recorded one
                _think_and_step(sim, players, orders[0], state)
            if state is not None:
                _compare_state(sim, state, worst, referee_on)
            result.cycles = k + 1
    except ValueError as exc:
        result.reason = f"replay error: {exc}"
        return result
    result.worst = worst.mismatch
    result.matched = not worst.failed
    return result


@dataclass
class ConformanceReport:
    """All scenario results of one run."""

    results: list[ScenarioResult] = field(default_factory=list)

    @property
    def n_matched(self) -> int:
        return sum(r.matched for r in self.results)

    @property
    def all_matched(self) -> bool:
        return self.n_matched == len(self.results) and bool(self.results)

    def summary(self) -> str:
        return f"conformance: {self.n_matched}/{len(self.results)} scenarios match"


def run_conformance(
    paths: Iterable[str | Path],
    *,
    collision_model: str = "rcss",
    referee_factory: Callable[[Simulator], Any] | None = None,
    out: Callable[[str], None] | None = print,
) -> ConformanceReport:
    """Replay every scenario of every file; print a line per failure and a summary.

    Returns:
        The report; ``report.all_matched`` tells whether every scenario matched.
    """
    report = ConformanceReport()
    for path in paths:
        from soccer_env.conformance_see import replay_see_file  # schema 2, family "see"

        see = replay_see_file(path)
        if see is not None:
            report.results.extend(see)
            for res in see:
                if not res.matched and out is not None:
                    out(res.line())
            continue
        recording = load_recording(path)
        if "player_types" in recording:
            types = check_player_types(recording, Path(path).name)
            report.results.append(types)
            if not types.matched and out is not None:
                out(types.line())
        for scenario in recording["scenarios"]:
            res = replay_scenario(
                recording,
                scenario,
                collision_model=collision_model,
                file=Path(path).name,
                referee_factory=referee_factory,
            )
            report.results.append(res)
            if not res.matched and out is not None:
                out(res.line())
    if out is not None:
        if collision_model != "rcss":
            free = [r for r in report.results if not r.contact]
            out(
                f"{collision_model}: {sum(r.matched for r in free)}/{len(free)} "
                "contact-free scenarios match"
            )
        out(report.summary())
    return report


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``soccer conformance``."""
    import argparse

    ap = argparse.ArgumentParser(
        prog="soccer conformance", description=__doc__.splitlines()[0]
    )
    ap.add_argument("files", nargs="+", help="recordings (.json or .json.gz)")
    ap.add_argument("--collision-model", default="rcss", choices=("rcss", "pymunk"))
    args = ap.parse_args(argv)
    report = run_conformance(args.files, collision_model=args.collision_model)
    return 0 if report.all_matched else 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
