"""Team policies: registry, interface, baselines, team play, the CLI entry points."""

from __future__ import annotations

import numpy as np
import pytest

import agents
import soccer_env
from agents.base import TeamPolicy, nearest_discrete
from agents.motion import make_model
from agents.world import build_world
from soccer_env.observations import RelativeMode


def test_registry_resolves_names():
    assert {"action_map", "chaser", "random"} <= set(agents.list_policies())
    env = soccer_env.parallel_env("1v1")
    with pytest.raises(ValueError, match="unknown policy"):
        agents.make_policy("nope", env=env, side="left")
    with pytest.raises(ValueError, match="side"):
        agents.make_policy("random", env=env, side="middle")
    agents.register_policy("random2", agents.baselines.RandomPolicy)
    assert isinstance(agents.make_policy("random2", env=env, side="right"), TeamPolicy)


@pytest.mark.parametrize("name", ["action_map", "chaser", "random"])
@pytest.mark.parametrize("action_kind", ["commands", "discrete"])
def test_every_policy_returns_valid_actions_for_its_own_team(name, action_kind):
    env = soccer_env.parallel_env("3v3", action_kind=action_kind, max_cycles=40)
    obs, _ = env.reset(seed=1)
    pols = {
        s: agents.make_policy(name, env=env, side=s, seed=3) for s in ("left", "right")
    }
    for p in pols.values():
        p.reset(3)
    for _ in range(40):
        actions = {}
        for side, p in pols.items():
            a = p.act(obs)
            assert set(a) == {x for x in env.agents if x.startswith(side)}
            for agent, act in a.items():
                assert env.action_space(agent).contains(
                    np.asarray(act, dtype=np.float32)
                    if action_kind == "commands"
                    else act
                )
            actions.update(a)
        obs, *_ = env.step(actions)
        if not env.agents:
            break


def test_random_is_seeded_and_chaser_and_action_map_are_deterministic():
    env = soccer_env.parallel_env("3v3")
    obs, _ = env.reset(seed=0)
    for name in ("random", "chaser", "action_map"):
        a = agents.make_policy(name, env=env, side="left", seed=5)
        b = agents.make_policy(name, env=env, side="left", seed=5)
        a.reset(5)
        b.reset(5)
        x, y = a.act(obs), b.act(obs)
        assert all(np.array_equal(x[k], y[k]) for k in x)
    r = agents.make_policy("random", env=env, side="left", seed=5)
    r.reset(6)
    other = r.act(obs)
    a = agents.make_policy("random", env=env, side="left", seed=5)
    a.reset(5)
    assert any(not np.array_equal(other[k], v) for k, v in a.act(obs).items())


def test_world_from_observations_matches_the_simulator():
    """The policy's world model is built from observations alone; it agrees with the
    simulator's state (seen in the team frame)."""
    env = soccer_env.parallel_env("3v3")
    obs, _ = env.reset(seed=2)
    for side, sign in (("left", 1.0), ("right", -1.0)):
        names = [a for a in env.agents if a.startswith(side)]
        view = env.observation_kind.decode(np.stack([obs[a] for a in names]))
        w = build_world(view, list(range(3)), names, make_model(env.params), True)
        idx = [env.possible_agents.index(a) for a in names]
        assert np.allclose(w.us_pos, sign * env.sim.pos[1:][idx], atol=1e-4)
        others = [i for i in range(6) if i not in idx]
        assert np.allclose(w.them_pos, sign * env.sim.pos[1:][others], atol=1e-4)
        assert w.us_goalie.tolist() == [True, False, False]
        assert w.mode is (
            RelativeMode.KICK_OFF_US if side == "left" else RelativeMode.KICK_OFF_THEM
        )


def test_nearest_discrete_command():
    from soccer_env.commands import Dash, Kick, Turn

    env = soccer_env.parallel_env("1v1", action_kind="discrete")
    table = [env.action_kind.decode(i) for i in range(env.action_kind.space.n)]
    assert nearest_discrete(None, table) == 0
    assert table[nearest_discrete(Dash(100.0), table)] == Dash(100.0, 0.0)
    assert table[nearest_discrete(Turn(40.0), table)] == Turn(45.0)
    assert table[nearest_discrete(Kick(90.0, 5.0), table)] == Kick(100.0, 0.0)
    policy = agents.make_policy("chaser", env=env, side="left")
    assert policy.encode(Turn(-80.0)) == table.index(Turn(-90.0))


