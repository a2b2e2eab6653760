from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / "tests" / "data" / "rcss_reference"
PHYSICS_FILES = [
    REFERENCE / f"{name}.json.gz"
    for name in ("ball_roll", "kick", "dash", "turn", "stamina", "collision")
]


@pytest.fixture(scope="session")
def physics_files() -> list[Path]:
    return PHYSICS_FILES
