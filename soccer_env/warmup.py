"""numba's cache: where it goes, whether it is filled, and ``soccer warmup`` filling it.

The kernels (:mod:`soccer_env.kernels`, :mod:`soccer_env.obs_kernels`,
:mod:`soccer_env.see_kernels`, :mod:`soccer_env.vector_kernels` — the batched env's cycle,
which the single env runs its quiet cycles through too — and the modules of packages
built on this one) are compiled with ``cache=True``: the first run compiles them (about
a minute), every later one loads machine code from the cache.

Where the cache goes (:func:`cache_dir`, applied by :func:`configure_cache` when
``soccer_env`` is imported, before numba compiles anything):

1. ``NUMBA_CACHE_DIR`` if it is set (numba's own variable, untouched);
2. else next to the sources (``__pycache__``, numba's default) when this user can write
   there: a checkout or a user's own virtual environment;
3. else ``$XDG_CACHE_HOME/soccer_env/numba`` (``~/.cache/soccer_env/numba``) when that
   can be created: a system-wide install used by a non-root user;
4. else ``<tempdir>/soccer_env-numba-<uid>``.

:func:`announce_compilation` makes the first compilation of one of the project's kernels
print :data:`COMPILING` once (the ``soccer`` command line turns it on: a command that
finds the cache empty says what it is doing instead of a progress bar stuck at 0 %).
:func:`cold_kernels` names the compiled functions of some modules whose cache holds no
machine code for the current sources; :func:`compile_env_kernels` plays short single
and batched matches with random commands (referee on and off, both action kinds, both
collision models) so that the env's kernels get compiled for the argument types they
are called with; :func:`main` is ``soccer warmup``'s engine (the CLI adds the teams' kernels).
"""

from __future__ import annotations

import importlib
import os
import sys
import tempfile
import time
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any, TextIO

#: the environment's modules with compiled kernels
ENV_KERNEL_MODULES = (
    "soccer_env.kernels",
    "soccer_env.obs_kernels",
    "soccer_env.see_kernels",
    "soccer_env.vector_kernels",
)
#: what the CLI prints before compiling
COMPILING = "compiling kernels, once per install (~30 s)…"
PACKAGE_DIR = Path(__file__).resolve().parent


def _writable_dir(path: Path) -> bool:
    """True if ``path`` exists as, or can be created as, a directory this user writes."""
    probe = path
    while not probe.exists():
        if probe.parent == probe:
            return False
        probe = probe.parent
    return probe.is_dir() and os.access(probe, os.W_OK | os.X_OK)


def cache_dir(
    environ: Mapping[str, str] | None = None,
    package_dir: Path = PACKAGE_DIR,
    writable: Callable[[Path], bool] = _writable_dir,
) -> str | None:
    """The directory numba should cache in, or ``None`` for numba's default (module docs).

    Args:
        environ: the environment variables (``os.environ`` by default).
        package_dir: the directory of the kernels' sources.
        writable: whether a directory can be written (or created) by this user.
    """
    env = os.environ if environ is None else environ
    if env.get("NUMBA_CACHE_DIR"):
        return None
    if writable(package_dir / "__pycache__"):
        return None
    base = env.get("XDG_CACHE_HOME") or str(
        Path(env.get("HOME") or "~").expanduser() / ".cache"
    )
    user = Path(base) / "soccer_env" / "numba"
    if writable(user):
        return str(user)
    uid = os.getuid() if hasattr(os, "getuid") else "user"
    return str(Path(tempfile.gettempdir()) / f"soccer_env-numba-{uid}")


def configure_cache() -> str | None:
    """Point numba at :func:`cache_dir` (if that is not numba's default); returns it."""
    path = cache_dir()
    if path is None:
        return None
    os.environ["NUMBA_CACHE_DIR"] = path
    if "numba" in sys.modules:  # numba read its config already: set it there too
        from numba.core import config

        config.CACHE_DIR = path  # type: ignore[attr-defined]  # set by numba at import
    return path


#: the packages whose kernels :func:`announce_compilation` announces
OWN_PACKAGES = ("soccer_env", "agents", "training")
_ANNOUNCER: list[object] = []


def compile_notice(
    stream: TextIO | None = None, packages: Iterable[str] = OWN_PACKAGES
) -> Any:
    """A numba event listener (``numba:compile``) that prints :data:`COMPILING` on
    ``stream`` (stderr at the time) at the first compilation of a function of
    ``packages``, and never again."""
    from numba.core import event

    roots = tuple(packages)

    class CompileNotice(event.Listener):
        said = False

        def on_start(self, ev: Any) -> None:
            if self.said:
                return
            disp = (ev.data or {}).get("dispatcher")
            module = getattr(getattr(disp, "py_func", None), "__module__", "") or ""
            if module.split(".")[0] in roots:
                self.said = True
                print(COMPILING, file=stream or sys.stderr, flush=True)

        def on_end(self, ev: Any) -> None:
            pass

    return CompileNotice()


