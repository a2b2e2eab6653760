"""Action maps: weights over a polar grid of actions, and the paper's operations on them.

An action map gives every possible action a weight (Riekki et al. 1998, §2). Two kinds:

* **velocity maps** over (direction, speed) of the agent, ``VelocityGrid``;
* **impulse maps** over (direction, magnitude) of the kick given to the ball,
  ``ImpulseGrid``.

Both are in the agent's body frame: direction 0 is the current body direction (so the
"no turn" actions are row 0), directions ``θ_i = wrap(i·360°/D)``. Weights are
``w(t) = exp(−t/τ)`` of a time t in cycles (spec §2.1): positive on Goto maps, negative
on Avoid maps, 0 for "no opinion". The operations (all pure functions of arrays):

* :func:`goto_map` — weights from reach times, propagated upwards to non-reaching cells;
* :func:`avoid_map` — ``−Goto``;
* :func:`mav` — Maximum of Absolute Values (ties: the negative entry);
* :func:`filter_time` — drop cells whose time exceeds a threshold;
* :func:`filter_mask` — multiply by a 0/1 mask;
* :func:`best_action` — the heaviest cell (ties: fewest turns, then lowest speed), with
  the dither guard of spec §1.4.

:func:`reach_times` computes the times of every velocity cell for an object moving along
a predicted path (kernel :func:`agents.kernels.reach_times`);
:func:`reach_times_reference` and :func:`propagate_reference` are the numpy
formulations (spec §2.2 and §3) the tests check the kernels against.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from agents import kernels
from agents.motion import Model, trajectory_table

TAU = 10.0  # cycles: the weight time constant (spec §2.1)
PEN_DIR = 2.0  # cycles per 5° direction bin (spec §3), scaled to the grid's bin width
PEN_SPEED = 2.0  # cycles per 0.1 m/cycle speed bin (spec §3)
DITHER_EPS = 0.02
TIE = 1e-6


# --------------------------------------------------------------------------- grids
@dataclass(frozen=True)
class VelocityGrid:
    """Velocity cells: ``n_dir`` directions × ``n_speed`` speeds ``j·v_max/(n_speed−1)``."""

    n_dir: int = 72
    n_speed: int = 11
    v_max: float = 1.0
    dirs: np.ndarray = field(init=False, repr=False, compare=False)
    values: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.n_dir < 4 or self.n_speed < 2:
            raise ValueError(
                f"a velocity grid needs n_dir >= 4 and n_speed >= 2, got "
                f"{self.n_dir} x {self.n_speed}"
            )
        object.__setattr__(self, "dirs", grid_dirs(self.n_dir))
        object.__setattr__(
            self, "values", np.arange(self.n_speed) * (self.v_max / (self.n_speed - 1))
        )

    kind = "velocity"

    @property
    def shape(self) -> tuple[int, int]:
        return (self.n_dir, self.n_speed)

    @property
    def bin_width(self) -> float:
        return 2.0 * math.pi / self.n_dir

    @property
    def speeds(self) -> np.ndarray:
        return self.values


@dataclass(frozen=True)
class ImpulseGrid:
    """Impulse cells: ``n_dir`` directions × ``n_mag`` magnitudes ``k·m_max/n_mag``
    (k = 1..n_mag) of the ball's velocity change."""

    n_dir: int = 72
    n_mag: int = 18
    m_max: float = 2.7
    dirs: np.ndarray = field(init=False, repr=False, compare=False)
    values: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.n_dir < 4 or self.n_mag < 1:
            raise ValueError(
                f"an impulse grid needs n_dir >= 4 and n_mag >= 1, got "
                f"{self.n_dir} x {self.n_mag}"
            )
        object.__setattr__(self, "dirs", grid_dirs(self.n_dir))
        object.__setattr__(
            self, "values", np.arange(1, self.n_mag + 1) * (self.m_max / self.n_mag)
        )

    kind = "impulse"

    @property
    def shape(self) -> tuple[int, int]:
        return (self.n_dir, self.n_mag)

    @property
    def bin_width(self) -> float:
        return 2.0 * math.pi / self.n_dir

    @property
    def mags(self) -> np.ndarray:
        return self.values


