"""Angle and length helpers in rcssserver's arithmetic (``Deg2Rad``, ``PVector::r()``).

The server computes lengths as ``sqrt(x*x + y*y)`` (not ``hypot``) and converts degrees
as ``a * M_PI / 180``; using the same expressions keeps replays exact to the last digit.
"""

from __future__ import annotations

import math

import numpy as np

PI = math.pi


def deg2rad(a: float | np.ndarray) -> float | np.ndarray:
    """``Deg2Rad``: a·π/180 (the server's operand order)."""
    return a * PI / 180.0


def rad2deg(a: float | np.ndarray) -> float | np.ndarray:
    """``Rad2Deg``: a·180/π."""
    return a * 180.0 / PI


def norms(v: np.ndarray) -> np.ndarray:
    """Row-wise ``PVector::r()`` of an (n, 2) array."""
    return np.sqrt(v[..., 0] * v[..., 0] + v[..., 1] * v[..., 1])
