"""The ``soccer`` command line: ``soccer conformance`` (more subcommands join as they land)."""

from __future__ import annotations

import sys
from collections.abc import Callable

SUBCOMMANDS: dict[str, tuple[str, str]] = {
    "conformance": ("soccer_env.conformance", "replay rcssserver recordings and compare"),
}


def main(argv: list[str] | None = None) -> int:
    """Dispatch ``soccer SUBCOMMAND ...`` to the subcommand's ``main``."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        print("usage: soccer SUBCOMMAND [ARGS...]\n\nsubcommands:")
        for name, (_, help_) in SUBCOMMANDS.items():
            print(f"  {name:<14}{help_}")
        return 0 if argv else 2
    name, rest = argv[0], argv[1:]
    if name not in SUBCOMMANDS:
        print(f"soccer: unknown subcommand {name!r}; try 'soccer --help'", file=sys.stderr)
        return 2
    module = __import__(SUBCOMMANDS[name][0], fromlist=["main"])
    entry: Callable[[list[str]], int] = module.main
    return int(entry(rest) or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
