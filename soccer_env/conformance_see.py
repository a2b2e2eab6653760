"""Replay rcssserver see recordings (schema ``rcss-reference-trajectories/2``, family ``see``).

Each scenario is rebuilt from its own commands: the two preparation think phases
(``turn_neck``, ``change_view``, ``change_focus``), the set-up trainer commands and the
players' commands, each think phase followed by one simulated step. After every step the
``(sense_body ...)`` of every player and the ``(see ...)`` of every player whose see is due
are generated and compared with the recorded text:

* **Deterministic content, exactly.** With the random outcomes taken from the recorded
  message (which band objects kept their velocity / unum, the Gaussian distances and the
  pointing directions), the generated message must equal the recorded one character for
  character: every name, distance, direction, dist_chg, dir_chg, body and head direction,
  ``k``/``t`` marker, close form and line, in the server's order, and the see timing
  (which players receive a see in which cycle). Every ``sense_body`` must equal the
  recorded one exactly.
* **Random content, statistically.** An outcome taken from the recording is only allowed
  where the model gives it a probability strictly between 0 and 1 (else it is a
  deterministic mismatch). Per scenario the recorded outcomes must fit the model:
  the number of dropped details within 4 standard deviations of Σp (binomial sum of the
  per-object probabilities); the Gaussian distance residuals z = (d_obs − d)/σ with
  |mean| ≤ 4/√N, variance within 1 ± 4·√(2/N) (N ≥ 20) and every |z| ≤ 6; every pointing
  direction within 6σ (σ the model's, widened by the 1° print rounding) of the noise-free
  direction. A correct model fails one of these by chance with probability below 1e-3.

What a recording cannot tell (the server's history before the scenario) is taken from its
first state: the cumulative command counts, the arm's timer and target and the tackle
count of every player (from its state-0 sense_body) and the phase of each player's see
timer (from the first cycle it receives a see). Everything after that is generated.
"""

from __future__ import annotations

import gzip
import json
import math
import re
import zlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from soccer_env.conformance import ScenarioResult, _player_key, make_simulator
from soccer_env.sensors import (
    COUNT_NAMES,
    DEG2RAD,
    IS_GOAL,
    LANDMARK_NAMES,
    N_LANDMARKS,
    VIEW_INTERVAL,
    VIEW_WIDTHS,
    Draws,
    Senses,
    SensorParams,
    format_see,
    normalize_angle,
)

SCHEMA = "rcss-reference-trajectories/2"
Z_MAX = 6.0  # a single Gaussian / pointing sample
Z_POOLED = 4.0  # pooled counts and means
MIN_VAR_SAMPLES = 20

_OBJ_RE = re.compile(r"\(\(([^()]*)\)([^()]*)\)")
_SB_RE: dict[str, Any] = {
    "counts": {n: re.compile(rf"\({n} (-?\d+)\)") for n in COUNT_NAMES},
    "arm": re.compile(
        r"\(arm \(movable (\d+)\) \(expires (\d+)\) \(target (\S+) (\S+)\) \(count (\d+)\)\)"
    ),
    "tackle": re.compile(r"\(tackle \(expires (\d+)\) \(count (\d+)\)\)"),
    "focus": re.compile(r"\(focus \(target [^)]*\) \(count (\d+)\)\)"),
    "focus_point": re.compile(r"\(focus_point (\S+) (\S+)\)\)$"),
}


@dataclass
class RandomStats:
    """The random outcomes of one scenario, compared with the model."""

    drop_p: list[float] = field(default_factory=list)  # model probability of a drop
    dropped: list[bool] = field(default_factory=list)
    gauss_z: list[float] = field(default_factory=list)
    point_z: list[float] = field(default_factory=list)

    def check(self) -> str:
        """Empty when the outcomes fit the model, else why not."""
        out = []
        if self.drop_p:
            p = np.asarray(self.drop_p)
            var = float((p * (1 - p)).sum())
            o, e = float(np.sum(self.dropped)), float(p.sum())
            if var > 0 and abs(o - e) > Z_POOLED * math.sqrt(var):
                out.append(
                    f"band drop-outs {o:.0f} of {len(p)}, model {e:.1f} ± {math.sqrt(var):.1f}"
                )
        if self.gauss_z:
            z = np.asarray(self.gauss_z)
            worst = float(np.abs(z).max())
            if worst > Z_MAX:
                out.append(f"a Gaussian distance {worst:.1f} sd from the model")
            if abs(z.mean()) > Z_POOLED / math.sqrt(len(z)):
                out.append(f"Gaussian residual mean {z.mean():.3f} (N={len(z)})")
            if len(z) >= MIN_VAR_SAMPLES and abs(z.var() - 1.0) > Z_POOLED * math.sqrt(
                2.0 / len(z)
            ):
                out.append(f"Gaussian residual variance {z.var():.3f} (N={len(z)})")
        if self.point_z and float(np.abs(self.point_z).max()) > Z_MAX:
            out.append(
                f"a pointing direction {float(np.abs(self.point_z).max()):.1f} sd off"
            )
        return "; ".join(out)


