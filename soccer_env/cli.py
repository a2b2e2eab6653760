"""The ``soccer`` command line.

Subcommands live in the package that owns them and are imported only when called, so
``soccer_env`` depends on nothing above it: ``soccer rollout`` and ``soccer maps`` come
from ``agents`` (the teams), ``soccer train`` and ``soccer eval`` from ``training``.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable

#: name -> (module, function, help)
SUBCOMMANDS: dict[str, tuple[str, str, str]] = {
    "conformance": ("soccer_env.conformance", "main", "replay rcssserver recordings and compare"),
    "replay": ("soccer_env.replay", "main", "read an rcssserver game log (.rcg): video, browser viewer"),
    "rollout": ("agents.cli", "rollout_main", "play a match between two policies"),
    "maps": ("agents.cli", "maps_main", "draw a player's action maps"),
    "ablations": ("agents.ablations", "main", "the paper's claims as ablations of the action-map team"),
    "train": ("training.train", "main", "train a policy with Stable-Baselines3"),
    "eval": ("training.evaluate", "main", "evaluate policies against each other"),
    "experiment": ("training.experiment", "main", "the priors experiment: train, evaluate, report"),
    "plot": ("training.plot", "main", "learning curves of training runs (eval.jsonl) as a PNG"),
}


def main(argv: list[str] | None = None) -> int:
    """Dispatch ``soccer SUBCOMMAND ...`` to the subcommand's entry function."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        print("usage: soccer SUBCOMMAND [ARGS...]\n\nsubcommands:")
        for name, (_, _, help_) in SUBCOMMANDS.items():
            print(f"  {name:<14}{help_}")
        return 0 if argv else 2
    name, rest = argv[0], argv[1:]
    if name not in SUBCOMMANDS:
        print(f"soccer: unknown subcommand {name!r}; try 'soccer --help'", file=sys.stderr)
        return 2
    module_name, function, _ = SUBCOMMANDS[name]
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        print(
            f"soccer {name}: {exc}. Install what it needs, e.g. pip install -e '.[train]'",
            file=sys.stderr,
        )
        return 2
    entry: Callable[[list[str]], int] = getattr(module, function)
    return int(entry(rest) or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
