"""Scenarios: named configurations in ``configs/scenarios/*.toml``, and start placement.

A scenario is a TOML file in the layout of :mod:`soccer_env.config` (tables ``[env]``,
``[server]``, ``[rewards]``, ``[start]``); ``parallel_env("3v3")`` loads
``configs/scenarios/3v3.toml``, and a path to any such file works too.
:func:`list_scenarios` names the shipped ones; each file's header documents its team
sizes, start state and episode end.

:func:`place` puts a match in its start state: players at their spots (the scenario's, or
:func:`formation` for the team size), the ball, and the play mode. Spots are given in each
team's own frame (attacking +x) and turned for the right team.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from soccer_env.params import HALF_LENGTH

if TYPE_CHECKING:  # pragma: no cover
    from soccer_env.config import EnvConfig
    from soccer_env.simulator import Simulator

# an installed wheel holds configs/ as soccer_env/configs; a checkout has it at its root
_PACKAGED = Path(__file__).resolve().parent / "configs"
CONFIG_DIR = (
    _PACKAGED
    if _PACKAGED.is_dir()
    else Path(__file__).resolve().parent.parent / "configs"
)
SCENARIO_DIR = CONFIG_DIR / "scenarios"
KICK_OFF_SPOT = (
    -0.6,
    0.0,
)  # the kick-off taker, own frame: the ball is kickable from here
GOALIE_SPOT = (-HALF_LENGTH + 2.5, 0.0)

# Field players' spots, own frame (attacking +x), own half, outside the centre circle;
# FIELD_SPOTS[k] is the formation of k field players (the last one takes kick-offs).
FIELD_SPOTS: dict[int, tuple[tuple[float, float], ...]] = {
    0: (),
    1: ((-12.0, 0.0),),
    2: ((-25.0, -6.0), (-12.0, 6.0)),
    3: ((-30.0, 0.0), (-15.0, -12.0), (-12.0, 10.0)),
    4: ((-32.0, -8.0), (-32.0, 8.0), (-15.0, -12.0), (-12.0, 10.0)),
    5: ((-35.0, -10.0), (-35.0, 10.0), (-22.0, 0.0), (-13.0, -14.0), (-11.0, 12.0)),
    6: ((-35.0, -12.0), (-37.0, 0.0), (-35.0, 12.0), (-20.0, -10.0), (-20.0, 10.0),
        (-10.0, 0.0)),
    7: ((-36.0, -15.0), (-37.0, -5.0), (-37.0, 5.0), (-36.0, 15.0), (-20.0, -10.0),
        (-20.0, 10.0), (-10.0, 0.0)),
    8: ((-36.0, -15.0), (-37.0, -5.0), (-37.0, 5.0), (-36.0, 15.0), (-22.0, -8.0),
        (-22.0, 8.0), (-12.0, -6.0), (-10.0, 6.0)),
    9: ((-36.0, -15.0), (-37.0, -5.0), (-37.0, 5.0), (-36.0, 15.0), (-22.0, -12.0),
        (-23.0, 0.0), (-22.0, 12.0), (-12.0, -6.0), (-10.0, 6.0)),
    10: ((-36.0, -20.0), (-37.0, -7.0), (-37.0, 7.0), (-36.0, 20.0), (-22.0, -20.0),
         (-23.0, -7.0), (-23.0, 7.0), (-22.0, 20.0), (-12.0, -5.0), (-10.0, 5.0)),
    11: ((-46.0, 0.0), (-36.0, -20.0), (-37.0, -7.0), (-37.0, 7.0), (-36.0, 20.0),
         (-22.0, -20.0), (-23.0, -7.0), (-23.0, 7.0), (-22.0, 20.0), (-12.0, -5.0),
         (-10.0, 5.0)),
}  # fmt: skip


def list_scenarios() -> list[str]:
    """Names of the scenarios in ``configs/scenarios``."""
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.toml"))


def scenario_path(scenario: str | Path) -> Path:
    """The file of a scenario name, or ``scenario`` itself if it is a TOML path.

    Raises:
        ValueError: no such scenario (the message lists the known ones).
    """
    if not isinstance(scenario, (str, Path)):
        raise ValueError(f"scenario must be a name or a path, got {scenario!r}")
    path = Path(scenario)
    if path.suffix == ".toml":
        if not path.is_file():
            raise ValueError(f"scenario file {str(scenario)!r} does not exist")
        return path
    candidate = SCENARIO_DIR / f"{scenario}.toml"
    if isinstance(scenario, str) and "/" not in scenario and candidate.is_file():
        return candidate
    raise ValueError(f"unknown scenario {str(scenario)!r}; known: {list_scenarios()}")


def formation(n: int, goalie: bool, kick_off: bool) -> np.ndarray:
    """Default spots ``(x, y, body_deg)`` of a team of ``n``, own frame.

    The goalie (uniform 1, if any) stands in front of his goal; field players spread over
    the own half outside the centre circle. With ``kick_off`` the last field player
    stands at the ball to take the kick-off (a lone goalie stays in his goal).
    """
    if not 0 <= n <= 11:
        raise ValueError(f"a team has 0..11 players, got {n!r}")
    keeper = 1 if goalie and n else 0
    spots = [GOALIE_SPOT] * keeper + list(FIELD_SPOTS[n - keeper])
    if kick_off and n > keeper:
        spots[-1] = KICK_OFF_SPOT
    return np.array([(x, y, 0.0) for x, y in spots], dtype=np.float64).reshape(n, 3)


def team_spots(cfg: EnvConfig, side: int, kick_off_side: int) -> np.ndarray:
    """Spots of one team (own frame): the scenario's ``[start]`` list or the formation.

    In a ``kick_off`` start the team kicking off (``kick_off_side``) gets a player at
    the ball.
    """
    n = cfg.team_size_left if side > 0 else cfg.team_size_right
    given = cfg.start.left if side > 0 else cfg.start.right
    if given is not None:
        return np.array(given, dtype=np.float64).reshape(n, 3)
    goalie = cfg.goalie_left if side > 0 else cfg.goalie_right
    return formation(n, goalie, kick_off=side == kick_off_side)


def put_players(
    sim: Simulator, cfg: EnvConfig, rng: np.random.Generator, kick_off_side: int
) -> None:
    """Players to their start spots (with the configured jitter), at rest, facing +x in
    their team's frame; then the simulator separates any overlaps."""
    jitter = cfg.start.jitter
    for side in (1, -1):
        spots = team_spots(cfg, side, kick_off_side)
        n = len(spots)
        if not n:
            continue
        first = 0 if side > 0 else sim.n_left
        xy = spots[:, :2].copy()
        if jitter > 0.0:
            xy += rng.uniform(-jitter, jitter, size=xy.shape)
        body = np.deg2rad(spots[:, 2]) + (0.0 if side > 0 else math.pi)
        body = np.arctan2(np.sin(body), np.cos(body))
        xy = side * xy
        for k in range(n):
            sim.place_player(first + k, xy[k, 0], xy[k, 1], body=body[k])
    sim.collisions()


def put_ball(sim: Simulator, cfg: EnvConfig, rng: np.random.Generator) -> None:
    """The ball to its start spot (with the configured jitter) and velocity."""
    x, y = cfg.start.ball
    j = cfg.start.ball_jitter
    if j > 0.0:
        dx, dy = rng.uniform(-j, j, size=2)
        x, y = x + dx, y + dy
    sim.move_ball(x, y, *cfg.start.ball_vel)


__all__ = [
    "CONFIG_DIR",
    "FIELD_SPOTS",
    "SCENARIO_DIR",
    "formation",
    "list_scenarios",
    "put_ball",
    "put_players",
    "scenario_path",
    "team_spots",
]
