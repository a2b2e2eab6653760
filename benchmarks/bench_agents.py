"""Benchmark of the action-map team: decision time per cycle and a full match.

Usage::

    python benchmarks/bench_agents.py                 # 11v11: decisions + a full match
    python benchmarks/bench_agents.py --cycles 500 --no-match
    python benchmarks/bench_agents.py --grid fast     # the reduced 36x6 / 36x9 grids
    python benchmarks/bench_agents.py --batched-only  # only the 1v1 decide_many figure

Measures, on one core (numba and BLAS pinned to one thread):

* the decision time of ``policy.act(observations)`` per cycle for one team of 11 and for
  both teams (22 players), over ``--cycles`` cycles of an action_map v action_map 11v11
  match from kick-off: median, p90, mean, max;
* a full 11v11 match, action_map v action_map, end to end (env included): until the
  referee's time_over after two halves of 3000 cycles.

* the training loop's case: ``decide_many`` of the action-map teams of ``--matches``
  recorded 1v1 matches (action_map v chaser and v random, from kick-off, ``--replay``
  cycles each), replayed from a reset: CPU µs per decision (all, kickable ball, not),
  and a digest of every command sent, so that two versions of the code can be checked
  for identical decisions (same digest) as well as timed.

Targets: 22 players' decisions ≤ 5 ms per cycle (median); the match ≤ 60 s.
"""

from __future__ import annotations

import os

for _var in (
    "NUMBA_NUM_THREADS",
    "OMP_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
):
    os.environ.setdefault(_var, "1")

import argparse
import platform
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import agents
import soccer_env
from agents.primitives import MapConfig


def _stats(ms: np.ndarray) -> str:
    return (
        f"median {np.median(ms):6.2f} ms   p90 {np.percentile(ms, 90):6.2f} ms   "
        f"mean {ms.mean():6.2f} ms   max {ms.max():6.2f} ms"
    )


def decisions(cycles: int, seed: int, maps: MapConfig) -> dict[str, np.ndarray]:
    """Per-cycle decision times (ms) of the left team and of both teams."""
    env = soccer_env.parallel_env("11v11", max_cycles=cycles + 10)
    left = agents.make_policy("action_map", env=env, side="left", seed=seed, maps=maps)
    right = agents.make_policy(
        "action_map", env=env, side="right", seed=seed + 1, maps=maps
    )
    obs, _ = env.reset(seed=seed)
    left.reset(seed)
    right.reset(seed + 1)
    t_left, t_both, c_left, c_both, kicks = [], [], [], [], []
    clock, cpu = time.perf_counter, time.thread_time
    for _ in range(cycles):
        t0, u0 = clock(), cpu()
        a = left.act(obs)
        t1, u1 = clock(), cpu()
        a.update(right.act(obs))
        t2, u2 = clock(), cpu()
        t_left.append(t1 - t0)
        t_both.append(t2 - t0)
        c_left.append(u1 - u0)
        c_both.append(u2 - u0)
        kicks.append(
            any(
                d.task in ("MakeGoal", "Pass", "Dribble", "Clear", "SpecialSituation")
                and d.cell is not None
                and d.map is not None
                and d.map.kind == "impulse"
                for p in (left, right)
                for d in p.last.values()
            )
        )
        obs, *_ = env.step(a)
        if not env.agents:
            break
    return {
        "left": 1e3 * np.array(t_left),
        "both": 1e3 * np.array(t_both),
        "cpu_left": 1e3 * np.array(c_left),
        "cpu_both": 1e3 * np.array(c_both),
        "kick": np.array(kicks),
    }


def full_match(seed: int, maps: MapConfig) -> dict:
    env = soccer_env.parallel_env("11v11")
    left = agents.make_policy("action_map", env=env, side="left", seed=seed, maps=maps)
    right = agents.make_policy(
        "action_map", env=env, side="right", seed=seed + 1, maps=maps
    )
    t0, c0 = time.perf_counter(), time.process_time()
    obs, _ = env.reset(seed=seed)
    left.reset(seed)
    right.reset(seed + 1)
    steps = 0
    while env.agents:
        a = left.act(obs)
        a.update(right.act(obs))
        obs, *_ = env.step(a)
        steps += 1
    return {
        "seconds": time.perf_counter() - t0,
        "cpu": time.process_time() - c0,
        "steps": steps,
        "score": env.score,
        "clock": env.sim.time,
        "mode": env.sim.play_mode,
    }


def record_1v1(matches: int, cycles: int, seed: int) -> list[list[dict]]:
    """Observation dicts of ``matches`` 1v1 matches, action_map (left) v chaser (even
    matches) or random (odd), ``cycles`` cycles each from kick-off."""
    recs = []
    for i in range(matches):
        env = soccer_env.parallel_env("1v1", max_cycles=cycles)
        left = agents.make_policy("action_map", env=env, side="left", seed=seed + i)
        opp = "chaser" if i % 2 == 0 else "random"
        right = agents.make_policy(opp, env=env, side="right", seed=seed + i)
        obs, _ = env.reset(seed=seed + i)
        left.reset(seed + i)
        right.reset(seed + i)
        rec = []
        while env.agents:
            rec.append({a: o.copy() for a, o in obs.items()})
            a = left.act(obs)
            a.update(right.act(obs))
            obs, *_ = env.step(a)
        recs.append(rec)
    return recs


