"""The soccer server's senses: ``see``, ``sense_body`` and ``hear`` as rcssserver 19 sends them.

A :class:`Senses` rides on one :class:`~soccer_env.simulator.Simulator` and carries the
player state that only the sensors need (view width, focus point, the arm, command counts,
the Gaussian-see switch, the see timer). It computes, for any set of observers at once,
what each player sees (``src/visualsenderplayer.cpp``, v18+ ``VisualSenderPlayerV18``) and
what it feels (``src/bodysender.cpp``, ``SerializerPlayerStdv18``), both as arrays
(:class:`SeeFrame`) and as the server's own text (:meth:`Senses.see`,
:meth:`Senses.sense_body`, :meth:`Senses.hear`), which a RoboCup client parses unchanged.

What a v19 player sees (spec §8.1 and Addendum A1–A7):

* **View.** ``narrow`` 60°, ``normal`` 120°, ``wide`` 180° (synch_see mode, always high
  quality); a see is sent every 1, 2 or 3 cycles (a per-player timer; ``change_view`` does
  not reset it). ``(change_view W low)`` is ignored.
* **Direction** of an object: ``rint(deg(normalize(normalize(θ − body) − neck)))``.
* **Visible** if ``|dir| < view/2`` and the distance is below the type's max observation
  length (125.096 m); otherwise, within ``visible_distance`` (3 m), the unnamed close form
  ``(B)``, ``(P)``, ``(F)``, ``(G)`` with distance and direction only.
* **Distance**, quantize model: ``qd = exp(Quantize(log(d + EPS), q))`` (q = 0.1 ball and
  players, 0.01 landmarks), likewise ``qf`` for the distance ``f`` from the focus point,
  reported ``Quantize(max(0, d − ((f − qf) + (d − qd))/2), 0.1)``. Gaussian model
  (``(gaussian_see)``): ``max(0, N(d, d·r + f·rf))`` with r = rf = 0.0125 (landmarks
  0.00125). Lines always ``Quantize(exp(Quantize(log(|Δ/cos θ| + EPS), 0.01)), 0.1)``.
* **dist_chg / dir_chg** from the relative velocity; dropped with probability
  ``(d_obs − 20)/20`` (flags, ball); a player's unum (and with it dist_chg, dir_chg, body
  and head directions, ``goalie``) likewise — the short form ``(p "TEAM") dist dir``.
* **Players** ``(p "TEAM" unum [goalie]) dist dir dist_chg dir_chg body head [point] [t|k]``;
  ``point`` (the pointing direction) has Gaussian noise of σ = (d/125.096)⁴·(π − 1.25°) +
  1.25°; ``t`` while the player's tackle lasts, ``k`` in the cycle after a kick command.
* **Lines**: inside the pitch exactly one (the first visible of l, r, t, b), outside up to
  two. Right-team players see the same global names (nothing is mirrored).

Every random draw (band drop-outs, Gaussian distances, pointing noise) comes from the
simulator's seeded generator, so a match stays reproducible from its seed.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any

import numpy as np

from soccer_env import commands
from soccer_env import see_kernels
from soccer_env.geometry import DEG2RAD, PI, RAD2DEG, TWO_PI
from soccer_env.simulator import CATCH, DASH, KICK, LEFT, MOVE, TACKLE, TURN, Simulator


#: The 55 landmarks (flags and goals) in the order of the server's ``Field::landmarks()``.
LANDMARKS: tuple[tuple[str, float, float], ...] = (
    ("f c", 0.0, 0.0),
    ("f c t", 0.0, -34.0),
    ("f c b", 0.0, 34.0),
    ("f r t", 52.5, -34.0),
    ("f r b", 52.5, 34.0),
    ("f l t", -52.5, -34.0),
    ("f l b", -52.5, 34.0),
    ("f g r b", 52.5, 7.01),
    ("g r", 52.5, 0.0),
    ("f g r t", 52.5, -7.01),
    ("f g l b", -52.5, 7.01),
    ("g l", -52.5, 0.0),
    ("f g l t", -52.5, -7.01),
    ("f p r b", 36.0, 20.16),
    ("f p r c", 36.0, 0.0),
    ("f p r t", 36.0, -20.16),
    ("f p l b", -36.0, 20.16),
    ("f p l c", -36.0, 0.0),
    ("f p l t", -36.0, -20.16),
    ("f t 0", 0.0, -39.0),
    *((f"f t r {x}", float(x), -39.0) for x in (10, 20, 30, 40, 50)),
    *((f"f t l {x}", float(-x), -39.0) for x in (10, 20, 30, 40, 50)),
    ("f b 0", 0.0, 39.0),
    *((f"f b r {x}", float(x), 39.0) for x in (10, 20, 30, 40, 50)),
    *((f"f b l {x}", float(-x), 39.0) for x in (10, 20, 30, 40, 50)),
    ("f r 0", 57.5, 0.0),
    *((f"f r t {y}", 57.5, float(-y)) for y in (10, 20, 30)),
    *((f"f r b {y}", 57.5, float(y)) for y in (10, 20, 30)),
    ("f l 0", -57.5, 0.0),
    *((f"f l t {y}", -57.5, float(-y)) for y in (10, 20, 30)),
    *((f"f l b {y}", -57.5, float(y)) for y in (10, 20, 30)),
)
LANDMARK_NAMES = tuple(n for n, _, _ in LANDMARKS)
LANDMARK_POS = np.array([(x, y) for _, x, y in LANDMARKS])
IS_GOAL = np.array([n.startswith("g") for n in LANDMARK_NAMES])
N_LANDMARKS = len(LANDMARKS)
#: The four lines in the server's order.
LINE_NAMES = ("l l", "l r", "l t", "l b")

VIEW_WIDTHS = ("narrow", "normal", "wide")
NARROW, NORMAL, WIDE = range(3)
#: synch_see (v18+): view angle factor of visible_angle and the see interval in cycles.
VIEW_FACTOR = np.array([2.0 / 3.0, 4.0 / 3.0, 2.0])
VIEW_INTERVAL = np.array([1, 2, 3])

#: ``(sense_body ...)`` counters, in the order they are printed.
COUNT_NAMES = (
    "kick",
    "dash",
    "turn",
    "say",
    "turn_neck",
    "catch",
    "move",
    "change_view",
    "change_focus",
)
KICK_C, DASH_C, TURN_C, SAY_C, NECK_C, CATCH_C, MOVE_C, VIEW_C, FOCUS_C = range(9)
MARKER_NONE, MARKER_KICK, MARKER_TACKLE = 0, 1, 2


@dataclass(frozen=True)
class SensorParams:
    """Sensor parameters of rcssserver 19.0.0 for the default player type (``player_type 0``).

    Lengths in metres. ``from_recording`` reads them from a recording's ``server_param``
    and ``player_type_0`` messages.
    """

    visible_angle: float = 90.0  # degrees; synch_see widths are 2/3, 4/3 and 2 of it
    visible_distance: float = 3.0
    quantize_step: float = 0.1
    quantize_step_l: float = 0.01
    dir_qstep: float = 0.1
    max_observation_length: float = 125.096  # ball, player and flag (pitch diagonal)
    unum_far_length: float = 20.0
    unum_too_far_length: float = 40.0
    team_far_length: float = 125.096
    team_too_far_length: float = 125.096
    ball_vel_far_length: float = 20.0
    ball_vel_too_far_length: float = 40.0
    flag_chg_far_length: float = 20.0
    flag_chg_too_far_length: float = 40.0
    dist_noise_rate: float = 0.0125
    focus_dist_noise_rate: float = 0.0125
    land_dist_noise_rate: float = 0.00125
    land_focus_dist_noise_rate: float = 0.00125
    point_to_ban: int = 5
    point_to_duration: int = 20
    max_focus_dist: float = 40.0
    min_neck_angle: float = -90.0
    max_neck_angle: float = 90.0

    @classmethod
    def from_recording(
        cls, server_param: dict[str, Any], player_type: dict[str, Any]
    ) -> SensorParams:
        """Sensor parameters from the server's own ``server_param`` / ``player_type`` values."""
        names = {f for f in cls.__dataclass_fields__}
        values: dict[str, Any] = {}
        for src in (server_param, player_type):
            for key, value in src.items():
                if key in names:
                    values[key] = value
        obs = player_type.get("player_max_observation_length")
        if obs is not None:
            values["max_observation_length"] = obs
        if "minneckang" in server_param:
            values["min_neck_angle"] = server_param["minneckang"]
            values["max_neck_angle"] = server_param["maxneckang"]
        return cls(**values)


