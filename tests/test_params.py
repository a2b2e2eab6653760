from __future__ import annotations

import math

import pytest

from soccer_env.conformance import load_recording
from soccer_env.params import GOAL_POST_RADIUS, PITCH_LENGTH, ServerParams, coerce_value

from .conftest import REFERENCE, ROOT


def _server_options(text: str) -> dict[str, str]:
    out = {}
    for item in text.split():
        key, _, value = item.partition("=")
        out[key.split("::", 1)[1]] = value
    return out


@pytest.mark.parametrize("name", ["dash", "catch"])
def test_defaults_equal_the_real_servers_messages(name):
    rec = load_recording(REFERENCE / f"{name}.json.gz")
    changed = set(_server_options(rec["server_options"]))
    p = ServerParams()
    compared = 0
    for key, value in rec["server_param"].items():
        if key in ServerParams.names() and key not in changed:
            assert getattr(p, key) == coerce_value(key, value), key
            compared += 1
    for key in (
        "effort_max",
        "catchable_area_l_stretch",
        "player_speed_max",
        "player_decay",
        "inertia_moment",
        "dash_power_rate",
        "player_size",
        "kickable_margin",
        "extra_stamina",
        "stamina_inc_max",
        "effort_min",
        "kick_power_rate",
    ):
        assert getattr(p, key) == rec["player_type_0"][key], key
    assert compared > 100


def test_noise_defaults_are_on():
    p = ServerParams()
    assert (p.ball_rand, p.player_rand, p.kick_rand) == (0.05, 0.1, 0.1)
    q = p.noise_off()
    assert (q.ball_rand, q.player_rand, q.kick_rand) == (0.0, 0.0, 0.0)


def test_derived_values():
    p = ServerParams()
    assert math.isclose(p.kickable_area, 1.085)
    assert p.half_time_cycles == 3000
    post = (PITCH_LENGTH / 2 - GOAL_POST_RADIUS, p.goal_width / 2 + GOAL_POST_RADIUS)
    assert post in p.goal_post_positions
    assert (-post[0], -post[1]) in p.goal_post_positions


@pytest.mark.parametrize(
    "overrides, words",
    [
        ({"ball_decay": 1.5}, ["ball_decay", "1.5"]),
        ({"ball_decay": float("nan")}, ["ball_decay", "nan"]),
        ({"catch_ban_cycle": 2.5}, ["catch_ban_cycle", "2.5"]),
        ({"use_offside": "yes"}, ["use_offside", "yes"]),
        ({"stamina_max": -1}, ["stamina_max", "-1"]),
        ({"collision_model": "bullet"}, ["collision_model", "bullet"]),
        ({"minpower": 200}, ["minpower", "200"]),
        ({"ball_deacy": 0.9}, ["ball_deacy", "0.9"]),
        ({"ball_decay": 0.0}, ["ball_decay", "0.0"]),  # the kick noise divides by it
        ({"maxpower": 0.0}, ["maxpower", "0.0"]),
    ],
)
def test_bad_values_and_names_raise_valueerror_naming_them(overrides, words):
    with pytest.raises(ValueError) as err:
        ServerParams(**overrides)
    for w in words:
        assert w in str(err.value)
    with pytest.raises(ValueError):
        ServerParams().replace(**overrides)


def test_keyword_overrides_and_immutability():
    p = ServerParams(ball_decay=0.9, catch_ban_cycle=3)
    assert p.ball_decay == 0.9 and isinstance(p.catch_ban_cycle, int)
    with pytest.raises(AttributeError):
        p.ball_decay = 0.5  # type: ignore[misc]
    assert p.replace(ball_decay=0.8).ball_decay == 0.8 and p.ball_decay == 0.9


def test_config_files_in_configs_load():
    p = ServerParams.from_toml(ROOT / "configs" / "server" / "reference.toml")
    assert p.ball_rand == 0.0 and p.kick_rand == 0.0 and p.wind_none is True
    q = ServerParams.from_toml(
        ROOT / "configs" / "server" / "pymunk.toml", ball_decay=0.9
    )
    assert q.collision_model == "pymunk" and q.ball_decay == 0.9


def test_toml_with_unknown_name_raises(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text("[server]\nball_speed = 2.0\n")
    with pytest.raises(ValueError, match="ball_speed"):
        ServerParams.from_toml(f)


@pytest.mark.parametrize("name, value", [("kick_off_wait", 5), ("game_over_wait", 0)])
def test_parameters_that_are_not_modelled_are_refused_off_their_default(name, value):
    with pytest.raises(ValueError, match=f"{name} = {value} is not modelled"):
        ServerParams(**{name: value})
    assert getattr(ServerParams(), name) == getattr(
        ServerParams(**{name: getattr(ServerParams(), name)}), name
    )
