"""The server's heterogeneous player types, reproduced exactly (rcssserver 19.0.0).

rcssserver builds ``player_types`` (18) types when it starts: type 0 from the server
parameters (``HeteroPlayer::setDefault``), types 1..17 by ``HeteroPlayer::HeteroPlayer``
(``src/heteroplayer.cpp``, spec §1.5 and Addendum A8). Each random type is a loop of at most
1000 trials; a trial draws, in this order and from one process-wide ``std::mt19937`` seeded
once with ``player::random_seed``,

====================================  ==========================================
delta (player_param ``*_delta_min/max``)  values
====================================  ==========================================
player_speed_max                      speed_max + d, stamina_inc_max + d·factor
player_decay                          decay + d, inertia_moment + d·25
dash_power_rate (old trade-off)       dpr + d, player_size + d·(−100)
new_dash_power_rate                   dpr + d, stamina_inc_max + d·(−6000)
kickable_margin                       margin + d, kick_rand = server kick_rand + d
extra_stamina                         extra + d, effort_max = effort_init + d·(−0.004),
                                      effort_min + d·(−0.004)
kick_power_rate                       kpr + d, foul_detect_probability + d·factor
catchable_area_l_stretch              d
====================================  ==========================================

A delta whose range is empty (min == max) is returned without a draw. A trial is abandoned
(``continue``, so the later deltas of that trial are not drawn) as soon as a value leaves its
range (kick_rand < 0, decay <= 0, ...); it is accepted when
``player_speed_max_min − EPS < maxpower·dpr·effort_max / (1 − decay) < player_speed_max + EPS``.
After 1000 failed trials the type falls back to the defaults.

``std::uniform_real_distribution<double>(a, b)`` of libstdc++ takes two 32-bit outputs
``u1, u2`` (``std::generate_canonical<double, 53>``): ``c = (u1 + u2·2³²) / 2⁶⁴`` (1 − ε if
that rounds to 1) and returns ``a + c·(b − a)``. The engine is Python's own Mersenne Twister,
given the state that ``std::mt19937::seed(s)`` produces (``init_genrand``).

Usage::

    types = generate_player_types(server_param, player_param)   # list of 18 dicts
    line = format_player_type(types[3])                          # "(player_type (id 3)...)"

The parameter mappings are the server's ``(server_param …)`` / ``(player_param …)`` values by
name (``DEFAULT_PLAYER_PARAM`` holds the 19.0.0 player_param defaults).
"""

from __future__ import annotations

import math
import random
from collections.abc import Mapping
from typing import Any

from soccer_env.params import (
    EPS,
    PITCH_LENGTH,
    PITCH_WIDTH,
)  # EPS: rcssserver's src/utility.h

MAX_TRIAL = 1000

#: rcssserver 19.0.0 ``(player_param …)`` defaults (src/playerparam.cpp), in the server's order.
DEFAULT_PLAYER_PARAM: dict[str, float | int] = {
    "allow_mult_default_type": 0,
    "catchable_area_l_stretch_max": 1.3,
    "catchable_area_l_stretch_min": 1,
    "dash_power_rate_delta_max": 0,
    "dash_power_rate_delta_min": 0,
    "effort_max_delta_factor": -0.004,
    "effort_min_delta_factor": -0.004,
    "extra_stamina_delta_max": 50,
    "extra_stamina_delta_min": 0,
    "foul_detect_probability_delta_factor": 0,
    "inertia_moment_delta_factor": 25,
    "kick_power_rate_delta_max": 0,
    "kick_power_rate_delta_min": 0,
    "kick_rand_delta_factor": 1,
    "kickable_margin_delta_max": 0.1,
    "kickable_margin_delta_min": -0.1,
    "new_dash_power_rate_delta_max": 0.0008,
    "new_dash_power_rate_delta_min": -0.0012,
    "new_stamina_inc_max_delta_factor": -6000,
    "player_decay_delta_max": 0.1,
    "player_decay_delta_min": -0.1,
    "player_size_delta_factor": -100,
    "player_speed_max_delta_max": 0,
    "player_speed_max_delta_min": 0,
    "player_types": 18,
    "pt_max": 1,
    "random_seed": -1,
    "stamina_inc_max_delta_factor": 0,
    "subs_max": 3,
}

