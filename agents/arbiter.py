"""The arbiter: which task a player performs this cycle (paper §3; spec §6, §7.2).

[paper] "The arbiter … goes through the tasks in the following order: SpecialSituation,
LookAround, MakeGoal, Pass, Dribble, CatchBall, MovetoDefloc, and TurntoBall. The arbiter
selects the first task whose valid conditions are fulfilled. When a task has been
selected, it remains active as long as its valid conditions are fulfilled."

Stickiness [design, spec §6.2]: every task has an ``enter`` and a looser ``keep``
condition; each cycle the list is scanned top-down, the active task tested with ``keep``
and the others with ``enter``; the first true one runs. ``strict_sticky`` gives the
literal non-preemptive reading (the active task runs while its ``keep`` holds; the
fallback TurntoBall, whose condition is always true, has no valid conditions to hold).

The goalie has its own list (spec §7.2): SpecialSituation, LookAround, Catch, Pass,
Clear, CatchBall, MovetoDefloc, TurntoBall. SpecialSituation expands into its own
prioritised set: SetPieceKick, MovetoSpecloc, MovetoDefloc, TurntoBall.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from agents import composites
from agents import control
from agents.formation import Formation
from agents.maps import ActionMap, Cell, best_action, weights_from_times
from agents.motion import in_penalty_area
from agents.primitives import MapContext
from agents.world import World
from soccer_env.commands import PlayerCommand
from soccer_env.observations import RelativeMode
from soccer_env.params import HALF_LENGTH, HALF_WIDTH, KICK_OFF_CLEAR_DISTANCE

TASKS = (
    "SpecialSituation",
    "LookAround",
    "MakeGoal",
    "Pass",
    "Dribble",
    "CatchBall",
    "MovetoDefloc",
    "TurntoBall",
)
GOALIE_TASKS = (
    "SpecialSituation",
    "LookAround",
    "Catch",
    "Pass",
    "Clear",
    "CatchBall",
    "MovetoDefloc",
    "TurntoBall",
)
SPECIAL_TASKS = ("SetPieceKick", "MovetoSpecloc", "MovetoDefloc", "TurntoBall")

# set plays we take (team frame); indirect ones cannot score directly
OUR_SET_PLAYS = frozenset(
    {
        RelativeMode.KICK_OFF_US,
        RelativeMode.KICK_IN_US,
        RelativeMode.FREE_KICK_US,
        RelativeMode.CORNER_KICK_US,
        RelativeMode.GOAL_KICK_US,
        RelativeMode.INDIRECT_FREE_KICK_US,
    }
)
NO_DIRECT_GOAL = frozenset(
    {RelativeMode.INDIRECT_FREE_KICK_US, RelativeMode.KICK_OFF_US}
)
# stoppages after which we take a free kick (the offender is "them")
OUR_NEXT = frozenset(
    {
        RelativeMode.OFFSIDE_THEM,
        RelativeMode.FOUL_CHARGE_THEM,
        RelativeMode.FOUL_PUSH_THEM,
        RelativeMode.BACK_PASS_THEM,
        RelativeMode.FREE_KICK_FAULT_THEM,
        RelativeMode.CATCH_FAULT_THEM,
        RelativeMode.FOUL_MULTIPLE_ATTACK_THEM,
        RelativeMode.FOUL_BALLOUT_THEM,
        RelativeMode.ILLEGAL_DEFENSE_THEM,
    }
)
# their set plays, and the stoppages after which they take a free kick (we offended)
THEIR_SET_PLAYS = frozenset(
    {
        RelativeMode.KICK_OFF_THEM,
        RelativeMode.KICK_IN_THEM,
        RelativeMode.FREE_KICK_THEM,
        RelativeMode.CORNER_KICK_THEM,
        RelativeMode.GOAL_KICK_THEM,
        RelativeMode.INDIRECT_FREE_KICK_THEM,
        RelativeMode.OFFSIDE_US,
        RelativeMode.FOUL_CHARGE_US,
        RelativeMode.FOUL_PUSH_US,
        RelativeMode.BACK_PASS_US,
        RelativeMode.FREE_KICK_FAULT_US,
        RelativeMode.CATCH_FAULT_US,
        RelativeMode.FOUL_MULTIPLE_ATTACK_US,
        RelativeMode.FOUL_BALLOUT_US,
        RelativeMode.ILLEGAL_DEFENSE_US,
    }
)
KICK_OFF_MODES = frozenset(
    {
        RelativeMode.BEFORE_KICK_OFF,
        RelativeMode.GOAL_US,
        RelativeMode.GOAL_THEM,
        RelativeMode.KICK_OFF_US,
        RelativeMode.KICK_OFF_THEM,
        RelativeMode.FIRST_HALF_OVER,
    }
)
CLEAR_DISTANCE = KICK_OFF_CLEAR_DISTANCE + 0.5  # a margin [design]
SPECLOC_RADIUS = 0.3  # the set-piece kicker's GotoLoc radius: it must end at the ball


@dataclass(frozen=True)
class ArbiterConfig:
    """Thresholds of the tasks (spec §6.2; [design] unless marked)."""

    t_score: float = 30.0  # [paper] "if the ball would reach the goal in less than 3 s"
    t_pass: float = 20.0
    catch_keep_margin: float = 1.0
    defloc_enter: tuple[float, float] = (2.0, 0.15)
    defloc_keep: tuple[float, float] = (1.0, 0.10)
    goalie_defloc_enter: float = 1.0
    goalie_defloc_keep: float = 0.5
    lookaround_enter: tuple[int, int] = (10, 5)
    turn_tolerance: float = math.radians(10.0)
    chase_if_reachable_2s: bool = False  # [paper] provision, off by default
    strict_sticky: bool = False
    pass_min_gain: float = (
        2.0  # m nearer the goal a pass must bring the ball, unless pressed
    )
    pressure_cycles: float = (
        3.0  # an opponent gets the ball this soon: the kicker is pressed
    )
    set_piece_wait: int = 5  # cycles the kicker waits before a set-piece kick
    set_piece_patience: int = 60  # then any kick rather than a drop ball


@dataclass
class TeamShared:
    """Team-level facts of one cycle, shared by all players' arbiters."""

    world: World
    formation: Formation
    kicker: int  # designated set-piece kicker (−1: none)
    deflocs: np.ndarray  # (n, 2) default locations
    mode_cycles: int = 0  # cycles since the play mode changed
    taker_lock: int = -1  # our set-piece taker who must not play the ball again yet
    last_touch_us: bool = False  # the ball was last played by us (back-pass rule)
    catch_ban: int = 0  # cycles before our goalie may catch again


