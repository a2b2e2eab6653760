"""From the chosen cell of a map to a soccer-server command (spec §1.5, §1.3).

* A velocity cell (θ, v) is executed turn-then-dash (mode A, [paper]: "the next (turn,
  dash) action pair", one command per cycle): ``v = 0`` → no command; ``θ ≠ 0`` →
  ``(turn θ·(1 + inertia_moment·|u|))`` (the server divides the moment by that factor);
  else ``(dash P)`` with ``P = (v − u·ê_body) / (dash_power_rate · effort)``, so that the
  per-cycle displacement along the body becomes v.
* An impulse cell (φ, m) is ``(kick P φ)`` with ``P = m / (kick_power_rate · factor)``,
  the inverse of ``Player::kick``'s ``accel = P·kick_power_rate·factor`` (the factor
  depends on where the ball lies, not on the kick direction), so the ball's velocity
  change is m along body + φ; ``P`` never exceeds ``maxpower`` because the Feasible mask
  only admits ``m ≤ maxpower·kick_power_rate·factor``.
"""

from __future__ import annotations

import math

import numpy as np

from agents.maps import Cell
from agents.motion import Model
from soccer_env.commands import Catch, Dash, Kick, Turn


def turn_moment(angle: float, speed: float, model: Model) -> float:
    """The turn moment (degrees) that rotates the body by ``angle`` rad at ``speed``."""
    m = math.degrees(angle) * (1.0 + model.inertia_moment * speed)
    return float(min(max(m, -model.maxmoment), model.maxmoment))


def velocity_command(
    cell: Cell | None, u: np.ndarray, body: float, effort: float, model: Model
) -> Turn | Dash | None:
    """The command of a velocity cell (``None``: no movement command)."""
    if cell is None or cell.value <= 0.0:
        return None
    speed = float(math.hypot(u[0], u[1]))
    if cell.direction != 0.0:
        return Turn(turn_moment(cell.direction, speed, model))
    along = float(u[0] * math.cos(body) + u[1] * math.sin(body))
    rate = model.dash_power_rate * max(effort, 1e-6)
    power = (cell.value - along) / rate
    return Dash(float(min(max(power, 0.0), model.max_dash_power)))


def kick_command(
    direction: float, magnitude: float, factor: float, model: Model
) -> Kick:
    """``(kick P D)`` giving the ball the velocity change ``magnitude`` along
    body + ``direction`` (rad)."""
    f = max(factor, 1e-6)
    power = magnitude / (model.kick_power_rate * f)
    power = float(min(max(power, 0.0), model.maxpower))
    return Kick(power, float(math.degrees(math.remainder(direction, 2 * math.pi))))


def impulse_command(cell: Cell, factor: float, model: Model) -> Kick:
    """The kick of an impulse cell."""
    return kick_command(cell.direction, cell.value, factor, model)


def stop_command(
    ball_vel: np.ndarray, body: float, factor: float, model: Model
) -> Kick | None:
    """STOP (spec §1.3): the kick that cancels the ball's velocity, if it can."""
    speed = float(math.hypot(*ball_vel))
    if speed < 1e-3:
        return None
    if speed > model.maxpower * model.kick_power_rate * factor:
        return None
    direction = math.atan2(-ball_vel[1], -ball_vel[0]) - body
    return kick_command(direction, speed, factor, model)


def turn_to(
    target_angle: float, body: float, speed: float, model: Model, tolerance: float = 0.0
) -> Turn | None:
    """Turn the body towards the global angle ``target_angle`` (``None`` within tolerance)."""
    rel = math.remainder(target_angle - body, 2 * math.pi)
    if abs(rel) <= tolerance:
        return None
    return Turn(turn_moment(rel, speed, model))


def catch_command(rel_angle: float, model: Model) -> Catch:
    """``(catch D)`` towards the ball at ``rel_angle`` rad from the body, within the
    server's ``[min_catch_angle, max_catch_angle]``."""
    p = model.params
    return Catch(
        float(min(max(math.degrees(rel_angle), p.min_catch_angle), p.max_catch_angle))
    )


__all__ = [
    "catch_command",
    "impulse_command",
    "kick_command",
    "stop_command",
    "turn_moment",
    "turn_to",
    "velocity_command",
]
