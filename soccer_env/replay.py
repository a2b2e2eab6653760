"""Read rcssserver game logs (``.rcg``, ``.rcg.gz``) and step a simulator through them.

Text formats read:

* **ULG6** (rcssserver 17–19, monitor serializer v5): shows with ``(fp dist dir)``,
  ``(s stamina effort recovery capacity)`` and 12 counters — what :mod:`soccer_env.rcg`
  writes and what tournament servers write by default;
* **ULG5** (monitor serializer v4: stamina capacity, no focus point, 11 counters) and
  **ULG4** (serializer v3: no capacity) — the same s-expressions with those fields left
  out, read from the serializer source (``src/serializermonitor.cpp``); the parser takes
  each optional group by its tag, so the three differ only in what is absent.

ULG1–3 are binary formats and are refused with a clear error, as are JSON logs
(``game_log_version -1``).

Records: ``(server_param …)``, ``(player_param …)``, ``(player_type …)``, ``(playmode T
mode)``, ``(team T l r sl sr [pen…])``, ``(show T …)`` and ``(msg T board "text")``;
``team_graphic_l/r`` and ``draw`` records are skipped. Anything else, or a record that does
not parse, raises ``ValueError("FILE:LINE: what is wrong")``.

Usage::

    log = ReplayLog("match.rcg.gz")
    for sim in log:                 # one Simulator, updated to each (show …) in turn
        print(log.frame.time, log.frame.mode, log.frame.score, sim.ball_pos)

Command line (``soccer replay``)::

    soccer replay FILE.rcg[.gz] [--video out.mp4|out.gif] [--html out.html] [--fps 10]
"""

from __future__ import annotations

import argparse
import gzip
import math
import re
import sys
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from soccer_env.commands import PLAY_MODES
from soccer_env.params import ServerParams
from soccer_env.play_modes import (
    BEFORE_KICK_OFF,
    PLAY_ON,
)
from soccer_env.simulator import LEFT, Simulator

GOALIE_BIT = 0x8
_TOKEN = re.compile(r'\(|\)|"[^"]*"|[^\s()"]+')
_SKIPPED = frozenset({"team_graphic_l", "team_graphic_r", "team_graphic", "draw"})
_NUM = r"([^ ()]+)"  # float() checks it
_FAST_BALL = re.compile(r"\(show (\d+) \(\(b\) " + " ".join([_NUM] * 4) + r"\)")
_FAST_PLAYER = re.compile(
    r" \(\((l|r) (\d+)\) (\d+) (0x[0-9a-fA-F]+|\d+) "
    + " ".join([_NUM] * 6)
    + r"(?: "
    + _NUM
    + " "
    + _NUM
    + r")? \(v ([hl]) "
    + _NUM
    + r"\)"
    + r"(?: \(fp "
    + _NUM
    + " "
    + _NUM
    + r"\))? \(s ([^()]*)\)(?: \(f ([lr]) (\d+)\))?"
    + r" \(c ([\d ]*)\)\)"
)


@dataclass
class PlayerShow:
    """One player's entry of a ``(show …)`` record."""

    side: str
    unum: int
    type: int
    state: int
    pos: tuple[float, float]
    vel: tuple[float, float]
    body: float  # degrees, global frame
    neck: float  # degrees, relative to the body
    view: tuple[str, float] = ("h", 90.0)
    stamina: tuple[float, ...] = ()
    counts: tuple[int, ...] = ()
    point: tuple[float, float] | None = None
    focus_point: tuple[float, float] | None = None
    focus: tuple[str, int] | None = None

    @property
    def enabled(self) -> bool:
        return self.state != 0

    @property
    def goalie(self) -> bool:
        return bool(self.state & GOALIE_BIT)


@dataclass
class Frame:
    """One ``(show …)`` record with the play mode and team record in force."""

    time: int
    mode: str
    score: tuple[int, int]
    ball: tuple[float, float, float, float]
    players: dict[tuple[str, int], PlayerShow] = field(default_factory=dict)
    line: int = 0


