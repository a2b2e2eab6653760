"""A match in the browser: one self-contained HTML file that plays it on a canvas.

:func:`write_html` fills ``soccer_env/data/viewer.html`` with the match data as JSON (no
server, no network: the page's JavaScript and the data are inline). The page plays the
match with play/pause, a scrub bar, a speed choice, the team names and colours (those of
:mod:`soccer_env.render`), score, clock and play mode, the ball's trail and, when the data
carry one, an overlay of one player's chosen task and its action map for the cycle.

Sources:

* a :class:`~soccer_env.replay.ReplayLog` (``soccer replay FILE.rcg --html OUT.html``);
* frames captured during a match with :class:`FrameRecorder` (``soccer rollout --html``),
  optionally with one overlay entry per frame (:func:`overlay_entry`, written by the
  caller that knows the decisions, e.g. ``agents.cli`` for ``action_map`` teams).

Data layout (``window.viewer`` in the page reads it)::

    {"title", "teams": [l, r], "colors", "goalie_colors", "fps", "goal_width",
     "modes": [play mode names], "slots": [[side, unum, goalie], ...],
     "frames": [{"t": time, "m": mode index, "s": [l, r], "b": [x, y],
                 "p": [[x, y, body_deg] | null per slot]}],
     "overlay": null | {"agent", "grids": {key: {"dirs": [deg], "values": [...]}},
                        "frames": [null | {"task", "sub", "kind", "name", "grid",
                                           "w": base64 int8 weights (dir-major),
                                           "cell": [i, j] | null, "x", "y", "body"}]}}

Positions are rounded to 1 cm and body angles to 0.1°; weights to 1/127 of the map's
largest absolute weight.
"""

from __future__ import annotations

import base64
import json
import math
from collections.abc import Mapping, Sequence
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from soccer_env.commands import PLAY_MODES
from soccer_env.simulator import LEFT, Simulator

_MODE_INDEX = {m: i for i, m in enumerate(PLAY_MODES)}


def _hex(rgb: Sequence[int]) -> str:
    return "#%02x%02x%02x" % tuple(int(c) for c in rgb)


def _colours() -> tuple[list[str], list[str]]:
    from soccer_env import render

    return (
        [_hex(render.LEFT_COLOUR), _hex(render.RIGHT_COLOUR)],
        [_hex(render.LEFT_GOALIE_COLOUR), _hex(render.RIGHT_GOALIE_COLOUR)],
    )


class FrameRecorder:
    """Collects viewer frames from a simulator, one :meth:`capture` per cycle.

    Args:
        sim: the match (its roster fixes the slots).
        team_names: shown names (default ``sim.team_names``).
    """

    def __init__(
        self, sim: Simulator, team_names: tuple[str, str] | None = None
    ) -> None:
        self.team_names = tuple(team_names or sim.team_names)
        self.slots = [
            ["l" if s == LEFT else "r", int(u), bool(g)]
            for s, u, g in zip(sim.side, sim.unum, sim.goalie, strict=True)
        ]
        self.goal_width = float(sim.params.goal_width)
        self.frames: list[dict[str, Any]] = []

    def capture(self, sim: Simulator, score: tuple[int, int]) -> int:
        """Append the current state; returns its frame index."""
        p = np.round(sim.pos[1:], 2).tolist()
        b = np.round(np.degrees(sim.body_c), 1).tolist()
        self.frames.append(
            {
                "t": int(sim.time),
                "m": _MODE_INDEX[sim.play_mode],
                "s": [int(score[0]), int(score[1])],
                "b": np.round(sim.pos[0], 2).tolist(),
                "p": [[x, y, a] for (x, y), a in zip(p, b, strict=True)],
            }
        )
        return len(self.frames) - 1


def frames_from_log(log: Any) -> tuple[list[list], list[dict[str, Any]]]:
    """Slots and frames of a :class:`~soccer_env.replay.ReplayLog` (players the log never
    enables are left out; disabled ones are ``null`` in that frame)."""
    keys: dict[tuple[str, int], bool] = {}
    for f in log.frames:
        for key, pl in f.players.items():
            if pl.enabled:
                keys[key] = keys.get(key, False) or pl.goalie
    order = sorted(keys, key=lambda k: (k[0] != "l", k[1]))
    slots = [[s, u, keys[(s, u)]] for s, u in order]
    frames = []
    for f in log.frames:
        ps = []
        for key in order:
            pl = f.players.get(key)
            ps.append(
                None
                if pl is None or not pl.enabled
                else [round(pl.pos[0], 2), round(pl.pos[1], 2), round(pl.body, 1)]
            )
        frames.append(
            {
                "t": f.time,
                "m": _MODE_INDEX.get(f.mode, 0),
                "s": list(f.score),
                "b": [round(f.ball[0], 2), round(f.ball[1], 2)],
                "p": ps,
            }
        )
    return slots, frames