def batched_1v1(recs: list[list[dict]], seed: int, maps: MapConfig) -> dict:
    """``decide_many`` over the recorded matches, replayed from a reset: CPU time per
    decision and a digest of the commands."""
    import hashlib

    from agents.action_map import decide_many

    envs = [soccer_env.parallel_env("1v1") for _ in recs]
    teams = [
        agents.make_policy("action_map", env=e, side="left", seed=seed, maps=maps)
        for e in envs
    ]
    for t in teams:
        t.reset(seed)
    h = hashlib.sha256()
    cpu = time.thread_time
    dt, kick = [], []
    for c in range(max(len(r) for r in recs)):
        live = [i for i, r in enumerate(recs) if c < len(r)]
        obs = [recs[i][c] for i in live]
        u0 = cpu()
        out = decide_many([teams[i] for i in live], obs)
        dt.append(cpu() - u0)
        n = sum(len(o) for o in out)
        kick.append(
            (
                n,
                sum(
                    bool(teams[i].world.us_kickable.any())
                    for i in live
                    if teams[i].world is not None
                ),
            )
        )
        for o in out:
            for a in sorted(o):
                v = o[a]
                if isinstance(v, np.ndarray):
                    v = (v.dtype.str, v.shape, v.tobytes())
                h.update(f"{a}:{v!r};".encode())
    n_dec = np.array([k[0] for k in kick], dtype=float)
    n_kick = np.array([k[1] for k in kick], dtype=float)
    t = np.array(dt)
    return {
        "us_per_decision": 1e6 * t.sum() / max(n_dec.sum(), 1.0),
        "decisions": int(n_dec.sum()),
        "kickable_share": float(n_kick.sum() / max(n_dec.sum(), 1.0)),
        "cycles": len(t),
        "digest": h.hexdigest()[:16],
    }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--cycles", type=int, default=1500, help="cycles of decision timing")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--grid", choices=("default", "fast"), default="default")
    p.add_argument("--no-match", action="store_true", help="skip the full match")
    p.add_argument("--matches", type=int, default=8, help="1v1 matches of decide_many")
    p.add_argument("--replay", type=int, default=600, help="cycles per 1v1 match")
    p.add_argument(
        "--batched-only", action="store_true", help="only the 1v1 decide_many figure"
    )
    p.add_argument("--repeats", type=int, default=3, help="replays of the 1v1 record")
    args = p.parse_args(argv)
    maps = MapConfig() if args.grid == "default" else MapConfig.fast()
    print(
        f"python {platform.python_version()}, numpy {np.__version__}, "
        f"{platform.processor() or platform.machine()}, {os.cpu_count()} cpus; "
        f"grids {maps.vgrid.n_dir}x{maps.vgrid.n_speed} / {maps.igrid.n_dir}x"
        f"{maps.igrid.n_mag}"
    )
    t0 = time.perf_counter()
    decisions(5, args.seed, maps)  # compile / load the numba cache
    print(f"warm-up (numba cache): {time.perf_counter() - t0:.1f} s")
    recs = record_1v1(args.matches, args.replay, args.seed)
    runs = [batched_1v1(recs, args.seed, maps) for _ in range(args.repeats)]
    r0 = runs[0]
    us = sorted(r["us_per_decision"] for r in runs)
    print(
        f"decide_many, {args.matches} recorded 1v1 matches x {r0['cycles']} cycles "
        f"({r0['decisions']} decisions, {r0['kickable_share']:.0%} with a kickable "
        f"ball), {args.repeats} replays: cpu us per decision min {us[0]:.0f}, median "
        f"{us[len(us) // 2]:.0f}; commands digest {r0['digest']}"
    )
    if len({r["digest"] for r in runs}) != 1:
        print("  WARNING: the replays sent different commands")
    load = os.getloadavg() if hasattr(os, "getloadavg") else (float("nan"),) * 3
    print("  (load average %.2f %.2f %.2f)" % load)
    if args.batched_only:
        return 0
    d = decisions(args.cycles, args.seed, maps)
    n = len(d["both"])
    print(f"decision time per cycle over {n} cycles of action_map v action_map 11v11:")
    print(f"  one team (11 players):   wall {_stats(d['left'])}")
    print(f"                           cpu  {_stats(d['cpu_left'])}")
    print(f"  both teams (22 players): wall {_stats(d['both'])}")
    print(f"                           cpu  {_stats(d['cpu_both'])}")
    k = d["kick"]
    if k.any() and (~k).any():
        print(
            f"  22 players, cycles with a kick decision ({k.mean():.0%}): "
            f"{_stats(d['both'][k])}"
        )
        print(f"  22 players, cycles without:               {_stats(d['both'][~k])}")
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(
        f"  (load average {load:.2f}: wall times include other processes' share of the "
        f"cores; cpu = this thread's CPU time)"
    )
    med = float(np.median(d["both"]))
    print(f"  target 22 players <= 5 ms median: {'met' if med <= 5.0 else 'NOT met'}")
    if not args.no_match:
        m = full_match(args.seed, maps)
        print(
            f"full 11v11 match action_map v action_map: {m['steps']} steps (server clock "
            f"{m['clock']}, {m['mode']}), score {m['score'][0]}-{m['score'][1]}, "
            f"{m['seconds']:.1f} s end to end, {m['cpu']:.1f} s cpu "
            f"({1e3 * m['seconds'] / max(m['steps'], 1):.2f} ms/step)"
        )
        print(f"  target <= 60 s: {'met' if m['seconds'] <= 60.0 else 'NOT met'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
