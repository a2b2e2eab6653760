"""Default locations that shift with the ball, for teams of 1–11 players (spec §7).

[paper]: "The location of the ball, in turn, changes the default locations of the
players." The rule is UvA Trilearn's ``getStrategicPosition`` [design]::

    x = home_x + attr_x · b_x ;  y = home_y + attr_y · b_y ;  |y| ≤ 0.45 · pitch width
    behind_ball → x ≤ b_x ;  x clipped to [min_x, max_x] ;  x ≤ max(−0.5, offside − 1.5)

with ``b`` the ball where the first player will get it. Field players are split into
lines (defenders, midfielders, forwards) by the team size; 10 field players give the
4-4-2 of spec §7.1. The goalie stands on the arc ``g + r·ê(b − g)`` in front of its goal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from soccer_env.params import HALF_LENGTH, HALF_WIDTH

# field players per line (defenders, midfielders, forwards) by number of field players
LINES: dict[int, tuple[int, int, int]] = {
    0: (0, 0, 0),
    1: (0, 0, 1),
    2: (1, 0, 1),
    3: (1, 1, 1),
    4: (2, 1, 1),
    5: (2, 2, 1),
    6: (2, 2, 2),
    7: (3, 2, 2),
    8: (3, 3, 2),
    9: (4, 3, 2),
    10: (4, 4, 2),
}


@dataclass(frozen=True)
class Role:
    """One player's row of the formation table."""

    home: tuple[float, float]
    attr: tuple[float, float]
    min_x: float
    max_x: float
    behind_ball: bool
    line: str


def _spread(k: int, width: float) -> list[float]:
    if k == 1:
        return [0.0]
    return list(np.linspace(-width, width, k))


# line templates: home x, attraction, x range, behind ball, y half-spread by count
_TEMPLATES = {
    "defender": (-30.0, (0.5, 0.3), -47.0, 10.0, True, {1: 0, 2: 9, 3: 14, 4: 18}),
    "midfielder": (-10.0, (0.6, 0.4), -40.0, 35.0, False, {1: 0, 2: 10, 3: 16, 4: 20}),
    "forward": (5.0, (0.6, 0.3), -20.0, 45.0, False, {1: 0, 2: 8}),
}


def formation_roles(n_field: int) -> list[Role]:
    """The roles of ``n_field`` field players (defenders first, by uniform order)."""
    if not 0 <= n_field <= 10:
        raise ValueError(f"a team has 0..10 field players, got {n_field!r}")
    roles: list[Role] = []
    for line, count in zip(("defender", "midfielder", "forward"), LINES[n_field]):
        if not count:
            continue
        hx, attr, lo, hi, behind, spread = _TEMPLATES[line]
        if n_field <= 2 and line == "forward":
            hx, lo = 0.0, -30.0  # small teams: the forward helps at the back
        for y in _spread(count, spread.get(count, 20.0)):
            roles.append(Role((hx, float(y)), attr, lo, hi, behind, line))
    return roles


def default_location(
    role: Role, focus: np.ndarray, offside_line: float, we_own_ball: bool = False
) -> np.ndarray:
    """The default location of a field player for the ball focus point ``focus``."""
    bx, by = float(focus[0]), float(focus[1])
    x = role.home[0] + role.attr[0] * bx
    y = role.home[1] + role.attr[1] * by
    y = min(max(y, -0.45 * 2 * HALF_WIDTH), 0.45 * 2 * HALF_WIDTH)
    if role.behind_ball:
        x = min(x, bx)
    x = min(max(x, role.min_x), role.max_x)
    line = bx if we_own_ball and role.behind_ball else offside_line
    x = min(x, max(-0.5, line - 1.5))
    return np.array([x, y])


def goalie_location(focus: np.ndarray, goal_half_width: float) -> np.ndarray:
    """The goalie's spot on the arc in front of its goal (spec §7.2)."""
    g = np.array([-HALF_LENGTH, 0.0])
    d = np.asarray(focus, dtype=np.float64) - g
    dist = float(math.hypot(*d))
    r = min(max(1.0 + 0.08 * dist, 1.0), 5.0)
    if dist < 1e-6:
        d, dist = np.array([1.0, 0.0]), 1.0
    loc = g + r * d / dist
    lim = goal_half_width + 1.0
    loc[1] = min(max(loc[1], -lim), lim)
    loc[0] = max(loc[0], -HALF_LENGTH + 0.5)
    return loc


class Formation:
    """Default locations of a whole team (uniform order; the goalie, if any, keeps goal).

    Args:
        goalie: (n,) which players are goalies.
        goal_half_width: half the goal width (m).
    """

    def __init__(self, goalie: np.ndarray, goal_half_width: float) -> None:
        self.goalie = np.asarray(goalie, dtype=bool)
        self.goal_half_width = goal_half_width
        field = [k for k in range(len(self.goalie)) if not self.goalie[k]]
        roles = formation_roles(len(field))
        self.roles: dict[int, Role] = dict(zip(field, roles))

    def location(
        self,
        k: int,
        focus: np.ndarray,
        offside_line: float = HALF_LENGTH,
        we_own_ball: bool = False,
    ) -> np.ndarray:
        """Player k's default location for the ball focus point."""
        if self.goalie[k]:
            return goalie_location(focus, self.goal_half_width)
        return default_location(self.roles[k], focus, offside_line, we_own_ball)

    def locations(
        self,
        focus: np.ndarray,
        offside_line: float = HALF_LENGTH,
        we_own_ball: bool = False,
    ) -> np.ndarray:
        """All players' default locations, (n, 2)."""
        return np.array(
            [
                self.location(k, focus, offside_line, we_own_ball)
                for k in range(len(self.goalie))
            ]
        ).reshape(-1, 2)


__all__ = [
    "LINES",
    "Formation",
    "Role",
    "default_location",
    "formation_roles",
    "goalie_location",
]
