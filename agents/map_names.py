"""Maps by name: evaluate map expressions for one player (``soccer maps``, the docs).

Names are those of Table 1 and Table 2 (``GotoBall``, ``AvoidOpp_2``, ``KicktoTeam_3``,
``DontKicktoOpp_all``, ``MakeGoal`` ...), the masks ``ForbiddenSector``, ``Feasible``
and ``Stamina``, and two operators::

    MAV(EXPR, EXPR, ...)   filter(EXPR, T)   filter(EXPR, MASK)   Avoid(EXPR) (= −EXPR)

Indices are uniform numbers within the team (``GotoTeam_2`` is our player 2,
``AvoidOpp_1`` the opponents' player 1). ``GotoLoc`` is the set-piece spot, ``GotoDefloc``
the default location.
"""

from __future__ import annotations

import re

import numpy as np

from agents import composites
from agents.arbiter import specloc
from agents.maps import ActionMap, avoid_map, dont_map, filter_mask, filter_time, mav
from agents.primitives import MapContext

PRIMITIVE_VELOCITY = (
    "GotoBall",
    "AvoidBall",
    "GotoLoc",
    "AvoidLoc",
    "GotoDefloc",
    "AvoidDefloc",
    "AvoidTeam_all",
    "AvoidOpp_all",
)
PRIMITIVE_IMPULSE = (
    "KicktoGoal",
    "KickNear",
    "KickFar",
    "DontKicktoGoal",
    "DontKickNear",
    "DontKickFar",
    "KicktoTeam_all",
    "DontKicktoTeam_all",
    "DontKicktoOpp_all",
)
MASKS = ("ForbiddenSector", "Feasible", "Stamina")
COMPOSITE_VELOCITY = ("MovetoSpecloc", "CatchBall", "MovetoDefloc")
COMPOSITE_IMPULSE = ("MakeGoal", "Pass", "Dribble", "Clear")

_INDEXED = re.compile(
    r"^(GotoTeam|AvoidTeam|GotoOpp|AvoidOpp|KicktoTeam|KicktoOpp|"
    r"DontKicktoTeam|DontKicktoOpp)_(\d+)$"
)