def normalize_angle(a: np.ndarray) -> np.ndarray:
    """``normalize_angle`` of ``src/utility.h`` element-wise: to [−π, π] (±π kept)."""
    a = np.where(np.abs(a) > TWO_PI, np.fmod(a, TWO_PI), a)
    a = np.where(a < -PI, a + TWO_PI, a)
    return np.where(a > PI, a - TWO_PI, a)


def quantize(v: np.ndarray | float, q: float) -> np.ndarray:
    """``Quantize(v, q) = rint(v/q)·q``."""
    return np.rint(np.asarray(v) / q) * q


def rad2ideg_round(a: np.ndarray) -> np.ndarray:
    """``Rad2IDegRound``: rounded integer degrees (v7+ directions)."""
    return np.rint(a * RAD2DEG).astype(np.int64)


def rad2ideg(a: np.ndarray | float) -> np.ndarray:
    """``Rad2IDeg``: degrees truncated towards zero (sense_body angles)."""
    return np.trunc(np.asarray(a) * RAD2DEG).astype(np.int64)


def fmt(x: float) -> str:
    """A number as ``std::ostream`` prints it by default (``%g``, 6 significant digits)."""
    return f"{x:g}"


# ----------------------------------------------------------------------------------------
@dataclass
class Draws:
    """The random parts of one see computation (one row per observer).

    ``u`` (m, 55 + 1 + n): uniform [0, 1) numbers compared with the drop probabilities of
    the landmarks, the ball and the players (a detail is kept when ``u >= p``); ``z``
    (m, 55 + 1 + 2n): standard normals of the Gaussian distances (landmarks, ball,
    players) and of the pointing directions. The named views (``u_flag``, ``z_point``…)
    write through. :meth:`Senses.visual` draws them from the simulator's generator; a
    replay can pass its own (e.g. the outcomes a recording shows).
    """

    u: np.ndarray
    z: np.ndarray

    @classmethod
    def draw(
        cls, rng: np.random.Generator, m: int, n: int, gaussian: bool, pointing: bool
    ) -> Draws:
        """Uniforms always; normals of the distances only in the Gaussian model, of the
        pointing directions only while someone points."""
        k = N_LANDMARKS + 1 + n
        u = rng.random((m, k))
        z = np.zeros((m, k + n))
        if gaussian:
            z[:, :k] = rng.standard_normal((m, k))
        if pointing:
            z[:, k:] = rng.standard_normal((m, n))
        return cls(u, z)

    @classmethod
    def neutral(cls, m: int, n: int) -> Draws:
        """Every detail kept, no noise."""
        return cls(
            np.ones((m, N_LANDMARKS + 1 + n)), np.zeros((m, N_LANDMARKS + 1 + 2 * n))
        )

    @property
    def u_flag(self) -> np.ndarray:
        return self.u[:, :N_LANDMARKS]

    @property
    def u_ball(self) -> np.ndarray:
        return self.u[:, N_LANDMARKS]

    @property
    def u_player(self) -> np.ndarray:
        return self.u[:, N_LANDMARKS + 1 :]

    @property
    def z_flag(self) -> np.ndarray:
        return self.z[:, :N_LANDMARKS]

    @property
    def z_ball(self) -> np.ndarray:
        return self.z[:, N_LANDMARKS]

    @property
    def z_player(self) -> np.ndarray:
        n = (self.z.shape[1] - N_LANDMARKS - 1) // 2
        return self.z[:, N_LANDMARKS + 1 : N_LANDMARKS + 1 + n]

    @property
    def z_point(self) -> np.ndarray:
        n = (self.z.shape[1] - N_LANDMARKS - 1) // 2
        return self.z[:, N_LANDMARKS + 1 + n :]


