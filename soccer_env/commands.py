"""The soccer server's command language: typed commands, a parser and a formatter.

Commands are frozen dataclasses holding the server's wire values (degrees, metres,
power units). The parser never clips ranges (the simulator clips as rcssserver does),
but every number must be finite: NaN or infinity raises ``ValueError`` naming the
class, the field and the value, whether parsed or constructed directly.

Grammar (a message holds one or more commands, optionally separated by whitespace)::

    NUM := [+-]? (DIGITS [. DIGITS?] | . DIGITS) ([eE] [+-]? DIGITS)?

    player:   (dash NUM [NUM])                 Dash(power, direction=0)
              (dash LEG [LEG])                 LegDash(left, right)  -- v19 bipedal
                  LEG := (l NUM [NUM]) | (r NUM [NUM])   (power, direction=0),
                         in either order, each leg at most once
              (turn NUM)                       Turn(moment)
              (turn_neck NUM)                  TurnNeck(moment)
              (kick NUM NUM)                   Kick(power, direction)
              (tackle NUM [on|off])            Tackle(direction, foul)
              (catch NUM)                      Catch(direction)
              (move NUM NUM)                   Move(x, y)
    trainer:  (move (ball) NUM NUM [NUM [NUM NUM]])     MoveBall(x, y, dir, vx, vy)
              (move (player TEAM INT) NUM NUM [NUM [NUM NUM]])
                                               MovePlayer(team, unum, x, y, ...)
                  TEAM := bare token | "quoted string";  INT in 1..11
              (change_mode MODE)               ChangeMode(mode), MODE in PLAY_MODES
              (recover)                        Recover()
              (start)                          Start()

At most one *main* command (``MAIN_COMMANDS``, ``is_main``) takes effect per cycle;
``turn_neck`` may accompany it. ``str(cmd)`` and ``format_command(cmd)`` give the
server string, written so that parsing it returns an equal command.
"""

from __future__ import annotations

import math
import numbers
import re
from dataclasses import dataclass, fields
from typing import Any, Callable, ClassVar

from soccer_env.play_modes import PlayMode

#: the server's play-mode names, in its order (the members of :class:`PlayMode`)
PLAY_MODES: tuple[PlayMode, ...] = tuple(PlayMode)

# nan/inf are read as numbers so that the command's own check can name the field.
_NUMBER = re.compile(
    r"[+-]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|nan|inf(?:inity)?)", re.I
)
_INTEGER = re.compile(r"[+-]?\d+")
_BARE = re.compile(r'[^\s()"\x00]+')
_TOKEN = re.compile(r'[\s\x00]*(?:(\()|(\))|"([^"]*)"|([^\s()"\x00]+)|([^\s\x00]))')


def _real(obj: object, name: str, value: Any) -> float:
    """Return ``value`` as a finite float; errors name ``obj``'s class and ``name``."""
    cls = type(obj).__name__
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{cls}.{name} must be a real number, got {value!r}")
    if not math.isfinite(result := float(value)):
        raise ValueError(f"{cls}.{name} must be finite, got {value!r}")
    return result


def _set_reals(obj: object, *names: str) -> None:
    """Coerce the named (non-None) fields of a frozen dataclass to finite floats."""
    for name in names:
        if (value := getattr(obj, name)) is not None:
            object.__setattr__(obj, name, _real(obj, name, value))


def _fmt(value: float) -> str:
    """Shortest exact text of a number: integral values without ``.0``, else repr."""
    if value.is_integer() and abs(value) < 1e16:
        return "-0" if value == 0 and math.copysign(1.0, value) < 0 else str(int(value))
    return repr(value)


def _join(*parts: Any) -> str:
    """Build ``(a b c)`` from strings and floats; ``None`` parts are left out."""
    kept = [p for p in parts if p is not None]
    words = " ".join(_fmt(p) if isinstance(p, float) else str(p) for p in kept)
    return f"({words})"


