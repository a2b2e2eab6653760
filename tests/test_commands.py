"""Tests for soccer_env.commands: parsing, formatting, validation and round trips."""

from __future__ import annotations

import math
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

from soccer_env.commands import (
    MAIN_COMMANDS,
    PLAY_MODES,
    Catch,
    ChangeMode,
    Dash,
    Kick,
    LegDash,
    Move,
    MoveBall,
    MovePlayer,
    Recover,
    Start,
    Tackle,
    Turn,
    TurnNeck,
    format_command,
    is_main,
    parse_player_command,
    parse_trainer_command,
)

PLAYER_EXAMPLES = [
    ("(dash 100)", Dash(100.0)),
    ("(dash 80 -45)", Dash(80.0, -45.0)),
    ("(dash (l 100 0) (r 50 0))", LegDash((100.0, 0.0), (50.0, 0.0))),
    ("(dash (l 100 0))", LegDash(left=(100.0, 0.0))),
    ("(dash (r 100 -30))", LegDash(right=(100.0, -30.0))),
    ("(dash (r 50 0) (l 100 0))", LegDash((100.0, 0.0), (50.0, 0.0))),
    ("(dash (l 100))", LegDash(left=(100.0, 0.0))),
    ("(turn 30)", Turn(30.0)),
    ("(turn_neck 20)", TurnNeck(20.0)),
    ("(kick 100 45)", Kick(100.0, 45.0)),
    ("(tackle 30)", Tackle(30.0)),
    ("(tackle 30 on)", Tackle(30.0, True)),
    ("(tackle 30 off)", Tackle(30.0, False)),
    ("(catch 45)", Catch(45.0)),
    ("(move -10 5)", Move(-10.0, 5.0)),
]

TRAINER_EXAMPLES = [
    ("(move (ball) 0 -36 0 0 0)", MoveBall(0.0, -36.0, 0.0, 0.0, 0.0)),
    ("(move (ball) 45 7.07 0 2 0)", MoveBall(45.0, 7.07, 0.0, 2.0, 0.0)),
    ("(move (ball) 1 2)", MoveBall(1.0, 2.0)),
    ("(move (ball) 1 2 90)", MoveBall(1.0, 2.0, 90.0)),
    ("(move (player TL 1) -47 -38 0 0 0)", MovePlayer("TL", 1, -47, -38, 0, 0, 0)),
    ("(move (player TR 1) 47 -38 180 0 0)", MovePlayer("TR", 1, 47, -38, 180, 0, 0)),
    ('(move (player "my team" 11) 3 4)', MovePlayer("my team", 11, 3.0, 4.0)),
    ("(change_mode free_kick_l)", ChangeMode("free_kick_l")),
    ("(recover)", Recover()),
    ("(start)", Start()),
]


@pytest.mark.parametrize(("text", "expected"), PLAYER_EXAMPLES)
def test_player_examples_parse(text: str, expected: Any) -> None:
    assert parse_player_command(text) == [expected]


@pytest.mark.parametrize(("text", "expected"), TRAINER_EXAMPLES)
def test_trainer_examples_parse(text: str, expected: Any) -> None:
    assert parse_trainer_command(text) == [expected]


@pytest.mark.parametrize(("text", "expected"), PLAYER_EXAMPLES + TRAINER_EXAMPLES)
def test_format_parses_back(text: str, expected: Any) -> None:
    trainer = text in dict(TRAINER_EXAMPLES)
    parse = parse_trainer_command if trainer else parse_player_command
    assert parse(format_command(expected)) == [expected]


