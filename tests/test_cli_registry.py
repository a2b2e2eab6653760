"""``soccer``'s subcommands come from the entry-point group ``soccer_env.commands``: the
installed registrations are this project's commands, a registered command is listed and
dispatched, and a bad registration or a missing extra ends in one line and status 2."""

from __future__ import annotations

import sys
import types
from importlib.metadata import EntryPoint

import pytest

from soccer_env import cli
from soccer_env.cli import (
    COMMAND_GROUP,
    SUBCOMMANDS,
    WARMUP_GROUP,
    Command,
    Warmup,
    main,
)

from .conftest import ROOT

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())


def test_the_installed_registrations_are_pyprojects():
    """The installed metadata is current (``pip install -e .`` after editing the group)."""
    declared = PYPROJECT["project"]["entry-points"][COMMAND_GROUP]
    assert set(declared) <= set(SUBCOMMANDS), "reinstall: pip install --no-deps -e ."
    assert set(SUBCOMMANDS) == set(declared) | set(cli.BUILTIN)
    for name, target in declared.items():
        record = SUBCOMMANDS[name]
        assert isinstance(record, Command) and record.help, name
        assert target.split(":")[0].split(".")[0] in ("agents", "training"), target
    warm = PYPROJECT["project"]["entry-points"][WARMUP_GROUP]
    assert all(isinstance(w, Warmup) for w in cli.warmups()) and len(
        cli.warmups()
    ) == len(warm)


@pytest.fixture
def fake_group(monkeypatch):
    """Replace the installed group by a fake module's records."""
    mod = types.ModuleType("fake_soccer_plugin")
    mod.run = lambda argv: 7 if argv == ["x"] else 0
    mod.GOOD = Command("fake_soccer_plugin:run", "a registered command")
    mod.NOT_A_COMMAND = ("fake_soccer_plugin", "run")
    mod.NEEDS_TORCH = Command("fake_soccer_needs_torch:main", "needs the train extra")
    monkeypatch.setitem(sys.modules, "fake_soccer_plugin", mod)
    monkeypatch.setitem(sys.modules, "fake_soccer_needs_torch", None)
    points = [
        EntryPoint(name, f"fake_soccer_plugin:{attr}", COMMAND_GROUP)
        for name, attr in [
            ("good", "GOOD"),
            ("bad", "NOT_A_COMMAND"),
            ("torchy", "NEEDS_TORCH"),
            ("replay", "GOOD"),
        ]
    ]
    monkeypatch.setattr(
        cli, "entry_points", lambda group: points if group == COMMAND_GROUP else []
    )
    return mod


def test_a_registered_command_is_listed_and_dispatched(fake_group, capsys):
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    assert "  good          a registered command" in out
    assert "replay        read an rcssserver game log" in out  # a built-in name wins
    assert main(["good", "x"]) == 7


def test_a_bad_registration_is_one_line(fake_group, capsys):
    assert main(["bad"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("soccer bad: "), err
    assert "not a soccer_env.cli.Command" in err


def test_a_missing_module_is_one_line(fake_group, capsys):
    assert main(["torchy"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("soccer torchy: "), err
    assert "fake_soccer_needs_torch" in err


def test_a_bad_target_is_one_line(monkeypatch, capsys):
    monkeypatch.setitem(
        cli.BUILTIN, "broken", Command("no_colon_here", "a broken target")
    )
    assert main(["broken"]) == 2
    assert "'module:function'" in capsys.readouterr().err


@pytest.mark.parametrize("module", ["soccer_env", "soccer_env.cli"])
def test_python_dash_m_runs_plugged_in_subcommands(module):
    """``python -m soccer_env`` and ``python -m soccer_env.cli`` dispatch the entry-point
    subcommands like the ``soccer`` script (run as ``__main__``, cli.py's own Command
    class would not be the one the plugins build)."""
    import subprocess

    out = subprocess.run(
        [sys.executable, "-m", module, "eval", "--help"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("usage: soccer eval"), out.stdout[:200]
