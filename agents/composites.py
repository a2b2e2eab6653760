"""The composite maps of Table 2 ([paper]; spec §5.2), built with MAV, filters and masks.

::

    MovetoSpecloc = MAV(GotoLoc, F1(AvoidOpp_all), F1(AvoidTeam_all), filter(AvoidBall, 15))
    MakeGoal      = filter(MAV(KicktoGoal, DontKicktoOpp_all, DontKicktoTeam_all), ForbiddenSector)
    Pass          = filter(MAV(KicktoTeam_all, DontKicktoOpp_all), ForbiddenSector)
    Dribble       = filter(MAV(KickNear, DontKicktoTeam_all, DontKicktoOpp_all), ForbiddenSector)
    CatchBall     = MAV(GotoBall, F1(AvoidOpp_all), F1(AvoidTeam_all))
    MovetoDefloc  = MAV(GotoDefloc, F1(AvoidOpp_all), F1(AvoidTeam_all))
    Clear         = filter(MAV(KickFar, DontKicktoOpp_all), ForbiddenSector)   (set pieces)

``F1 = filter(·, 10 cycles)`` (the paper's filtered opponent Avoid maps; 10 cycles and the
extension to teammates are [design]). Impulse composites are also multiplied by the
Feasible mask and by an own-goal mask (no impulse whose ball would roll into our goal),
velocity composites by the stamina mask ([design], spec §5.2).

The ablation switches of :class:`~agents.primitives.MapConfig` (spec §11) act here:
``avoid_opp``/``avoid_team`` drop the Avoid maps, ``avoid_boundary`` adds AvoidLoc maps of
the nearest boundary points, ``combine="sum"`` sums the maps instead of MAV,
``use_forbidden_sector=False`` drops that mask, ``propagate=False`` leaves non-reaching
cells without weight. The compiled velocity composite covers the defaults and the
switches it can (:attr:`MapConfig.fusable`); the others use the operator form.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from agents.maps import ActionMap, filter_mask, mav, weights_from_times
from agents.primitives import MapContext


def combine(ctx: MapContext, *maps: ActionMap, name: str) -> ActionMap:
    """MAV [paper], or with ``MapConfig.combine = "sum"`` the sum of the weights (DAMN's
    votes, spec §11 claim 7)."""
    if ctx.cfg.combine == "sum":
        return ActionMap(np.sum([m.weights for m in maps], axis=0), maps[0].grid, name)
    return mav(*maps, name=name)


def _velocity(
    ctx: MapContext, goto: ActionMap, name: str, *extra: ActionMap
) -> ActionMap:
    """The operator form of a velocity composite (the reference of the fused kernel)."""
    c = ctx.cfg
    parts = [
        goto,
        ctx.avoid_group("them", c.t_avoid_opp),
        ctx.avoid_group("us", c.t_avoid_team),
        *extra,
    ]
    if c.avoid_boundary:
        parts.append(ctx.avoid_boundary())
    return filter_mask(combine(ctx, *parts, name=name), ctx.stamina_mask(), name)


def _impulse(ctx: MapContext, m: ActionMap, name: str) -> ActionMap:
    return filter_mask(m, ctx.impulse_mask(), name)


def moveto_specloc(ctx: MapContext, loc: np.ndarray, fused: bool = True) -> ActionMap:
    """Towards a set-piece location; the ball avoided only for hits within 1.5 s."""
    if fused and ctx.cfg.fusable:
        return ctx.velocity_composite("loc", loc, avoid_ball=True).renamed(
            "MovetoSpecloc"
        )
    return _velocity(ctx, ctx.goto_loc(loc), "MovetoSpecloc", _filtered_avoid_ball(ctx))


def _filtered_avoid_ball(ctx: MapContext) -> ActionMap:
    """``filter(AvoidBall, 1.5 s)`` [paper], the time counted from the start of the
    motion (the row's turn cycles added), as for every avoid map [design]."""
    raw = ctx.avoid_ball()
    t = -ctx.cfg.tau * np.log(np.maximum(-raw.weights, 1e-300))
    t = np.where(raw.weights < 0, t, np.inf)
    lim = ctx.cfg.t_avoid_ball + ctx.turn_cycles()[:, None] + 1e-9
    return ActionMap(
        -weights_from_times(np.where(t <= lim, t, np.inf), ctx.cfg.tau),
        raw.grid,
        f"filter(AvoidBall, {ctx.cfg.t_avoid_ball:g})",
    )


def catch_ball(ctx: MapContext, fused: bool = True) -> ActionMap:
    if fused and ctx.cfg.fusable:
        return ctx.velocity_composite("ball").renamed("CatchBall")
    return _velocity(ctx, ctx.goto_ball(), "CatchBall")


def moveto_defloc(ctx: MapContext, loc: np.ndarray, fused: bool = True) -> ActionMap:
    if fused and ctx.cfg.fusable:
        return ctx.velocity_composite("loc", loc).renamed("MovetoDefloc")
    return _velocity(ctx, ctx.goto_defloc(loc), "MovetoDefloc")


def make_goal(ctx: MapContext) -> ActionMap:
    m = combine(
        ctx,
        ctx.kickto_goal(),
        ctx.dont_kickto_opp_all(),
        ctx.dont_kickto_team_all(),
        name="MakeGoal",
    )
    return _impulse(ctx, m, "MakeGoal")


def pass_map(ctx: MapContext) -> ActionMap:
    m = combine(ctx, ctx.kickto_team_all(), ctx.dont_kickto_opp_all(), name="Pass")
    return _impulse(ctx, m, "Pass")


def dribble(ctx: MapContext) -> ActionMap:
    m = combine(
        ctx,
        ctx.kick_near(),
        ctx.dont_kickto_team_all(),
        ctx.dont_kickto_opp_all(),
        name="Dribble",
    )
    return _impulse(ctx, m, "Dribble")


def clear(ctx: MapContext) -> ActionMap:
    m = combine(ctx, ctx.kick_far(), ctx.dont_kickto_opp_all(), name="Clear")
    return _impulse(ctx, m, "Clear")


COMPOSITES: dict[str, Callable[..., ActionMap]] = {
    "MovetoSpecloc": moveto_specloc,
    "MakeGoal": make_goal,
    "Pass": pass_map,
    "Dribble": dribble,
    "CatchBall": catch_ball,
    "MovetoDefloc": moveto_defloc,
    "Clear": clear,
}

__all__ = [
    "COMPOSITES",
    "catch_ball",
    "clear",
    "combine",
    "dribble",
    "make_goal",
    "moveto_defloc",
    "moveto_specloc",
    "pass_map",
]
