"""The README's Python examples run as written; it says which extra each command needs,
how to get the CPU-only torch wheel, and CI runs its test command; the docs and the
commands' help texts stand on their own (no files outside the repository, no issue
numbers, no sections of specifications a reader cannot open, no reStructuredText
markup in help, every default shown).

The slow test (commands run with no extra installed) runs with ``python -m pytest -q -m
slow tests/test_packaging.py tests/test_readme.py`` (a line of ``.ci/run``)."""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
from pathlib import Path

import pytest

from soccer_env.cli import SUBCOMMANDS, main

from .conftest import REFERENCE, ROOT

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

README = (ROOT / "README.md").read_text()
CPU_INDEX = "--index-url https://download.pytorch.org/whl/cpu"


def test_readme_python_blocks_run():
    blocks = re.findall(r"```python\n(.*?)```", README, flags=re.DOTALL)
    assert blocks
    for block in blocks:
        exec(compile(block, "README.md", "exec"), {})


def test_readme_shows_both_registered_envs():
    code = "\n".join(re.findall(r"```python\n(.*?)```", README, flags=re.DOTALL))
    assert 'pettingzoo.make("parallel", "soccer_env/Soccer-v0"' in code
    assert 'gymnasium.make("soccer_env/SoccerSingleAgent-v0"' in code


def _extras_table() -> dict[str, str]:
    """command text -> extra, from the table of the README's Install section."""
    section = README.split("## Install", 1)[1].split("\n## ", 1)[0]
    rows = re.findall(r"^\| (.+?) \| `?([a-z]+)`? \|$", section, flags=re.MULTILINE)
    return {cmd: extra for cmd, extra in rows if cmd != "command"}


def test_readme_names_the_extra_of_every_command():
    table = _extras_table()
    declared = set(
        tomllib.loads((ROOT / "pyproject.toml").read_text())["project"][
            "optional-dependencies"
        ]
    )
    assert set(table.values()) - {"none"} <= declared, table
    listed = " ".join(table)
    missing = [name for name in SUBCOMMANDS if f"`soccer {name}" not in listed]
    assert not missing, f"the README's Install table does not name soccer {missing}"


def test_readme_says_how_to_get_the_cpu_torch_wheel():
    assert f"pip install torch {CPU_INDEX}" in README


def test_ci_runs_the_readme_test_command():
    (command,) = [
        ln
        for ln in re.findall(r"```bash\n(.*?)```", README, flags=re.DOTALL)
        if "pytest" in ln
    ]
    ci = (ROOT / ".ci" / "run").read_text()
    assert command.strip() in ci.splitlines()
    assert CPU_INDEX in command
    assert (
        "python -m pytest -q -m slow tests/test_packaging.py tests/test_readme.py"
        in ci.splitlines()
    )


_NO_EXTRAS = """
import sys
for m in ("torch", "stable_baselines3", "sb3_contrib", "tensorboard", "rich", "ray",
          "matplotlib", "PIL", "pygame", "imageio", "imageio_ffmpeg", "tqdm"):
    sys.modules[m] = None                  # no extra installed
from soccer_env.cli import main
sys.exit(main(sys.argv[1:]))
"""


def _bare(argv: list[str], cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", _NO_EXTRAS, *argv],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )


@pytest.mark.slow
def test_commands_without_an_extra_work_bare_and_the_others_name_theirs(tmp_path):
    """What the README's table says: the 'none' rows run with no extra installed; the
    others stop with one line naming their extra."""
    ok = [
        ["rollout", "--scenario", "1v1", "--cycles", "5", "--quiet", "--rcg", "m.rcg"],
        [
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
            "5",
        ],
        ["conformance", str(REFERENCE / "kick.json.gz")],
    ]
    for argv in ok:
        out = _bare(argv, tmp_path)
        assert out.returncode == 0, (argv, out.stderr[-2000:])
    need = {
        "render": [
            "rollout",
            "--scenario",
            "1v1",
            "--cycles",
            "3",
            "--quiet",
            "--video",
            "m.gif",
        ],
        "maps": [
            "maps",
            "--scenario",
            "1v1",
            "--cycle",
            "1",
            "--player",
            "left_1",
            "--out",
            "maps",
        ],
        "train": ["train", "--config", "smoke"],
    }
    table = _extras_table()
    for extra, argv in need.items():
        assert any(
            f"`soccer {argv[0]}" in cmd and e == extra for cmd, e in table.items()
        )
        out = _bare(argv, tmp_path)
        err = out.stderr.strip()
        assert out.returncode == 2 and len(err.splitlines()) == 1, (argv, err[-2000:])
        assert f"soccer-env[{extra}]" in err, (argv, err)


# --------------------------------------------------------------------------- standalone
FORBIDDEN = {
    "a file outside the repository": re.compile(r"\.\./|\bshared/|/work/shared"),
    "an issue number": re.compile(r"\b[Ii]ssues?\s*#?\d"),
    "a section of a specification": re.compile(r"§|\bspec\s+section"),
}


def _docs() -> list[Path]:
    files = [
        ROOT / "README.md",
        *sorted((ROOT / "docs").rglob("*.md")),
        *sorted((ROOT / "configs").rglob("*.toml")),
    ]
    return files + [p for p in [ROOT / "checkpoints" / "README.md"] if p.exists()]


def _offences(text: str) -> list[str]:
    return [
        f"{what}: {m.group(0)!r}"
        for what, rx in FORBIDDEN.items()
        for m in rx.finditer(text)
    ]


def test_docs_stand_on_their_own():
    bad = {}
    for path in _docs():
        found = _offences(path.read_text())
        if found:
            bad[str(path.relative_to(ROOT))] = found
    assert not bad, bad


def _helps(monkeypatch, capsys) -> dict[str, tuple[str, list[argparse.ArgumentParser]]]:
    """Every subcommand's ``--help`` through ``soccer``, and the parsers it built."""
    parsers: list[argparse.ArgumentParser] = []
    parse_args, parse_known = (
        argparse.ArgumentParser.parse_args,
        argparse.ArgumentParser.parse_known_args,
    )

    def record(self, *a, **k):
        parsers.append(self)
        return parse_known(self, *a, **k)

    monkeypatch.setattr(argparse.ArgumentParser, "parse_known_args", record)
    out = {}
    for name in SUBCOMMANDS:
        parsers.clear()
        try:
            with pytest.raises(SystemExit):
                main([name, "--help"])
        except BaseException:  # noqa: BLE001 - main returned (an extra is missing)
            capsys.readouterr()
            continue
        out[name] = (capsys.readouterr().out, [p for p in parsers if p.add_help])
    assert parse_args  # unchanged
    return out


def test_help_texts_are_plain_and_show_defaults(monkeypatch, capsys):
    helps = _helps(monkeypatch, capsys)
    assert {"rollout", "eval", "conformance", "warmup"} <= set(helps)
    for name, (text, parsers) in helps.items():
        assert "``" not in text and not re.search(r":(func|mod|class|meth):`", text), (
            name
        )
        assert not _offences(text), (name, _offences(text))
        assert parsers, name
        fmt = parsers[-1].formatter_class(prog=parsers[-1].prog)
        for action in parsers[-1]._actions:
            default = action.default
            if (
                not action.option_strings
                or action.help == argparse.SUPPRESS
                or any(default is v for v in (None, False, argparse.SUPPRESS))
                or default == []
                or action.nargs == 0
            ):
                continue
            fmt_help = fmt._format_action(action)
            assert "default" in fmt_help.lower(), (
                name,
                action.option_strings,
                fmt_help,
            )
