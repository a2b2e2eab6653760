"""Many matches per call: the batched soccer env.

``soccer_env.vector_env(scenario, num_envs=N, **overrides)`` steps N independent matches
of one scenario in lockstep. Every match is the single :func:`soccer_env.parallel_env`
(the reference): for the same seeds and actions its trajectory is bitwise the one of N
single envs (``tests/test_vector_env.py`` checks observations, rewards, reward terms,
ends, scores and the whole simulator state over thousands of cycles, referee on, 1v1 and
11v11, through automatic resets).

What is batched:

* the simulator state: every array of :class:`~soccer_env.simulator.Simulator`
  (positions, velocities, angles, stamina, legs, flags, counters) lives in one array
  with the match as its first axis (``venv.state["pos"]`` is (N, n + 1, 2)); each
  match's ``Simulator`` works on views of it. The scalars the compiled cycle reads and
  writes — play mode, clock, ball holder, the env's step count and possession, the
  score, the referee's per-cycle counters — live in batch tables too
  (:mod:`soccer_env.vector_match`: the objects' attributes are properties over them);
* the cycle's physics, in compiled kernels over all matches
  (:mod:`soccer_env.vector_kernels`): action decoding, dashes, turns, kicks, dash
  effects, command flags, acceleration, noise, moving (goal posts), decay, the "rcss"
  collisions, stamina, the observations. Each match's random draws come from its own
  seeded generator, in the single simulator's order;
* the quiet cycle, compiled: tackles, catches and moves the referee does not hear
  (``act_extra``: a tackle without a chance, a catch out of reach, a refused move; a
  kick out of reach with no offside to call), and the referee's analysis, the env's
  bookkeeping (step count, kickable flags, restarts, truncation) and the reward terms
  ``scoring``, ``ball_progress``, ``possession``, ``first_touch`` (``settle_fast``) of a
  cycle in which the referee only counts or moves players — play_on, a set play waiting
  for its kick (kick-off, its teams put into their halves and the other side out of the
  centre circle; kick-in, free kick, corner kick, indirect free kick, the defending side
  cleared from the ball unless that leaves players overlapping; a goal kick, the ball
  in a penalty area and nobody of the other side in the taker's), the waits of every
  stoppage — after a goal, a free-kick fault, an offside, a back pass, a catch fault
  and a foul (``_stoppage_cycle``: the counter, nobody to clear, after an offside nobody
  to put behind its line);
* referee events, compiled. The stuck ball's drop ball in play_on (``BallStuckRef``:
  the ball still for ``drop_ball_time`` cycles; ``vector_kernels._drop_ball``: the ball
  placed, the players cleared from it, the modes' hooks), unless its clearing leaves
  players overlapping; what the referee's Python state keeps of it (its messages, the
  hooks' attributes) is set after the kernel. Under random actions these were 76 % (1v1)
  and over 99 % (11v11) of the match-steps that left the compiled cycle. And a kick
  taken in play_on, the only kick taken in its cycle (``vector_kernels.take_kicks``: the
  hooks of ``OffsideRef`` — its marks —, ``FreeKickRef``, ``TouchRef`` and
  ``CatchRef``, the ball released; then the possession and the reward terms that read
  it), with failed kicks beside it unless their kicker is an offside candidate,
  and unless the kicker is an offside candidate or a set-play taker's fault is due: in
  training against the action-map team these were half of the match-steps that left
  the compiled cycle. A set play's kick that starts play (kick-off, kick-in, free kick,
  corner kick, indirect free kick) runs there too: the taker, the change to play_on and
  its hooks; the mode's name, the goal-kick count and the ``play_on`` message are set
  after the kernel (``_play_started``). And a goal in play_on (``TouchRef._check_goal``;
  episodes that go on after a goal, no golden goal, every reward term the kernel's):
  the score, the ball at rest, the goal mode's hooks, the scoring term; the mode's name,
  the message and the goals list after the kernel (``_goal_scored``). And, in the same
  episodes, the wait after a goal's clearing of the scorers off the ball and, with
  ``forbid_kick_off_offside`` (the placing draws nothing), the wait's end
  (``_after_goal_cycle``: the ball on the centre spot, the kick-off mode and its hooks,
  the other side cleared from the ball, ``placePlayersInTheirField``, the clock running
  again); its mode's name and message after the kernel (``_kicked_off``), unless a
  clearing leaves players overlapping. And a touch in play_on: the ball running into
  one player who is no offside candidate and commits no set-play taker's fault (no goal
  or drop ball in the cycle): his hooks (``OffsideRef``'s marks, ``FreeKickRef``,
  ``TouchRef``, ``CatchRef``) and the possession. And a tackle with a chance
  (``act_extra``, ``vector_kernels._take_tackle``): in a mode that refuses tackles, the
  success draw alone; in play_on or a set play waiting for its kick, the first ball
  contact of the match's cycle by a tackler who is no offside candidate and commits no
  set-play taker's fault, nobody of the other side with the ball kickable (no
  ``FoulRef`` charge to draw): the draw, the tackle's kick and its noise, and the hooks
  of a kick (a set play's starts play: ``_play_started`` after the kernel), in
  training against the action-map team nearly all of the commands that left the
  compiled cycle before. Kicks, touches and tackles run compiled only
  where a change of possession ends no episode (not ``end_on_possession_change``: the
  compiled cycle ends none but by truncation). What those hooks
  keep lives in the batch's tables (:mod:`soccer_env.vector_match`), so the Python code
  and the kernel share it. Such a match-step stays ``FAST`` (``venv.compiled_events``
  counts them).

What runs the single env's own code (per match, in Python): a match-step with an event —
a goal kick taken, a kick beside another kick taken, beside a failed kick of an
offside candidate or by an offside candidate, a tackle with a chance but those above
(a second one, one by an offside candidate, with an opponent at the ball, in a goal
kick), a catch within reach, an allowed move, the ball touching two players or an offside candidate or
touching one in a cycle with a goal or a drop ball, the ball leaving the field (but a
goal),
half time or time over, a stuck ball's drop whose clearing has collisions to resolve,
a set play's clearing with collisions or its timeout, a goal kick's ball out of the
penalty area, a player beyond the field's margin, a stoppage's call, end (but that of the
wait after a goal, above) or clearing (no
step begins before a kick-off: the env starts each half in the cycle of the half-time
call) — from
the first point where it differs from the quiet cycle, so the result is the single env's.
Also every cycle of a configuration the compiled referee does not know (``referee=False``,
``illegal_defense_number > 0``), and the reward terms other than those four
(``checkpoints``). ``venv.fallbacks`` counts the match-steps by the path they took
(``vector_kernels.FAST``, ``SLOW_KICK``, ``SLOW_COMMAND``, ``SLOW_REFEREE``);
``benchmarks/vector_env_events.py`` sorts them by the referee's event.

A match's ``get_state``/``set_state`` are not supported inside a vector env (a restored
simulator would leave the batched arrays and tables). The kernels are compiled once per
installation (numba's cache), those that draw random numbers included (the generator's C
function is their argument, not a constant of their code).

The single env runs its quiet cycles with the same kernels, on a batch of one
(:class:`QuietCycle`).

Refused clearly: ``collision_model="pymunk"`` (not batched: use ``parallel_env``), wind,
``obs_kind`` other than ``"full"``, heterogeneous ``player_types``, rendering and
``record_rcg``.

Gymnasium's vector conventions, mapped onto many agents (``A`` agents per match in
``venv.agents`` order, left team then right, ``D`` the observation length)::

    venv.num_envs                    N
    venv.single_observation_space    one agent's Box (D,) float32
    venv.single_action_space         one agent's Box (13,) float32 or Discrete(56)
    venv.observation_space           Box (N, A, D) float32
    venv.action_space                Box (N, A, 13) or MultiDiscrete (N, A); sample()
                                     is a valid action for every agent of every match
    reset(seed=s)                    match m is seeded s + m (a list: one seed each;
                                     None: each continues its own generator)
                                     -> obs (N, A, D), infos {"score": (N, 2)}
    step(actions)                    actions (N, A, 13) / (N, A) ints
                                     -> obs (N, A, D) float32, rewards (N, A) float64,
                                        terminations (N,) bool, truncations (N,) bool,
                                        infos: "score" (N, 2) int64 (left, right goals
                                        at the end of the step), "reward_terms"
                                        {term: (N, A) float64}; in a step where a
                                        match ended also "final_obs" (N, A, D) and
                                        its mask "_final_obs" (N,) bool

All agents of a match end together, so ends are per match. Automatic reset is
Gymnasium's ``AutoresetMode.SAME_STEP`` (``venv.metadata["autoreset_mode"]``): a match
that ends in a step is reset in that step (its generator continues, as a single env's
``reset()`` without a seed); ``obs[m]`` is then the new episode's first observation,
``infos["final_obs"][m]`` the last one of the ended episode, and ``score`` /
``reward_terms`` / ``rewards`` those of the ended episode's last step. The automatic
reset (and ``reset_match`` without options) renews the match's Simulator and Referee in
place (``SoccerVectorEnv._autoreset``: bitwise ``reset()``, without building and binding
new objects), so an ended episode's objects are not kept; ``reset()`` builds new ones.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from typing import Any, cast

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from soccer_env import vector_kernels
from soccer_env import vector_match
from soccer_env.actions import _SELECT_KIND, SELECT
from soccer_env.env import SoccerParallelEnv
from soccer_env.observations import MODE_CODE
from soccer_env.play_modes import (
    BACK_PASS,
    CATCH_FAULT,
    CORNER_KICK,
    FOUL_CHARGE,
    FOUL_PUSH,
    FREE_KICK,
    FREE_KICK_FAULT,
    GOAL,
    GOAL_KICK,
    INDIRECT_FREE_KICK,
    KICK_IN,
    KICK_OFF,
    LEFT,
    OFFSIDE,
    PlayMode,
)
from soccer_env.params import (
    EPS,
    GOAL_POST_RADIUS,
    HALF_LENGTH,
    HALF_WIDTH,
    PITCH_MARGIN,
)
from soccer_env.referee import _NO_OFFSIDE_MARKS, FREE_KICKS, Referee
from soccer_env.simulator import (
    CATCH,
    CATCH_ALLOWED_MODES,
    DASH,
    KICK,
    KICK_REFUSED_MODES,
    TACKLE_REFUSED_MODES,
    MOVE,
    MOVE_ALLOWED_MODES,
    NOOP,
    STOPPAGE_MODES,
    TACKLE,
    TURN,
    Simulator,
)
from soccer_env.vector_match import MODE_NAMES

__all__ = ["SoccerVectorEnv", "vector_env"]

#: Simulator arrays held batched (``Simulator._STATE_ARRAYS``)
STATE_ARRAYS: tuple[str, ...] = Simulator._STATE_ARRAYS

#: the address of PCG64's ``next_double`` (what the kernels call to draw)
_PCG64_NEXT_DOUBLE = vector_kernels.next_double_address(np.random.default_rng(0))

_MODE_CLASS: dict[str, int] = {
    **dict.fromkeys(STOPPAGE_MODES, vector_kernels.STOPPAGE),
    PlayMode.BEFORE_KICK_OFF: vector_kernels.BEFORE_KICK_OFF,
    PlayMode.TIME_OVER: vector_kernels.TIME_OVER,
}


def _act_rest(
    sim: Simulator, kind: np.ndarray, a0: np.ndarray, a1: np.ndarray, start: int
) -> None:
    """``Simulator.act``'s tackles, catches and moves (after its dashes, turns, kicks),
    from player ``start`` on."""
    for i in np.flatnonzero(kind >= TACKLE):
        if i < start or sim.command_done[i]:
            continue
        k = kind[i]
        if k == TACKLE:
            sim._tackle(int(i), float(a0[i]), False)
        elif k == CATCH:
            sim._catch(int(i), float(a0[i]))
        elif k == MOVE:
            sim._move(int(i), float(a0[i]), float(a1[i]))


#: a Simulator's attributes that ``_autoreset`` keeps: never changed after it is built,
#: equal in every Simulator of a configuration (the env's params; the type constants'
#: defaults, only read), its referee (made new in place), its generator (reseeded)
_SIM_KEEP = frozenset({"params", "_default_types", "rng", "referee"})
#: the attributes of the batched objects' rows (``vector_match``), not of a new object
_ROW_KEYS = frozenset(
    {"_vi", "_vf", "_vmode", "_vscore", "_vtouched", "_vcand", "_vcx", "_vcy"}
)


class _Template:
    """A Simulator and its Referee as ``SoccerParallelEnv.reset`` builds them, before
    the ball and the players are placed (never stepped): their attributes, sorted for
    ``SoccerVectorEnv._autoreset`` — arrays; other values (containers: copied at each
    use); the attribute names of a new object."""

    def __init__(self, env: SoccerParallelEnv) -> None:
        cfg = env.config
        sim = Simulator(
            env.params,
            n_left=cfg.team_size_left,
            n_right=cfg.team_size_right,
            goalies=cfg.goalies,
            team_names=("left", "right"),
            rng=0,
            play_mode=PlayMode.BEFORE_KICK_OFF if cfg.referee else PlayMode.PLAY_ON,
        )
        attrs = {k: v for k, v in vars(sim).items() if k not in _SIM_KEEP}
        self.sim_arrays = [(k, v) for k, v in attrs.items() if type(v) is np.ndarray]
        self.sim_values = self._values(attrs)
        self.sim_keys = frozenset(vars(sim)) | _ROW_KEYS
        ref = Referee(sim)
        parts = {id(part) for part in ref.parts}
        keep = {"sim", "parts", "_on"}
        attrs = {
            k: v for k, v in vars(ref).items() if k not in keep and id(v) not in parts
        }
        self.ref_values = self._values(attrs)
        self.ref_keys = frozenset(vars(ref)) | _ROW_KEYS
        self.part_values = [
            (
                self._values(
                    {k: v for k, v in vars(part).items() if k not in ("ref", "sim")}
                ),
                frozenset(vars(part)) | _ROW_KEYS,
            )
            for part in ref.parts
        ]

    @staticmethod
    def _values(attrs: dict[str, Any]) -> list[tuple[str, Any, bool]]:
        """(name, value, is a container) of the attributes that are not arrays."""
        out = []
        for k, v in attrs.items():
            if type(v) is np.ndarray:
                continue
            if isinstance(v, np.ndarray):
                raise TypeError(f"_autoreset cannot copy {k}: an ndarray subclass")
            out.append((k, v, isinstance(v, (dict, list, set))))
        return out

    @staticmethod
    def renew(
        obj: Any,
        arrays: Sequence[tuple[str, np.ndarray]],
        values: Sequence[tuple[str, Any, bool]],
        keys: frozenset[str],
    ) -> None:
        """``obj`` as the template's: arrays copied in place (a row of the batch stays
        one), the other values set (through the batched objects' properties), a new
        container each; attributes a new object lacks deleted."""
        d = obj.__dict__
        for k, v in arrays:
            cur = d.get(k)
            if type(cur) is np.ndarray and cur.shape == v.shape:
                cur[...] = v
            else:
                d[k] = v.copy()
        for k, v, container in values:
            setattr(obj, k, copy.copy(v) if container else v)
        if not keys.issuperset(d):
            for k in [k for k in d if k not in keys]:
                del d[k]  # set later in an episode: a new object lacks it


_DROP_MESSAGES = (str(PlayMode.DROP_BALL), str(PlayMode.PLAY_ON))


def _dropped(ref: Referee) -> None:
    """After the kernel's drop ball (``vector_kernels.EV_DROP_BALL``): what
    ``Referee.award_drop_ball`` changes of the referee's Python state — the hooks of the
    drop_ball and play_on modes (no offside candidates, no set-play taker, no goal
    kicks, no last toucher, no passers) and the two messages; the kernel did the rest
    (the ball, the clearing, the timer, the kick-off side, the stuck counter)."""
    ref.offside_ref.candidates = []
    fk = ref.free_kick_ref
    fk.kick_taken_flag = False
    fk.goal_kick_count = 0
    ref.touch_ref.last_touched = -1
    cr = ref.catch_ref
    cr.last_passer = cr.before_last_passer = -1
    t = ref.sim.time
    ref.messages.extend((t, msg) for msg in _DROP_MESSAGES)


def _play_started(ref: Referee) -> None:
    """After the kernel's set-play kick (``vector_kernels.take_kicks``): what
    ``FreeKickRef.kick_taken``'s change to play_on changes of the referee's Python
    state — the simulator's mode name, the goal-kick count (``play_mode_change``) and
    the message; the kernel did the rest (the taker, the timer, the mode's code). The
    goal-kick count is 0 already whenever a set play waits for its kick (every change
    to a mode but a goal kick sets it so); it is set as the hook sets it."""
    ref.sim.play_mode = PlayMode.PLAY_ON
    ref.free_kick_ref.goal_kick_count = 0
    ref.audio(PlayMode.PLAY_ON)


def _goal_scored(env: SoccerParallelEnv, last_touched: int) -> None:
    """After the kernel's goal (``vector_kernels.EV_GOAL``): what ``TouchRef._check_goal``
    changes of the referee's Python state — the goal mode's name, the message, the goals
    list (the cycle before the simulator's count moved on, the last toucher before the
    mode's hooks forgot him), the goal-kick count (``play_mode_change``) — and the env's
    match view of the score; the kernel did the rest (the score, the ball at rest, the
    after-goal count, the kick-off side, the hooks' columns)."""
    sim = cast(Simulator, env.sim)
    ref = cast(Referee, sim.referee)
    code = int(sim._vi[vector_match.MODE])  # type: ignore[attr-defined]
    goal = GOAL.left if code == MODE_CODE[GOAL.left] else GOAL.right
    scorer = goal.side
    sim.play_mode = goal  # the name (the code is the kernel's already)
    ref.audio(f"{goal}_{ref.score[0 if scorer == LEFT else 1]}")
    ref.goals.append((sim.cycle - 1, scorer, last_touched))
    ref.free_kick_ref.goal_kick_count = 0
    env._match.score = env._current_score()


def _kicked_off(ref: Referee) -> None:
    """After the kernel's end of the wait after a goal (``vector_kernels.EV_KICK_OFF``):
    what ``TouchRef``'s kick-off changes of the referee's Python state — the kick-off
    mode's name, the goal-kick count (``play_mode_change``) and the message, heard
    before the clock moved on; the kernel did the rest (the ball, the players, the
    mode's code, the hooks' columns, the clock)."""
    sim = ref.sim
    code = int(sim._vi[vector_match.MODE])  # type: ignore[attr-defined]
    mode = KICK_OFF.left if code == MODE_CODE[KICK_OFF.left] else KICK_OFF.right
    sim.play_mode = mode  # the name (the code is the kernel's already)
    ref.free_kick_ref.goal_kick_count = 0
    ref.messages.append((sim.time - 1, str(mode)))


class _Tables:
    """Constants of the compiled cycle: per play-mode code, and the match's geometry,
    rules and reward terms."""

    def __init__(self, env: SoccerParallelEnv) -> None:
        p = env.params
        n_modes = len(MODE_NAMES)
        names = MODE_NAMES
        self.kick_refused = np.array([m in KICK_REFUSED_MODES for m in names])
        self.tackle_refused = np.array([m in TACKLE_REFUSED_MODES for m in names])
        self.mode_class = np.array(
            [_MODE_CLASS.get(m, vector_kernels.PLAYING) for m in names], dtype=np.int64
        )
        self.catch_mode_ok = np.array([m in CATCH_ALLOWED_MODES for m in names])
        self.move_allowed = np.array([m in MOVE_ALLOWED_MODES for m in names])
        self.free_kick = np.array([m in FREE_KICK for m in names])
        #: the set plays whose first kick starts play (FreeKickRef), and the modes at
        #: whose kick OffsideRef marks nobody
        self.starts_play = np.array([m in FREE_KICKS for m in names])
        self.no_marks = np.array([m in _NO_OFFSIDE_MARKS for m in names])
        self.goal_codes = np.array([MODE_CODE[GOAL.left], MODE_CODE[GOAL.right]])
        self.kick_off_codes = np.array(
            [MODE_CODE[KICK_OFF.left], MODE_CODE[KICK_OFF.right]]
        )
        assert len(self.mode_class) == n_modes
        self.play_on = MODE_CODE[PlayMode.PLAY_ON]
        quiet: dict[str, int] = {
            PlayMode.PLAY_ON: vector_kernels.QUIET_PLAY_ON,
            **dict.fromkeys(KICK_OFF, vector_kernels.QUIET_KICK_OFF),
            **dict.fromkeys(
                (*KICK_IN, *FREE_KICK, *CORNER_KICK), vector_kernels.QUIET_SET_PLAY
            ),
            **dict.fromkeys(INDIRECT_FREE_KICK, vector_kernels.QUIET_INDIRECT),
            **dict.fromkeys(GOAL, vector_kernels.QUIET_AFTER_GOAL),
            FREE_KICK_FAULT.left: vector_kernels.QUIET_FAULT_L,
            FREE_KICK_FAULT.right: vector_kernels.QUIET_FAULT_R,
            GOAL_KICK.left: vector_kernels.QUIET_GOAL_KICK_L,
            GOAL_KICK.right: vector_kernels.QUIET_GOAL_KICK_R,
            OFFSIDE.left: vector_kernels.QUIET_OFFSIDE_L,
            OFFSIDE.right: vector_kernels.QUIET_OFFSIDE_R,
            BACK_PASS.left: vector_kernels.QUIET_BACK_PASS_L,
            BACK_PASS.right: vector_kernels.QUIET_BACK_PASS_R,
            CATCH_FAULT.left: vector_kernels.QUIET_CATCH_FAULT_L,
            CATCH_FAULT.right: vector_kernels.QUIET_CATCH_FAULT_R,
            **dict.fromkeys(
                (FOUL_CHARGE.left, FOUL_PUSH.left), vector_kernels.QUIET_FOUL_L
            ),
            **dict.fromkeys(
                (FOUL_CHARGE.right, FOUL_PUSH.right), vector_kernels.QUIET_FOUL_R
            ),
        }
        self.quiet_kind = np.array(
            [quiet.get(m, vector_kernels.NOT_QUIET) for m in names], dtype=np.int64
        )
        self.half_time = int(p.half_time_cycles)
        self.normal_time = int(p.half_time_cycles * p.nr_normal_halfs)
        self.out_x = HALF_LENGTH + p.ball_size  # TouchRef: the ball over a line
        self.out_y = HALF_WIDTH + p.ball_size
        self.stuck_on = not (p.ball_stuck_area <= 0 or p.drop_ball_time <= 0)
        self.stuck_area2 = p.ball_stuck_area**2
        self.field_x = HALF_LENGTH + PITCH_MARGIN  # Stadium::placePlayersInField
        self.field_y = HALF_WIDTH + PITCH_MARGIN
        self.side = env.roster.side.astype(np.float64)
        codes = {
            "scoring": vector_kernels.TERM_SCORING,
            "ball_progress": vector_kernels.TERM_BALL_PROGRESS,
            "possession": vector_kernels.TERM_POSSESSION,
            "first_touch": vector_kernels.TERM_FIRST_TOUCH,
        }
        weights = env._rewards.weights
        self.term_codes = np.array([codes.get(t, -1) for t in weights], dtype=np.int64)
        self.weights = np.array(list(weights.values()), dtype=np.float64)
        self.kernel_rewards = bool((self.term_codes >= 0).all())


def vector_env(
    scenario: str | None = None, *, num_envs: int = 8, **overrides: Any
) -> SoccerVectorEnv:
    """N matches of ``scenario`` stepped in lockstep (spec: the module docstring)."""
    return SoccerVectorEnv(scenario, num_envs=num_envs, **overrides)


class SoccerVectorEnv:
    """N soccer matches in lockstep with batched state and kernels (module docs).

    Args:
        scenario: a scenario name or TOML path (as for ``parallel_env``).
        num_envs: the number of matches N (≥ 1).
        autoreset: reset a match in the step it ends (``SAME_STEP``); ``False``: an
            ended match waits for :meth:`reset_match` (``step`` refuses to run until
            then; its rows of the step's outputs are its last ones).
        **overrides: configuration keys, as for ``parallel_env``.

    Raises:
        ValueError: a bad ``num_envs``, or a configuration the batched env does not run
            (the message says which and what to use instead).
    """

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(
        self,
        scenario: str | None = None,
        *,
        num_envs: int = 8,
        autoreset: bool = True,
        **overrides: Any,
    ) -> None:
        if (
            isinstance(num_envs, bool)
            or not isinstance(num_envs, (int, np.integer))
            or num_envs < 1
        ):
            raise ValueError(f"num_envs must be an integer >= 1, got {num_envs!r}")
        for key in ("render_mode", "record_rcg", "record_rcl"):
            if overrides.get(key):
                raise ValueError(
                    f"vector_env does not support {key}; use parallel_env for it"
                )
        if overrides.get("player_types", "default") != "default":
            raise ValueError(
                "vector_env runs the default player type only (its kernels share the "
                "players' constants); use parallel_env for player_types"
            )
        n_envs = int(num_envs)
        self.envs = [SoccerParallelEnv(scenario, **overrides) for _ in range(n_envs)]
        e0 = self.envs[0]
        cfg, p = e0.config, e0.params
        if cfg.obs_kind != "full":
            raise ValueError(
                f"vector_env runs obs_kind='full' only, got {cfg.obs_kind!r}; use parallel_env"
            )
        if p.collision_model != "rcss":
            raise ValueError(
                f"vector_env runs collision_model='rcss' only, got {p.collision_model!r} "
                "(the pymunk solver is not batched); use parallel_env for it"
            )
        probe = Simulator(
            p,
            n_left=cfg.team_size_left,
            n_right=cfg.team_size_right,
            goalies=cfg.goalies,
            rng=0,
        )
        if probe._wind_rand >= EPS:
            raise ValueError(
                "vector_env does not run wind; set wind_none=True or use parallel_env"
            )
        self.config = cfg
        self.num_envs = n_envs
        self.agents = list(e0.possible_agents)
        self.possible_agents = self.agents
        n = len(self.agents)
        self.single_observation_space = e0.observation_kind.space
        self.single_action_space = e0.action_kind.space
        self.observation_space = batch_space(
            batch_space(self.single_observation_space, n), n_envs
        )
        self.action_space = batch_space(
            batch_space(self.single_action_space, n), n_envs
        )
        self._discrete = cfg.action_kind == "discrete"
        # --- batched state: every Simulator array with a match axis -----------------------
        self.state: dict[str, np.ndarray] = {
            name: np.zeros(
                (n_envs,) + getattr(probe, name).shape, getattr(probe, name).dtype
            )
            for name in STATE_ARRAYS
        }
        self._probe = probe
        self._template = _Template(e0)
        self._kind = np.zeros((n_envs, n), dtype=np.int64)
        self._a0 = np.zeros((n_envs, n))
        self._a1 = np.zeros((n_envs, n))
        self._kickable = np.zeros((n_envs, n), dtype=bool)
        # the matches' scalars that the compiled cycle reads and writes (vector_match)
        self._ints = np.zeros((n_envs, vector_match.N_INTS), dtype=np.int64)
        self._flts = np.zeros((n_envs, vector_match.N_FLOATS))
        self._score = np.zeros((n_envs, 2), dtype=np.int64)
        self._catch_touched = np.zeros((n_envs, 2), dtype=bool)
        # the offside candidates (OffsideRef.candidates: flag, line x, player y)
        self._cand = np.zeros((n_envs, n), dtype=bool)
        self._cand_x = np.zeros((n_envs, n))
        self._cand_y = np.zeros((n_envs, n))
        self._kicked = np.zeros((n_envs, n), dtype=bool)  # kicks the kernel took
        self._restarted = np.zeros(n_envs, dtype=bool)  # ... that started a set play
        self._tackled = np.zeros(n_envs, dtype=bool)  # tackles the kernel took
        self._event_player = np.zeros(n_envs, dtype=np.int64)  # a goal's last toucher
        for m, e in enumerate(
            self.envs
        ):  # the envs' command arrays and flags are views
            e._kind, e._a0, e._a1 = self._kind[m], self._a0[m], self._a1[m]
            vector_match.attach_env(e, self._ints[m], self._kickable[m])
        self._slow = np.zeros(n_envs, dtype=np.int64)
        self._events = np.zeros(n_envs, dtype=np.int64)
        #: the referee's events the compiled cycle ran (match-steps that stayed ``FAST``),
        #: by kind, summed over the steps so far
        self.compiled_events: dict[str, int] = {
            "drop_ball": 0,
            "kick": 0,
            "set_play_kick": 0,
            "goal": 0,
            "kick_off": 0,
            "touch": 0,
            "tackle": 0,
        }
        self._resume = np.zeros(n_envs, dtype=np.int64)
        self._tables = _Tables(e0)
        self._referee_fast = bool(cfg.referee and p.illegal_defense_number == 0)
        #: goals run compiled where the episode goes on after them (no end at a goal or
        #: when play stops), no golden goal can end the match and the kernel computes
        #: every reward term (the scoring term sees the goal)
        self._goal_fast = bool(
            self._referee_fast
            and self._tables.kernel_rewards
            and not cfg.end_on_goal
            and not cfg.end_on_out_of_play
            and not p.golden_goal
        )
        #: kicks and touches run compiled: their possession ends no episode (the
        #: kernel's cycle ends none but by truncation)
        self._touch_fast = bool(
            self._referee_fast
            and self._tables.kernel_rewards
            and not cfg.end_on_possession_change
        )
        self._tackle_consts = np.array(  # vector_kernels._take_tackle's constants
            [
                p.tackle_rand_factor,
                p.max_tackle_power,
                p.max_back_tackle_power,
                p.tackle_power_rate,
                p.minmoment,
                p.maxmoment,
                p.ball_speed_max,
                p.ball_decay,
            ]
        )
        self._max_cycles = int(e0.max_cycles)
        #: match-steps by the path they took (``vector_kernels.FAST``, ``SLOW_KICK``,
        #: ``SLOW_COMMAND``, ``SLOW_REFEREE``), summed over the steps so far
        self.fallbacks = np.zeros(4, dtype=np.int64)
        self._addr = np.zeros(n_envs, dtype=np.uint64)
        self._kick_accel = np.zeros((n_envs, n, 2))
        self._kick_state = np.zeros((n_envs, n), dtype=np.int64)
        self._kick_allowed = np.zeros(n_envs, dtype=bool)
        self._kicks = np.zeros(n_envs, dtype=bool)
        self._extra = np.zeros(n_envs, dtype=bool)
        self._cls = np.zeros(n_envs, dtype=np.int64)
        self._play_on = np.zeros(n_envs, dtype=bool)
        self._holder = np.zeros(n_envs, dtype=np.int64)
        self._touched = np.zeros((n_envs, n), dtype=np.int64)
        self._overlap = np.zeros(n_envs, dtype=bool)
        self._active = np.ones(n_envs, dtype=bool)
        self._bad = np.zeros(n_envs, dtype=np.int64)
        self._mode_l = np.zeros(n_envs, dtype=np.int64)
        self._mode_r = np.zeros(n_envs, dtype=np.int64)
        self._t_episode = np.zeros(n_envs)
        self._t_match = np.zeros(n_envs)
        ok = e0.observation_kind
        self._obs_kind = ok
        self._obs_shape = (n_envs, n, ok.dim)
        self._reward_names = tuple(e0._rewards.weights) or ()
        self._next_double = vector_kernels.next_double_address(np.random.default_rng(0))
        self._ready = False
        self.autoreset = bool(autoreset)
        self._ended = np.zeros(n_envs, dtype=bool)
        # match m's Simulator, bound by _bind (reset() replaces a match's Simulator)
        self._sims: dict[int, Simulator] = {}

    # ------------------------------------------------------------------------------------
    def _seeds(self, seed: int | Sequence[int | None] | None) -> list[int | None]:
        if seed is None:
            return [None] * self.num_envs
        if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            return [int(seed) + m for m in range(self.num_envs)]
        if isinstance(seed, bool):
            raise TypeError(
                "reset(seed=...) takes an int, a sequence of seeds or None, not a bool"
            )
        seeds = list(seed)
        if len(seeds) != self.num_envs:
            raise ValueError(
                f"reset(seed=...) needs {self.num_envs} seeds, got {len(seeds)}"
            )
        return seeds

    def _bind(self, m: int) -> None:
        """Match m's new Simulator onto row m of the batched arrays (its arrays become views)."""
        sim = self.envs[m].sim
        if sim is None:
            raise RuntimeError(f"match {m} has no Simulator; call reset() first")
        self._sims[m] = sim
        if vector_kernels.next_double_address(sim.rng) != self._next_double:
            raise ValueError("vector_env needs PCG64 generators in its matches")
        for name, arr in self.state.items():
            row = arr[m]
            row[...] = getattr(sim, name)
            setattr(sim, name, row)
        sim._kick_accel, sim._kick_state = self._kick_accel[m], self._kick_state[m]
        self._addr[m] = vector_kernels.state_address(sim.rng)
        vector_match.attach_sim(sim, self._ints[m])
        ref = sim.referee
        self._cand[m] = False
        if ref is not None:
            vector_match.attach_referee(
                ref,
                self._ints[m],
                self._flts[m],
                self._score[m],
                self._catch_touched[m],
                self._cand[m],
                self._cand_x[m],
                self._cand_y[m],
            )

    def _autoreset(self, m: int) -> np.ndarray:
        """Match m's next episode in the step its last one ended: bitwise
        ``SoccerParallelEnv.reset()`` without a seed or options (its generator continues),
        which builds a new Simulator and Referee; here the match's own, bound to row m,
        are made new in place (no allocation, no re-binding): every attribute of a
        Simulator and a Referee just built for this configuration (``_Template``) is
        copied into them — arrays in place, those in the batch's tables through their
        properties, a new container for each (empty) container — and what an episode
        added is deleted; then the rest of ``SoccerParallelEnv.reset``, its own code
        (``_start_episode``: the ball, the players, the kick-off, the env's bookkeeping).
        Returns the observations
        (A, D). ``tests/test_vector_env.py`` compares every attribute with the single
        env's reset."""
        e = self.envs[m]
        sim = self._sims[m]
        cfg = e.config
        tp = self._template
        seed = int(e.np_random.integers(0, 2**63 - 1))
        tp.renew(sim, tp.sim_arrays, tp.sim_values, tp.sim_keys)
        # np.random.default_rng(seed)'s stream in the match's own generator: a new one
        # would cost its ctypes interface, and the kernels' state address stays valid
        sim.rng.bit_generator.state = np.random.PCG64(seed).state
        ref = sim.referee
        if ref is not None:
            ref = cast(Referee, ref)
            tp.renew(ref, (), tp.ref_values, tp.ref_keys)
            for part, (values, keys) in zip(ref.parts, tp.part_values, strict=True):
                tp.renew(part, (), values, keys)
        obs = e._start_episode(sim, cfg)
        self._score[m] = e._match.score
        return np.stack(obs)

    def reset(
        self,
        seed: int | Sequence[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset every match (seeds: module docs; ``options`` as for ``parallel_env``)."""
        seeds = self._seeds(seed)
        obs = np.empty(self._obs_shape, dtype=np.float32)
        agents = self.agents
        for m, e in enumerate(self.envs):
            o, _ = e.reset(seed=seeds[m], options=options)
            self._bind(m)
            obs[m] = np.stack([o[a] for a in agents])
            self._score[m] = e._match.score
        self._ready = True
        self._ended[:] = False
        if seed is not None:
            self.action_space.seed(None if seeds[0] is None else seeds[0])
        return obs, {"score": self._score.copy()}

    def reset_match(
        self, m: int, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> np.ndarray:
        """Reset match ``m`` alone (``seed``: its env's ``reset(seed=)``); returns its
        observations (A, D). Without ``options`` the match's objects are renewed in
        place, as at an automatic reset (``_autoreset``).

        Raises:
            RuntimeError: before :meth:`reset`.
            ValueError: ``m`` is not a match index (0 to ``num_envs`` - 1).
        """
        if not self._ready:
            raise RuntimeError("reset_match() before reset(); call reset() first")
        if (
            isinstance(m, bool)
            or not isinstance(m, (int, np.integer))
            or not (0 <= m < self.num_envs)
        ):
            raise ValueError(
                f"reset_match(m): m must be a match index from 0 to {self.num_envs - 1}, "
                f"got {m!r}"
            )
        e = self.envs[m]
        self._ended[m] = False
        if options is None:  # SoccerParallelEnv.reset's seeding, then the match renewed
            if seed is not None:
                e.np_random, e.np_random_seed = seeding.np_random(seed)
            return self._autoreset(m)
        o, _ = e.reset(seed=seed, options=options)
        self._bind(m)
        self._score[m] = e._match.score
        return np.stack([o[a] for a in self.agents])

    def _decode(self, actions: Any) -> None:
        act = self.envs[0].action_kind
        if self._discrete:
            a = np.asarray(actions)
            if a.shape != self._kind.shape or a.dtype.kind not in "iu":
                raise ValueError(
                    f"actions must be integers of shape {self._kind.shape} (matches, agents), "
                    f"got {a.dtype} {a.shape}"
                )
            bad = (a < 0) | (a >= act._n)
            if bad.any():
                m, i = (int(v) for v in np.argwhere(bad)[0])
                raise ValueError(
                    f"action for match {m}, agent {self.agents[i]!r} must be in "
                    f"0..{act._n - 1}, got {int(a[m, i])}"
                )
            vector_kernels.decode_table(
                a.astype(np.int64),
                act._goalie,
                act.t_kind,
                act.t_a0,
                act.t_a1,
                CATCH,
                NOOP,
                self._kind,
                self._a0,
                self._a1,
            )
            return
        a = np.asarray(actions)
        shape = self._kind.shape + act.space.shape
        if a.shape != shape or a.dtype.kind not in "biuf":
            raise ValueError(
                f"actions must be numbers of shape {shape} (matches, agents, values), "
                f"got {a.dtype} {a.shape}"
            )
        vector_kernels.decode_commands(
            a.astype(np.float64),
            act._goalie,
            act.lo,
            act.hi,
            len(SELECT),
            _SELECT_KIND,
            self._kind,
            self._a0,
            self._a1,
            self._bad,
        )
        if (self._bad >= 0).any():
            m = int(np.flatnonzero(self._bad >= 0)[0])
            i = int(self._bad[m])
            raise ValueError(
                f"action for match {m}, agent {self.agents[i]!r} is not finite: "
                f"{a[m, i].tolist()} (NaN and infinity are refused)"
            )

    def step(
        self, actions: Any
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict]:
        """One server cycle of every match (arrays: module docs).

        Raises:
            RuntimeError: before :meth:`reset`.
            ValueError: actions of the wrong shape or type, out of range or not finite
                (the message names the match and the agent).
        """
        if not self._ready:
            raise RuntimeError("step() called before reset(); call reset() first")
        if self._ended.any():
            m = int(np.flatnonzero(self._ended)[0])
            raise RuntimeError(
                f"match {m} has ended; call reset_match({m}) (autoreset=False)"
            )
        self._decode(actions)
        envs = self.envs
        sims = self._sims
        n_envs = self.num_envs
        cls, play_on, holder = self._cls, self._play_on, self._holder
        st, pr, ints, tb = self.state, self._probe, self._ints, self._tables
        p = pr.params
        prev_code = ints[:, vector_match.MODE].copy()
        np.logical_not(tb.kick_refused[prev_code], out=self._kick_allowed)
        prev_ball = st["pos"][:, 0].copy()
        kinds, a0, a1 = self._kind, self._a0, self._a1
        vector_kernels.act_basic(
            kinds,
            a0,
            a1,
            self._kick_allowed,
            self._addr,
            vector_kernels.NEXT_DOUBLE_ADDRESS,
            st["command_done"],
            st["leg_on"],
            st["leg_busy"],
            st["leg_power"],
            st["leg_dir"],
            st["leg_rate"],
            st["dash_cycles"],
            st["pos"],
            st["vel"],
            st["acc"],
            st["body"],
            st["body_c"],
            self._kick_accel,
            self._kick_state,
            self._kicks,
            self._extra,
            pr.inertia,
            pr.rand,
            pr.kickable_area,
            pr.psize,
            pr.kick_power_rate,
            pr.kickable_margin,
            pr.kick_rand,
            pr._dash_limits,
            pr._turn_limits,
            pr._kick_limits,
            p.ball_size,
            p.ball_speed_max,
            p.ball_decay,
            p.side_dash_rate,
            p.back_dash_rate,
            pr._player_rand,
            pr._kick_rand,
            TURN,
            KICK,
            DASH,
            TACKLE,
        )
        taken = self._kicked
        vector_kernels.take_kicks(
            self._kicks,
            self._kick_state,
            self._kick_accel,
            ints,
            self._flts,
            self._cand,
            self._cand_x,
            self._cand_y,
            self._catch_touched,
            taken,
            st["pos"],
            st["dash_count"],
            tb.side,
            pr.unum,
            tb.play_on,
            tb.starts_play,
            tb.no_marks,
            self._touch_fast,
            p.use_offside,
            p.free_kick_faults,
            tb.out_x,
            self._restarted,
        )
        slow, resume = self._slow, self._resume
        vector_kernels.act_extra(
            kinds,
            a0,
            self._kicks,
            self._kick_state,
            self._cand,
            ints,
            tb.catch_mode_ok,
            tb.move_allowed,
            tb.free_kick,
            st["command_done"],
            st["leg_busy"],
            st["tackle_cycles"],
            st["catch_ban"],
            st["pos"],
            st["body_c"],
            pr.goalie,
            pr.catch_stretch,
            p.use_offside,
            p.offside_active_area_size,
            p.tackle_dist,
            p.tackle_back_dist,
            p.tackle_width,
            p.tackle_exponent,
            p.tackle_cycles,
            p.catch_ban_cycle,
            p.min_catch_angle,
            p.max_catch_angle,
            p.catchable_area_l,
            p.catchable_area_w,
            TACKLE,
            CATCH,
            MOVE,
            slow,
            resume,
            self._touch_fast,  # tackles with a chance heard as kicks (take_kicks' gate)
            taken,
            self._tackled,
            self._addr,
            vector_kernels.NEXT_DOUBLE_ADDRESS,
            st["vel"],
            st["acc"],
            self._flts,
            self._cand_x,
            self._cand_y,
            self._catch_touched,
            st["dash_count"],
            tb.side,
            pr.unum,
            tb.no_marks,
            tb.out_x,
            pr.kickable_area,
            pr.kick_rand,
            p.free_kick_faults,
            tb.play_on,
            tb.starts_play,
            tb.tackle_refused,
            self._tackle_consts,
        )
        # set plays the kernels started (a kick, a tackle that won the ball): the
        # Python state
        started = self._restarted | (self._tackled & tb.starts_play[prev_code])
        if started.any():
            for m in np.flatnonzero(started).tolist():
                _play_started(cast(Referee, sims[m].referee))
            self.compiled_events["set_play_kick"] += int(self._restarted.sum())
        for m in np.flatnonzero(
            slow
        ).tolist():  # the rest of Simulator.act, its own code
            sim = sims[m]
            if slow[m] == vector_kernels.SLOW_KICK:
                sim._after_kicks()
                if self._extra[m]:
                    _act_rest(sim, kinds[m], a0[m], a1[m], 0)
            else:
                if taken[m].any():  # the kick take_kicks took (_after_kicks)
                    sim.kicked_by = frozenset(np.flatnonzero(taken[m]).tolist())
                _act_rest(sim, kinds[m], a0[m], a1[m], int(resume[m]))
        code = ints[:, vector_match.MODE]  # the mode class (Simulator.step)
        np.take(tb.mode_class, code, out=cls)
        ints[cls == vector_kernels.STOPPAGE, vector_match.HOLDER] = -1
        np.equal(code, tb.play_on, out=play_on)
        holder[:] = ints[:, vector_match.HOLDER]
        vector_kernels.cycle_motion(
            cls,
            play_on,
            holder,
            self._addr,
            vector_kernels.NEXT_DOUBLE_ADDRESS,
            st["pos"],
            st["vel"],
            st["acc"],
            st["body"],
            st["body_c"],
            st["neck"],
            st["neck_c"],
            st["stamina"],
            st["effort"],
            st["leg_on"],
            st["leg_power"],
            st["leg_dir"],
            st["leg_rate"],
            st["leg_busy"],
            st["turn_neck_done"],
            st["dash_cycles"],
            st["tackle_cycles"],
            st["foul_cycles"],
            st["command_done"],
            st["dash_count"],
            st["collided"],
            st["post_collided"],
            self._touched,
            self._overlap,
            pr.extra_stamina,
            pr.dash_power_rate,
            pr.psize,
            pr.slowness,
            pr.rand,
            pr.accel_max,
            pr.speed_max,
            pr.size,
            pr.decay,
            GOAL_POST_RADIUS,
            pr._post_x,
            pr._post_y,
            p.min_dash_power,
            p.max_dash_power,
            pr._player_rand,
            pr._any_rand,
        )
        n = len(self.agents)
        rewards = np.zeros((n_envs, n))
        terms = np.zeros((len(self._reward_names), n_envs, n))
        terminated = np.zeros(n_envs, dtype=bool)
        truncated = np.zeros(n_envs, dtype=bool)
        touched, overlap = self._touched, self._overlap
        vector_kernels.settle_fast(
            slow,
            cls,
            ints,
            self._flts,
            self._catch_touched,
            overlap,
            touched,
            taken,
            st["collided"],
            st["pos"],
            st["vel"],
            st["acc"],
            pr.size,
            prev_ball,
            self._kickable,
            self._cand,
            envs[0]._area2,
            tb.quiet_kind,
            self._referee_fast,
            tb.half_time,
            tb.normal_time,
            tb.out_x,
            tb.out_y,
            tb.stuck_on,
            tb.stuck_area2,
            p.drop_ball_time,
            tb.field_x,
            tb.field_y,
            p.use_offside,
            p.forbid_kick_off_offside,
            p.proper_goal_kicks,
            p.ball_size,
            pr.psize,
            pr.side,
            envs[0]._max_ball_step2,
            self._max_cycles,
            tb.side,
            tb.term_codes,
            tb.weights,
            tb.kernel_rewards,
            rewards,
            terms,
            truncated,
            self._events,
            self._score,
            self._goal_fast,
            p.goal_width,
            tb.goal_codes,
            self._event_player,
            tb.kick_off_codes,
            self._touch_fast,
            p.free_kick_faults,
            st["dash_count"],
            self._cand_x,
            self._cand_y,
            pr.unum,
        )
        self.fallbacks += np.bincount(slow, minlength=4)
        if self._events.any():  # events the kernel ran: the referee's Python state
            dropped = np.flatnonzero(self._events == vector_kernels.EV_DROP_BALL)
            self.compiled_events["drop_ball"] += len(dropped)
            for m in dropped.tolist():
                _dropped(cast(Referee, sims[m].referee))
            goals = np.flatnonzero(self._events == vector_kernels.EV_GOAL)
            self.compiled_events["goal"] += len(goals)
            for m in goals.tolist():
                _goal_scored(envs[m], int(self._event_player[m]))
            kick_offs = np.flatnonzero(self._events == vector_kernels.EV_KICK_OFF)
            self.compiled_events["kick_off"] += len(kick_offs)
            for m in kick_offs.tolist():
                _kicked_off(cast(Referee, sims[m].referee))
            self.compiled_events["touch"] += int(
                np.count_nonzero(self._events == vector_kernels.EV_TOUCH)
            )
        slow_matches = np.flatnonzero(slow).tolist()
        kicks_taken: np.ndarray = np.any(taken, axis=1)
        quiet = slow == 0
        tackles = self._tackled & quiet
        self.compiled_events["kick"] += int(
            np.count_nonzero(kicks_taken & quiet)
        ) - int(np.count_nonzero(tackles))
        self.compiled_events["tackle"] += int(np.count_nonzero(tackles))
        for m in slow_matches:  # the held ball, the referee and the clock, its own code
            sim = sims[m]
            if kicks_taken[m] and slow[m] == vector_kernels.SLOW_REFEREE:
                sim.kicked_by = frozenset(np.flatnonzero(taken[m]).tolist())
            ref = sim.referee
            c = cls[m]
            if overlap[m] and ref is not None:
                for i in np.flatnonzero(touched[m]):
                    ref.ball_touched(int(i))
            if c == vector_kernels.PLAYING:
                if sim.ball_holder >= 0:
                    sim._place_held_ball()
                sim.time += 1
                sim.stoppage = 0
                if ref is not None:
                    ref.analyse()
            elif c == vector_kernels.STOPPAGE:
                if sim.ball_holder >= 0:
                    sim._place_held_ball()
                sim.stoppage += 1
                if ref is not None and ref.analyse():
                    sim.time += 1
                    sim.stoppage = 0
            else:
                sim.stoppage += 1
                if c == vector_kernels.BEFORE_KICK_OFF and ref is not None:
                    ref.analyse()
        vector_kernels.cycle_stamina(
            self._active,
            st["stamina"],
            st["effort"],
            st["recovery"],
            st["capacity"],
            st["catch_ban"],
            pr.effort_min,
            pr.effort_max,
            pr.stamina_inc_max,
            p.stamina_max,
            p.recover_dec_thr,
            p.recover_dec,
            p.recover_min,
            p.effort_dec_thr,
            p.effort_dec,
            p.effort_inc_thr,
            p.effort_inc,
            p.stamina_capacity,
        )
        if not tb.kernel_rewards:  # terms the kernel does not know: their own code
            fast = np.flatnonzero(slow == vector_kernels.FAST).tolist()
            self._fast_rewards(fast, prev_ball, rewards, terms)
        for m in slow_matches:  # the env's bookkeeping and rewards, its own code
            e = envs[m]
            sim = sims[m]
            kicked = sim.kicked_by
            sim.kicked_by = frozenset()
            sim.recorded_tackles.clear()
            sim.cycle += 1
            prev_mode = MODE_NAMES[prev_code[m]]
            score, terminated[m], truncated[m] = e._settle(
                prev_mode, float(prev_ball[m, 0]), float(prev_ball[m, 1]), kicked
            )
            total, values = e._rewards.compute(sim, e._events)
            rewards[m] = total
            for k, v in enumerate(values.values()):
                terms[k, m] = v
            self._score[m] = score
        code = ints[:, vector_match.MODE]
        holder[:] = ints[:, vector_match.HOLDER]
        np.take(self._obs_kind._mode_l, code, out=self._mode_l)
        np.take(self._obs_kind._mode_r, code, out=self._mode_r)
        np.divide(
            ints[:, vector_match.ENV_CYCLE], self._max_cycles, out=self._t_episode
        )
        reg = self._obs_kind._regulation
        if reg > 0:
            np.divide(ints[:, vector_match.TIME], reg, out=self._t_match)
        obs = self._observe()
        done = terminated | truncated
        terms_out = dict(zip(self._reward_names, terms))
        infos: dict[str, Any] = {"score": self._score.copy(), "reward_terms": terms_out}
        if done.any() and not self.autoreset:
            self._ended |= done
            for m in np.flatnonzero(done).tolist():
                envs[m].agents = []
        elif done.any():
            final = np.zeros_like(obs)  # the ended matches' rows, zeros elsewhere
            final[done] = obs[done]
            infos["final_obs"] = final
            infos["_final_obs"] = done.copy()
            for m in np.flatnonzero(done).tolist():
                envs[m].agents = []
                obs[m] = self._autoreset(m)
        return obs, rewards, terminated, truncated, infos

    def _fast_rewards(
        self,
        fast: list[int],
        prev_ball: np.ndarray,
        rewards: np.ndarray,
        terms: np.ndarray,
    ) -> None:
        """The reward terms of quiet cycles by the terms' own code (a term the kernel
        does not compute is selected): the step events of such a cycle, then
        ``Rewards.compute``."""
        ints = self._ints
        for m in fast:
            e = self.envs[m]
            sim = self._sims[m]
            ev = e._events
            bx, by = sim.pos[0].tolist()
            pbx, pby = float(prev_ball[m, 0]), float(prev_ball[m, 1])
            dx, dy = bx - pbx, by - pby
            possession = int(ints[m, vector_match.POSSESSION])
            ev.goal, ev.prev_ball, ev.ball = 0, (pbx, pby), (bx, by)
            ev.restarted = dx * dx + dy * dy > e._max_ball_step2
            ev.toucher, ev.possessor, ev.kicked = -1, e._match.possessor, frozenset()
            ev.possession = ev.prev_possession = possession
            total, values = e._rewards.compute(sim, ev)
            rewards[m] = total
            for k, v in enumerate(values.values()):
                terms[k, m] = v

    def _observe(self) -> np.ndarray:
        ok, st, pr = self._obs_kind, self.state, self._probe
        out = np.empty(self._obs_shape, dtype=np.float32)
        vector_kernels.full_obs_batch(
            out,
            st["pos"],
            st["vel"],
            st["body"],
            st["stamina"],
            pr.goalie,
            st["tackle_cycles"],
            st["foul_cycles"],
            self._kickable,
            pr.side,
            ok.mate_idx,
            ok.opp_idx,
            self._holder,
            self._mode_l,
            self._mode_r,
            ok.mode_offset,
            self._score,
            self._t_episode,
            self._t_match,
            ok._consts,
        )
        return out

    def close(self) -> None:
        """Close every match."""
        for e in self.envs:
            e.close()

    def __repr__(self) -> str:
        return f"SoccerVectorEnv(num_envs={self.num_envs}, agents={len(self.agents)})"


class QuietCycle:
    """The single env's compiled cycle: the batched env's kernels on a batch of one.

    ``SoccerParallelEnv.step`` hands its match here when the configuration is one the
    batched env runs (:meth:`supports`). A quiet cycle (module docs: no event, the
    referee only counts) runs wholly in the kernels — the commands, the physics, the
    referee's counters, the env's bookkeeping and the reward terms — and the rest in the
    single env's own Python code from the first point where the cycle stops being
    quiet, exactly as the batched env runs a match that leaves its compiled cycle; so
    the step is bitwise the Python one (``tests/test_env_quiet_cycle.py``).

    The match's objects stay as the single env builds them (no attribute becomes a
    property): the kernels work on (1, ...) views of the simulator's arrays, and the
    scalars they read and write (the play mode, the clock, the ball holder, the
    referee's per-cycle counters, the env's step count and possession:
    :mod:`soccer_env.vector_match`'s columns) are copied into a one-row table before the
    cycle and, where the kernels ran it, back after it.
    """

    def __init__(self, env: SoccerParallelEnv) -> None:
        self.tables = _Tables(env)
        n = env.roster.n
        self.n = n
        self.ints = np.zeros((1, vector_match.N_INTS), dtype=np.int64)
        self.flts = np.zeros((1, vector_match.N_FLOATS))
        self.catch_touched = np.zeros((1, 2), dtype=bool)
        self.cand = np.zeros((1, n), dtype=bool)
        self._cand_set = False
        self.kind, self.a0, self.a1 = env._kind[None], env._a0[None], env._a1[None]
        self.prev_ball = np.zeros((1, 2))
        self.kick_allowed = np.zeros(1, dtype=bool)
        self.kicks = np.zeros(1, dtype=bool)
        self.extra = np.zeros(1, dtype=bool)
        self.slow = np.zeros(1, dtype=np.int64)
        self.resume = np.zeros(1, dtype=np.int64)
        self.cls = np.zeros(1, dtype=np.int64)
        self.play_on = np.zeros(1, dtype=bool)
        self.holder = np.zeros(1, dtype=np.int64)
        self.touched = np.zeros((1, n), dtype=np.int64)
        self.overlap = np.zeros(1, dtype=bool)
        self.active = np.ones(1, dtype=bool)
        self.rewards = np.zeros((1, n))
        self.terms = np.zeros((len(env._rewards.weights), 1, n))
        self.truncated = np.zeros(1, dtype=bool)
        self.events = np.zeros(1, dtype=np.int64)
        self.addr = np.zeros(1, dtype=np.uint64)
        self.reward_names = tuple(env._rewards.weights)
        self.sim: Simulator | None = None
        self.rng: np.random.Generator | None = None
        self._max_cycles = -1
        #: cycles by the path they took (``vector_kernels.FAST``, ``SLOW_KICK``,
        #: ``SLOW_COMMAND``, ``SLOW_REFEREE``: where the Python code took over)
        self.paths = [0, 0, 0, 0]
        #: of the ``FAST`` cycles, those with a drop ball the kernels ran
        self.events_run = 0

    @staticmethod
    def supports(env: SoccerParallelEnv) -> bool:
        """Whether the kernels run this env's cycles: they are compiled (without numba
        they would run as slow Python), and the configuration is one the batched env
        runs (rcss collisions, the full observation, default player types; wind:
        :meth:`bind`), the referee on and one they know (no illegal defence), no game
        log, no sensor commands."""
        cfg, p = env.config, env.params
        return (
            hasattr(vector_kernels.cycle_motion, "py_func")  # compiled by numba
            and bool(cfg.referee)
            and p.illegal_defense_number == 0
            and p.collision_model == "rcss"
            and cfg.obs_kind == "full"
            and type(env.observation_kind).__name__ == "FullObservation"
            and env._type_ids is None
            and env._rcg is None
            and env._to_senses is None
        )

    def bind(self, env: SoccerParallelEnv, sim: Simulator) -> bool:
        """Point the kernels' arguments at ``sim`` (a new match, or one restored by
        ``set_state``); False: this match cannot run here (wind, a generator that is
        not PCG64)."""
        self.sim = None
        if (
            sim._wind_rand >= EPS
            or sim.referee is None
            or vector_kernels.next_double_address(sim.rng) != _PCG64_NEXT_DOUBLE
        ):
            return False
        self.rng = sim.rng
        self.addr[0] = vector_kernels.state_address(sim.rng)
        st = {name: getattr(sim, name)[None] for name in STATE_ARRAYS}
        tb, p, pr = self.tables, sim.params, sim
        # vector_kernels.quiet_cycle's arguments, in its order
        head = (
            self.kind,
            self.a0,
            self.a1,
            self.ints,
            self.flts,
            self.catch_touched,
            self.cand,
            self.prev_ball,
            self.kick_allowed,
            self.kicks,
            self.extra,
            self.slow,
            self.resume,
            self.cls,
            self.play_on,
            self.holder,
            self.touched,
            self.overlap,
            self.active,
            self.rewards,
            self.terms,
            self.truncated,
            self.events,
            env._match.kickable[None],
            self.addr,
            vector_kernels.NEXT_DOUBLE_ADDRESS,
            *(
                st[name]
                for name in (
                    "pos",
                    "vel",
                    "acc",
                    "body",
                    "body_c",
                    "neck",
                    "neck_c",
                    "stamina",
                    "effort",
                    "recovery",
                    "capacity",
                    "leg_on",
                    "leg_busy",
                    "leg_power",
                    "leg_dir",
                    "leg_rate",
                    "dash_cycles",
                    "tackle_cycles",
                    "foul_cycles",
                    "command_done",
                    "dash_count",
                    "collided",
                    "post_collided",
                    "turn_neck_done",
                    "catch_ban",
                )
            ),
            sim._kick_accel[None],
            sim._kick_state[None],
            pr.inertia,
            pr.rand,
            pr.kickable_area,
            pr.psize,
            pr.kick_power_rate,
            pr.kickable_margin,
            pr.kick_rand,
            pr._dash_limits,
            pr._turn_limits,
            pr._kick_limits,
            pr.goalie,
            pr.catch_stretch,
            pr.extra_stamina,
            pr.dash_power_rate,
            pr.slowness,
            pr.accel_max,
            pr.speed_max,
            pr.size,
            pr.decay,
            pr._post_x,
            pr._post_y,
            pr.side,
            pr.effort_min,
            pr.effort_max,
            pr.stamina_inc_max,
            env._area2,
            pr._player_rand,
            pr._kick_rand,
            pr._any_rand,
            tb.kick_refused,
            tb.mode_class,
            tb.play_on,
            tb.catch_mode_ok,
            tb.move_allowed,
            tb.free_kick,
            tb.quiet_kind,
            tb.side,
            tb.term_codes,
            tb.weights,
            tb.kernel_rewards,
            p.ball_size,
            p.ball_speed_max,
            p.ball_decay,
            p.side_dash_rate,
            p.back_dash_rate,
            p.use_offside,
            p.offside_active_area_size,
            p.tackle_dist,
            p.tackle_back_dist,
            p.tackle_width,
            p.tackle_exponent,
            p.tackle_cycles,
            p.catch_ban_cycle,
            p.min_catch_angle,
            p.max_catch_angle,
            p.catchable_area_l,
            p.catchable_area_w,
            GOAL_POST_RADIUS,
            p.min_dash_power,
            p.max_dash_power,
            tb.half_time,
            tb.normal_time,
            tb.out_x,
            tb.out_y,
            tb.stuck_on,
            tb.stuck_area2,
            p.drop_ball_time,
            tb.field_x,
            tb.field_y,
            p.forbid_kick_off_offside,
            p.proper_goal_kicks,
            env._max_ball_step2,
        )
        self._tail = (
            p.stamina_max,
            p.recover_dec_thr,
            p.recover_dec,
            p.recover_min,
            p.effort_dec_thr,
            p.effort_dec,
            p.effort_inc_thr,
            p.effort_inc,
            p.stamina_capacity,
            TURN,
            KICK,
            DASH,
            TACKLE,
            CATCH,
            MOVE,
        )
        self._head = head
        self._max_cycles = -1  # the arguments are completed at the first step
        self._stamina = (
            self.active,
            st["stamina"],
            st["effort"],
            st["recovery"],
            st["capacity"],
            st["catch_ban"],
            pr.effort_min,
            pr.effort_max,
            pr.stamina_inc_max,
            p.stamina_max,
            p.recover_dec_thr,
            p.recover_dec,
            p.recover_min,
            p.effort_dec_thr,
            p.effort_dec,
            p.effort_inc_thr,
            p.effort_inc,
            p.stamina_capacity,
        )
        self.sim = sim
        return True

    def step(
        self, env: SoccerParallelEnv, sim: Simulator
    ) -> tuple[tuple[int, int], bool, bool, list[float], dict[str, list[float]]]:
        """One cycle of the env's match with its commands filled (``env._kind`` ...):
        returns (score, terminated, truncated, rewards, reward terms), as
        ``SoccerParallelEnv.step`` computes them."""
        ref = cast(Referee, sim.referee)
        tr, bs, fk = ref.time_ref, ref.ball_stuck_ref, ref.free_kick_ref
        tc, cr, off = ref.touch_ref, ref.catch_ref, ref.offside_ref
        prev_mode = sim.play_mode
        ints = self.ints
        # the scalars the kernels read (vector_match's column order)
        ints[0, : vector_match.N_QUIET_INTS] = (
            MODE_CODE[prev_mode],
            sim.ball_holder,
            sim.time,
            sim.stoppage,
            sim.cycle,
            env._cycle,
            env._possession,
            tr.half_time_count,
            bs.counter,
            ref.kick_off_side,
            fk.timer,
            tc.after_goal_time,
            fk.after_fault_time,
            off.after_time,
            cr.after_back_pass_time,
            cr.after_catch_fault_time,
            ref.foul_ref.after_foul_time,
        )
        self.flts[0, : vector_match.N_QUIET_FLOATS] = (
            bs.last + tc.prev_ball + off.offside_pos
        )
        ints[0, vector_match.FK_TAKEN] = fk.kick_taken_flag  # goal kicks read it
        self.catch_touched[0] = cr.touched
        cands = ref.offside_ref.candidates
        if cands or self._cand_set:
            cand = self.cand[0]
            cand[:] = False
            for c, _, _ in cands:
                cand[c] = True
            self._cand_set = bool(cands)
        if self._max_cycles != env.max_cycles:
            self._max_cycles = env.max_cycles
            self._args = (*self._head, env.max_cycles, *self._tail)
        slow = vector_kernels.quiet_cycle(*self._args)
        self.paths[slow] += 1
        if slow == vector_kernels.FAST:
            return self._quiet_end(env, sim, ref)
        pbx, pby = self.prev_ball[0].tolist()
        if (
            slow != vector_kernels.SLOW_REFEREE
        ):  # the rest of Simulator.act, its own code
            if slow == vector_kernels.SLOW_KICK:
                sim._after_kicks()
                if self.extra[0]:
                    _act_rest(sim, env._kind, env._a0, env._a1, 0)
            else:
                _act_rest(sim, env._kind, env._a0, env._a1, int(self.resume[0]))
            kicked = sim.kicked_by  # successful kicks and tackles (step() forgets them)
            sim.step()
            return self._python_end(env, sim, prev_mode, pbx, pby, kicked)
        # moved; the held ball, the referee and the clock, their own code (as the
        # batched env runs a match that leaves its compiled cycle here)
        c = int(self.cls[0])
        if c == vector_kernels.STOPPAGE:
            sim.ball_holder = -1
        if self.overlap[0]:
            for i in np.flatnonzero(self.touched[0]).tolist():
                ref.ball_touched(i)
        if c == vector_kernels.PLAYING:
            if sim.ball_holder >= 0:
                sim._place_held_ball()
            sim.time += 1
            sim.stoppage = 0
            ref.analyse()
        elif c == vector_kernels.STOPPAGE:
            if sim.ball_holder >= 0:
                sim._place_held_ball()
            sim.stoppage += 1
            if ref.analyse():
                sim.time += 1
                sim.stoppage = 0
        else:
            sim.stoppage += 1
            if c == vector_kernels.BEFORE_KICK_OFF:
                ref.analyse()
        vector_kernels.cycle_stamina(*self._stamina)
        kicked = sim.kicked_by
        sim.kicked_by = frozenset()
        sim.recorded_tackles.clear()
        sim.cycle += 1
        return self._python_end(env, sim, prev_mode, pbx, pby, kicked)

    def _quiet_end(
        self, env: SoccerParallelEnv, sim: Simulator, ref: Referee
    ) -> tuple[tuple[int, int], bool, bool, list[float], dict[str, list[float]]]:
        """After a cycle the kernels ran whole: their scalars back into the objects,
        ``SoccerParallelEnv._settle`` of a quiet cycle (no goal, no touch, no end but
        truncation; the kickable flags are the kernel's) and the rewards."""
        bs, fk, tc = ref.ball_stuck_ref, ref.free_kick_ref, ref.touch_ref
        cr = ref.catch_ref
        (
            _,
            sim.ball_holder,
            sim.time,
            sim.stoppage,
            sim.cycle,
            cycle,
            possession,
            _,
            bs.counter,
            ref.kick_off_side,
            fk.timer,
            tc.after_goal_time,
            fk.after_fault_time,
            ref.offside_ref.after_time,
            cr.after_back_pass_time,
            cr.after_catch_fault_time,
            ref.foul_ref.after_foul_time,
        ) = self.ints[0, : vector_match.N_QUIET_INTS].tolist()
        sx, sy, px, py, _, _ = self.flts[0, : vector_match.N_QUIET_FLOATS].tolist()
        bs.last, tc.prev_ball = (sx, sy), (px, py)
        touched = cr.touched
        touched[0] = touched[1] = False
        if self.events[0] == vector_kernels.EV_DROP_BALL:
            self.events_run += 1
            _dropped(ref)
        env._cycle = cycle
        m = env._match
        m.cycle = cycle
        pbx, pby = self.prev_ball[0].tolist()
        bx, by = sim.pos[0].tolist()
        dx, dy = bx - pbx, by - pby
        ev = env._events
        ev.goal, ev.prev_ball, ev.ball = 0, (pbx, pby), (bx, by)
        ev.restarted = dx * dx + dy * dy > env._max_ball_step2
        ev.toucher, ev.possessor, ev.kicked = -1, m.possessor, frozenset()
        ev.possession = ev.prev_possession = possession
        if self.tables.kernel_rewards:
            total = self.rewards[0].tolist()
            values = dict(zip(self.reward_names, self.terms[:, 0].tolist()))
        else:
            total, values = env._rewards.compute(sim, ev)
        return m.score, False, bool(self.truncated[0]), total, values

    @staticmethod
    def _python_end(
        env: SoccerParallelEnv,
        sim: Simulator,
        prev_mode: PlayMode,
        pbx: float,
        pby: float,
        kicked: frozenset[int],
    ) -> tuple[tuple[int, int], bool, bool, list[float], dict[str, list[float]]]:
        score, terminated, truncated = env._settle(prev_mode, pbx, pby, kicked)
        total, values = env._rewards.compute(sim, env._events)
        return score, terminated, truncated, total, values