class MapNames:
    """Evaluates map expressions in one player's :class:`MapContext`.

    Args:
        ctx: the player's context.
        defloc: its default location (for GotoDefloc / MovetoDefloc).
    """

    def __init__(self, ctx: MapContext, defloc: np.ndarray) -> None:
        self.ctx = ctx
        ctx.exact_opponents = True
        self.defloc = np.asarray(defloc, dtype=np.float64)
        self.specloc = specloc(ctx.world)

    def names(self, impulse: bool | None = None) -> list[str]:
        """Every primitive and composite name available in this situation."""
        w, k = self.ctx.world, self.ctx.k
        vel = list(PRIMITIVE_VELOCITY)
        vel += [f"GotoTeam_{j + 1}" for j in range(w.n_us) if j != k]
        vel += [f"GotoOpp_{q + 1}" for q in range(w.n_them)]
        imp = list(PRIMITIVE_IMPULSE)
        imp += [f"KicktoTeam_{j + 1}" for j in range(w.n_us) if j != k]
        imp += [f"KicktoOpp_{q + 1}" for q in range(w.n_them)]
        if impulse is None:
            return (
                vel
                + list(COMPOSITE_VELOCITY)
                + imp
                + list(MASKS)
                + list(COMPOSITE_IMPULSE)
            )
        return (
            imp + list(COMPOSITE_IMPULSE) if impulse else vel + list(COMPOSITE_VELOCITY)
        )

    def __call__(self, expr: str) -> ActionMap:
        expr = expr.strip()
        m = re.match(r"^(MAV|filter|Avoid)\((.*)\)$", expr, re.DOTALL)
        if m:
            args = _split(m.group(2))
            if m.group(1) == "Avoid":
                if len(args) != 1:
                    raise ValueError(f"Avoid takes one map, got {expr!r}")
                inner = self(args[0])
                return ActionMap(-inner.weights, inner.grid, expr)
            if m.group(1) == "MAV":
                return mav(*[self(a) for a in args], name=expr)
            if len(args) != 2:
                raise ValueError(f"filter takes two arguments, got {expr!r}")
            inner = self(args[0])
            try:
                return filter_time(inner, float(args[1]), self.ctx.cfg.tau, name=expr)
            except ValueError:
                return filter_mask(inner, self(args[1]).weights, name=expr)
        return self._name(expr)

    def _name(self, name: str) -> ActionMap:
        c = self.ctx
        cfg = c.cfg
        simple = {
            "GotoBall": c.goto_ball,
            "AvoidBall": c.avoid_ball,
            "GotoLoc": lambda: c.goto_loc(self.specloc),
            "AvoidLoc": lambda: c.avoid_loc(self.specloc),
            "GotoDefloc": lambda: c.goto_defloc(self.defloc),
            "AvoidDefloc": lambda: c.avoid_defloc(self.defloc),
            "AvoidTeam_all": lambda: c.avoid_group("us", cfg.t_avoid_team),
            "AvoidOpp_all": lambda: c.avoid_group("them", cfg.t_avoid_opp),
            "KicktoGoal": c.kickto_goal,
            "KickNear": c.kick_near,
            "KickFar": c.kick_far,
            "DontKicktoGoal": c.dont_kickto_goal,
            "DontKickNear": c.dont_kick_near,
            "DontKickFar": c.dont_kick_far,
            "KicktoTeam_all": c.kickto_team_all,
            "DontKicktoTeam_all": c.dont_kickto_team_all,
            "DontKicktoOpp_all": c.dont_kickto_opp_all,
            "ForbiddenSector": lambda: ActionMap(
                c.forbidden_sector(), c.igrid, "ForbiddenSector"
            ),
            "Feasible": lambda: ActionMap(c.feasible(), c.igrid, "Feasible"),
            "Stamina": lambda: ActionMap(c.stamina_mask(), c.vgrid, "Stamina"),
            "MovetoSpecloc": lambda: composites.moveto_specloc(c, self.specloc),
            "MovetoDefloc": lambda: composites.moveto_defloc(c, self.defloc),
            "CatchBall": lambda: composites.catch_ball(c),
            "MakeGoal": lambda: composites.make_goal(c),
            "Pass": lambda: composites.pass_map(c),
            "Dribble": lambda: composites.dribble(c),
            "Clear": lambda: composites.clear(c),
        }
        if name in simple:
            return simple[name]()
        m = _INDEXED.match(name)
        if not m:
            raise ValueError(
                f"unknown map {name!r}; known: {self.names()} and MAV(...), "
                f"filter(..., T|MASK)"
            )
        kind, idx = m.group(1), int(m.group(2)) - 1
        w = c.world
        team = kind.endswith("Team")
        n = w.n_us if team else w.n_them
        if not 0 <= idx < n or (team and idx == c.k):
            raise ValueError(f"{name}: no such {'teammate' if team else 'opponent'}")
        table = {
            "GotoTeam": c.goto_team,
            "AvoidTeam": c.avoid_team,
            "GotoOpp": c.goto_opp,
            "AvoidOpp": c.avoid_opp,
            "KicktoTeam": c.kickto_team,
            "KicktoOpp": c.kickto_opp,
            "DontKicktoTeam": c.dont_kickto_team,
            "DontKicktoOpp": c.dont_kickto_opp,
        }
        return table[kind](idx)


def _split(s: str) -> list[str]:
    """Split top-level comma-separated arguments."""
    out, depth, cur = [], 0, ""
    for ch in s:
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
        if ch == "," and depth == 0:
            out.append(cur)
            cur = ""
        else:
            cur += ch
    out.append(cur)
    return [a.strip() for a in out if a.strip()]


__all__ = [
    "COMPOSITE_IMPULSE",
    "COMPOSITE_VELOCITY",
    "MASKS",
    "MapNames",
    "avoid_map",
    "dont_map",
]
