"""The ablation runner (agents/ablations.py) and the generated-section writer."""

from __future__ import annotations

import pytest

from agents.ablations import (
    AblationConfig,
    Variant,
    main,
    play_ablation,
    summarize,
    write_section,
)
from soccer_env.scenarios import CONFIG_DIR

CONFIG = CONFIG_DIR / "experiments" / "ablations.toml"


def test_the_shipped_config_parses_and_every_variant_builds():
    cfg = AblationConfig.from_toml(CONFIG)
    names = [v.name for v in cfg.variants]
    assert "control" in names and "no_avoid_opp" in names and "boundary" in names
    for v in cfg.variants:
        kw = v.policy_kwargs()
        assert set(kw) <= {"maps", "arbiter"}
        assert bool(kw) == (v.name != "control")


def test_a_bad_field_names_the_variant_and_the_field(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("[variant.x]\nmaps = { avoid_oponents = false }\n")
    with pytest.raises(ValueError, match=r"variant 'x'.*avoid_oponents"):
        AblationConfig.from_toml(p)
    p.write_text("[ablations]\nmatchez = 3\n[variant.x]\n")
    with pytest.raises(ValueError, match="matchez"):
        AblationConfig.from_toml(p)
    assert main(["--config", str(CONFIG), "--only", "nope"]) == 2


def test_a_short_match_counts_goals_and_side_metrics():
    v = Variant("no_avoid", maps={"avoid_opp": False})
    m = play_ablation(v, "1v1", seed=1, max_cycles=300)
    assert m["side"] == "right" and m["cycles"] == 300
    # the variant played right (odd seed): its goals are the right team's of the same match
    from agents.match import play_match

    same = play_match(
        "action_map", "action_map", "1v1", 1, 300, right_kwargs=v.policy_kwargs()
    )
    assert (m["against"], m["for"]) == tuple(same["score"])
    cfg = AblationConfig(variants=[v], matches=1)
    (row,) = summarize(cfg, [m])
    assert row["gd"] == m["for"] - m["against"]
    assert row["matches"] == 1


def test_write_section_replaces_only_its_block(tmp_path):
    doc = tmp_path / "r.md"
    doc.write_text("# Results\n\nhand-written\n")
    write_section(doc, "a", "first")
    write_section(doc, "b", "other")
    write_section(doc, "a", "second")
    text = doc.read_text()
    assert text.startswith("# Results\n\nhand-written\n")
    assert "second" in text and "first" not in text and "other" in text
    assert text.count("BEGIN generated:a") == 1
