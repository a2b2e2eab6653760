"""Game logs as rcssserver 19.0.0 writes them: ``.rcg`` (text format ULG6) and ``.rcl``.

A :class:`GameLog` watches one :class:`~soccer_env.simulator.Simulator` and writes what the
server's ``Logger`` writes (``src/logger.cpp``, ``InitSenderLoggerV6``,
``DispSenderLoggerV4`` and ``SerializerMonitorStdv5``; spec Addendum A10):

* ``ULG6``; the ``(server_param …)`` and ``(player_param …)`` lines; the 18
  ``(player_type …)`` lines (the types the server generates for these parameters,
  :mod:`soccer_env.hetero`);
* after every step, except in ``before_kick_off`` (and only once in ``time_over``):
  ``(playmode T mode)`` if the mode changed, ``(team T l r sl sr)`` if a name or score
  changed, and ``(show T ((b) x y vx vy) ((l 1) type state x y vx vy body neck (v h|l w)
  (fp d dir) (s stamina effort recovery capacity) (c kick dash turn catch move turn_neck
  change_view say tackle pointto attentionto change_focus)) …)`` for all 22 players (those
  the match does not field as the server shows unconnected ones: state 0 at
  (∓3·unum, −37)); positions and velocities ``Quantize(·, 1e-4)``, angles in degrees
  ``Quantize(·, 1e-3)`` (neck relative to the body), printed as C++ ``ostream`` prints
  doubles (``%g``); the state as ``0x…`` hexadecimal (``0`` when zero);
* at :meth:`GameLog.close`: ``(msg T 1 "(result YYYYmmddHHMM L_s-vs-R_s)")`` and the
  ``(team …)`` line once more.

The optional ``.rcl`` text log has one line per received command, ``T,S<TAB>Recv
TEAM_unum: (command)`` or ``Recv Coach: (command)`` for the trainer, and ``T,S<TAB>(referee
message)`` for the referee's messages (S: the stoppage-time counter).

What the simulator does not model is written as a server with v19 clients would write it:
view ``(v h 120)`` (synch_see normal view; ``(v h 90)`` for unconnected players), focus
``(fp 0 0)``, and zero say/change_view/pointto/attentionto/change_focus counts. State bits:
stand, goalie, kick, kick_fault, catch, catch_fault, tackle, tackle_fault (the commands of
the last think phase) and ball_collide / player_collide / post_collide (the step's
collisions); the referee's private bits (back pass, free-kick fault, cards, foul charged)
are not written.

The log hooks into the simulator by wrapping its ``command``, ``act``, ``trainer`` and
``step`` methods on that one instance (:meth:`GameLog.detach` restores them). A path
ending in ``.gz`` is written gzip-compressed, as tournament logs are shipped.

Usage::

    log = GameLog("match.rcg", sim, rcl="match.rcl")
    ... sim.command(i, "(dash 100)"); sim.step() ...
    log.close()
"""

from __future__ import annotations

import gzip
import io
import re
import time as _time
from collections.abc import Callable, Mapping, Sequence
from importlib import resources
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from soccer_env import commands
from soccer_env import hetero
from soccer_env.geometry import RAD2DEG
from soccer_env.params import ServerParams
from soccer_env.play_modes import (
    BEFORE_KICK_OFF,
    TIME_OVER,
)
from soccer_env.simulator import CATCH, DASH, KICK, LEFT, MOVE, TACKLE, TURN, Simulator

HEADER = "ULG6"
PREC = 0.0001  # SerializerMonitorStdv3::PREC
DPREC = 0.001  # SerializerMonitorStdv3::DPREC
PLAYERS_PER_SIDE = 11
VIEW_WIDTH_CONNECTED = 120.0  # a v19 client's normal view in synch_see mode (game.rcg)

