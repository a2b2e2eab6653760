"""The layering, read from the source (the AST of every module, so an import inside a
function counts as much as one at the top):

* ``soccer_env`` imports neither ``agents`` nor ``training``, and names none of their
  modules in a string (``"agents.cli:main"``: an entry point or ``import_module`` target
  belongs in the package above, registered through an entry-point group);
* ``agents`` does not import ``training``, ``pymunk`` (the physics engine is
  ``soccer_env``'s business) or ``torch``;
* only ``training`` imports torch, Stable-Baselines3 (``stable_baselines3``,
  ``sb3_contrib``) and Ray.

An import counts whether it is a statement (``import x``, ``from x import y``, relative
ones resolved) or a call with a literal name (``importlib.import_module("x")``,
``__import__("x")``).
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

from .conftest import ROOT

PACKAGES = ("soccer_env", "agents", "training")
LEARNING = {"torch", "stable_baselines3", "sb3_contrib", "ray"}

#: package -> top-level modules it must not import
FORBIDDEN: dict[str, set[str]] = {
    "soccer_env": {"agents", "training"} | LEARNING,
    "agents": {"training", "pymunk"} | LEARNING,
    "training": set(),
}
#: a string naming a module of a package above soccer_env (``"agents.x"``, ``"training.x:f"``)
UPWARD_NAME = re.compile(r"^(agents|training)(\.[A-Za-z_]\w*)*(:[A-Za-z_]\w*)?$")
IMPORT_CALLS = {"import_module", "__import__", "importorskip"}


def module_name(path: Path, root: Path = ROOT) -> str:
    """The dotted name of the module at ``path`` (``__init__`` is its package)."""
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imports(source: str, name: str, is_package: bool = False) -> set[str]:
    """The absolute names of the modules the module ``name`` (its ``source``) imports."""
    found: set[str] = set()
    package = name if is_package else name.rpartition(".")[0]
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                prefix = ".".join(base)
                target = f"{prefix}.{node.module}" if node.module else prefix
            else:
                target = node.module or ""
            found.add(target)
            found |= {f"{target}.{alias.name}" for alias in node.names}
        elif isinstance(node, ast.Call) and node.args:
            func = node.func
            called = (
                func.attr
                if isinstance(func, ast.Attribute)
                else getattr(func, "id", "")
            )
            arg = node.args[0]
            if (
                called in IMPORT_CALLS
                and isinstance(arg, ast.Constant)
                and isinstance(arg.value, str)
            ):
                found.add(arg.value)
    return found


def upward_names(source: str) -> set[str]:
    """String constants of ``source`` that name a module of ``agents`` or ``training``."""
    return {
        node.value
        for node in ast.walk(ast.parse(source))
        if isinstance(node, ast.Constant)
        and isinstance(node.value, str)
        and UPWARD_NAME.match(node.value)
        and ("." in node.value or ":" in node.value)
    }


def violations(package: str, root: Path = ROOT) -> list[str]:
    """``module imports X`` for every forbidden import of ``package``'s modules."""
    bad = []
    for path in sorted((root / package).rglob("*.py")):
        name = module_name(path, root)
        source = path.read_text()
        for target in sorted(imports(source, name, path.name == "__init__.py")):
            if target.split(".")[0] in FORBIDDEN[package]:
                bad.append(f"{name} imports {target}")
        if package == "soccer_env":
            bad += [f"{name} names {s!r}" for s in sorted(upward_names(source))]
    return bad


def test_every_package_is_read():
    for package in PACKAGES:
        modules = list((ROOT / package).rglob("*.py"))
        assert len(modules) >= 5, package


@pytest.mark.parametrize("package", PACKAGES)
def test_the_layering_holds(package):
    bad = violations(package)
    assert not bad, "\n".join(bad)


def test_training_is_where_torch_is_imported():
    """The contract is not vacuous: training does import the learning stack."""
    used = set()
    for path in (ROOT / "training").rglob("*.py"):
        used |= {t.split(".")[0] for t in imports(path.read_text(), module_name(path))}
    assert {"torch", "stable_baselines3"} <= used


def test_the_checker_catches_each_kind_of_import(tmp_path):
    """A fake tree with one offence of each kind: every one is reported."""
    (tmp_path / "soccer_env" / "sub").mkdir(parents=True)
    (tmp_path / "agents").mkdir()
    (tmp_path / "soccer_env" / "__init__.py").write_text("import numpy\n")
    (tmp_path / "soccer_env" / "sub" / "__init__.py").write_text(
        "from .. import params\n"
    )
    (tmp_path / "soccer_env" / "lazy.py").write_text(
        "def f():\n    from agents.cli import main\n    return main\n"
    )
    (tmp_path / "soccer_env" / "dyn.py").write_text(
        "import importlib\nM = importlib.import_module('training.train')\n"
    )
    (tmp_path / "soccer_env" / "named.py").write_text(
        "TABLE = {'rollout': 'agents.cli:rollout_main'}\nOK = 'agents'\n"
    )
    (tmp_path / "agents" / "__init__.py").write_text("import torch.nn\nimport pymunk\n")
    (tmp_path / "agents" / "ok.py").write_text("from soccer_env import params\n")
    assert violations("soccer_env", tmp_path) == [
        "soccer_env.dyn imports training.train",
        "soccer_env.dyn names 'training.train'",
        "soccer_env.lazy imports agents.cli",
        "soccer_env.lazy imports agents.cli.main",
        "soccer_env.named names 'agents.cli:rollout_main'",
    ]
    assert violations("agents", tmp_path) == [
        "agents imports pymunk",
        "agents imports torch.nn",
    ]
    assert imports("from .. import params\n", "soccer_env.sub", is_package=True) == {
        "soccer_env",
        "soccer_env.params",
    }