def overlay_entry(
    grids: dict[str, dict[str, list[float]]],
    *,
    task: str,
    subtask: str | None = None,
    weights: np.ndarray | None = None,
    dirs: np.ndarray | None = None,
    values: np.ndarray | None = None,
    kind: str | None = None,
    name: str = "",
    cell: tuple[int, int] | None = None,
    x: float = 0.0,
    y: float = 0.0,
    body: float = 0.0,
) -> dict[str, Any]:
    """One cycle's overlay: a task and, optionally, a polar map around the player.

    Args:
        grids: the overlay's shared grid table (filled here on first use of a grid).
        task, subtask: the chosen task.
        weights: (n_dir, n_value) weights of the map; ``dirs`` (radians, relative to the
            body) and ``values`` (speed or impulse magnitude) describe its grid.
        kind: ``"velocity"`` or ``"impulse"``.
        cell: the chosen (direction, value) indices.
        x, y, body: the player's position and global body angle (degrees) at the decision.
    """
    out: dict[str, Any] = {
        "task": task,
        "sub": subtask,
        "x": round(float(x), 2),
        "y": round(float(y), 2),
        "body": round(float(body), 2),
    }
    if weights is None:
        return out
    w = np.asarray(weights, dtype=np.float64)
    if dirs is None or values is None or w.shape != (len(dirs), len(values)):
        raise ValueError(f"overlay map of shape {w.shape} does not fit its grid")
    key = f"{kind}{w.shape[0]}x{w.shape[1]}"
    if key not in grids:
        grids[key] = {
            "dirs": np.round(np.degrees(dirs), 3).tolist(),
            "values": np.round(np.asarray(values, dtype=np.float64), 4).tolist(),
        }
    top = float(np.max(np.abs(w))) if w.size else 0.0
    q = (
        np.zeros(w.shape, dtype=np.int8)
        if top <= 0 or not math.isfinite(top)
        else np.clip(np.rint(w / top * 127), -127, 127).astype(np.int8)
    )
    out.update(
        kind=kind,
        name=name,
        grid=key,
        w=base64.b64encode(q.tobytes()).decode("ascii"),
        cell=list(cell) if cell is not None else None,
    )
    return out


def match_data(
    slots: list[list],
    frames: list[dict[str, Any]],
    *,
    team_names: tuple[str, str],
    title: str = "",
    goal_width: float = 14.02,
    overlay: Mapping[str, Any] | None = None,
    fps: int = 10,
) -> dict[str, Any]:
    """The page's data object (module docs)."""
    if not frames:
        raise ValueError("no frames to show")
    if overlay is not None and len(overlay["frames"]) != len(frames):
        raise ValueError(
            f"overlay has {len(overlay['frames'])} entries for {len(frames)} frames"
        )
    colours, goalie_colours = _colours()
    return {
        "title": title or f"{team_names[0]} vs {team_names[1]}",
        "teams": list(team_names),
        "colors": colours,
        "goalie_colors": goalie_colours,
        "fps": int(fps),
        "goal_width": float(goal_width),
        "modes": list(PLAY_MODES),
        "slots": slots,
        "frames": frames,
        "overlay": dict(overlay) if overlay is not None else None,
    }


def render_html(data: Mapping[str, Any]) -> str:
    """The page with ``data`` inline."""
    template = (
        resources.files("soccer_env")
        .joinpath("data/viewer.html")
        .read_text(encoding="utf-8")
    )
    blob = json.dumps(data, separators=(",", ":"), allow_nan=False)
    blob = blob.replace("</", "<\\/")  # never close the script element early
    title = str(data["title"]).replace("&", "&amp;").replace("<", "&lt;")
    return template.replace("__TITLE__", title).replace("__MATCH_DATA__", blob)


def write_html(
    path: str | Path,
    source: Any,
    *,
    team_names: tuple[str, str] | None = None,
    title: str = "",
    overlay: Mapping[str, Any] | None = None,
    overwrite: bool = True,
) -> Path:
    """Write the viewer page of ``source`` (a ReplayLog or a :class:`FrameRecorder`).

    Returns:
        The path written.
    """
    path = Path(path)
    if path.exists() and not overwrite:
        raise ValueError(f"{path} exists; choose another name or delete it first")
    if isinstance(source, FrameRecorder):
        slots, frames = source.slots, source.frames
        names = team_names or source.team_names
        goal_width = source.goal_width
    else:
        slots, frames = frames_from_log(source)
        names = team_names or tuple(source.team_names)
        goal_width = float(source.server_param.get("goal_width", 14.02))
        title = title or f"{names[0]} vs {names[1]} ({source.path.name})"
    data = match_data(
        slots,
        frames,
        team_names=(names[0], names[1]),
        title=title,
        goal_width=goal_width,
        overlay=overlay,
    )
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(render_html(data), encoding="utf-8")
    return path


__all__ = [
    "FrameRecorder",
    "frames_from_log",
    "match_data",
    "overlay_entry",
    "render_html",
    "write_html",
]
