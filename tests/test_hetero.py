"""The heterogeneous player types against the server's own (hetero.json, game.rcg)."""

from __future__ import annotations

import gzip
import json

import pytest

from soccer_env import hetero

from .conftest import REFERENCE


@pytest.fixture(scope="module")
def rec() -> dict:
    with gzip.open(REFERENCE / "hetero.json.gz", "rt") as fh:
        return json.load(fh)


def test_seed_1_types_are_the_servers(rec):
    assert hetero.check_player_types(rec["player_types"], rec["server_param"], rec["player_param"]) == []
    types = hetero.generate_player_types(rec["server_param"], rec["player_param"])
    assert [hetero.format_player_type(t) for t in types] == rec["player_types_raw"]


def test_kick_rand_0_types_are_the_servers(rec):
    """With server::kick_rand=0 draws with kick_rand < 0 are rejected: other types."""
    k0 = rec["player_types_kick_rand0_seed1"]
    sp = {**rec["server_param"], "kick_rand": 0}
    assert hetero.check_player_types(k0["player_types"], sp, rec["player_param"]) == []
    types = hetero.generate_player_types(sp, rec["player_param"])
    assert [hetero.format_player_type(t) for t in types] == k0["player_types_raw"]
    assert types[1]["kick_rand"] != hetero.generate_player_types(rec["server_param"], rec["player_param"])[1]["kick_rand"]


def test_acceptance_rule_holds_for_other_seeds():
    for seed in range(5):
        types = hetero.generate_player_types(seed=seed)
        assert len(types) == 18 and types[0]["player_decay"] == 0.4
        for t in types[1:]:
            real = 100.0 * t["dash_power_rate"] * t["effort_max"] / (1.0 - t["player_decay"])
            assert 0.75 - 1e-10 < real < t["player_speed_max"] + 1e-10
            assert 0.3 <= t["player_decay"] <= 0.5 and 0.6 <= t["kickable_margin"] <= 0.8
            assert 1.0 <= t["catchable_area_l_stretch"] <= 1.3 and t["kick_rand"] >= 0.0
    assert hetero.generate_player_types(seed=1) != hetero.generate_player_types(seed=2)


def test_engine_is_std_mt19937():
    # the 10000th output of a default-seeded std::mt19937 is 4123659995 (C++11 [rand.predef])
    eng = hetero.Mt19937Uniform(5489)
    for _ in range(9999):
        eng.next_u32()
    assert eng.next_u32() == 4123659995


def test_random_seed_is_required():
    with pytest.raises(ValueError, match="random_seed is -1"):
        hetero.generate_player_types(player_param={"random_seed": -1})


def test_parse_round_trip(rec):
    raw = rec["player_types_raw"][5]
    assert hetero.format_player_type(hetero.parse_player_type(raw)) == raw


def test_first_kick_off_assignment():
    """Team::assignPlayerTypes: distinct types, the goalie first, then uniform order."""
    goalie = [False, False, True, False]
    assert hetero.assign_first_kick_off(goalie) == [1, 2, 0, 3]
    assert hetero.assign_first_kick_off([True] + [False] * 10) == list(range(11))
    assert hetero.assign_first_kick_off(goalie, allow_mult_default_type=True) == [0, 0, 0, 0]
    assert hetero.assign_first_kick_off(goalie, halves=0) == [0, 0, 0, 0]
    # a player the coach substituted keeps his type; the others skip it
    assert hetero.assign_first_kick_off(goalie, [5, None, None, 1]) == [5, 2, 0, 1]
    assert hetero.assign_first_kick_off([False] * 4, pt_max=2) == [0, 0, 1, 1]


def test_player_types_option():
    side, goalie = [1, 1, 1, -1, -1], [True, False, False, True, False]
    assert hetero.resolve_player_types("default", side, goalie) == [0] * 5
    assert hetero.resolve_player_types("hetero", side, goalie) == [0, 1, 2, 0, 1]
    assert hetero.resolve_player_types([3, 4, 5, 6, 17], side, goalie) == [3, 4, 5, 6, 17]
    with pytest.raises(ValueError, match="lists 2 type ids for 5 players"):
        hetero.resolve_player_types([1, 2], side, goalie)
    with pytest.raises(ValueError, match="18 is not a type id"):
        hetero.resolve_player_types([0, 0, 0, 0, 18], side, goalie)
    with pytest.raises(ValueError, match="'mixed'"):
        hetero.resolve_player_types("mixed", side, goalie)
    from soccer_env.params import ServerParams

    sv = hetero.server_values(ServerParams(kick_rand=0.0))
    assert sv["kick_rand"] == 0.0 and sv["player_speed_max_min"] == 0.75