@dataclass
class Decision:
    """What one player does this cycle and why."""

    task: str
    command: PlayerCommand | None
    map: ActionMap | None = None
    cell: Cell | None = None
    subtask: str | None = None


@dataclass
class Situation:
    """One player's cycle: its map context and the quantities the conditions test."""

    ctx: MapContext
    team: TeamShared
    k: int
    prev_task: str | None
    cfg: ArbiterConfig
    _memo: dict = field(default_factory=dict)

    # --- quantities ---------------------------------------------------------------
    @property
    def world(self) -> World:
        return self.ctx.world

    @property
    def goalie(self) -> bool:
        return self.ctx.goalie

    @property
    def kickable(self) -> bool:
        return self.ctx.kickable

    @property
    def mate_kickable(self) -> bool:
        """A teammate has the ball in its kickable area."""
        w = self.world
        kick = w._cache.get("mates_kick_list")
        if kick is None:
            kick = w._cache["mates_kick_list"] = (
                (w.ball_dists()[0] <= w.model.kickable_area) | w.us_kickable
            ).tolist()
        return sum(kick) - kick[self.k] > 0

    @property
    def self_min(self) -> float:
        return self.world.self_min(self.k)

    @property
    def mate_min(self) -> float:
        """Fastest teammate to the ball, the locked set-piece taker left out."""
        t = self.world.intercepts()[: self.world.n_us].tolist()
        t[self.k] = math.inf
        if self.team.taker_lock >= 0:
            t[self.team.taker_lock] = math.inf
        return float(min(t)) if t else math.inf

    @property
    def opp_min(self) -> float:
        return self.world.opp_min()

    @property
    def defloc(self) -> np.ndarray:
        return self.team.deflocs[self.k]

    @property
    def defloc_dist(self) -> float:
        (dx, dy), (px, py) = self.defloc.tolist(), self.ctx.p.tolist()
        return float(math.hypot(dx - px, dy - py))

    def composite(self, name: str, *args) -> ActionMap:
        key = (
            (name,) + tuple(
                tuple(np.round(a, 6)) if isinstance(a, np.ndarray) else a for a in args
            )
            if args
            else (name,)
        )  # fmt: skip
        if key not in self._memo:
            self._memo[key] = composites.COMPOSITES[name](self.ctx, *args)
        return self._memo[key]

    def best(self, name: str, *args) -> Cell | None:
        return best_action(self.composite(name, *args))

    @property
    def locked(self) -> bool:
        """Our set-piece taker may not play the ball again before someone else did."""
        return self.team.taker_lock == self.k


