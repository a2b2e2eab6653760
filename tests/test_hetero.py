"""The heterogeneous player types against the server's own (hetero.json, game.rcg)."""

from __future__ import annotations

import gzip
import json
import re

import pytest

from soccer_env import hetero
from soccer_env.simulator import Simulator

from .conftest import REFERENCE


@pytest.fixture(scope="module")
def rec() -> dict:
    with gzip.open(REFERENCE / "hetero.json.gz", "rt") as fh:
        return json.load(fh)


def test_seed_1_types_are_the_servers(rec):
    assert (
        hetero.check_player_types(
            rec["player_types"], rec["server_param"], rec["player_param"]
        )
        == []
    )
    types = hetero.generate_player_types(rec["server_param"], rec["player_param"])
    assert [hetero.format_player_type(t) for t in types] == rec["player_types_raw"]


def test_kick_rand_0_types_are_the_servers(rec):
    """With server::kick_rand=0 draws with kick_rand < 0 are rejected: other types."""
    k0 = rec["player_types_kick_rand0_seed1"]
    sp = {**rec["server_param"], "kick_rand": 0}
    assert hetero.check_player_types(k0["player_types"], sp, rec["player_param"]) == []
    types = hetero.generate_player_types(sp, rec["player_param"])
    assert [hetero.format_player_type(t) for t in types] == k0["player_types_raw"]
    assert (
        types[1]["kick_rand"]
        != hetero.generate_player_types(rec["server_param"], rec["player_param"])[1][
            "kick_rand"
        ]
    )


def test_acceptance_rule_holds_for_other_seeds():
    for seed in range(5):
        types = hetero.generate_player_types(seed=seed)
        assert len(types) == 18 and types[0]["player_decay"] == 0.4
        for t in types[1:]:
            real = (
                100.0
                * t["dash_power_rate"]
                * t["effort_max"]
                / (1.0 - t["player_decay"])
            )
            assert 0.75 - 1e-10 < real < t["player_speed_max"] + 1e-10
            assert (
                0.3 <= t["player_decay"] <= 0.5 and 0.6 <= t["kickable_margin"] <= 0.8
            )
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
    assert hetero.assign_first_kick_off(goalie, allow_mult_default_type=True) == [
        0,
        0,
        0,
        0,
    ]
    assert hetero.assign_first_kick_off(goalie, halves=0) == [0, 0, 0, 0]
    # a player the coach substituted keeps his type; the others skip it
    assert hetero.assign_first_kick_off(goalie, [5, None, None, 1]) == [5, 2, 0, 1]
    assert hetero.assign_first_kick_off([False] * 4, pt_max=2) == [0, 0, 1, 1]


def test_player_types_option():
    side, goalie = [1, 1, 1, -1, -1], [True, False, False, True, False]
    assert hetero.resolve_player_types("default", side, goalie) == [0] * 5
    assert hetero.resolve_player_types("hetero", side, goalie) == [0, 1, 2, 0, 1]
    assert hetero.resolve_player_types([3, 4, 5, 6, 17], side, goalie) == [
        3,
        4,
        5,
        6,
        17,
    ]
    with pytest.raises(ValueError, match="lists 2 type ids for 5 players"):
        hetero.resolve_player_types([1, 2], side, goalie)
    with pytest.raises(ValueError, match="18 is not a type id"):
        hetero.resolve_player_types([0, 0, 0, 0, 18], side, goalie)
    with pytest.raises(ValueError, match="'mixed'"):
        hetero.resolve_player_types("mixed", side, goalie)
    from soccer_env.params import ServerParams

    sv = hetero.server_values(ServerParams(kick_rand=0.0))
    assert sv["kick_rand"] == 0.0 and sv["player_speed_max_min"] == 0.75


CHANGE_TYPE = re.compile(r"\(change_player_type (\S+) (\d+) (\d+)\)")