Grid = VelocityGrid | ImpulseGrid


def grid_dirs(n: int) -> np.ndarray:
    """Directions ``wrap(i·2π/n)`` in [−π, π), i = 0..n−1 (radians, body frame)."""
    a = np.arange(n) * (2.0 * math.pi / n)
    return (a + math.pi) % (2.0 * math.pi) - math.pi


# --------------------------------------------------------------------------- the map type
@dataclass
class ActionMap:
    """Weights of one map over its grid, with a name for display."""

    weights: np.ndarray
    grid: Grid
    name: str = ""

    def __post_init__(self) -> None:
        if self.weights.shape != self.grid.shape:
            raise ValueError(
                f"{self.name or 'map'}: weights of shape {self.weights.shape} "
                f"do not fit the grid {self.grid.shape}"
            )

    @property
    def kind(self) -> str:
        return self.grid.kind

    def times(self, tau: float = TAU) -> np.ndarray:
        """Signed times of the cells (+: a target, −: an obstacle; inf: no weight)."""
        return signed_times(self.weights, tau)

    def best(self, dither_eps: float = DITHER_EPS) -> Cell | None:
        """The action of this map (:func:`best_action`)."""
        return best_action(self, dither_eps)

    def renamed(self, name: str) -> ActionMap:
        return ActionMap(self.weights, self.grid, name)


@dataclass(frozen=True)
class Cell:
    """One action of a grid: indices, direction (rad, body frame), speed or magnitude,
    weight."""

    i: int
    j: int
    direction: float
    value: float
    weight: float


# --------------------------------------------------------------------------- weights
def weights_from_times(t: np.ndarray, tau: float = TAU) -> np.ndarray:
    """``exp(−t/τ)``; ``inf`` → 0."""
    return np.exp(-np.asarray(t, dtype=np.float64) / tau)


def signed_times(w: np.ndarray, tau: float = TAU) -> np.ndarray:
    """Inverse of the weight: ``sign(w)·(−τ·ln|w|)``; 0 weights give ``inf``."""
    w = np.asarray(w, dtype=np.float64)
    a = np.abs(w)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = -tau * np.log(a)
        return np.where(a > 0, np.sign(w) * t, np.inf)


def propagate(
    t: np.ndarray, grid: Grid, pen_dir: float = PEN_DIR, pen_speed: float = PEN_SPEED
) -> np.ndarray:
    """Propagated times (spec §3): non-reaching cells get the best reaching cell's time
    plus ``pen_dir`` per 5° of direction and ``pen_speed`` per 0.1 m/cycle of speed;
    reaching cells keep theirs. The penalties are per the *spec's* bin sizes and are
    rescaled to this grid's bins."""
    pd, ps = bin_penalties(grid, pen_dir, pen_speed)
    out = np.empty_like(t, dtype=np.float64)
    kernels.propagate_times(np.ascontiguousarray(t, dtype=np.float64), pd, ps, out)
    return out


def bin_penalties(grid: Grid, pen_dir: float, pen_speed: float) -> tuple[float, float]:
    """Per-bin penalties of a grid from penalties per 5° and per 0.1 (speed units)."""
    pd = pen_dir * (360.0 / grid.n_dir) / 5.0
    step = grid.values[1] - grid.values[0] if len(grid.values) > 1 else 0.1
    ps = pen_speed * step / 0.1
    return pd, ps


def propagate_reference(t: np.ndarray, pd: float, ps: float) -> np.ndarray:
    """Brute force of the propagation: ``min_r t_r + pd·dθ + ps·dv`` over reaching r."""
    t = np.asarray(t, dtype=np.float64)
    D, S = t.shape
    reach = np.isfinite(t)
    if not reach.any():
        return t.copy()
    ri, rj = np.nonzero(reach)
    i = np.arange(D)[:, None, None]
    j = np.arange(S)[None, :, None]
    di = np.abs(i - ri[None, None, :])
    di = np.minimum(di, D - di)
    cost = t[ri, rj][None, None, :] + pd * di + ps * np.abs(j - rj[None, None, :])
    out = cost.min(axis=-1)
    return np.where(reach, t, out)