# ----------------------------------------------------------------------------- parsing
def _tokens(text: str, where: str) -> list[Any]:
    """Parse one s-expression into nested lists of atoms (strings)."""
    stack: list[list[Any]] = [[]]
    for m in _TOKEN.finditer(text):
        tok = m.group()
        if tok == "(":
            stack.append([])
        elif tok == ")":
            if len(stack) == 1:
                raise ValueError(f"{where}: unbalanced ')' at column {m.start() + 1}")
            done = stack.pop()
            stack[-1].append(done)
        else:
            stack[-1].append(tok)
    if len(stack) != 1:
        raise ValueError(f"{where}: {len(stack) - 1} unclosed '('")
    if len(stack[0]) != 1 or not isinstance(stack[0][0], list) or not stack[0][0]:
        raise ValueError(f"{where}: expected one (record ...), got {text[:60]!r}")
    return stack[0][0]


def _num(tok: Any, where: str, what: str) -> float:
    try:
        v = float(tok)
    except (TypeError, ValueError):
        raise ValueError(f"{where}: {what} is not a number: {tok!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{where}: {what} is not finite: {tok!r}")
    return v


def _int(tok: Any, where: str, what: str) -> int:
    try:
        return int(tok, 0) if isinstance(tok, str) else int(tok)
    except (TypeError, ValueError):
        raise ValueError(f"{where}: {what} is not an integer: {tok!r}") from None


def _params(items: list[Any], where: str) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for it in items:
        if not isinstance(it, list) or len(it) != 2 or not isinstance(it[0], str):
            raise ValueError(f"{where}: expected (name value), got {it!r}")
        name, value = it
        if isinstance(value, str) and value.startswith('"'):
            out[name] = value[1:-1]
        else:
            try:
                out[name] = int(value)
            except ValueError:
                out[name] = _num(value, where, name)
    return out


def _player(entry: Any, where: str) -> PlayerShow:
    if not isinstance(entry, list) or len(entry) < 9 or not isinstance(entry[0], list):
        raise ValueError(
            f"{where}: a player entry must be ((side unum) type state x y vx vy body neck ...), got {str(entry)[:80]}"
        )
    head = entry[0]
    if len(head) != 2 or head[0] not in ("l", "r"):
        raise ValueError(f"{where}: bad player id {head!r}")
    side, unum = head[0], _int(head[1], where, "unum")
    if not 1 <= unum <= 11:
        raise ValueError(f"{where}: unum {unum} out of 1..11")
    tag = f"player {side} {unum}"
    ptype = _int(entry[1], where, f"{tag} type")
    state = _int(entry[2], where, f"{tag} state")
    x, y, vx, vy, body, neck = (_num(v, where, f"{tag} value") for v in entry[3:9])
    p = PlayerShow(side, unum, ptype, state, (x, y), (vx, vy), body, neck)
    rest = entry[9:]
    atoms = [t for t in rest if not isinstance(t, list)]
    if atoms:
        if len(atoms) != 2:
            raise ValueError(
                f"{where}: {tag}: expected the two pointing values, got {atoms!r}"
            )
        p.point = (
            _num(atoms[0], where, f"{tag} point"),
            _num(atoms[1], where, f"{tag} point"),
        )
    for grp in (t for t in rest if isinstance(t, list)):
        if not grp:
            raise ValueError(f"{where}: {tag}: empty group ()")
        key = grp[0]
        if key == "v":
            if len(grp) != 3:
                raise ValueError(f"{where}: {tag}: bad view {grp!r}")
            p.view = (grp[1], _num(grp[2], where, f"{tag} view width"))
        elif key == "fp":
            p.focus_point = (
                _num(grp[1], where, f"{tag} fp"),
                _num(grp[2], where, f"{tag} fp"),
            )
        elif key == "s":
            p.stamina = tuple(_num(v, where, f"{tag} stamina") for v in grp[1:])
            if len(p.stamina) not in (3, 4):
                raise ValueError(f"{where}: {tag}: (s ...) needs 3 or 4 values")
        elif key == "f":
            p.focus = (grp[1], _int(grp[2], where, f"{tag} focus unum"))
        elif key == "c":
            p.counts = tuple(_int(v, where, f"{tag} count") for v in grp[1:])
        else:
            raise ValueError(f"{where}: {tag}: unknown group ({key} ...)")
    return p