class _Command:
    """Base of all commands: checks float fields are finite; ``str`` gives the text.

    Float fields are found from their (string) annotations; ``_check`` validates the
    others and ``_words`` lists what follows the command name when formatting.
    """

    __slots__ = ()
    NAME: ClassVar[str]

    def __post_init__(self) -> None:
        for f in fields(self):  # type: ignore[arg-type]
            if str(f.type).startswith("float"):
                _set_reals(self, f.name)
        self._check()

    def _check(self) -> None:
        """Validate the fields that are not plain floats (none by default)."""

    def _words(self) -> tuple[Any, ...]:
        """The items after the command name; ``None`` items are left out."""
        names = [f.name for f in fields(self)]  # type: ignore[arg-type]
        return tuple(getattr(self, name) for name in names)

    def __str__(self) -> str:
        return _join(self.NAME, *self._words())


# --------------------------------------------------------------------------- player
@dataclass(frozen=True, slots=True)
class Dash(_Command):
    """``(dash P [D])``: both legs dash with power ``P`` towards ``D`` degrees."""

    NAME: ClassVar[str] = "dash"
    power: float
    direction: float = 0.0

    def _words(self) -> tuple[Any, ...]:
        return (self.power, self.direction if self.direction else None)


@dataclass(frozen=True, slots=True)
class LegDash(_Command):
    """v19 ``(dash (l P D) (r P D))``: per-leg ``(power, direction)``, None = idle."""

    NAME: ClassVar[str] = "dash"
    left: tuple[float, float] | None = None
    right: tuple[float, float] | None = None

    def _check(self) -> None:
        if self.left is None and self.right is None:
            raise ValueError("LegDash needs at least one of left and right")
        for side in ("left", "right"):
            if (leg := getattr(self, side)) is None:
                continue
            if isinstance(leg, (str, bytes)) or len(leg) != 2:
                raise ValueError(
                    f"LegDash.{side} must be a (power, direction) pair, got {leg!r}"
                )
            pair = (
                _real(self, f"{side}.power", leg[0]),
                _real(self, f"{side}.direction", leg[1]),
            )
            object.__setattr__(self, side, pair)

    def _words(self) -> tuple[Any, ...]:
        legs = (("l", self.left), ("r", self.right))
        return tuple(_join(tag, *leg) for tag, leg in legs if leg)


@dataclass(frozen=True, slots=True)
class Turn(_Command):
    """``(turn M)``: turn the body by moment ``M`` degrees."""

    NAME: ClassVar[str] = "turn"
    moment: float


@dataclass(frozen=True, slots=True)
class TurnNeck(_Command):
    """``(turn_neck M)``: turn the neck by ``M`` degrees (not a main command)."""

    NAME: ClassVar[str] = "turn_neck"
    moment: float


@dataclass(frozen=True, slots=True)
class Kick(_Command):
    """``(kick P D)``: kick with power ``P`` towards ``D`` degrees (body-relative)."""

    NAME: ClassVar[str] = "kick"
    power: float
    direction: float


@dataclass(frozen=True, slots=True)
class Tackle(_Command):
    """``(tackle A [on|off])``: tackle towards ``A`` degrees; ``foul`` is ``on``.

    The server's grammar calls the number "power"; since v12 it is the tackle angle.
    """

    NAME: ClassVar[str] = "tackle"
    direction: float
    foul: bool = False

    def _check(self) -> None:
        if not isinstance(self.foul, bool):
            raise TypeError(f"Tackle.foul must be a bool, got {self.foul!r}")

    def _words(self) -> tuple[Any, ...]:
        return (self.direction, "on" if self.foul else None)


@dataclass(frozen=True, slots=True)
class Catch(_Command):
    """``(catch D)``: goalie catch towards ``D`` degrees (body-relative)."""

    NAME: ClassVar[str] = "catch"
    direction: float


@dataclass(frozen=True, slots=True)
class Move(_Command):
    """``(move X Y)``: teleport the player (allowed only in some play modes)."""

    NAME: ClassVar[str] = "move"
    x: float
    y: float


# --------------------------------------------------------------------------- trainer
def _check_velocity(cmd: Any) -> None:
    """Check the optional ``DIR [VX VY]`` tail of the trainer moves."""
    cls = type(cmd).__name__
    if (cmd.vx is None) != (cmd.vy is None):
        raise ValueError(
            f"{cls}.vx and {cls}.vy must be given together, "
            f"got vx={cmd.vx!r}, vy={cmd.vy!r}"
        )
    if cmd.vx is not None and cmd.direction is None:
        raise ValueError(f"{cls}.direction is required when vx and vy are given")


