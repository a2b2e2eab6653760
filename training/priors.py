"""Action-map priors: how a learner's action and observation relate to the env's.

A *prior* sits between one side of a ``soccer_env`` ParallelEnv and a learner that
controls some of that side's agents. Each cycle the trainer calls :meth:`Prior.begin`
with the env's observation dict (the prior updates its team world model once), then per
learning agent :meth:`Prior.observe` (the learner's observation), :meth:`Prior.mask`
(legal actions, or ``None``) and :meth:`Prior.to_env` (the learner's action → the
env's action). The designs are those of ``action-maps-spec.md`` §9:

* ``"raw"`` — no prior: the env's own observation and action (the baseline).
* ``"options"`` (R1) — ``Discrete`` over the composite tasks :data:`OPTION_NAMES`
  (MakeGoal, Pass to teammate j for every uniform slot j, Dribble, CatchBall,
  MovetoDefloc, TurntoBall); each runs its composite map's best action with the
  action-map team's code; the mask holds the tasks whose valid (enter) conditions hold.
  In a special situation (play mode ≠ ``play_on``) the arbiter's SpecialSituation task
  runs whatever was chosen and the mask allows only TurntoBall ("defer").
* ``"grid"`` (R2) — ``Discrete`` over the velocity cells and then the impulse cells of
  the (fast) polar grids. Velocity cell (i, j): run at speed j along direction i; speed 0
  means "turn towards direction i" (the turn-only actions; i = 0 is the no-op). Masked:
  velocity cells where MAV(AvoidOpp_all, AvoidTeam_all) (filtered to 10 cycles) is
  negative or the stamina mask is 0; impulse cells unless the ball is kickable, outside
  the ForbiddenSector, feasible, not into our own goal, and no opponent reaches the ball within
  ``dont_kick_horizon`` cycles (the filtered DontKicktoOpp_all map). Speed-0 cells are
  always legal, so the mask is never empty.
* ``"maps_obs"`` (R3) — raw actions; the observation is the env's with the weights of
  the composite maps CatchBall, MovetoDefloc (velocity grid) and MakeGoal, Pass,
  Dribble (impulse grid; zero unless the ball is kickable) appended, flattened, in
  [−1, 1].

The map-based priors build their world model with an
:class:`agents.action_map.ActionMapPolicy` of the learner's side (which also tracks the
effort and the team memory): :meth:`Prior.begin` runs only its perception
(``perceive``: world model, memory, formation), not its decisions, and the team's
memory of kicks and catches (the set-piece taker, the back-pass rule, the catch ban)
follows the commands the learner sends. The arbiter's own decisions (``team.last``) are
computed only where they are read: in special situations, and by the imitation expert.

The map priors run the fast grids unless told otherwise: ``maps="team"`` (a train
config's ``prior_maps``, kept in a saved model's sidecar) runs the action-map team's own
``MapConfig`` (its full grids; the grid prior's action space grows with them), and the
options prior's ``goalie_hands`` (``prior_goalie_hands``) gives the goalie its hand Catch
and Clear (:class:`OptionsPrior`). :func:`prior_kwargs` turns these settings into
:func:`make_prior`'s arguments.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium
import numpy as np

from agents import arbiter
from agents import control
from agents.action_map import ActionMapPolicy, perceive_many
from agents.base import unwrap
from agents.maps import ActionMap, Cell, best_action, filter_mask, filter_time, mav
from agents.primitives import MapConfig, MapContext

PRIOR_NAMES = ("raw", "options", "grid", "maps_obs")
MAP_PRIORS = ("options", "grid", "maps_obs")
PRIOR_MAPS = ("fast", "team")
"""The map configurations a map prior can run (``prior_maps``): ``"fast"``, the reduced
grids of :meth:`MapConfig.fast` (the default); ``"team"``, the action-map team's own
(``MapConfig()``, the full grids that ``action_map`` plays with)."""
TASK_OPTIONS = ("MakeGoal", "Dribble", "CatchBall", "MovetoDefloc", "TurntoBall")


def prior_map_config(maps: str | MapConfig | None) -> MapConfig:
    """The :class:`MapConfig` of ``maps``: one of :data:`PRIOR_MAPS`, a ``MapConfig``,
    or ``None`` (``"fast"``).

    Raises:
        ValueError: an unknown name (the message names the key ``prior_maps``).
    """
    if maps is None or maps == "fast":
        return MapConfig.fast()
    if maps == "team":
        return MapConfig()
    if isinstance(maps, MapConfig):
        return maps
    raise ValueError(
        f"prior_maps = {maps!r}: use one of {list(PRIOR_MAPS)} (fast: the reduced "
        "grids; team: the action-map team's own MapConfig)"
    )


def prior_kwargs(
    prior: str, maps: str = "fast", goalie_hands: bool = False
) -> dict[str, Any]:
    """The keyword arguments of :func:`make_prior` for ``prior`` with the settings
    ``prior_maps = maps`` and ``prior_goalie_hands = goalie_hands`` (of a train config
    or a saved model's sidecar); ``{}`` for the defaults of a prior without them.

    Raises:
        ValueError: a bad value, or a setting the prior does not have (the message
            names the key).
    """
    prior_map_config(maps)  # the name is checked even where it is the default
    if not isinstance(goalie_hands, bool):
        raise ValueError(
            f"prior_goalie_hands = {goalie_hands!r}: must be true or false"
        )
    out: dict[str, Any] = {}
    if maps != "fast":
        if prior not in MAP_PRIORS:
            raise ValueError(
                f"prior_maps = {maps!r}: the {prior!r} prior runs no maps; use it with "
                f"a map prior {list(MAP_PRIORS)} or leave prior_maps = 'fast'"
            )
        out["maps"] = maps
    if goalie_hands:
        if prior != "options":
            raise ValueError(
                f"prior_goalie_hands = true: only the 'options' prior has it, not "
                f"{prior!r}; set prior_goalie_hands = false"
            )
        out["goalie_hands"] = True
    return out


def option_names(team_size: int) -> list[str]:
    """The options of a team of ``team_size``: MakeGoal, Pass_1..Pass_n, Dribble,
    CatchBall, MovetoDefloc, TurntoBall (Pass_j: to uniform slot j; one's own is masked)."""
    return [
        "MakeGoal",
        *[f"Pass_{j + 1}" for j in range(team_size)],
        "Dribble",
        "CatchBall",
        "MovetoDefloc",
        "TurntoBall",
    ]


OPTION_NAMES = option_names  # documented alias


class Prior:
    """The ``"raw"`` prior (no prior) and the base of the others.

    Args:
        env: the ParallelEnv (or a wrapper of it).
        side: ``"left"`` or ``"right"``: the side whose agents the learner controls.
    """

    name = "raw"
    maskable = False

    def __init__(self, env: Any, side: str) -> None:
        if side not in ("left", "right"):
            raise ValueError(f"side must be 'left' or 'right', got {side!r}")
        self.env = unwrap(env)
        self.side = side
        self.agents = [a for a in self.env.possible_agents if a.startswith(f"{side}_")]
        if not self.agents:
            raise ValueError(
                f"the env has no {side} agents ({self.env.possible_agents})"
            )
        first = self.agents[0]
        self.observation_space: gymnasium.spaces.Box = self.env.observation_space(first)
        self.action_space: gymnasium.spaces.Space = self.env.action_space(first)

    def reset(self) -> None:
        """A new episode: forget the team memory."""

    def begin(self, observations: Mapping[str, np.ndarray]) -> None:
        """Update the world model from this cycle's observations (once per cycle)."""

    def observe(self, agent: str, obs: np.ndarray) -> np.ndarray:
        """The learner's observation of ``agent``."""
        return np.asarray(obs, dtype=np.float32)

    def mask(self, agent: str) -> np.ndarray | None:
        """Legal actions of ``agent`` (bool array), or ``None`` when nothing is masked."""
        return None

    def to_env(self, agent: str, action: Any) -> Any:
        """The env action of the learner's ``action`` for ``agent``."""
        return action


class _MapPrior(Prior):
    """Common part of the map priors: the team's world model and map contexts."""

    def __init__(
        self, env: Any, side: str, maps: MapConfig | str | None = None
    ) -> None:
        super().__init__(env, side)
        if getattr(self.env.observation_kind, "name", "full") != "full":
            raise ValueError(f"the {self.name!r} prior needs obs_kind='full'")
        self.map_cfg = prior_map_config(maps)
        self.team = ActionMapPolicy(self.env, side, maps=self.map_cfg)
        self.index = {a: k for k, a in enumerate(self.agents)}
        self._shared: arbiter.TeamShared | None = None
        self._situations: dict[str, arbiter.Situation] = {}
        self.prev_option: dict[str, str | None] = dict.fromkeys(self.agents)
        self.params = self.env.params

    def reset(self) -> None:
        self.team.reset()
        self._shared = None
        self._situations = {}
        self.prev_option = dict.fromkeys(self.agents)

    def begin(self, observations: Mapping[str, np.ndarray]) -> None:
        self._situations = {}
        if not any(a in observations for a in self.agents):
            self._shared = None
            return
        # the action-map team's perception: world model, memory, formation; its own
        # decisions (team.last) are computed only where they are read (the special
        # situations), and its memory follows the commands the learner sends
        self.team.perceive_observations(observations)
        self._shared = self.team.team

    def situation(self, agent: str) -> arbiter.Situation:
        """The arbiter's view of ``agent`` this cycle (map context and conditions)."""
        if self._shared is None:
            raise RuntimeError(
                "begin() must be called with the cycle's observations first"
            )
        s = self._situations.get(agent)
        if s is None:
            k = self.index[agent]
            ctx = MapContext(
                self._shared.world, k, self.map_cfg, float(self.team.effort[k])
            )
            s = arbiter.Situation(
                ctx, self._shared, k, self.prev_option[agent], self.team.arbiter.cfg
            )
            self._situations[agent] = s
        return s

    def encode(self, cmd: Any) -> Any:
        return self.team.encode(cmd)

    def send(self, agent: str, cmd: Any) -> Any:
        """The env action of ``agent``'s command; the team remembers it (kicks, catches)."""
        self.team.record(agent, cmd)
        return self.team.encode(cmd)


def kick_mask(ctx: MapContext) -> np.ndarray:
    """The impulse cells a kick may use: outside the ForbiddenSector, feasible, and (where
    the map code provides it) not rolling into our own goal."""
    mask = ctx.forbidden_sector() * ctx.feasible()
    own_goal = getattr(ctx, "own_goal_mask", None)
    return mask * own_goal() if own_goal is not None else mask


def _kick_decision(s: arbiter.Situation, m: ActionMap) -> Any:
    cell = best_action(m)
    if cell is None:
        return None
    return control.impulse_command(cell, s.ctx.kick_factor(), s.ctx.model)


class OptionsPrior(_MapPrior):
    """R1: a ``Discrete`` over the composite tasks, with a valid-task mask (module docs).

    Args:
        env, side: as :class:`Prior`.
        maps: the map configuration (a :data:`PRIOR_MAPS` name or a ``MapConfig``;
            default: fast).
        goalie_hands: the goalie's options run the goalie's own tasks: CatchBall is
            the hand Catch wherever the arbiter's Catch may run (``enter_catch``) and
            moving to the ball elsewhere (legal where either may run); Dribble is
            Clear (the goalie has no Dribble). The imitation labels (Catch →
            CatchBall, Clear → Dribble) then run what the goalie of the action-map
            team runs. Default off: the field players' tasks.
    """

    name = "options"
    maskable = True

    def __init__(
        self,
        env: Any,
        side: str,
        maps: MapConfig | str | None = None,
        goalie_hands: bool = False,
    ) -> None:
        super().__init__(env, side, maps)
        self.goalie_hands = bool(goalie_hands)
        self.options = option_names(len(self.agents))
        self.action_space = gymnasium.spaces.Discrete(len(self.options))
        self._turn = len(self.options) - 1

    def _pass_map(self, s: arbiter.Situation, j: int) -> ActionMap:
        ctx = s.ctx
        key = ("PassTo", j)
        if key not in s._memo:  # the situation's cache
            m = mav(ctx.kickto_team(j), ctx.dont_kickto_opp_all())
            s._memo[key] = filter_mask(m, kick_mask(ctx), f"Pass_{j + 1}")
        return s._memo[key]

    def mask(self, agent: str) -> np.ndarray:
        s = self.situation(agent)
        out = np.zeros(len(self.options), dtype=bool)
        out[self._turn] = True
        if arbiter.enter_special(s):
            return out
        kickable = s.kickable and not s.locked
        out[0] = kickable and arbiter.enter_make_goal(s)
        if kickable:
            thr = float(np.exp(-s.cfg.t_pass / s.ctx.cfg.tau))
            for j in range(len(self.agents)):
                if j == s.k:
                    continue
                cell = best_action(self._pass_map(s, j))
                out[1 + j] = cell is not None and cell.weight >= thr
        n = len(self.agents)
        out[1 + n] = kickable  # Dribble
        # the goalie's own conditions (the arbiter's GOALIE_TASKS), not the field's
        goalie = s.goalie
        catch_ball = (
            arbiter.enter_goalie_catch_ball if goalie else arbiter.enter_catch_ball
        )
        defloc = arbiter.enter_goalie_defloc if goalie else arbiter.enter_defloc
        out[2 + n] = catch_ball(s) or (
            goalie and self.goalie_hands and arbiter.enter_catch(s)
        )
        out[3 + n] = defloc(s)
        return out

    def to_env(self, agent: str, action: Any) -> Any:
        s = self.situation(agent)
        a = int(np.asarray(action).item())
        if not 0 <= a < len(self.options):
            raise ValueError(f"option {a} out of range 0..{len(self.options) - 1}")
        name = self.options[a]
        self.prev_option[agent] = name if not name.startswith("Pass") else "Pass"
        if arbiter.enter_special(s):
            d = self.team.last.get(agent)
            return self.send(agent, d.command if d is not None else None)
        if name == "MakeGoal":
            cmd = _kick_decision(s, s.composite("MakeGoal")) if s.kickable else None
        elif name.startswith("Pass_"):
            j = int(name.split("_")[1]) - 1
            cmd = (
                _kick_decision(s, self._pass_map(s, j))
                if s.kickable and j != s.k
                else None
            )
        elif name == "Dribble":
            if not s.kickable:
                cmd = None
            elif self.goalie_hands and s.goalie:
                cmd = arbiter.run_clear(s).command
            else:
                cmd = arbiter.run_dribble(s).command
        elif name == "CatchBall":
            if self.goalie_hands and s.goalie and arbiter.enter_catch(s):
                cmd = arbiter.run_catch(s).command
            else:
                cmd = arbiter.run_catch_ball(s).command
        elif name == "MovetoDefloc":
            cmd = arbiter.run_defloc(s).command
        else:
            cmd = arbiter.run_turn_to_ball(s).command
        return self.send(agent, cmd)


class GridPrior(_MapPrior):
    """R2: a ``Discrete`` over velocity and impulse cells, masked (module docs).

    Args:
        env, side, maps: as :class:`Prior`; ``maps`` sets the grids (default: fast).
        dont_kick_horizon: cycles within which an opponent reaching the kicked ball
            makes the impulse cell illegal.
    """

    name = "grid"
    maskable = True

    def __init__(
        self,
        env: Any,
        side: str,
        maps: MapConfig | str | None = None,
        dont_kick_horizon: float = 10.0,
    ) -> None:
        super().__init__(env, side, maps)
        vg, ig = self.map_cfg.vgrid, self.map_cfg.igrid
        self.n_vel = vg.n_dir * vg.n_speed
        self.n_imp = ig.n_dir * ig.n_mag
        self.dont_kick_horizon = dont_kick_horizon
        self.action_space = gymnasium.spaces.Discrete(self.n_vel + self.n_imp)

    def mask(self, agent: str) -> np.ndarray:
        s = self.situation(agent)
        ctx = s.ctx
        avoid = mav(
            ctx.avoid_group("them", ctx.cfg.t_avoid_opp),
            ctx.avoid_group("us", ctx.cfg.t_avoid_team),
        )
        vel = (avoid.weights >= 0.0) & (ctx.stamina_mask() > 0.0)
        vel[:, 0] = True  # speed 0 (turn-only / no-op) is always legal: never empty
        if s.kickable:
            dont = filter_time(
                ctx.dont_kickto_opp_all(), self.dont_kick_horizon, ctx.cfg.tau
            )
            imp = (kick_mask(ctx) > 0.0) & (dont.weights >= 0.0)
        else:
            imp = np.zeros(ctx.igrid.shape, dtype=bool)
        return np.concatenate([vel.ravel(), imp.ravel()])

    def to_env(self, agent: str, action: Any) -> Any:
        s = self.situation(agent)
        ctx = s.ctx
        a = int(np.asarray(action).item())
        if not 0 <= a < self.n_vel + self.n_imp:
            raise ValueError(
                f"grid action {a} out of range 0..{self.n_vel + self.n_imp - 1}"
            )
        if a < self.n_vel:
            i, j = divmod(a, ctx.vgrid.n_speed)
            direction = float(ctx.vgrid.dirs[i])
            if j == 0:  # turn-only towards direction i (i = 0: no-op)
                if i == 0:
                    return self.encode(None)
                return self.encode(
                    control.turn_to(
                        ctx.body + direction,
                        ctx.body,
                        float(math.hypot(*ctx.u)),
                        ctx.model,
                    )
                )
            cell = Cell(i, j, direction, float(ctx.vgrid.speeds[j]), 1.0)
            return self.encode(
                control.velocity_command(cell, ctx.u, ctx.body, ctx.effort, ctx.model)
            )
        if not s.kickable:
            return self.encode(None)
        i, j = divmod(a - self.n_vel, ctx.igrid.n_mag)
        cell = Cell(i, j, float(ctx.igrid.dirs[i]), float(ctx.igrid.mags[j]), 1.0)
        return self.send(
            agent, control.impulse_command(cell, ctx.kick_factor(), ctx.model)
        )


class MapsObsPrior(_MapPrior):
    """R3: raw actions, composite maps appended to the observation (module docs)."""

    name = "maps_obs"
    VELOCITY_MAPS = ("CatchBall", "MovetoDefloc")
    IMPULSE_MAPS = ("MakeGoal", "Pass", "Dribble")

    def __init__(
        self, env: Any, side: str, maps: MapConfig | str | None = None
    ) -> None:
        super().__init__(env, side, maps)
        vg, ig = self.map_cfg.vgrid, self.map_cfg.igrid
        self.n_vel = vg.n_dir * vg.n_speed
        self.n_imp = ig.n_dir * ig.n_mag
        base = self.env.observation_space(self.agents[0])
        n_extra = (
            len(self.VELOCITY_MAPS) * self.n_vel + len(self.IMPULSE_MAPS) * self.n_imp
        )
        low = np.concatenate([base.low, -np.ones(n_extra, np.float32)])
        high = np.concatenate([base.high, np.ones(n_extra, np.float32)])
        self.observation_space = gymnasium.spaces.Box(low, high, dtype=np.float32)

    def observe(self, agent: str, obs: np.ndarray) -> np.ndarray:
        s = self.situation(agent)
        parts: list[np.ndarray] = [np.asarray(obs, np.float32)]
        parts.append(s.composite("CatchBall").weights.ravel())
        parts.append(s.composite("MovetoDefloc", s.defloc).weights.ravel())
        for name in self.IMPULSE_MAPS:
            if s.kickable:
                parts.append(s.composite(name).weights.ravel())
            else:
                parts.append(np.zeros(self.n_imp))
        out = np.concatenate(parts).astype(np.float32)
        return np.clip(out, self.observation_space.low, self.observation_space.high)

    def to_env(self, agent: str, action: Any) -> Any:
        """The learner's raw action, as it is; the team remembers its kicks and catches."""
        self.team.record(agent, self.env.action_kind.decode(action))
        return action


def begin_many(
    priors: Sequence[Prior], observations: Sequence[Mapping[str, np.ndarray]]
) -> None:
    """:meth:`Prior.begin` of several priors (``priors[i]`` with ``observations[i]``, each
    of its own match or side): the map priors' world models are built in one compiled
    call (:func:`agents.action_map.perceive_many`); the same state as one by one."""
    teams, team_obs, perceived = [], [], []
    for pr, obs in zip(priors, observations):
        if not isinstance(pr, _MapPrior) or type(pr).begin is not _MapPrior.begin:
            pr.begin(obs)
            continue
        pr._situations = {}
        if not any(a in obs for a in pr.agents):
            pr._shared = None
            continue
        teams.append(pr.team)
        team_obs.append(obs)
        perceived.append(pr)
    perceive_many(teams, team_obs)
    for pr in perceived:
        pr._shared = pr.team.team


PRIORS: dict[str, type[Prior]] = {
    "raw": Prior,
    "options": OptionsPrior,
    "grid": GridPrior,
    "maps_obs": MapsObsPrior,
}


def make_prior(name: str, env: Any, side: str, **kwargs: Any) -> Prior:
    """Build the prior ``name`` (one of :data:`PRIOR_NAMES`) for ``side`` of ``env``.

    Raises:
        ValueError: an unknown name (the message lists the known ones).
    """
    if name not in PRIORS:
        raise ValueError(f"unknown prior {name!r}; use one of {list(PRIORS)}")
    return PRIORS[name](env, side, **kwargs)


__all__ = [
    "MAP_PRIORS",
    "PRIORS",
    "PRIOR_MAPS",
    "PRIOR_NAMES",
    "GridPrior",
    "MapsObsPrior",
    "OptionsPrior",
    "Prior",
    "begin_many",
    "make_prior",
    "option_names",
    "prior_kwargs",
    "prior_map_config",
]