@pytest.mark.parametrize(
    ("cmd", "text"),
    [
        (Dash(80, -45), "(dash 80 -45)"),
        (Dash(100.0), "(dash 100)"),
        (Dash(12.5, 0.1), "(dash 12.5 0.1)"),
        (LegDash((100, 0), (50, 0)), "(dash (l 100 0) (r 50 0))"),
        (LegDash(right=(50, 10)), "(dash (r 50 10))"),
        (Tackle(30, True), "(tackle 30 on)"),
        (Tackle(-30.5), "(tackle -30.5)"),
        (Turn(1e-7), "(turn 1e-07)"),
        (Kick(1e20, -0.0), "(kick 1e+20 -0)"),
        (MoveBall(45, 7.07, 0, 2, 0), "(move (ball) 45 7.07 0 2 0)"),
        (MovePlayer("TL", 1, -47, -38), "(move (player TL 1) -47 -38)"),
        (MovePlayer("a b", 2, 1, 2, 3), '(move (player "a b" 2) 1 2 3)'),
        (ChangeMode("play_on"), "(change_mode play_on)"),
        (Recover(), "(recover)"),
        (Start(), "(start)"),
    ],
)
def test_str_and_format(cmd: Any, text: str) -> None:
    assert str(cmd) == text
    assert format_command(cmd) == text


def test_format_rejects_non_commands() -> None:
    with pytest.raises(TypeError):
        format_command("(dash 100)")  # type: ignore[arg-type]


def test_multi_command_messages() -> None:
    assert parse_player_command("(dash 100)(turn_neck 20)") == [Dash(100), TurnNeck(20)]
    assert parse_player_command("  (turn 30)  \n (turn_neck -20)\t(kick 10 0) ") == [
        Turn(30.0),
        TurnNeck(-20.0),
        Kick(10.0, 0.0),
    ]
    assert parse_trainer_command("(move (ball) 0 0)(change_mode play_on) (start)") == [
        MoveBall(0.0, 0.0),
        ChangeMode("play_on"),
        Start(),
    ]


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("( dash   100 )", Dash(100.0)),
        ("(dash +100 -0.5)", Dash(100.0, -0.5)),
        ("(dash .5)", Dash(0.5)),
        ("(dash 1e-3)", Dash(0.001)),
        ("(dash 1E+2 5.)", Dash(100.0, 5.0)),
        ("(dash ( l 100 0 )( r 50 0 ))", LegDash((100.0, 0.0), (50.0, 0.0))),
        ("(dash 100)\x00", Dash(100.0)),
    ],
)
def test_number_and_whitespace_forms(text: str, expected: Any) -> None:
    assert parse_player_command(text) == [expected]


def test_parser_does_not_clip() -> None:
    assert parse_player_command("(dash 250 270)") == [Dash(250.0, 270.0)]
    assert parse_player_command("(turn -400)") == [Turn(-400.0)]
    assert parse_trainer_command("(move (ball) 400 -900)") == [MoveBall(400.0, -900.0)]


@pytest.mark.parametrize(
    "text",
    [
        "(dash abc)",
        "(dash 100",
        "dash 100",
        "(fly 3)",
        "(kick 100)",
        "(turn nan)",
        "(turn inf)",
        "(turn 1e999)",
        "",
        "   ",
        ")",
        "(dash 100))",
        "(dash 100) junk",
        "()",
        "(dash)",
        "(dash 1 2 3)",
        '(dash "100")',
        "(dash (l 100 0) (l 50 0))",
        "(dash (l 100 0) 50)",
        "(dash (x 100 0))",
        "(dash (l 100 0 0))",
        "(dash (l))",
        "(tackle 30 maybe)",
        "(tackle)",
        "(catch)",
        "(move 1)",
        "(move (ball) 1 2)",
        "(recover)",
    ],
)
def test_malformed_player_commands(text: str) -> None:
    with pytest.raises(ValueError, match="malformed player command") as info:
        parse_player_command(text)
    assert repr(text) in str(info.value)