# Player::state() bits (src/types.h)
DISABLE, STAND, KICK_BIT, KICK_FAULT, GOALIE, CATCH_BIT, CATCH_FAULT = (
    0x0,
    0x1,
    0x2,
    0x4,
    0x8,
    0x10,
    0x20,
)
BALL_TO_PLAYER, PLAYER_TO_BALL, DISCARD, LOST = 0x40, 0x80, 0x100, 0x200
BALL_COLLIDE, PLAYER_COLLIDE, TACKLE_BIT, TACKLE_FAULT = 0x400, 0x800, 0x1000, 0x2000
BACK_PASS_L, BACK_PASS_R, FREE_KICK_FAULT_L, FREE_KICK_FAULT_R = (
    0x4000,
    0x8000,
    0x10000,
    0x20000,
)
POST_COLLIDE, FOUL_CHARGED, YELLOW_CARD, RED_CARD = 0x40000, 0x80000, 0x100000, 0x200000

#: order of the ``(c …)`` counters (SerializerMonitorStdv5::serializePlayerCounts)
COUNTERS = (
    "kick",
    "dash",
    "turn",
    "catch",
    "move",
    "turn_neck",
    "change_view",
    "say",
    "tackle",
    "pointto",
    "attentionto",
    "change_focus",
)
_COUNTER = {name: i for i, name in enumerate(COUNTERS)}
_KIND_COUNTER = {
    DASH: "dash",
    TURN: "turn",
    KICK: "kick",
    TACKLE: "tackle",
    CATCH: "catch",
    MOVE: "move",
}
_TYPED_COUNTER = {
    commands.Dash: "dash",
    commands.LegDash: "dash",
    commands.Turn: "turn",
    commands.Kick: "kick",
    commands.Tackle: "tackle",
    commands.Catch: "catch",
    commands.Move: "move",
    commands.TurnNeck: "turn_neck",
}
_PARAM_RE = re.compile(r'\((\S+) ("[^"]*"|[^()]*)\)')


# ----------------------------------------------------------------------------- numbers
def fmt(value: float) -> str:
    """A double as ``std::ostream`` prints it by default (``%g``, 6 significant digits)."""
    return "%g" % value


def quantize(value: float, q: float) -> float:
    """rcssserver's ``Quantize``: ``rint(v / q) * q`` (ties to even, sign kept)."""
    return float(np.rint(value / q)) * q


def _q(values: np.ndarray, q: float) -> list[str]:
    return [
        "%g" % v
        for v in (np.rint(np.asarray(values, dtype=np.float64) / q) * q).tolist()
    ]


def _rad2deg(a: np.ndarray) -> np.ndarray:
    return np.asarray(a, dtype=np.float64) * RAD2DEG  # Rad2Deg: a * RAD2DEG (utility.h)


# ----------------------------------------------------------------------------- header
def _template() -> tuple[list[tuple[str, str]], list[tuple[str, str]]]:
    """The (name, printed value) pairs of the server_param and player_param lines that an
    rcssserver 19.0.0 wrote into a game log (synch mode, referee on, logging on)."""
    text = (
        resources.files("soccer_env")
        .joinpath("data/rcss19_game_log_params.txt")
        .read_text()
    )
    lines = [ln for ln in text.splitlines() if ln.strip()]
    out = []
    for head, line in zip(("(server_param ", "(player_param "), lines, strict=True):
        if not line.startswith(head):
            raise ValueError(
                f"soccer_env/data/rcss19_game_log_params.txt: expected {head!r}"
            )
        out.append(_PARAM_RE.findall(line[len(head) : -1]))
    return out[0], out[1]


def _printed(value: Any) -> str:
    """A parameter value as the server prints it in ``(server_param …)``."""
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return fmt(float(value))


def _value(text: str) -> Any:
    if text.startswith('"'):
        return text[1:-1]
    try:
        return int(text)
    except ValueError:
        return float(text)


