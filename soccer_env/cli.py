"""The ``soccer`` command line.

A subcommand is registered by the package that owns it, as an entry point of the group
:data:`COMMAND_GROUP` (``soccer_env.commands``, declared in pyproject.toml) whose object
is a :class:`Command`: the ``"module:function"`` that runs it and its one-line help. The
record lives in a light module of its package; the command's own module is imported only
when the command is called. ``soccer_env`` registers its own commands here
(:data:`BUILTIN`) and names nothing above it: the packages built on it add theirs.
``soccer warmup`` compiles the environment's kernels, then those that the entry points of
:data:`WARMUP_GROUP` (``soccer_env.warmup``, each a :class:`Warmup`) name and compile.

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
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from importlib.metadata import entry_points
from typing import Any

#: the entry-point group of the subcommands (name -> a :class:`Command`)
COMMAND_GROUP = "soccer_env.commands"
#: the entry-point group of the kernels ``soccer warmup`` compiles (-> a :class:`Warmup`)
WARMUP_GROUP = "soccer_env.warmup"


@dataclass(frozen=True)
class Command:
    """A ``soccer`` subcommand.

    Attributes:
        target: ``"module:function"``; ``function(argv) -> int`` runs the command (its
            module is imported only then).
        help: the one line ``soccer --help`` shows beside the command's name.
    """

    target: str
    help: str

    def load(self) -> Callable[[list[str]], int]:
        """The entry function (imports its module: may raise ImportError)."""
        module_name, _, function = self.target.partition(":")
        if not module_name or not function:
            raise ValueError(
                f"a command's target is 'module:function', got {self.target!r}"
            )
        entry: Callable[[list[str]], int] = getattr(
            importlib.import_module(module_name), function
        )
        return entry


@dataclass(frozen=True)
class Warmup:
    """What ``soccer warmup`` compiles for a package built on this one.

    Attributes:
        modules: the package's modules with compiled kernels (reported on).
        compile: compiles them (e.g. plays a short match).
    """

    modules: tuple[str, ...]
    compile: Callable[[], None]


#: this package's own subcommands
BUILTIN: dict[str, Command] = {
    "conformance": Command(
        "soccer_env.conformance:main", "replay rcssserver recordings and compare"
    ),
    "replay": Command(
        "soccer_env.replay:main",
        "read an rcssserver game log (.rcg): video, browser viewer",
    ),
    "warmup": Command(
        "soccer_env.cli:warmup_main", "compile the numba kernels into their cache"
    ),
}


class _Subcommands(Mapping[str, Command]):
    """name -> :class:`Command`: :data:`BUILTIN`, then the entry points of
    :data:`COMMAND_GROUP` (a built-in name wins), sorted by name; an entry point's
    record is loaded when it is looked up."""

    def _points(self) -> dict[str, Any]:
        found: dict[str, Any] = {}
        for ep in entry_points(group=COMMAND_GROUP):
            if ep.name not in BUILTIN:
                found.setdefault(ep.name, ep)
        return found

    def __getitem__(self, name: str) -> Command:
        if name in BUILTIN:
            return BUILTIN[name]
        ep = self._points()[name]  # KeyError: not a subcommand
        command = ep.load()
        if not isinstance(command, Command):
            raise ValueError(
                f"the entry point {ep.name} = {ep.value!r} of the group "
                f"{COMMAND_GROUP!r} is not a soccer_env.cli.Command"
            )
        return command

    def __iter__(self) -> Iterator[str]:
        return iter(sorted({*BUILTIN, *self._points()}))

    def __len__(self) -> int:
        return len({*BUILTIN, *self._points()})

    def __contains__(self, name: object) -> bool:
        return name in BUILTIN or name in self._points()


#: every subcommand: name -> :class:`Command`
SUBCOMMANDS: Mapping[str, Command] = _Subcommands()

#: the extra (``pip install 'soccer-env[EXTRA]'``) that provides a top-level module
EXTRAS: dict[str, str] = {
    "torch": "train",
    "stable_baselines3": "train",
    "sb3_contrib": "train",
    "tensorboard": "train",
    "rich": "train",
    "ray": "rllib",
    "matplotlib": "maps",
    "PIL": "render",
    "pygame": "render",
    "imageio": "render",
    "imageio_ffmpeg": "render",
    "tqdm": "render",
}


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
            isinstance(default, (list, tuple)) and not default
        )
        shown = (
            bool(action.option_strings)
            and not unset
            and action.nargs != 0
            and "default" not in (action.help or "").lower()
        )
        if shown or action.help:
            action = copy.copy(action)
            text = plain(action.help or "")
            action.help = (
                (f"{text} (default: %(default)s)" if text else "default: %(default)s")
                if shown
                else text
            )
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
    return (
        f"soccer {name}: the {extra!r} extra is not installed (no module {root!r}); "
        f"install it with: pip install 'soccer-env[{extra}]'"
    )


def warmups() -> list[Warmup]:
    """The :class:`Warmup` of every entry point of :data:`WARMUP_GROUP` that loads (an
    installed package whose import fails has nothing to compile)."""
    found = []
    for ep in entry_points(group=WARMUP_GROUP):
        try:
            record = ep.load()
        except ImportError:
            continue
        if isinstance(record, Warmup):
            found.append(record)
    return found


def warmup_main(argv: list[str] | None = None) -> int:
    """``soccer warmup``: compile every kernel into numba's cache (the environment's,
    then those of :func:`warmups`)."""
    from soccer_env import warmup

    others = warmups()

    def compile_others() -> None:
        for record in others:
            record.compile()

    modules = [*warmup.ENV_KERNEL_MODULES, *(m for w in others for m in w.modules)]
    return warmup.main(argv, extra=compile_others, modules=modules)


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
        for name in SUBCOMMANDS:
            print(f"  {name:<14}{_help_line(name)}")
        print("\n'soccer SUBCOMMAND --help' describes one.")
        return 0 if argv else 2
    name, rest = argv[0], argv[1:]
    if name not in SUBCOMMANDS:
        print(
            f"soccer: unknown subcommand {name!r}; try 'soccer --help'", file=sys.stderr
        )
        return 2
    try:
        entry = SUBCOMMANDS[name].load()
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


def _help_line(name: str) -> str:
    """The subcommand's help line, or why its registration cannot be read."""
    try:
        return SUBCOMMANDS[name].help
    except (ImportError, ValueError) as exc:
        return f"(cannot be loaded: {_one_line(exc)})"


def _one_line(exc: BaseException) -> str:
    """The exception's message on one line (the strerror and file of an OSError)."""
    if isinstance(exc, OSError) and exc.filename is not None and exc.strerror:
        return f"{exc.filename}: {exc.strerror}"
    return " ".join(str(exc).split()) or type(exc).__name__


if __name__ == "__main__":  # pragma: no cover
    # ``python -m soccer_env.cli``: run the imported module's main, whose Command class
    # is the one the subcommands' entry points build (this file's copy, ``__main__``,
    # has its own class, and every plugged-in subcommand would be refused)
    from soccer_env.cli import main as _main

    sys.exit(_main())