#: The fields of a ``(player_type …)`` message of a v19 client, in the server's order.
PLAYER_TYPE_FIELDS: tuple[str, ...] = (
    "id",
    "player_speed_max",
    "stamina_inc_max",
    "player_decay",
    "inertia_moment",
    "dash_power_rate",
    "player_size",
    "kickable_margin",
    "kick_rand",
    "extra_stamina",
    "effort_max",
    "effort_min",
    "kick_power_rate",
    "foul_detect_probability",
    "catchable_area_l_stretch",
    "unum_far_length",
    "unum_too_far_length",
    "team_far_length",
    "team_too_far_length",
    "player_max_observation_length",
    "ball_vel_far_length",
    "ball_vel_too_far_length",
    "ball_max_observation_length",
    "flag_chg_far_length",
    "flag_chg_too_far_length",
    "flag_max_observation_length",
    "dist_noise_rate",
    "focus_dist_noise_rate",
    "land_dist_noise_rate",
    "land_focus_dist_noise_rate",
)

#: server_param defaults the generator reads (rcssserver 19.0.0), for callers without a full set.
DEFAULT_SERVER_PARAM: dict[str, float] = {
    "player_speed_max": 1.05,
    "stamina_inc_max": 45.0,
    "player_decay": 0.4,
    "inertia_moment": 5.0,
    "dash_power_rate": 0.006,
    "player_size": 0.3,
    "kickable_margin": 0.7,
    "kick_rand": 0.1,
    "extra_stamina": 50.0,
    "effort_init": 1.0,
    "effort_min": 0.6,
    "kick_power_rate": 0.027,
    "foul_detect_probability": 0.5,
    "maxpower": 100.0,
    "player_speed_max_min": 0.75,
    "dist_noise_rate": 0.0125,
    "focus_dist_noise_rate": 0.0125,
    "land_dist_noise_rate": 0.00125,
    "land_focus_dist_noise_rate": 0.00125,
}


class Mt19937Uniform:
    """``std::uniform_real_distribution<double>`` over a ``std::mt19937`` seeded with ``seed``."""

    def __init__(self, seed: int) -> None:
        mt = [0] * 624
        mt[0] = seed & 0xFFFFFFFF
        for i in range(1, 624):  # init_genrand, as std::mt19937::seed
            prev = mt[i - 1]
            mt[i] = (1812433253 * (prev ^ (prev >> 30)) + i) & 0xFFFFFFFF
        self._rng = random.Random()
        self._rng.setstate((3, (*mt, 624), None))

    def next_u32(self) -> int:
        """The engine's next 32-bit output."""
        return self._rng.getrandbits(32)

    def canonical(self) -> float:
        """``std::generate_canonical<double, 53>`` (libstdc++: two 32-bit draws)."""
        lo = self.next_u32()
        hi = self.next_u32()
        c = (lo + hi * 4294967296.0) / 18446744073709551616.0
        return c if c < 1.0 else math.nextafter(1.0, 0.0)

    def uniform(self, a: float, b: float) -> float:
        """One draw of ``uniform_real_distribution(a, b)``."""
        return self.canonical() * (b - a) + a


def _delta(rng: Mt19937Uniform, lo: float, hi: float) -> float:
    """``HeteroPlayer::delta``: no draw for an empty range; min/max swapped if reversed."""
    if lo == hi:
        return float(lo)
    if lo > hi:
        lo, hi = hi, lo
    return rng.uniform(float(lo), float(hi))


def _observation_params(sp: Mapping[str, Any]) -> dict[str, float]:
    diag = math.sqrt(PITCH_LENGTH**2 + PITCH_WIDTH**2)
    return {
        "unum_far_length": 20.0,
        "unum_too_far_length": 40.0,
        "team_far_length": diag,
        "team_too_far_length": diag,
        "player_max_observation_length": diag,
        "ball_vel_far_length": 20.0,
        "ball_vel_too_far_length": 40.0,
        "ball_max_observation_length": diag,
        "flag_chg_far_length": 20.0,
        "flag_chg_too_far_length": 40.0,
        "flag_max_observation_length": diag,
        "dist_noise_rate": float(sp["dist_noise_rate"]),
        "focus_dist_noise_rate": float(sp["focus_dist_noise_rate"]),
        "land_dist_noise_rate": float(sp["land_dist_noise_rate"]),
        "land_focus_dist_noise_rate": float(sp["land_focus_dist_noise_rate"]),
    }