def _fast_show(text: str, mode: str, score: tuple[int, int], n: int) -> Frame | None:
    """A well-formed show line by regular expressions (None: leave it to the full parser,
    which also names what is wrong)."""
    try:
        return _fast_show_unchecked(text, mode, score, n)
    except ValueError:
        return None


def _fast_show_unchecked(
    text: str, mode: str, score: tuple[int, int], n: int
) -> Frame | None:
    low = text.lower()
    if "nan" in low or "inf" in low:  # float() takes them; the full parser refuses them
        return None
    m = _FAST_BALL.match(text)
    if m is None:
        return None
    bx, by, bvx, bvy = (float(v) for v in m.groups()[1:])
    frame = Frame(int(m.group(1)), mode, score, (bx, by, bvx, bvy), line=n)
    pos = m.end()
    for pm in _FAST_PLAYER.finditer(text, pos):
        if pm.start() != pos:
            return None
        g = pm.groups()
        p = PlayerShow(
            g[0],
            int(g[1]),
            int(g[2]),
            int(g[3], 0),
            (float(g[4]), float(g[5])),
            (float(g[6]), float(g[7])),
            float(g[8]),
            float(g[9]),
            (g[12], float(g[13])),
        )
        if g[10] is not None:
            p.point = (float(g[10]), float(g[11]))
        if g[14] is not None:
            p.focus_point = (float(g[14]), float(g[15]))
        p.stamina = tuple(float(v) for v in g[16].split())
        if g[17] is not None:
            p.focus = (g[17], int(g[18]))
        p.counts = tuple(int(v) for v in g[19].split())
        if not (1 <= p.unum <= 11 and len(p.stamina) in (3, 4)):
            return None
        frame.players[(p.side, p.unum)] = p
        pos = pm.end()
    if text[pos:] != ")":
        return None
    return frame


def _open(path: Path):
    with open(path, "rb") as fh:
        magic = fh.read(2)
    if magic == b"\x1f\x8b":
        return gzip.open(path, "rt", encoding="utf-8", errors="replace")
    return open(path, encoding="utf-8", errors="replace")


