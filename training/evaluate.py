"""``soccer eval``: matches between two policies, and a league (Elo) of several.

::

    soccer eval --left sb3:runs/1v1_raw/final.zip --right action_map --scenario 1v1 \\
        --episodes 20 --seed 0 [--json] [--no-progress]
    soccer eval --league action_map chaser random --scenario 1v1 --episodes 4

A POLICY is a registered name (``agents.list_policies()``) or ``sb3:PATH``. In a
two-policy evaluation the sides swap in half of the matches (odd matches: ``--left``
plays on the right); all numbers are from ``--left``'s point of view: wins, draws,
losses, goals for and against, and the mean goal difference per match with a 95%
confidence interval (Student t over the matches; "n/a" for a single match). ``--json``
prints the same as one JSON object. A progress bar with an ETA (on stderr) shows the
matches played (``--no-progress``: none).

League mode plays every pair ``--episodes`` times (sides swapping) and rates the
policies with Elo (K = 32, start 1500, matches in a fixed order), printing one table.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import asdict, dataclass, field
from itertools import combinations
from typing import Any

import numpy as np

import agents
import training.opponents  # noqa: F401  (registers the sb3: prefix without the entry point)
from agents.match import mean_ci95
from agents.stats import ci_text


@dataclass
class MatchResult:
    """One match, from policy A's point of view."""

    goals_for: int
    goals_against: int
    a_side: str
    seed: int
    cycles: int


@dataclass
class Summary:
    """Results of A against B over several matches (module docs)."""

    a: str
    b: str
    scenario: str
    episodes: int
    wins: int
    draws: int
    losses: int
    goals_for: int
    goals_against: int
    goal_diff_mean: float
    goal_diff_ci95: tuple[float, float]
    win_rate: float
    seconds: float
    matches: list[dict[str, Any]] = field(default_factory=list)

    def text(self) -> str:
        ci = ci_text(self.goal_diff_ci95)
        return (
            f"{self.a} vs {self.b} ({self.scenario}, {self.episodes} matches, sides "
            f"swapped in half)\n  W/D/L {self.wins}/{self.draws}/{self.losses}  "
            f"goals {self.goals_for}:{self.goals_against}  goal difference "
            f"{self.goal_diff_mean:+.2f} per match, 95% CI {ci}  "
            f"({self.seconds:.1f} s)"
        )


def play(
    a: str | Any,
    b: str | Any,
    scenario: str,
    seed: int,
    a_side: str = "left",
    max_cycles: int | None = None,
    **overrides: Any,
) -> MatchResult:
    """One match of A (a spec, or a callable ``(env, side) -> policy``) on ``a_side``
    against B (:func:`agents.play_match`); the env is seeded with ``seed``, the left
    policy with ``seed`` and the right one with ``seed + 1``."""
    if max_cycles is not None:
        overrides["max_cycles"] = max_cycles
    left, right = (a, b) if a_side == "left" else (b, a)
    res = agents.play_match(left, right, scenario, seed, **overrides)
    l, r = res["score"]
    gf, ga = (l, r) if a_side == "left" else (r, l)
    return MatchResult(int(gf), int(ga), a_side, seed, int(res["cycles"]))


def evaluate(
    a: str | Any,
    b: str | Any,
    scenario: str = "1v1",
    episodes: int = 10,
    seed: int = 0,
    max_cycles: int | None = None,
    a_name: str | None = None,
    b_name: str | None = None,
    progress: bool = False,
    **overrides: Any,
) -> Summary:
    """Play ``episodes`` matches, A on the left in the even ones (match k seed:
    ``seed + 2k``), and summarise them from A's point of view (``progress``: a tqdm
    bar on stderr)."""
    if episodes < 1:
        raise ValueError(f"episodes must be >= 1, got {episodes}")
    t0 = time.perf_counter()
    bar = progress_bar(episodes, progress, "soccer eval", "match")
    results = []
    for k in range(episodes):
        results.append(
            play(
                a,
                b,
                scenario,
                seed + 2 * k,
                "left" if k % 2 == 0 else "right",
                max_cycles,
                **overrides,
            )
        )
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    gd = np.array([r.goals_for - r.goals_against for r in results])
    m, ci = mean_ci95(gd)
    return Summary(
        a=a_name or str(a),
        b=b_name or str(b),
        scenario=scenario,
        episodes=episodes,
        wins=int((gd > 0).sum()),
        draws=int((gd == 0).sum()),
        losses=int((gd < 0).sum()),
        goals_for=sum(r.goals_for for r in results),
        goals_against=sum(r.goals_against for r in results),
        goal_diff_mean=m,
        goal_diff_ci95=ci,
        win_rate=float((gd > 0).mean()),
        seconds=time.perf_counter() - t0,
        matches=[asdict(r) for r in results],
    )


