"""Small-sample statistics of match results: Student-t intervals and tests, Holm's
correction for several comparisons. Pure Python (no SciPy).

* :func:`t_cdf` — the Student-t distribution function, from the regularised incomplete
  beta function (continued fraction, Numerical Recipes §6.4); :func:`t_ppf` inverts it
  by bisection.
* :func:`mean_ci_t` — a mean and its ``1 − alpha`` interval ``mean ± t_{1−α/2, n−1}·s/√n``
  (the right interval for a handful of seeds, where ``1.96`` is too narrow).
* :func:`one_sample_t` and :func:`welch_t` — two-sided p-values.
* :func:`holm` — Holm–Bonferroni adjusted p-values (family-wise error ≤ alpha).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np


def _betacf(a: float, b: float, x: float) -> float:
    """Continued fraction of the incomplete beta function (modified Lentz)."""
    tiny, qab, qap, qam = 1e-300, a + b, a + 1.0, a - 1.0
    c, d = 1.0, 1.0 - qab * x / qap
    d = 1.0 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 300):
        m2 = 2 * m
        aa = m * (b - m) * x / ((qam + m2) * (a + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > tiny else tiny)
        c = 1.0 + aa / c if abs(1.0 + aa / c) > tiny else tiny
        h *= d * c
        aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > tiny else tiny)
        c = 1.0 + aa / c if abs(1.0 + aa / c) > tiny else tiny
        delta = d * c
        h *= delta
        if abs(delta - 1.0) < 1e-15:
            break
    return h


def betainc(a: float, b: float, x: float) -> float:
    """The regularised incomplete beta function ``I_x(a, b)``."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    ln = (
        math.lgamma(a + b)
        - math.lgamma(a)
        - math.lgamma(b)
        + a * math.log(x)
        + b * math.log1p(-x)
    )
    front = math.exp(ln)
    if x < (a + 1.0) / (a + b + 2.0):
        return front * _betacf(a, b, x) / a
    return 1.0 - front * _betacf(b, a, 1.0 - x) / b


def t_cdf(t: float, df: float) -> float:
    """P(T ≤ t) for Student's t with ``df`` degrees of freedom."""
    if df <= 0:
        raise ValueError(f"degrees of freedom must be > 0, got {df}")
    if not math.isfinite(t):
        return 0.0 if t < 0 else 1.0
    tail = 0.5 * betainc(df / 2.0, 0.5, df / (df + t * t))
    return 1.0 - tail if t > 0 else tail


def t_ppf(q: float, df: float) -> float:
    """The ``q`` quantile of Student's t with ``df`` degrees of freedom."""
    if not 0.0 < q < 1.0:
        raise ValueError(f"a quantile needs 0 < q < 1, got {q}")
    if q < 0.5:
        return -t_ppf(1.0 - q, df)
    lo, hi = 0.0, 1.0
    while t_cdf(hi, df) < q:
        hi *= 2.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if t_cdf(mid, df) < q:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-12 * max(1.0, hi):
            break
    return 0.5 * (lo + hi)


def mean_ci_t(x: Any, alpha: float = 0.05) -> tuple[float, tuple[float, float]]:
    """Mean of ``x`` and its ``1 − alpha`` t interval; for n < 2 there is none: the
    bounds are NaN (:func:`ci_text` prints ``n/a``), never a zero-width interval."""
    x = np.asarray(x, dtype=np.float64).ravel()
    m = float(x.mean()) if x.size else math.nan
    if x.size < 2:
        return m, (math.nan, math.nan)
    h = t_ppf(1.0 - alpha / 2.0, x.size - 1) * float(x.std(ddof=1)) / math.sqrt(x.size)
    return m, (m - h, m + h)


def ci_text(ci: Sequence[float], spec: str = "+.2f") -> str:
    """``[lo, hi]`` formatted with ``spec``, or ``n/a`` when there is no interval."""
    lo, hi = ci
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return "n/a"
    return f"[{lo:{spec}}, {hi:{spec}}]"


def one_sample_t(x: Any, mu: float = 0.0) -> float:
    """Two-sided p-value of H0: mean(x) = mu (1.0 when it cannot be tested)."""
    x = np.asarray(x, dtype=np.float64).ravel()
    if x.size < 2:
        return 1.0
    s = float(x.std(ddof=1))
    if s == 0.0:
        return 1.0 if float(x.mean()) == mu else 0.0
    t = (float(x.mean()) - mu) / (s / math.sqrt(x.size))
    return 2.0 * t_cdf(-abs(t), x.size - 1)


def welch_t(x: Any, y: Any) -> tuple[float, float, float]:
    """Welch's unequal-variance t test: ``(t, df, two-sided p)`` of mean(x) = mean(y)."""
    x = np.asarray(x, dtype=np.float64).ravel()
    y = np.asarray(y, dtype=np.float64).ravel()
    if x.size < 2 or y.size < 2:
        raise ValueError(
            f"Welch's test needs >= 2 values a side, got {x.size} and {y.size}"
        )
    vx, vy = float(x.var(ddof=1)) / x.size, float(y.var(ddof=1)) / y.size
    if vx + vy == 0.0:
        same = float(x.mean()) == float(y.mean())
        return 0.0, float(x.size + y.size - 2), 1.0 if same else 0.0
    t = (float(x.mean()) - float(y.mean())) / math.sqrt(vx + vy)
    df = (vx + vy) ** 2 / (vx**2 / (x.size - 1) + vy**2 / (y.size - 1))
    return t, df, 2.0 * t_cdf(-abs(t), df)


def holm(p: Sequence[float]) -> list[float]:
    """Holm–Bonferroni adjusted p-values, in the input order."""
    m = len(p)
    order = sorted(range(m), key=lambda i: p[i])
    out, running = [0.0] * m, 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p[i]))
        out[i] = running
    return out


__all__ = [
    "betainc",
    "ci_text",
    "holm",
    "mean_ci_t",
    "one_sample_t",
    "t_cdf",
    "t_ppf",
    "welch_t",
]