def header_lines(
    params: ServerParams | None = None,
    *,
    server_param: Mapping[str, Any] | None = None,
    player_param: Mapping[str, Any] | None = None,
    player_types: Sequence[Mapping[str, Any]] | None = None,
) -> list[str]:
    """The ``ULG6`` header, ``server_param``, ``player_param`` and ``player_type`` lines.

    Args:
        params: the match's parameters; every ServerParams field the server also has is
            written with this value.
        server_param, player_param: further values by name (the server's message values,
            e.g. a recording's ``server_param``); they win over ``params``.
        player_types: the types to write; default: those the server generates for these
            parameters (:func:`soccer_env.hetero.generate_player_types`).
    """
    params = params if params is not None else ServerParams()
    sp_items, pp_items = _template()
    ours = params.to_dict()
    sp_over = {k: v for k, v in ours.items() if k in dict(sp_items)}
    sp_over.update(server_param or {})
    pp_over: dict[str, Any] = {"random_seed": 1}
    pp_over.update(player_param or {})
    lines = [HEADER]
    sp_vals: dict[str, Any] = {}
    parts = []
    for name, text in sp_items:
        printed = _printed(sp_over[name]) if name in sp_over else text
        sp_vals[name] = _value(printed)
        parts.append(f"({name} {printed})")
    lines.append("(server_param " + "".join(parts) + ")")
    pp_vals: dict[str, Any] = {}
    parts = []
    for name, text in pp_items:
        printed = _printed(pp_over[name]) if name in pp_over else text
        pp_vals[name] = _value(printed)
        parts.append(f"({name} {printed})")
    lines.append("(player_param " + "".join(parts) + ")")
    if player_types is None:
        player_types = hetero.generate_player_types(sp_vals, pp_vals)
    lines.extend(hetero.format_player_type(t) for t in player_types)
    return lines


# ----------------------------------------------------------------------------- the log
def _open_text(path: Path) -> TextIO:
    if path.suffix == ".gz":
        return io.TextIOWrapper(gzip.open(path, "wb"), encoding="utf-8", newline="\n")
    return open(path, "w", encoding="utf-8", newline="\n")


