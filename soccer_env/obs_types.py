"""Observation kind ``"full_types"``: the full observation and every player's type.

With heterogeneous player types (the env's ``player_types="hetero"`` or a list of type
ids) players differ in speed, acceleration, kick power, stamina and size; a policy can
only use that if it sees it. The env picks this kind for ``obs_kind="full"`` whenever the
types are not all the default one, so a default match keeps the plain ``"full"`` layout.

Layout: the ``"full"`` vector (``soccer_env.observations``), then one block of
``len(TYPE_FEATURES)`` values per player in the order self, teammate slots, opponent
slots (the ``"full"`` kind's slot order; empty slots are zero). Each value is the
player's type parameter divided by the default type's, so the default type reads 1.0
(a parameter whose default is 0, such as ``kick_rand`` with the noise off, is shown as
it is); bounds [0, 4].
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import gymnasium
import numpy as np

from soccer_env.config import Roster
from soccer_env.observations import FullObservation, FullView, MatchView, register
from soccer_env.params import ServerParams

#: the Simulator's per-player type arrays shown, in this order
TYPE_FEATURES = (
    "speed_max",
    "accel",
    "dash_power_rate",
    "inertia",
    "size",
    "decay",
    "kickable_margin",
    "kick_power_rate",
    "kick_rand",
    "stamina_inc_max",
    "extra_stamina",
    "effort_max",
    "effort_min",
    "catch_stretch",
)
TYPE_HI = 4.0  # the bound of a ratio to the default type


@dataclass(frozen=True)
class FullTypesView(FullView):
    """A decoded ``"full_types"`` observation: the full view and the type ratios
    (``(len(TYPE_FEATURES),)`` for self, one row per slot for teammates and opponents)."""

    self_type: np.ndarray | None = None
    mates_type: np.ndarray | None = None
    opps_type: np.ndarray | None = None


@register("full_types")
class FullTypesObservation(FullObservation):
    """Kind ``"full_types"``: ``"full"`` plus each player's type (module docs)."""

    def __init__(self, roster: Roster, params: ServerParams) -> None:
        super().__init__(roster, params)
        k = len(TYPE_FEATURES)
        s = self.slots
        self.dim = self.full_dim + 2 * s * k
        lo = np.concatenate([self.space.low, np.zeros(2 * s * k, np.float32)])
        hi = np.concatenate([self.space.high, np.full(2 * s * k, TYPE_HI, np.float32)])
        self.space = gymnasium.spaces.Box(lo, hi, dtype=np.float32)
        self._types_shape = (roster.n, self.dim)
        # who is shown in each block row: self, then the slots (-1: an empty slot)
        self._rows = np.concatenate(
            [np.arange(roster.n)[:, None], self.mate_idx, self.opp_idx], axis=1
        )
        p = params
        default = np.array(
            [
                p.player_speed_max,
                p.player_accel_max,
                p.dash_power_rate,
                p.inertia_moment,
                p.player_size,
                p.player_decay,
                p.kickable_margin,
                p.kick_power_rate,
                p.kick_rand,
                p.stamina_inc_max,
                p.extra_stamina,
                p.effort_max,
                p.effort_min,
                p.catchable_area_l_stretch,
            ]
        )
        self._default = np.where(
            default > 0.0, default, 1.0
        )  # a zero default: raw values

    def _table(self, sim: Any) -> np.ndarray:
        """(n_players, len(TYPE_FEATURES)) ratios to the default type."""
        o = slice(1, None)
        values = np.stack(
            [
                sim.speed_max[o],
                sim.accel_max[o],
                sim.dash_power_rate,
                sim.inertia,
                sim.size[o],
                sim.decay[o],
                sim.kickable_margin,
                sim.kick_power_rate,
                sim.kick_rand,
                sim.stamina_inc_max,
                sim.extra_stamina,
                sim.effort_max,
                sim.effort_min,
                sim.catch_stretch,
            ],
            axis=1,
        )
        return np.clip(values / self._default, 0.0, TYPE_HI)

    def observe(self, sim: Any, match: MatchView) -> np.ndarray:
        """The observations of all agents, (n_agents, dim) float32 (a fresh array)."""
        out = np.empty(self._types_shape, dtype=np.float32)
        out[:, : self.full_dim] = super().observe(sim, match)
        table = self._table(sim)
        rows = self._rows
        block = np.where((rows >= 0)[..., None], table[np.maximum(rows, 0)], 0.0)
        out[:, self.full_dim :] = block.reshape(rows.shape[0], -1)
        return out

    def decode(self, obs: np.ndarray) -> FullTypesView:
        """The structured view of one observation (or a batch, leading axes kept)."""
        o = np.asarray(obs, dtype=np.float64)
        if o.ndim < 1 or o.shape[-1] != self.dim:
            raise ValueError(
                f"a 'full_types' observation has {self.dim} values, got shape {o.shape}"
            )
        base = super().decode(o[..., : self.full_dim])
        k, s = len(TYPE_FEATURES), self.slots
        b = o[..., self.full_dim :].reshape(o.shape[:-1] + (2 * s, k))
        fields = {f: getattr(base, f) for f in FullView.__dataclass_fields__}
        return FullTypesView(
            **fields,
            self_type=b[..., 0, :],
            mates_type=b[..., 1:s, :],
            opps_type=b[..., s:, :],
        )


__all__ = ["TYPE_FEATURES", "FullTypesObservation", "FullTypesView"]
