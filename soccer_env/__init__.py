"""soccer_env: RoboCup soccer-server (rcssserver 19) dynamics on a pymunk pitch, for RL."""

from __future__ import annotations

from soccer_env.params import ServerParams
from soccer_env.simulator import LEFT, RIGHT, Simulator

__version__ = "0.1.0"

__all__ = ["LEFT", "RIGHT", "ServerParams", "Simulator", "__version__"]