class GameLog:
    """Writes one simulator's match as an rcssserver ``.rcg`` (and optionally ``.rcl``).

    Args:
        path: the ``.rcg`` file (``.rcg.gz``: gzip-compressed). An existing file is an
            error unless ``overwrite``.
        sim: the match; its ``command``/``act``/``trainer``/``step`` are wrapped.
        rcl: a ``.rcl`` text log path, ``True`` for the rcg's name with ``.rcl``, or None.
        team_names: the names written (default: ``sim.team_names``). Server team names
            have no spaces or parentheses.
        score: a callable giving (left, right) goals (default: the referee's score, else
            0–0).
        server_param, player_param, player_types: see :func:`header_lines` (default
            types: the simulator's ``player_types`` table when it has one).
        player_type_ids: the type id of each simulator player (default: the simulator's
            ``player_type`` array when it has one, else 0 for all).
        overwrite: allow replacing an existing file.

    Raises:
        ValueError: the file exists, or a team name is not a server team name.
    """

    def __init__(
        self,
        path: str | Path,
        sim: Simulator,
        *,
        rcl: str | Path | bool | None = None,
        team_names: tuple[str, str] | None = None,
        score: Callable[[], tuple[int, int]] | None = None,
        server_param: Mapping[str, Any] | None = None,
        player_param: Mapping[str, Any] | None = None,
        player_types: Sequence[Mapping[str, Any]] | None = None,
        player_type_ids: Sequence[int] | None = None,
        overwrite: bool = False,
    ) -> None:
        self.path = Path(path)
        if rcl is True:
            name = self.path.name
            for suffix in (".rcg.gz", ".rcg"):
                if name.endswith(suffix):
                    name = name[: -len(suffix)]
                    break
            rcl = self.path.with_name(
                name + (".rcl.gz" if self.path.suffix == ".gz" else ".rcl")
            )
        self.rcl_path = Path(rcl) if rcl else None
        for p in (self.path, self.rcl_path):
            if p is not None and p.exists() and not overwrite:
                raise ValueError(f"{p} exists; choose another name or delete it first")
        names = tuple(team_names) if team_names is not None else tuple(sim.team_names)
        for nm in names:
            if not nm or any(ch.isspace() or ch in '()"' for ch in nm):
                raise ValueError(
                    f"team name {nm!r}: a server team name has no spaces, quotes or parentheses"
                )
        self.team_names = names
        self.sim = sim
        self._score = score
        n = sim.n_players
        if (
            player_type_ids is None
        ):  # the simulator's own, read at every show, else type 0
            player_type_ids = getattr(sim, "player_type", None)
            self._live_ids = player_type_ids is not None
        else:
            self._live_ids = False
        ids = list(player_type_ids) if player_type_ids is not None else [0] * n
        if len(ids) != n:
            raise ValueError(f"player_type_ids has {len(ids)} entries for {n} players")
        self.type_ids = np.asarray(ids, dtype=np.int64)
        if player_types is None:
            player_types = getattr(sim, "player_types", None)
        self.counts = np.zeros((n, len(COUNTERS)), dtype=np.int64)
        self.flags = np.zeros(n, dtype=np.int64)  # command bits of this think phase
        self._last_mode: str | None = None
        self._last_team: tuple | None = None
        self._time_over_written = False
        self._in_text = (
            False  # inside command(str): typed sub-commands are not logged again
        )
        self._in_typed = False  # inside a typed command: act() does not count again
        self._ref_seen = 0
        self.closed = False
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._fh = _open_text(self.path)
        self._rcl = _open_text(self.rcl_path) if self.rcl_path else None
        for line in header_lines(
            sim.params,
            server_param=server_param,
            player_param=player_param,
            player_types=player_types,
        ):
            self._fh.write(line + "\n")
        self._unconnected = self._unconnected_players()
        self._template: tuple[str, list[int]] | None = None
        self._wrap()

    # -- hooks ---------------------------------------------------------------------------
    def _wrap(self) -> None:
        sim = self.sim
        self._orig = {
            name: getattr(sim, name) for name in ("command", "act", "trainer", "step")
        }
        # instance attributes shadow the methods (detach pops them); mypy forbids that
        sim.command = self._command  # type: ignore[method-assign]  # hook, see above
        sim.act = self._act  # type: ignore[method-assign]  # hook
        sim.trainer = self._trainer  # type: ignore[method-assign]  # hook
        sim.step = self._step  # type: ignore[method-assign]  # hook

    def detach(self) -> None:
        """Restore the simulator's own methods."""
        for name in ("command", "act", "trainer", "step"):
            self.sim.__dict__.pop(name, None)

    def _command(self, player: int, cmd: Any) -> None:
        sim = self.sim
        if isinstance(cmd, str):
            self._rcl_line(f"Recv {self._client(player)}: {cmd.strip()}")
            self._in_text = True
            try:
                self._orig["command"](player, cmd)
            finally:
                self._in_text = False
            return
        if not self._in_text:
            self._rcl_line(
                f"Recv {self._client(player)}: {commands.format_command(cmd)}"
            )
        done, neck = bool(sim.command_done[player]), bool(sim.turn_neck_done[player])
        legs = sim.leg_on[player].copy()
        self._in_typed = True
        try:
            self._orig["command"](player, cmd)
        finally:
            self._in_typed = False
        name = _TYPED_COUNTER.get(type(cmd))
        if name == "turn_neck":
            if not neck and sim.turn_neck_done[player]:
                self.counts[player, _COUNTER[name]] += 1
        elif name == "dash" and isinstance(cmd, commands.LegDash):
            if (sim.leg_on[player] & ~legs).any():
                self.counts[player, _COUNTER[name]] += 1
        elif name is not None and not done and sim.command_done[player]:
            self._count(player, name)
        self._referee_lines()

    def _act(self, kind: np.ndarray, arg0: np.ndarray, arg1: np.ndarray) -> None:
        sim = self.sim
        if self._in_typed:
            self._orig["act"](kind, arg0, arg1)
            return
        before = sim.command_done.copy()
        self._orig["act"](kind, arg0, arg1)
        kind = np.asarray(kind)
        for i in np.flatnonzero(sim.command_done & ~before):
            name = _KIND_COUNTER.get(int(kind[i]))
            if name is None:
                continue
            if self._rcl is not None:
                self._rcl_line(
                    f"Recv {self._client(int(i))}: {_act_text(int(kind[i]), float(arg0[i]), float(arg1[i]))}"
                )
            self._count(int(i), name)
        self._referee_lines()

    def _count(self, i: int, name: str) -> None:
        sim = self.sim
        self.counts[i, _COUNTER[name]] += 1
        if name == "kick":
            state = int(sim._kick_state[i])
            if state == 1:
                self.flags[i] |= KICK_BIT
            elif state == -1:
                self.flags[i] |= KICK_FAULT
        elif name == "tackle":
            self.flags[i] |= TACKLE_BIT
            if i not in sim.kicked_by:
                self.flags[i] |= TACKLE_FAULT
        elif name == "catch":
            self.flags[i] |= CATCH_BIT if sim.ball_holder == i else CATCH_FAULT

    def _trainer(self, cmd: Any) -> None:
        if isinstance(cmd, str) or not self._in_text:
            text = cmd.strip() if isinstance(cmd, str) else commands.format_command(cmd)
            self._rcl_line(f"Recv Coach: {text}")
        outer = not self._in_text
        self._in_text = self._in_text or isinstance(cmd, str)
        try:
            self._orig["trainer"](cmd)
        finally:
            if outer:
                self._in_text = False
        self._referee_lines()

    def _step(self) -> None:
        self._orig["step"]()
        self._referee_lines()
        self.write_step()
        self.flags[:] = 0

    # -- records -------------------------------------------------------------------------
    def _client(self, i: int) -> str:
        sim = self.sim
        side = 0 if sim.side[i] == LEFT else 1
        return f"{self.team_names[side]}_{int(sim.unum[i])}"

    def _rcl_line(self, text: str) -> None:
        if self._rcl is not None:
            self._rcl.write(f"{self.sim.time},{self.sim.stoppage}\t{text}\n")

    def _referee_lines(self) -> None:
        ref = self.sim.referee
        msgs = getattr(ref, "messages", None)
        if msgs is None:
            return
        for _, msg in msgs[self._ref_seen :]:
            self._rcl_line(f"(referee {msg})")
        self._ref_seen = len(msgs)

    def score(self) -> tuple[int, int]:
        """The current (left, right) goals."""
        if self._score is not None:
            s = self._score()
            return int(s[0]), int(s[1])
        ref = self.sim.referee
        if ref is not None and hasattr(ref, "score"):
            return int(ref.score[0]), int(ref.score[1])
        return 0, 0

    def _team_line(self, t: int) -> str:
        sl, sr = self.score()
        return f"(team {t} {self.team_names[0]} {self.team_names[1]} {sl} {sr})"

    def write_step(self) -> None:
        """Write the records of the step just simulated (``Logger::writeGameLog``)."""
        sim = self.sim
        mode = sim.play_mode
        if mode == BEFORE_KICK_OFF:
            return
        if mode == TIME_OVER:
            if self._time_over_written:
                return
            self._time_over_written = True
        t = int(sim.time)
        if mode != self._last_mode:
            self._fh.write(f"(playmode {t} {mode})\n")
            self._last_mode = mode
        team = (self.team_names, self.score())
        if team != self._last_team:
            self._fh.write(self._team_line(t) + "\n")
            self._last_team = team
        self._fh.write(self.show_line() + "\n")

    def state_bits(self) -> np.ndarray:
        """Player::state() of every simulator player for the step just simulated."""
        sim = self.sim
        bits = np.full(sim.n_players, STAND, dtype=np.int64) | self.flags
        bits[sim.goalie] |= GOALIE
        hit = np.flatnonzero(sim.collided[1:])
        if hit.size:
            if sim.collided[0]:
                d = np.hypot(*(sim.pos[1 + hit] - sim.pos[0]).T)
                near = d <= sim.psize[hit] + sim.params.ball_size + 1e-6
            else:
                near = np.zeros(hit.size, dtype=bool)
            bits[hit[near]] |= BALL_COLLIDE
            bits[hit[~near]] |= PLAYER_COLLIDE
        bits[np.flatnonzero(sim.post_collided[1:])] |= POST_COLLIDE
        return bits

    def _show_template(self) -> tuple[str, list[int]]:
        """The ``%``-template of a show's players (unconnected ones filled in) and the
        simulator index of each fielded player in the template's order."""
        sim = self.sim
        vw = fmt(quantize(VIEW_WIDTH_CONNECTED, DPREC))
        index = {
            (int(s), int(u)): i
            for i, (s, u) in enumerate(zip(sim.side, sim.unum, strict=True))
        }
        parts, order = [], []
        for side, letter in ((LEFT, "l"), (-LEFT, "r")):
            for unum in range(1, PLAYERS_PER_SIDE + 1):
                i = index.get((side, unum))
                if i is None:
                    parts.append(self._unconnected[(letter, unum)].replace("%", "%%"))
                    continue
                order.append(i)
                parts.append(
                    f" (({letter} {unum}) %d %s %g %g %g %g %g %g (v h {vw}) (fp 0 0) "
                    "(s %g %g %g %g) (c %s))"
                )
        return "".join(parts), order

    def show_line(self) -> str:
        """The ``(show T …)`` record of the current state."""
        sim = self.sim
        if self._template is None:
            self._template = self._show_template()
        template, order = self._template
        ball = _q(np.concatenate((sim.pos[0], sim.vel[0])), PREC)
        q = np.empty((sim.n_players, 10))
        q[:, 0:2] = sim.pos[1:]
        q[:, 2:4] = sim.vel[1:]
        q[:, 0:4] = np.rint(q[:, 0:4] / PREC) * PREC
        q[:, 4] = np.rint(_rad2deg(sim.body_c) / DPREC) * DPREC
        q[:, 5] = np.rint(_rad2deg(sim.neck_c) / DPREC) * DPREC
        q[:, 6], q[:, 7], q[:, 8], q[:, 9] = (
            sim.stamina,
            sim.effort,
            sim.recovery,
            sim.capacity,
        )
        rows = q.tolist()
        bits = self.state_bits().tolist()
        types = (sim.player_type if self._live_ids else self.type_ids).tolist()
        values: list[Any] = []
        for i in order:
            b = bits[i]
            values.append(int(types[i]))
            values.append(f"{b:#x}" if b else "0")
            values.extend(rows[i])
            values.append(" ".join(map(str, self.counts[i].tolist())))
        return (
            f"(show {int(sim.time)} ((b) {' '.join(ball)})"
            + template % tuple(values)
            + ")"
        )

    def _unconnected_players(self) -> dict[tuple[str, int], str]:
        """The show entries of players the match does not field (the server's disabled
        players wait at (∓3·unum, −37) with fresh stamina)."""
        p = self.sim.params
        s = f"(s {fmt(p.stamina_max)} {fmt(p.effort_init)} {fmt(p.recover_init)} {fmt(p.stamina_capacity)})"
        vw = fmt(quantize(p.visible_angle, DPREC))
        out = {}
        for letter, sign in (("l", -1.0), ("r", 1.0)):
            for unum in range(1, PLAYERS_PER_SIDE + 1):
                x = fmt(quantize(sign * 3.0 * unum, PREC))
                out[(letter, unum)] = (
                    f" (({letter} {unum}) 0 0 {x} -37 0 0 0 0 (v h {vw}) (fp 0 0) {s} "
                    f"(c {' '.join('0' * len(COUNTERS))}))"
                )
        return out

    def close(self) -> None:
        """Write the result message and the final team line; close the files."""
        if self.closed:
            return
        self.closed = True
        t = int(self.sim.time)
        sl, sr = self.score()
        stamp = _time.strftime("%Y%m%d%H%M", _time.localtime())
        l, r = self.team_names
        self._fh.write(f'(msg {t} 1 "(result {stamp} {l}_{sl}-vs-{r}_{sr})")\n')
        self._fh.write(self._team_line(t) + "\n")
        self._fh.close()
        if self._rcl is not None:
            self._rcl.close()
        self.detach()

    def __enter__(self) -> GameLog:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _act_text(kind: int, a0: float, a1: float) -> str:
    """The server string of one vectorised main command."""
    if kind == DASH:
        return commands.format_command(commands.Dash(a0, a1))
    if kind == TURN:
        return commands.format_command(commands.Turn(a0))
    if kind == KICK:
        return commands.format_command(commands.Kick(a0, a1))
    if kind == TACKLE:
        return commands.format_command(commands.Tackle(a0))
    if kind == CATCH:
        return commands.format_command(commands.Catch(a0))
    return commands.format_command(commands.Move(a0, a1))


