"""The batched decisions are the one-player path, bit for bit, on recorded situations.

The one-player path is the action-map team as it was written first: one team's
observations decoded by ``FullObservation.decode``, its world arranged by
:func:`agents.world.build_world` (ball path and interception steps computed on demand),
then its arbiter. The batched path builds the worlds of many teams of many matches in one
compiled call (:func:`agents.world.build_worlds`, used by ``act``,
:func:`agents.action_map.decide_many`, :func:`agents.action_map.perceive_many` and
:func:`training.priors.begin_many`). On recorded matches — 1v1 (commands and discrete),
3v3 with goalies and set pieces, 11v11, either side, hundreds of cycles each — every
world field, every cached prediction, every task and every command must be the same.
"""

from __future__ import annotations

import numpy as np
import pytest

import agents
import soccer_env
from agents.action_map import ActionMapPolicy, decide_many, perceive_many
from agents.motion import ball_path
from agents.world import build_world, build_worlds

CASES = [  # (scenario, seed, cycles, left, right, overrides)
    ("1v1", 3, 400, "random", "action_map", {}),
    ("1v1", 4, 300, "action_map", "chaser", {"action_kind": "discrete"}),
    ("3v3", 5, 250, "action_map", "random", {}),
    ("3v3", 6, 200, "chaser", "action_map", {}),
    ("11v11", 7, 50, "action_map", "action_map", {}),
]


def _record(scenario, seed, cycles, left, right, overrides) -> list[dict]:
    env = soccer_env.parallel_env(scenario, max_cycles=cycles, **overrides)
    pl = agents.make_policy(left, env=env, side="left", seed=seed)
    pr = agents.make_policy(right, env=env, side="right", seed=seed + 1)
    obs, _ = env.reset(seed=seed)
    pl.reset(seed)
    pr.reset(seed + 1)
    out = []
    while env.agents:
        out.append({a: o.copy() for a, o in obs.items()})
        acts = pl.act(obs)
        acts.update(pr.act(obs))
        obs, *_ = env.step(acts)
    return out


@pytest.fixture(scope="module")
def recorded() -> list[list[dict]]:
    return [_record(*case) for case in CASES]


def _envs() -> list:
    return [
        soccer_env.parallel_env(sc, max_cycles=n, **ov) for sc, _, n, _, _, ov in CASES
    ]


def _bits(x) -> tuple:
    a = np.asarray(x)
    return (a.dtype.str, a.shape, a.tobytes())


WORLD_FIELDS = (
    "ball",
    "ball_vel",
    "us_pos",
    "us_vel",
    "us_body",
    "us_stamina",
    "us_goalie",
    "us_kickable",
    "them_pos",
    "them_vel",
    "them_body",
    "them_goalie",
)


def _same_world(a, b) -> None:
    held = a.held_us or a.held_them
    for f in WORLD_FIELDS:
        assert _bits(getattr(a, f)) == _bits(getattr(b, f)), f
    for f in ("mode", "held_us", "held_them", "agents", "score", "use_offside"):
        assert getattr(a, f) == getattr(b, f), f
        assert type(getattr(a, f)) is type(getattr(b, f)), f
    # the predictions the batched call fills in are those computed on demand
    assert _bits(a.ball_path()) == _bits(b.ball_path())
    for h in (13, 15, 18, 50, 120):  # shorter paths are the first rows of the long one
        vel = np.zeros(2) if held else b.ball_vel
        assert _bits(a.ball_path(h)) == _bits(
            ball_path(b.ball, vel, h, b.model.ball_decay)
        )
    assert _bits(a.intercepts()) == _bits(b.intercepts())
    assert _bits(a.ball_dists()[0]) == _bits(b.ball_dists()[0])
    assert _bits(a.ball_dists()[1]) == _bits(b.ball_dists()[1])
    assert a.offside_line() == b.offside_line()
    assert _bits(a.focus_point()) == _bits(b.focus_point())


def test_batched_worlds_are_build_world(recorded):
    """All teams of all recorded matches at one cycle in one call == each team's
    ``build_world(decode(...))`` (partial teams too: every second agent left out)."""
    envs = _envs()
    worlds = 0
    for t in range(max(len(r) for r in recorded)):
        per_layout: dict = {}
        for env, rec in zip(envs, recorded):
            if t >= len(rec):
                continue
            for side in ("left", "right"):
                team = ActionMapPolicy(env, side)
                agents_ = team.own(rec[t])
                if t % 3 == 1:  # some cycles: part of the team only
                    agents_ = agents_[::2]
                rows = [team.index[a] for a in agents_]
                key = (env.observation_kind.dim, env.observation_kind.slots)
                per_layout.setdefault(key, []).append((team, agents_, rows, rec[t]))
        for batch in per_layout.values():
            team0 = batch[0][0]
            stacked = np.stack([obs[a] for _, ags, _, obs in batch for a in ags])
            got = build_worlds(
                stacked,
                [(rows, team.agents) for team, _, rows, _ in batch],
                team0.obs_kind,
                team0.model,
                True,
            )
            for (team, ags, rows, obs), w in zip(batch, got):
                view = team.decode(obs, ags)
                want = build_world(view, rows, team.agents, team.model, True)
                _same_world(want, w)
                worlds += 1
    assert worlds > 1500