class _Mismatch(Exception):
    pass


def _neutral_draws(m: int, n: int) -> Draws:
    return Draws.neutral(m, n)


def _num(tok: str) -> bool:
    try:
        float(tok)
    except ValueError:
        return False
    return True


def parse_see(text: str) -> tuple[int, list[tuple[str, list[str]]]]:
    """``(see T ((name) tok ...) ...)`` → (T, [(name, tokens)])."""
    m = re.match(r"\(see (\d+)", text)
    if m is None:
        raise ValueError(f"not a see message: {text[:40]!r}")
    return int(m.group(1)), [(a.strip(), b.split()) for a, b in _OBJ_RE.findall(text)]


class SeeReplay:
    """One scenario's replay: the simulator, its senses, and the comparisons."""

    def __init__(
        self, recording: Mapping[str, Any], scenario: Mapping[str, Any]
    ) -> None:
        self.rec, self.sc = recording, scenario
        sim = make_simulator(recording)
        self.sim = sim
        params = SensorParams.from_recording(
            recording["server_param"], recording.get("player_type_0", {})
        )
        self.senses = Senses(sim, params, gaussian=scenario.get("model") == "gaussian")
        self.index = {
            pc["key"]: sim.index(*_player_key(pc["key"]))
            for pc in recording["players_connected"]
        }
        self.stats = RandomStats()

    # -- set-up --------------------------------------------------------------------------
    def setup(self) -> None:
        sim, se, sc = self.sim, self.senses, self.sc
        states = sorted(sc["states"], key=lambda s: s["k"])
        t0 = int(states[0]["time"])
        n_prep = len(sc.get("prep_think_phases", ()))
        sim.set_time(max(0, t0 - 1 - n_prep))
        for phase in sc.get("prep_think_phases", ()):
            self._players(phase.get("players", {}))
            se.step()
        for text in sc.get("setup_trainer_commands", ()):
            sim.trainer(text)
        for cmd in sc.get("commands", ()):
            if cmd["k"] == -1:
                self._players(cmd.get("players", {}))
        sim.set_time(t0 - 1)
        se.step()
        self._history(states[0])

    def _players(self, players: Mapping[str, list[str]]) -> None:
        for key, texts in players.items():
            for text in texts:
                self.senses.command(self.index[key], text)

    def _history(self, state: Mapping[str, Any]) -> None:
        """Counts, arm and see-timer phase: what the server did before the scenario."""
        sim, se, p = self.sim, self.senses, self.senses.params
        for key, i in self.index.items():
            sb = state["sense_body"][key]
            for c, name in enumerate(COUNT_NAMES):
                m = _SB_RE["counts"][name].search(sb)
                if m is None:
                    raise _Mismatch(f"state 0 sense_body of {key} has no ({name} ...)")
                se.counts[i, c] = int(m.group(1))
            movable, expires, tdist, thead, count = _search("arm", sb, key).groups()
            se.arm_count[i] = int(count)
            if int(expires) > 0:
                se.arm_timer[i] = p.point_to_duration - int(expires)
                a = sim.body_c[i] + sim.neck_c[i] + float(thead) * DEG2RAD
                se.arm_dest[i] = sim.pos[1 + i] + float(tdist) * np.array(
                    [math.cos(a), math.sin(a)]
                )
            else:
                se.arm_timer[i] = max(
                    p.point_to_duration, p.point_to_ban - int(movable)
                )
            tk = _search("tackle", sb, key)
            se.tackle_count[i] = int(tk.group(2))
            sim.set_tackle_wait(i, int(tk.group(1)))
            se.attention_count[i] = int(_search("focus", sb, key).group(1))
            fpm = _search("focus_point", sb, key)
            se.focus_dist[i] = float(fpm.group(1))
            se.focus_dir[i] = float(fpm.group(2)) * DEG2RAD
            view = sb.split("(view_mode high ", 1)[1].split(")", 1)[0]
            se.view[i] = VIEW_WIDTHS.index(view)
        # see timers: phase from the first cycle each player receives a see
        first: dict[str, int] = {}
        for ks, sees in self._see_cycles():
            for key in sees:
                first.setdefault(key, ks)
        for key, i in self.index.items():
            interval = int(VIEW_INTERVAL[se.view[i]])
            k0 = first.get(key, 0)
            se.see_timer[i] = (-k0) % interval
        se.due = se.see_timer == 0

    def _see_cycles(self) -> list[tuple[int, dict[str, str]]]:
        if self.sc.get("static"):
            return [
                (s["k"], s["see"])
                for s in sorted(self.sc["samples"], key=lambda s: s["k"])
            ]
        return [
            (s["k"], s.get("see", {}))
            for s in sorted(self.sc["states"], key=lambda s: s["k"])
        ]

    # -- one cycle -----------------------------------------------------------------------
    def compare_see(self, k: int, sees: Mapping[str, str]) -> None:
        se = self.senses
        due = {key for key, i in self.index.items() if se.due[i]}
        if due != set(sees):
            raise _Mismatch(
                f"k={k}: sees sent to {sorted(due)}, recorded {sorted(sees)}"
            )
        keys = sorted(sees)
        if not keys:
            return
        obs = np.array([self.index[key] for key in keys])
        n = self.sim.n_players
        base = se.visual(obs, draws=_neutral_draws(len(obs), n))
        dr = _neutral_draws(len(obs), n)
        for row, key in enumerate(keys):
            self._condition(base, row, dr, sees[key])
        frame = se.visual(obs, draws=dr)
        for row, key in enumerate(keys):
            got = format_see(frame, row, se._names, self.sim.unum, self.sim.goalie)
            if got != sees[key]:
                raise _Mismatch(
                    f"k={k} see of {key}: {_first_difference(sees[key], got)}"
                )

    def compare_sense_body(self, k: int, bodies: Mapping[str, str]) -> None:
        for key, text in bodies.items():
            got = self.senses.sense_body(self.index[key])
            if got != text:
                raise _Mismatch(
                    f"k={k} sense_body of {key}: {_first_difference(text, got)}"
                )

    def _condition(self, base, r: int, dr: Draws, text: str) -> None:
        """Set row ``r`` of ``dr`` to the random outcomes the recorded ``text`` shows
        (``base``: the same see with every detail kept and no noise)."""
        se, sim = self.senses, self.sim
        n = sim.n_players
        i = int(base.observers[r])
        gauss = bool(se.gaussian[i])
        p = se.params
        _, entries = parse_see(text)
        taken_p: set[int] = set()
        taken_f: set[int] = set()

        def sd_flag(j):
            return (
                base.flag_dist_true[r, j] * p.land_dist_noise_rate
                + base.flag_focus_dist[r, j] * p.land_focus_dist_noise_rate
            )

        def sd_mov(d, f):
            return d * p.dist_noise_rate + f * p.focus_dist_noise_rate

        def gz(rec: str, d: float, sd: float) -> float:
            z = (float(rec) - d) / sd if sd > 0 else 0.0
            self.stats.gauss_z.append(z)
            return z

        def band(prob: float, kept: bool) -> float:
            if 0.0 < prob < 1.0:
                self.stats.drop_p.append(prob)
                self.stats.dropped.append(not kept)
            return 1.0 if kept else 0.0

        for name, toks in entries:
            head = name.split()
            if head[0] in ("f", "g"):
                j = LANDMARK_NAMES.index(name)
                if gauss:
                    dr.z_flag[r, j] = gz(toks[0], base.flag_dist_true[r, j], sd_flag(j))
                dr.u_flag[r, j] = band(
                    self._prob_flag(base, r, j, dr, gauss), len(toks) >= 4
                )
            elif head[0] in ("F", "G"):
                cands = [
                    j
                    for j in range(N_LANDMARKS)
                    if base.flag_close[r, j]
                    and bool(IS_GOAL[j]) == (head[0] == "G")
                    and j not in taken_f
                ]
                close_flag = _closest(
                    cands,
                    int(toks[1]),
                    float(toks[0]),
                    base.flag_dir[r],
                    base.flag_dist_true[r],
                )
                if close_flag is None:
                    continue
                j = close_flag
                taken_f.add(j)
                if gauss:
                    dr.z_flag[r, j] = gz(toks[0], base.flag_dist_true[r, j], sd_flag(j))
            elif head[0] in ("b", "B"):
                if gauss:
                    dr.z_ball[r] = gz(
                        toks[0],
                        base.ball_dist_true[r],
                        sd_mov(base.ball_dist_true[r], base.ball_focus_dist[r]),
                    )
                if head[0] == "b":
                    dist = base.ball_dist[r] if not gauss else float(toks[0])
                    prob = (dist - p.ball_vel_far_length) / (
                        p.ball_vel_too_far_length - p.ball_vel_far_length
                    )
                    dr.u_ball[r] = band(prob, len(toks) >= 4)
            elif head[0] in ("p", "P"):
                team = head[1] if len(head) > 1 else None
                if team is not None and head[0] == "p" and len(head) >= 3:
                    j = sim.index(team.strip('"'), int(head[2]))
                    named = True
                else:
                    named = False
                    cands = [
                        j
                        for j in range(n)
                        if j not in taken_p
                        and (
                            base.pl_close[r, j]
                            if head[0] == "P"
                            else base.pl_seen[r, j]
                        )
                        and (team is None or se._names[j] == team)
                    ]
                    close_player = _closest(
                        cands,
                        int(toks[1]),
                        float(toks[0]),
                        base.pl_dir[r],
                        base.pl_dist_true[r],
                    )
                    if close_player is None:
                        continue
                    j = close_player
                taken_p.add(j)
                d, f = base.pl_dist_true[r, j], base.pl_focus_dist[r, j]
                if gauss:
                    dr.z_player[r, j] = gz(toks[0], d, sd_mov(d, f))
                if head[0] == "P":
                    continue
                dist = base.pl_dist[r, j] if not gauss else float(toks[0])
                prob = (dist - p.unum_far_length) / (
                    p.unum_too_far_length - p.unum_far_length
                )
                dr.u_player[r, j] = band(prob, named)
                if base.pl_pointing[r, j]:
                    pt = 6 if named else 2
                    if len(toks) > pt and _num(toks[pt]):
                        mean, sigma = (
                            base.pl_point_mean[r, j],
                            base.pl_point_sigma[r, j],
                        )
                        res = float(
                            normalize_angle(np.array(float(toks[pt]) * DEG2RAD - mean))
                        )
                        sig_eff = math.sqrt(sigma**2 + (0.5 * DEG2RAD) ** 2)
                        self.stats.point_z.append(res / sig_eff)
                        dr.z_point[r, j] = res / sigma

    def _prob_flag(self, base, r: int, j: int, dr: Draws, gauss: bool) -> float:
        p = self.senses.params
        if gauss:
            d = base.flag_dist_true[r, j]
            sd = (
                d * p.land_dist_noise_rate
                + base.flag_focus_dist[r, j] * p.land_focus_dist_noise_rate
            )
            dist = max(0.0, d + dr.z_flag[r, j] * sd)
        else:
            dist = base.flag_dist[r, j]
        return (dist - p.flag_chg_far_length) / (
            p.flag_chg_too_far_length - p.flag_chg_far_length
        )

    def compare_state(self, state: Mapping[str, Any]) -> None:
        """The simulated state against the trainer's (6 significant digits)."""
        sim = self.sim
        k = state["k"]
        if abs(sim.pos[0] - state["ball"][:2]).max() > 2e-3:
            raise _Mismatch(
                f"k={k}: ball at {sim.pos[0]}, recorded {state['ball'][:2]}"
            )
        for key, pl in state.get("players", {}).items():
            i = self.index[key]
            if abs(sim.pos[1 + i] - pl["pos"]).max() > 2e-3:
                raise _Mismatch(
                    f"k={k}: {key} at {sim.pos[1 + i]}, recorded {pl['pos']}"
                )
        if "time" in state and int(state["time"]) != sim.time:
            raise _Mismatch(f"k={k}: time {sim.time}, recorded {state['time']}")

    # -- the whole scenario --------------------------------------------------------------
    def run(self) -> int:
        """Replay and compare; returns the number of cycles compared."""
        sc = self.sc
        self.setup()
        states = {s["k"]: s for s in sc["states"]}
        samples = {s["k"]: s for s in sc.get("samples", ())}
        commands = {c["k"]: c for c in sc.get("commands", ()) if c["k"] >= 0}
        n_steps = int(sc["n_steps"])
        for k in range(n_steps + 1):
            if k > 0:
                self._players(commands.get(k - 1, {}).get("players", {}))
                self.senses.step()
            if k in states:
                self.compare_state(states[k])
                self.compare_sense_body(k, states[k].get("sense_body", {}))
            if sc.get("static"):
                if k in samples:
                    self.compare_see(k, samples[k]["see"])
            elif k in states:
                self.compare_see(k, states[k].get("see", {}))
        return n_steps + 1