@dataclass(frozen=True, slots=True)
class MoveBall(_Command):
    """``(move (ball) X Y [DIR [VX VY]])``: place the ball, optionally moving."""

    NAME: ClassVar[str] = "move"
    x: float
    y: float
    direction: float | None = None
    vx: float | None = None
    vy: float | None = None

    def _check(self) -> None:
        _check_velocity(self)

    def _words(self) -> tuple[Any, ...]:
        return ("(ball)", self.x, self.y, self.direction, self.vx, self.vy)


@dataclass(frozen=True, slots=True)
class MovePlayer(_Command):
    """``(move (player TEAM UNUM) X Y [DIR [VX VY]])``: place a player, body ``DIR``."""

    NAME: ClassVar[str] = "move"
    team: str
    unum: int
    x: float
    y: float
    direction: float | None = None
    vx: float | None = None
    vy: float | None = None

    def _check(self) -> None:
        if not isinstance(self.team, str) or not self.team or '"' in self.team:
            raise ValueError(
                "MovePlayer.team must be a non-empty string without '\"', "
                f"got {self.team!r}"
            )
        if isinstance(self.unum, bool) or not isinstance(self.unum, numbers.Integral):
            raise TypeError(f"MovePlayer.unum must be an int, got {self.unum!r}")
        if not 1 <= self.unum <= 11:
            raise ValueError(f"MovePlayer.unum must be in 1..11, got {self.unum!r}")
        object.__setattr__(self, "unum", int(self.unum))
        _check_velocity(self)

    def _words(self) -> tuple[Any, ...]:
        team = self.team if _BARE.fullmatch(self.team) else f'"{self.team}"'
        who = f"(player {team} {self.unum})"
        return (who, self.x, self.y, self.direction, self.vx, self.vy)


@dataclass(frozen=True, slots=True)
class ChangeMode(_Command):
    """``(change_mode MODE)``: set the play mode; ``mode`` is one of ``PLAY_MODES``."""

    NAME: ClassVar[str] = "change_mode"
    mode: PlayMode

    def _check(self) -> None:
        if self.mode not in PLAY_MODES:
            raise ValueError(f"ChangeMode.mode must be a play mode, got {self.mode!r}")
        object.__setattr__(self, "mode", PlayMode(self.mode))


@dataclass(frozen=True, slots=True)
class Recover(_Command):
    """``(recover)``: restore every player's stamina, recovery and effort."""

    NAME: ClassVar[str] = "recover"


@dataclass(frozen=True, slots=True)
class Start(_Command):
    """``(start)``: kick off the match."""

    NAME: ClassVar[str] = "start"


@dataclass(frozen=True, slots=True)
class ChangePlayerType(_Command):
    """``(change_player_type TEAM UNUM TYPE)``: give a player heterogeneous type ``TYPE``
    (0 = default; the trainer's form of the coach's substitution)."""

    NAME: ClassVar[str] = "change_player_type"
    team: str
    unum: int
    type_id: int

    def _check(self) -> None:
        if not isinstance(self.team, str) or not self.team or '"' in self.team:
            raise ValueError(
                "ChangePlayerType.team must be a non-empty string without '\"', "
                f"got {self.team!r}"
            )
        for name in ("unum", "type_id"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, numbers.Integral):
                raise TypeError(f"ChangePlayerType.{name} must be an int, got {v!r}")
            object.__setattr__(self, name, int(v))
        if not 1 <= self.unum <= 11:
            raise ValueError(
                f"ChangePlayerType.unum must be in 1..11, got {self.unum!r}"
            )
        if self.type_id < 0:
            raise ValueError(
                f"ChangePlayerType.type_id must be >= 0, got {self.type_id!r}"
            )

    def _words(self) -> tuple[Any, ...]:
        team = self.team if _BARE.fullmatch(self.team) else f'"{self.team}"'
        return (team, self.unum, self.type_id)