def progress_bar(total: int, enabled: bool, desc: str, unit: str) -> Any:
    """A tqdm bar with an ETA on stderr, or ``None`` (disabled or no tqdm)."""
    if not enabled or total <= 0:
        return None
    try:
        from tqdm import tqdm
    except ModuleNotFoundError:
        return None
    return tqdm(total=total, desc=desc, unit=unit, dynamic_ncols=True, leave=False)


def league(
    policies: list[str],
    scenario: str = "1v1",
    episodes: int = 2,
    seed: int = 0,
    max_cycles: int | None = None,
    k_factor: float = 32.0,
    progress: bool = False,
    **overrides: Any,
) -> list[dict[str, Any]]:
    """Round robin; Elo ratings (start 1500) updated match by match. Returns rows sorted
    by rating: ``policy, elo, played, wins, draws, losses, goals_for, goals_against``."""
    if len(set(policies)) < 2:
        raise ValueError(
            f"a league needs at least two different policies, got {policies}"
        )
    rows: dict[str, dict[str, Any]] = {
        p: {
            "policy": p,
            "elo": 1500.0,
            "played": 0,
            "wins": 0,
            "draws": 0,
            "losses": 0,
            "goals_for": 0,
            "goals_against": 0,
        }
        for p in policies
    }
    pairs = list(combinations(policies, 2))
    bar = progress_bar(len(pairs) * episodes, progress, "soccer eval --league", "match")
    for n, (a, b) in enumerate(pairs):
        for k in range(episodes):
            if bar is not None:
                bar.update(1)
            r = play(
                a,
                b,
                scenario,
                seed + 1000 * n + 2 * k,
                "left" if k % 2 == 0 else "right",
                max_cycles,
                **overrides,
            )
            ra, rb = rows[a], rows[b]
            s = (
                1.0
                if r.goals_for > r.goals_against
                else 0.5
                if r.goals_for == r.goals_against
                else 0.0
            )
            e = 1.0 / (1.0 + 10 ** ((rb["elo"] - ra["elo"]) / 400.0))
            ra["elo"] += k_factor * (s - e)
            rb["elo"] -= k_factor * (s - e)
            for row, gf, ga in (
                (ra, r.goals_for, r.goals_against),
                (rb, r.goals_against, r.goals_for),
            ):
                row["played"] += 1
                row["goals_for"] += gf
                row["goals_against"] += ga
                row["wins" if gf > ga else "draws" if gf == ga else "losses"] += 1
    if bar is not None:
        bar.close()
    return sorted(rows.values(), key=lambda r: -r["elo"])


def league_text(rows: list[dict[str, Any]]) -> str:
    """The league table as text."""
    w = max(8, *(len(r["policy"]) for r in rows))
    out = [
        f"{'policy':<{w}}  {'elo':>7}  {'P':>3}  {'W':>3}  {'D':>3}  {'L':>3}  {'GF':>4}  {'GA':>4}"
    ]
    for r in rows:
        out.append(
            f"{r['policy']:<{w}}  {r['elo']:7.1f}  {r['played']:3d}  {r['wins']:3d}  "
            f"{r['draws']:3d}  {r['losses']:3d}  {r['goals_for']:4d}  "
            f"{r['goals_against']:4d}"
        )
    return "\n".join(out)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="soccer eval", description=__doc__.split("\n\n")[0]
    )
    p.add_argument("--left", help="policy A: a registered name or sb3:PATH")
    p.add_argument("--right", help="policy B")
    p.add_argument(
        "--league", nargs="+", metavar="POLICY", help="rate several policies (Elo)"
    )
    p.add_argument("--scenario", default="1v1", help="env scenario (default 1v1)")
    p.add_argument(
        "--episodes", type=int, default=10, help="matches (per pair in a league)"
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--max-cycles", type=int, default=None, help="truncate matches earlier"
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def main(argv: list[str] | None = None) -> int:
    """``soccer eval`` (module docs). Returns the exit status."""
    args = build_parser().parse_args(argv)
    try:
        if args.league:
            rows = league(
                args.league,
                args.scenario,
                args.episodes,
                args.seed,
                args.max_cycles,
                progress=not args.no_progress,
            )
            print(
                json.dumps({"league": rows, "scenario": args.scenario})
                if args.json
                else league_text(rows)
            )
            return 0
        if not args.left or not args.right:
            print(
                "soccer eval: give --left and --right, or --league P1 P2 ...",
                file=sys.stderr,
            )
            return 2
        s = evaluate(
            args.left,
            args.right,
            args.scenario,
            args.episodes,
            args.seed,
            args.max_cycles,
            progress=not args.no_progress,
        )
    except (ValueError, FileNotFoundError) as exc:
        print(f"soccer eval: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(asdict(s)) if args.json else s.text())
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())


__all__ = [
    "MatchResult",
    "Summary",
    "evaluate",
    "league",
    "league_text",
    "main",
    "mean_ci95",
    "play",
]
