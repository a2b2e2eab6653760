"""soccer_env: RoboCup soccer-server (rcssserver 19) dynamics on a pymunk pitch, for RL.

The PettingZoo environment: ``soccer_env.parallel_env(scenario)`` (Parallel API),
``soccer_env.env(scenario)`` (AEC), or through PettingZoo's registry once this package is
imported: ``pettingzoo.make("parallel", "soccer_env/Soccer-v0", scenario="3v3")``.
"""

from __future__ import annotations

from pettingzoo import register as _register

from soccer_env.config import EnvConfig, make_config
from soccer_env.params import ServerParams
from soccer_env.simulator import LEFT, RIGHT, Simulator

# the factories; ``env`` is bound after the submodule of the same name was imported, so
# ``soccer_env.env`` is the AEC factory (as in PettingZoo's env modules)
from soccer_env.env import SoccerParallelEnv, parallel_env, raw_env  # isort: skip
from soccer_env.env import env  # isort: skip

__version__ = "0.1.0"

ENV_ID = "soccer_env/Soccer-v0"

# string entry points, resolved by pettingzoo.make
_register("parallel", ENV_ID, entry_point="soccer_env.env:parallel_env")
_register("aec", ENV_ID, entry_point="soccer_env.env:env")

__all__ = [
    "ENV_ID", "LEFT", "RIGHT", "EnvConfig", "ServerParams", "Simulator",
    "SoccerParallelEnv", "__version__", "env", "make_config", "parallel_env", "raw_env",
]  # fmt: skip
