"""Ablations of the action-map team: the paper's claims (spec §11) as matches.

::

    soccer ablations --config configs/experiments/ablations.toml [--matches N] [--jobs N]
                     [--only NAME ...] [--json OUT.json] [--doc docs/results.md]
                     [--from-json OUT.json]

Each variant is the action-map team with some :class:`~agents.primitives.MapConfig` and
:class:`~agents.arbiter.ArbiterConfig` fields changed (the config's ``[variant.NAME]``
tables). It plays ``matches`` matches against the unchanged team, sides alternating
(the variant is left in even matches), match k seeded ``seed + k``. Per variant, from
the variant's point of view: the mean goal difference per match with a 95% confidence
interval (normal approximation, ``1.96·s/√n``), W/D/L, and two of the spec's side
metrics — balls the team put out of play (kick-ins, corners and goal kicks awarded to
the other team) and collision cycles of its players (a player in a collision with
another player or the ball, per match).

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

from agents.match import mean_ci95

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

OUT_MODES = ("kick_in", "corner_kick", "goal_kick")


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
        for key, cls, values in (("maps", MapConfig, self.maps),
                                 ("arbiter", ArbiterConfig, self.arbiter)):  # fmt: skip
            known = set(cls.__dataclass_fields__)
            bad = sorted(set(values) - known)
            if bad:
                raise ValueError(
                    f"variant {self.name!r}: {cls.__name__} has no field {bad}; "
                    f"known: {sorted(known)}"
                )
            if values:
                conv = {k: tuple(v) if isinstance(v, list) else v for k, v in values.items()}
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
        with Path(path).open("rb") as f:
            data = tomllib.load(f)
        flat = dict(data.get("ablations", {}))
        known = set(cls.__dataclass_fields__) - {"variants"}
        bad = sorted(set(flat) - known)
        if bad:
            raise ValueError(f"{path}: [ablations] has unknown keys {bad}; known: {sorted(known)}")
        variants = []
        for name, table in data.get("variant", {}).items():
            extra = sorted(set(table) - {"claim", "description", "maps", "arbiter"})
            if extra:
                raise ValueError(f"{path}: [variant.{name}] has unknown keys {extra}")
            v = Variant(name, str(table.get("claim", "")), table.get("description", ""),
                        dict(table.get("maps", {})), dict(table.get("arbiter", {})))  # fmt: skip
            v.policy_kwargs()  # fail early on a bad field
            variants.append(v)
        if not variants:
            raise ValueError(f"{path}: no [variant.NAME] tables")
        return cls(variants=variants, **flat)


# ---------------------------------------------------------------------------- a match
def play_ablation(variant: Variant, scenario: str, seed: int, max_cycles: int) -> dict[str, Any]:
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
        if mode != state["mode"] and mode.startswith(OUT_MODES):
            awarded = "left" if mode.endswith("_l") else "right"
            tally["out_them" if awarded == v_side else "out_us"] += 1
        state["mode"] = mode

    kw = {f"{v_side}_kwargs": variant.policy_kwargs()}
    res = play_match("action_map", "action_map", scenario, seed, max_cycles, render=count, **kw)
    left, right = res["score"]
    gf, ga = (left, right) if v_side == "left" else (right, left)
    return {"variant": variant.name, "seed": seed, "side": v_side, "for": int(gf),
            "against": int(ga), **tally, "cycles": res["cycles"],
            "seconds": res["seconds"]}  # fmt: skip


def _job(args: tuple[Variant, str, int, int]) -> dict[str, Any]:
    return play_ablation(*args)


def summarize(cfg: AblationConfig, matches: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """One row per variant (config order)."""
    rows = []
    for v in cfg.variants:
        ms = [m for m in matches if m["variant"] == v.name]
        if not ms:
            continue
        gd = np.array([m["for"] - m["against"] for m in ms])
        m, (lo, hi) = mean_ci95(gd)
        rows.append({
            "variant": v.name, "claim": v.claim, "description": v.description,
            "matches": len(ms), "gd": m, "gd_ci95": [lo, hi],
            "wdl": [int((gd > 0).sum()), int((gd == 0).sum()), int((gd < 0).sum())],
            "goals_for": int(sum(x["for"] for x in ms)),
            "goals_against": int(sum(x["against"] for x in ms)),
            "out_us": float(np.mean([x["out_us"] for x in ms])),
            "out_them": float(np.mean([x["out_them"] for x in ms])),
            "coll_us": float(np.mean([x["coll_us"] for x in ms])),
            "coll_them": float(np.mean([x["coll_them"] for x in ms])),
        })  # fmt: skip
    return rows


def report(cfg: AblationConfig, rows: list[dict[str, Any]], config_path: str) -> str:
    """The markdown table of :func:`summarize`'s rows."""
    head = (
        f"Generated by `soccer ablations --config {config_path}`: {cfg.scenario}, "
        f"{cfg.matches} matches per variant against the unchanged action-map team (sides "
        f"alternating, seeds {cfg.seed}…{cfg.seed + cfg.matches - 1}). GD: the variant's "
        "mean goal difference per match, 95% CI (normal approximation). Out: balls the "
        "team put out of play per match (variant / unchanged). Coll.: collision cycles "
        "of the team's players per match (variant / unchanged)."
    )
    lines = [
        head,
        "",
        "| claim | variant | GD per match [95% CI] | W/D/L | goals | out | coll. |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lo, hi = r["gd_ci95"]
        sig = " **(CI excludes 0)**" if r["matches"] > 1 and (lo > 0 or hi < 0) else ""
        w, d, lo_ = r["wdl"]
        lines.append(
            f"| {r['claim']} | `{r['variant']}`: {r['description']} | {r['gd']:+.2f} "
            f"[{lo:+.2f}, {hi:+.2f}]{sig} | {w}/{d}/{lo_} | {r['goals_for']}:"
            f"{r['goals_against']} | {r['out_us']:.1f} / {r['out_them']:.1f} | "
            f"{r['coll_us']:.0f} / {r['coll_them']:.0f} |"
        )
    return "\n".join(lines)


def run(cfg: AblationConfig, jobs: int) -> list[dict[str, Any]]:
    """Play every variant's matches, ``jobs`` processes at a time."""
    work = [(v, cfg.scenario, cfg.seed + k, cfg.max_cycles)
            for v in cfg.variants for k in range(cfg.matches)]  # fmt: skip
    if jobs <= 1:
        return [_job(w) for w in work]
    with ProcessPoolExecutor(max_workers=jobs) as ex:
        return list(ex.map(_job, work))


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
    p = argparse.ArgumentParser(prog="soccer ablations", description=__doc__.split("\n\n")[0])
    p.add_argument("--config", required=True, help="configs/experiments/ablations.toml")
    p.add_argument("--matches", type=int, help="override matches per variant")
    p.add_argument("--jobs", type=int, help="override jobs (processes)")
    p.add_argument("--only", nargs="+", metavar="NAME", help="play only these variants")
    p.add_argument("--json", help="write the matches and the summary to this file")
    p.add_argument("--doc", help="(re)write the 'ablations' section of this markdown file")
    p.add_argument("--from-json", metavar="FILE",
                   help="report the matches of an earlier --json file instead of playing")  # fmt: skip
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
                raise ValueError(f"--only: no variant {bad}; the config has {sorted(names)}")
            cfg.variants = [v for v in cfg.variants if v.name in args.only]
    except (ValueError, FileNotFoundError) as exc:
        print(f"soccer ablations: {exc}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    if args.from_json:
        matches = json.loads(Path(args.from_json).read_text())["matches"]
        names = {v.name for v in cfg.variants}
        matches = [m for m in matches if m["variant"] in names]
        cfg.matches = max((sum(m["variant"] == n for m in matches) for n in names), default=0)
    else:
        matches = run(cfg, args.jobs or cfg.jobs)
    rows = summarize(cfg, matches)
    text = report(cfg, rows, args.config)
    print(text)
    if not args.from_json:
        print(f"\n{len(matches)} matches in {time.perf_counter() - t0:.0f} s")
    if args.json:
        Path(args.json).write_text(json.dumps({"summary": rows, "matches": matches}, indent=1))
    if args.doc:
        write_section(args.doc, cfg.name, text)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())


__all__ = ["AblationConfig", "Variant", "main", "play_ablation", "summarize", "write_section"]
