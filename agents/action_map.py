"""``action_map``: the CAT Finland team (Riekki et al. 1998) as a team policy.

Every cycle, from the team's "full" observations alone:

1. :func:`~agents.world.build_world` — one batched decode into a team-frame world model;
   ball prediction and every player's interception step, once for the team.
2. Team facts (:class:`~agents.arbiter.TeamShared`): default locations that shift with
   the ball (:class:`~agents.formation.Formation`), the designated set-piece kicker,
   and three things the observation does not show and the team remembers from its own
   commands: who played the ball last (the back-pass rule for the goalie's catch), the
   set-piece taker who may not touch the ball again before somebody else, the goalie's
   catch ban.
3. Per player: the :class:`~agents.arbiter.Arbiter` picks the task; the task's
   composite action map (:mod:`agents.composites`) is built from the primitive maps
   (:mod:`agents.primitives`) and its heaviest action becomes a turn, dash, kick or catch
   (:mod:`agents.control`), encoded in the env's action kind.

The effort (which the observation does not show) is tracked from the observed stamina
with the server's rule. ``policy.last`` keeps the decisions of the last cycle (task,
map, chosen cell) for inspection (``soccer maps``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from agents.arbiter import (
    OUR_SET_PLAYS,
    Arbiter,
    ArbiterConfig,
    Decision,
    TeamShared,
)
from agents.base import TeamPolicy
from agents.formation import Formation
from agents.motion import make_model
from agents.primitives import MapConfig, MapContext
from agents.world import World, build_world, build_worlds, layout_key, world_constants
from soccer_env import commands
from soccer_env.observations import RelativeMode

_hypot = np.hypot
TOUCH_NOISE = 0.06  # ball velocity change beyond ball_rand·|v| that counts as a touch


class ActionMapPolicy(TeamPolicy):
    """The action-map team (module docs).

    Args:
        env, side, seed: as :class:`~agents.base.TeamPolicy` (the team is deterministic
            given its observations; the seed is kept for the interface).
        maps: map configuration (grids, horizons, filters); ``MapConfig.fast()`` for the
            reduced grids.
        arbiter: task thresholds.
    """

    name = "action_map"

    def __init__(
        self,
        env: Any,
        side: str,
        seed: int | None = None,
        maps: MapConfig | None = None,
        arbiter: ArbiterConfig | None = None,
    ) -> None:
        super().__init__(env, side, seed)
        self.model = make_model(self.params)
        self.map_cfg = maps or MapConfig()
        self.arbiter = Arbiter(arbiter)
        self.formation: Formation | None = None  # built from the observed goalie flags
        self.index = {a: k for k, a in enumerate(self.agents)}
        self._world_constants: tuple[np.ndarray, np.ndarray] | None = None
        self._mem_consts: tuple | None = None
        self.reset(seed)

    def reset(self, seed: int | None = None) -> None:
        super().reset(seed)
        n = len(self.agents)
        self.prev_task: list[str | None] = [None] * n
        self.effort = np.full(n, self.model.effort_max)
        self.last_stamina = np.full(n, self.model.stamina_max)
        self.mode: RelativeMode | None = None  # the mode of the last perceived cycle
        self.mode_cycles = 0
        self.taker_lock = -1
        self.last_touch_us = False
        self.catch_ban = 0
        self.kicked: set[int] = set()
        self.stuck_ref = np.zeros(2)
        self.stuck_count = 0
        self.prev_world: World | None = None
        self._last: dict[str, Decision] | None = {}
        self._pending: list[tuple[str, int]] = []
        self.world: World | None = None
        self.team: TeamShared | None = None

    # ----------------------------------------------------------------------- the cycle
    def act(self, observations: Mapping[str, np.ndarray]) -> dict[str, Any]:
        agents = self.own(observations)
        if not agents:
            return {}
        if layout_key(self.obs_kind) is None:
            return self.decide(self.decode(observations, agents), agents)
        w = self._worlds(np.stack([observations[a] for a in agents]), [self], [agents])[
            0
        ]
        self._perceived(w, agents)
        return self._commands()

    def _commands(self) -> dict[str, Any]:
        """The perceived cycle's decisions, sent (recorded) and encoded."""
        return {
            a: self.encode(d.command) for a, d in self._decisions(record=True).items()
        }

    @staticmethod
    def _worlds(
        obs: np.ndarray, teams: Sequence[ActionMapPolicy], agents: Sequence[list[str]]
    ) -> list[World]:
        """The worlds of ``teams`` (one observation layout) from their agents' stacked
        observations (:func:`~agents.world.build_worlds`)."""
        p = teams[0]
        if p._world_constants is None:
            p._world_constants = world_constants(p.obs_kind, p.model)
        return build_worlds(
            obs,
            [([t.index[a] for a in ags], t.agents) for t, ags in zip(teams, agents)],
            p.obs_kind,
            p.model,
            bool(p.params.use_offside),
            p._world_constants,
        )

    def decide(self, view: Any, agents: list[str], start: int = 0) -> dict[str, Any]:
        """The cycle's actions from the decoded observations of ``agents`` (rows
        ``start``, ``start + 1``, ... of ``view``; see :func:`decide_many`)."""
        self.perceive(view, agents, start)
        return self._commands()

    # ----------------------------------------------------------------------- perception
    def perceive(self, view: Any, agents: list[str], start: int = 0) -> None:
        """The first half of the cycle: world model, team memory and team facts
        (``world``, ``team``) from the decoded observations, without deciding.

        Whoever then sends the players' commands reports them with :meth:`record`
        (the team remembers its kicks and catches); :attr:`last` computes the
        arbiter's decisions of the cycle when it is first read."""
        rows = [self.index[a] for a in agents]
        w = build_world(
            view, rows, self.agents, self.model, bool(self.params.use_offside), start
        )
        self._perceived(w, agents)

    def _perceived(self, w: World, agents: list[str]) -> None:
        """:meth:`perceive` from the cycle's world model ``w`` of ``agents``."""
        self.world = w
        self._update_memory(w)
        self.team = self._team(w)
        self.kicked = set()
        self._pending = [(a, self.index[a]) for a in agents]
        self._last = None
        self.prev_world = w

    def perceive_observations(self, observations: Mapping[str, np.ndarray]) -> None:
        """:meth:`perceive` from the env's observation dict (nothing without our agents)."""
        agents = self.own(observations)
        if agents and layout_key(self.obs_kind) is not None:
            obs = np.stack([observations[a] for a in agents])
            self._perceived(self._worlds(obs, [self], [agents])[0], agents)
        elif agents:
            self.perceive(self.decode(observations, agents), agents)
        else:
            self._pending, self._last = [], {}

    def record(self, agent: str, cmd: commands.PlayerCommand | None) -> None:
        """Remember the command ``agent`` sends this cycle: a kick of a kickable ball
        (the last touch, a set-piece taker) or a catch (the catch ban)."""
        w = self.world
        k = self.index[agent]
        if isinstance(cmd, commands.Kick) and w is not None and w.us_kickable[k]:
            self.kicked.add(k)
            if w.mode in OUR_SET_PLAYS or (
                w.mode == RelativeMode.FREE_KICK_US and w.held_us
            ):
                self.taker_lock = k
        if isinstance(cmd, commands.Catch):
            self.catch_ban = int(self.params.catch_ban_cycle) + 1

    def _decisions(self, record: bool) -> dict[str, Decision]:
        """The arbiter's decisions of the perceived cycle (``record``: the team sends
        them, so they enter its memory)."""
        w, team = self.world, self.team
        self._last = last = {}
        for a, k in self._pending:
            if w is None or team is None:
                raise RuntimeError(
                    "the policy has agents to decide for but no perceived cycle: call "
                    "perceive (or perceive_observations) first"
                )
            ctx = MapContext(w, k, self.map_cfg, float(self.effort[k]))
            d = self.arbiter.decide(ctx, team, k, self.prev_task[k])
            self.prev_task[k] = d.task
            last[a] = d
            if record:
                self.record(a, d.command)
        return last

    @property
    def last(self) -> dict[str, Decision]:
        """The decisions of the last cycle (task, map, chosen cell) by agent; after
        :meth:`perceive` alone they are computed when first read (and not recorded)."""
        if self._last is None:
            return self._decisions(record=False)
        return self._last

    def context(self, agent: str) -> MapContext:
        """The map context of one of our agents in the last observed cycle."""
        if self.world is None:
            raise RuntimeError("context() before the first act()")
        k = self.index[agent]
        return MapContext(self.world, k, self.map_cfg, float(self.effort[k]))

    # ----------------------------------------------------------------------- memory
    def _memory_constants(self) -> tuple:
        """The model's constants of :meth:`_update_memory` (computed once per model)."""
        c = self._mem_consts
        if c is None or c[0] is not self.model or c[1] is not self.params:
            m, p = self.model, self.params
            c = self._mem_consts = (
                m,
                p,
                m.effort_dec_thr * m.stamina_max,
                m.effort_inc_thr * m.stamina_max,
                m.effort_min,
                m.effort_dec,
                m.effort_max,
                m.effort_inc,
                m.stamina_inc_max,
                p.ball_stuck_area,
                p.drop_ball_time,
                m.ball_decay,
                m.kickable_area + 0.2,
            )
        return c

    def _update_memory(self, w: World) -> None:
        (_, _, low, high, e_min, e_dec, e_max, e_inc, inc_max, stuck_area, drop_time,
         _, _) = self._memory_constants()  # fmt: skip
        # effort from the stamina (Player::updateStamina), recovery at half time
        st = w.us_stamina
        effort = self.effort.tolist()
        for k, (s, last) in enumerate(zip(st.tolist(), self.last_stamina.tolist())):
            e = effort[k]
            if s <= low:
                e = max(e_min, e - e_dec)
            if s >= high:
                e = min(e_max, e + e_inc)
            if s > last + inc_max + 1.0:
                e = e_max
            effort[k] = e
        self.effort = np.array(effort, dtype=np.float64)
        self.last_stamina = st.copy()
        # play mode clock
        mode = w.mode
        play_on = mode == RelativeMode.PLAY_ON
        if mode != self.mode:
            self.mode = mode
            self.mode_cycles = 0
            if not play_on:
                self.taker_lock = -1
                self.last_touch_us = False
        else:
            self.mode_cycles += 1
        self.catch_ban = max(0, self.catch_ban - 1)
        # BallStuckRef: a ball kept within ball_stuck_area for drop_ball_time cycles is
        # dropped (play goes on at once, so the mode never shows it): that resets the
        # referee's memory of the set-piece taker and of the last passer
        bx, by = w.ball.tolist()
        sx, sy = self.stuck_ref.tolist()
        if not play_on or math.hypot(bx - sx, by - sy) > stuck_area:
            self.stuck_ref, self.stuck_count = w.ball.copy(), 0
        else:
            self.stuck_count += 1
            if drop_time > 0 and self.stuck_count >= drop_time:
                self.stuck_ref, self.stuck_count = w.ball.copy(), 0
                self.taker_lock = -1
                self.last_touch_us = False
        # who played the ball last: our kicks are known, other touches are inferred from
        # a ball velocity the free-ball model does not explain
        touch_us, touch_them = self._touches(self.prev_world, w)
        ours_kicked = self.kicked
        any_us, any_them = any(touch_us), any(touch_them)
        if ours_kicked or any_us:
            self.last_touch_us = True
        if any_them and not ours_kicked:
            self.last_touch_us = False
        if w.held_them:
            self.last_touch_us = False
        # the set-piece taker is free once somebody else has played the ball
        lock = self.taker_lock
        if lock >= 0:
            others = ours_kicked - {lock}
            if touch_us:
                touch_us[lock] = False
            if others or any(touch_us) or any_them:
                self.taker_lock = -1

    def _touches(self, prev: World | None, w: World) -> tuple[list[bool], list[bool]]:
        """Players (ours, theirs) who may have touched the ball in the last cycle: near
        it while its velocity changed beyond the ball noise (``[]``: nobody)."""
        if prev is None or w.held_us or w.held_them or prev.n_them != w.n_them:
            return [], []
        c = self._memory_constants()
        decay, reach = c[11], c[12]
        # the same float operations as on the arrays (hypot: numpy's, on floats)
        pvx, pvy = prev.ball_vel.tolist()
        wvx, wvy = w.ball_vel.tolist()
        change = float(_hypot(wvx - pvx * decay, wvy - pvy * decay))
        speed = float(_hypot(pvx, pvy))
        if not change > TOUCH_NOISE * speed + 0.03:
            return [], []
        d_us, d_them = prev.ball_dists()
        near_us = (d_us <= reach).tolist()
        near_them = (d_them <= reach).tolist() if prev.n_them else []
        return near_us, near_them

    def _team(self, w: World) -> TeamShared:
        goalie = w.us_goalie.tolist()
        if self.formation is None or self.formation.goalie.tolist() != goalie:
            self.formation = Formation(w.us_goalie, self.model.goal_half_width)
        focus = w.focus_point() if w.mode == RelativeMode.PLAY_ON else w.ball
        t = w.intercepts().tolist()
        we_own = bool(min(t[: w.n_us]) < (min(t[w.n_us :]) if w.n_them else math.inf))
        deflocs = self.formation.locations(focus, w.offside_line(), we_own)
        return TeamShared(
            world=w,
            formation=self.formation,
            kicker=designated_kicker(w),
            deflocs=deflocs,
            mode_cycles=self.mode_cycles,
            taker_lock=self.taker_lock,
            last_touch_us=self.last_touch_us,
            catch_ban=self.catch_ban,
        )