def goto_map(
    t: np.ndarray,
    grid: Grid,
    name: str = "Goto",
    *,
    propagated: bool = True,
    tau: float = TAU,
    pen_dir: float = PEN_DIR,
    pen_speed: float = PEN_SPEED,
) -> ActionMap:
    """A Goto map from reach times (``inf`` = does not reach): ``exp(−t/τ)`` on reaching
    cells and, if ``propagated``, upward-propagated weights elsewhere."""
    tt = propagate(t, grid, pen_dir, pen_speed) if propagated else np.asarray(t, float)
    return ActionMap(weights_from_times(tt, tau), grid, name)


def avoid_map(goto: ActionMap, name: str | None = None) -> ActionMap:
    """The Avoid map of a Goto map: its negation [paper]."""
    return ActionMap(
        -goto.weights, goto.grid, name or goto.name.replace("Goto", "Avoid")
    )


def dont_map(kick: ActionMap, name: str | None = None) -> ActionMap:
    """The DontKick map of a Kick map: its negation [paper]."""
    return ActionMap(-kick.weights, kick.grid, name or "Dont" + kick.name)


def mav(*maps: ActionMap, name: str = "MAV") -> ActionMap:
    """Maximum of Absolute Values: per cell the weight of largest magnitude; on a tie the
    negative one wins [paper; tie rule: design, safety]."""
    if not maps:
        raise ValueError("mav() needs at least one map")
    grid = maps[0].grid
    for m in maps[1:]:
        if m.grid.shape != grid.shape:
            raise ValueError(
                f"mav(): maps of different grids {grid.shape} and {m.grid.shape}"
            )
    if len(maps) == 1:
        return ActionMap(maps[0].weights.copy(), grid, name)
    ws = [m.weights for m in maps]
    if len(ws) <= 3 and all(
        type(w) is np.ndarray
        and w.dtype == np.float64
        and w.flags.c_contiguous
        and w.shape == ws[0].shape
        for w in ws
    ):
        out = np.empty(ws[0].shape)
        kernels.mav3(ws[0], ws[1], ws[-1] if len(ws) == 3 else ws[1], out.reshape(-1))
        return ActionMap(out, grid, name)
    return ActionMap(mav_weights(np.stack(ws)), grid, name)


def mav_weights(w: np.ndarray) -> np.ndarray:
    """MAV over the leading axis of a stack of weights (ties → the negative entry)."""
    if w.shape[0] == 1:
        return w[0].copy()
    a = np.abs(w)
    top = a.max(axis=0)
    neg = np.where(w < 0, a, -1.0).max(axis=0)
    pos = np.where(w > 0, a, -1.0).max(axis=0)
    return np.where(neg >= top, -top, np.where(pos >= top, top, 0.0)) * (top > 0)


def filter_time(
    m: ActionMap, horizon: float, tau: float = TAU, name: str | None = None
) -> ActionMap:
    """Keep only the cells whose time is ≤ ``horizon`` cycles (|w| ≥ exp(−T/τ)) [paper]."""
    lim = math.exp(-horizon / tau) * (1.0 - 1e-12)
    w = np.where(np.abs(m.weights) >= lim, m.weights, 0.0)
    return ActionMap(w, m.grid, name or f"filter({m.name}, {horizon:g})")


def filter_mask(m: ActionMap, mask: np.ndarray, name: str | None = None) -> ActionMap:
    """Multiply by a 0/1 mask [paper]."""
    return ActionMap(m.weights * mask, m.grid, name or f"filter({m.name}, mask)")


def best_action(
    m: ActionMap | np.ndarray, dither_eps: float = DITHER_EPS, grid: Grid | None = None
) -> Cell | None:
    """The heaviest cell, or ``None`` if no weight is positive (spec §1.4).

    Ties (within 1e-6) go to the smallest |direction|, then the smallest speed or
    magnitude. Dither guard: if the best cell needs a turn but a direction-0 cell has a
    weight ≥ (1 − ε)·best, that cell is taken.
    """
    if isinstance(m, ActionMap):
        w, grid = m.weights, m.grid
    else:
        w = np.asarray(m)
        if grid is None:
            raise ValueError("best_action() of a bare array needs its grid")
    i, j = kernels.best_cell(
        np.ascontiguousarray(w, dtype=np.float64), grid.dirs, float(dither_eps), TIE
    )
    if i < 0:
        return None
    return Cell(
        int(i), int(j), float(grid.dirs[i]), float(grid.values[j]), float(w[i, j])
    )


