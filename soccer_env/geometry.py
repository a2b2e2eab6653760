"""Angle and length helpers in rcssserver's arithmetic (``Deg2Rad``, ``PVector::r()``).

The server computes lengths as ``sqrt(x*x + y*y)`` (not ``hypot``) and converts degrees
with precomputed factors, ``a * DEG2RAD`` and ``a * RAD2DEG`` (``src/utility.h``:
``DEG2RAD = M_PI / 180.0``). ``a * M_PI / 180`` differs from that in the last bit for
about one integer angle in four, enough to decide last-bit tests such as the kick-off
circle's edge. Using the same expressions keeps replays exact to the last digit.
"""

from __future__ import annotations

import math

import numpy as np

PI = math.pi
TWO_PI = 2.0 * PI
DEG2RAD = PI / 180.0  # utility.h: const double DEG2RAD = (M_PI/180.0)
RAD2DEG = 180.0 / PI  # utility.h: const double RAD2DEG = (180.0/M_PI)


def deg2rad(a: float | np.ndarray) -> float | np.ndarray:
    """``Deg2Rad``: ``a * DEG2RAD`` (the server's precomputed factor, not a·π/180)."""
    return a * DEG2RAD


def rad2deg(a: float | np.ndarray) -> float | np.ndarray:
    """``Rad2Deg``: ``a * RAD2DEG``."""
    return a * RAD2DEG


def norms(v: np.ndarray) -> np.ndarray:
    """Row-wise ``PVector::r()`` of an (n, 2) array."""
    return np.sqrt(v[..., 0] * v[..., 0] + v[..., 1] * v[..., 1])