# ------------------------------------------------------------------------- commands
def _move(s: Situation, m: ActionMap, task: str, sub: str | None = None) -> Decision:
    cell = best_action(m)
    cmd: PlayerCommand | None = control.velocity_command(
        cell, s.ctx.u, s.ctx.body, s.ctx.effort, s.ctx.model
    )
    if cmd is None:
        cmd = _turn_to_ball(s)
    return Decision(task, cmd, m, cell, sub)


def _kick(
    s: Situation,
    m: ActionMap,
    task: str,
    cell: Cell | None = None,
    sub: str | None = None,
) -> Decision:
    cell = cell or best_action(m)
    if cell is None:
        return Decision(task, None, m, None, sub)
    return Decision(
        task,
        control.impulse_command(cell, s.ctx.kick_factor(), s.ctx.model),
        m,
        cell,
        sub,
    )


def _turn_to_ball(s: Situation) -> PlayerCommand | None:
    rel = s.world.ball - s.ctx.p
    if math.hypot(*rel) < 1e-6:
        return None
    ang = math.atan2(rel[1], rel[0])
    return control.turn_to(
        ang, s.ctx.body, float(math.hypot(*s.ctx.u)), s.ctx.model, s.cfg.turn_tolerance
    )


def _weight(t: float, tau: float) -> float:
    return float(weights_from_times(np.array(t), tau))


# ------------------------------------------------------------------------- field tasks
def _valid_kick(s: Situation, name: str, threshold: float) -> bool:
    cell = s.best(name)
    return cell is not None and cell.weight >= _weight(threshold, s.ctx.cfg.tau)


def enter_special(s: Situation) -> bool:
    return s.world.mode != RelativeMode.PLAY_ON


def enter_lookaround(s: Situation) -> bool:
    b, me = s.cfg.lookaround_enter
    return s.world.ball_pos_count >= b or s.world.self_pos_count >= me


def keep_lookaround(s: Situation) -> bool:
    return s.world.ball_pos_count > 0 or s.world.self_pos_count > 1


def run_lookaround(s: Situation) -> Decision:
    view = math.radians(s.world.model.params.visible_angle)
    return Decision(
        "LookAround", control.turn_to(s.ctx.body + view, s.ctx.body, 0.0, s.ctx.model)
    )


def enter_make_goal(s: Situation) -> bool:
    return s.kickable and not s.locked and _valid_kick(s, "MakeGoal", s.cfg.t_score)


def enter_pass(s: Situation) -> bool:
    if not s.kickable or s.locked:
        return False
    cell = _pass_cell(s)
    return cell is not None


def _pass_cell(s: Situation) -> Cell | None:
    """The best pass that is worth it: received within T_pass before any opponent and
    either pressed or bringing the ball ``pass_min_gain`` m nearer the goal [design]."""
    if "pass_cell" in s._memo:
        return s._memo["pass_cell"]
    m = s.composite("Pass")
    thr = _weight(s.cfg.t_pass, s.ctx.cfg.tau)
    w = m.weights.copy()
    w[w < thr] = 0.0
    cell = None
    if (w > 0).any():
        pressed = s.opp_min <= s.cfg.pressure_cycles
        if not pressed:
            imp = s.ctx.impulse()
            reach = imp["reach"][: s.world.n_us].copy()
            reach[s.k] = np.inf
            t_recv = reach.min(axis=0)
            at = s.ctx.ball_at(t_recv)
            goal = np.array([HALF_LENGTH, 0.0])
            gain = np.hypot(*(s.world.ball - goal)) - np.hypot(
                at[..., 0] - goal[0], at[..., 1] - goal[1]
            )
            w[gain < s.cfg.pass_min_gain] = 0.0
        cell = best_action(ActionMap(w, m.grid, "Pass"))
    s._memo["pass_cell"] = cell
    return cell


def run_pass(s: Situation) -> Decision:
    return _kick(s, s.composite("Pass"), "Pass", _pass_cell(s))


def enter_dribble(s: Situation) -> bool:
    return s.kickable and not s.locked