def default_type(server_param: Mapping[str, Any] | None = None) -> dict[str, float]:
    """Type 0 (``HeteroPlayer::setDefault``) from the server parameters."""
    sp = {**DEFAULT_SERVER_PARAM, **(server_param or {})}
    t = {
        "id": 0,
        "player_speed_max": float(sp["player_speed_max"]),
        "stamina_inc_max": float(sp["stamina_inc_max"]),
        "player_decay": float(sp["player_decay"]),
        "inertia_moment": float(sp["inertia_moment"]),
        "dash_power_rate": float(sp["dash_power_rate"]),
        "player_size": float(sp["player_size"]),
        "kickable_margin": float(sp["kickable_margin"]),
        "kick_rand": float(sp["kick_rand"]),
        "extra_stamina": float(sp["extra_stamina"]),
        "effort_max": float(sp["effort_init"]),
        "effort_min": float(sp["effort_min"]),
        "kick_power_rate": float(sp["kick_power_rate"]),
        "foul_detect_probability": float(sp["foul_detect_probability"]),
        "catchable_area_l_stretch": 1.0,
    }
    t.update(_observation_params(sp))
    return t


def _random_type(
    rng: Mt19937Uniform, sp: Mapping[str, Any], pp: Mapping[str, Any]
) -> dict | None:
    """One trial of ``HeteroPlayer::HeteroPlayer``; None if the trial is abandoned or rejected."""
    t: dict[str, float] = {}
    d = _delta(rng, pp["player_speed_max_delta_min"], pp["player_speed_max_delta_max"])
    t["player_speed_max"] = sp["player_speed_max"] + d
    if t["player_speed_max"] <= 0.0:
        return None
    t["stamina_inc_max"] = (
        sp["stamina_inc_max"] + d * pp["stamina_inc_max_delta_factor"]
    )
    if t["stamina_inc_max"] <= 0.0:
        return None
    d = _delta(rng, pp["player_decay_delta_min"], pp["player_decay_delta_max"])
    t["player_decay"] = sp["player_decay"] + d
    if t["player_decay"] <= 0.0:
        return None
    t["inertia_moment"] = sp["inertia_moment"] + d * pp["inertia_moment_delta_factor"]
    if t["inertia_moment"] < 0.0:
        return None
    d = _delta(rng, pp["dash_power_rate_delta_min"], pp["dash_power_rate_delta_max"])
    t["dash_power_rate"] = sp["dash_power_rate"] + d
    if t["dash_power_rate"] <= 0.0:
        return None
    t["player_size"] = sp["player_size"] + d * pp["player_size_delta_factor"]
    if t["player_size"] <= 0.0:
        return None
    d = _delta(
        rng, pp["new_dash_power_rate_delta_min"], pp["new_dash_power_rate_delta_max"]
    )
    t["dash_power_rate"] = sp["dash_power_rate"] + d
    if t["dash_power_rate"] <= 0.0:
        return None
    t["stamina_inc_max"] = (
        sp["stamina_inc_max"] + d * pp["new_stamina_inc_max_delta_factor"]
    )
    if t["stamina_inc_max"] <= 0.0:
        return None
    d = _delta(rng, pp["kickable_margin_delta_min"], pp["kickable_margin_delta_max"])
    t["kickable_margin"] = sp["kickable_margin"] + d
    if t["kickable_margin"] <= 0.0:
        return None
    t["kick_rand"] = sp["kick_rand"] + d * pp["kick_rand_delta_factor"]
    if t["kick_rand"] < 0.0:
        return None
    d = _delta(rng, pp["extra_stamina_delta_min"], pp["extra_stamina_delta_max"])
    t["extra_stamina"] = sp["extra_stamina"] + d
    if t["extra_stamina"] < 0.0:
        return None
    t["effort_max"] = sp["effort_init"] + d * pp["effort_max_delta_factor"]
    t["effort_min"] = sp["effort_min"] + d * pp["effort_min_delta_factor"]
    if t["effort_max"] <= 0.0 or t["effort_min"] <= 0.0:
        return None
    d = _delta(rng, pp["kick_power_rate_delta_min"], pp["kick_power_rate_delta_max"])
    t["kick_power_rate"] = sp["kick_power_rate"] + d
    t["foul_detect_probability"] = (
        sp["foul_detect_probability"] + d * pp["foul_detect_probability_delta_factor"]
    )
    t["catchable_area_l_stretch"] = _delta(
        rng, pp["catchable_area_l_stretch_min"], pp["catchable_area_l_stretch_max"]
    )
    real_speed_max = (
        sp["maxpower"]
        * t["dash_power_rate"]
        * t["effort_max"]
        / (1.0 - t["player_decay"])
    )
    if sp["player_speed_max_min"] - EPS < real_speed_max < t["player_speed_max"] + EPS:
        return t
    return None


