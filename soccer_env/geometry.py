"""Small vector helpers that reproduce rcssserver's floating-point arithmetic.

rcssserver computes ``PVector::r()`` as ``sqrt(x*x + y*y)`` (not ``hypot``), ``th()`` as
``atan2(y, x)`` and normalises angles with ``normalize_angle`` (``src/utility.h``). Using
the same expressions keeps replays of the server's recordings exact to the last digit.
"""

from __future__ import annotations

import math

import numpy as np

PI = math.pi
TWO_PI = 2.0 * math.pi


def deg2rad(a: float | np.ndarray) -> float | np.ndarray:
    """``Deg2Rad``: a·π/180 (the server's operand order)."""
    return a * PI / 180.0


def rad2deg(a: float | np.ndarray) -> float | np.ndarray:
    """``Rad2Deg``: a·180/π."""
    return a * 180.0 / PI


def normalize_angle(a: float) -> float:
    """Map an angle in radians to [−π, π] as ``normalize_angle`` does."""
    if abs(a) > TWO_PI:
        a = math.fmod(a, TWO_PI)
    if a < -PI:
        a += TWO_PI
    if a > PI:
        a -= TWO_PI
    return a


def normalize_angles(a: np.ndarray) -> np.ndarray:
    """Vectorised :func:`normalize_angle`."""
    big = np.abs(a) > PI
    if not np.count_nonzero(big):
        return a
    a = np.where(np.abs(a) > TWO_PI, np.fmod(a, TWO_PI), a)
    a = np.where(a < -PI, a + TWO_PI, a)
    return np.where(a > PI, a - TWO_PI, a)


def norm(x: float, y: float) -> float:
    """``PVector::r()``."""
    return math.sqrt(x * x + y * y)


def norms(v: np.ndarray) -> np.ndarray:
    """Row-wise ``PVector::r()`` of an (n, 2) array."""
    return np.sqrt(v[..., 0] * v[..., 0] + v[..., 1] * v[..., 1])


def polar(r: float | np.ndarray, th: float | np.ndarray) -> np.ndarray:
    """``PVector::fromPolar``: (r·cos th, r·sin th), stacked on the last axis."""
    return np.stack((r * np.cos(th), r * np.sin(th)), axis=-1)