def run_dribble(s: Situation) -> Decision:
    m = s.composite("Dribble")
    cell = best_action(m)
    if cell is not None:
        return _kick(s, m, "Dribble", cell)
    stop = control.stop_command(
        s.world.ball_vel, s.ctx.body, s.ctx.kick_factor(), s.ctx.model
    )
    if stop is not None:
        return Decision("Dribble", stop, m, None, "STOP")
    return _least_bad(s, m, "Dribble")


def _least_bad(s: Situation, m: ActionMap, task: str) -> Decision:
    """The last kicking task must do something with a kickable ball [design]: the cell
    whose ball an opponent gets last, preferring balls that stay on the pitch."""
    ctx = s.ctx
    mask = ctx.forbidden_sector() * ctx.feasible() * ctx.own_goal_mask()
    if not mask.any():
        mask = ctx.feasible() * ctx.own_goal_mask()
    if not mask.any():
        mask = ctx.feasible()
    imp = ctx.impulse()
    t_opp = (
        imp["reach"][s.world.n_us :].min(axis=0)
        if s.world.n_them
        else np.full(ctx.igrid.shape, np.inf)
    )
    end = ctx.ball_at(np.full(ctx.igrid.shape, np.inf))
    inside = (np.abs(end[..., 0]) <= HALF_LENGTH) & (np.abs(end[..., 1]) <= HALF_WIDTH)
    score = np.where(np.isfinite(t_opp), t_opp, 60.0) + 20.0 * inside
    score = np.where(mask > 0, score, -np.inf)
    i, j = np.unravel_index(int(np.argmax(score)), score.shape)
    cell = Cell(int(i), int(j), float(ctx.igrid.dirs[i]), float(ctx.igrid.mags[j]), 0.0)
    return _kick(s, m, task, cell, "least-bad")


def enter_catch_ball(s: Situation) -> bool:
    if s.kickable or s.mate_kickable or s.locked:
        return False
    margin = s.cfg.catch_keep_margin if s.prev_task == "CatchBall" else 0.0
    if s.self_min <= s.mate_min + margin:
        return True
    if s.cfg.chase_if_reachable_2s:
        t = s.ctx.times_ball()
        return bool((t <= 20.0).any())
    return False


def run_catch_ball(s: Situation) -> Decision:
    return _move(s, s.composite("CatchBall"), "CatchBall")


def enter_defloc(s: Situation) -> bool:
    a, b = s.cfg.defloc_keep if s.prev_task == "MovetoDefloc" else s.cfg.defloc_enter
    return s.defloc_dist > max(a, b * s.ctx.d_ball)


def run_defloc(
    s: Situation,
    task: str = "MovetoDefloc",
    loc: np.ndarray | None = None,
    sub: str | None = None,
) -> Decision:
    target = s.defloc if loc is None else loc
    if s.goalie:  # the goalie's spot is exact, not max(1, 0.1·d_ball) [design]
        s.ctx.loc_radius_override = s.cfg.goalie_defloc_keep
    return _move(s, s.composite("MovetoDefloc", target), task, sub)


def run_turn_to_ball(s: Situation) -> Decision:
    return Decision("TurntoBall", _turn_to_ball(s))


# ------------------------------------------------------------------------- goalie tasks
def _catch_geometry(s: Situation) -> float | None:
    """The catch direction (rad, body frame) that puts the ball inside the catchable
    rectangle, or ``None`` if it is out of reach."""
    p = s.world.model.params
    rel = s.world.ball - s.ctx.p
    d = float(math.hypot(*rel))
    l_max = p.catchable_area_l * p.catchable_area_l_stretch - 0.05
    half_w = p.catchable_area_w / 2.0 - 0.05
    if d > math.hypot(l_max, half_w):
        return None
    off = math.asin(min(1.0, math.sqrt(max(0.0, d * d - l_max * l_max)) / max(d, 1e-9)))
    ang = math.remainder(math.atan2(rel[1], rel[0]) - s.ctx.body, 2 * math.pi)
    lim = math.radians(p.max_catch_angle)
    for cand in (ang - off, ang + off):
        if abs(cand) <= lim:
            return cand
    return None


def enter_catch(s: Situation) -> bool:
    w = s.world
    if w.mode != RelativeMode.PLAY_ON or s.team.catch_ban > 0 or s.team.last_touch_us:
        return False
    if not bool(in_penalty_area(w.ball, own=True, margin=-w.model.ball_size)):
        return False
    return _catch_geometry(s) is not None


def run_catch(s: Situation) -> Decision:
    return Decision(
        "Catch", control.catch_command(_catch_geometry(s) or 0.0, s.world.model)
    )


