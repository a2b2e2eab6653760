"""Pictures of action maps: polar heat maps beside a drawing of the situation.

Needs matplotlib (``pip install matplotlib``; imported lazily, so the rest of ``agents``
does not). A map is drawn in the player's body frame, direction 0 (straight ahead)
pointing up, positive directions clockwise (as on the rendered pitch, whose +y points
down, a positive angle is to the player's right), the radius
the speed (velocity maps) or the impulse magnitude (impulse maps). Colours: red for
positive weights (targets), blue for negative (obstacles), white for 0; masks black
where 0 (forbidden) and light grey where 1.
The star marks the heaviest cell.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from agents.maps import ActionMap, best_action
from soccer_env.params import HALF_LENGTH, HALF_WIDTH
from agents.world import World


def _mpl() -> Any:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:  # pragma: no cover - depends on the installation
        raise ImportError(
            "drawing maps needs the 'maps' extra (matplotlib): "
            "pip install 'soccer-env[maps]'"
        ) from e
    return plt


def draw_map(
    ax: Any,
    m: ActionMap,
    *,
    mask: bool | None = None,
    title: str | None = None,
    show_best: bool = True,
) -> Any:
    """Draw one map on a polar ``ax``; returns the mesh."""
    g = m.grid
    half = g.bin_width / 2.0
    order = np.argsort(g.dirs)
    th = g.dirs[order]
    th_edges = np.concatenate([th - half, [th[-1] + half]])
    vals = g.values
    step = vals[1] - vals[0] if len(vals) > 1 else 1.0
    r_edges = np.concatenate([vals - step / 2.0, [vals[-1] + step / 2.0]])
    r_edges = np.maximum(r_edges, 0.0)
    w = m.weights[order]
    is_mask = (
        mask
        if mask is not None
        else bool(
            np.isin(m.weights, (0.0, 1.0)).all()
            and m.name in ("ForbiddenSector", "Feasible", "Stamina")
        )
    )
    if is_mask:
        mesh = ax.pcolormesh(
            th_edges,
            r_edges,
            w.T,
            cmap="Greys_r",
            vmin=-0.25,
            vmax=1.15,
            shading="flat",
        )  # 0: black, 1: light grey
    else:
        lim = max(float(np.abs(w).max()), 1e-9)
        mesh = ax.pcolormesh(
            th_edges, r_edges, w.T, cmap="RdBu_r", vmin=-lim, vmax=lim, shading="flat"
        )
    ax.set_theta_zero_location("N")
    ax.set_theta_direction(
        -1
    )  # +θ turns towards +y: the player's right on the pitch view
    ax.set_ylim(0, r_edges[-1])
    ax.set_yticks(vals[:: max(1, len(vals) // 4)])
    ax.tick_params(labelsize=6)
    ax.set_xticks(np.radians([0, 45, 90, 135, 180, 225, 270, 315]))
    ax.set_xticklabels(["0", "45", "90", "135", "180", "-135", "-90", "-45"])
    if show_best and not is_mask:
        cell = best_action(m)
        if cell is not None:
            ax.plot(
                [cell.direction],
                [cell.value],
                marker="*",
                color="gold",
                markersize=12,
                markeredgecolor="black",
            )
    ax.set_title(title or m.name, fontsize=9)
    return mesh


def draw_situation(
    ax: Any,
    w: World,
    k: int,
    *,
    marks: dict[str, np.ndarray] | None = None,
    window: float | None = None,
    horizon: int = 40,
) -> None:
    """Draw the pitch around player ``k`` (team frame): players, ball, predictions."""
    p = w.us_pos[k]
    ax.set_facecolor("#3a7d3a")
    ax.plot(
        [-HALF_LENGTH, HALF_LENGTH, HALF_LENGTH, -HALF_LENGTH, -HALF_LENGTH],
        [-HALF_WIDTH, -HALF_WIDTH, HALF_WIDTH, HALF_WIDTH, -HALF_WIDTH],
        "w-",
        lw=1,
    )
    ax.plot([0, 0], [-HALF_WIDTH, HALF_WIDTH], "w-", lw=0.6)
    gw = w.model.goal_half_width
    for x in (-HALF_LENGTH, HALF_LENGTH):
        ax.plot([x, x], [-gw, gw], color="yellow", lw=3)
    path = w.ball_path(horizon)
    ax.plot(path[:, 0], path[:, 1], ":", color="white", lw=1)
    for pos, vel, body, colour in (
        (w.us_pos, w.us_vel, w.us_body, "#1f5fd6"),
        (w.them_pos, w.them_vel, w.them_body, "#d62f1f"),
    ):
        for q in range(len(pos)):
            ax.add_patch(_circle(pos[q], w.model.player_size, colour))
            e = np.array([math.cos(body[q]), math.sin(body[q])])
            ax.plot(
                [pos[q, 0], pos[q, 0] + 1.2 * e[0]],
                [pos[q, 1], pos[q, 1] + 1.2 * e[1]],
                "k-",
                lw=1,
            )
            if np.hypot(*vel[q]) > 1e-3:
                ax.annotate(
                    "",
                    pos[q] + vel[q] / w.model.player_decay * 3,
                    pos[q],
                    arrowprops={"arrowstyle": "->", "color": colour},
                )
    ax.add_patch(_circle(p, w.model.kickable_area, "none", edge="white"))
    span = window if window is not None else 20.0
    ax.add_patch(
        _circle(w.ball, max(w.model.ball_size, span / 60.0), "white", edge="black")
    )
    if np.hypot(*w.ball_vel) > 1e-3:
        ax.annotate(
            "",
            w.ball + w.ball_vel * 4,
            w.ball,
            arrowprops={"arrowstyle": "->", "color": "white"},
        )
    for label, xy in (marks or {}).items():
        ax.plot([xy[0]], [xy[1]], "x", color="yellow", markersize=8)
        ax.annotate(
            label,
            xy,
            color="yellow",
            fontsize=7,
            xytext=(3, 3),
            textcoords="offset points",
        )
    if window is None:
        pts = np.vstack(
            [w.ball[None], p[None]] + [v[None] for v in (marks or {}).values()]
        )
        span = float(np.abs(pts - p).max()) + 6.0
        window = max(span, 10.0)
    ax.set_xlim(p[0] - window, p[0] + window)
    ax.set_ylim(p[1] - window, p[1] + window)
    ax.set_aspect("equal")
    ax.invert_yaxis()  # the server's +y is down, as on the rendered pitch
    ax.set_title(
        f"{w.agents[k] or k}: team frame (attacking +x), mode {w.mode}", fontsize=8
    )
    ax.tick_params(labelsize=6)


def _circle(xy: np.ndarray, r: float, colour: str, edge: str = "black") -> Any:
    from matplotlib.patches import Circle

    return Circle(
        (float(xy[0]), float(xy[1])), r, facecolor=colour, edgecolor=edge, lw=0.8
    )


def map_figure(
    w: World,
    k: int,
    maps: list[ActionMap],
    *,
    marks: dict | None = None,
    title: str | None = None,
    window: float | None = None,
) -> Any:
    """A figure: the situation on the left, the maps (polar) on the right."""
    plt = _mpl()
    n = len(maps)
    fig = plt.figure(figsize=(4.2 + 3.4 * n, 4.2))
    ax = fig.add_subplot(1, n + 1, 1)
    draw_situation(ax, w, k, marks=marks, window=window)
    for i, m in enumerate(maps):
        pax = fig.add_subplot(1, n + 1, i + 2, projection="polar")
        mesh = draw_map(pax, m)
        fig.colorbar(mesh, ax=pax, shrink=0.6, pad=0.12)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def grid_figure(
    w: World, k: int, maps: list[ActionMap], *, marks: dict | None = None, cols: int = 5
) -> Any:
    """An overview: the situation and many maps in a grid."""
    plt = _mpl()
    n = len(maps) + 1
    rows = math.ceil(n / cols)
    fig = plt.figure(figsize=(3.1 * cols, 3.1 * rows))
    ax = fig.add_subplot(rows, cols, 1)
    draw_situation(ax, w, k, marks=marks)
    for i, m in enumerate(maps):
        pax = fig.add_subplot(rows, cols, i + 2, projection="polar")
        draw_map(pax, m)
    fig.tight_layout()
    return fig


def save(fig: Any, path: str | Path, dpi: int = 110) -> Path:
    plt = _mpl()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


__all__ = ["draw_map", "draw_situation", "grid_figure", "map_figure", "save"]
