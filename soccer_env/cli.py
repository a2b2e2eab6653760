"""The ``soccer`` command line.

Subcommands live in the package that owns them and are imported only when called, so
``soccer_env`` depends on nothing above it: ``soccer rollout`` and ``soccer maps`` come
from ``agents`` (the teams), ``soccer train`` and ``soccer eval`` from ``training``.

Errors: a bad input (a missing or malformed file, a bad value, an unknown name) or a
missing optional dependency ends the command with one line on stderr,
``soccer SUBCOMMAND: what was wrong``, and exit status 2; a missing dependency names
the extra to install (:data:`EXTRAS`). ``soccer --version`` prints the version.

The first command that plays after an install finds the numba cache empty: its first
compilation says so (``compiling kernels, once per install (~30 s)…``); ``soccer warmup``
fills the cache at once (:mod:`soccer_env.warmup`).
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import importlib
import re
import sys
from collections.abc import Callable
from typing import Any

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
    "warmup": ("soccer_env.cli", "warmup_main", "compile the numba kernels into their cache"),
}

#: the extra (``pip install 'soccer-env[EXTRA]'``) that provides a top-level module
EXTRAS: dict[str, str] = {
    "torch": "train", "stable_baselines3": "train", "sb3_contrib": "train",
    "tensorboard": "train", "rich": "train", "ray": "rllib", "matplotlib": "maps",
    "PIL": "render", "pygame": "render", "imageio": "render", "imageio_ffmpeg": "render",
    "tqdm": "render",
}  # fmt: skip

#: modules whose kernels the warm-up compiles
KERNEL_MODULES = ("soccer_env.kernels", "soccer_env.obs_kernels", "agents.kernels")


_ROLE = re.compile(r":(?:func|mod|class|meth|attr|data|obj|exc):`~?([^`]+)`")


def plain(text: str) -> str:
    """``text`` without reStructuredText markup: roles and double backquotes go."""
    return _ROLE.sub(r"\1", text).replace("``", "")


class HelpFormatter(argparse.HelpFormatter):
    """The ``soccer`` commands' help: plain text (no reStructuredText markup) and every
    option's default shown (``(default: X)``) unless its help already says it."""

    def _format_text(self, text: str) -> str:
        return super()._format_text(plain(text))

    def _format_usage(self, *args: Any, **kwargs: Any) -> str:
        return plain(super()._format_usage(*args, **kwargs))

    def _format_action(self, action: argparse.Action) -> str:
        default = action.default
        unset = any(default is v for v in (None, False, argparse.SUPPRESS)) or (
            isinstance(default, (list, tuple)) and not default)
        shown = (bool(action.option_strings) and not unset and action.nargs != 0
                 and "default" not in (action.help or "").lower())  # fmt: skip
        if shown or action.help:
            action = copy.copy(action)
            text = plain(action.help or "")
            action.help = (f"{text} (default: %(default)s)" if text else "default: %(default)s") \
                if shown else text  # fmt: skip
        return super()._format_action(action)


@contextlib.contextmanager
def help_format() -> Any:
    """While a subcommand runs, parsers built without a ``formatter_class`` get
    :class:`HelpFormatter` (every subcommand's help, whichever package defines it)."""
    init = argparse.ArgumentParser.__init__
    code, defaults = init.__code__, init.__defaults__ or ()
    names = code.co_varnames[1 : code.co_argcount]
    i = names.index("formatter_class") - (len(names) - len(defaults))
    if defaults[i] is not argparse.HelpFormatter:  # someone chose another default
        yield
        return
    init.__defaults__ = (*defaults[:i], HelpFormatter, *defaults[i + 1 :])
    try:
        yield
    finally:
        init.__defaults__ = defaults


def _missing(name: str, exc: ModuleNotFoundError) -> str:
    """The one-line message for a missing module."""
    root = (exc.name or "").split(".")[0]
    extra = EXTRAS.get(root)
    if extra is None:
        return f"soccer {name}: {exc}"
    return (f"soccer {name}: the {extra!r} extra is not installed (no module {root!r}); "
            f"install it with: pip install 'soccer-env[{extra}]'")  # fmt: skip


def _warm_teams() -> None:
    """Compile the action-map team's kernels: a short match of it against itself."""
    try:
        agents = importlib.import_module("agents")
    except ImportError:
        return
    agents.play_match("action_map", "action_map", scenario="3v3", seed=0, max_cycles=40)


def warmup_main(argv: list[str] | None = None) -> int:
    """``soccer warmup``: compile every kernel into numba's cache."""
    from soccer_env import warmup

    return warmup.main(argv, extra=_warm_teams, modules=KERNEL_MODULES)


def _version() -> str:
    import soccer_env

    return f"soccer-env {soccer_env.__version__}"


def main(argv: list[str] | None = None) -> int:
    """Dispatch ``soccer SUBCOMMAND ...`` to the subcommand's entry function."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] in ("-V", "--version"):
        print(_version())
        return 0
    if not argv or argv[0] in ("-h", "--help"):
        print("usage: soccer [--version] SUBCOMMAND [ARGS...]\n\nsubcommands:")
        for name, (_, _, help_) in SUBCOMMANDS.items():
            print(f"  {name:<14}{help_}")
        print("\n'soccer SUBCOMMAND --help' describes one.")
        return 0 if argv else 2
    name, rest = argv[0], argv[1:]
    if name not in SUBCOMMANDS:
        print(f"soccer: unknown subcommand {name!r}; try 'soccer --help'", file=sys.stderr)
        return 2
    module_name, function, _ = SUBCOMMANDS[name]
    try:
        module = importlib.import_module(module_name)
        entry: Callable[[list[str]], int] = getattr(module, function)
        from soccer_env.warmup import announce_compilation

        announce_compilation()
        with help_format():
            return int(entry(rest) or 0)
    except ModuleNotFoundError as exc:
        print(_missing(name, exc), file=sys.stderr)
        return 2
    except ImportError as exc:  # a dependency check that says what to install
        print(f"soccer {name}: {_one_line(exc)}", file=sys.stderr)
        return 2
    except (ValueError, OSError) as exc:  # bad input: a file, a value, a name
        print(f"soccer {name}: {_one_line(exc)}", file=sys.stderr)
        return 2


def _one_line(exc: BaseException) -> str:
    """The exception's message on one line (the strerror and file of an OSError)."""
    if isinstance(exc, OSError) and exc.filename is not None and exc.strerror:
        return f"{exc.filename}: {exc.strerror}"
    return " ".join(str(exc).split()) or type(exc).__name__


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