def enter_goalie_pass(s: Situation) -> bool:
    return s.kickable and not s.locked and _valid_kick(s, "Pass", s.cfg.t_pass)


def run_goalie_pass(s: Situation) -> Decision:
    return _kick(s, s.composite("Pass"), "Pass")


def enter_clear(s: Situation) -> bool:
    return s.kickable and not s.locked


def run_clear(s: Situation, task: str = "Clear") -> Decision:
    m = s.composite("Clear")
    cell = best_action(m)
    if cell is not None:
        return _kick(s, m, task, cell)
    return _least_bad(s, m, task)


def enter_goalie_catch_ball(s: Situation) -> bool:
    if s.kickable or s.mate_kickable:
        return False
    t = s.self_min
    if not math.isfinite(t):
        return False
    point = s.world.ball_path()[int(min(t, len(s.world.ball_path()) - 1))]
    if not bool(in_penalty_area(point, own=True)):
        return False
    margin = s.cfg.catch_keep_margin if s.prev_task == "CatchBall" else 0.0
    return t <= s.mate_min + margin or t < s.opp_min


def enter_goalie_defloc(s: Situation) -> bool:
    lim = (
        s.cfg.goalie_defloc_keep
        if s.prev_task == "MovetoDefloc"
        else s.cfg.goalie_defloc_enter
    )
    return s.defloc_dist > lim


# ------------------------------------------------------------------------- set plays
def run_special(s: Situation) -> Decision:
    """The SpecialSituation task set: SetPieceKick, MovetoSpecloc, MovetoDefloc,
    TurntoBall."""
    w, team = s.world, s.team
    mode = w.mode
    ours = mode in OUR_SET_PLAYS or (mode == RelativeMode.FREE_KICK_US and w.held_us)
    kicker = team.kicker == s.k
    if ours and kicker and s.kickable:
        d = _set_piece_kick(s)
        if d is not None:
            return d
        return Decision("SpecialSituation", _turn_to_ball(s), subtask="SetPieceKick")
    if kicker and (ours or mode in OUR_NEXT) and not w.held_us:
        loc = specloc(w)
        if float(math.hypot(*(loc - s.ctx.p))) > SPECLOC_RADIUS or not s.kickable:
            s.ctx.loc_radius_override = (
                SPECLOC_RADIUS  # the kick needs the spot [design]
            )
            m = s.composite("MovetoSpecloc", loc)
            return _move(s, m, "SpecialSituation", "MovetoSpecloc")
        return Decision("SpecialSituation", _turn_to_ball(s), subtask="TurntoBall")
    loc = special_defloc(s)
    if float(math.hypot(*(loc - s.ctx.p))) > max(1.0, 0.1 * s.ctx.d_ball):
        return run_defloc(s, "SpecialSituation", loc, "MovetoDefloc")
    return Decision("SpecialSituation", _turn_to_ball(s), subtask="TurntoBall")


def _set_piece_kick(s: Situation) -> Decision | None:
    team, cfg = s.team, s.cfg
    if team.mode_cycles < cfg.set_piece_wait:
        return None
    if s.world.mode not in NO_DIRECT_GOAL and _valid_kick(s, "MakeGoal", cfg.t_score):
        return _kick(s, s.composite("MakeGoal"), "SpecialSituation", sub="SetPieceKick")
    if _valid_kick(s, "Pass", cfg.t_pass):
        return _kick(s, s.composite("Pass"), "SpecialSituation", sub="SetPieceKick")
    m = s.composite("Clear")
    cell = best_action(m)
    if cell is not None:
        return _kick(s, m, "SpecialSituation", cell, "SetPieceKick")
    if team.mode_cycles >= cfg.set_piece_patience:
        return _least_bad(s, m, "SpecialSituation")
    return None


def specloc(w: World) -> np.ndarray:
    """The set-piece kicker's spot: behind the ball on the line to the opponent goal."""
    goal = np.array([HALF_LENGTH, 0.0])
    d = goal - w.ball
    n = float(math.hypot(*d)) or 1.0
    return w.ball - 0.6 * w.model.kickable_area * d / n