def _one_player(team: ActionMapPolicy, obs: dict) -> dict:
    """The team's actions by the first path: decode + build_world + arbiter."""
    agents_ = team.own(obs)
    if not agents_:
        return {}
    return team.decide(team.decode(obs, agents_), agents_)


@pytest.mark.parametrize("side", ["left", "right"])
def test_batched_commands_are_the_one_player_path(side, recorded):
    """decide_many over every recorded match at once (and ``act``) gives, cycle by
    cycle, the tasks and the actions of the one-player path, bit for bit."""
    envs = _envs()
    single = [ActionMapPolicy(env, side, seed=0) for env in envs]
    batched = [ActionMapPolicy(env, side, seed=0) for env in envs]
    acting = [ActionMapPolicy(env, side, seed=0) for env in envs]
    tasks: dict[str, int] = {}
    for t in range(max(len(r) for r in recorded)):
        live = [i for i, r in enumerate(recorded) if t < len(r)]
        obs = [recorded[i][t] for i in live]
        got = decide_many([batched[i] for i in live], obs)
        for i, o, g in zip(live, obs, got):
            want = _one_player(single[i], o)
            acted = acting[i].act(o)
            assert want.keys() == g.keys() == acted.keys()
            for a in want:
                assert _bits(want[a]) == _bits(g[a]) == _bits(acted[a]), (
                    CASES[i],
                    t,
                    a,
                )
            dw, dg = single[i].last, batched[i].last
            assert [(d.task, d.subtask, d.command) for d in dw.values()] == [
                (d.task, d.subtask, d.command) for d in dg.values()
            ]
            assert _bits(single[i].effort) == _bits(batched[i].effort)
            assert (
                single[i].taker_lock,
                single[i].last_touch_us,
                single[i].catch_ban,
            ) == (batched[i].taker_lock, batched[i].last_touch_us, batched[i].catch_ban)
            for d in dw.values():
                tasks[d.task] = tasks.get(d.task, 0) + 1
    # the situations cover running, kicking, set pieces and the goalie
    for task in ("CatchBall", "MovetoDefloc", "SpecialSituation"):
        assert tasks.get(task, 0) > 20, tasks
    assert (
        sum(tasks.get(k, 0) for k in ("MakeGoal", "Pass", "Dribble", "Clear")) >= 5
    ), tasks
    assert sum(tasks.values()) > 2500


def test_perceive_many_is_perceive(recorded):
    """The priors' batched perception (``perceive_many``) leaves each team as its own
    ``perceive`` does: worlds, team facts and the decisions computed from them."""
    envs = _envs()
    one = [ActionMapPolicy(env, "left") for env in envs]
    many = [ActionMapPolicy(env, "left") for env in envs]
    for t in range(max(len(r) for r in recorded)):
        live = [i for i, r in enumerate(recorded) if t < len(r)]
        obs = [recorded[i][t] for i in live]
        perceive_many([many[i] for i in live], obs)
        for i, o in zip(live, obs):
            ags = one[i].own(o)
            one[i].perceive(one[i].decode(o, ags), ags)
            _same_world(one[i].world, many[i].world)
            a, b = one[i].team, many[i].team
            assert _bits(a.deflocs) == _bits(b.deflocs)
            assert (a.kicker, a.mode_cycles, a.taker_lock) == (
                b.kicker,
                b.mode_cycles,
                b.taker_lock,
            )
            if t % 5 == 0:  # the decisions on demand (not recorded: the memory stays)
                assert [d.command for d in one[i].last.values()] == [
                    d.command for d in many[i].last.values()
                ]


@pytest.mark.parametrize("prior", ["options", "grid", "maps_obs"])
def test_begin_many_is_begin(prior, recorded):
    """The priors of several matches begun in one call give the observations, masks
    and env actions of each prior begun alone."""
    from training.priors import begin_many, make_prior

    cases = [0, 2, 3]  # 1v1, 3v3 twice
    envs = [soccer_env.parallel_env(CASES[i][0], max_cycles=CASES[i][2]) for i in cases]
    one = [make_prior(prior, env, "left") for env in envs]
    many = [make_prior(prior, env, "left") for env in envs]
    rng = np.random.default_rng(0)
    for t in range(200):
        obs = [recorded[i][t] for i in cases]
        for p, o in zip(one, obs):
            p.begin(o)
        begin_many(many, obs)
        for p, q, o in zip(one, many, obs):
            for a in p.agents:
                assert _bits(p.observe(a, o[a])) == _bits(q.observe(a, o[a]))
                m1, m2 = p.mask(a), q.mask(a)
                assert (m1 is None) == (m2 is None)
                if m1 is not None:
                    assert _bits(m1) == _bits(m2)
                    act = int(rng.choice(np.flatnonzero(m1)))
                else:
                    act = p.action_space.sample()
                assert _bits(p.to_env(a, act)) == _bits(q.to_env(a, act))
