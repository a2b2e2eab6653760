"""The map priors' settings ``prior_maps`` and ``prior_goalie_hands``: checked in the
train config, kept in a saved model's sidecar and rebuilt wherever ``sb3:PATH`` loads."""

from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("sb3_contrib")

import agents  # noqa: E402
import soccer_env  # noqa: E402
from agents import arbiter  # noqa: E402
from training.opponents import SB3TeamPolicy, load_model_meta, meta_path  # noqa: E402
from training.priors import make_prior, prior_kwargs  # noqa: E402
from training.train import TrainConfig, algo_class, make_vec_env, save  # noqa: E402


def _grids(prior) -> tuple[int, int, int, int]:
    cfg = prior.map_cfg
    return (cfg.vgrid.n_dir, cfg.vgrid.n_speed, cfg.igrid.n_dir, cfg.igrid.n_mag)


FAST = (36, 6, 36, 9)  # MapConfig.fast()
TEAM = (72, 11, 72, 18)  # MapConfig(): the action-map team's own


def test_the_prior_runs_the_maps_it_is_told():
    env = soccer_env.parallel_env("1v1")
    for name in ("options", "grid", "maps_obs"):
        assert _grids(make_prior(name, env, "left")) == FAST
        assert _grids(make_prior(name, env, "left", maps="fast")) == FAST
        assert _grids(make_prior(name, env, "left", maps="team")) == TEAM
    # the team's grids are the ones the action-map team itself plays with
    team = agents.make_policy("action_map", env=env, side="left")
    assert _grids(team) == TEAM
    # the grid prior's actions are the grid's cells
    assert make_prior("grid", env, "left", maps="team").action_space.n == (
        72 * 11 + 72 * 18
    )


@pytest.mark.parametrize(
    "kw, key",
    [
        ({"prior": "options", "prior_maps": "full"}, "prior_maps"),
        ({"prior": "options", "prior_maps": 1}, "prior_maps"),
        ({"prior": "raw", "prior_maps": "team"}, "prior_maps"),
        ({"prior": "grid", "prior_goalie_hands": True}, "prior_goalie_hands"),
        ({"prior": "options", "prior_goalie_hands": "yes"}, "prior_goalie_hands"),
    ],
)
def test_bad_settings_are_one_line_errors_naming_the_key(kw, key):
    with pytest.raises(ValueError) as exc:
        TrainConfig(**kw).check()
    msg = str(exc.value)
    assert msg.startswith(f"{key} = ") and "\n" not in msg, msg


def test_the_settings_round_trip_through_a_saved_model(tmp_path):
    cfg = TrainConfig(
        scenario="3v3",
        prior="options",
        prior_maps="team",
        prior_goalie_hands=True,
        n_envs=1,
        n_steps=64,
        batch_size=64,
    )
    cfg.check()
    venv = make_vec_env(cfg)
    # the training env's prior runs the team's maps
    train_prior = venv.venv.priors[0]["left"]
    assert _grids(train_prior) == TEAM and train_prior.goalie_hands
    model = algo_class(cfg.resolved_algo)("MlpPolicy", venv, **cfg.ppo_kwargs())
    path = save(model, tmp_path / "m.zip", cfg)
    venv.close()
    meta = load_model_meta(path)
    assert meta["prior_maps"] == "team" and meta["prior_goalie_hands"] is True

    env = soccer_env.parallel_env("3v3", max_cycles=5)
    for pol in (
        SB3TeamPolicy(env, "left", path),
        agents.make_policy(f"sb3:{path}", env=env, side="right"),
        # an already loaded model named by its zip: the sidecar's settings apply
        SB3TeamPolicy(env, "left", str(path), model=model),
    ):
        assert _grids(pol.prior) == TEAM and pol.prior.goalie_hands
    # an explicit setting overrides the sidecar
    pol = SB3TeamPolicy(env, "left", path, prior_maps="fast")
    assert _grids(pol.prior) == FAST
    # the loaded team plays
    obs, _ = env.reset(seed=0)
    team = SB3TeamPolicy(env, "left", path)
    team.reset()
    while env.agents:
        acts = team.act(obs)
        assert set(acts) == {"left_1", "left_2", "left_3"}
        obs, *_ = env.step(acts)

    # the default config's sidecar, and a sidecar written before the keys: fast grids
    cfg_fast = TrainConfig(scenario="3v3", prior="options")
    path_fast = save(model, tmp_path / "f.zip", cfg_fast)
    assert load_model_meta(path_fast)["prior_maps"] == "fast"
    assert _grids(SB3TeamPolicy(env, "left", path_fast).prior) == FAST
    old = {k: v for k, v in meta.items() if not k.startswith("prior_")} | {
        "prior": "options"
    }
    meta_path(path_fast).write_text(json.dumps(old))
    pol = SB3TeamPolicy(env, "left", path_fast)
    assert _grids(pol.prior) == FAST and not pol.prior.goalie_hands
    # a bad sidecar value: the error names the file and the key
    meta_path(path_fast).write_text(json.dumps(old | {"prior_maps": "huge"}))
    with pytest.raises(ValueError, match=r"f\.zip: prior_maps = 'huge'"):
        SB3TeamPolicy(env, "left", path_fast)


