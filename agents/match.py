"""Play one match between two team policies: :func:`play_match`."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any, cast

import soccer_env
from agents.base import Policy
from agents.stats import mean_ci_t


def play_match(
    left: str | Policy | Callable[[Any, str], Policy],
    right: str | Policy | Callable[[Any, str], Policy],
    scenario: str = "3v3",
    seed: int = 0,
    max_cycles: int | None = None,
    *,
    left_kwargs: dict | None = None,
    right_kwargs: dict | None = None,
    render: Callable[[Any], None] | None = None,
    progress: Callable[[int, tuple[int, int]], None] | None = None,
    rcg: str | None = None,
    **env_overrides: Any,
) -> dict[str, Any]:
    """Play a match from kick-off and return its result.

    Args:
        left, right: policy names (see :func:`agents.list_policies`; ``PREFIX:ARG`` such
            as ``sb3:PATH`` included), ready policies (built for an env with the same
            roster; they are reset), or factories ``(env, side) -> policy``.
        scenario: the env scenario (``configs/scenarios``).
        seed: seeds the env (``reset(seed)``) and the policies (left ``seed``, right
            ``seed + 1``).
        max_cycles: steps before truncation (the env's ``max_cycles``; ``None``: the
            scenario's).
        left_kwargs, right_kwargs: extra keyword arguments of :func:`agents.make_policy`.
        render: called with the env after every step (e.g. to collect frames).
        progress: called with (cycle, score) after every step; ``cycle`` is the server
            cycle (the clock of the video, which stands still while the play is stopped
            after a goal), not the number of steps.
        rcg: write the match's rcssserver game log there (``.rcg`` / ``.rcg.gz``; the env's
            ``record_rcg``; ``record_rcl=True`` adds the ``.rcl``).
        **env_overrides: further env configuration (``use_offside=False``, ...).

    Returns:
        ``{"score": (left, right), "goals": [(server cycle, "left"|"right"), ...],
        "cycles": env steps, "clock": the server cycle at the end,
        "left": name, "right": name, "seed": seed, "seconds": wall time}``.
    """
    from agents import make_policy

    if max_cycles is not None:
        env_overrides["max_cycles"] = max_cycles
    if rcg is not None:
        env_overrides["record_rcg"] = rcg
    env = soccer_env.parallel_env(scenario, **env_overrides)
    pols: list[Policy] = []
    for side, pol, kw, s in (
        ("left", left, left_kwargs, seed),
        ("right", right, right_kwargs, seed + 1),
    ):
        if isinstance(pol, str):
            pol = make_policy(pol, env=env, side=side, seed=s, **(kw or {}))
        elif not hasattr(pol, "act") and callable(pol):
            pol = pol(env, side)
        pols.append(cast(Policy, pol))  # names and factories were built above
    lp, rp = pols
    obs, infos = env.reset(seed=seed)
    lp.reset(seed)
    rp.reset(seed + 1)
    goals: list[tuple[int, str]] = []
    score = (0, 0)
    cycles = clock = 0
    t0 = time.perf_counter()
    while env.agents:
        actions = lp.act(obs)
        actions.update(rp.act(obs))
        obs, _, _, _, infos = env.step(actions)
        cycles += 1
        clock = int(env.sim.time) if env.sim is not None else cycles
        if infos:
            new = tuple(next(iter(infos.values()))["score"])
            for side, before, after in (
                ("left", score[0], new[0]),
                ("right", score[1], new[1]),
            ):
                goals.extend([(clock, side)] * (after - before))
            score = new
        if render is not None:
            render(env)
        if progress is not None:
            progress(clock, score)
    return {
        "score": (int(score[0]), int(score[1])),
        "goals": goals,
        "cycles": cycles,
        "clock": clock,
        "left": getattr(lp, "name", str(left)),
        "right": getattr(rp, "name", str(right)),
        "seed": seed,
        "seconds": time.perf_counter() - t0,
    }


def mean_ci95(x: Any) -> tuple[float, tuple[float, float]]:
    """Mean of per-match figures and its 95% Student-t interval (the one CI of the
    project, :func:`agents.stats.mean_ci_t`; NaN bounds for n < 2, printed ``n/a``)."""
    return mean_ci_t(x, alpha=0.05)


__all__ = ["mean_ci95", "play_match"]