def decide_many(
    policies: Sequence[Any], observations: Sequence[Mapping[str, np.ndarray]]
) -> list[dict[str, Any]]:
    """Actions of several team policies, each in its own match, in one call.

    ``policies[i]`` acts on ``observations[i]`` (``None``: no policy, ``{}``). The
    action-map teams' world models of all matches are built in one compiled call per
    observation layout (:func:`~agents.world.build_worlds`) and each team then decides
    on its own; other policies act as usual. The result is exactly
    ``[p.act(obs) for p, obs in zip(...)]``.
    """
    out: list[dict[str, Any] | None] = [None] * len(policies)
    batches: dict[tuple, list[tuple[int, ActionMapPolicy, list[str]]]] = {}
    for i, (pol, obs) in enumerate(zip(policies, observations)):
        if pol is None:
            out[i] = {}
            continue
        key = layout_key(pol.obs_kind) if type(pol).act is ActionMapPolicy.act else None
        if key is None:
            out[i] = pol.act(obs)
            continue
        agents = pol.own(obs)
        if agents:
            batches.setdefault(key, []).append((i, pol, agents))
        else:
            out[i] = {}
    for batch in batches.values():
        stacked = np.stack(
            [observations[i][a] for i, _, agents in batch for a in agents]
        )
        worlds = ActionMapPolicy._worlds(
            stacked, [p for _, p, _ in batch], [agents for _, _, agents in batch]
        )
        for (i, pol, agents), w in zip(batch, worlds):
            pol._perceived(w, agents)
            out[i] = pol._commands()
    return out  # type: ignore[return-value]