# ----------------------------------------------------------------------------- recordings
def log_recording(
    recording: Mapping[str, Any],
    path: str | Path,
    *,
    scenario: int | str = 0,
    rcl: str | Path | bool | None = None,
    overwrite: bool = False,
) -> Simulator:
    """Replay a recording's commands (``rcss-reference-trajectories`` schema, e.g. the
    reference ``game.json``) through the simulator and write the game log of the replay.

    The simulator is set up as :func:`soccer_env.conformance.replay_scenario` sets it up
    (the recorded server's parameters, teams, goalies and start mode; the referee when the
    recording had it on). The header carries the recording's own
    ``server_param``/``player_param``.

    Returns:
        The simulator after the last step.
    """
    from soccer_env import conformance

    scen = (
        recording["scenarios"][scenario]
        if isinstance(scenario, int)
        else next(s for s in recording["scenarios"] if s["name"] == scenario)
    )
    sim = conformance.make_simulator(
        recording, "rcss", conformance.initial_play_mode(recording, scen)
    )
    if recording.get("referee_active"):
        from soccer_env.referee import Referee

        Referee(sim)  # attaches itself (Simulator.attach_referee)
    log = GameLog(
        path,
        sim,
        rcl=rcl,
        server_param=recording.get("server_param"),
        player_param=recording.get("player_param"),
        overwrite=overwrite,
    )
    recorded = {c["k"]: c for c in scen.get("commands", ())}
    try:
        for text in scen.get("setup_trainer_commands", ()):
            sim.trainer(text)
        sim.step()
        for k in range(int(scen["n_steps"])):
            cmd = recorded.get(k, {})
            for text in cmd.get("trainer", ()):
                sim.trainer(text)
            for key, texts in cmd.get("players", {}).items():
                i = sim.index(*conformance._player_key(key))
                for text in texts:
                    sim.command(i, text)
            sim.step()
    finally:
        log.close()
    return sim


