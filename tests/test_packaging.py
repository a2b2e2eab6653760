"""The package works outside the checkout: what the wheel holds, what ``import
soccer_env`` registers, and (slow) a wheel built from an sdist, installed into a fresh
virtual environment, playing a match through every kind of CLI command.

The slow test runs with ``python -m pytest -q -m slow tests/test_packaging.py`` (a
line of ``.ci/run``).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import tarfile
import zipfile
from pathlib import Path

import pytest

from .conftest import REFERENCE, ROOT

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
CODE = ("soccer_env", "agents", "training")


def _clean_env() -> dict[str, str]:
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in ("PYTHONPATH", "NUMBA_CACHE_DIR")
    }
    env["PYTHONNOUSERSITE"] = "1"
    return env


def test_every_package_and_config_dir_is_listed():
    """The explicit package list covers every code package and data folder of the tree."""
    st = PYPROJECT["tool"]["setuptools"]
    found = {
        ".".join(p.parent.relative_to(ROOT).parts)
        for top in CODE
        for p in (ROOT / top).rglob("__init__.py")
    }
    data = {
        ".".join(p.relative_to(ROOT).parts)
        for top in CODE
        for p in (ROOT / top).rglob("*")
        if p.is_dir()
        and p.name != "__pycache__"
        and not (p / "__init__.py").exists()
        and any(p.glob("*.toml"))
    }
    assert found | data | {"soccer_env.configs"} == set(st["packages"])
    assert st["package-dir"]["soccer_env.configs"] == "configs"
    tomls = sorted(
        p.relative_to(ROOT / "configs") for p in (ROOT / "configs").rglob("*.toml")
    )
    assert tomls and all(len(p.parts) == 2 for p in tomls), (
        "package-data takes */*.toml"
    )


def test_license_is_mit_spdx():
    assert PYPROJECT["project"]["license"] == "MIT"
    text = (ROOT / "LICENSE").read_text()
    assert text.startswith("MIT License") and "WITHOUT WARRANTY OF ANY KIND" in text
    assert PYPROJECT["project"]["license-files"] == ["LICENSE"]


def test_version_has_one_source():
    import soccer_env

    assert PYPROJECT["project"]["dynamic"] == ["version"]
    attr = PYPROJECT["tool"]["setuptools"]["dynamic"]["version"]["attr"]
    assert attr == "soccer_env.__version__"
    assert re.fullmatch(r"\d+\.\d+\.\d+", soccer_env.__version__)


_REGISTRY_CHECK = """
import sys
import gymnasium, pettingzoo
import soccer_env
loaded = sorted(m for m in sys.modules if m.split('.')[0] in ('agents', 'training'))
assert not loaded, loaded
p = pettingzoo.make('parallel', 'soccer_env/Soccer-v0', scenario='3v3', max_cycles=3)
assert type(p).__name__ == 'SoccerParallelEnv', type(p)
g = gymnasium.make('soccer_env/SoccerSingleAgent-v0', scenario='1v1', opponents='chaser',
                   max_cycles=3)
obs, _ = g.reset(seed=0)
assert g.observation_space.contains(obs)
assert type(g.unwrapped).__name__ == 'SoccerGymEnv', type(g.unwrapped)
try:
    gymnasium.make('soccer_env/Soccer-v0')
except gymnasium.error.Error:
    pass
else:
    raise AssertionError('soccer_env/Soccer-v0 names the PettingZoo env only')
