"""``action_map:see``: the action-map team playing from the soccer server's senses.

The env may give both teams the "full" observation; this team ignores it (beyond which
of its agents are on the pitch) and gives itself the senses a RoboCup client gets:

* **Senses.** :class:`TeamSenses` is the memory of :mod:`soccer_env.obs_see` run by the
  team itself on the match's simulator, for its own players only: a see message every
  1–3 cycles by view width (:class:`soccer_env.sensors.Senses`, synch_see timing), a
  sense_body every cycle, the referee's play mode by ear. Self-localisation from the
  seen flags, ball and player slots with ages, dead reckoning by the server's dynamics
  between sightings, forgetting after :data:`soccer_env.obs_see.MAX_AGE` cycles — all
  of it the obs_see memory. The random parts of every see (the 20–40 m unum and
  velocity drop-outs) are drawn from the team's own generator, seeded from the match
  seed (:meth:`SeeActionMapPolicy.reset`), so the match's simulator stream is untouched
  and a seed gives the same match.
* **View and neck** stay fixed: normal view (120°, a see every 2nd cycle), neck 0 (the
  env's action kinds without senses have no ``turn_neck``/``change_view``). The team
  looks around by turning the body: the arbiter's LookAround task.
* **One world per player** (:func:`player_world`): every player's task and action map
  come from a :class:`~agents.world.World` built from its *own* memory — itself where it
  localised itself, the ball and the players where it last saw them, carried on by the
  dynamics; ``ball_pos_count`` / ``self_pos_count`` are the ages of its ball sighting and
  of its last see, so LookAround (:func:`agents.arbiter.enter_lookaround`) fires when the
  ball has not been seen for 10 cycles. An object a player has forgotten or never seen
  is not in its world: opponents it does not remember are left out, a teammate it does
  not remember is where the team's formation put it in the last cycle (its default
  location), a forgotten ball stays where the player last placed it (never its true
  position).
* **Team facts** (formation shift, designated set-piece kicker, default locations, the
  mode clock and who touched the ball last; :class:`~agents.arbiter.TeamShared`) come
  from the team's pooled memory (:func:`pooled_world`): each player's own estimate of
  itself and, per object, the freshest sighting among the players — what players
  sharing their sightings by ``say`` would know.

What the team takes from the simulator beyond the senses: its own players' body and neck
and sense_body (the obs_see memory reads them there), the team's roster (which uniform
is a goalie) and the goalie's catch, announced by the referee (``goalie_catch_ball_l``).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, cast

import numpy as np

from agents.action_map import ActionMapPolicy
from agents.arbiter import Decision
from agents.formation import Formation
from agents.primitives import MapContext
from agents.world import World
from soccer_env.obs_see import MAX_AGE, SeeObservation, SeeView
from soccer_env.observations import RelativeMode
from soccer_env.sensors import Draws

LOST = MAX_AGE + 1  # the age of something forgotten or never seen
SENSES_STREAM = (
    0x5EE  # the see draws' generator: default_rng([match seed, SENSES_STREAM])
)


class _MatchClock:
    """What the see vector reads of the match (score, steps, truncation length)."""

    __slots__ = ("cycle", "max_cycles", "score")

    def __init__(self, score: tuple[int, int], cycle: int, max_cycles: int) -> None:
        self.score, self.cycle, self.max_cycles = score, cycle, max_cycles


class TeamSenses(SeeObservation):
    """The obs_see memory of one team's players, run by the team on the match's simulator.

    Args:
        roster: the env's roster.
        params: the server parameters.
        players: the simulator indices of the team's players (only they look).
    """

    def __init__(self, roster: Any, params: Any, players: list[int]) -> None:
        super().__init__(roster, params)
        self.mine = np.zeros(self.n, dtype=bool)
        self.mine[players] = True
        self.rng = np.random.default_rng(0)
        self.sim: Any = None

    def start(self, sim: Any, rng: np.random.Generator) -> None:
        """A new episode on ``sim``: fresh senses and empty memories; see draws from
        ``rng``."""
        self.reset(sim, rng)
        self.sim, self.rng = sim, rng
        self._looked = False

    def _due(self, senses: Any, new: int) -> np.ndarray:
        """Only the team's players look: those whose see is due, and every one of them
        once on the first cycle of an episode."""
        if new > 0:
            due = np.flatnonzero(senses.due & self.mine)
        elif not self._looked:
            due = np.flatnonzero(self.mine)
        else:
            due = np.zeros(0, dtype=np.int64)
        self._looked = True
        return due

    def _draws(self, due: np.ndarray) -> Draws:
        """The team's own draws (never the simulator's generator)."""
        return Draws.draw(self.rng, len(due), self.n, False, False)


def player_world(
    v: SeeView,
    row: int,
    k: int,
    mates: list[int],
    model: Any,
    goalie: np.ndarray,
    them_goalie: np.ndarray,
    held: tuple[bool, bool],
    agents: list[str | None],
    use_offside: bool,
    mates_default: np.ndarray,
    fallback: dict[str, np.ndarray],
) -> World:
    """The world of our player ``k`` (uniform index) from its own memory, row ``row`` of
    the decoded see vectors ``v``.

    Args:
        mates: our uniform indices in the order of the player's teammate slots.
        goalie, them_goalie: the goalie flags of our and their uniforms (the roster).
        held: whether our / their goalie holds the ball (announced by the referee).
        mates_default: (n_us, 2) where a teammate the player does not remember is
            placed (the team's default locations).
        fallback: the player's last placement of the ball (``"ball"``, (2,)), kept for
            when it has forgotten it; updated in place.
    """
    n_us = len(agents)
    us_pos = np.array(mates_default, dtype=np.float64)
    us_vel = np.zeros((n_us, 2))
    us_body = np.zeros(n_us)
    us_stamina = np.full(n_us, model.stamina_max)
    known = np.asarray(v.mates_known[row])
    for s, j in enumerate(mates):
        if known[s]:
            us_pos[j] = v.mates_pos[row][s]
            us_vel[j] = v.mates_vel[row][s]
            us_body[j] = v.mates_body[row][s]
    us_pos[k] = v.pos[row]
    us_vel[k] = v.vel[row]
    us_body[k] = v.body[row]
    us_stamina[k] = v.stamina[row]
    us_kickable = np.zeros(n_us, dtype=bool)
    us_kickable[k] = bool(v.kickable[row])
    if v.ball_known[row]:
        ball = np.array(v.ball_pos[row], dtype=np.float64)
        ball_vel = np.array(v.ball_vel[row], dtype=np.float64)
        fallback["ball"][:] = ball
        ball_age = int(v.ball_age[row])
    else:
        ball, ball_vel, ball_age = fallback["ball"].copy(), np.zeros(2), LOST
    opp = np.asarray(v.opps_known[row])
    return World(
        model=model,
        mode=RelativeMode.parse(str(v.play_mode[row])),
        ball=ball,
        ball_vel=ball_vel,
        us_pos=us_pos,
        us_vel=us_vel,
        us_body=us_body,
        us_stamina=us_stamina,
        us_goalie=goalie.copy(),
        us_kickable=us_kickable,
        them_pos=np.ascontiguousarray(v.opps_pos[row][opp], dtype=np.float64),
        them_vel=np.ascontiguousarray(v.opps_vel[row][opp], dtype=np.float64),
        them_body=np.ascontiguousarray(v.opps_body[row][opp], dtype=np.float64),
        them_goalie=them_goalie[opp].copy(),
        held_us=held[0],
        held_them=held[1],
        agents=agents,
        score=(int(v.score_us[row]), int(v.score_them[row])),
        use_offside=use_offside,
        ball_pos_count=ball_age,
        self_pos_count=int(v.see_age[row]) if v.localised[row] else LOST,
    )


def pooled_world(
    worlds: dict[int, World], v: SeeView, rows: dict[int, int], them_goalie: np.ndarray
) -> World:
    """The team's pooled memory: every player's own estimate of itself, the ball of the
    freshest sighting, each opponent as the player who saw it last remembers it.

    Args:
        worlds: each present player's own world, by uniform index.
        v: the decoded see vectors.
        rows: the row of ``v`` of each present player, by uniform index.
        them_goalie: the goalie flags of their uniforms.
    """
    ks = sorted(worlds)
    best = min(ks, key=lambda k: (worlds[k].ball_pos_count, k))
    w = worlds[best]
    us_pos, us_vel, us_body = w.us_pos.copy(), w.us_vel.copy(), w.us_body.copy()
    us_stamina, us_kickable = w.us_stamina.copy(), np.zeros(w.n_us, dtype=bool)
    for k in ks:
        wk = worlds[k]
        us_pos[k], us_vel[k], us_body[k] = wk.us_pos[k], wk.us_vel[k], wk.us_body[k]
        us_stamina[k], us_kickable[k] = wk.us_stamina[k], wk.us_kickable[k]
    r = [rows[k] for k in ks]
    known = np.asarray(v.opps_known)[r]  # (players, opponents)
    age = np.where(known, np.asarray(v.opps_age)[r], np.inf)
    who = np.argmin(age, axis=0)
    seen = known.any(axis=0)
    opp = np.flatnonzero(seen)
    pick = np.asarray(r)[who[opp]]
    return World(
        model=w.model,
        mode=w.mode,
        ball=w.ball.copy(),
        ball_vel=w.ball_vel.copy(),
        us_pos=us_pos,
        us_vel=us_vel,
        us_body=us_body,
        us_stamina=us_stamina,
        us_goalie=w.us_goalie.copy(),
        us_kickable=us_kickable,
        them_pos=np.ascontiguousarray(
            np.asarray(v.opps_pos)[pick, opp], dtype=np.float64
        ),
        them_vel=np.ascontiguousarray(
            np.asarray(v.opps_vel)[pick, opp], dtype=np.float64
        ),
        them_body=np.ascontiguousarray(
            np.asarray(v.opps_body)[pick, opp], dtype=np.float64
        ),
        them_goalie=them_goalie[opp].copy(),
        held_us=w.held_us,
        held_them=w.held_them,
        agents=w.agents,
        score=w.score,
        use_offside=w.use_offside,
        ball_pos_count=w.ball_pos_count,
        self_pos_count=0,
    )


class SeeActionMapPolicy(ActionMapPolicy):
    """The action-map team from its own senses (module docs); ``make_policy("action_map:see")``.

    Args:
        env, side, seed, maps, arbiter: as :class:`~agents.action_map.ActionMapPolicy`;
            ``seed`` (the match seed) also seeds the see draws.
    """

    name = "action_map:see"

    def __init__(self, env: Any, side: str, seed: int | None = None, **kw: Any) -> None:
        self.worlds: dict[int, World] = {}
        super().__init__(env, side, seed, **kw)
        e = self.env
        self._gidx = [e.possible_agents.index(a) for a in self.agents]
        self.senses = TeamSenses(e.roster, self.params, self._gidx)
        others = [i for i, a in enumerate(e.possible_agents) if a not in self.agents]
        self._others = others
        self._mates = {
            k: [j for j in range(len(self.agents)) if j != k]
            for k in range(len(self.agents))
        }
        self._sim: Any = None

    def reset(self, seed: int | None = None) -> None:
        super().reset(seed)
        s = self.seed if seed is None else seed
        self.see_rng = np.random.default_rng(
            [0 if s is None else int(s), SENSES_STREAM]
        )
        self._sim = None
        self._steps = 0
        self.worlds = {}
        self.views: SeeView | None = None

    def act(self, observations: Mapping[str, np.ndarray]) -> dict[str, Any]:
        agents = self.own(observations)
        if not agents:
            return {}
        self.perceive_senses(agents)
        return {
            a: self.encode(d.command) for a, d in self._decisions(record=True).items()
        }

    def decide(self, view: Any, agents: list[str], start: int = 0) -> dict[str, Any]:
        """Decide from the team's own senses (``view`` is ignored)."""
        self.perceive_senses(agents)
        return {
            a: self.encode(d.command) for a, d in self._decisions(record=True).items()
        }

    def perceive(self, view: Any, agents: list[str], start: int = 0) -> None:
        """Perceive from the team's own senses (``view`` is ignored)."""
        self.perceive_senses(agents)

    # ----------------------------------------------------------------------- perception
    def perceive_senses(self, agents: list[str]) -> None:
        """The cycle's senses, each player's world, the pooled team world and the team
        facts (``worlds``, ``world``, ``team``)."""
        e = self.env
        sim = e.sim
        if sim is None:
            raise RuntimeError("action_map:see acts before the env was reset")
        if sim is not self._sim:  # a new episode (or a restored state): fresh senses
            self._sim = sim
            self._steps = 0
            self.senses.start(sim, self.see_rng)
            n_us = len(self.agents)
            self._fallback = {k: {"ball": np.zeros(2)} for k in range(n_us)}
            gl = np.asarray(sim.goalie)
            self._goalie = gl[self._gidx].astype(bool)
            # before the first team facts: the formation around the centre spot
            self._deflocs = Formation(
                self._goalie, self.model.goal_half_width
            ).locations(np.zeros(2))
            self._them_goalie = gl[self._others].astype(bool)
        else:
            self._steps += 1
        clock = _MatchClock(tuple(e.score), self._steps, int(e.max_cycles))
        vec = self.senses.observe(sim, cast(Any, clock))  # a MatchView by its fields
        v = self.senses.decode(vec)
        self.views = v
        holder = int(sim.ball_holder)
        ours = holder >= 0 and holder in self._gidx
        held = (ours, holder >= 0 and not ours)
        rows = [self.index[a] for a in agents]
        use_off = bool(self.params.use_offside)
        agent_names: list[str | None] = list(self.agents)
        self.worlds = {
            k: player_world(
                v,
                self._gidx[k],
                k,
                self._mates[k],
                self.model,
                self._goalie,
                self._them_goalie,
                held,
                agent_names,
                use_off,
                self._deflocs,
                self._fallback[k],
            )
            for k in rows
        }
        w = pooled_world(
            self.worlds, v, {k: self._gidx[k] for k in rows}, self._them_goalie
        )
        self.world = w
        self._update_memory(w)
        self.effort[rows] = np.asarray(v.effort)[[self._gidx[k] for k in rows]]
        self.team = self._team(w)
        self._deflocs = np.array(self.team.deflocs, dtype=np.float64)
        self.kicked = set()
        self._pending = list(zip(agents, rows))
        self._last = None
        self.prev_world = w

    def world_of(self, k: int) -> World:
        """The world player ``k`` (uniform index) decides from (its own memory)."""
        w = self.worlds.get(k, self.world)
        if w is None:
            raise RuntimeError("world_of() before the first act()")
        return w

    def _decisions(self, record: bool) -> dict[str, Decision]:
        """The arbiter's decisions of the perceived cycle, each player's from its own
        world (:meth:`ActionMapPolicy._decisions` otherwise)."""
        team = self.team
        if team is None:
            raise RuntimeError("_decisions() before perceive_senses()")
        self._last = last = {}
        for a, k in self._pending:
            ctx = MapContext(self.world_of(k), k, self.map_cfg, float(self.effort[k]))
            d = self.arbiter.decide(ctx, team, k, self.prev_task[k])
            self.prev_task[k] = d.task
            last[a] = d
            if record:
                self.record(a, d.command)
        return last

    def context(self, agent: str) -> MapContext:
        """The map context of one of our agents in the last cycle (its own world)."""
        if self.world is None:
            raise RuntimeError("context() before the first act()")
        k = self.index[agent]
        return MapContext(self.world_of(k), k, self.map_cfg, float(self.effort[k]))


def see_policy(
    arg: str, *, env: Any, side: str, seed: int | None = None, **kw: Any
) -> SeeActionMapPolicy:
    """The ``action_map:ARG`` prefix: ``action_map:see`` builds :class:`SeeActionMapPolicy`.

    Raises:
        ValueError: another ARG.
    """
    if arg != "see":
        raise ValueError(
            f"unknown action_map option {arg!r}; known: 'see' (action_map:see)"
        )
    return SeeActionMapPolicy(env, side, seed, **kw)


__all__ = [
    "LOST",
    "SeeActionMapPolicy",
    "TeamSenses",
    "player_world",
    "pooled_world",
    "see_policy",
]