def generate_player_types(
    server_param: Mapping[str, Any] | None = None,
    player_param: Mapping[str, Any] | None = None,
    *,
    seed: int | None = None,
) -> list[dict[str, float]]:
    """The server's ``player_types`` types for these parameters, type 0 first.

    Args:
        server_param: ``(server_param …)`` values by name (missing ones: 19.0.0 defaults).
        player_param: ``(player_param …)`` values by name (missing ones: 19.0.0 defaults).
        seed: overrides ``player_param['random_seed']``. The server draws a random seed when
            it is negative; here a seed >= 0 is required.

    Returns:
        One dict per type with the fields of :data:`PLAYER_TYPE_FIELDS` (``id`` included).

    Raises:
        ValueError: no usable seed, or a player_types count below 1.
    """
    sp = {**DEFAULT_SERVER_PARAM, **{k: v for k, v in (server_param or {}).items()}}
    pp = {**DEFAULT_PLAYER_PARAM, **(player_param or {})}
    seed = int(pp["random_seed"]) if seed is None else int(seed)
    if seed < 0:
        raise ValueError(
            f"player::random_seed is {seed}: the server then seeds from the clock; "
            "give a seed >= 0 to generate reproducible types"
        )
    n = int(pp["player_types"])
    if n < 1:
        raise ValueError(f"player_types must be at least 1, got {n}")
    sp = {k: (float(v) if isinstance(v, (int, float)) else v) for k, v in sp.items()}
    pp = {k: (float(v) if isinstance(v, (int, float)) else v) for k, v in pp.items()}
    rng = Mt19937Uniform(seed)
    types = [default_type(sp)]
    for type_id in range(1, n):
        t = None
        for _ in range(MAX_TRIAL):
            t = _random_type(rng, sp, pp)
            if t is not None:
                break
        if t is None:  # "HeteroPlayer set default parameters."
            t = default_type(sp)
        full = {"id": type_id, **t}
        full.update(_observation_params(sp))
        types.append({name: full[name] for name in PLAYER_TYPE_FIELDS})
    types[0] = {name: types[0][name] for name in PLAYER_TYPE_FIELDS}
    return types


def assign_first_kick_off(
    goalie: list[bool] | tuple[bool, ...],
    substituted: list[int | None] | tuple[int | None, ...] | None = None,
    *,
    player_types: int = 18,
    pt_max: int = 1,
    allow_mult_default_type: bool = False,
    halves: int = 2,
) -> list[int]:
    """The types of one team after the first kick-off (``Team::assignPlayerTypes``).

    Unless ``allow_mult_default_type`` (or a match without halves), the goalie first and
    then the others in uniform order each get the lowest type id used fewer than
    ``pt_max`` times; a player already substituted (``substituted[i]``, a type id) keeps
    his type while it is used at most ``pt_max`` times.

    Args:
        goalie: per player of the team, in uniform order, whether it is the goalie.
        substituted: per player, the type a coach gave it before the kick-off, or None.
        player_types, pt_max, allow_mult_default_type: the player_param values.
        halves: ``nr_normal_halfs + nr_extra_halfs`` (0: no assignment).

    Returns:
        The type id of every player, in uniform order.
    """
    n = len(goalie)
    subs = list(substituted) if substituted is not None else [None] * n
    types = [s if s is not None else 0 for s in subs]
    if allow_mult_default_type or halves == 0:
        return types
    used = {t: 0 for t in range(-1, player_types)}
    for s in subs:
        used[s if s is not None else -1] += 1
    order = [i for i in range(n) if goalie[i]] + [i for i in range(n) if not goalie[i]]
    for i in order:
        sub_i = subs[i]
        old = sub_i if sub_i is not None else -1
        if old >= 0 and used[old] <= pt_max:
            continue
        for t in range(player_types):
            if used[t] >= pt_max:
                continue
            used[t] += 1
            used[old] -= 1
            types[i] = t
            break
    return types


def server_values(params: Any) -> dict[str, float]:
    """The generator's server parameters from a ``ServerParams`` (by attribute name; the
    names it does not model keep their 19.0.0 defaults)."""
    return {k: getattr(params, k, v) for k, v in DEFAULT_SERVER_PARAM.items()}


