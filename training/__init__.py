"""Training for ``soccer_env``: Gymnasium and SB3 adapters, action-map priors, PPO runs.

Importing ``training`` registers the single-agent Gymnasium env with a string entry
point (nothing heavy is imported)::

    import gymnasium, training
    env = gymnasium.make("soccer_env/SoccerSingleAgent-v0", scenario="1v1", opponents="action_map")

Modules: :mod:`training.gym_env` (the single-agent env), :mod:`training.vec_env` (the
ParallelEnv → SB3 ``VecEnv`` adapter with parameter sharing), :mod:`training.priors`
(action maps as action-space priors), :mod:`training.opponents` (policy specs,
``sb3:PATH``), :mod:`training.train` (``soccer train``), :mod:`training.evaluate`
(``soccer eval``). Only this package imports torch and Stable-Baselines3.
"""

from __future__ import annotations

import gymnasium

ENV_ID = "soccer_env/SoccerSingleAgent-v0"

if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="training.gym_env:SoccerGymEnv")

__all__ = ["ENV_ID"]
