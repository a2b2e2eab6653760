"""agents.stats: Student-t quantiles and tests, Holm's correction; the ablations'
verdicts and resumable match log (issue 10, item 5)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from agents.ablations import AblationConfig, Variant, run, summarize, verdict
from agents.stats import holm, mean_ci_t, one_sample_t, t_cdf, t_ppf, welch_t


@pytest.mark.parametrize(
    "df, q975", [(1, 12.7062), (2, 4.3027), (4, 2.7764), (9, 2.2622), (99, 1.9842)]
)
def test_t_quantiles_match_the_tables(df, q975):
    assert t_ppf(0.975, df) == pytest.approx(q975, abs=1e-4)
    assert t_cdf(t_ppf(0.3, df), df) == pytest.approx(0.3, abs=1e-10)


def test_the_t_interval_is_wider_than_the_normal_one_for_few_seeds():
    x = [0.2, -0.1, 0.5, 0.3, 0.0]
    m, (lo, hi) = mean_ci_t(x)
    s = float(np.std(x, ddof=1))
    assert m == pytest.approx(0.18)
    assert hi - m == pytest.approx(2.7764 * s / math.sqrt(5), rel=1e-4)


def test_tests_and_holm():
    rng = np.random.default_rng(0)
    assert one_sample_t(rng.normal(1.0, 1.0, 200)) < 1e-6
    assert one_sample_t([1, -1, 1, -1]) == pytest.approx(1.0)
    t, df, p = welch_t([1.0, 2.0, 3.0], [1.5, 2.5, 3.5, 4.5])
    assert t < 0 and 2 < df < 5 and 0.3 < p < 1.0
    assert holm([0.01, 0.04, 0.03, 0.5]) == pytest.approx([0.04, 0.09, 0.09, 0.5])


def _m(name, seed, gf, ga):
    return {
        "variant": name,
        "seed": seed,
        "side": "left",
        "for": gf,
        "against": ga,
        "out_us": 0,
        "out_them": 0,
        "coll_us": 0,
        "coll_them": 0,
    }


def test_verdicts_use_the_corrected_p_value():
    cfg = AblationConfig(variants=[Variant("control"), Variant("a"), Variant("b")])
    ms = [_m("control", k, k % 2, (k + 1) % 2) for k in range(40)]
    ms += [_m("a", k, 2, 0) if k % 5 else _m("a", k, 0, 1) for k in range(40)]
    ms += [_m("b", k, 1, 0) if k % 2 else _m("b", k, 0, 1) for k in range(40)]
    rows = {r["variant"]: r for r in summarize(cfg, ms)}
    assert verdict(rows["control"]) == "control" and rows["control"]["p_holm"] is None
    assert verdict(rows["a"]) == "better"
    assert verdict(rows["b"]) == "no evidence of an effect"
    assert rows["a"]["p_holm"] == pytest.approx(2 * rows["a"]["p"])
    assert (
        rows["b"]["delta"] == 0.0 and rows["b"]["paired"] == 40
    )  # same matches as control
    assert rows["a"]["delta"] == pytest.approx(rows["a"]["gd"] - rows["control"]["gd"])


def test_the_match_log_lets_an_interrupted_run_continue(tmp_path):
    log = tmp_path / "m.jsonl"
    v = Variant("control")
    cfg = AblationConfig(scenario="1v1", variants=[v], matches=1, max_cycles=50)
    first = run(cfg, 1, log, progress=False)
    assert len(first) == 1 and len(log.read_text().splitlines()) == 1
    cfg.matches = 2
    second = run(cfg, 1, log, progress=False)
    assert [m["seed"] for m in second] == [0, 1]
    assert json.loads(log.read_text().splitlines()[0]) == first[0]
    assert len(log.read_text().splitlines()) == 2  # match 0 was not replayed