@dataclass
class SeeFrame:
    """What each of ``observers`` sees now, as arrays (one row per observer).

    Landmarks ``flag_*`` (m, 55) in :data:`LANDMARKS` order, the ball ``ball_*`` (m,),
    players ``pl_*`` (m, n) by player index (the observer itself is never seen), lines
    ``line_*`` (m, 4). ``*_seen``: in the view cone (named form); ``*_close``: only the
    unnamed close form; ``*_vel``: dist_chg / dir_chg present; ``pl_unum``: the unum (and
    the detailed fields) present. Directions are integer degrees relative to the head;
    ``*_dist_true`` and ``*_prob`` (drop probabilities) are kept for checks.
    """

    observers: np.ndarray
    time: int
    flag_seen: np.ndarray
    flag_close: np.ndarray
    flag_dist: np.ndarray
    flag_dir: np.ndarray
    flag_vel: np.ndarray
    flag_dist_chg: np.ndarray
    flag_dir_chg: np.ndarray
    flag_prob: np.ndarray
    ball_seen: np.ndarray
    ball_close: np.ndarray
    ball_dist: np.ndarray
    ball_dir: np.ndarray
    ball_vel: np.ndarray
    ball_dist_chg: np.ndarray
    ball_dir_chg: np.ndarray
    ball_prob: np.ndarray
    pl_seen: np.ndarray
    pl_close: np.ndarray
    pl_team: np.ndarray
    pl_unum: np.ndarray
    pl_dist: np.ndarray
    pl_dir: np.ndarray
    pl_dist_chg: np.ndarray
    pl_dir_chg: np.ndarray
    pl_body: np.ndarray
    pl_head: np.ndarray
    pl_pointing: np.ndarray
    pl_point_dir: np.ndarray
    pl_point_mean: np.ndarray  # noise-free pointing direction (radians)
    pl_point_sigma: np.ndarray
    pl_marker: np.ndarray
    pl_prob: np.ndarray
    line_seen: np.ndarray
    line_dist: np.ndarray
    line_dir: np.ndarray
    gaussian: np.ndarray
    flag_dist_true: np.ndarray
    flag_focus_dist: np.ndarray
    ball_dist_true: np.ndarray
    ball_focus_dist: np.ndarray
    pl_dist_true: np.ndarray
    pl_focus_dist: np.ndarray


