"""Ablations of the action-map team: the paper's claims as matches.

::

    soccer ablations --config configs/experiments/ablations.toml [--matches N] [--jobs N]
                     [--only NAME ...] [--json OUT.json] [--doc docs/results.md]
                     [--from-json OUT.json] [--log MATCHES.jsonl] [--no-progress]

Each variant is the action-map team with some :class:`~agents.primitives.MapConfig` and
:class:`~agents.arbiter.ArbiterConfig` fields changed (the config's ``[variant.NAME]``
tables). It plays ``matches`` matches against the unchanged team, sides alternating
(the variant is left in even matches), match k seeded ``seed + k``; the matches are
played round-robin over the variants (match k of every variant before match k + 1), so
an interrupted run leaves every variant with about as many matches. ``--log`` appends
each match to a JSON-lines file as it ends and skips the matches already there (an
interrupted run continues); a progress bar with an ETA shows on the console.

Per variant, from the variant's point of view: the mean goal difference per match with
a 95% confidence interval (Student t, ``t_{0.975, n−1}·s/√n``) and the two-sided
p-value of "no effect" (one-sample t test of mean GD = 0: sides alternate, so the
unchanged team against itself has mean 0 by design; the control row tests that); the
p-value adjusted for the number of comparisons (Holm–Bonferroni over the variants other
than the control); descriptively, Δ: the mean per-seed difference between the variant's
goal difference and the control's in the match with the same seed and sides, with its
t interval; W/D/L; and two of the spec's side metrics —
balls the team put out of play (kick-ins, corners and goal kicks awarded to the other
team) and collision cycles of its players (a player in a collision with another player
or the ball, per match). A variant "has an effect" only if its adjusted p-value is below
0.05; otherwise the report says "no evidence of an effect".

The unchanged team against itself is the control: its interval shows the spread that
side and seed alone produce.

Also home of :func:`write_section`, which (re)writes one generated section of a
markdown file between ``<!-- BEGIN generated:KEY -->`` and ``<!-- END generated:KEY -->``
and leaves the hand-written rest alone (``docs/results.md``).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from agents.stats import ci_text, holm, mean_ci_t, one_sample_t
from soccer_env.config import load_toml
from soccer_env.play_modes import CORNER_KICK, GOAL_KICK, KICK_IN, LEFT

#: the restarts that follow a ball out of play (whose side takes them says who put it out)
OUT_MODES = frozenset((*KICK_IN, *CORNER_KICK, *GOAL_KICK))
CONTROL = "control"  # the variant that changes nothing (not a comparison)
ALPHA = 0.05


@dataclass(frozen=True)
class Variant:
    """One ablation: a name, the spec §11 claim it tests, and the changed fields."""

    name: str
    claim: str = ""
    description: str = ""
    maps: dict[str, Any] = field(default_factory=dict)
    arbiter: dict[str, Any] = field(default_factory=dict)

    def policy_kwargs(self) -> dict[str, Any]:
        """Keyword arguments of ``make_policy("action_map", ...)`` (raises ValueError
        naming an unknown field)."""
        from agents.arbiter import ArbiterConfig
        from agents.primitives import MapConfig

        out: dict[str, Any] = {}
        for key, cls, values in (
            ("maps", MapConfig, self.maps),
            ("arbiter", ArbiterConfig, self.arbiter),
        ):
            known = set(cls.__dataclass_fields__)
            bad = sorted(set(values) - known)
            if bad:
                raise ValueError(
                    f"variant {self.name!r}: {cls.__name__} has no field {bad}; "
                    f"known: {sorted(known)}"
                )
            if values:
                conv: dict[str, Any] = {
                    k: tuple(v) if isinstance(v, list) else v for k, v in values.items()
                }
                out[key] = cls(**conv)
        return out


@dataclass
class AblationConfig:
    """Matches per variant and where they are played (``[ablations]``)."""

    name: str = "ablations"
    scenario: str = "3v3"
    matches: int = 20
    seed: int = 0
    jobs: int = 2
    max_cycles: int = 3000
    variants: list[Variant] = field(default_factory=list)

    @classmethod
    def from_toml(cls, path: str | Path) -> AblationConfig:
        data = load_toml(path)
        flat = dict(data.get("ablations", {}))
        known = set(cls.__dataclass_fields__) - {"variants"}
        bad = sorted(set(flat) - known)
        if bad:
            raise ValueError(
                f"{path}: [ablations] has unknown keys {bad}; known: {sorted(known)}"
            )
        variants = []
        for name, table in data.get("variant", {}).items():
            extra = sorted(set(table) - {"claim", "description", "maps", "arbiter"})
            if extra:
                raise ValueError(f"{path}: [variant.{name}] has unknown keys {extra}")
            v = Variant(
                name,
                str(table.get("claim", "")),
                table.get("description", ""),
                dict(table.get("maps", {})),
                dict(table.get("arbiter", {})),
            )
            v.policy_kwargs()  # fail early on a bad field
            variants.append(v)
        if not variants:
            raise ValueError(f"{path}: no [variant.NAME] tables")
        return cls(variants=variants, **flat)


# ---------------------------------------------------------------------------- a match
def play_ablation(
    variant: Variant, scenario: str, seed: int, max_cycles: int
) -> dict[str, Any]:
    """One match of ``variant`` (left for even seeds) against the unchanged team."""
    from agents.match import play_match

    v_side = "left" if seed % 2 == 0 else "right"
    tally = {"out_us": 0, "out_them": 0, "coll_us": 0, "coll_them": 0}
    state: dict[str, Any] = {}

    def count(env: Any) -> None:  # after every step
        sim = env.sim
        if not state:
            state["ours"] = env.roster.side == (1 if v_side == "left" else -1)
            state["mode"] = ""
        ours = state["ours"]
        hit = sim.collided[: len(ours)]
        tally["coll_us"] += int(hit[ours].sum())
        tally["coll_them"] += int(hit[~ours].sum())
        mode = sim.play_mode
        if mode != state["mode"] and mode in OUT_MODES:
            awarded = "left" if mode.side == LEFT else "right"
            tally["out_them" if awarded == v_side else "out_us"] += 1
        state["mode"] = mode

    kw: dict[str, Any] = {f"{v_side}_kwargs": variant.policy_kwargs()}
    res = play_match(
        "action_map", "action_map", scenario, seed, max_cycles, render=count, **kw
    )
    left, right = res["score"]
    gf, ga = (left, right) if v_side == "left" else (right, left)
    return {
        "variant": variant.name,
        "seed": seed,
        "side": v_side,
        "for": int(gf),
        "against": int(ga),
        **tally,
        "cycles": res["cycles"],
        "seconds": res["seconds"],
    }


def _job(args: tuple[Variant, str, int, int]) -> dict[str, Any]:
    return play_ablation(*args)


def summarize(
    cfg: AblationConfig, matches: list[dict[str, Any]]
) -> list[dict[str, Any]]:
    """One row per variant (config order), with t intervals, p-values and the
    Holm-adjusted p-values of the variants other than the control."""
    rows = []
    control = {m["seed"]: m for m in matches if m["variant"] == CONTROL}
    for v in cfg.variants:
        ms = [m for m in matches if m["variant"] == v.name]
        if not ms:
            continue
        gd = np.array([m["for"] - m["against"] for m in ms])
        m, (lo, hi) = mean_ci_t(gd)
        diff = _paired(ms, control) if control and v.name != CONTROL else None
        effect: dict[str, Any] = {"delta": None, "delta_ci95": None, "paired": 0}
        if diff is not None and len(diff):
            d_m, d_ci = mean_ci_t(diff)
            effect = {"delta": d_m, "delta_ci95": list(d_ci), "paired": int(len(diff))}
        p = one_sample_t(gd)
        rows.append(
            {
                "variant": v.name,
                "claim": v.claim,
                "description": v.description,
                "matches": len(ms),
                "gd": m,
                "gd_ci95": [lo, hi],
                "p": p,
                **effect,
                "wdl": [int((gd > 0).sum()), int((gd == 0).sum()), int((gd < 0).sum())],
                "goals_for": int(sum(x["for"] for x in ms)),
                "goals_against": int(sum(x["against"] for x in ms)),
                "out_us": float(np.mean([x["out_us"] for x in ms])),
                "out_them": float(np.mean([x["out_them"] for x in ms])),
                "coll_us": float(np.mean([x["coll_us"] for x in ms])),
                "coll_them": float(np.mean([x["coll_them"] for x in ms])),
            }
        )
    tested = [r for r in rows if r["variant"] != CONTROL]
    for r, p in zip(tested, holm([r["p"] for r in tested])):
        r["p_holm"] = p
    for r in rows:
        r.setdefault("p_holm", None)
    return rows


def _paired(ms: list[dict[str, Any]], control: dict[int, dict[str, Any]]) -> np.ndarray:
    """Per-seed differences of goal difference, variant − control (common seeds)."""
    return np.array(
        [
            (m["for"] - m["against"])
            - (control[m["seed"]]["for"] - control[m["seed"]]["against"])
            for m in ms
            if m["seed"] in control
        ],
        dtype=np.float64,
    )


def verdict(row: dict[str, Any]) -> str:
    """What the matches say about one variant (module docs)."""
    if row["p_holm"] is None:
        return "control"
    if row["p_holm"] < ALPHA:
        return "better" if row["gd"] > 0 else "worse"
    return "no evidence of an effect"


def report(cfg: AblationConfig, rows: list[dict[str, Any]], config_path: str) -> str:
    """The markdown table of :func:`summarize`'s rows."""
    counts = sorted({r["matches"] for r in rows})
    n = str(counts[0]) if len(counts) == 1 else f"{counts[0]}–{counts[-1]}"
    m_tests = sum(r["p_holm"] is not None for r in rows)
    head = (
        f"Generated by `soccer ablations --config {config_path}`: {cfg.scenario}, "
        f"matches of {cfg.max_cycles} cycles, {n} matches per variant against the "
        f"unchanged action-map team (sides alternating, match k seeded {cfg.seed} + k). "
        "GD: the variant's mean goal difference per match, 95% CI (Student t); p: "
        "two-sided one-sample t test of mean GD = 0; p (Holm): adjusted for the "
        f"{m_tests} comparisons (Holm–Bonferroni); a variant has an effect only if p "
        "(Holm) < 0.05. Δ vs control (descriptive): the mean per-seed difference of the "
        "variant's GD and the control's in the match with the same seed and sides, 95% "
        "CI (Student t). Out: balls the team put out of play per match (variant / "
        "unchanged). Coll.: collision cycles of the team's players per match (variant / "
        "unchanged)."
    )
    lines = [
        head,
        "",
        "| claim | variant | matches | GD per match [95% CI] | p | p (Holm) | verdict "
        "| Δ vs control [95% CI] | W/D/L | goals | out | coll. |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        w, d, lo_ = r["wdl"]
        ph = "–" if r["p_holm"] is None else f"{r['p_holm']:.3f}"
        delta = (
            "–"
            if r.get("delta") is None
            else f"{r['delta']:+.2f} {ci_text(r['delta_ci95'])}"
        )
        v = verdict(r)
        v = f"**{v}**" if v in ("better", "worse") else v
        lines.append(
            f"| {r['claim']} | `{r['variant']}`: {r['description']} | {r['matches']} | "
            f"{r['gd']:+.2f} {ci_text(r['gd_ci95'])} | {r['p']:.3f} | {ph} | {v} | {delta} | "
            f"{w}/{d}/{lo_} | {r['goals_for']}:{r['goals_against']} | "
            f"{r['out_us']:.1f} / {r['out_them']:.1f} | "
            f"{r['coll_us']:.0f} / {r['coll_them']:.0f} |"
        )
    return "\n".join(lines)


def _progress(total: int, enabled: bool, desc: str) -> Any:
    """A tqdm bar (with ETA) or ``None`` (disabled, or tqdm is not installed)."""
    if not enabled or total <= 0:
        return None
    try:
        from tqdm import tqdm
    except ModuleNotFoundError:
        return None
    return tqdm(total=total, desc=desc, unit="match", dynamic_ncols=True)


def run(
    cfg: AblationConfig, jobs: int, log: str | Path | None = None, progress: bool = True
) -> list[dict[str, Any]]:
    """Play every variant's matches (round-robin over the variants), ``jobs``
    processes at a time. With ``log``, matches already in that JSON-lines file are
    kept and not replayed, and every new match is appended as it ends."""
    done: list[dict[str, Any]] = []
    if log is not None and Path(log).is_file():
        names = {v.name for v in cfg.variants}
        seeds = {cfg.seed + k for k in range(cfg.matches)}
        for line in Path(log).read_text().splitlines():
            if line.strip():
                m = json.loads(line)
                if m["variant"] in names and m["seed"] in seeds:
                    done.append(m)
    done = unique(done)
    have = {(m["variant"], m["seed"]) for m in done}
    work = [
        (v, cfg.scenario, cfg.seed + k, cfg.max_cycles)
        for k in range(cfg.matches)
        for v in cfg.variants
        if (v.name, cfg.seed + k) not in have
    ]
    bar = _progress(len(work), progress, "ablations")
    out = list(done)

    def finish(m: dict[str, Any]) -> None:
        out.append(m)
        if log is not None:
            with Path(log).open("a") as f:
                f.write(json.dumps(m) + "\n")
        if bar is not None:
            bar.update(1)

    try:
        if jobs <= 1:
            for w in work:
                finish(_job(w))
        else:
            with ProcessPoolExecutor(max_workers=jobs) as ex:
                for m in ex.map(_job, work):
                    finish(m)
    finally:
        if bar is not None:
            bar.close()
    return out


def unique(matches: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The first of every (variant, seed): a match is deterministic, so a repeat (two
    runs appending to one log) is the same match."""
    seen: set[tuple[str, int]] = set()
    out = []
    for m in matches:
        key = (m["variant"], m["seed"])
        if key not in seen:
            seen.add(key)
            out.append(m)
    return out


def load_matches(path: str | Path) -> list[dict[str, Any]]:
    """The matches of a ``--json`` file or of a ``--log`` JSON-lines file (repeats
    dropped)."""
    text = Path(path).read_text()
    try:
        data = json.loads(text)
    except json.JSONDecodeError:
        return unique([json.loads(line) for line in text.splitlines() if line.strip()])
    return unique(data["matches"] if isinstance(data, dict) else [data])


def write_section(path: str | Path, key: str, text: str) -> None:
    """Replace (or append) the generated section ``key`` of the markdown file ``path``."""
    path = Path(path)
    begin, end = f"<!-- BEGIN generated:{key} -->", f"<!-- END generated:{key} -->"
    old = path.read_text() if path.is_file() else ""
    block = f"{begin}\n{text.rstrip()}\n{end}"
    if begin in old and end in old:
        head, rest = old.split(begin, 1)
        _, tail = rest.split(end, 1)
        new = head + block + tail
    else:
        new = (old.rstrip() + "\n\n" if old.strip() else "") + block + "\n"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(new)


# ---------------------------------------------------------------------------- the CLI
def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="soccer ablations", description=__doc__.split("\n\n")[0]
    )
    p.add_argument("--config", required=True, help="configs/experiments/ablations.toml")
    p.add_argument("--matches", type=int, help="override matches per variant")
    p.add_argument("--jobs", type=int, help="override jobs (processes)")
    p.add_argument("--only", nargs="+", metavar="NAME", help="play only these variants")
    p.add_argument("--json", help="write the matches and the summary to this file")
    p.add_argument(
        "--doc", help="(re)write the 'ablations' section of this markdown file"
    )
    p.add_argument(
        "--from-json",
        metavar="FILE",
        help="report the matches of an earlier --json file instead of playing",
    )
    p.add_argument(
        "--log",
        metavar="FILE.jsonl",
        help="append each match here; matches already in it are not replayed",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def main(argv: list[str] | None = None) -> int:
    """``soccer ablations`` (module docs). Returns the exit status."""
    args = build_parser().parse_args(argv)
    try:
        cfg = AblationConfig.from_toml(args.config)
        if args.matches:
            cfg.matches = args.matches
        if args.only:
            names = {v.name for v in cfg.variants}
            bad = sorted(set(args.only) - names)
            if bad:
                raise ValueError(
                    f"--only: no variant {bad}; the config has {sorted(names)}"
                )
            cfg.variants = [v for v in cfg.variants if v.name in args.only]
    except (ValueError, FileNotFoundError) as exc:
        print(f"soccer ablations: {exc}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    if args.from_json:
        matches = load_matches(args.from_json)
        names = {v.name for v in cfg.variants}
        matches = [m for m in matches if m["variant"] in names]
        cfg.matches = max(
            (sum(m["variant"] == n for m in matches) for n in names), default=0
        )
    else:
        matches = run(cfg, args.jobs or cfg.jobs, args.log, not args.no_progress)
    rows = summarize(cfg, matches)
    text = report(cfg, rows, args.config)
    print(text)
    if not args.from_json:
        print(f"\n{len(matches)} matches in {time.perf_counter() - t0:.0f} s")
    if args.json:
        Path(args.json).write_text(
            json.dumps({"summary": rows, "matches": matches}, indent=1)
        )
    if args.doc:
        write_section(args.doc, cfg.name, text)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())


__all__ = [
    "AblationConfig",
    "Variant",
    "main",
    "play_ablation",
    "summarize",
    "verdict",
    "write_section",
]
