"""The soccer-server cycle: rcssserver 19.0.0 dynamics over numpy state and a pymunk Space.

One :class:`Simulator` is one match: the ball, up to 11 + 11 players and the four goal
posts. Commands take effect when they are given, as the server's do when it parses them
(turn, turn_neck, kick, tackle, catch, move); dashes are stored in the legs and act at the
start of the next :meth:`Simulator.step`. One ``step()`` is one 100 ms cycle in the
server's order (spec §2.3)::

    1. dash effects (accel, bipedal rotation, stamina use), then the command flags reset
    2. by play mode: before_kick_off → only angles commit and players stop;
       stoppages → objects move, time frozen; time_over → nothing; else objects move, ++time
       moving = per object: accel cap → vel += accel → speed cap (only if accel ≠ 0),
                commit angles, noise, wind, goal posts, pos += vel, vel *= decay
                then collisions ("rcss": §5; "pymunk": the contact solver), ball in the
                goalie's hands
       then the referee analyses (if one is attached)
    3. stamina, effort, recovery, capacity; goalie catch ban counts down

Frame and units are the server's global frame: +x towards the right goal, +y down,
metres, metres per cycle, and degrees at the API (radians inside). Velocities are stored
after the end-of-cycle decay, as the server stores them.

Collision models (``ServerParams.collision_model``):

* ``"rcss"`` (default) — the server's own: end-position overlap tests, equal-displacement
  separation, ``vel *= -0.1``, analytic post bounces. It reproduces every recording of the
  real server and is the faster one, so it is the default.
* ``"pymunk"`` — pymunk's contact solver with sub-steps: masses (ball_weight,
  player_weight) and restitution matter, and swept contact times make sure a fast ball
  never passes through a player or a post. Where no contact happens in a cycle both
  models move objects identically.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, Protocol, cast

import numpy as np

from soccer_env import commands
from soccer_env import kernels
from soccer_env.areas import RArea
from soccer_env.geometry import (
    PI,
    deg2rad,
    norms,
    rad2deg,
)
from soccer_env.params import (
    EPS,
    GOAL_POST_RADIUS,
    HALF_LENGTH,
    HALF_WIDTH,
    PITCH_MARGIN,
    WIND_WEIGHT,
    ServerParams,
)
from soccer_env.play_modes import (
    BACK_PASS,
    BEFORE_KICK_OFF,
    CATCH_FAULT,
    FOUL_CHARGE,
    FOUL_PUSH,
    FREE_KICK,
    FREE_KICK_FAULT,
    GOAL,
    ILLEGAL_DEFENSE,
    KICK_OFF,
    LEFT,
    OFFSIDE,
    PENALTY_MODES,
    PLAY_ON,
    RIGHT,
    TIME_OVER,
    PlayMode,
)


#: play modes that stop the objects and the clock (``Stadium::step``'s stoppages)
STOPPAGE_MODES: frozenset[PlayMode] = frozenset(
    {
        *GOAL,
        *OFFSIDE,
        *ILLEGAL_DEFENSE,
        *FOUL_CHARGE,
        *FOUL_PUSH,
        *BACK_PASS,
        *FREE_KICK_FAULT,
        *CATCH_FAULT,
    }
)
#: play modes in which a kick is refused (``Player::kick``)
KICK_REFUSED_MODES = STOPPAGE_MODES | {BEFORE_KICK_OFF, TIME_OVER}
#: ... and a tackle's effect (``Player::tackle``: a catch fault does not stop it)
TACKLE_REFUSED_MODES = KICK_REFUSED_MODES - set(CATCH_FAULT)
#: play modes in which a player's ``move`` is allowed (else only the goalie's, see _move)
MOVE_ALLOWED_MODES = frozenset({BEFORE_KICK_OFF, *GOAL})
#: play modes in which a goalie may catch (``Player::catchBall``)
CATCH_ALLOWED_MODES = PENALTY_MODES | {PLAY_ON}

# action kinds of the vectorised command interface (Simulator.act)
NOOP, DASH, TURN, KICK, TACKLE, CATCH, MOVE = range(7)


class Referee(Protocol):
    """What the simulator tells a referee (rcssserver's ``Referee`` callbacks)."""

    def kick_taken(self, player: int, accel: float) -> None: ...
    def tackle_taken(self, player: int, accel: float, foul: bool) -> None: ...
    def failed_tackle_taken(self, player: int, foul: bool) -> None: ...
    def ball_touched(self, player: int) -> None: ...
    def ball_caught(self, player: int) -> None: ...
    def ball_punched(self, player: int) -> None: ...
    def failed_kick_taken(self, player: int) -> None: ...
    def play_mode_changed(self, mode: PlayMode) -> None: ...
    def kick_off(self) -> None: ...
    def analyse(self) -> bool:
        """Analyse the cycle; return True if the play mode changed."""
        ...


class _SnapshotReferee(Referee, Protocol):
    """A referee whose state goes into :meth:`Simulator.get_state` snapshots."""

    def get_state(self) -> dict[str, Any]: ...
    def set_state(self, state: dict[str, Any]) -> None: ...


class Simulator:
    """One match of rcssserver physics.

    Args:
        params: the parameter set (defaults: rcssserver 19.0.0).
        n_left: players of the left team (0–11), uniform numbers 1..n_left.
        n_right: players of the right team (0–11).
        goalies: uniform numbers that are goalies, per side: ``(left_unum, right_unum)``,
            ``None`` for no goalie on that side. Default: uniform 1 of each non-empty side.
        team_names: names used by trainer ``(move (player TEAM UNUM) ...)`` commands.
        rng: the random generator for every noise draw (a seed or a Generator).
        play_mode: the initial play mode (the server starts in ``before_kick_off``).

    Player index ``i`` runs over the left team in uniform order, then the right team.
    """

    def __init__(
        self,
        params: ServerParams | None = None,
        *,
        n_left: int = 11,
        n_right: int = 11,
        goalies: tuple[int | None, int | None] | None = None,
        team_names: tuple[str, str] = ("left", "right"),
        rng: np.random.Generator | int | None = None,
        play_mode: PlayMode | str = BEFORE_KICK_OFF,
    ) -> None:
        for name, n in (("n_left", n_left), ("n_right", n_right)):
            if not isinstance(n, (int, np.integer)) or not 0 <= n <= 11:
                raise ValueError(f"{name} must be an integer in 0..11, got {n!r}")
        play_mode = PlayMode.parse(play_mode)
        self.params = p = params if params is not None else ServerParams()
        self.rng = (
            rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        )
        self.team_names = tuple(team_names)
        self.referee: Referee | None = None
        self.n_left, self.n_right = int(n_left), int(n_right)
        n = self.n_players = self.n_left + self.n_right
        self.side = np.array(
            [LEFT] * self.n_left + [RIGHT] * self.n_right, dtype=np.int64
        )
        self.unum = np.array(
            list(range(1, self.n_left + 1)) + list(range(1, self.n_right + 1)),
            dtype=np.int64,
        )
        self.goalie = np.zeros(n, dtype=bool)
        if goalies is None:
            goalies = (1 if self.n_left else None, 1 if self.n_right else None)
        for side, g in zip((LEFT, RIGHT), goalies, strict=False):
            if g is not None:
                self.goalie[self.index(side, g)] = True

        # --- per-object constants (object 0 = ball, object 1 + i = player i) ------------
        ones = np.ones(n)
        self.size = np.concatenate(([p.ball_size], p.player_size * ones))
        self.decay = np.concatenate(([p.ball_decay], p.player_decay * ones))
        self.speed_max = np.concatenate(([p.ball_speed_max], p.player_speed_max * ones))
        self.accel_max = np.concatenate(([p.ball_accel_max], p.player_accel_max * ones))
        self.weight = np.concatenate(([p.ball_weight], p.player_weight * ones))
        prand = np.where(
            self.side == LEFT,
            p.prand_factor_l if p.team_actuator_noise else 1.0,
            p.prand_factor_r if p.team_actuator_noise else 1.0,
        )
        self.rand = np.concatenate(([p.ball_rand], p.player_rand * prand))
        self.slowness = np.where(
            self.side == LEFT,
            p.slowness_on_top_for_left_team,
            p.slowness_on_top_for_right_team,
        )
        # --- per-player type constants (all of type 0) ------------------------------------
        self.psize = self.size[1:]
        self.inertia = p.inertia_moment * ones
        self.dash_power_rate = p.dash_power_rate * ones
        self.kick_power_rate = p.kick_power_rate * ones
        self.kickable_margin = p.kickable_margin * ones
        self.kickable_area = self.psize + p.ball_size + self.kickable_margin
        krf = np.where(self.side == LEFT, p.kick_rand_factor_l, p.kick_rand_factor_r)
        self.kick_rand = p.kick_rand * (krf if p.team_actuator_noise else ones)
        self.extra_stamina = p.extra_stamina * ones
        self.stamina_inc_max = p.stamina_inc_max * ones
        self.effort_max = p.effort_max * ones
        self.effort_min = p.effort_min * ones
        self.catch_stretch = p.catchable_area_l_stretch * ones
        self.player_type = np.zeros(n, dtype=np.int64)  # type ids (set_player_type)
        self.player_types: list | None = (
            None  # the type table (soccer_env.hetero), if any
        )
        self._default_types = {
            name: getattr(self, name).copy() for name in self._TYPE_ARRAYS
        }
        self.posts = np.array(p.goal_post_positions)
        self._post_x, self._post_y = (float(v) for v in self.posts[1])
        self._zeros_n = np.zeros(n)
        self._zeros_n2 = np.zeros((n, 2))
        self._kick_accel = np.zeros((n, 2))
        self._kick_state = np.zeros(n, dtype=np.int64)
        self._kick_rand = bool(np.count_nonzero(self.kick_rand > 0))
        self._dash_limits = np.array(
            [
                p.min_dash_power,
                p.max_dash_power,
                p.min_dash_angle,
                p.max_dash_angle,
                p.dash_angle_step,
            ]
        )
        self._turn_limits = np.array([p.minmoment, p.maxmoment])
        self._kick_limits = np.array([p.minpower, p.maxpower, p.minmoment, p.maxmoment])
        self._slow_on_top = bool(np.count_nonzero(self.slowness != 1.0))
        self._negative_dash = p.min_dash_power < 0.0
        self._player_rand = bool(np.count_nonzero(self.rand[1:] > 0))
        self._any_rand = bool(np.count_nonzero(self.rand > 0))
        self._wind_vec, self._wind_rand = self._init_wind()

        # --- state ---------------------------------------------------------------------------
        self.pos = np.zeros((n + 1, 2))
        self.vel = np.zeros((n + 1, 2))
        self.acc = np.zeros((n + 1, 2))
        self.body = np.zeros(
            n
        )  # radians; every player connects facing +x (Player::Player)
        self.body_c = self.body.copy()  # committed body angle
        self.neck = np.zeros(n)
        self.neck_c = np.zeros(n)
        self.stamina = p.stamina_max * ones
        self.effort = p.effort_init * ones
        self.recovery = p.recover_init * ones
        self.capacity = p.stamina_capacity * ones
        self.leg_power = np.zeros((n, 2))  # left, right leg
        self.leg_dir = np.zeros((n, 2))  # radians, relative to the body
        self.leg_rate = np.zeros((n, 2))  # direction rate of Leg::calcDashAccel
        self._leg_buf = np.zeros((n, 2))
        self.leg_on = np.zeros((n, 2), dtype=bool)
        self.leg_busy = np.zeros((n, 2), dtype=bool)  # Leg::commandDone
        self.command_done = np.zeros(n, dtype=bool)
        self.turn_neck_done = np.zeros(n, dtype=bool)
        self.dash_cycles = np.zeros(n, dtype=np.int64)  # >= 0: dashed() (FoulRef)
        self.dash_count = np.zeros(n, dtype=np.int64)  # dashes applied (FreeKickRef)
        self.tackle_cycles = np.zeros(n, dtype=np.int64)
        self.foul_cycles = np.zeros(n, dtype=np.int64)
        self.catch_ban = np.zeros(n, dtype=np.int64)
        self.goalie_moves = np.zeros(n, dtype=np.int64)
        self.collided = np.zeros(n + 1, dtype=bool)  # collisions of the last step
        self.post_collided = np.zeros(n + 1, dtype=bool)
        self.ball_holder = -1
        self.kicked_by: frozenset[int] = frozenset()  # kickers/tacklers of this cycle
        #: Bernoulli outcomes to use instead of a draw, per player, for this cycle's
        #: tackle (``True`` = success). Replays of recordings set it from the recorded
        #: state bits; it is emptied at every step.
        self.recorded_tackles: dict[int, bool] = {}
        self.play_mode = play_mode
        self.time = 0  # the server clock
        self.stoppage = (
            0  # cycles since the clock last advanced (Stadium's stoppage time)
        )
        self.cycle = 0  # steps simulated
        self.pos[1:, 0] = (
            -3.0 * self.unum * self.side
        )  # off-pitch start spots (spec §7.2)
        self.pos[1:, 1] = -37.0
        self._pymunk = None  # the "pymunk" collision model's world
        self._mirror = None  # the Space mirrored on demand in the "rcss" model
        if p.collision_model == "pymunk":
            self._pymunk = self._make_pymunk()

    # ------------------------------------------------------------------------------------
    # identification
    def index(self, side: int | str, unum: int) -> int:
        """Player index of (side, unum); side is ``LEFT``/``RIGHT``, 'l'/'r' or a team name."""
        s = self._side_of(side)
        if not isinstance(unum, (int, np.integer)) or isinstance(unum, bool):
            raise ValueError(f"unum must be an integer, got {unum!r}")
        n = self.n_left if s == LEFT else self.n_right
        if not 1 <= unum <= n:
            raise ValueError(
                f"no player {unum} on the {'left' if s == LEFT else 'right'} side "
                f"(it has {n} players)"
            )
        return int(unum - 1 if s == LEFT else self.n_left + unum - 1)

    def _side_of(self, side: int | str) -> int:
        if side in (LEFT, "l", "left") or (
            isinstance(side, str) and side == self.team_names[0]
        ):
            return LEFT
        if side in (RIGHT, "r", "right") or (
            isinstance(side, str) and side == self.team_names[1]
        ):
            return RIGHT
        raise ValueError(f"unknown side or team {side!r} (teams are {self.team_names})")

    # ------------------------------------------------------------------------------------
    # read-only views in the API's units
    @property
    def ball_pos(self) -> np.ndarray:
        return self.pos[0]

    @property
    def ball_vel(self) -> np.ndarray:
        return self.vel[0]

    @property
    def player_pos(self) -> np.ndarray:
        return self.pos[1:]

    @property
    def player_vel(self) -> np.ndarray:
        return self.vel[1:]

    @property
    def body_deg(self) -> np.ndarray:
        """Body directions in degrees (global frame)."""
        return cast(np.ndarray, rad2deg(self.body))

    @property
    def neck_deg(self) -> np.ndarray:
        """Neck angles relative to the body, degrees."""
        return cast(np.ndarray, rad2deg(self.neck))

    # ------------------------------------------------------------------------------------
    # commands
    def command(self, player: int, cmd: commands.PlayerCommand | str) -> None:
        """Give player ``player`` one command (typed or the server's string).

        As in the server, only the first main command (dash, turn, kick, tackle, catch,
        move) of a cycle is taken and later ones are dropped silently; ``turn_neck`` may
        come once beside it. Values are clipped as the server clips them. (The server's
        quirks are kept: a refused ``move`` does not use up the cycle, a bipedal dash
        checks only the legs.)
        """
        if isinstance(cmd, str):
            for c in commands.parse_player_command(cmd):
                self.command(player, c)
            return
        if (
            not isinstance(player, (int, np.integer))
            or not 0 <= player < self.n_players
        ):
            raise ValueError(f"no player index {player!r} (there are {self.n_players})")
        player = int(player)
        i = np.array([player])
        if isinstance(cmd, commands.TurnNeck):
            if not self.turn_neck_done[player]:
                self._turn_neck(i, np.array([cmd.moment]))
            return
        if isinstance(
            cmd, commands.LegDash
        ):  # Player::dashLeftLeg/RightLeg test only the legs
            for leg, spec in enumerate((cmd.left, cmd.right)):
                if spec is not None and not self.leg_busy[player, leg]:
                    self._dash_leg(i, leg, np.array([spec[0]]), np.array([spec[1]]))
            return
        if not isinstance(cmd, commands.MAIN_COMMANDS):
            raise ValueError(f"not a player command: {cmd!r}")
        if self.command_done[player]:
            return
        if isinstance(cmd, (commands.Dash, commands.Turn, commands.Kick)):
            kind = np.zeros(self.n_players, dtype=np.int64)
            a0 = np.zeros(self.n_players)
            a1 = np.zeros(self.n_players)
            if isinstance(cmd, commands.Dash):
                kind[player], a0[player], a1[player] = DASH, cmd.power, cmd.direction
            elif isinstance(cmd, commands.Turn):
                kind[player], a0[player] = TURN, cmd.moment
            else:
                kind[player], a0[player], a1[player] = KICK, cmd.power, cmd.direction
            self.act(kind, a0, a1)
        elif isinstance(cmd, commands.Tackle):
            self._tackle(player, cmd.direction, cmd.foul)
        elif isinstance(cmd, commands.Catch):
            self._catch(player, cmd.direction)
        elif isinstance(cmd, commands.Move):
            self._move(player, cmd.x, cmd.y)

    def act(self, kind: np.ndarray, arg0: np.ndarray, arg1: np.ndarray) -> None:
        """Vectorised main commands, one per player (the hot path of the env).

        Args:
            kind: (n_players,) ints ``NOOP, DASH, TURN, KICK, TACKLE, CATCH, MOVE``.
            arg0: (n_players,) first argument (dash/kick power, turn moment, tackle/catch
                direction, move x), server units.
            arg1: (n_players,) second argument (dash/kick direction, move y).

        Players that already gave a main command this cycle are skipped, as in
        :meth:`command`; the effects are those of :meth:`command`.
        """
        kind = np.asarray(kind, dtype=np.int64)
        arg0 = np.asarray(arg0, dtype=np.float64)
        arg1 = np.asarray(arg1, dtype=np.float64)
        n = self.n_players
        if kind.shape != (n,) or arg0.shape != (n,) or arg1.shape != (n,):
            raise ValueError(
                f"act() needs three arrays of shape ({n},), got {kind.shape}, "
                f"{arg0.shape}, {arg1.shape}"
            )
        if not np.isfinite(arg0 + arg1).all():  # one check: a NaN or inf in either
            bad = int(np.flatnonzero(~(np.isfinite(arg0) & np.isfinite(arg1)))[0])
            raise ValueError(f"act(): non-finite argument for player index {bad}")
        p = self.params
        basic = (kind >= DASH) & (kind <= KICK)
        if np.count_nonzero(basic):
            turns = self._player_rand and np.count_nonzero(kind == TURN)
            rand_t = self.rng.random(n) if turns else self._zeros_n
            kicks = np.count_nonzero(kind == KICK)
            u_kick = (
                self.rng.random((n, 2)) if kicks and self._kick_rand else self._zeros_n2
            )
            self._kick_accel[:] = 0.0
            self._kick_state[:] = 0
            kernels.main_commands(
                kind,
                arg0,
                arg1,
                self.command_done,
                self.leg_on,
                self.leg_busy,
                self.leg_power,
                self.leg_dir,
                self.leg_rate,
                self.dash_cycles,
                self.pos,
                self.vel,
                self.acc,
                self.body,
                self.body_c,
                self.inertia,
                self.rand,
                self.kickable_area,
                self.psize,
                self.kick_power_rate,
                self.kickable_margin,
                self.kick_rand,
                self.play_mode not in KICK_REFUSED_MODES,
                rand_t,
                u_kick,
                self._kick_accel,
                self._kick_state,
                self._dash_limits,
                self._turn_limits,
                self._kick_limits,
                p.ball_size,
                p.ball_speed_max,
                p.ball_decay,
                p.side_dash_rate,
                p.back_dash_rate,
            )
            if kicks:
                self._after_kicks()
        if np.count_nonzero(kind >= TACKLE):
            for i in np.flatnonzero(kind >= TACKLE):
                if self.command_done[i]:
                    continue
                if kind[i] == TACKLE:
                    self._tackle(int(i), float(arg0[i]), False)
                elif kind[i] == CATCH:
                    self._catch(int(i), float(arg0[i]))
                elif kind[i] == MOVE:
                    self._move(int(i), float(arg0[i]), float(arg1[i]))

    def _after_kicks(self) -> None:
        """``Stadium::kickTaken`` / ``failedKickTaken`` for the kicks just given."""
        taken = np.flatnonzero(self._kick_state == 1)
        if taken.size:
            self.ball_holder = -1
            self.kicked_by = self.kicked_by | frozenset(int(k) for k in taken)
        if self.referee is not None:
            for i in np.flatnonzero(self._kick_state != 0):
                if self._kick_state[i] == 1:
                    self.referee.kick_taken(int(i), _speed(self._kick_accel[i]))
                else:
                    self.referee.failed_kick_taken(int(i))

    # -- dash -------------------------------------------------------------------------------
    def _dash_leg(
        self, i: np.ndarray, leg: int | slice, power: np.ndarray, direction: np.ndarray
    ) -> None:
        """``Leg::dash``: store a leg's dash for the next step (clipped, direction rounded).

        ``leg`` is 0 (left), 1 (right) or ``slice(None)`` for both legs.
        """
        p = self.params
        d = _clip(direction, p.min_dash_angle, p.max_dash_angle)
        if p.dash_angle_step >= EPS:
            d = p.dash_angle_step * np.rint(d / p.dash_angle_step)
        if isinstance(leg, slice):
            power, d = power[:, None], d[:, None]
        # Leg::calcDashAccel's direction rate depends only on the direction: computed here
        ad = np.abs(d)
        side, back = p.side_dash_rate, p.back_dash_rate
        rate = np.where(
            ad > 90.0,
            back - (back - side) * (1.0 - (ad - 90.0) / 90.0),
            side + (1.0 - side) * (1.0 - ad / 90.0),
        )
        self.leg_power[i, leg] = _clip(power, p.min_dash_power, p.max_dash_power)
        self.leg_dir[i, leg] = deg2rad(d)
        self.leg_rate[i, leg] = _clip(rate, 0.0, 1.0)
        self.leg_on[i, leg] = True
        self.leg_busy[i, leg] = True
        self.command_done[i] = True
        self.dash_cycles[i] = 1

    def _apply_dash_effects(self) -> None:
        """``Player::applyDashEffect`` for every player with a stored dash (spec §4.1)."""
        if not np.count_nonzero(self.leg_on):
            return
        p = self.params
        u = self.rng.random(self.n_players) if self._player_rand else self._zeros_n
        kernels.dash_effects(
            self.leg_on,
            self.leg_power,
            self.leg_dir,
            self.leg_rate,
            self.stamina,
            self.extra_stamina,
            self.effort,
            self.dash_power_rate,
            self.pos,
            self.vel,
            self.acc,
            self.body,
            self.body_c,
            self.psize,
            self.slowness,
            self.rand,
            u,
            p.min_dash_power,
            p.max_dash_power,
            self.dash_count,
        )

    # -- turn ---------------------------------------------------------------------------------
    def _turn_neck(self, i: np.ndarray, moment: np.ndarray) -> None:
        p = self.params
        m = deg2rad(_clip(moment, p.minneckmoment, p.maxneckmoment))
        lo, hi = deg2rad(p.minneckang), deg2rad(p.maxneckang)
        self.neck[i] = _clip(self.neck_c[i] + m, lo, hi)
        self.turn_neck_done[i] = True

    # -- tackle -------------------------------------------------------------------------------
    def _tackle(self, i: int, direction: float, foul: bool) -> None:
        p = self.params
        self.command_done[i] = True
        self.leg_busy[i] = True
        self.tackle_cycles[i] = p.tackle_cycles
        rel = self.pos[0] - self.pos[1 + i]
        body = float(self.body_c[i])
        r, t = _speed(rel), math.atan2(rel[1], rel[0]) - body  # PVector::rotate(-body)
        rx, ry = r * math.cos(t), r * math.sin(t)
        td = p.tackle_dist if rx > 0.0 else p.tackle_back_dist
        if abs(td) <= 1.0e-5:
            return
        exponent = p.tackle_exponent
        if foul:
            foul = self._opponent_has_ball(i)
            if foul:
                exponent = p.foul_exponent
        prob = (abs(rx) / td) ** exponent + (abs(ry) / p.tackle_width) ** exponent
        if prob >= 1.0 or not self._tackle_succeeds(i, prob):
            if self.referee is not None:
                self.referee.failed_tackle_taken(i, foul)
            return
        if self.play_mode in TACKLE_REFUSED_MODES:
            return
        if foul:
            self.tackle_cycles[i] = 0
        ang = float(deg2rad(min(max(direction, p.minmoment), p.maxmoment)))
        eff = (
            p.max_back_tackle_power
            + (p.max_tackle_power - p.max_back_tackle_power) * (1.0 - abs(ang) / PI)
        ) * p.tackle_power_rate
        eff *= 1.0 - 0.5 * abs(math.atan2(ry, rx)) / PI
        acc = np.array([eff * math.cos(ang + body), eff * math.sin(ang + body)])
        if self.kick_rand[i] > 0:
            speed_rate = 0.5 + 0.5 * _speed(self.vel[0]) / (
                p.ball_speed_max * p.ball_decay
            )
            max_rand = (
                self.kick_rand[i]
                * p.tackle_rand_factor
                * (0.5 + 0.5 * (1.0 - prob) + speed_rate)
            )
            acc += _polar_noise(self.rng, np.array([max_rand]))[0]
        self.ball_holder = -1
        self.acc[0] += acc
        self.kicked_by = self.kicked_by | {i}
        if self.referee is not None:
            self.referee.tackle_taken(i, _speed(acc), foul)

    def _tackle_succeeds(self, i: int, prob: float) -> bool:
        """The tackle's Bernoulli draw (success with ``1 - prob``), or the recorded one."""
        recorded = self.recorded_tackles.get(i)
        if recorded is not None:
            return recorded
        return bool(self.rng.random() < 1.0 - prob)

    def kickable(self, i: int) -> bool:
        """Whether the ball is within player ``i``'s kickable area."""
        d = self.pos[0] - self.pos[1 + i]
        return bool(d[0] * d[0] + d[1] * d[1] <= self.kickable_area[i] ** 2)

    def _opponent_has_ball(self, i: int) -> bool:
        return any(
            self.kickable(int(j)) for j in np.flatnonzero(self.side != self.side[i])
        )

    # -- catch --------------------------------------------------------------------------------
    def _catch(self, i: int, direction: float) -> None:
        p = self.params
        self.command_done[i] = True
        if (
            not self.goalie[i]
            or self.catch_ban[i] > 0
            or self.play_mode not in CATCH_ALLOWED_MODES
        ):
            return
        self.catch_ban[i] = p.catch_ban_cycle
        d = min(max(direction, p.min_catch_angle), p.max_catch_angle)
        ang = float(self.body_c[i]) + deg2rad(d)
        rel = self.pos[0] - self.pos[1 + i]
        r, t = _speed(rel), math.atan2(rel[1], rel[0]) - ang
        rx, ry = r * math.cos(t), r * math.sin(t)
        delta = p.catchable_area_l * (self.catch_stretch[i] - 1.0)
        l_max, l_min = p.catchable_area_l + delta, p.catchable_area_l - delta
        half_w = p.catchable_area_w * 0.5
        if not (0.0 <= rx <= l_max and -half_w <= ry <= half_w):
            return
        self.goalie_moves[i] = 0
        cp = p.catch_probability
        if rx <= l_min:
            prob = cp
        else:
            prob = min(max(cp - cp * (rx - l_min) / (l_max - l_min), 0.0), 1.0)
        if not (prob >= 1.0 or self.rng.random() < prob):
            # a punch: the velocity component along the catch direction is reversed
            v = self.vel[0]
            vr, vt = _speed(v), math.atan2(v[1], v[0]) - ang
            vx, vy = -vr * math.cos(vt), vr * math.sin(vt)
            back = np.array(
                [
                    _speed((vx, vy)) * math.cos(math.atan2(vy, vx) + ang),
                    _speed((vx, vy)) * math.sin(math.atan2(vy, vx) + ang),
                ]
            )
            self.acc[0] += back - v
            if self.referee is not None:
                self.referee.ball_touched(i)
                self.referee.ball_punched(i)
            return
        # success: the goalie steps next to the ball (PVector::normalize, sign quirk kept)
        length = r - p.ball_size - self.psize[i]
        step = rel * (length / max(r, EPS))
        self.pos[1 + i] += step
        self.body[i] = math.atan2(step[1], step[0])
        self.vel[1 + i] = 0.0
        self.collisions()
        if self.referee is not None:
            self.referee.ball_touched(i)
            self.referee.ball_caught(i)
        if self.play_mode in FREE_KICK:
            self.ball_holder = i

    # -- move ---------------------------------------------------------------------------------
    def _move(self, i: int, x: float, y: float) -> None:
        p = self.params
        side = float(self.side[i])
        if self.play_mode in MOVE_ALLOWED_MODES:
            self.pos[1 + i] = (x * side, y * side)
            self.collisions()
        elif self.ball_holder == i and self.play_mode in FREE_KICK:
            if p.goalie_max_moves < 0 or self.goalie_moves[i] < p.goalie_max_moves:
                self.pos[1 + i] = (x * side, y * side)
                self.goalie_moves[i] += 1
        else:
            return  # refused silently; the cycle's main command is not used up
        self.leg_busy[i] = True
        self.command_done[i] = True

    # ------------------------------------------------------------------------------------
    # trainer
    def trainer(self, cmd: commands.TrainerCommand | str) -> None:
        """Apply a trainer command (typed or the server's string) at once."""
        if isinstance(cmd, str):
            for c in commands.parse_trainer_command(cmd):
                self.trainer(c)
            return
        if isinstance(cmd, commands.MoveBall):  # Coach::parse_move, Stadium::moveBall
            if cmd.vx is not None and cmd.vy is not None:  # given together (MoveBall)
                self.move_ball(cmd.x, cmd.y, cmd.vx, cmd.vy)
            else:
                self.move_ball(cmd.x, cmd.y)
        elif isinstance(
            cmd, commands.MovePlayer
        ):  # Stadium::movePlayer: omitted values are kept
            p = self.params
            body: float | None = None
            if cmd.direction is not None:
                body = float(deg2rad(min(max(cmd.direction, p.minmoment), p.maxmoment)))
            vel = (
                (cmd.vx, cmd.vy) if cmd.vx is not None and cmd.vy is not None else None
            )
            self.move_player(
                self.index(cmd.team, cmd.unum), cmd.x, cmd.y, body=body, vel=vel
            )
        elif isinstance(cmd, commands.ChangeMode):
            self.change_mode(cmd.mode)
        elif isinstance(cmd, commands.Recover):
            self.recover_all()
        elif isinstance(cmd, commands.Start):
            self.kick_off()
        elif isinstance(cmd, commands.ChangePlayerType):
            self.change_player_type(self.index(cmd.team, cmd.unum), cmd.type_id)
        else:
            raise ValueError(f"not a trainer command: {cmd!r}")

    def kick_off(self) -> None:
        """``Stadium::kickOff``: start a half if the clock is at its start."""
        if self.referee is not None:
            self.referee.kick_off()
            return
        ht = self.params.half_time_cycles
        if self.play_mode != BEFORE_KICK_OFF or (ht > 0 and self.time % ht != 0):
            return
        self.recover_all()
        self.place_ball(0.0, 0.0)
        half = self.time // ht if ht > 0 else 0
        self.change_mode(KICK_OFF.of(LEFT if half % 2 == 0 else RIGHT))

    # ------------------------------------------------------------------------------------
    # the stadium: what a referee, a scenario, a replay or the trainer may change. Nothing
    # outside the simulator writes its arrays; each operation is here once (rcssserver's
    # Stadium and Player methods: placeBall, moveBall, movePlayer, changePlayMode, ...).
    def attach_referee(self, referee: Referee) -> None:
        """The referee to call at every event and cycle (``Stadium``'s ``M_referees``)."""
        self.referee = referee

    def change_mode(self, mode: PlayMode | str) -> None:
        """Set the play mode (``Stadium::changePlayMode``); the referee hears of it.

        Raises:
            ValueError: ``mode`` is not one of the server's play modes.
        """
        mode = PlayMode.parse(mode)
        self.play_mode = mode
        if self.referee is not None:
            self.referee.play_mode_changed(mode)

    def set_play_mode(self, mode: PlayMode | str) -> None:
        """The play mode as a game log gives it; unlike :meth:`change_mode` the referee
        is not told (nothing happened: the mode is restored).

        Raises:
            ValueError: ``mode`` is not one of the server's play modes.
        """
        self.play_mode = PlayMode.parse(mode)

    def place_ball(self, x: float, y: float, vx: float = 0.0, vy: float = 0.0) -> None:
        """The ball to (x, y) with velocity (vx, vy), at rest by default, no acceleration
        (``Stadium::placeBall``, ``Stadium::moveBall``: ``Ball::moveTo``). A goalie who
        holds the ball keeps holding it (:meth:`release_ball`)."""
        self.pos[0] = (x, y)
        self.vel[0] = (vx, vy)
        self.acc[0] = 0.0

    def move_ball(self, x: float, y: float, vx: float = 0.0, vy: float = 0.0) -> None:
        """The trainer's ``(move (ball) ...)``: the goalie lets go (``Coach::parse_move``),
        then :meth:`place_ball`."""
        self.release_ball()
        self.place_ball(x, y, vx, vy)

    def release_ball(self) -> None:
        """No goalie holds the ball any more (``Stadium::clearBallCatcher``)."""
        self.ball_holder = -1

    def move_player_to(self, i: int, x: float, y: float) -> None:
        """Player ``i`` to (x, y); velocity, acceleration and angles kept
        (``MPObject::moveTo(pos)``, as the referee moves players out of areas)."""
        self.pos[1 + i] = (x, y)

    def place_player(
        self, i: int, x: float, y: float, body: float | None = None
    ) -> None:
        """Player ``i`` at rest at (x, y) (``Player::place``); with ``body`` (radians,
        global frame) facing that way, committed. No collisions are resolved."""
        self.pos[1 + i] = (x, y)
        self.vel[1 + i] = 0.0
        self.acc[1 + i] = 0.0
        if body is not None:
            self.body[i] = self.body_c[i] = body

    def move_player(
        self,
        i: int,
        x: float,
        y: float,
        *,
        body: float | None = None,
        vel: tuple[float, float] | None = None,
    ) -> None:
        """``Stadium::movePlayer``: player ``i`` to (x, y), facing ``body`` (radians; the
        committed body angle if ``None``), with velocity ``vel`` (kept if ``None``); the
        acceleration is kept. Then the collisions are resolved."""
        self.pos[1 + i] = (x, y)
        b = self.body_c[i] if body is None else body
        self.body[i] = self.body_c[i] = b
        if vel is not None:
            self.vel[1 + i] = vel
        self.collisions()

    def restore_player(
        self,
        i: int,
        pos: Sequence[float],
        vel: Sequence[float],
        body: float,
        neck: float,
        stamina: Sequence[float] = (),
    ) -> None:
        """Player ``i`` as a game log records it (a replay's frame): position, velocity,
        body and neck angles (radians; the neck relative to the body), and, when given,
        ``(stamina, effort, recovery[, capacity])``. Nothing else changes and no
        collisions are resolved: the frame is what the server saw."""
        self.pos[1 + i] = pos
        self.vel[1 + i] = vel
        self.body[i] = self.body_c[i] = body
        self.neck[i] = self.neck_c[i] = neck
        if stamina:
            self.stamina[i], self.effort[i], self.recovery[i] = stamina[:3]
            if len(stamina) > 3:
                self.capacity[i] = stamina[3]

    def set_tackle_wait(self, i: int, cycles: int) -> None:
        """Player ``i`` frozen by its last tackle for ``cycles`` more cycles (a recorded
        sense_body's ``(tackle (expires N))``: a replay resumes the server's state)."""
        self.tackle_cycles[i] = int(cycles)

    def place_players_in_field(self) -> None:
        """``Stadium::placePlayersInField``: players beyond the pitch + ``PITCH_MARGIN``
        onto the nearest edge of that area (``moveTo``: velocities kept)."""
        max_x, max_y = HALF_LENGTH + PITCH_MARGIN, HALF_WIDTH + PITCH_MARGIN
        if not kernels.any_outside(
            self.pos, max_x, max_y
        ):  # the common case, checked in one call
            return
        fld = RArea(-max_x, max_x, -max_y, max_y)
        pos = self.pos
        for j in range(self.n_players):
            x, y = float(pos[1 + j, 0]), float(pos[1 + j, 1])
            if not fld.contains(x, y):
                self.move_player_to(j, *fld.nearest_edge(x, y))

    def set_foul_charged(self, i: int) -> None:
        """``Player::setFoulCharged``: player ``i`` is frozen for ``foul_cycles`` cycles and
        his command of this cycle is used up."""
        self.foul_cycles[i] = self.params.foul_cycles
        self.command_done[i] = True

    def set_time(self, time: int) -> None:
        """Set the server clock (``Stadium::callHalfTime``; replays of recordings)."""
        self.time = int(time)

    def advance_clock(self) -> None:
        """The clock runs: one cycle of time passes, the stoppage count restarts."""
        self.time += 1
        self.stoppage = 0

    def hold_clock(self) -> None:
        """The clock stands for this cycle (a stoppage): only the stoppage count grows."""
        self.stoppage += 1

    def recover_all(self) -> None:
        """Stamina to stamina_max, effort to effort_max, recovery and capacity reset
        (``Stadium::recoveryPlayers``, the trainer's ``(recover)``)."""
        p = self.params
        self.stamina[:] = p.stamina_max
        self.effort[:] = self.effort_max
        self.recovery[:] = 1.0  # Player::recoverAll sets a literal 1.0
        self.capacity[:] = p.stamina_capacity

    def recover_capacity(self) -> None:
        """Every player's stamina capacity back to ``stamina_capacity`` (``callHalfTime``
        at the start of extra time), nothing else."""
        self.capacity[:] = self.params.stamina_capacity

    # ------------------------------------------------------------------------------------
    # heterogeneous player types (the table and the first kick-off rule: soccer_env.hetero)
    def set_type_table(self, table: list | None) -> None:
        """The match's player-type table (``soccer_env.hetero``), which
        :meth:`change_player_type` picks from (``None``: generated when first needed)."""
        self.player_types = table

    def change_player_type(self, i: int, type_id: int) -> None:
        """``(change_player_type ...)``: player ``i`` takes type ``type_id`` of the match's
        type table (:attr:`player_types`; when there is none, the server's table for these
        parameters with ``player::random_seed`` 1 is generated and kept)."""
        if self.player_types is None:
            from soccer_env import hetero

            self.player_types = hetero.generate_player_types(
                hetero.server_values(self.params), {"random_seed": 1}
            )
        if not 0 <= type_id < len(self.player_types):
            raise ValueError(
                f"no player type {type_id} (the table has 0..{len(self.player_types) - 1})"
            )
        self.set_player_type(i, self.player_types[type_id], type_id)

    def set_player_type(
        self, i: int, ptype: Mapping[str, float], type_id: int = 0
    ) -> None:
        """Give player ``i`` the dynamics of a player type (``Player::substitute``).

        Args:
            i: the player index.
            ptype: the type's ``(player_type ...)`` values (``soccer_env.hetero``): decay,
                inertia moment, dash power rate, size, speed max, kickable margin,
                kick_rand (times the team's kick_rand_factor under team_actuator_noise),
                kick power rate, stamina increment, extra stamina, effort range,
                catchable-area stretch.
            type_id: the id written to game logs (``player_type``).

        As the server does, the player's stamina is refilled, recovery set to 1, effort
        to the type's effort_max and the capacity reset.
        """
        if not isinstance(i, (int, np.integer)) or not 0 <= i < self.n_players:
            raise ValueError(f"no player index {i!r} (there are {self.n_players})")
        p, o = self.params, 1 + int(i)
        self.size[o] = ptype["player_size"]  # psize is a view of size[1:]
        self.decay[o] = ptype["player_decay"]
        self.speed_max[o] = ptype["player_speed_max"]
        self.inertia[i] = ptype["inertia_moment"]
        self.dash_power_rate[i] = ptype["dash_power_rate"]
        self.kick_power_rate[i] = ptype["kick_power_rate"]
        self.kickable_margin[i] = ptype["kickable_margin"]
        self.kickable_area[i] = self.size[o] + p.ball_size + self.kickable_margin[i]
        factor = p.kick_rand_factor_l if self.side[i] == LEFT else p.kick_rand_factor_r
        self.kick_rand[i] = ptype["kick_rand"] * (
            factor if p.team_actuator_noise else 1.0
        )
        self._kick_rand = bool(np.count_nonzero(self.kick_rand > 0))
        self.extra_stamina[i] = ptype["extra_stamina"]
        self.stamina_inc_max[i] = ptype["stamina_inc_max"]
        self.effort_max[i] = ptype["effort_max"]
        self.effort_min[i] = ptype["effort_min"]
        self.catch_stretch[i] = ptype["catchable_area_l_stretch"]
        self.stamina[i] = p.stamina_max
        self.recovery[i] = 1.0
        self.effort[i] = self.effort_max[i]
        self.capacity[i] = p.stamina_capacity
        self.player_type[i] = int(type_id)

    # ------------------------------------------------------------------------------------
    # the cycle
    def step(self) -> None:
        """Simulate one 100 ms cycle in the server's order (``Stadium::step``)."""
        self._apply_dash_effects()
        self._reset_command_flags()
        mode = self.play_mode
        if mode == BEFORE_KICK_OFF:
            self._turn_objects()
            self.hold_clock()
            if self.referee is not None:
                self.referee.analyse()
        elif mode in STOPPAGE_MODES:
            self.release_ball()
            self._move_objects()
            self.hold_clock()
            if self.referee is not None and self.referee.analyse():
                self.advance_clock()
        elif mode != TIME_OVER:
            self._move_objects()
            self.advance_clock()
            if self.referee is not None:
                self.referee.analyse()
        else:
            self.hold_clock()
        self._update_stamina()
        self.kicked_by = frozenset()
        self.recorded_tackles.clear()
        np.subtract(self.catch_ban, 1, out=self.catch_ban, where=self.catch_ban > 0)
        self.cycle += 1

    def _reset_command_flags(self) -> None:
        """``Player::resetCommandFlags``: the legs and flags reset; freezes count down."""
        kernels.reset_command_flags(
            self.leg_on,
            self.leg_busy,
            self.turn_neck_done,
            self.dash_cycles,
            self.tackle_cycles,
            self.foul_cycles,
            self.command_done,
        )

    def _turn_objects(self) -> None:
        """before_kick_off: players commit their angles and stop; the ball stays."""
        self.body_c[:] = self.body
        self.neck_c[:] = self.neck
        self.vel[1:] = 0.0
        self.acc[1:] = 0.0

    def _move_objects(self) -> None:
        """``incMovableObjects``: every object's ``_inc`` (§3), then collisions (§5)."""
        pos, vel, acc = self.pos, self.vel, self.acc
        kernels.accelerate(acc, vel, pos, self.accel_max, self.speed_max, self.slowness)
        self.body_c[:] = self.body
        self.neck_c[:] = self.neck
        if self._any_rand:  # polar(U[0, rand·|vel|], U[−π, π]) per object
            kernels.add_noise(vel, self.rand, self.rng.random((len(vel), 2)))
        if self._wind_rand >= EPS:
            self._add_wind()
        self.collided[:] = False
        self.post_collided[:] = False
        if self._pymunk is None:
            kernels.move_objects(
                pos,
                vel,
                self.size,
                GOAL_POST_RADIUS,
                self._post_x,
                self._post_y,
                self.post_collided,
                self.rng.random(),
            )
            kernels.decay(vel, acc, self.decay)
            self.collisions()
        else:
            self._pymunk.advance(self)
            kernels.decay(vel, acc, self.decay)
        if self.ball_holder >= 0:
            self._place_held_ball()

    def _add_wind(self) -> None:
        speed = norms(self.vel)
        rnd = self.rng.uniform(-self._wind_rand, self._wind_rand, size=(len(speed), 2))
        self.vel += (
            speed[:, None]
            * (self._wind_vec + rnd)
            / (self.weight[:, None] * WIND_WEIGHT)
        )

    def _init_wind(self) -> tuple[np.ndarray, float]:
        p = self.params
        if p.wind_none:
            return np.zeros(2), 0.0
        force, direction, rand = p.wind_force, p.wind_dir, p.wind_rand
        if p.wind_random:
            force = self.rng.uniform(0.0, 1.0)
            direction = self.rng.uniform(-180.0, 180.0)
            rand = self.rng.uniform(0.0, 1.0)
        ang = deg2rad(direction)
        return np.array([force * math.cos(ang), force * math.sin(ang)]), float(rand)

    def collisions(self) -> None:
        """``Stadium::collisions`` with the active collision model (spec §5)."""
        if self._pymunk is not None:
            self._pymunk.separate(self)
            return
        if not kernels.any_overlap(self.pos, self.size, self.ball_holder):
            self.collided[:] = False
            return
        touched = np.zeros(self.n_players, dtype=np.int64)
        self.collided[:] = False
        kernels.collisions_rcss(
            self.pos,
            self.vel,
            self.size,
            self.ball_holder,
            self.play_mode == PLAY_ON,
            self.collided,
            touched,
            self.rng.random(8),
        )
        if self.referee is not None:
            for i in np.flatnonzero(touched):
                self.referee.ball_touched(int(i))

    def _place_held_ball(self) -> None:
        i = self.ball_holder
        r = self.psize[i] + self.params.ball_size
        b = self.body_c[i]
        self.pos[0] = (
            self.pos[1 + i, 0] + r * math.cos(b),
            self.pos[1 + i, 1] + r * math.sin(b),
        )

    # -- stamina ------------------------------------------------------------------------------
    def _update_stamina(self) -> None:
        """``Player::updateStamina`` for every player (spec §6)."""
        p = self.params
        kernels.update_stamina(
            self.stamina,
            self.effort,
            self.recovery,
            self.capacity,
            self.effort_min,
            self.effort_max,
            self.stamina_inc_max,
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

    # ------------------------------------------------------------------------------------
    # snapshots
    _STATE_ARRAYS = (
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
        "leg_power",
        "leg_dir",
        "leg_rate",
        "leg_on",
        "leg_busy",
        "command_done",
        "turn_neck_done",
        "dash_cycles",
        "tackle_cycles",
        "foul_cycles",
        "catch_ban",
        "goalie_moves",
        "collided",
        "post_collided",
        "dash_count",
    )
    _STATE_SCALARS = (
        "ball_holder",
        "kicked_by",
        "play_mode",
        "time",
        "stoppage",
        "cycle",
    )
    #: the per-player type constants (:meth:`set_player_type` changes them)
    _TYPE_ARRAYS = (
        "size",
        "decay",
        "speed_max",
        "inertia",
        "dash_power_rate",
        "kick_power_rate",
        "kickable_margin",
        "kickable_area",
        "kick_rand",
        "extra_stamina",
        "stamina_inc_max",
        "effort_max",
        "effort_min",
        "catch_stretch",
        "player_type",
    )

    def get_state(self) -> dict:
        """A snapshot of the whole dynamic state (arrays copied, RNG state included)."""
        state = {name: getattr(self, name).copy() for name in self._STATE_ARRAYS}
        state.update({name: getattr(self, name) for name in self._STATE_SCALARS})
        state["rng"] = self.rng.bit_generator.state
        if np.count_nonzero(
            self.player_type
        ):  # heterogeneous types: their constants too
            state["types"] = {
                name: getattr(self, name).copy() for name in self._TYPE_ARRAYS
            }
        if self.referee is not None and hasattr(self.referee, "get_state"):
            state["referee"] = self.referee.get_state()
        return state

    def set_state(self, state: dict) -> None:
        """Restore a snapshot of :meth:`get_state` (of a simulator built the same way)."""
        for name in self._STATE_ARRAYS:
            value = state[name]
            target = getattr(self, name)
            if value.shape != target.shape:
                raise ValueError(
                    f"snapshot field {name} has shape {value.shape}, expected {target.shape} "
                    "(was it taken from a match with other team sizes?)"
                )
            target[...] = value
        for name in self._STATE_SCALARS:
            setattr(self, name, state[name])
        self.play_mode = PlayMode.parse(
            self.play_mode
        )  # a member, also from older snapshots
        self.rng.bit_generator.state = state["rng"]
        if "types" in state or np.count_nonzero(self.player_type):
            types = state.get("types") or self._default_types
            for name in self._TYPE_ARRAYS:
                getattr(self, name)[...] = types[
                    name
                ]  # in place: psize is a view of size
            self._kick_rand = bool(np.count_nonzero(self.kick_rand > 0))
        if "referee" in state and self.referee is not None:
            # a referee that wrote a snapshot (get_state) restores it
            cast(_SnapshotReferee, self.referee).set_state(state["referee"])

    # ------------------------------------------------------------------------------------
    @property
    def space(self):
        """The pymunk Space of this match (ball, players, posts), synchronised with the
        current state. In the ``"rcss"`` model it is a mirror for queries and drawing; it
        never changes which collision model runs."""
        world = self._pymunk if self._pymunk is not None else self._mirror
        if world is None:
            world = self._mirror = self._make_pymunk()
        world.sync(self)
        return world.space

    def _make_pymunk(self):
        from soccer_env.pymunk_world import PymunkWorld

        return PymunkWorld(self)


# ----------------------------------------------------------------------------------------
# helpers
def _polar_noise(rng: np.random.Generator, rmax: np.ndarray) -> np.ndarray:
    """polar(U[0, rmax], U[−π, π]) per row; rows with rmax = 0 draw nothing."""
    out = np.zeros((len(rmax), 2))
    draw = np.flatnonzero(rmax > 0)
    if draw.size:
        r = rng.uniform(0.0, rmax[draw])
        th = rng.uniform(-PI, PI, size=draw.size)
        out[draw, 0] = r * np.cos(th)
        out[draw, 1] = r * np.sin(th)
    return out


def _clip(x, lo, hi):
    """``np.clip`` through the ufuncs (``np.clip`` has a slow Python wrapper)."""
    return np.minimum(np.maximum(x, lo), hi)


def _speed(v) -> float:
    """``PVector::r()`` of one vector."""
    return math.sqrt(v[0] * v[0] + v[1] * v[1])


__all__ = [
    "CATCH",
    "DASH",
    "KICK",
    "LEFT",
    "MOVE",
    "NOOP",
    "RIGHT",
    "TACKLE",
    "TURN",
    "Referee",
    "Simulator",
]