def _search(field: str, sense_body: str, key: str) -> re.Match[str]:
    """The ``field`` part of a recorded sense_body message (a clear error if missing)."""
    m = _SB_RE[field].search(sense_body)
    if m is None:
        raise _Mismatch(f"state 0 sense_body of {key} has no ({field} ...)")
    return m


def _closest(
    cands: list[int], direction: int, dist: float, dirs: np.ndarray, dists: np.ndarray
) -> int | None:
    best = [j for j in cands if int(dirs[j]) == direction] or cands
    if not best:
        return None
    return min(best, key=lambda j: abs(float(dists[j]) - dist))


def _first_difference(expected: str, got: str) -> str:
    a, b = parse_see(expected)[1] if expected.startswith("(see") else None, None
    if a is not None and got.startswith("(see"):
        b = parse_see(got)[1]
        for x, y in zip(a, b):
            if x != y:
                return f"expected (({x[0]}) {' '.join(x[1])}), got (({y[0]}) {' '.join(y[1])})"
        if len(a) != len(b):
            extra = a[len(b) :] or b[len(a) :]
            which = "missing" if len(a) > len(b) else "extra"
            return f"{which} object (({extra[0][0]}) {' '.join(extra[0][1])})"
    k = next(
        (n for n, (x, y) in enumerate(zip(expected, got)) if x != y),
        min(len(expected), len(got)),
    )
    return f"expected ...{expected[max(0, k - 30) : k + 40]!r}, got ...{got[max(0, k - 30) : k + 40]!r}"


