"""Every ``soccer`` error is one line on stderr naming the bad thing, with exit status 2;
``soccer --version`` works; a missing extra names the extra to install."""

from __future__ import annotations

import gzip
import json
import subprocess
import sys
from pathlib import Path

import pytest

import soccer_env
from soccer_env.cli import EXTRAS, SUBCOMMANDS, main

from .conftest import REFERENCE


def _fails(capsys, argv: list[str], *needles: str, prefix: str | None = None) -> str:
    """Run ``soccer ARGV``: exit status 2, one line on stderr holding every needle."""
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert err.startswith(prefix or f"soccer {argv[0]}: "), err
    for needle in needles:
        assert needle in err, (needle, err)
    return err


def test_version(capsys):
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"soccer-env {soccer_env.__version__}"


def test_version_of_the_installed_script():
    out = subprocess.run(
        [sys.executable, "-m", "soccer_env.cli", "--version"],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert out.returncode == 0 and out.stdout.startswith("soccer-env ")


def test_unknown_subcommand(capsys):
    _fails(capsys, ["nope"], "'nope'", prefix="soccer: ")


def test_conformance_missing_recording(capsys, tmp_path):
    path = tmp_path / "missing.json.gz"
    _fails(capsys, ["conformance", str(path)], str(path), "No such file")


@pytest.mark.parametrize(
    "name, content",
    [
        ("garbage.json", b"this is not json"),
        ("notgzip.json.gz", b"{}"),
        ("list.json", b"[1, 2]"),
        ("schema.json", json.dumps({"schema": "something-else"}).encode()),
        ("truncated.json.gz", gzip.compress(json.dumps({"schema": "x"}).encode())[:20]),
    ],
)
def test_conformance_malformed_recording(capsys, tmp_path, name, content):
    path = tmp_path / name
    path.write_bytes(content)
    _fails(capsys, ["conformance", str(path)], str(path))


def test_conformance_incomplete_recording(capsys, tmp_path):
    with gzip.open(REFERENCE / "kick.json.gz", "rt") as fh:
        data = json.load(fh)
    del data["scenarios"]
    path = tmp_path / "incomplete.json"
    path.write_text(json.dumps(data))
    _fails(capsys, ["conformance", str(path)], str(path), "'scenarios'")


@pytest.mark.parametrize(
    "argv",
    [
        ["rollout", "--scenario", "{bad}", "--quiet"],
        [
            "eval",
            "--left",
            "chaser",
            "--right",
            "random",
            "--scenario",
            "{bad}",
            "--episodes",
            "1",
        ],
        ["ablations", "--config", "{bad}"],
        ["experiment", "--config", "{bad}"],
        ["train", "--config", "{bad}"],
    ],
    ids=lambda a: a[0],
)
def test_malformed_toml_names_the_file(capsys, tmp_path, argv):
    if argv[0] in ("train", "experiment"):
        pytest.importorskip("stable_baselines3")
    bad = tmp_path / "bad.toml"
    bad.write_text("[env\nteam_size = 3\n")
    argv = [str(bad) if a == "{bad}" else a for a in argv]
    _fails(capsys, argv, str(bad), "not valid TOML")


def test_missing_config_file_names_it(capsys, tmp_path):
    path = tmp_path / "nope.toml"
    _fails(capsys, ["ablations", "--config", str(path)], str(path))


_NO_TRAIN = """
import sys
sys.modules['stable_baselines3'] = None   # the 'train' extra is not installed
sys.modules['sb3_contrib'] = None
from soccer_env.cli import main
sys.exit(main(sys.argv[1:]))
"""


def test_sb3_policy_without_the_train_extra(tmp_path):
    model = (
        Path(__file__).resolve().parents[1]
        / "checkpoints"
        / "1v1_options_maskable_ppo.zip"
    )
    out = subprocess.run(
        [
            sys.executable,
            "-c",
            _NO_TRAIN,
            "rollout",
            "--scenario",
            "1v1",
            "--left",
            f"sb3:{model}",
            "--right",
            "chaser",
            "--cycles",
            "5",
            "--quiet",
        ],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tmp_path,
        check=False,
    )
    assert out.returncode == 2, out.stderr[-2000:]
    err = out.stderr.strip()
    assert len(err.splitlines()) == 1, err
    assert "'train' extra" in err and "pip install 'soccer-env[train]'" in err, err


def test_every_extra_named_exists():
    """The extras the errors name are the extras pyproject.toml declares (rllib is
    another engineer's; it counts once declared)."""
    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover
        import tomli as tomllib
    root = Path(__file__).resolve().parents[1]
    declared = set(
        tomllib.loads((root / "pyproject.toml").read_text())["project"][
            "optional-dependencies"
        ]
    )
    assert set(EXTRAS.values()) - {"rllib"} <= declared


def test_help_of_every_subcommand_exits_0(capsys):
    for name in SUBCOMMANDS:
        with pytest.raises(SystemExit) as exc:
            main([name, "--help"])
        assert exc.value.code == 0, name
        assert f"soccer {name}" in capsys.readouterr().out