print('ok')
"""


def test_import_soccer_env_registers_both_envs_under_distinct_ids(tmp_path):
    """``import soccer_env`` alone: the PettingZoo env and the single-agent Gymnasium env,
    two ids, and neither ``agents`` nor ``training`` imported by the import itself."""
    out = subprocess.run(
        [sys.executable, "-c", _REGISTRY_CHECK],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert out.returncode == 0, out.stderr[-3000:]
    assert out.stdout.strip() == "ok"


def _copy_source(dst: Path) -> Path:
    ignore = shutil.ignore_patterns(
        ".git",
        ".ci-venv",
        ".venv",
        "runs",
        "build",
        "dist",
        "__pycache__",
        "*.egg-info",
        "tests",
        "docs",
        "checkpoints",
        "maps",
        "*.mp4",
        "*.gif",
    )
    shutil.copytree(ROOT, dst, ignore=ignore)
    return dst


def _run(
    cmd: list[str], cwd: Path, timeout: float = 600
) -> subprocess.CompletedProcess:
    out = subprocess.run(
        cmd,
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
        env=_clean_env(),
    )
    assert out.returncode == 0, f"{cmd}:\n{out.stdout[-2000:]}\n{out.stderr[-3000:]}"
    return out


@pytest.mark.slow
def test_wheel_from_sdist_in_a_fresh_venv_plays_a_match(tmp_path):
    """sdist -> wheel -> fresh venv (the dependencies from this interpreter's
    site-packages, no network): the installed package, not the checkout, knows the
    scenarios, plays a match and runs the CLI commands from an unrelated folder."""
    src = _copy_source(tmp_path / "src")
    dist = tmp_path / "dist"
    _run(
        [
            sys.executable,
            "-c",
            f"from setuptools import build_meta as b; b.build_sdist({str(dist)!r})",
        ],
        src,
    )
    (sdist,) = dist.glob("soccer_env-*.tar.gz")
    with tarfile.open(sdist) as tf:
        names = tf.getnames()
    assert any(n.endswith("configs/scenarios/3v3.toml") for n in names)
    assert any(n.endswith("/LICENSE") for n in names)
    _run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(dist),
            str(sdist),
        ],
        tmp_path,
    )
    (wheel,) = dist.glob("soccer_env-*.whl")
    inside = zipfile.ZipFile(wheel).namelist()
    for needed in (
        "soccer_env/configs/scenarios/3v3.toml",
        "soccer_env/configs/server/reference.toml",
        "soccer_env/configs/env/default.toml",
        "agents/scenes/fig1_goto.toml",
    ):
        assert needed in inside, needed
    venv = tmp_path / "venv"
    _run([sys.executable, "-m", "venv", str(venv)], tmp_path)
    py, soccer = venv / "bin" / "python", venv / "bin" / "soccer"
    # the dependencies: this interpreter's site-packages, after the venv's own (a path
    # line in a .pth adds the folder without running its .pth files: no editable finder)
    site = _run(
        [str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        tmp_path,
    ).stdout.strip()
    outer = [p for p in sys.path if p.endswith(("site-packages", "dist-packages"))]
    Path(site, "_outer_site.pth").write_text("\n".join(outer) + "\n")
    _run(
        [
            str(py),
            "-m",
            "pip",
            "install",
            "-q",
            "--no-index",
            "--no-build-isolation",
            str(wheel),
        ],
        tmp_path,
    )
    work = tmp_path / "elsewhere"
    work.mkdir()
    check = (
        "import soccer_env, agents, training, sys\n"
        "from soccer_env.scenarios import CONFIG_DIR, list_scenarios\n"
        "for m in (soccer_env, agents, training):\n"
        f"    assert m.__file__.startswith({str(venv)!r}), m.__file__\n"
        f"assert str(CONFIG_DIR).startswith({str(venv)!r}), CONFIG_DIR\n"
        "assert '3v3' in list_scenarios() and '11v11' in list_scenarios()\n"
        "env = soccer_env.parallel_env('3v3', max_cycles=20)\n"
        "obs, _ = env.reset(seed=0)\n"
        "while env.agents:\n"
        "    env.step({a: env.action_space(a).sample() for a in env.agents})\n"
        "print('played')\n"
    )
    out = _run(
        [
            str(soccer),
            "rollout",
            "--scenario",
            "3v3",
            "--left",
            "action_map",
            "--right",
            "chaser",
            "--cycles",
            "40",
            "--quiet",
        ],
        work,
    )
    assert out.stderr.count("compiling kernels, once per install") == 1, out.stderr
    assert re.search(r"action_map \(yellow\) \d+ - \d+ chaser \(red\)", out.stdout), (
        out.stdout
    )
    _run([str(py), "-c", check], work)
    out = _run([str(soccer), "warmup"], work)
    assert re.search(r"kernels: \d+ in .*; \d+ compiled now", out.stdout), out.stdout
    assert str(venv) in out.stdout  # the cache is the installed package's
    out = _run([str(soccer), "rollout", "--cycles", "5", "--quiet"], work)
    assert "compiling kernels" not in out.stderr, out.stderr
    out = _run([str(soccer), "--version"], work)
    assert out.stdout.strip().startswith("soccer-env ")
    _run(
        [
            str(soccer),
            "eval",
            "--left",
            "chaser",
            "--right",
            "random",
            "--scenario",
            "1v1",
            "--episodes",
            "2",
            "--max-cycles",
            "20",
        ],
        work,
    )
    _run([str(soccer), "conformance", str(REFERENCE / "kick.json.gz")], work)
    _run(
        [
            str(soccer),
            "rollout",
            "--scenario",
            "1v1",
            "--cycles",
            "20",
            "--quiet",
            "--rcg",
            "m.rcg",
        ],
        work,
    )
    out = _run([str(soccer), "replay", "m.rcg"], work)
    assert "20 shows" in out.stdout, out.stdout
    _run(
        [
            str(soccer),
            "maps",
            "--scenario",
            "1v1",
            "--cycle",
            "3",
            "--player",
            "left_1",
            "--out",
            "maps",
            "--maps",
            "GotoBall",
            "--name",
            "m.png",
        ],
        work,
    )
    assert (work / "maps" / "m.png").is_file()
    for name in (
        "rollout",
        "maps",
        "ablations",
        "train",
        "eval",
        "experiment",
        "conformance",
        "warmup",
    ):
        _run([str(soccer), name, "--help"], work)