def perceive_many(
    teams: Sequence[ActionMapPolicy], observations: Sequence[Mapping[str, np.ndarray]]
) -> None:
    """:meth:`ActionMapPolicy.perceive_observations` of several teams, each in its own
    match (``teams[i]`` perceives ``observations[i]``), their world models built in one
    compiled call per observation layout; the same state results as one by one."""
    batches: dict[tuple, list[tuple[ActionMapPolicy, list[str], Mapping]]] = {}
    for pol, obs in zip(teams, observations):
        agents = pol.own(obs)
        key = None
        if (
            agents
            and type(pol).perceive_observations is ActionMapPolicy.perceive_observations
        ):
            key = layout_key(pol.obs_kind)
        if key is None:
            pol.perceive_observations(obs)
        else:
            batches.setdefault(key, []).append((pol, agents, obs))
    for batch in batches.values():
        stacked = np.stack([obs[a] for _, agents, obs in batch for a in agents])
        worlds = ActionMapPolicy._worlds(
            stacked, [p for p, _, _ in batch], [agents for _, agents, _ in batch]
        )
        for (pol, agents, _), w in zip(batch, worlds):
            pol._perceived(w, agents)


def designated_kicker(w: World) -> int:
    """Our set-piece kicker: the goalie for goal kicks and balls it holds, otherwise the
    field player nearest the ball (lowest uniform number on a tie)."""
    goalie = w.us_goalie.tolist()
    goalies = [k for k, g in enumerate(goalie) if g]
    if goalies and (w.mode == RelativeMode.GOAL_KICK_US or w.held_us):
        return goalies[0]
    d = w.ball_dists()[0].tolist()
    field = [k for k, g in enumerate(goalie) if not g]
    if field:
        return min(field, key=d.__getitem__)  # the first of the nearest, as argmin
    return min(range(len(d)), key=d.__getitem__) if d else -1


__all__ = ["ActionMapPolicy", "decide_many", "designated_kicker", "perceive_many"]