@pytest.mark.skipif(
    not hasattr(Simulator, "set_player_type"), reason="Simulator.set_player_type"
)
def test_per_type_dynamics_replay_the_servers(rec):
    """hetero.json's 45 scenarios (dash, turn at speed, two kicks, 300 dashes; types 0-8)
    replayed with each type's dynamics: every recorded value within its printed digit."""
    from soccer_env import conformance as cf

    types = hetero.generate_player_types(rec["server_param"], rec["player_param"])
    failed = []
    for sc in rec["scenarios"]:
        sim = cf.make_simulator(rec, "rcss", cf.initial_play_mode(rec, sc))
        sim.player_types = types
        states = {s["k"]: s for s in sc["states"]}
        commands = {c["k"]: c for c in sc.get("commands", ())}
        worst = cf._Worst()

        def trainer(text: str) -> None:
            m = CHANGE_TYPE.fullmatch(text.strip())
            if m:  # the trainer's (change_player_type TEAM UNUM TYPE)
                t = int(m.group(3))
                sim.set_player_type(sim.index(m.group(1), int(m.group(2))), types[t], t)
            else:
                sim.trainer(text)

        for text in sc["setup_trainer_commands"]:
            trainer(text)
        sim.time = max(0, int(states[0]["time"]) - 1)
        sim.step()
        cf._compare_state(sim, states[0], worst, False)
        for k in range(int(sc["n_steps"])):
            for text in commands.get(k, {}).get("trainer", ()):
                trainer(text)
            for key, texts in commands.get(k, {}).get("players", {}).items():
                for text in texts:
                    sim.command(sim.index(*cf._player_key(key)), text)
            sim.step()
            if k + 1 in states:
                cf._compare_state(sim, states[k + 1], worst, False)
        assert sim.player_type[0] == sc["player_type_id"]
        if worst.failed:
            failed.append(f"{sc['name']}: {worst.mismatch}")
    assert len(rec["scenarios"]) == 45 and failed == []


def test_env_types_from_a_config():
    from soccer_env.config import make_config
    from soccer_env.params import ServerParams

    cfg = make_config("3v3")
    assert hetero.env_types("default", ServerParams(), cfg) == (None, None)
    table, ids = hetero.env_types("hetero", ServerParams(kick_rand=0.0), cfg)
    assert ids == [0, 1, 2, 0, 1, 2] and len(table) == 18
    assert table == hetero.generate_player_types({"kick_rand": 0.0}, {"random_seed": 1})


@pytest.mark.skipif(
    not hasattr(Simulator, "set_player_type"), reason="Simulator.set_player_type"
)
def test_env_plays_with_heterogeneous_types(tmp_path):
    import numpy as np

    import soccer_env
    from soccer_env.replay import ReplayLog

    env = soccer_env.parallel_env(
        "3v3", max_cycles=20, player_types="hetero", record_rcg=str(tmp_path / "h.rcg")
    )
    env.reset(seed=0)
    sim = env.sim
    table = sim.player_types
    assert sim.player_type.tolist() == [0, 1, 2, 0, 1, 2]
    assert sim.decay[1:].tolist() == [
        table[t]["player_decay"] for t in (0, 1, 2, 0, 1, 2)
    ]
    assert np.allclose(
        sim.kickable_area,
        [0.385 + table[t]["kickable_margin"] for t in (0, 1, 2, 0, 1, 2)],
    )
    while env.agents:
        env.step({a: env.action_space(a).sample() for a in env.agents})
    log = ReplayLog(tmp_path / "h.rcg")
    assert [log.frames[-1].players[("l", u)].type for u in (1, 2, 3)] == [0, 1, 2]
    assert log.player_types[2]["player_decay"] == float(
        hetero.format_value(table[2]["player_decay"])
    )
    env2 = soccer_env.parallel_env("3v3", player_types=[5, 5, 5, 17, 0, 1])
    env2.reset(seed=0)
    assert env2.sim.player_type.tolist() == [5, 5, 5, 17, 0, 1]
    with pytest.raises(ValueError, match="lists 2 type ids for 6 players"):
        soccer_env.parallel_env("3v3", player_types=[1, 2])


@pytest.mark.skipif(
    not hasattr(Simulator, "set_player_type"), reason="Simulator.set_player_type"
)
def test_a_new_type_refills_stamina_and_sets_its_effort():
    types = hetero.generate_player_types(seed=1)
    sim = Simulator(n_left=1, n_right=0, rng=0, play_mode="play_on")
    sim.stamina[0], sim.effort[0], sim.recovery[0] = 100.0, 0.7, 0.6
    sim.set_player_type(0, types[4], 4)
    assert (sim.stamina[0], sim.effort[0], sim.recovery[0]) == (
        8000.0,
        types[4]["effort_max"],
        1.0,
    )
    assert sim.player_type[0] == 4 and sim.psize[0] == types[4]["player_size"]
    with pytest.raises(ValueError, match="no player index 3"):
        sim.set_player_type(3, types[1], 1)
