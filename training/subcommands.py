"""The ``soccer`` subcommands of ``training``.

pyproject.toml registers each record here as an entry point of the group
``soccer_env.commands``. This module is light: it names the commands' modules, which
(with torch and Stable-Baselines3) are imported only when a command runs, so ``soccer
--help`` reads it without the ``train`` extra and a missing extra is reported when the
command is called.
"""

from __future__ import annotations

from soccer_env.cli import Command

TRAIN = Command("training.train:main", "train a policy with Stable-Baselines3")
EVAL = Command("training.evaluate:main", "evaluate policies against each other")
EXPERIMENT = Command(
    "training.experiment:main", "the priors experiment: train, evaluate, report"
)
PLOT = Command(
    "training.plot:main", "learning curves of training runs (eval.jsonl) as a PNG"
)

__all__ = ["EVAL", "EXPERIMENT", "PLOT", "TRAIN"]
