"""The ``soccer`` subcommands of ``agents`` and what ``soccer warmup`` compiles for it.

pyproject.toml registers each record here as an entry point: the commands in the group
``soccer_env.commands``, :data:`WARMUP` in ``soccer_env.warmup``. This module is light
(it names the commands' modules; they are imported only when a command runs), so
``soccer --help`` reads it without loading the team.
"""

from __future__ import annotations

from soccer_env.cli import Command, Warmup

ROLLOUT = Command("agents.cli:rollout_main", "play a match between two policies")
MAPS = Command("agents.cli:maps_main", "draw a player's action maps")
ABLATIONS = Command(
    "agents.ablations:main", "the paper's claims as ablations of the action-map team"
)


def compile_team() -> None:
    """Compile the action-map team's kernels: a short 3v3 match of it against itself."""
    from agents import play_match

    play_match("action_map", "action_map", scenario="3v3", seed=0, max_cycles=40)


#: the team's kernels, compiled by a short match
WARMUP = Warmup(modules=("agents.kernels",), compile=compile_team)

__all__ = ["ABLATIONS", "MAPS", "ROLLOUT", "WARMUP", "compile_team"]
