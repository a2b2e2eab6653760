"""soccer_env: RoboCup soccer-server (rcssserver 19) dynamics on a pymunk pitch, for RL.

The PettingZoo environment: ``soccer_env.parallel_env(scenario)`` (Parallel API),
``soccer_env.env(scenario)`` (AEC), or through PettingZoo's registry once this package is
imported: ``pettingzoo.make("parallel", "soccer_env/Soccer-v0", scenario="3v3")``. N
matches in lockstep, batched: ``soccer_env.vector_env(scenario, num_envs=N)``
(:mod:`soccer_env.vector_env`).

Importing the package also registers, with Gymnasium, every env of the
``soccer_env.gym_envs`` entry-point group under ``soccer_env/NAME`` with a string entry
point, resolved only by ``gymnasium.make``: this project's wheel declares the
single-agent env ``soccer_env/SoccerSingleAgent-v0`` (pyproject.toml; its class lives in
the learner's package, above this one), so
``import soccer_env`` is enough for ``gymnasium.make("soccer_env/SoccerSingleAgent-v0",
scenario="1v1", opponents="action_map")`` and the env layer imports nothing above it.

Before the kernels are imported, :func:`soccer_env.warmup.configure_cache` points numba's
cache at a directory this user can write (module docs there).
"""

from __future__ import annotations

from soccer_env.warmup import configure_cache as _configure_cache

_configure_cache()

from pettingzoo import register as _register

from soccer_env.config import EnvConfig, make_config
from soccer_env.params import ServerParams
from soccer_env.simulator import LEFT, RIGHT, Simulator

# the factories; ``env`` is bound after the submodule of the same name was imported, so
# ``soccer_env.env`` is the AEC factory (as in PettingZoo's env modules)
from soccer_env.env import SoccerParallelEnv, parallel_env, raw_env  # isort: skip
from soccer_env.env import env  # isort: skip

# the batched env (N matches in lockstep); bound after its submodule, like ``env``
from soccer_env.vector_env import SoccerVectorEnv, vector_env  # isort: skip

__version__ = "0.1.0"

ENV_ID = "soccer_env/Soccer-v0"
GYM_ENTRY_POINTS = "soccer_env.gym_envs"

# string entry points, resolved by pettingzoo.make
_register("parallel", ENV_ID, entry_point="soccer_env.env:parallel_env")
_register("aec", ENV_ID, entry_point="soccer_env.env:env")


def _register_gymnasium() -> None:
    """Register the ``soccer_env.gym_envs`` entry points with Gymnasium, unresolved."""
    from importlib.metadata import entry_points

    import gymnasium

    for ep in entry_points(group=GYM_ENTRY_POINTS):
        env_id = f"soccer_env/{ep.name}"
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=ep.value)


_register_gymnasium()

__all__ = [
    "ENV_ID",
    "GYM_ENTRY_POINTS",
    "LEFT",
    "RIGHT",
    "EnvConfig",
    "ServerParams",
    "Simulator",
    "SoccerParallelEnv",
    "SoccerVectorEnv",
    "__version__",
    "env",
    "make_config",
    "parallel_env",
    "raw_env",
    "vector_env",
]
