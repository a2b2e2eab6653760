"""Soccer-server motion models for action maps: players, the ball, reach tests.

Everything here is a function of arrays and of a :class:`Model`, built once from the
env's :class:`~soccer_env.params.ServerParams` (no literal physics constants). Units are
the server's: metres, metres per cycle, cycles; angles in radians.

Models (spec §1.6):

* **Agent motion M1** (the default of the maps): for a map cell (direction θ, speed v)
  the agent first turns until its body points along θ (turn inertia: one cycle turns at
  most ``maxmoment / (1 + inertia_moment·|u|)``; while turning it coasts,
  ``p += u; u *= player_decay``), then dashes towards the along-track speed v every
  cycle (``accel = min(v − w, a_max)``, ``a_max = max_dash_power·dash_power_rate·effort``,
  ``pos += vel; vel *= player_decay``). :func:`trajectory_table` is the exact
  step-by-step form (with the server's speed clip), the reference for the fast kernel
  of :mod:`agents.kernels`.
* **Ball**: ``b(t) = b0 + v_b (1 − decay^t) / (1 − decay)`` (:func:`ball_path`).
* **Players as obstacles**: constant velocity ``u / player_decay`` when running, the
  inertia path otherwise (:func:`obstacle_path`).
* **Players as interceptors** (the librcsc reach test, §4.6): player q reaches the ball
  at step t iff ``|B_t − x_q(t)| ≤ r_q + D(t + bonus − n_turn)``, with ``D`` the dash
  distance table (:attr:`Model.dash_table`) and ``x_q`` its inertia path.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from soccer_env.params import (
    HALF_LENGTH,
    PENALTY_AREA_LENGTH,
    PENALTY_AREA_WIDTH,
    ServerParams,
)

DASH_TABLE_LENGTH = 160  # cycles of the dash distance table (> every horizon used)


@dataclass(frozen=True)
class Model:
    """The server constants the maps use, derived from :class:`ServerParams`.

    Attributes beyond the server's names:
        a_max: acceleration of a full-power dash at effort_max (m/cycle²).
        v_max: the real top speed, ``min(player_speed_max, a_max / (1 − player_decay))``.
        kickable_area: player_size + ball_size + kickable_margin.
        catch_reach: the goalie's reliable catch distance, the diagonal of the
            catchable rectangle ``sqrt(catchable_area_l² + (catchable_area_w/2)²)``.
        dash_table: D[k], metres covered in k cycles from rest at full power.
    """

    params: ServerParams
    ball_decay: float
    ball_speed_max: float
    ball_accel_max: float
    ball_size: float
    player_decay: float
    player_size: float
    player_speed_max: float
    player_accel_max: float
    inertia_moment: float
    dash_power_rate: float
    max_dash_power: float
    kick_power_rate: float
    maxpower: float
    maxmoment: float
    kickable_margin: float
    kickable_area: float
    catch_reach: float
    goal_half_width: float
    stamina_max: float
    stamina_inc_max: float
    effort_max: float
    effort_min: float
    effort_dec_thr: float
    effort_dec: float
    effort_inc_thr: float
    effort_inc: float
    a_max: float
    v_max: float
    dash_table: np.ndarray = field(repr=False)

    @property
    def m_max(self) -> float:
        """The largest impulse a kick can give, ``maxpower · kick_power_rate`` (2.7)."""
        return min(self.maxpower * self.kick_power_rate, self.ball_accel_max)

    def accel(self, effort: float | np.ndarray) -> float | np.ndarray:
        """Full-power dash acceleration at ``effort``."""
        return self.max_dash_power * self.dash_power_rate * effort


def make_model(params: ServerParams | None = None) -> Model:
    """The :class:`Model` of a parameter set (default: rcssserver 19 defaults)."""
    p = params if params is not None else ServerParams()
    a_max = p.max_dash_power * p.dash_power_rate * p.effort_max
    v_max = min(p.player_speed_max, a_max / (1.0 - p.player_decay))
    table = np.zeros(DASH_TABLE_LENGTH + 1)
    speed, dist = 0.0, 0.0
    for k in range(1, DASH_TABLE_LENGTH + 1):
        speed = min(speed + min(a_max, p.player_accel_max), p.player_speed_max)
        dist += speed
        speed *= p.player_decay
        table[k] = dist
    return Model(
        params=p,
        ball_decay=p.ball_decay,
        ball_speed_max=p.ball_speed_max,
        ball_accel_max=p.ball_accel_max,
        ball_size=p.ball_size,
        player_decay=p.player_decay,
        player_size=p.player_size,
        player_speed_max=p.player_speed_max,
        player_accel_max=p.player_accel_max,
        inertia_moment=p.inertia_moment,
        dash_power_rate=p.dash_power_rate,
        max_dash_power=p.max_dash_power,
        kick_power_rate=p.kick_power_rate,
        maxpower=p.maxpower,
        maxmoment=p.maxmoment,
        kickable_margin=p.kickable_margin,
        kickable_area=p.kickable_area,
        catch_reach=math.hypot(
            p.catchable_area_l * p.catchable_area_l_stretch, p.catchable_area_w / 2.0
        ),
        goal_half_width=p.goal_width / 2.0,
        stamina_max=p.stamina_max,
        stamina_inc_max=p.stamina_inc_max,
        effort_max=p.effort_max,
        effort_min=p.effort_min,
        effort_dec_thr=p.effort_dec_thr,
        effort_dec=p.effort_dec,
        effort_inc_thr=p.effort_inc_thr,
        effort_inc=p.effort_inc,
        a_max=a_max,
        v_max=v_max,
        dash_table=table,
    )


# --------------------------------------------------------------------------- geometry
def wrap(a: np.ndarray | float) -> np.ndarray | float:
    """Angles to [−π, π)."""
    return (np.asarray(a) + math.pi) % (2.0 * math.pi) - math.pi


def unit(angle: np.ndarray | float) -> np.ndarray:
    """Unit vectors of angles, shape ``angle.shape + (2,)``."""
    a = np.asarray(angle, dtype=np.float64)
    return np.stack([np.cos(a), np.sin(a)], axis=-1)


def in_penalty_area(
    pos: np.ndarray, own: bool = True, margin: float = 0.0
) -> np.ndarray | np.bool_:
    """Whether points lie in the own (x < 0) or the opponent penalty area (a numpy bool
    for one point)."""
    if type(pos) is np.ndarray and pos.shape == (2,) and pos.dtype == np.float64:
        x1 = (
            float(pos[0]) if own else -float(pos[0])
        )  # one point: the same test on floats
        return np.bool_(
            (x1 <= -HALF_LENGTH + PENALTY_AREA_LENGTH + margin)
            and (x1 >= -HALF_LENGTH - margin)
            and (abs(float(pos[1])) <= PENALTY_AREA_WIDTH / 2.0 + margin)
        )
    p = np.asarray(pos, dtype=np.float64)
    x = p[..., 0] if own else -p[..., 0]
    return (
        (x <= -HALF_LENGTH + PENALTY_AREA_LENGTH + margin)
        & (x >= -HALF_LENGTH - margin)
        & (np.abs(p[..., 1]) <= PENALTY_AREA_WIDTH / 2.0 + margin)
    )


# --------------------------------------------------------------------------- predictions
@functools.lru_cache(maxsize=64)
def coast_steps(horizon: int, decay: float) -> tuple[np.ndarray, np.ndarray]:
    """``t = 0..horizon`` and the coasting factors ``(1 − decay^t)/(1 − decay)``
    (read-only, shared)."""
    t = np.arange(horizon + 1, dtype=np.float64)
    f = (1.0 - decay**t) / (1.0 - decay)
    t.flags.writeable = False
    f.flags.writeable = False
    return t, f


def ball_path(b0: np.ndarray, vb: np.ndarray, horizon: int, decay: float) -> np.ndarray:
    """Free-ball positions for t = 0..horizon, ``(horizon + 1, 2)``."""
    f = coast_steps(horizon, decay)[1]
    return np.asarray(b0, dtype=np.float64) + f[:, None] * np.asarray(
        vb, dtype=np.float64
    )


def inertia_path(
    p: np.ndarray, u: np.ndarray, horizon: int, decay: float
) -> np.ndarray:
    """Coasting positions for t = 0..horizon; leading axes of ``p``/``u`` are kept:
    ``(..., horizon + 1, 2)``."""
    f = coast_steps(horizon, decay)[1]
    p = np.asarray(p, dtype=np.float64)
    u = np.asarray(u, dtype=np.float64)
    return p[..., None, :] + f[:, None] * u[..., None, :]


def obstacle_path(
    p: np.ndarray, u: np.ndarray, horizon: int, model: Model
) -> np.ndarray:
    """Predicted positions of players as obstacles, ``(n, horizon + 1, 2)`` (spec §1.6.3).

    A running player (``|u| / player_decay > 0.2``) keeps its per-cycle displacement
    ``u / player_decay`` (capped at ``player_speed_max``); a slow one coasts.
    """
    p = np.atleast_2d(np.asarray(p, dtype=np.float64))
    u = np.atleast_2d(np.asarray(u, dtype=np.float64))
    d = model.player_decay
    speed = np.hypot(u[:, 0], u[:, 1])
    step = u / d
    step_len = speed / d
    scale = np.where(
        step_len > model.player_speed_max,
        model.player_speed_max / np.maximum(step_len, 1e-12),
        1.0,
    )
    t = coast_steps(horizon, d)[0]
    run = p[:, None, :] + t[None, :, None] * (step * scale[:, None])[:, None, :]
    coast = inertia_path(p, u, horizon, d)
    running = (step_len > 0.2)[:, None, None]
    return np.where(running, run, coast)


def turn_cycles(angle: np.ndarray | float, speed: float, model: Model) -> np.ndarray:
    """Cycles of full turns needed to rotate the body by ``|angle|`` rad at speed ``speed``
    (the turn inertia of ``Player::turn``; the agent coasts, so the speed decays)."""
    rem = np.abs(np.asarray(angle, dtype=np.float64))
    n = np.zeros(rem.shape, dtype=np.int64)
    s = float(speed)
    max_turn = math.radians(model.maxmoment)
    for _ in range(32):
        active = rem > 1e-6
        if not active.any():
            break
        step = max_turn / (1.0 + model.inertia_moment * s)
        rem = np.where(active, rem - np.minimum(rem, step), rem)
        n += active
        s *= model.player_decay
    return n


def trajectory_table(
    p: np.ndarray,
    u: np.ndarray,
    body: float,
    dirs: np.ndarray,
    speeds: np.ndarray,
    horizon: int,
    model: Model,
    effort: float | None = None,
) -> np.ndarray:
    """Exact agent positions of every velocity cell, ``(D, S, horizon + 1, 2)`` (M1).

    The step-by-step reference of the server's update (spec §1.6.2): turn phase (turn
    cycles at the current speed; the agent coasts), then every cycle a dash along the
    cell direction with ``accel = clip(v − w, 0, a_max)``, ``vel += accel``, the speed
    clip at ``player_speed_max``, ``pos += vel``, ``vel *= player_decay``.

    Args:
        p, u: position and (reported, post-decay) velocity of the agent.
        body: body angle (rad).
        dirs: (D,) cell directions relative to the body (rad).
        speeds: (S,) cell speeds (m/cycle, per-cycle displacement).
        horizon: last time step.
        model: the server model.
        effort: the agent's effort (default ``effort_max``).
    """
    eff = model.effort_max if effort is None else effort
    a_max = min(model.accel(eff), model.player_accel_max)
    d = model.player_decay
    dirs = np.asarray(dirs, dtype=np.float64)
    speeds = np.asarray(speeds, dtype=np.float64)
    n_turn = turn_cycles(dirs, float(np.hypot(*u)), model)
    out = np.empty((len(dirs), len(speeds), horizon + 1, 2))
    for i, th in enumerate(dirs):
        e = np.array([math.cos(body + th), math.sin(body + th)])
        for j, v in enumerate(speeds):
            pos = np.array(p, dtype=np.float64)
            vel = np.array(u, dtype=np.float64)
            out[i, j, 0] = pos
            for t in range(1, horizon + 1):
                if t > n_turn[i] and v > 0.0:
                    w = float(vel @ e)
                    a = min(max(v - w, 0.0), a_max)
                    if a > 0.0:
                        vel = vel + a * e
                        sp = math.hypot(*vel)
                        if sp > model.player_speed_max:
                            vel = vel * (model.player_speed_max / sp)
                pos = pos + vel
                vel = vel * d
                out[i, j, t] = pos
    return out


def intercept_radius(model: Model, goalie_in_area: np.ndarray | bool) -> np.ndarray:
    """Control radius of the reach test: kickable area, or the catch reach of a goalie
    inside its own penalty area."""
    return np.where(
        goalie_in_area, max(model.catch_reach, model.kickable_area), model.kickable_area
    )


__all__ = [
    "Model",
    "ball_path",
    "coast_steps",
    "in_penalty_area",
    "inertia_path",
    "intercept_radius",
    "make_model",
    "obstacle_path",
    "trajectory_table",
    "turn_cycles",
    "unit",
    "wrap",
]