def special_defloc(s: Situation) -> np.ndarray:
    """Default location in a special situation: the kick-off formation in kick-off
    modes; at least CLEAR_DISTANCE from the ball for the opponents' set plays."""
    w = s.world
    mode = w.mode
    if mode in KICK_OFF_MODES:
        loc = s.team.formation.location(s.k, np.zeros(2), 0.0)
        loc = loc.copy()
        loc[0] = min(loc[0], -1.0)
        if mode != RelativeMode.KICK_OFF_US or s.team.kicker != s.k:
            loc = _outside(
                loc,
                np.zeros(2),
                CLEAR_DISTANCE if mode != RelativeMode.KICK_OFF_US else 0.0,
            )
        return loc
    loc = s.defloc.copy()
    if mode in THEIR_SET_PLAYS or (mode == RelativeMode.FREE_KICK_THEM and w.held_them):
        loc = _outside(loc, w.ball, CLEAR_DISTANCE)
    return loc


def _outside(loc: np.ndarray, centre: np.ndarray, radius: float) -> np.ndarray:
    d = loc - centre
    n = float(math.hypot(*d))
    if n >= radius or radius <= 0.0:
        return loc
    if n < 1e-6:
        d, n = np.array([-1.0, 0.0]), 1.0
    out = centre + radius * d / n
    out[0] = min(max(out[0], -HALF_LENGTH + 1.0), HALF_LENGTH - 1.0)
    out[1] = min(max(out[1], -HALF_WIDTH + 1.0), HALF_WIDTH - 1.0)
    return out


# ------------------------------------------------------------------------- the arbiter
@dataclass(frozen=True)
class TaskSpec:
    """A task of the arbiter: its conditions and what it does."""

    name: str
    enter: Callable[[Situation], bool]
    keep: Callable[[Situation], bool]
    run: Callable[[Situation], Decision]


FIELD = (
    TaskSpec("SpecialSituation", enter_special, enter_special, run_special),
    TaskSpec("LookAround", enter_lookaround, keep_lookaround, run_lookaround),
    TaskSpec("MakeGoal", enter_make_goal, enter_make_goal,
             lambda s: _kick(s, s.composite("MakeGoal"), "MakeGoal")),
    TaskSpec("Pass", enter_pass, enter_pass, run_pass),
    TaskSpec("Dribble", enter_dribble, enter_dribble, run_dribble),
    TaskSpec("CatchBall", enter_catch_ball, enter_catch_ball, run_catch_ball),
    TaskSpec("MovetoDefloc", enter_defloc, enter_defloc, run_defloc),
    TaskSpec("TurntoBall", lambda s: True, lambda s: True, run_turn_to_ball),
)  # fmt: skip
GOALIE = (
    FIELD[0], FIELD[1],
    TaskSpec("Catch", enter_catch, enter_catch, run_catch),
    TaskSpec("Pass", enter_goalie_pass, enter_goalie_pass, run_goalie_pass),
    TaskSpec("Clear", enter_clear, enter_clear, run_clear),
    TaskSpec("CatchBall", enter_goalie_catch_ball, enter_goalie_catch_ball, run_catch_ball),
    TaskSpec("MovetoDefloc", enter_goalie_defloc, enter_goalie_defloc, run_defloc),
    FIELD[7],
)  # fmt: skip


class Arbiter:
    """Chooses and runs one task per player and cycle (module docs).

    Args:
        cfg: thresholds; ``cfg.strict_sticky`` selects the non-preemptive reading.
    """

    def __init__(self, cfg: ArbiterConfig | None = None) -> None:
        self.cfg = cfg or ArbiterConfig()

    def tasks(self, goalie: bool) -> tuple[TaskSpec, ...]:
        return GOALIE if goalie else FIELD

    def choose(self, s: Situation) -> TaskSpec:
        tasks = self.tasks(s.goalie)
        if self.cfg.strict_sticky and s.prev_task is not None:
            for t in tasks:
                # the fallback (last) task's conditions are always true: not valid
                # conditions, so it never holds a player [paper]
                if t.name == s.prev_task and t is not tasks[-1] and t.keep(s):
                    return t
        for t in tasks:
            cond = t.keep if t.name == s.prev_task else t.enter
            if cond(s):
                return t
        return tasks[-1]

    def decide(
        self, ctx: MapContext, team: TeamShared, k: int, prev_task: str | None
    ) -> Decision:
        s = Situation(ctx, team, k, prev_task, self.cfg)
        return self.choose(s).run(s)


__all__ = [
    "GOALIE_TASKS",
    "SPECIAL_TASKS",
    "TASKS",
    "Arbiter",
    "ArbiterConfig",
    "Decision",
    "Situation",
    "TeamShared",
    "special_defloc",
    "specloc",
]
