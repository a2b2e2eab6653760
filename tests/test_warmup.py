"""numba's cache (soccer_env.warmup): where it goes for a user who cannot write next to
the sources, the first compilation announced once, ``soccer warmup``."""

from __future__ import annotations

import functools
import io
import os
import subprocess
import sys
from pathlib import Path

import numba
import pytest
from numba.core import event

from soccer_env import warmup


def _writable_except(*blocked: Path):
    def writable(path: Path) -> bool:
        return not any(path == b or b in path.parents for b in blocked)

    return writable


def test_numba_default_when_the_sources_are_writable(tmp_path):
    env = {"HOME": str(tmp_path)}
    assert warmup.cache_dir(env, tmp_path / "pkg", _writable_except()) is None


def test_numba_cache_dir_variable_wins(tmp_path):
    env = {"NUMBA_CACHE_DIR": str(tmp_path / "mine"), "HOME": str(tmp_path)}
    assert (
        warmup.cache_dir(env, tmp_path / "pkg", _writable_except(tmp_path / "pkg"))
        is None
    )


def test_system_wide_install_caches_in_the_users_cache_dir(tmp_path):
    """A non-root user of a root-owned install: the user's XDG cache, then ~/.cache."""
    pkg = tmp_path / "site-packages" / "soccer_env"
    writable = _writable_except(tmp_path / "site-packages")
    env = {"HOME": str(tmp_path / "home"), "XDG_CACHE_HOME": str(tmp_path / "xdg")}
    assert warmup.cache_dir(env, pkg, writable) == str(
        tmp_path / "xdg" / "soccer_env" / "numba"
    )
    env = {"HOME": str(tmp_path / "home")}
    assert warmup.cache_dir(env, pkg, writable) == str(
        tmp_path / "home" / ".cache" / "soccer_env" / "numba"
    )


def test_no_writable_home_falls_back_to_the_temp_dir(tmp_path):
    pkg = tmp_path / "site-packages" / "soccer_env"
    writable = _writable_except(tmp_path / "site-packages", tmp_path / "home")
    got = warmup.cache_dir({"HOME": str(tmp_path / "home")}, pkg, writable)
    assert got is not None and Path(got).name.startswith("soccer_env-numba-")
    assert str(tmp_path / "home") not in got


def test_writable_dir_probe(tmp_path):
    assert warmup._writable_dir(
        tmp_path / "a" / "b"
    )  # creatable below a writable folder
    f = tmp_path / "file"
    f.write_text("x")
    assert not warmup._writable_dir(f / "sub")  # below a file: never


def test_configure_cache_sets_numba_config(monkeypatch, tmp_path):
    from numba.core import config

    target = str(tmp_path / "cache")
    monkeypatch.setattr(warmup, "cache_dir", lambda: target)
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setattr(config, "CACHE_DIR", config.CACHE_DIR)
    assert warmup.configure_cache() == target
    assert os.environ["NUMBA_CACHE_DIR"] == target and config.CACHE_DIR == target
    monkeypatch.delenv("NUMBA_CACHE_DIR")


def _kernel(module: str):
    def f(x):
        return x + 1

    f.__module__ = module
    return numba.njit(f)


def test_the_first_compilation_of_a_project_kernel_is_announced_once():
    out = io.StringIO()
    with event.install_listener("numba:compile", warmup.compile_notice(stream=out)):
        _kernel("elsewhere.module")(1)  # someone else's function: nothing said
        assert out.getvalue() == ""
        k = _kernel("soccer_env.kernels_under_test")
        k(1)
        k(1.5)  # a second compilation (another signature)
        _kernel("agents.kernels_under_test")(2)
    assert out.getvalue() == warmup.COMPILING + "\n"


def test_cache_hits_are_not_announced():
    out = io.StringIO()
    k = _kernel("soccer_env.kernels_under_test")
    k(1)
    with event.install_listener("numba:compile", warmup.compile_notice(stream=out)):
        k(2)  # compiled already: no compilation event
    assert out.getvalue() == ""


def test_the_env_kernels_are_cached_and_located():
    """After the warm-up matches every env kernel has machine code in its cache, the
    batched env's (which the single env's quiet cycle runs) among them."""
    assert "soccer_env.vector_kernels" in warmup.ENV_KERNEL_MODULES
    warmup.compile_env_kernels(cycles=5)
    dirs = warmup.where()
    assert dirs and all(Path(d).is_dir() for d in dirs)
    assert warmup.cold_kernels([]) == []
    assert warmup.cold_kernels() == []


#: a fresh process: the warm-up matches, then the env kernels still cold, one a line
WARM_UP = """
from soccer_env import warmup

warmup.compile_env_kernels(cycles=20)
print("\\n".join(warmup.cold_kernels()))
"""


@pytest.mark.parametrize("argv", [["--help"]])
def test_warmup_help(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        warmup.main(argv)
    assert exc.value.code == 0
    assert "soccer warmup" in capsys.readouterr().out


#: a fresh process: the env kernels that compile (not load from the cache) while single
#: and batched envs play, printed one a line
_COMPILED_IN_PLAY = """
from numba.core import event

compiled = []


class Seen(event.Listener):
    def on_start(self, ev):
        f = getattr((ev.data or {}).get("dispatcher"), "py_func", None)
        if f is not None and f.__module__.startswith("soccer_env."):
            compiled.append(f"{f.__module__}.{f.__name__}")

    def on_end(self, ev):
        pass


event.register("numba:compile", Seen())
import soccer_env
from soccer_env.vector_env import vector_env

for scenario in ("1v1", "11v11"):
    for kind in ("commands", "discrete"):
        env = soccer_env.parallel_env(scenario, action_kind=kind, max_cycles=20)
        env.reset(seed=1)
        while env.agents:
            env.step({a: env.action_space(a).sample() for a in env.agents})
        assert kind == "discrete" or env._quiet, "the compiled quiet cycle did not run"
        venv = vector_env(scenario, num_envs=3, action_kind=kind, max_cycles=10)
        venv.reset(seed=1)
        for _ in range(25):
            venv.step(venv.action_space.sample())
print("\\n".join(sorted(set(compiled))))
"""


@pytest.mark.slow
def test_after_warmup_no_env_kernel_compiles_in_play(tmp_path):
    """In an empty cache, :func:`warmup.compile_env_kernels` compiles every env kernel
    for the argument types play uses: afterwards a fresh process playing 1v1 and 11v11,
    single (the compiled quiet cycle) and batched, both action kinds, compiles none.
    (About a minute of compilation.)"""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba")}
    run = functools.partial(
        subprocess.run, capture_output=True, text=True, env=env, timeout=900
    )
    warm = run([sys.executable, "-c", WARM_UP])
    assert warm.returncode == 0, warm.stderr
    assert warm.stdout.split() == [], f"still cold after warm-up: {warm.stdout}"
    play = run([sys.executable, "-c", _COMPILED_IN_PLAY])
    assert play.returncode == 0, play.stderr
    assert play.stdout.split() == [], f"compiled in play after warm-up: {play.stdout}"
