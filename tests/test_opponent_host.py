"""The opponents deciding in a worker process (training.opponent_host): the same
trajectories as in the training process, clear errors, a clean close."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from training.batched_vec_env import BatchedSoccerVecEnv
from training.opponent_host import (
    OpponentProcess,
    Opponents,
    pack_actions,
    unpack_actions,
)
from training.train import TrainConfig
from training.vec_env import SoccerVecEnv

POOL = ["action_map", "random", "chaser"]


def _rollout(venv, steps: int, seed: int = 3) -> list:
    """Observations, rewards, dones and the end-of-match infos of ``steps`` steps
    under seeded random (legal) actions."""
    rng = np.random.default_rng(seed)
    out: list = [venv.reset(seed=seed).copy()]
    for _ in range(steps):
        if venv.maskable:
            masks = venv.env_method("action_masks")
            acts = np.array([rng.choice(np.flatnonzero(m)) for m in masks])
        else:
            acts = rng.uniform(-1, 1, (venv.num_envs, *venv.action_space.shape))
            acts = acts.astype(np.float32)
        obs, rew, done, infos = venv.step(acts)
        out += [obs.copy(), rew.copy(), done.copy()]
        out += [
            (k, info["score"], info["opponent"], info["terminal_observation"])
            for k, info in enumerate(infos)
            if info
        ]
    venv.close()
    return out


def _same(a: list, b: list) -> bool:
    if len(a) != len(b):
        return False
    for x, y in zip(a, b):
        if isinstance(x, tuple):
            if x[:3] != y[:3] or not np.array_equal(x[3], y[3]):
                return False
        elif not np.array_equal(x, y):
            return False
    return True


@pytest.mark.parametrize(
    "make",
    [
        pytest.param(
            lambda ow: BatchedSoccerVecEnv(
                "1v1", 4, opponents=POOL, opponent_worker=ow, max_cycles=60
            ),
            id="batched-raw",
        ),
        pytest.param(
            lambda ow: BatchedSoccerVecEnv(
                "1v1", 4, opponents=POOL, opponent_worker=0.5 * ow, max_cycles=60
            ),
            id="batched-raw-half-in-the-worker",
        ),
        pytest.param(
            lambda ow: SoccerVecEnv(
                "1v1",
                3,
                opponents=POOL,
                prior="options",
                opponent_worker=ow,
                max_cycles=60,
            ),
            id="matchgroup-options",
        ),
    ],
)
def test_opponent_worker_gives_the_same_trajectories(make):
    """Several matches end (and draw a new opponent) within the steps compared."""
    here = _rollout(make(False), 150)
    there = _rollout(make(True), 150)
    ends = sum(isinstance(x, tuple) for x in here)
    assert ends >= 6
    assert _same(here, there)
    # the comparison can fail: another seed gives other trajectories
    assert not _same(here, _rollout(make(False), 150, seed=4))


def test_a_reset_while_a_decision_is_pending_drops_it():
    """SB3 resets a vector env whose last step's decisions were never collected: the
    process waits for them and drops them, as the in-process host overwrites them."""
    venvs = [
        BatchedSoccerVecEnv("1v1", 2, opponents=POOL, opponent_worker=ow)
        for ow in (False, True)
    ]
    runs = []
    for venv in venvs:
        rng = np.random.default_rng(0)
        venv.reset(seed=1)
        for _ in range(5):
            venv.step(rng.uniform(-1, 1, (2, *venv.action_space.shape)))
        runs.append(_rollout(venv, 20, seed=2))
    assert _same(*runs)


def test_the_opponent_process_reports_a_bad_spec_and_closes():
    agents = ["left_1", "right_1"]
    proc = OpponentProcess("1v1", 1, "right", agents, {})
    pid = proc.pid
    proc.pick(0, "sb3:/no/such/model.zip", 0)
    proc.submit(np.zeros((1, 2, 1), np.float32))
    with pytest.raises(RuntimeError, match="no saved model at"):
        proc.collect()
    proc.close()
    with pytest.raises(RuntimeError, match="closed"):
        proc.submit(np.zeros((1, 2, 1), np.float32))
    import os

    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)
    # the in-process host raises the error itself
    host = Opponents([None], "right", agents)
    with pytest.raises(ValueError, match="policy spec"):
        host.pick(0, "", 0)


def test_opponent_worker_needs_in_process_matches():
    with pytest.raises(ValueError, match="opponent_worker needs workers=0"):
        SoccerVecEnv("1v1", 2, workers=1, opponent_worker=True)
    cfg = TrainConfig(workers=2, opponent_worker=1.0)
    with pytest.raises(ValueError, match="opponent_worker = 1.0 needs workers = 0"):
        cfg.check()
    with pytest.raises(ValueError, match="opponent_worker = 1.5: must be in"):
        TrainConfig(opponent_worker=1.5).check()
    with pytest.raises(ValueError, match="must be in \\[0, 1\\]"):
        BatchedSoccerVecEnv("1v1", 2, opponent_worker=-0.5)


def test_packed_actions_round_trip():
    agents = ["left_1", "left_2", "right_1", "right_2"]
    acts = [
        {"right_1": np.array([1.0, 2.0], np.float32)},
        {},
        {
            "right_2": np.array([3.0, 4.0], np.float32),
            "right_1": np.zeros(2, np.float32),
        },
    ]
    packed = pack_actions(acts, agents)
    assert packed[0] == "arrays" and packed[1] == [[2], [], [3, 2]]
    back = unpack_actions(packed, agents)
    assert [list(d) for d in back] == [list(d) for d in acts]
    assert all(
        np.array_equal(x[a], y[a]) and x[a].dtype == y[a].dtype
        for x, y in zip(acts, back)
        for a in x
    )
    # discrete ids, or arrays of different shapes, travel as they are
    ints = [{"right_1": 3}, {"right_1": 0}]
    assert unpack_actions(pack_actions(ints, agents), agents) == ints
    mixed = [{"right_1": np.zeros(2)}, {"right_1": np.zeros(3)}]
    assert pack_actions(mixed, agents)[0] == "dicts"


def test_ppo_learns_the_same_weights_with_the_opponent_worker():
    """What ``soccer train`` gets from the configs' opponent worker: the same PPO
    weights as with the opponents in the training process."""
    torch = pytest.importorskip("torch")
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor

    def train(share: float):
        venv = VecMonitor(
            BatchedSoccerVecEnv(
                "1v1", 4, opponents=POOL, opponent_worker=share, max_cycles=40
            )
        )
        model = PPO(
            "MlpPolicy",
            venv,
            n_steps=32,
            batch_size=64,
            n_epochs=1,
            seed=0,
            device="cpu",
            policy_kwargs={"net_arch": [16]},
        )
        model.learn(256)
        venv.close()
        return torch.cat([p.detach().flatten() for p in model.policy.parameters()])

    assert torch.equal(train(0.0), train(0.75))