PlayerCommand = Dash | LegDash | Turn | TurnNeck | Kick | Tackle | Catch | Move
TrainerCommand = MoveBall | MovePlayer | ChangeMode | Recover | Start | ChangePlayerType
MAIN_COMMANDS: tuple[type, ...] = (Dash, LegDash, Turn, Kick, Tackle, Catch, Move)


def is_main(cmd: object) -> bool:
    """Return True if ``cmd`` is a main player command (at most one per cycle)."""
    return isinstance(cmd, MAIN_COMMANDS)


def format_command(cmd: PlayerCommand | TrainerCommand) -> str:
    """Return the server string of ``cmd``, e.g. ``"(dash 80 -45)"``."""
    if not isinstance(cmd, _Command):
        raise TypeError(f"not a soccer server command: {cmd!r}")
    return str(cmd)


# --------------------------------------------------------------------------- parsing
_Parser = Callable[[list[Any]], Any]


class _Quoted(str):
    """An atom that was written as a double-quoted string."""


@dataclass(slots=True)
class _SList:
    """A parenthesised list: its items and its span ``[start, end)`` in the text."""

    items: list[Any]
    start: int
    end: int = -1


def _is_word(item: Any) -> bool:
    return isinstance(item, str) and not isinstance(item, _Quoted)


def _show(item: Any) -> str:
    return "a list" if isinstance(item, _SList) else repr(str(item))


def _read(text: str) -> list[_SList]:
    """Split ``text`` into its top-level lists; ValueError gives the reason."""
    stack: list[_SList] = []
    top: list[_SList] = []
    pos = 0
    while m := _TOKEN.match(text, pos):
        pos = m.end()
        opened, closed, quoted, bare, stray = m.groups()
        if opened:
            stack.append(_SList([], m.start(1)))
        elif closed:
            if not stack:
                raise ValueError(f"unbalanced ')' at offset {m.start(2)}")
            node = stack.pop()
            node.end = pos
            (stack[-1].items if stack else top).append(node)
        elif stray or not stack:
            got = m.group().strip(" \t\n\r\f\v\x00")
            raise ValueError(f"expected '(' at offset {m.start()}, got {got!r}")
        else:
            stack[-1].items.append(_Quoted(quoted) if quoted is not None else bare)
    if stack:
        raise ValueError("unbalanced '(': missing ')'")
    if not top:
        raise ValueError("empty message")
    return top


def _nums(args: list[Any], lo: int, hi: int, what: str) -> list[float]:
    """Return ``args`` as floats, requiring ``lo`` to ``hi`` numeric atoms."""
    if not lo <= len(args) <= hi:
        want = "no" if hi == 0 else str(lo) if lo == hi else f"{lo} to {hi}"
        raise ValueError(f"{what} takes {want} numbers, got {len(args)}")
    for arg in args:
        if not _is_word(arg) or not _NUMBER.fullmatch(arg):
            raise ValueError(f"{what}: expected a number, got {_show(arg)}")
    return [float(a) for a in args]


def _p_dash(args: list[Any]) -> PlayerCommand:
    if not args or not all(isinstance(a, _SList) for a in args):
        return Dash(*_nums(args, 1, 2, "dash"))
    legs: dict[str, tuple[float, float]] = {}
    for leg in args:
        tag = leg.items[0] if leg.items else "()"
        if not _is_word(tag) or tag not in ("l", "r"):
            raise ValueError(f"a dash leg starts with l or r, got {_show(tag)}")
        if tag in legs:
            raise ValueError(f"dash leg {tag} given twice")
        power, *rest = _nums(leg.items[1:], 1, 2, f"dash leg {tag}")
        legs[tag] = (power, rest[0] if rest else 0.0)
    return LegDash(legs.get("l"), legs.get("r"))


def _p_tackle(args: list[Any]) -> PlayerCommand:
    flag = args[1] if len(args) == 2 else None
    if flag is not None and (not _is_word(flag) or flag not in ("on", "off")):
        raise ValueError(f"the tackle flag is on or off, got {_show(flag)}")
    (direction,) = _nums(args[:1] if flag else args, 1, 1, "tackle")
    return Tackle(direction, foul=flag == "on")


