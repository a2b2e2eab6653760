"""The checkpoints in ``checkpoints/`` load by their ``sb3:`` spec, build the prior their
sidecar names (the team's maps where it says ``prior_maps = "team"``) and play."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

pytest.importorskip("sb3_contrib")

import soccer_env  # noqa: E402
from agents import play_match  # noqa: E402
from agents.primitives import MapConfig  # noqa: E402
from training.opponents import SB3TeamPolicy  # noqa: E402

CHECKPOINTS = Path(__file__).resolve().parents[1] / "checkpoints"
ZIPS = sorted(CHECKPOINTS.glob("*.zip"))


def test_every_shipped_checkpoint_is_documented():
    readme = (CHECKPOINTS / "README.md").read_text()
    assert ZIPS, "no shipped checkpoints"
    for z in ZIPS:
        assert (CHECKPOINTS / f"{z.stem}.json").is_file(), f"{z.name} has no sidecar"
        assert f"`{z.name}`" in readme, f"checkpoints/README.md does not name {z.name}"


@pytest.mark.parametrize("path", ZIPS, ids=[z.stem for z in ZIPS])
def test_a_shipped_checkpoint_builds_its_sidecars_prior_and_plays(path):
    meta = json.loads((CHECKPOINTS / f"{path.stem}.json").read_text())
    scenario = meta["scenario"]
    env = soccer_env.parallel_env(scenario)
    policy = SB3TeamPolicy(env, "left", path)
    assert policy.prior.name == meta["prior"]
    if meta["prior"] in ("options", "grid", "maps_obs"):
        want = MapConfig() if meta.get("prior_maps") == "team" else MapConfig.fast()
        assert policy.prior.map_cfg == want, path.name
    res = play_match(f"sb3:{path}", "action_map", scenario=scenario, max_cycles=30)
    assert sum(res["score"]) >= 0


def test_the_learned_1v1_player_runs_the_teams_maps():
    """``1v1.zip`` was fine-tuned with the team's maps: its sidecar must say so, or
    ``sb3:checkpoints/1v1.zip`` would play with the fast grids and lose its lead."""
    meta = json.loads((CHECKPOINTS / "1v1.json").read_text())
    assert (meta["prior"], meta.get("prior_maps")) == ("options", "team")