def replay_see_scenario(
    recording: Mapping[str, Any], scenario: Mapping[str, Any], file: str = ""
) -> ScenarioResult:
    """Replay one see scenario; the result says whether it matched and, if not, why."""
    replay = SeeReplay(recording, scenario)
    result = ScenarioResult(file, scenario["name"], False, 0, False)
    try:
        result.cycles = replay.run()
    except _Mismatch as exc:
        result.reason = str(exc)
        return result
    why = replay.stats.check()
    if why:
        result.reason = f"random parts: {why}"
        return result
    result.matched = True
    return result


def replay_see_recording(
    recording: Mapping[str, Any], file: str = ""
) -> list[ScenarioResult]:
    """Every scenario of a schema-2 see recording."""
    if recording.get("schema") != SCHEMA:
        raise ValueError(
            f"{file}: schema is {recording.get('schema')!r}, expected {SCHEMA!r}"
        )
    if recording.get("family") != "see":
        raise ValueError(
            f"{file}: family {recording.get('family')!r} has no replay here (only 'see')"
        )
    return [replay_see_scenario(recording, sc, file) for sc in recording["scenarios"]]


def replay_see_file(path: str | Path) -> list[ScenarioResult] | None:
    """The results of every scenario of a see recording; None if ``path`` is not one
    (``soccer conformance`` then treats it as a schema-1 trajectory file)."""
    path = Path(path)
    opener = gzip.open if path.suffix == ".gz" else open
    try:
        with opener(path, "rt", encoding="utf-8") as fh:
            data = json.load(fh)
    except (OSError, EOFError, zlib.error, ValueError):
        return None  # let the schema-1 loader report what is wrong with it
    if (
        not isinstance(data, dict)
        or data.get("schema") != SCHEMA
        or data.get("family") != "see"
    ):
        return None
    return replay_see_recording(data, path.name)


__all__ = [
    "SCHEMA",
    "RandomStats",
    "SeeReplay",
    "parse_see",
    "replay_see_file",
    "replay_see_recording",
    "replay_see_scenario",
]
