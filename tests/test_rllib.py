"""The RLlib engine (``soccer train --engine rllib``, training/rllib_*.py).

Fast tests (default run): the MultiAgentEnv wrapper (RLlib's own env check, episode
ends, seeding, infos), the masked module (illegal actions get probability 0), the
self-play snapshot opponent inside the env, configs and errors, the ``rllib:`` prefix.
The slow test trains on a local Ray instance with 2 env runners for a few iterations,
checks that the loss and the weights move, that ``final/`` and a checkpoint are saved,
reloads the checkpoint and plays a match through ``soccer eval``, and resumes the run
(``.ci/run``: ``python -m pytest -q -m slow tests/test_rllib.py``).

Skipped where the ``rllib`` extra is not installed (``pip install -e ".[rllib]"``).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip(
    "ray.rllib", reason="needs the rllib extra: pip install -e '.[rllib]'"
)

import torch  # noqa: E402
from ray.rllib.core.columns import Columns  # noqa: E402
from ray.rllib.utils.pre_checks.env import check_multiagent_environments  # noqa: E402

import agents  # noqa: E402
from training.rllib_config import RLlibTrainConfig, apply_overrides  # noqa: E402
from training.rllib_env import SoccerMultiAgentEnv, policy_mapping_fn  # noqa: E402
from training.rllib_module import MASK_KEY, OBS_KEY, MaskedPPOTorchRLModule, module_spec  # noqa: E402
from training.rllib_policy import RLlibTeamPolicy, resolve_checkpoint  # noqa: E402

SMOKE = {"scenario": "1v1", "env": {"max_cycles": 30}}


def _play(env: SoccerMultiAgentEnv, seed: int, rng_seed: int = 0) -> list:
    """One episode with random actions from a fixed generator: the trace of rewards and
    observation sums, then the last infos, terminateds and truncateds."""
    rng = np.random.default_rng(rng_seed)
    obs, _ = env.reset(seed=seed)
    trace = []
    while True:
        acts = {}
        for a, o in obs.items():
            space = env.action_spaces[a]
            if isinstance(o, dict):  # masked: a legal option
                acts[a] = int(rng.choice(np.flatnonzero(o[MASK_KEY])))
            elif hasattr(space, "n"):  # the discrete action kind
                acts[a] = int(rng.integers(space.n))
            else:
                acts[a] = rng.uniform(space.low, space.high).astype(np.float32)
        obs, rew, term, trunc, info = env.step(acts)
        flat = [o[OBS_KEY] if isinstance(o, dict) else o for o in obs.values()]
        trace.append((tuple(rew.values()), float(np.round(np.sum(flat), 4))))
        if term["__all__"] or trunc["__all__"]:
            return trace + [info, term, trunc]


# ---------------------------------------------------------------------------- env
@pytest.mark.parametrize("prior", ["raw", "options", "grid", "maps_obs"])
def test_env_passes_rllib_check_and_ends_episodes(prior: str) -> None:
    env = SoccerMultiAgentEnv(
        {**SMOKE, "scenario": "3v3", "prior": prior, "opponents": ["chaser"]}
    )
    check_multiagent_environments(env)
    assert env.possible_agents == ["left_1", "left_2", "left_3"]
    assert {policy_mapping_fn(a) for a in env.possible_agents} == {"left"}
    if prior in ("options", "grid"):
        space = env.observation_spaces["left_1"]
        assert set(space.spaces) == {OBS_KEY, MASK_KEY}
        assert space[MASK_KEY].shape == (env.action_spaces["left_1"].n,)
    *steps, info, term, trunc = _play(env, seed=3)
    assert len(steps) == 30  # max_cycles: a timeout, truncated and not terminated
    assert trunc["__all__"] and not term["__all__"]
    for a in env.possible_agents:
        assert set(info[a]) == {"score", "outcome", "opponent"}
        assert info[a]["opponent"] == "chaser"
        ours, theirs = info[a]["score"]
        assert info[a]["outcome"] == int(np.sign(ours - theirs))


def test_discrete_action_kind_gets_a_categorical_module() -> None:
    env = SoccerMultiAgentEnv(
        {**SMOKE, "env": {"max_cycles": 30, "action_kind": "discrete"}}
    )
    space = env.action_spaces["left_1"]
    assert space.__class__.__name__ == "Discrete"
    module = module_spec(env.observation_spaces["left_1"], space, [16]).build()
    obs, _ = env.reset(seed=0)
    out = module.forward_inference({Columns.OBS: torch.as_tensor(obs["left_1"][None])})
    assert out[Columns.ACTION_DIST_INPUTS].shape == (1, space.n)
    *_, info, _, trunc = _play(env, seed=0)
    assert trunc["__all__"]


def test_env_seeding_is_reproducible() -> None:
    a = SoccerMultiAgentEnv({**SMOKE, "opponents": ["random", "chaser"]})
    b = SoccerMultiAgentEnv({**SMOKE, "opponents": ["random", "chaser"]})
    assert _play(a, seed=7)[:-3] == _play(b, seed=7)[:-3]
    assert _play(a, seed=7)[:-3] != _play(a, seed=8)[:-3]


def test_both_sides_learn_with_one_module_each() -> None:
    env = SoccerMultiAgentEnv({**SMOKE, "learners": "both"})
    assert env.opponent_side is None
    assert sorted({policy_mapping_fn(a) for a in env.possible_agents}) == [
        "left",
        "right",
    ]
    obs, _ = env.reset(seed=0)
    assert set(obs) == {"left_1", "right_1"}


def test_env_rejects_bad_config() -> None:
    with pytest.raises(ValueError, match="unknown env_config keys"):
        SoccerMultiAgentEnv({"scenaro": "1v1"})
    with pytest.raises(ValueError, match="learners"):
        SoccerMultiAgentEnv({"learners": "middle"})
    with pytest.raises(ValueError, match="pool is empty"):
        SoccerMultiAgentEnv({**SMOKE, "opponents": []})
    env = SoccerMultiAgentEnv(SMOKE)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="no action for the learning agents"):
        env.step({})


# ---------------------------------------------------------------------------- module
def _masked_module() -> tuple[MaskedPPOTorchRLModule, SoccerMultiAgentEnv]:
    env = SoccerMultiAgentEnv({**SMOKE, "prior": "options"})
    spec = module_spec(
        env.observation_spaces["left_1"], env.action_spaces["left_1"], [16]
    )
    module = spec.build()
    assert isinstance(module, MaskedPPOTorchRLModule)
    return module, env


def test_masked_module_never_picks_an_illegal_action() -> None:
    module, env = _masked_module()
    n = env.action_spaces["left_1"].n
    obs_dim = env.observation_spaces["left_1"][OBS_KEY].shape[0]
    torch.manual_seed(0)
    mask = torch.zeros(256, n)
    mask[:, -1] = 1.0  # TurntoBall is always legal
    mask[torch.rand(256, n) < 0.3] = 1.0
    batch = {Columns.OBS: {OBS_KEY: torch.randn(256, obs_dim), MASK_KEY: mask}}
    out = module.forward_exploration(batch)
    dist = module.get_exploration_action_dist_cls().from_logits(
        out[Columns.ACTION_DIST_INPUTS]
    )
    for _ in range(5):
        a = dist.sample()
        assert bool(mask[torch.arange(256), a].all())
    greedy = dist.to_deterministic().sample()
    assert bool(mask[torch.arange(256), greedy].all())
    train = module.forward_train(
        {Columns.OBS: {OBS_KEY: batch[Columns.OBS][OBS_KEY], MASK_KEY: mask}}
    )
    probs = torch.softmax(train[Columns.ACTION_DIST_INPUTS].detach(), -1)
    assert float(probs[mask == 0].max()) < 1e-6
    values = module.compute_values({Columns.OBS: batch[Columns.OBS]})
    assert values.shape == (256,)


def test_masked_module_needs_the_dict_space() -> None:
    env = SoccerMultiAgentEnv(SMOKE)
    spec = module_spec(env.observation_spaces["left_1"], env.action_spaces["left_1"])
    spec.module_class = MaskedPPOTorchRLModule
    with pytest.raises(ValueError, match="Dict observation space"):
        spec.build()


# ---------------------------------------------------------------------------- self-play
def test_snapshot_opponent_plays_the_learners_weights_inside_the_env() -> None:
    module, _ = _masked_module()
    env = SoccerMultiAgentEnv({**SMOKE, "prior": "options", "hiddens": [16]})
    env.set_snapshots(
        {"snap_1": module.state_dict()}, base=["chaser"], base_weights=[0.0]
    )
    assert env.pool == ["chaser", "snapshot:snap_1"]
    env.reset(seed=0)
    opp = env.opponent
    assert isinstance(opp, RLlibTeamPolicy) and opp.side == "right"
    assert env.opponent_spec == "snapshot:snap_1"
    for key, value in module.state_dict().items():  # the same weights, rebuilt
        assert torch.equal(opp.module.state_dict()[key], value)
    # and it decides what the learner's module decides from the right side's view
    ref = RLlibTeamPolicy(env.env, "right", module=module, prior="options")
    obs = env._obs
    ref.reset(0)
    assert opp.act(obs).keys() == ref.act(obs).keys() == {"right_1"}
    *_, info, _, _ = _play(env, seed=1)
    assert info["left_1"]["opponent"] == "snapshot:snap_1"
    env.set_snapshots({}, base=["chaser"])  # dropped snapshots leave the pool
    assert env.pool == ["chaser"] and not any(
        k.startswith("snapshot:") for k in env._policies
    )


# ---------------------------------------------------------------------------- config
def test_config_files_load_and_check() -> None:
    paths = sorted(
        (Path(__file__).resolve().parents[1] / "configs" / "train").glob("rllib_*.toml")
    )
    assert {p.stem for p in paths} >= {"rllib_smoke", "rllib_3v3", "rllib_1v1_selfplay"}
    for path in paths:
        cfg = RLlibTrainConfig.from_toml(path)
        assert cfg.num_env_runners >= 1 and cfg.train_batch_size >= cfg.minibatch_size
    cfg = apply_overrides(
        RLlibTrainConfig.from_toml("rllib_smoke"), ["num_env_runners=1"]
    )
    assert cfg.num_env_runners == 1
    with pytest.raises(ValueError, match="--set"):
        apply_overrides(cfg, ["n_envs=2"])
    with pytest.raises(ValueError, match="minibatch_size"):
        apply_overrides(cfg, ["minibatch_size=100000"])
    with pytest.raises(ValueError, match="unknown keys"):
        RLlibTrainConfig.from_toml("3v3_raw")  # an SB3 config


def test_train_cli_dispatches_to_rllib(
    capsys: pytest.CaptureFixture, tmp_path: Path
) -> None:
    from training.train import main

    assert main(["--engine", "rllib", "--config", "3v3_raw"]) == 2
    assert "for --engine rllib" in capsys.readouterr().err
    assert (
        main(["--engine", "rllib", "--config", "rllib_smoke", "--set", "prior=none"])
        == 2
    )
    assert "prior 'none'" in capsys.readouterr().err
    run = tmp_path / "rllib_smoke__s0"
    run.mkdir()
    (run / "config.json").write_text("{}")
    assert (
        main(["--engine", "rllib", "--config", "rllib_smoke", "--out", str(tmp_path)])
        == 2
    )
    assert "already holds a run" in capsys.readouterr().err


def test_rllib_prefix_resolves_and_names_a_missing_checkpoint(tmp_path: Path) -> None:
    import soccer_env

    env = soccer_env.parallel_env("1v1")
    with pytest.raises(FileNotFoundError, match="no RLlib checkpoint"):
        agents.make_policy(f"rllib:{tmp_path}/nothing", env=env, side="left")
    with pytest.raises(FileNotFoundError, match="soccer train --engine rllib"):
        resolve_checkpoint(tmp_path)


# ---------------------------------------------------------------------------- training
@pytest.mark.slow
def test_train_two_env_runners_checkpoint_reload_eval_resume(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    from training.evaluate import main as eval_main
    from training.train import main as train_main

    assert (
        train_main(
            [
                "--engine",
                "rllib",
                "--config",
                "rllib_smoke",
                "--out",
                str(tmp_path),
                "--no-progress",
            ]
        )
        == 0
    )
    run = tmp_path / "rllib_smoke__s0"
    rows = [json.loads(x) for x in (run / "train.jsonl").read_text().splitlines()]
    assert [r["timesteps"] for r in rows] == [400, 800, 1200]
    assert all(r["agent_steps"] == 400 for r in rows)  # 2 runners x 200
    losses = [r["left/total_loss"] for r in rows]
    assert all(np.isfinite(losses)) and len(set(losses)) == 3  # the loss moves
    # self-play: snapshots were saved and played against inside the env runners
    assert sorted(p.name for p in (run / "snapshots").iterdir()) == [
        "snap_1200",
        "snap_400",
        "snap_800",
    ]
    drawn = {k for r in rows for k in r["opponents"]}
    assert "chaser" in drawn and any(k.startswith("snapshot:") for k in drawn), drawn
    ev = [json.loads(x) for x in (run / "eval.jsonl").read_text().splitlines()]
    assert [e["timesteps"] for e in ev] == [800] and sum(ev[0]["wdl"]) == 2
    # the checkpoints: final/ and step_800/, each with its sidecar
    for ckpt in (run / "final", run / "checkpoints" / "step_800"):
        path, meta = resolve_checkpoint(ckpt)
        assert meta["prior"] == "raw" and meta["scenario"] == "1v1"
    # the weights moved away from the first snapshot's
    first = RLlibTeamPolicy(_env1v1(), "left", run / "snapshots" / "snap_400").module
    final = RLlibTeamPolicy(_env1v1(), "left", run).module
    diffs = [
        float((first.state_dict()[k] - v).abs().max())
        for k, v in final.state_dict().items()
        if v.dtype.is_floating_point
    ]
    assert max(diffs) > 1e-4
    # reload and play through soccer eval (rllib: prefix via the entry point)
    capsys.readouterr()
    assert (
        eval_main(
            [
                "--left",
                f"rllib:{run}",
                "--right",
                "chaser",
                "--scenario",
                "1v1",
                "--episodes",
                "2",
                "--max-cycles",
                "60",
                "--json",
            ]
        )
        == 0
    )
    out = json.loads(capsys.readouterr().out)
    assert out["episodes"] == 2 and out["wins"] + out["draws"] + out["losses"] == 2
    # resume: the count goes on from the checkpoint's
    assert (
        train_main(
            [
                "--engine",
                "rllib",
                "--config",
                "rllib_smoke",
                "--out",
                str(tmp_path),
                "--resume",
                str(run / "final"),
                "--total-timesteps",
                "1600",
                "--no-progress",
            ]
        )
        == 0
    )
    rows = [json.loads(x) for x in (run / "train.jsonl").read_text().splitlines()]
    assert rows[-1]["timesteps"] == 1600
    assert resolve_checkpoint(run)[1]["timesteps"] == 1600


def _env1v1():
    import soccer_env

    return soccer_env.parallel_env("1v1")


# ---------------------------------------------------------------------------- cluster
def test_cluster_launcher_config_passes_rays_schema() -> None:
    yaml = pytest.importorskip("yaml")
    from ray.autoscaler._private.util import prepare_config, validate_config

    path = Path(__file__).resolve().parents[1] / "configs" / "cluster" / "onprem.yaml"
    cfg = prepare_config(yaml.safe_load(path.read_text()))  # Ray's defaults filled in
    validate_config(cfg)
    assert cfg["provider"]["type"] == "local"
    assert any("soccer-env[rllib]" in c for c in cfg["setup_commands"])


@pytest.mark.slow
def test_train_on_an_existing_two_node_cluster(tmp_path: Path) -> None:
    """--address: the env runners are placed on a second node of a running cluster."""
    import ray
    from ray.cluster_utils import Cluster

    from training.train import main as train_main

    cluster = Cluster(
        initialize_head=True, head_node_args={"num_cpus": 1, "include_dashboard": False}
    )
    try:
        cluster.add_node(num_cpus=2)
        cluster.wait_for_nodes()
        assert (
            train_main(
                [
                    "--engine",
                    "rllib",
                    "--config",
                    "rllib_smoke",
                    "--out",
                    str(tmp_path),
                    "--address",
                    cluster.address,
                    "--no-progress",
                    "--set",
                    "self_play=false",
                    "--set",
                    "total_timesteps=400",
                    "--set",
                    "eval_every=0",
                    "--set",
                    "checkpoint_every=0",
                    "--set",
                    "num_cpus=0",
                ]
            )
            == 0
        )
        assert ray.is_initialized()  # connected, not started: the cluster stays up
        assert len([n for n in ray.nodes() if n["Alive"]]) == 2
        ray.shutdown()
    finally:
        cluster.shutdown()
    run = tmp_path / "rllib_smoke__s0"
    assert resolve_checkpoint(run)[1]["timesteps"] == 400


def test_only_the_rllib_modules_import_ray() -> None:
    """soccer_env, agents and the SB3 side of training run without importing ray."""
    import subprocess
    import sys

    code = (
        "import sys, soccer_env, agents, training.train, training.evaluate, "
        "training.vec_env, training.rllib_config; "
        "assert 'ray' not in sys.modules, sorted(m for m in sys.modules if 'ray' in m)"
    )
    root = Path(__file__).resolve().parents[1]
    subprocess.run([sys.executable, "-c", code], check=True, cwd=root)
