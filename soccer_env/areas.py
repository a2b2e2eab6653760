"""The server's areas (``src/object.h``): rectangles and circles with its nearest-edge rules.

The referee and the stadium (:class:`~soccer_env.simulator.Simulator`) move players out of
or into areas with these, in the server's arithmetic (the comparisons and the order of the
floating-point operations are the server's, so that replays stay exact).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from soccer_env.params import EPS


@dataclass(frozen=True, slots=True)
class RArea:
    """An axis-aligned rectangle, edges inclusive (``RArea``)."""

    left: float
    right: float
    top: float
    bottom: float

    @classmethod
    def centred(cls, cx: float, cy: float, sx: float, sy: float) -> RArea:
        """The rectangle of size (sx, sy) centred on (cx, cy)."""
        return cls(cx - sx / 2, cx + sx / 2, cy - sy / 2, cy + sy / 2)

    def contains(self, x: float, y: float) -> bool:
        """``RArea::inArea``."""
        return self.left <= x <= self.right and self.top <= y <= self.bottom

    def nearest_v_edge(self, x: float, y: float) -> tuple[float, float]:
        """``RArea::nearestVEdge``: the nearest point of the left or the right edge."""
        ex = self.left if abs(x - self.left) < abs(x - self.right) else self.right
        return ex, min(max(y, self.top), self.bottom)

    def nearest_h_edge(self, x: float, y: float) -> tuple[float, float]:
        """``RArea::nearestHEdge``: the nearest point of the top or the bottom edge."""
        ey = self.top if abs(y - self.top) < abs(y - self.bottom) else self.bottom
        return min(max(x, self.left), self.right), ey

    def nearest_edge(self, x: float, y: float) -> tuple[float, float]:
        """``RArea::nearestEdge``: the nearest point of the nearer pair of edges."""
        if min(abs(x - self.left), abs(x - self.right)) < min(
            abs(y - self.top), abs(y - self.bottom)
        ):
            return self.nearest_v_edge(x, y)
        return self.nearest_h_edge(x, y)


def circle_edge(
    cx: float, cy: float, r: float, x: float, y: float
) -> tuple[float, float]:
    """``CArea::nearestEdge``: the point of the circle (cx, cy, r) nearest to (x, y)."""
    dx, dy = x - cx, y - cy
    if dx == 0.0 and dy == 0.0:
        dx, dy = EPS, EPS
    k = r / math.sqrt(dx * dx + dy * dy)
    return cx + dx * k, cy + dy * k


__all__ = ["RArea", "circle_edge"]