# --------------------------------------------------------------------------- reach times
def reach_times(
    p: np.ndarray,
    u: np.ndarray,
    body: float,
    grid: VelocityGrid,
    path: np.ndarray,
    radius: float,
    model: Model,
    effort: float | None = None,
    bin_tolerance: bool = True,
) -> np.ndarray:
    """Time (cycles) at which each velocity cell first reaches an object, ``(D, S)``.

    Args:
        p, u, body: the agent's position, velocity and body angle.
        grid: the velocity grid.
        path: (T+1, 2) predicted object positions, ``path[0]`` now; T is the horizon.
        radius: reach radius.
        model: server model; effort: the agent's effort (default effort_max).
        bin_tolerance: widen the radius by tan(bin/2)·distance (spec §1.6.4).
    """
    eff = model.effort_max if effort is None else effort
    a_max = min(float(model.accel(eff)), model.player_accel_max)
    tanhalf = math.tan(grid.bin_width / 2.0) if bin_tolerance else 0.0
    out = np.empty(grid.shape)
    kernels.reach_times(
        float(p[0]),
        float(p[1]),
        float(u[0]),
        float(u[1]),
        float(body),
        grid.dirs,
        grid.speeds,
        a_max,
        model.player_decay,
        math.radians(model.maxmoment),
        model.inertia_moment,
        np.ascontiguousarray(path, dtype=np.float64),
        float(radius),
        tanhalf,
        out,
    )
    return out


def reach_times_reference(
    p: np.ndarray,
    u: np.ndarray,
    body: float,
    grid: VelocityGrid,
    path: np.ndarray,
    radius: float,
    model: Model,
    effort: float | None = None,
    bin_tolerance: bool = True,
) -> np.ndarray:
    """The numpy formulation (spec §2.2, with the segment test of §1.6.4): the exact
    trajectory table broadcast against the object path; first entry time per cell."""
    T = path.shape[0] - 1
    P = trajectory_table(
        p, u, body, grid.dirs, grid.speeds, T, model, effort
    )  # D,S,T+1,2
    rel = P - path[None, None]  # agent − object
    dist0 = np.linalg.norm(path[0] - p)
    if dist0 <= radius:
        return np.zeros(grid.shape)
    tanhalf = math.tan(grid.bin_width / 2.0) if bin_tolerance else 0.0
    R0 = rel[:, :, :-1]
    R1 = rel[:, :, 1:]
    dR = R1 - R0
    gd = np.linalg.norm(path[1:] - p, axis=-1)  # (T,)
    tol = radius + tanhalf * gd
    a = (dR * dR).sum(-1)
    b = (R0 * dR).sum(-1)
    c = (R0 * R0).sum(-1) - tol**2
    disc = b * b - a * c
    with np.errstate(invalid="ignore", divide="ignore"):
        s = (-b - np.sqrt(np.maximum(disc, 0.0))) / a
    inside = c <= 0
    hit = inside | ((a > 0) & (b < 0) & (disc >= 0) & (s <= 1.0))
    sigma = np.where(inside, 0.0, s)
    t_idx = np.arange(T)[None, None, :]
    times = np.where(hit, t_idx + sigma, np.inf)
    return times.min(axis=-1)


__all__ = [
    "DITHER_EPS",
    "PEN_DIR",
    "PEN_SPEED",
    "TAU",
    "ActionMap",
    "Cell",
    "Grid",
    "ImpulseGrid",
    "VelocityGrid",
    "avoid_map",
    "best_action",
    "bin_penalties",
    "dont_map",
    "filter_mask",
    "filter_time",
    "goto_map",
    "grid_dirs",
    "mav",
    "mav_weights",
    "propagate",
    "propagate_reference",
    "reach_times",
    "reach_times_reference",
    "signed_times",
    "weights_from_times",
]