class ReplayLog:
    """A parsed game log; iterating it steps one :class:`Simulator` through the shows.

    Args:
        path: a ``.rcg`` or ``.rcg.gz`` file (gzip is recognised by its content).

    Attributes:
        version: the ULG version (4, 5 or 6).
        server_param, player_param: the header's values by name.
        player_types: the ``(player_type …)`` values, by id.
        team_names: (left, right) from the last team record.
        frames: every show, in order.
        frame: the frame of the simulator's current state while iterating.

    Raises:
        ValueError: ``FILE:LINE: …`` for the first malformed line.
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.server_param: dict[str, Any] = {}
        self.player_param: dict[str, Any] = {}
        self.player_types: dict[int, dict[str, Any]] = {}
        self.team_names: tuple[str, str] = ("null", "null")
        self.frames: list[Frame] = []
        self.messages: list[tuple[int, int, str]] = []
        self.frame: Frame | None = None
        self._parse()
        self._sim: Simulator | None = None

    def _parse(self) -> None:
        mode, score = BEFORE_KICK_OFF, (0, 0)
        with _open(self.path) as fh:
            first = fh.readline()
            head = first.strip()
            if first[:3] == "ULG" and head[3:].isdigit():
                self.version = int(head[3:])
            elif head.startswith("{") or head.startswith("["):
                raise ValueError(
                    f"{self.path}:1: a JSON game log (game_log_version -1) is not read; write ULG6"
                )
            else:
                raise ValueError(
                    f"{self.path}:1: not a text game log (expected ULG4/5/6, got {head[:20]!r})"
                )
            if self.version not in (4, 5, 6):
                raise ValueError(
                    f"{self.path}:1: ULG{self.version} is not read (only the text formats ULG4, ULG5, ULG6)"
                )
            for n, line in enumerate(fh, start=2):
                text = line.strip()
                if not text:
                    continue
                if text.startswith("(show "):
                    fast = _fast_show(text, mode, score, n)
                    if fast is not None:
                        self.frames.append(fast)
                        continue
                where = f"{self.path}:{n}"
                rec = _tokens(text, where)
                kind = rec[0]
                if kind == "show":
                    if len(rec) < 3:
                        raise ValueError(
                            f"{where}: (show T (ball) players...) is too short"
                        )
                    t = _int(rec[1], where, "time")
                    ball = rec[2]
                    if not (
                        isinstance(ball, list)
                        and ball
                        and ball[0] == ["b"]
                        and len(ball) == 5
                    ):
                        raise ValueError(
                            f"{where}: expected ((b) x y vx vy), got {str(ball)[:60]}"
                        )
                    bv = tuple(_num(v, where, "ball value") for v in ball[1:])
                    frame = Frame(t, mode, score, bv, line=n)  # type: ignore[arg-type]
                    for entry in rec[3:]:
                        p = _player(entry, where)
                        frame.players[(p.side, p.unum)] = p
                    self.frames.append(frame)
                elif kind == "playmode":
                    if len(rec) != 3 or rec[2] not in PLAY_MODES:
                        raise ValueError(
                            f"{where}: bad (playmode T mode): {text[:60]!r}"
                        )
                    _int(rec[1], where, "time")
                    mode = rec[2]
                elif kind == "team":
                    if len(rec) not in (6, 10):
                        raise ValueError(
                            f"{where}: bad (team T left right sl sr [pen ...]): {text[:60]!r}"
                        )
                    _int(rec[1], where, "time")
                    self.team_names = (str(rec[2]), str(rec[3]))
                    score = (_int(rec[4], where, "score"), _int(rec[5], where, "score"))
                elif kind == "server_param":
                    self.server_param = _params(rec[1:], where)
                elif kind == "player_param":
                    self.player_param = _params(rec[1:], where)
                elif kind == "player_type":
                    pt = _params(rec[1:], where)
                    if "id" not in pt:
                        raise ValueError(f"{where}: (player_type ...) without (id N)")
                    self.player_types[int(pt["id"])] = pt
                elif kind == "msg":
                    if len(rec) < 4:
                        raise ValueError(f'{where}: bad (msg T board "text")')
                    self.messages.append(
                        (
                            _int(rec[1], where, "time"),
                            _int(rec[2], where, "board"),
                            str(rec[3]).strip('"'),
                        )
                    )
                elif kind in _SKIPPED:
                    continue
                else:
                    raise ValueError(f"{where}: unknown record ({kind} ...)")
        if not self.frames:
            raise ValueError(f"{self.path}: no (show ...) records")

    # -- the simulator ---------------------------------------------------------------------
    def roster(self) -> tuple[int, int, tuple[int | None, int | None]]:
        """(n_left, n_right, goalies): the highest enabled unum per side and the goalies."""
        top = {"l": 0, "r": 0}
        goalies: dict[str, int | None] = {"l": None, "r": None}
        for f in self.frames:
            for (side, unum), p in f.players.items():
                if p.enabled:
                    top[side] = max(top[side], unum)
                    if p.goalie and goalies[side] is None:
                        goalies[side] = unum
        return top["l"], top["r"], (goalies["l"], goalies["r"])

    def params(self) -> ServerParams:
        """The log's server parameters (names the simulator does not model are ignored)."""
        pt0 = self.player_types.get(0)
        return (
            ServerParams.from_server_messages(self.server_param, pt0)
            if self.server_param
            else ServerParams()
        )

    def simulator(self) -> Simulator:
        """A simulator with the log's parameters, roster and team names (not yet set to a
        frame: see :meth:`apply`)."""
        if self._sim is None:
            n_left, n_right, goalies = self.roster()
            left, right = (
                n if n != "null" else d
                for n, d in zip(self.team_names, ("left", "right"), strict=True)
            )
            names = (left, right)
            self._sim = Simulator(
                self.params(),
                n_left=n_left,
                n_right=n_right,
                goalies=goalies,
                team_names=names,
                rng=0,
                play_mode=PLAY_ON,
            )
        return self._sim

    def apply(self, frame: Frame, sim: Simulator | None = None) -> Simulator:
        """Set the simulator's state to ``frame`` (positions, velocities, angles, stamina,
        play mode, clock) and return it."""
        sim = sim if sim is not None else self.simulator()
        bx, by, bvx, bvy = (float(v) for v in frame.ball[:4])
        sim.place_ball(bx, by, bvx, bvy)
        for i in range(sim.n_players):
            key = ("l" if sim.side[i] == LEFT else "r", int(sim.unum[i]))
            p = frame.players.get(key)
            if p is None:
                continue
            body, neck = math.radians(p.body), math.radians(p.neck)
            sim.restore_player(i, p.pos, p.vel, body, neck, tuple(p.stamina or ()))
        sim.set_play_mode(frame.mode)
        sim.set_time(frame.time)
        self.frame = frame
        return sim

    def __iter__(self) -> Iterator[Simulator]:
        sim = self.simulator()
        for frame in self.frames:
            yield self.apply(frame, sim)

    def __len__(self) -> int:
        return len(self.frames)

    @property
    def final_score(self) -> tuple[int, int]:
        return self.frames[-1].score