# ----------------------------------------------------------------------------- env hook
class EpisodeRecorder:
    """The env's ``record_rcg`` option: one game log per episode.

    ``path`` may hold ``{episode}`` (0, 1, ...); without it the first episode writes
    ``path`` and later ones ``NAME-1.rcg``, ``NAME-2.rcg`` ... An existing file is never
    overwritten (ValueError).
    """

    def __init__(
        self,
        path: str | Path,
        *,
        rcl: bool = False,
        team_names: tuple[str, str] | None = None,
    ) -> None:
        self.template = str(path)
        self.rcl = rcl
        self.team_names = team_names
        self.episode = 0
        self.log: GameLog | None = None
        self.paths: list[Path] = []

    def path_for(self, episode: int) -> Path:
        """The file of episode ``episode``."""
        if "{episode}" in self.template:
            return Path(self.template.format(episode=episode))
        p = Path(self.template)
        if episode == 0:
            return p
        name = p.name
        for suffix in (".rcg.gz", ".rcg"):
            if name.endswith(suffix):
                return p.with_name(f"{name[: -len(suffix)]}-{episode}{suffix}")
        return p.with_name(f"{name}-{episode}")

    def start(
        self, sim: Simulator, score: Callable[[], tuple[int, int]] | None = None
    ) -> GameLog:
        """Close the running log (if any) and start the next episode's on ``sim``."""
        self.finish()
        path = self.path_for(self.episode)
        self.episode += 1
        self.log = GameLog(
            path, sim, rcl=self.rcl or None, team_names=self.team_names, score=score
        )
        self.paths.append(path)
        return self.log

    def finish(self) -> None:
        """Close the running log."""
        if self.log is not None:
            self.log.close()
            self.log = None


__all__ = [
    "COUNTERS",
    "EpisodeRecorder",
    "GameLog",
    "HEADER",
    "fmt",
    "header_lines",
    "log_recording",
    "quantize",
]
