"""Baseline team policies: ``random`` and ``chaser``.

* ``random`` — every agent draws its action uniformly from the env's action space
  (``"commands"``: 13 numbers in [−1, 1]; ``"discrete"``: an id) from the policy's
  own seeded generator; nothing else. The floor of any evaluation.
* ``chaser`` — every player (the goalie too) runs to the ball and, when it can kick,
  kicks it at full power towards the centre of the opponent goal. Running: the target
  is the first point of the ball's predicted path the player could reach running at top
  speed (a lead on a moving ball); the player turns when the target is more than
  ``turn_tolerance`` off its body, otherwise dashes at full power. Deterministic.

Both act from the observations alone and play either side.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from agents.base import TeamPolicy
from agents.motion import ball_path, make_model
from soccer_env.params import HALF_LENGTH
from soccer_env.commands import Dash, Kick, Turn


class RandomPolicy(TeamPolicy):
    """Uniform random actions from the policy's seeded generator (module docs)."""

    name = "random"

    def act(self, observations: Mapping[str, np.ndarray]) -> dict[str, Any]:
        agents = self.own(observations)
        if self._discrete:
            ids = self.rng.integers(0, self.action_kind.space.n, size=len(agents))
            return {a: int(i) for a, i in zip(agents, ids)}
        space = self.action_kind.space
        lo, hi = space.low.astype(np.float64), space.high.astype(np.float64)
        draws = self.rng.uniform(lo, hi, size=(len(agents),) + space.shape)
        return {a: d.astype(np.float32) for a, d in zip(agents, draws)}


class ChaserPolicy(TeamPolicy):
    """Everybody runs to the ball and kicks it at the goal (module docs).

    Args:
        env, side, seed: as :class:`~agents.base.TeamPolicy`.
        turn_tolerance: degrees off the body beyond which the player turns first.
        kick_power: the kick's power.
    """

    name = "chaser"

    def __init__(
        self,
        env: Any,
        side: str,
        seed: int | None = None,
        turn_tolerance: float = 10.0,
        kick_power: float | None = None,
    ) -> None:
        super().__init__(env, side, seed)
        self.model = make_model(self.params)
        self.turn_tolerance = math.radians(turn_tolerance)
        self.kick_power = self.model.maxpower if kick_power is None else kick_power

    def act(self, observations: Mapping[str, np.ndarray]) -> dict[str, Any]:
        agents = self.own(observations)
        if not agents:
            return {}
        v = self.decode(observations, agents)
        m = self.model
        path = ball_path(v.ball_pos[0], v.ball_vel[0], 60, m.ball_decay)
        steps = np.arange(len(path)) * m.v_max + m.kickable_area
        out: dict[str, Any] = {}
        for r, agent in enumerate(agents):
            p, body = v.pos[r], float(v.body[r])
            if bool(v.kickable[r]):
                goal = np.array([HALF_LENGTH, 0.0])
                rel = goal - v.ball_pos[r]
                direction = math.remainder(
                    math.atan2(rel[1], rel[0]) - body, 2 * math.pi
                )
                out[agent] = self.encode(Kick(self.kick_power, math.degrees(direction)))
                continue
            dist = np.hypot(*(path - p).T)
            reach = np.flatnonzero(dist <= steps)
            target = path[reach[0]] if reach.size else path[-1]
            rel = target - p
            ang = math.remainder(math.atan2(rel[1], rel[0]) - body, 2 * math.pi)
            if (
                abs(ang) > self.turn_tolerance
                and math.hypot(*rel) > m.kickable_area * 0.5
            ):
                speed = float(math.hypot(*v.vel[r]))
                moment = math.degrees(ang) * (1.0 + m.inertia_moment * speed)
                out[agent] = self.encode(
                    Turn(max(-m.maxmoment, min(m.maxmoment, moment)))
                )
            else:
                out[agent] = self.encode(Dash(m.max_dash_power))
        return out


__all__ = ["ChaserPolicy", "RandomPolicy"]
