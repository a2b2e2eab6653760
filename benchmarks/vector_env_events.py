"""Which events send the batched env's match-steps to Python, under random actions.

Drives ``soccer_env.vector_env`` as ``bench_vector_env.py`` does (its ``vector_runner``:
N matches spread over the first cycles of an episode, pre-drawn uniform random action
arrays) and sorts every match-step by the path it took (``venv.fallbacks``'s codes, read
per step from ``venv._slow``) and, for those that left the compiled cycle, by what
happened in it: the first referee message of the step (``drop_ball``, ``kick_in_l``,
``play_on`` after a kick-off, ``goal_l_1`` ...), else ``episode end`` where the match
ended, else ``(no message: a touch)`` where the ball touched a player, else ``(no
message, MODE)`` with the play mode the step began in. Also counts the automatic resets and the events the
compiled cycle ran itself (``venv.compiled_events``, when the env has it) and the CPU
time of the batched env's ``step`` per match-step (the opponent's decisions left out).

With ``--opponent SPEC`` the matches are those of ``soccer train``'s raw prior instead
(``training.batched_vec_env.BatchedSoccerVecEnv``: the left players uniform random, as
an untrained policy is, the right ones the opponent, e.g. ``action_map``, whose players
chase, dribble and kick the ball, so kicks, touches and set plays come far more often
than under random actions). Usage::

    python benchmarks/vector_env_events.py [--n 512] [--steps 2000] [--scenarios 1v1 11v11]
    python benchmarks/vector_env_events.py --opponent action_map --n 32 --steps 512 --scenarios 1v1
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any, Callable

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_vector_env import vector_runner  # noqa: E402

PATHS = ("FAST", "SLOW_KICK", "SLOW_COMMAND", "SLOW_REFEREE")


def random_matches(scenario: str, n: int, seed: int) -> tuple[Any, Callable[[], None]]:
    """``bench_vector_env``'s runner: the batched env and one step of it."""
    run = vector_runner(scenario, n, seed, time.perf_counter)
    return run.venv, lambda: run(n)  # type: ignore[attr-defined]


def training_matches(
    scenario: str, n: int, seed: int, opponent: str
) -> tuple[Any, Callable[[], None]]:
    """``soccer train``'s raw-prior matches: random learners (left) against
    ``opponent``; the batched env and one step of the SB3 vec env."""
    from training.batched_vec_env import BatchedSoccerVecEnv

    vec = BatchedSoccerVecEnv(scenario, n, opponents=(opponent,))
    vec.seed(seed)
    vec.reset()
    rng = np.random.default_rng(seed)
    space = vec.action_space
    shape = (vec.num_envs, *space.shape)

    def step() -> None:
        vec.step(rng.uniform(space.low, space.high, shape).astype(space.dtype))

    return vec.venv, step


def count_events(
    scenario: str, n: int, steps: int, seed: int, opponent: str | None = None
) -> None:
    if opponent is None:
        venv, step = random_matches(scenario, n, seed)
    else:
        venv, step = training_matches(scenario, n, seed, opponent)
    inner = venv.step
    spent = [0.0]

    def timed_step(actions: Any) -> Any:  # the batched env's own CPU time
        t0 = time.process_time()
        out = inner(actions)
        spent[0] += time.process_time() - t0
        return out

    venv.step = timed_step
    before = venv.fallbacks.copy()
    compiled0 = dict(getattr(venv, "compiled_events", {}))
    by_event: Counter[str] = Counter()
    by_path_event: Counter[tuple[str, str]] = Counter()
    paths = np.zeros(4, dtype=np.int64)
    resets = 0
    for _ in range(steps):
        logs = [venv._sims[m].referee.messages for m in range(n)]  # a list per episode
        marks = [len(log) for log in logs]
        modes = [str(e.sim.play_mode) for e in venv.envs]
        f0 = venv.fallbacks.copy()
        step()  # one vector step
        slow = venv._slow
        paths += venv.fallbacks - f0
        ended = [e.sim.referee.messages is not logs[m] for m, e in enumerate(venv.envs)]
        resets += sum(ended)
        for m in np.flatnonzero(slow).tolist():
            new = logs[m][marks[m] :]
            if new:
                ev = new[0][1]
                ev = ev.rstrip("0123456789").rstrip("_")  # goal_l_2: goal_l
            elif ended[m]:
                ev = "episode end"
            elif venv.state["collided"][m, 0] or (
                venv._overlap[m] and venv._touched[m].any()
            ):
                ev = "(no message: a touch)"
            else:
                ev = f"(no message, {modes[m].removesuffix('_l').removesuffix('_r')})"
            by_event[ev] += 1
            by_path_event[(PATHS[int(slow[m])], ev)] += 1
    total = int(paths.sum())
    n_slow = total - int(paths[0])
    who = "random actions" if opponent is None else f"random learners v {opponent}"
    print(
        f"\n{scenario} ({who}), N = {n}, {steps} steps: {total} match-steps, "
        f"{n_slow} ({100 * n_slow / total:.2f} %) in Python; "
        + ", ".join(f"{PATHS[k]} {int(paths[k])}" for k in range(4))
        + f"; {resets} automatic resets ({100 * resets / total:.3f} % of match-steps)"
    )
    print(
        f"  the batched env's step: {1e6 * spent[0] / total:.2f} µs of CPU per "
        f"match-step ({total / spent[0]:,.0f} match-steps per CPU second)"
    )
    compiled = {
        k: v - compiled0.get(k, 0)
        for k, v in getattr(venv, "compiled_events", {}).items()
    }
    if compiled:
        print(
            "  compiled events: "
            + ", ".join(
                f"{k} {v} ({100 * v / total:.3f} %)" for k, v in compiled.items()
            )
        )
    print(
        f"  {'event':<24}{'match-steps':>12}{'% of Python':>13}{'% of all':>10}   paths"
    )
    for ev, c in by_event.most_common():
        where = ", ".join(
            f"{p} {k}" for (p, e), k in sorted(by_path_event.items()) if e == ev
        )
        print(
            f"  {ev:<24}{c:>12}{100 * c / max(n_slow, 1):>12.1f}%"
            f"{100 * c / total:>9.3f}%   {where}"
        )
    assert (venv.fallbacks - before == paths).all()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=512)
    ap.add_argument("--steps", type=int, default=2000, help="vector steps per scenario")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--scenarios", nargs="+", default=["1v1", "11v11"])
    ap.add_argument(
        "--opponent",
        default=None,
        help="soccer train's raw-prior matches against this policy (e.g. action_map)",
    )
    args = ap.parse_args()
    for sc in args.scenarios:
        count_events(sc, args.n, args.steps, args.seed, args.opponent)


if __name__ == "__main__":
    main()