# ----------------------------------------------------------------------------- rendering
def write_video(
    log: ReplayLog, path: str | Path, *, fps: int = 10, width: int = 840
) -> int:
    """Render every show with :class:`soccer_env.render.Renderer` into a video; returns the
    number of frames."""
    from soccer_env.render import Renderer, VideoWriter

    renderer = Renderer(width=width)
    n = 0
    with VideoWriter(path, fps=fps) as video:
        for sim in log:
            frame = log.frame
            if frame is None:  # ReplayLog.apply sets it before each simulator it yields
                raise RuntimeError("the replay yielded a simulator without its frame")
            video.append(
                renderer.frame(sim, score=frame.score, team_names=log.team_names)
            )
            n += 1
    return n


def main(argv: list[str] | None = None) -> int:
    """``soccer replay``: read a game log; write a video and/or the browser viewer."""
    ap = argparse.ArgumentParser(
        prog="soccer replay", description=__doc__.splitlines()[0]
    )
    ap.add_argument("file", help="an rcssserver game log (.rcg or .rcg.gz, ULG4/5/6)")
    ap.add_argument("--video", default=None, help="write a video (.mp4 or .gif)")
    ap.add_argument(
        "--html", default=None, help="write the self-contained browser viewer"
    )
    ap.add_argument("--fps", type=int, default=10)
    ap.add_argument("--width", type=int, default=840, help="video width in pixels")
    args = ap.parse_args(argv)
    try:
        log = ReplayLog(args.file)
    except (OSError, ValueError) as e:
        print(f"soccer replay: {e}", file=sys.stderr)
        return 2
    first, last = log.frames[0], log.frames[-1]
    l, r = log.team_names
    print(
        f"{args.file}: ULG{log.version}, {l} {last.score[0]} - {last.score[1]} {r}, "
        f"{len(log)} shows, time {first.time}..{last.time}"
    )
    try:
        if args.html:
            from soccer_env.viewer import write_html

            out = write_html(args.html, log)
            print(f"html: {out}")
        if args.video:
            n = write_video(log, args.video, fps=args.fps, width=args.width)
            print(f"video: {args.video} ({n} frames)")
    except (OSError, ValueError) as e:
        print(f"soccer replay: {e}", file=sys.stderr)
        return 2
    return 0


__all__ = ["Frame", "PlayerShow", "ReplayLog", "main", "write_video"]


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