class Senses:
    """The sensor state and sensors of every player of one simulator.

    Args:
        sim: the match.
        params: sensor parameters (defaults: rcssserver 19.0.0, type 0).
        view: initial view width of every player (``"narrow"``, ``"normal"``, ``"wide"``).
        gaussian: start every player in the Gaussian model (as after ``(gaussian_see)``).

    Give sensor commands (``change_view``, ``change_focus``, ``pointto``,
    ``gaussian_see``, ``attentionto``) with :meth:`command`; give main commands through
    :meth:`command` / :meth:`act` as well so that the sense_body counts follow them, and
    advance the cycle with :meth:`step` (it steps the simulator).
    """

    def __init__(
        self,
        sim: Simulator,
        params: SensorParams | None = None,
        *,
        view: str = "normal",
        gaussian: bool = False,
    ) -> None:
        if view not in VIEW_WIDTHS:
            raise ValueError(f"view must be one of {VIEW_WIDTHS}, got {view!r}")
        self.sim = sim
        if params is None:  # the match's own values of the server's sensor parameters
            params = SensorParams.from_recording(sim.params.to_dict(), {})
        self.params = p = params
        n = sim.n_players
        self.view = np.full(n, VIEW_WIDTHS.index(view), dtype=np.int64)
        self.see_timer = np.zeros(n, dtype=np.int64)  # VisualSenderPlayer::M_sendcnt
        self.due = np.ones(n, dtype=bool)  # whose see is sent after the last step
        self.focus_dist = np.zeros(n)
        self.focus_dir = np.zeros(n)  # radians, relative to the head
        self.gaussian = np.full(n, bool(gaussian))
        self.arm_timer = np.full(n, p.point_to_duration, dtype=np.int64)
        self.arm_dest = np.zeros((n, 2))
        self.arm_count = np.zeros(n, dtype=np.int64)
        self.counts = np.zeros((n, len(COUNT_NAMES)), dtype=np.int64)
        self.tackle_count = np.zeros(n, dtype=np.int64)
        self.attention = np.full(n, -1, dtype=np.int64)  # player index or -1
        self.attention_count = np.zeros(n, dtype=np.int64)
        self._kicked = np.zeros(n, dtype=bool)  # kick command this think phase
        self.kicked = np.zeros(
            n, dtype=bool
        )  # kicked() as the see after the step shows it
        self._heard = 0
        sp = sim.params
        self._neck_limits = np.array(
            [sp.minneckmoment, sp.maxneckmoment, sp.minneckang, sp.maxneckang],
            dtype=np.float64,
        )
        self._buffers: dict[
            int, tuple
        ] = {}  # visual(reuse=True): arrays (and frame) per m
        self._prm = np.array(
            [
                p.visible_distance,
                p.quantize_step,
                p.quantize_step_l,
                p.dir_qstep,
                p.max_observation_length,
                p.unum_far_length,
                p.unum_too_far_length,
                p.team_far_length,
                p.team_too_far_length,
                p.ball_vel_far_length,
                p.ball_vel_too_far_length,
                p.flag_chg_far_length,
                p.flag_chg_too_far_length,
                p.dist_noise_rate,
                p.focus_dist_noise_rate,
                p.land_dist_noise_rate,
                p.land_focus_dist_noise_rate,
                float(p.point_to_duration),
            ]
        )
        self._names = [f'"{sim.team_names[0 if s == LEFT else 1]}"' for s in sim.side]

    # ------------------------------------------------------------------------------------
    # commands
    def command(self, player: int, cmd: Any) -> str | None:
        """Give one command (a string of one or more, or a typed command).

        Sensor commands are handled here; everything else goes to the simulator and is
        counted as the server counts it. Returns the server's reply where it sends one
        (``(ok gaussian_see)``), else None.
        """
        if isinstance(cmd, str):
            reply = None
            for text in _split_commands(cmd):
                r = self._sensor_command(player, text)
                if r is _NOT_SENSOR:
                    for c in commands.parse_player_command(text):
                        self._main(player, c)
                elif r is not None:
                    reply = r
            return reply
        self._main(player, cmd)
        return None

    def _main(self, i: int, cmd: Any) -> None:
        sim = self.sim
        if isinstance(cmd, commands.TurnNeck):
            if not sim.turn_neck_done[i]:
                self.counts[i, NECK_C] += 1
            sim.command(i, cmd)
            return
        before = bool(sim.command_done[i])
        sim.command(i, cmd)
        if before or not sim.command_done[i]:
            return
        if isinstance(cmd, (commands.Dash, commands.LegDash)):
            self.counts[i, DASH_C] += 1
        elif isinstance(cmd, commands.Turn):
            self.counts[i, TURN_C] += 1
        elif isinstance(cmd, commands.Kick):
            self._kicked[i] = True
            if i in sim.kicked_by:
                self.counts[i, KICK_C] += 1
        elif isinstance(cmd, commands.Tackle):
            self.tackle_count[i] += 1
        elif isinstance(cmd, commands.Catch):
            if sim.catch_ban[i] == sim.params.catch_ban_cycle:
                self.counts[i, CATCH_C] += 1
        elif isinstance(cmd, commands.Move):
            self.counts[i, MOVE_C] += 1

    def act(self, kind: np.ndarray, arg0: np.ndarray, arg1: np.ndarray) -> None:
        """:meth:`Simulator.act` with the sense_body counts kept (the env's hot path)."""
        sim = self.sim
        kind = np.asarray(kind, dtype=np.int64)
        before = sim.command_done.copy()
        sim.act(kind, arg0, arg1)
        new = sim.command_done & ~before
        if not new.any():
            return
        c = self.counts
        c[:, DASH_C] += new & (kind == DASH)
        c[:, TURN_C] += new & (kind == TURN)
        kicks = new & (kind == KICK)
        if kicks.any():
            self._kicked |= kicks
            for i in np.flatnonzero(kicks):
                if int(i) in sim.kicked_by:
                    c[i, KICK_C] += 1
        self.tackle_count += new & (kind == TACKLE)
        c[:, MOVE_C] += new & (kind == MOVE)
        catches = new & (kind == CATCH)
        c[:, CATCH_C] += catches & (sim.catch_ban == sim.params.catch_ban_cycle)

    def turn_necks(self, moment: np.ndarray) -> None:
        """One ``turn_neck`` per player (0: none), vectorised; counted as the server counts."""
        self.sensor_commands(moment, np.full(self.sim.n_players, -1))

    def change_views(self, width: np.ndarray) -> None:
        """One ``change_view`` per player whose ``width`` (0 narrow, 1 normal, 2 wide;
        −1: keep) differs from its view, vectorised."""
        self.sensor_commands(np.zeros(self.sim.n_players), width)

    def sensor_commands(
        self, moment: np.ndarray, width: np.ndarray, *, checked: bool = False
    ) -> None:
        """Every player's ``turn_neck`` (moment in degrees, 0: none) and ``change_view``
        (0 narrow, 1 normal, 2 wide, −1: keep) in one compiled pass (``checked``: the
        caller has made them float64 / int64 arrays of finite, valid values)."""
        sim = self.sim
        if not checked:
            moment = np.ascontiguousarray(moment, dtype=np.float64)
            width = np.ascontiguousarray(width, dtype=np.int64)
            if not np.isfinite(moment).all():
                raise ValueError(
                    f"turn_neck moments must be finite, got {moment.tolist()}"
                )
            if width.size and width.max() > 2:
                raise ValueError(
                    f"view widths are 0..2 (or -1 to keep), got {width.tolist()}"
                )
        changed = see_kernels.sensor_commands(
            moment,
            width,
            sim.neck,
            sim.neck_c,
            sim.turn_neck_done,
            self.view,
            self.counts,
            NECK_C,
            VIEW_C,
            self._neck_limits,
        )
        if changed and self.focus_dir.any():  # the focus stays inside the new cone
            for i in np.flatnonzero(self.focus_dir):
                half = float(self.visible_angle(int(i))) * 0.5
                self.focus_dir[i] = _normalize_focus_angle(
                    float(self.focus_dir[i]), half
                )

    def change_view(self, player: int, width: str | int, quality: str = "high") -> None:
        """``Player::change_view`` in synch_see mode (a low quality is ignored)."""
        if quality not in ("high", "low"):
            raise ValueError(f"view quality must be 'high' or 'low', got {quality!r}")
        if quality != "high":
            return
        w = VIEW_WIDTHS.index(width) if isinstance(width, str) else int(width)
        if not 0 <= w < 3:
            raise ValueError(f"view width must be one of {VIEW_WIDTHS}, got {width!r}")
        self.view[player] = w
        half = float(self.visible_angle(player)) * 0.5
        self.focus_dir[player] = _normalize_focus_angle(
            float(self.focus_dir[player]), half
        )
        self.counts[player, VIEW_C] += 1

    def change_focus(self, player: int, moment_dist: float, moment_dir: float) -> None:
        """``Player::change_focus``: moment in metres and degrees."""
        if not (math.isfinite(moment_dist) and math.isfinite(moment_dir)):
            raise ValueError(
                f"change_focus needs finite numbers, got {moment_dist}, {moment_dir}"
            )
        half = self.visible_angle(player) * 0.5
        self.focus_dist[player] = min(
            max(self.focus_dist[player] + moment_dist, 0.0), self.params.max_focus_dist
        )
        d = float(
            normalize_angle(np.array(self.focus_dir[player] + moment_dir * DEG2RAD))
        )
        self.focus_dir[player] = min(max(d, -half), half)
        self.counts[player, FOCUS_C] += 1

    def pointto(self, player: int, dist: float | None, direction: float = 0.0) -> None:
        """``Player::pointto``: point at (dist, direction) from the head, or stop (None)."""
        p = self.params
        movable = self.arm_timer[player] >= p.point_to_ban
        if not movable:
            return
        if dist is None:
            self.arm_dest[player] = 0.0
            self.arm_timer[player] = p.point_to_duration
        else:
            sim = self.sim
            head = sim.body_c[player] + sim.neck_c[player]
            a = direction * DEG2RAD + head
            self.arm_dest[player] = sim.pos[1 + player] + dist * np.array(
                [math.cos(a), math.sin(a)]
            )
            self.arm_timer[player] = 0
        self.arm_count[player] += 1

    def _sensor_command(self, i: int, text: str) -> Any:
        m = _SENSOR_RE.match(text)
        if m is None:
            return _NOT_SENSOR
        name, args = m.group(1), m.group(2).split()
        try:
            if name == "change_view":
                if len(args) not in (1, 2):
                    raise ValueError
                self.change_view(i, args[0], args[1] if len(args) == 2 else "high")
            elif name == "change_focus":
                if len(args) != 2:
                    raise ValueError
                self.change_focus(i, float(args[0]), float(args[1]))
            elif name == "pointto":
                if args == ["off"]:
                    self.pointto(i, None)
                elif len(args) == 2:
                    self.pointto(i, float(args[0]), float(args[1]))
                else:
                    raise ValueError
            elif name == "gaussian_see":
                self.gaussian[i] = True
                return "(ok gaussian_see)"
            elif name == "attentionto":
                self._attentionto(i, args)
        except ValueError as exc:
            raise ValueError(f"malformed sensor command {text!r}: {exc}") from None
        return None

    def _attentionto(self, i: int, args: list[str]) -> None:
        sim = self.sim
        if args == ["off"]:
            self.attention[i] = -1
            self.attention_count[i] += 1
            return
        if len(args) != 2:
            raise ValueError("expected (attentionto off) or (attentionto TEAM UNUM)")
        team, unum = args[0], int(args[1])
        own = int(sim.side[i])
        side = {
            "our": own,
            "opp": -own,
            "l": LEFT,
            "left": LEFT,
            "r": -LEFT,
            "right": -LEFT,
        }.get(team)
        if side is None:
            side = sim._side_of(team.strip('"'))
        n = sim.n_left if side == LEFT else sim.n_right
        if not 1 <= unum <= n:
            return
        j = sim.index(side, unum)
        if j == i:
            return
        self.attention[i] = j
        self.attention_count[i] += 1

    # ------------------------------------------------------------------------------------
    # the cycle
    def step(self) -> None:
        """Simulate one cycle and advance the sensor timers (the see / sense_body that the
        server sends after this step then describe the new state)."""
        self.sim.step()
        self.after_step()

    def after_step(self) -> None:
        """Advance the sensor timers by one cycle (call after every ``Simulator.step``)."""
        see_kernels.after_step(
            self.arm_timer,
            self.params.point_to_duration,
            self.see_timer,
            self.view,
            VIEW_INTERVAL,
            self.due,
            self.kicked,
            self._kicked,
        )

    def visible_angle(self, player: int | np.ndarray) -> float | np.ndarray:
        """The view angle in radians (synch_see)."""
        return self.params.visible_angle * DEG2RAD * VIEW_FACTOR[self.view[player]]

    def focus_point(self, players: np.ndarray | None = None) -> np.ndarray:
        """``Player::focusPoint``: pos + polar(focus_dist, body + neck + focus_dir)."""
        sim = self.sim
        idx = np.arange(sim.n_players) if players is None else np.asarray(players)
        a = sim.body_c[idx] + sim.neck_c[idx] + self.focus_dir[idx]
        fd = self.focus_dist[idx]
        return sim.pos[1 + idx] + np.stack((fd * np.cos(a), fd * np.sin(a)), axis=-1)

    # ------------------------------------------------------------------------------------
    # vision
    def visual(
        self,
        observers: np.ndarray | list[int] | None = None,
        draws: Draws | None = None,
        *,
        reuse: bool = False,
    ) -> SeeFrame:
        """What ``observers`` (default: everyone) see now, for all of them at once
        (compiled: :func:`soccer_env.see_kernels.visual`). Random parts come from
        ``draws`` (default: drawn from ``sim.rng``). ``reuse``: write into buffers kept
        per number of observers (the frame is overwritten by the next such call)."""
        sim, p = self.sim, self.params
        obs = (
            np.arange(sim.n_players)
            if observers is None
            else np.ascontiguousarray(observers, dtype=np.int64)
        )
        m, n = len(obs), sim.n_players
        gauss = self.gaussian[obs]
        if draws is None:
            pointing = bool((self.arm_timer < p.point_to_duration).any())
            draws = Draws.draw(sim.rng, m, n, bool(gauss.any()), pointing)
        half = p.visible_angle * DEG2RAD * VIEW_FACTOR[self.view[obs]] * 0.5
        frame = None
        if reuse:
            bufs = self._buffers.get(m)
            if bufs is None:
                bufs = self._buffers[m] = _frame_buffers(m, n)
            fl, bl, pl, ln = bufs[:4]
            frame = bufs[4] if len(bufs) > 4 else None
        else:
            fl, bl, pl, ln = _frame_buffers(m, n)
        see_kernels.visual(
            obs,
            sim.pos,
            sim.vel,
            sim.body_c,
            sim.neck_c,
            half,
            self.focus_dist,
            self.focus_dir,
            gauss,
            self.arm_timer,
            self.arm_dest,
            sim.tackle_cycles,
            self.kicked,
            LANDMARK_POS,
            self._prm,
            np.ascontiguousarray(draws.u, dtype=np.float64),
            np.ascontiguousarray(draws.z, dtype=np.float64),
            *fl,
            *bl,
            *pl,
            *ln,
        )
        if frame is not None:  # the same buffers: only the per-call fields change
            frame.observers, frame.time, frame.gaussian = obs, sim.time, gauss
            return frame
        frame = SeeFrame(  # type: ignore[call-arg]  # mypy cannot count star-unpacked fields
            obs,
            sim.time,
            *fl[:8],
            *bl[:8],
            *pl[:16],
            *ln,
            gauss,
            fl[8],
            fl[9],
            bl[8],
            bl[9],
            pl[16],
            pl[17],
        )
        if reuse:
            self._buffers[m] = (fl, bl, pl, ln, frame)
        return frame

    # ------------------------------------------------------------------------------------
    # text
    def see(
        self, player: int, frame: SeeFrame | None = None, row: int | None = None
    ) -> str:
        """The ``(see T ...)`` message the player would receive now."""
        if frame is None:
            frame, row = self.visual([player]), 0
        elif row is None:
            row = int(np.flatnonzero(frame.observers == player)[0])
        return format_see(frame, row, self._names, self.sim.unum, self.sim.goalie)

    def sense_body(self, player: int) -> str:
        """The ``(sense_body T ...)`` message (v19) of the player now."""
        sim, p, i = self.sim, self.params, int(player)
        head = sim.body_c[i] + sim.neck_c[i]
        v = sim.vel[1 + i]
        speed = float(quantize(math.sqrt(v[0] * v[0] + v[1] * v[1]), 0.01))
        vdir = int(
            rad2ideg(
                normalize_angle(
                    np.array(math.atan2(v[1], v[0]) - sim.body_c[i] - sim.neck_c[i])
                )
            )
        )
        c = self.counts[i]
        t = self.arm_timer[i]
        movable = 0 if t >= p.point_to_ban else p.point_to_ban - t
        pointing = t < p.point_to_duration
        expires = p.point_to_duration - t if pointing else 0
        if pointing:
            rel = self.arm_dest[i] - sim.pos[1 + i]
            mag = math.sqrt(rel[0] * rel[0] + rel[1] * rel[1])
            ang = float(normalize_angle(np.array(math.atan2(rel[1], rel[0]) - head)))
            tdist = float(np.rint(mag * 10.0) * 0.1)
            thead = int(np.trunc(np.rint(ang * RAD2DEG * 10.0) * 0.1))
        else:
            tdist, thead = 0.0, 0
        j = int(self.attention[i])
        focus = (
            "none" if j < 0 else f"{'l' if sim.side[j] == LEFT else 'r'} {sim.unum[j]}"
        )
        ball_c, player_c, post_c = self._collisions(i)
        coll = "".join(
            s
            for s, on in (
                (" (ball)", ball_c),
                (" (player)", player_c),
                (" (post)", post_c),
            )
            if on
        )
        counts = " ".join(f"({name} {c[k]})" for k, name in enumerate(COUNT_NAMES))
        return (
            f"(sense_body {sim.time} (view_mode high {VIEW_WIDTHS[self.view[i]]}) "
            f"(stamina {fmt(sim.stamina[i])} {fmt(sim.effort[i])} {fmt(sim.capacity[i])}) "
            f"(speed {fmt(speed)} {vdir}) (head_angle {int(rad2ideg(sim.neck_c[i]))}) {counts} "
            f"(arm (movable {movable}) (expires {expires}) (target {fmt(tdist)} {thead}) "
            f"(count {self.arm_count[i]})) (focus (target {focus}) (count {self.attention_count[i]})) "
            f"(tackle (expires {sim.tackle_cycles[i]}) (count {self.tackle_count[i]})) "
            f"(collision{coll or ' none'}) (foul (charged {sim.foul_cycles[i]}) (card none)) "
            f"(focus_point {fmt(self.focus_dist[i])} {fmt(self.focus_dir[i] * RAD2DEG)}))"
        )

    def _collisions(self, i: int) -> tuple[bool, bool, bool]:
        """Ball / player / post collision of player ``i`` in the last step.

        The simulator records whether an object collided; the partner is the touching
        object (centre distance within the two radii plus 1 mm after separation).
        """
        sim = self.sim
        if not sim.collided[1 + i] and not sim.post_collided[1 + i]:
            return False, False, bool(sim.post_collided[1 + i])
        pos, size = sim.pos, sim.size
        d = np.sqrt(((pos - pos[1 + i]) ** 2).sum(-1))
        touch = sim.collided & (d <= size + size[1 + i] + 1e-3)
        touch[1 + i] = False
        return bool(touch[0]), bool(touch[1:].any()), bool(sim.post_collided[1 + i])

    def hear(self) -> list[str]:
        """The referee's ``(hear T referee MSG)`` messages since the last call (every player
        hears the same)."""
        ref = self.sim.referee
        msgs = getattr(ref, "messages", None)
        if not msgs:
            return []
        new = msgs[self._heard :]
        self._heard = len(msgs)
        return [f"(hear {t} referee {m})" for t, m in new]


