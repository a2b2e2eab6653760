"""Simulator throughput: cycles/s with random commands, both collision models.

Prints cycles per second of ``Simulator.step`` driven by random main commands (dash,
turn, kick, in random mixes) for 1v1, 3v3 and 11v11, with the "rcss" and the "pymunk"
collision model, and beside them a bare pymunk loop over the same bodies (ball, players,
four posts) stepped with the same sub-step length, in the same run. Single process, one
core. Usage::

    python benchmarks/bench_simulator.py [--cycles 20000] [--seed 0]
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
import pymunk

from soccer_env import ServerParams, Simulator
from soccer_env.simulator import DASH, KICK, NOOP, TURN

SIZES = (1, 3, 11)


def kickoff_positions(n: int, rng: np.random.Generator) -> np.ndarray:
    """Players spread over their own halves (left team x < 0)."""
    xs = rng.uniform(-50.0, -2.0, size=n)
    ys = rng.uniform(-30.0, 30.0, size=n)
    return np.stack((xs, ys), axis=1)


def make_sim(n: int, model: str, seed: int, crowded: bool = False) -> Simulator:
    sim = Simulator(
        ServerParams(collision_model=model),
        n_left=n,
        n_right=n,
        rng=seed,
        play_mode="play_on",
    )
    rng = np.random.default_rng(seed)
    sim.pos[1 : 1 + n] = kickoff_positions(n, rng)
    sim.pos[1 + n :] = -kickoff_positions(n, rng)
    if crowded:  # everybody within a few metres of the ball: contacts every cycle
        sim.pos[1:] = rng.uniform(-0.6 * n, 0.6 * n, size=(2 * n, 2))
    sim.pos[0] = (0.0, 0.0)
    sim.collisions()
    return sim


def random_commands(n_players: int, cycles: int, rng: np.random.Generator):
    kind = rng.choice(
        np.array([NOOP, DASH, DASH, DASH, TURN, KICK]), size=(cycles, n_players)
    )
    a0 = np.where(
        kind == TURN,
        rng.uniform(-180, 180, kind.shape),
        rng.uniform(0, 100, kind.shape),
    )
    a1 = rng.uniform(-180, 180, size=kind.shape)
    return kind, a0, a1


def bench_sim(
    n: int, model: str, cycles: int, seed: int, crowded: bool = False
) -> tuple[float, float]:
    """Cycles/s and the fraction of cycles that needed pymunk's solver."""
    sim = make_sim(n, model, seed, crowded)
    kind, a0, a1 = random_commands(
        sim.n_players, cycles, np.random.default_rng(seed + 1)
    )
    for c in range(100):  # warm-up: numba's compiled kernels are loaded on first use
        sim.act(kind[c], a0[c], a1[c])
        sim.step()
    world = sim._pymunk
    solver0 = world.solver_cycles if world is not None else 0
    t0 = time.perf_counter()
    for c in range(cycles):
        sim.act(kind[c], a0[c], a1[c])
        # the ball is pulled back to the nearest player now and then, so kicks happen
        if c % (5 if crowded else 50) == 0:
            j = int(np.argmin(((sim.pos[1:] - sim.pos[0]) ** 2).sum(axis=1)))
            sim.pos[0] = sim.pos[1 + j] + (0.5, 0.0)
        sim.step()
    rate = cycles / (time.perf_counter() - t0)
    solver = (world.solver_cycles - solver0) if world is not None else 0
    return rate, solver / cycles


def bench_bare_pymunk(n: int, cycles: int, seed: int, substep_length: float) -> float:
    """The same bodies in a bare pymunk Space, random velocities, fixed sub-steps."""
    p = ServerParams()
    rng = np.random.default_rng(seed)
    space = pymunk.Space()
    space.collision_slop = 1e-4
    bodies = []
    for k in range(1 + 2 * n):
        mass, r = (
            (p.ball_weight, p.ball_size) if k == 0 else (p.player_weight, p.player_size)
        )
        b = pymunk.Body(mass, float("inf"))
        s = pymunk.Circle(b, r)
        s.elasticity = 0.5
        b.position = tuple(rng.uniform(-50, 50, 2))
        space.add(b, s)
        bodies.append(b)
    for x, y in p.goal_post_positions:
        space.add(pymunk.Circle(space.static_body, 0.06, offset=(x, y)))
    # sub-steps for a typical cycle: the ball at 1 m/cycle, as the pymunk model picks them
    substeps = max(2, math.ceil(2.0 * 1.0 / substep_length))
    dt = 0.1 / substeps
    t0 = time.perf_counter()
    for _ in range(cycles):
        for b in bodies:
            b.velocity = tuple(rng.uniform(-10, 10, 2))
        for _ in range(substeps):
            space.step(dt)
        for b in bodies:
            _ = b.position, b.velocity
    return cycles / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=int, default=20000)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    length = ServerParams().pymunk_substep_length
    print(
        f"{'match':<7}{'rcss c/s':>12}{'pymunk c/s':>12}{'solver cycles':>15}"
        f"{'bare pymunk c/s':>17}"
    )
    for n in SIZES:
        rcss, _ = bench_sim(n, "rcss", args.cycles, args.seed)
        pm, frac = bench_sim(n, "pymunk", args.cycles, args.seed)
        bare = bench_bare_pymunk(n, max(args.cycles // 10, 200), args.seed, length)
        print(f"{f'{n}v{n}':<7}{rcss:>12,.0f}{pm:>12,.0f}{frac:>14.1%} {bare:>17,.0f}")
    print(
        "crowded: all players within 0.6·n m of the ball, the ball fed to them every 5 cycles"
    )
    for n in SIZES:
        rcss, _ = bench_sim(n, "rcss", args.cycles, args.seed, crowded=True)
        pm, frac = bench_sim(n, "pymunk", args.cycles, args.seed, crowded=True)
        print(f"{f'{n}v{n}':<7}{rcss:>12,.0f}{pm:>12,.0f}{frac:>14.1%}")
    print(
        f"(solver cycles: share of cycles in which a contact sent the pymunk model to "
        f"pymunk's solver; bare pymunk: the same bodies stepped with "
        f"{max(2, math.ceil(2.0 / length))} sub-steps every cycle, no game logic)"
    )


if __name__ == "__main__":
    main()