@pytest.mark.parametrize(
    "text",
    [
        "(move (player TL 12) 0 0)",
        "(move (player TL 0) 0 0)",
        "(move (player TL x) 0 0)",
        "(move (player TL) 0 0)",
        "(change_mode nonsense)",
        "(change_mode)",
        "(move (ball) 1 2 0 3)",
        "(move (ball) 1 2 0 3 4 5)",
        "(move (ball) 1)",
        "(move 1 2)",
        "(move (ball 1) 1 2)",
        "(move (ball) nan 0)",
        "(start 1)",
        "(dash 100)",
        "(start",
    ],
)
def test_malformed_trainer_commands(text: str) -> None:
    with pytest.raises(ValueError, match="malformed trainer command") as info:
        parse_trainer_command(text)
    assert repr(text) in str(info.value)


def test_error_messages_name_the_problem() -> None:
    with pytest.raises(ValueError, match=r"'\(dash abc\)'.*'abc'"):
        parse_player_command("(dash abc)")
    with pytest.raises(ValueError, match=r"Turn\.moment.*nan"):
        parse_player_command("(turn nan)")
    with pytest.raises(ValueError, match="unum"):
        parse_trainer_command("(move (player TL 12) 0 0)")
    with pytest.raises(ValueError, match="nonsense"):
        parse_trainer_command("(change_mode nonsense)")
    with pytest.raises(ValueError, match=r"^malformed player command '\(fly 3\)'"):
        parse_player_command("(dash 100) (fly 3)")


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_constructors_reject_non_finite(bad: float) -> None:
    with pytest.raises(ValueError, match=r"Dash\.power"):
        Dash(bad)
    with pytest.raises(ValueError, match=r"Dash\.direction"):
        Dash(0, bad)
    with pytest.raises(ValueError, match=r"Kick\.direction"):
        Kick(10, bad)
    with pytest.raises(ValueError, match=r"LegDash\.right\.power"):
        LegDash(right=(bad, 0))
    with pytest.raises(ValueError, match=r"Tackle\.direction"):
        Tackle(bad)
    with pytest.raises(ValueError, match=r"MoveBall\.vy"):
        MoveBall(0, 0, 0, 1, bad)
    with pytest.raises(ValueError, match=r"MovePlayer\.x"):
        MovePlayer("TL", 1, bad, 0)


def test_dash_nan_message_mentions_power() -> None:
    with pytest.raises(ValueError, match="power") as info:
        Dash(float("nan"))
    assert "Dash" in str(info.value) and "nan" in str(info.value)


def test_constructor_validation() -> None:
    with pytest.raises(ValueError):
        LegDash()
    with pytest.raises(ValueError, match="left"):
        LegDash(left=(1.0,))  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="unum"):
        MovePlayer("TL", 12, 0, 0)
    with pytest.raises(TypeError, match="unum"):
        MovePlayer("TL", 1.5, 0, 0)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="team"):
        MovePlayer("", 1, 0, 0)
    with pytest.raises(ValueError, match="vx"):
        MoveBall(0, 0, 0, 1.0)
    with pytest.raises(ValueError, match="direction"):
        MoveBall(0, 0, None, 1.0, 1.0)
    with pytest.raises(ValueError, match="mode"):
        ChangeMode("nonsense")
    with pytest.raises(TypeError):
        Dash("100")  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        Tackle(10, "on")  # type: ignore[arg-type]


def test_values_are_stored_as_floats_and_frozen() -> None:
    dash = Dash(80, -45)
    assert type(dash.power) is float and type(dash.direction) is float
    assert LegDash((100, 0)).left == (100.0, 0.0)
    with pytest.raises(AttributeError):
        dash.power = 1.0  # type: ignore[misc]
    assert not hasattr(dash, "__dict__")
    assert hash(Dash(1, 2)) == hash(Dash(1.0, 2.0))


def test_main_commands() -> None:
    mains = (
        Dash(1),
        LegDash((1, 0)),
        Turn(1),
        Kick(1, 0),
        Tackle(0),
        Catch(0),
        Move(0, 0),
    )
    for cmd in mains:
        assert is_main(cmd)
        assert isinstance(cmd, MAIN_COMMANDS)
    assert not is_main(TurnNeck(10))
    assert not is_main(Start())