# ----------------------------------------------------------------------------------------
def format_see(
    frame: SeeFrame,
    row: int,
    team_names: list[str],
    unum: np.ndarray,
    goalie: np.ndarray,
) -> str:
    """The ``(see T ...)`` text of one observer of a :class:`SeeFrame`."""
    r = row
    parts = [f"(see {frame.time}"]
    for j in range(N_LANDMARKS):
        if frame.flag_seen[r, j]:
            s = f"(({LANDMARK_NAMES[j]}) {fmt(frame.flag_dist[r, j])} {frame.flag_dir[r, j]}"
            if frame.flag_vel[r, j]:
                s += (
                    f" {fmt(frame.flag_dist_chg[r, j])} {fmt(frame.flag_dir_chg[r, j])}"
                )
            parts.append(s + ")")
        elif frame.flag_close[r, j]:
            close = "G" if IS_GOAL[j] else "F"
            parts.append(
                f"(({close}) {fmt(frame.flag_dist[r, j])} {frame.flag_dir[r, j]})"
            )
    if frame.ball_seen[r]:
        s = f"((b) {fmt(frame.ball_dist[r])} {frame.ball_dir[r]}"
        if frame.ball_vel[r]:
            s += f" {fmt(frame.ball_dist_chg[r])} {fmt(frame.ball_dir_chg[r])}"
        parts.append(s + ")")
    elif frame.ball_close[r]:
        parts.append(f"((B) {fmt(frame.ball_dist[r])} {frame.ball_dir[r]})")
    for j in range(frame.pl_seen.shape[1]):
        if frame.pl_seen[r, j]:
            if not frame.pl_team[r, j]:
                name = "(p)"
            elif frame.pl_unum[r, j]:
                name = f"(p {team_names[j]} {unum[j]}{' goalie' if goalie[j] else ''})"
            else:
                name = f"(p {team_names[j]})"
            s = f"({name} {fmt(frame.pl_dist[r, j])} {frame.pl_dir[r, j]}"
            if frame.pl_unum[r, j]:
                s += (
                    f" {fmt(frame.pl_dist_chg[r, j])} {fmt(frame.pl_dir_chg[r, j])}"
                    f" {frame.pl_body[r, j]} {frame.pl_head[r, j]}"
                )
            if frame.pl_pointing[r, j]:
                s += f" {frame.pl_point_dir[r, j]}"
            mk = frame.pl_marker[r, j]
            s += " t" if mk == MARKER_TACKLE else " k" if mk == MARKER_KICK else ""
            parts.append(s + ")")
        elif frame.pl_close[r, j]:
            parts.append(f"((P) {fmt(frame.pl_dist[r, j])} {frame.pl_dir[r, j]})")
    for j in range(4):
        if frame.line_seen[r, j]:
            parts.append(
                f"(({LINE_NAMES[j]}) {fmt(frame.line_dist[r, j])} {frame.line_dir[r, j]})"
            )
    return " ".join(parts) + ")"