def _p_trainer_move(args: list[Any]) -> TrainerCommand:
    what = args[0].items if args and isinstance(args[0], _SList) else []
    is_player = len(what) == 3 and what[0] == "player" and isinstance(what[1], str)
    if what != ["ball"] and not is_player:
        raise ValueError("a trainer move needs (ball) or (player TEAM UNUM) first")
    tail = _nums(args[1:], 2, 5, "move")
    if len(tail) == 4:
        raise ValueError("move: VX and VY must be given together")
    if not is_player:
        return MoveBall(*tail)
    if not _is_word(what[2]) or not _INTEGER.fullmatch(what[2]):
        raise ValueError(f"MovePlayer.unum must be an integer, got {_show(what[2])}")
    return MovePlayer(str(what[1]), int(what[2]), *tail)


def _p_change_mode(args: list[Any]) -> TrainerCommand:
    if len(args) != 1 or not _is_word(args[0]):
        raise ValueError("change_mode takes one play mode name")
    return ChangeMode(args[0])


def _p_change_player_type(args: list[Any]) -> TrainerCommand:
    if len(args) != 3 or not all(_is_word(a) for a in args):
        raise ValueError("change_player_type takes TEAM UNUM TYPE")
    team, unum, type_id = args
    for name, v in (("unum", unum), ("type", type_id)):
        if not _INTEGER.fullmatch(v):
            raise ValueError(
                f"change_player_type: {name} must be an integer, got {_show(v)}"
            )
    return ChangePlayerType(str(team), int(unum), int(type_id))


def _simple(cls: type, name: str, n: int) -> _Parser:
    """A parser for ``(name NUM*n)`` building ``cls``."""
    return lambda args: cls(*_nums(args, n, n, name))


_PLAYER: dict[str, _Parser] = {
    "dash": _p_dash,
    "tackle": _p_tackle,
    "turn": _simple(Turn, "turn", 1),
    "turn_neck": _simple(TurnNeck, "turn_neck", 1),
    "kick": _simple(Kick, "kick", 2),
    "catch": _simple(Catch, "catch", 1),
    "move": _simple(Move, "move", 2),
}
_TRAINER: dict[str, _Parser] = {
    "move": _p_trainer_move,
    "change_mode": _p_change_mode,
    "recover": _simple(Recover, "recover", 0),
    "start": _simple(Start, "start", 0),
    "change_player_type": _p_change_player_type,
}


def _parse(text: str, kind: str, table: dict[str, _Parser]) -> list[Any]:
    """Parse every command of ``text`` with ``table``; errors quote the bad text."""
    if not isinstance(text, str):
        raise TypeError(f"a {kind} message must be a str, got {type(text).__name__}")
    try:
        nodes = _read(text)
    except ValueError as exc:
        raise ValueError(f"malformed {kind} command {text!r}: {exc}") from None
    commands = []
    for node in nodes:
        head = node.items[0] if node.items else "()"
        try:
            if not _is_word(head) or head not in table:
                raise ValueError(f"unknown command {_show(head)}")
            commands.append(table[head](node.items[1:]))
        except (ValueError, TypeError) as exc:
            source = text[node.start : node.end]
            raise ValueError(f"malformed {kind} command {source!r}: {exc}") from None
    return commands


def parse_player_command(text: str) -> list[PlayerCommand]:
    """Parse a player message such as ``"(dash 100)(turn_neck 20)"``.

    Args:
        text: One message from a player; it may hold several commands.

    Returns:
        The commands, in message order.

    Raises:
        ValueError: For an empty or unbalanced message, an unknown command, a wrong
            number or kind of argument, or a non-finite number; it quotes the text.
    """
    return _parse(text, "player", _PLAYER)


def parse_trainer_command(text: str) -> list[TrainerCommand]:
    """Parse a trainer message such as ``"(move (ball) 0 0)(start)"``.

    Args:
        text: One message from the trainer; it may hold several commands.

    Returns:
        The commands, in message order.

    Raises:
        ValueError: As ``parse_player_command``, and for an unknown play mode, a
            uniform number outside 1..11, or VX without VY.
    """
    return _parse(text, "trainer", _TRAINER)