def announce_compilation() -> None:
    """From now on, the first numba compilation (a cache miss) of one of the project's
    kernels prints :data:`COMPILING` on stderr, once per process (idempotent)."""
    if _ANNOUNCER:
        return
    from numba.core import event

    listener = compile_notice()
    event.register("numba:compile", listener)
    _ANNOUNCER.append(listener)


def _dispatchers(module_names: Iterable[str]) -> list[Any]:
    from numba.core.dispatcher import Dispatcher

    found: list[Any] = []
    for name in module_names:
        module = importlib.import_module(name)
        found += [o for o in vars(module).values() if isinstance(o, Dispatcher)]
    return found


def cold_kernels(module_names: Iterable[str] = ENV_KERNEL_MODULES) -> list[str]:
    """Names of the modules' cached kernels that have no machine code in the cache for
    the current sources (they compile at their first call). An unimportable module
    counts as having none."""
    try:
        dispatchers = _dispatchers(module_names)
    except ImportError:
        return []
    cold = []
    for d in dispatchers:
        cache = getattr(d, "_cache", None)
        index = getattr(getattr(cache, "_cache_file", None), "_load_index", None)
        if index is None:  # not a cached function, or numba's internals moved
            continue
        try:
            filled = bool(index())
        except Exception:  # an unreadable index is recompiled by numba
            filled = False
        if not filled:
            cold.append(f"{d.py_func.__module__}.{d.py_func.__name__}")
    return cold


def where(module_names: Iterable[str] = ENV_KERNEL_MODULES) -> list[str]:
    """The cache directories the modules' kernels use."""
    dirs = set()
    for d in _dispatchers(module_names):
        cache = getattr(d, "_cache", None)
        path = getattr(cache, "_cache_path", None)
        if path:
            dirs.add(str(path))
    return sorted(dirs)


#: the single-env matches :func:`compile_env_kernels` plays (3v3, overrides): the
#: compiled quiet cycle (referee on, full observation), the Python cycle (referee off),
#: the see observation, discrete actions, the pymunk collision model
WARMUP_SINGLE: tuple[dict[str, Any], ...] = (
    {"referee": True, "obs_kind": "full"},
    {"referee": False, "obs_kind": "full"},
    {"referee": True, "obs_kind": "see"},
    {"action_kind": "discrete"},
    {"collision_model": "pymunk"},
)
#: the batched-env runs (3v3, two matches, overrides): both action kinds (the batched
#: env calls the cycle's kernels with its own array types, apart from the single env's)
WARMUP_BATCHED: tuple[dict[str, Any], ...] = ({}, {"action_kind": "discrete"})


def compile_env_kernels(cycles: int = 60) -> None:
    """Play short 3v3 matches with random commands, seed 0: single envs
    (:data:`WARMUP_SINGLE`, each to its end at ``cycles``) and batched envs of two
    matches (:data:`WARMUP_BATCHED`, ``cycles`` steps through an automatic reset)."""
    import numpy as np

    import soccer_env
    from soccer_env.vector_env import vector_env

    for overrides in WARMUP_SINGLE:
        env = soccer_env.parallel_env("3v3", max_cycles=cycles, **overrides)
        env.reset(seed=0)
        rng = np.random.default_rng(0)
        while env.agents:
            env.action_space(env.agents[0]).seed(int(rng.integers(1 << 31)))
            env.step({a: env.action_space(a).sample() for a in env.agents})
        env.close()
    for overrides in WARMUP_BATCHED:
        venv = vector_env("3v3", num_envs=2, max_cycles=cycles // 2, **overrides)
        venv.reset(seed=0)
        venv.action_space.seed(0)
        for _ in range(cycles):
            venv.step(venv.action_space.sample())
        venv.close()


def main(
    argv: list[str] | None = None,
    extra: Callable[[], None] | None = None,
    modules: Iterable[str] = ENV_KERNEL_MODULES,
) -> int:
    """``soccer warmup``: compile every kernel into the cache and say where it is.

    Args:
        argv: command-line arguments (only ``-h``/``--help``).
        extra: compiles further kernels (the CLI's: a short action-map match).
        modules: the kernel modules to report on.
    """
    import argparse

    p = argparse.ArgumentParser(
        prog="soccer warmup",
        description="Compile the numba kernels into their cache (once per install), "
        "so that the first match starts at once.",
    )
    p.parse_args(argv)
    modules = list(modules)
    cold = cold_kernels(modules)
    t0 = time.perf_counter()
    announce_compilation()
    compile_env_kernels()
    if extra is not None:
        extra()
    still = cold_kernels(modules)
    print(
        f"kernels: {len(_dispatchers(modules))} in {', '.join(where(modules))}; "
        f"{len(set(cold) - set(still))} compiled now, {len(still)} compile when first "
        f"used ({time.perf_counter() - t0:.1f} s)"
    )
    return 0


__all__ = [
    "COMPILING",
    "ENV_KERNEL_MODULES",
    "OWN_PACKAGES",
    "WARMUP_BATCHED",
    "WARMUP_SINGLE",
    "announce_compilation",
    "cache_dir",
    "cold_kernels",
    "compile_env_kernels",
    "compile_notice",
    "configure_cache",
    "main",
    "where",
]