def _frame_buffers(m: int, n: int) -> tuple[list, list, list, list]:
    """Empty output arrays of :func:`see_kernels.visual` for m observers, n players."""
    b, i8, f8 = bool, np.int64, np.float64
    fl = [np.empty((m, N_LANDMARKS), t) for t in (b, b, f8, i8, b, f8, f8, f8, f8, f8)]
    bl = [np.empty(m, t) for t in (b, b, f8, i8, b, f8, f8, f8, f8, f8)]
    pl = [
        np.empty((m, n), t)
        for t in (b, b, b, b, f8, i8, f8, f8, i8, i8, b, i8, f8, f8, i8, f8, f8, f8)
    ]
    ln = [np.empty((m, 4), t) for t in (b, f8, i8)]
    return fl, bl, pl, ln


def _normalize_focus_angle(focus_dir: float, half: float) -> float:
    """``NormalizeFocusAngle``: keep the focus direction inside the view cone."""
    if abs(float(normalize_angle(np.array(focus_dir)))) < half:
        return focus_dir
    lo = abs(float(normalize_angle(np.array(-half - focus_dir))))
    hi = abs(float(normalize_angle(np.array(half - focus_dir))))
    return -half if lo < hi else half


_SENSOR_RE = re.compile(
    r"^\(\s*(change_view|change_focus|pointto|gaussian_see|attentionto)\b([^()]*)\)$"
)
_NOT_SENSOR = object()


def _split_commands(text: str) -> list[str]:
    """Top-level ``( ... )`` groups of a command string."""
    out, depth, start = [], 0, None
    for k, ch in enumerate(text):
        if ch == "(":
            if depth == 0:
                start = k
            depth += 1
        elif ch == ")":
            depth -= 1
            if depth < 0:
                raise ValueError(f"unbalanced parentheses in {text!r}")
            if depth == 0 and start is not None:
                out.append(text[start : k + 1])
    if depth != 0:
        raise ValueError(f"unbalanced parentheses in {text!r}")
    return out


__all__ = [
    "COUNT_NAMES",
    "LANDMARKS",
    "LANDMARK_NAMES",
    "LINE_NAMES",
    "VIEW_WIDTHS",
    "Draws",
    "SeeFrame",
    "Senses",
    "SensorParams",
    "format_see",
    "normalize_angle",
    "quantize",
]