def resolve_player_types(
    spec: str | list[int] | tuple[int, ...],
    side: Any,
    goalie: Any,
    *,
    player_types: int = 18,
    pt_max: int = 1,
) -> list[int]:
    """The type id of every player for an env's ``player_types`` option.

    Args:
        spec: ``"default"`` (all type 0), ``"hetero"`` (the first kick-off's assignment,
            :func:`assign_first_kick_off`, per team) or one type id per player.
        side: per player, +1 left / −1 right (players in the simulator's order).
        goalie: per player, whether it is its team's goalie.

    Raises:
        ValueError: an unknown spec, a list of the wrong length or an unknown type id.
    """
    side, goalie = list(side), [bool(g) for g in goalie]
    n = len(side)
    if isinstance(spec, str):
        if spec == "default":
            return [0] * n
        if spec != "hetero":
            raise ValueError(
                f"player_types must be 'default', 'hetero' or a list of type ids, got {spec!r}"
            )
        out = [0] * n
        for s in sorted(set(side), reverse=True):
            idx = [i for i in range(n) if side[i] == s]
            for i, t in zip(
                idx,
                assign_first_kick_off(
                    [goalie[i] for i in idx], player_types=player_types, pt_max=pt_max
                ),
                strict=True,
            ):
                out[i] = t
        return out
    ids = list(spec)
    if len(ids) != n:
        raise ValueError(f"player_types lists {len(ids)} type ids for {n} players")
    for t in ids:
        if isinstance(t, bool) or not isinstance(t, int) or not 0 <= t < player_types:
            raise ValueError(
                f"player_types: {t!r} is not a type id (0..{player_types - 1})"
            )
    return ids


def env_types(
    spec: Any, params: Any, cfg: Any, *, seed: int = 1
) -> tuple[list[dict[str, float]] | None, list[int] | None]:
    """The env's ``player_types`` option: the type table (``seed``, the env's parameters)
    and each player's type id, or (None, None) for ``"default"``.

    ``cfg`` gives the roster (``team_size_left``/``_right``, ``goalies``: the uniform
    numbers of the goalies per side, as :class:`soccer_env.config.EnvConfig` has them).
    """
    if isinstance(spec, str) and spec == "default":
        return None, None
    n_left, n_right = int(cfg.team_size_left), int(cfg.team_size_right)
    gl, gr = (
        cfg.goalies
        if cfg.goalies is not None
        else (1 if n_left else None, 1 if n_right else None)
    )
    side = [1] * n_left + [-1] * n_right
    goalie = [u == gl for u in range(1, n_left + 1)] + [
        u == gr for u in range(1, n_right + 1)
    ]
    ids = resolve_player_types(spec, side, goalie)
    return generate_player_types(server_values(params), {"random_seed": seed}), ids


def format_value(value: Any) -> str:
    """A number as C++ ``std::ostream`` prints it by default (``%g``, 6 significant digits)."""
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return "%g" % value
    return str(value)


def format_player_type(t: Mapping[str, Any]) -> str:
    """The ``(player_type (id N)(name value)…)`` message of a v19 client for one type."""
    body = "".join(f"({name} {format_value(t[name])})" for name in PLAYER_TYPE_FIELDS)
    return f"(player_type {body})"


def parse_player_type(text: str) -> dict[str, float]:
    """The values of a ``(player_type …)`` message (``id`` as int)."""
    text = text.strip()
    if not (text.startswith("(player_type ") and text.endswith(")")):
        raise ValueError(f"not a (player_type ...) message: {text[:60]!r}")
    out: dict[str, float] = {}
    for part in text[len("(player_type ") : -1].split(")"):
        part = part.strip().lstrip("(")
        if not part:
            continue
        name, _, value = part.partition(" ")
        out[name] = int(value) if name == "id" else float(value)
    return out


def check_player_types(
    recorded: list[Mapping[str, Any]],
    server_param: Mapping[str, Any],
    player_param: Mapping[str, Any],
) -> list[str]:
    """Compare generated types with recorded ``(player_type …)`` values.

    Each generated value is printed as the server prints it and compared with the recorded
    value printed the same way (an exact match at the message's precision).

    Returns:
        One line per differing field (empty: every type matches).
    """
    generated = generate_player_types(server_param, player_param)
    problems = []
    if len(generated) != len(recorded):
        problems.append(f"{len(recorded)} recorded types, {len(generated)} generated")
    for rec in recorded:
        tid = int(rec["id"])
        if tid >= len(generated):
            continue
        gen = generated[tid]
        for name in PLAYER_TYPE_FIELDS:
            if name not in rec:
                continue
            if format_value(float(rec[name])) != format_value(float(gen[name])):
                problems.append(
                    f"type {tid} {name}: recorded {rec[name]!r}, generated {format_value(gen[name])}"
                )
    return problems


__all__ = [
    "DEFAULT_PLAYER_PARAM",
    "PLAYER_TYPE_FIELDS",
    "Mt19937Uniform",
    "assign_first_kick_off",
    "check_player_types",
    "env_types",
    "resolve_player_types",
    "server_values",
    "default_type",
    "format_player_type",
    "format_value",
    "generate_player_types",
    "parse_player_type",
]