def test_play_modes() -> None:
    assert len(PLAY_MODES) == len(set(PLAY_MODES)) == 57
    for mode in ("before_kick_off", "play_on", "free_kick_l", "goalie_catch_ball_r"):
        assert parse_trainer_command(f"(change_mode {mode})") == [ChangeMode(mode)]


# ------------------------------------------------------------------------- round trips
reals = st.floats(allow_nan=False, allow_infinity=False)
pairs = st.tuples(reals, reals)
teams = st.from_regex(r"[A-Za-z0-9_\-]{1,15}", fullmatch=True) | st.text(
    st.characters(exclude_characters='"', exclude_categories=("Cs",)), min_size=1
)
optional_reals = st.one_of(st.none(), reals)
optional_pairs = st.one_of(st.none(), pairs)
units = st.integers(1, 11)


def _same(a: Any, b: Any) -> None:
    """Equal, and with bit-identical floats (so -0.0 survives too)."""
    assert a == b
    assert repr(a) == repr(b)


@given(reals, reals)
def test_round_trip_dash(power: float, direction: float) -> None:
    cmd = Dash(power, direction)
    assert parse_player_command(str(cmd)) == [cmd]


@given(optional_pairs, optional_pairs)
def test_round_trip_leg_dash(left: Any, right: Any) -> None:
    if left is None and right is None:
        return
    cmd = LegDash(left, right)
    _same(parse_player_command(str(cmd)), [cmd])


@given(reals)
def test_round_trip_turn(moment: float) -> None:
    _same(parse_player_command(str(Turn(moment))), [Turn(moment)])


@given(reals)
def test_round_trip_turn_neck(moment: float) -> None:
    _same(parse_player_command(str(TurnNeck(moment))), [TurnNeck(moment)])


@given(reals, reals)
def test_round_trip_kick(power: float, direction: float) -> None:
    _same(parse_player_command(str(Kick(power, direction))), [Kick(power, direction)])


@given(reals, st.booleans())
def test_round_trip_tackle(direction: float, foul: bool) -> None:
    _same(parse_player_command(str(Tackle(direction, foul))), [Tackle(direction, foul)])


@given(reals)
def test_round_trip_catch(direction: float) -> None:
    _same(parse_player_command(str(Catch(direction))), [Catch(direction)])


@given(reals, reals)
def test_round_trip_move(x: float, y: float) -> None:
    _same(parse_player_command(str(Move(x, y))), [Move(x, y)])


@given(reals, reals, optional_reals, optional_pairs)
def test_round_trip_move_ball(x: float, y: float, direction: Any, vel: Any) -> None:
    if vel is not None and direction is None:
        direction = 0.0
    cmd = MoveBall(x, y, direction, *(vel or (None, None)))
    _same(parse_trainer_command(str(cmd)), [cmd])


@given(teams, units, reals, reals, optional_reals, optional_pairs)
def test_round_trip_move_player(
    team: str, unum: int, x: float, y: float, direction: Any, vel: Any
) -> None:
    if vel is not None and direction is None:
        direction = 0.0
    cmd = MovePlayer(team, unum, x, y, direction, *(vel or (None, None)))
    _same(parse_trainer_command(str(cmd)), [cmd])


@given(st.sampled_from(PLAY_MODES))
def test_round_trip_change_mode(mode: str) -> None:
    assert parse_trainer_command(str(ChangeMode(mode))) == [ChangeMode(mode)]


def test_round_trip_recover_and_start() -> None:
    assert parse_trainer_command(str(Recover()) + str(Start())) == [Recover(), Start()]


@given(
    st.lists(
        st.one_of(
            st.builds(Dash, reals, reals),
            st.builds(TurnNeck, reals),
            st.builds(Kick, reals, reals),
        ),
        min_size=1,
        max_size=4,
    )
)
def test_round_trip_messages(cmds: list[Any]) -> None:
    assert parse_player_command(" ".join(map(str, cmds))) == cmds