def test_prior_kwargs_are_empty_for_the_defaults():
    # the default settings build the prior exactly as before the keys existed
    assert prior_kwargs("options") == {} and prior_kwargs("raw") == {}
    assert prior_kwargs("options", "team", True) == {
        "maps": "team",
        "goalie_hands": True,
    }


def _goalie_at_the_ball():
    """A 3v3 match in play_on with the ball at rest 0.85 m from the left goalie, in
    its penalty area: the arbiter's goalie catches."""
    env = soccer_env.parallel_env("3v3")
    env.reset(seed=3)
    sim = env.sim
    x, y = sim.player_pos[0]
    sim.set_play_mode("play_on")
    sim.place_ball(float(x) + 0.8, float(y) + 0.3)
    obs, *_ = env.step({})
    return env, obs


@pytest.mark.parametrize("maps", ["fast", "team"])
def test_the_goalies_hands_run_the_arbiters_catch_and_clear(maps):
    env, obs = _goalie_at_the_ball()
    runs = {}
    for hands in (False, True):
        pr = make_prior("options", env, "left", maps=maps, goalie_hands=hands)
        pr.reset()
        pr.begin(obs)
        g = pr.agents[0]
        s = pr.situation(g)
        assert s.goalie and s.kickable and arbiter.enter_catch(s)
        assert pr.team.last[g].task == "Catch"  # what the action-map goalie does
        catch_ball = pr.options.index("CatchBall")
        dribble = pr.options.index("Dribble")
        mask = pr.mask(g)
        runs[hands] = (
            bool(mask[catch_ball]),
            env.action_kind.decode(pr.to_env(g, catch_ball)),
            env.action_kind.decode(pr.to_env(g, dribble)),
            pr.team.encode(arbiter.run_catch(s).command),
            pr.team.encode(arbiter.run_clear(s).command),
            pr.team.encode(arbiter.run_dribble(s).command),
        )
    legal, catch_cmd, dribble_cmd, catch, clear, dribble_ = runs[True]
    assert legal  # CatchBall is legal where the hand catch may run
    assert np.array_equal(env.action_kind.encode(catch_cmd), catch)
    assert type(catch_cmd).__name__ == "Catch"
    assert np.array_equal(env.action_kind.encode(dribble_cmd), clear)
    # without the hands: the field players' tasks (the ball kickable: CatchBall is
    # masked and runs no catch; Dribble dribbles)
    legal, catch_cmd, dribble_cmd, *_ = runs[False]
    assert not legal and type(catch_cmd).__name__ != "Catch"
    assert np.array_equal(env.action_kind.encode(dribble_cmd), dribble_)
    assert not np.array_equal(clear, dribble_)


def test_the_field_players_options_ignore_the_goalies_hands():
    env, obs = _goalie_at_the_ball()
    out = []
    for hands in (False, True):
        pr = make_prior("options", env, "left", goalie_hands=hands)
        pr.reset()
        pr.begin(obs)
        out.append(
            [
                (pr.mask(a).tolist(), pr.to_env(a, k).tolist())
                for a in pr.agents[1:]
                for k in range(len(pr.options))
            ]
        )
    assert out[0] == out[1]