def test_action_map_scores_against_random_1v1():
    res = agents.play_match(
        "action_map", "random", scenario="1v1", seed=0, max_cycles=400
    )
    assert res["score"][0] >= 1 and res["score"][1] == 0
    assert res["cycles"] == 400 and res["left"] == "action_map"
    assert all(side == "left" for _, side in res["goals"])


def test_action_map_plays_on_the_right_too():
    res = agents.play_match(
        "random", "action_map", scenario="3v3", seed=1, max_cycles=500
    )
    assert res["score"][1] >= 1 and res["score"][0] == 0


def test_action_map_beats_chaser_across_seeds():
    """Five seeded 3v3 matches of 1000 cycles, sides alternating: the goal difference
    per match has a t-based 95% CI above 0 (one score per seed)."""
    from agents.stats import mean_ci_t

    gd = []
    for seed in range(5):
        left, right = (
            ("action_map", "chaser") if seed % 2 == 0 else ("chaser", "action_map")
        )
        res = agents.play_match(left, right, scenario="3v3", seed=seed, max_cycles=1000)
        ours, theirs = res["score"] if seed % 2 == 0 else res["score"][::-1]
        gd.append(ours - theirs)
    mean, (lo, hi) = mean_ci_t(gd)
    assert lo > 0.0, (gd, mean, lo, hi)


def test_chaser_runs_to_the_ball_and_shoots():
    res = agents.play_match("chaser", "random", scenario="1v1", seed=0, max_cycles=400)
    assert res["score"][0] >= 1


@pytest.mark.slow
@pytest.mark.parametrize("opp", ["random", "chaser"])
def test_action_map_beats_both_baselines_in_11v11(opp):
    from agents.stats import mean_ci_t

    gd = []
    for seed in range(5):
        left, right = ("action_map", opp) if seed % 2 == 0 else (opp, "action_map")
        res = agents.play_match(
            left, right, scenario="11v11", seed=seed, max_cycles=1500
        )
        ours, theirs = res["score"] if seed % 2 == 0 else res["score"][::-1]
        gd.append(ours - theirs)
    assert mean_ci_t(gd)[1][0] > 0.0, gd


def test_rollout_cli(capsys, tmp_path):
    from agents.cli import rollout_main

    assert (
        rollout_main(
            [
                "--scenario",
                "1v1",
                "--left",
                "action_map",
                "--right",
                "random",
                "--cycles",
                "150",
                "--quiet",
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "action_map" in out and "random" in out and "150 steps" in out
    assert rollout_main(["--scenario", "nope", "--quiet"]) == 2


def test_maps_cli_draws_the_maps(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    from agents.cli import maps_main

    rc = maps_main(
        [
            "--scenario",
            "1v1",
            "--cycle",
            "3",
            "--player",
            "left_1",
            "--out",
            str(tmp_path),
            "--maps",
            "GotoBall;filter(GotoBall, 11);MakeGoal",
            "--name",
            "fig.png",
        ]
    )
    assert rc == 0 and (tmp_path / "fig.png").stat().st_size > 1000
    rc = maps_main(
        [
            "--scenario",
            "1v1",
            "--cycle",
            "5",
            "--player",
            "right_1",
            "--out",
            str(tmp_path / "all"),
            "--maps",
            "GotoBall;CatchBall;AvoidOpp_1",
        ]
    )
    assert rc == 0
    assert (
        len(list((tmp_path / "all").glob("right_1_c5_*.png"))) == 4
    )  # 3 maps, overview
    assert (
        maps_main(
            [
                "--scenario",
                "1v1",
                "--cycle",
                "1",
                "--player",
                "left_9",
                "--out",
                str(tmp_path),
            ]
        )
        == 2
    )
