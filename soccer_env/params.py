"""The parameter set of the simulator: rcssserver 19.0.0 defaults, named as the server names them.

One immutable :class:`ServerParams` holds every configurable value the physics and the
referee read: the server parameters of ``src/serverparam.cpp`` (``ball_decay``,
``kickable_margin``, ``stamina_max``, ``drop_ball_time`` ...), and a few simulator settings
that the server does not have (``collision_model``, ``pymunk_substep_length``, ``referee``).
Geometry that the server hard-codes (``PITCH_LENGTH``, ``GOAL_POST_RADIUS`` ...) is kept as
module constants.

Units are the server's: metres, metres per cycle, degrees, cycles, except ``half_time``
and ``extra_half_time``, which the server gives in seconds (300 s = 3000 cycles).

Usage::

    p = ServerParams()                               # rcssserver 19.0.0 defaults
    p = ServerParams(ball_rand=0.0, player_rand=0.0)  # keyword overrides
    p = ServerParams.from_toml("configs/server/reference.toml")
    q = p.replace(kick_rand=0.0)

An unknown name or an invalid value raises ``ValueError`` naming the parameter and value.
"""

from __future__ import annotations

import dataclasses
import math
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

# --- geometry the server hard-codes (src/serverparam.h, src/field.cpp) -----------------
PITCH_LENGTH = 105.0
PITCH_WIDTH = 68.0
HALF_LENGTH = PITCH_LENGTH / 2.0  # 52.5
HALF_WIDTH = PITCH_WIDTH / 2.0  # 34.0
PITCH_MARGIN = 5.0
GOAL_POST_RADIUS = 0.06
GOAL_DEPTH = 2.44
PENALTY_AREA_LENGTH = 16.5
PENALTY_AREA_WIDTH = 40.32
GOAL_AREA_LENGTH = 5.5
GOAL_AREA_WIDTH = 18.32
CENTER_CIRCLE_R = 9.15
KICK_OFF_CLEAR_DISTANCE = CENTER_CIRCLE_R
PENALTY_SPOT_DIST = 11.0
CORNER_ARC_R = 1.0
WIND_WEIGHT = 10000.0
EPS = 1.0e-10
#: ``Player::kick``: the kick's effectiveness falls by this share per π of direction
#: between body and ball, and by this share per kickable_margin of distance to the ball
KICK_EFFECT_LOSS = 0.25
CYCLE_SECONDS = 0.1

COLLISION_MODELS = ("rcss", "pymunk")


# --- validators ---------------------------------------------------------------------------
def _finite(v: float) -> bool:
    return math.isfinite(v)


def _positive(v: float) -> bool:
    return math.isfinite(v) and v > 0


def _non_negative(v: float) -> bool:
    return math.isfinite(v) and v >= 0


def _unit(v: float) -> bool:
    return math.isfinite(v) and 0 <= v <= 1


def _decay(v: float) -> bool:
    return math.isfinite(v) and 0 <= v < 1


def _open_decay(v: float) -> bool:
    return math.isfinite(v) and 0 < v < 1


def _angle(v: float) -> bool:
    return math.isfinite(v) and -180 <= v <= 180


_CHECKS = {
    "finite": (_finite, "a finite number"),
    "positive": (_positive, "a finite number > 0"),
    "non_negative": (_non_negative, "a finite number >= 0"),
    "unit": (_unit, "a number in [0, 1]"),
    "decay": (_decay, "a number in [0, 1)"),
    "open_decay": (_open_decay, "a number in (0, 1)"),
    "angle": (_angle, "an angle in [-180, 180] degrees"),
}


def _p(default: Any, check: str = "finite", doc: str = "") -> Any:
    return field(default=default, metadata={"check": check, "doc": doc})


@dataclass(frozen=True, slots=True, init=False)
class ServerParams:
    """rcssserver 19.0.0 parameters (``server_param`` + default player type) and simulator settings.

    Every field is named as in the server's ``(server_param ...)`` message; the defaults
    are those of the 19.0.0 release (spec §1).
    """

    # pitch
    goal_width: float = _p(14.02, "positive")
    ckick_margin: float = _p(1.0, "non_negative")
    # ball
    ball_size: float = _p(0.085, "positive")
    ball_decay: float = _p(0.94, "open_decay")
    ball_rand: float = _p(0.05, "non_negative", "ball velocity noise rate")
    ball_weight: float = _p(0.2, "positive")
    ball_speed_max: float = _p(3.0, "positive")
    ball_accel_max: float = _p(2.7, "positive")
    # players (the default player type 0 is made of these)
    player_size: float = _p(0.3, "positive")
    player_decay: float = _p(0.4, "decay")
    player_rand: float = _p(0.1, "non_negative", "player velocity noise rate")
    player_weight: float = _p(60.0, "positive")
    player_speed_max: float = _p(1.05, "positive")
    player_accel_max: float = _p(1.0, "positive")
    inertia_moment: float = _p(5.0, "non_negative")
    dash_power_rate: float = _p(0.006, "non_negative")
    kick_power_rate: float = _p(0.027, "non_negative")
    kickable_margin: float = _p(0.7, "positive")
    kick_rand: float = _p(0.1, "non_negative", "kick noise rate")
    maxpower: float = _p(100.0, "positive")
    minpower: float = _p(-100.0)
    max_dash_power: float = _p(100.0)
    min_dash_power: float = _p(0.0)
    max_dash_angle: float = _p(180.0, "angle")
    min_dash_angle: float = _p(-180.0, "angle")
    dash_angle_step: float = _p(1.0, "non_negative")
    side_dash_rate: float = _p(0.4, "unit")
    back_dash_rate: float = _p(0.7, "unit")
    maxmoment: float = _p(180.0, "angle")
    minmoment: float = _p(-180.0, "angle")
    maxneckmoment: float = _p(180.0, "angle")
    minneckmoment: float = _p(-180.0, "angle")
    maxneckang: float = _p(90.0, "angle")
    minneckang: float = _p(-90.0, "angle")
    # stamina model
    stamina_max: float = _p(8000.0, "positive")
    stamina_inc_max: float = _p(45.0, "non_negative")
    stamina_capacity: float = _p(
        130600.0, "finite", "per-half recovery budget; < 0 disables"
    )
    extra_stamina: float = _p(50.0, "non_negative")
    recover_init: float = _p(1.0, "unit")
    recover_dec_thr: float = _p(0.3, "unit")
    recover_dec: float = _p(0.002, "non_negative")
    recover_min: float = _p(0.5, "unit")
    effort_init: float = _p(1.0, "unit")
    effort_dec_thr: float = _p(0.3, "unit")
    effort_dec: float = _p(0.005, "non_negative")
    effort_min: float = _p(0.6, "unit")
    effort_inc_thr: float = _p(0.6, "unit")
    effort_inc: float = _p(0.01, "non_negative")
    slowness_on_top_for_left_team: float = _p(1.0, "positive")
    slowness_on_top_for_right_team: float = _p(1.0, "positive")
    # goalie
    catchable_area_l: float = _p(1.2, "non_negative")
    catchable_area_w: float = _p(1.0, "non_negative")
    catch_probability: float = _p(1.0, "unit")
    catch_ban_cycle: int = _p(5, "non_negative")
    goalie_max_moves: int = _p(2, "non_negative")
    max_catch_angle: float = _p(90.0, "angle")
    min_catch_angle: float = _p(-90.0, "angle")
    # tackle and fouls
    tackle_dist: float = _p(2.0, "non_negative")
    tackle_back_dist: float = _p(0.0, "non_negative")
    tackle_width: float = _p(1.25, "positive")
    tackle_exponent: float = _p(6.0, "positive")
    tackle_power_rate: float = _p(0.027, "non_negative")
    max_tackle_power: float = _p(100.0, "non_negative")
    max_back_tackle_power: float = _p(0.0, "non_negative")
    tackle_cycles: int = _p(10, "non_negative")
    tackle_rand_factor: float = _p(2.0, "non_negative")
    foul_detect_probability: float = _p(0.5, "unit")
    foul_exponent: float = _p(10.0, "positive")
    foul_cycles: int = _p(5, "non_negative")
    red_card_probability: float = _p(0.0, "unit")
    # sensors
    visible_angle: float = _p(90.0, "positive")
    visible_distance: float = _p(3.0, "non_negative")
    quantize_step: float = _p(0.1, "positive")
    quantize_step_l: float = _p(0.01, "positive")
    # wind and actuator noise factors
    wind_force: float = _p(0.0, "non_negative")
    wind_dir: float = _p(0.0, "finite")
    wind_rand: float = _p(0.0, "non_negative")
    wind_none: bool = _p(False, "finite")
    wind_random: bool = _p(False, "finite")
    team_actuator_noise: bool = _p(False, "finite")
    prand_factor_l: float = _p(1.0, "non_negative")
    prand_factor_r: float = _p(1.0, "non_negative")
    kick_rand_factor_l: float = _p(1.0, "non_negative")
    kick_rand_factor_r: float = _p(1.0, "non_negative")
    # time and referee (switches of src/referee.cpp)
    simulator_step: int = _p(100, "positive", "milliseconds per cycle")
    half_time: float = _p(300.0, "finite", "seconds; <= 0 disables half time")
    nr_normal_halfs: int = _p(2, "non_negative")
    nr_extra_halfs: int = _p(2, "non_negative")
    extra_half_time: float = _p(100.0, "non_negative", "seconds")
    penalty_shoot_outs: bool = _p(True, "finite")
    golden_goal: bool = _p(False, "finite")
    drop_ball_time: int = _p(100, "non_negative", "cycles; 0 disables")
    ball_stuck_area: float = _p(3.0, "non_negative")
    use_offside: bool = _p(True, "finite")
    forbid_kick_off_offside: bool = _p(True, "finite")
    offside_active_area_size: float = _p(2.5, "non_negative")
    offside_kick_margin: float = _p(9.15, "non_negative")
    free_kick_faults: bool = _p(True, "finite")
    back_passes: bool = _p(True, "finite")
    proper_goal_kicks: bool = _p(False, "finite")
    max_goal_kicks: int = _p(3, "non_negative")
    stopped_ball_vel: float = _p(0.01, "non_negative")
    illegal_defense_number: int = _p(0, "non_negative")
    illegal_defense_dist_x: float = _p(16.5, "non_negative")
    illegal_defense_width: float = _p(40.32, "non_negative")
    illegal_defense_duration: int = _p(20, "non_negative")
    kick_off_wait: int = _p(100, "non_negative", "not modelled: only its default")
    game_over_wait: int = _p(100, "non_negative", "not modelled: only its default")
    # default player type (player_type 0) fields the server does not take from server_param
    effort_max: float = _p(1.0, "unit", "player_type effort_max")
    catchable_area_l_stretch: float = _p(
        1.0, "positive", "player_type catchable_area_l_stretch"
    )
    # --- simulator settings (not server parameters) -------------------------------------
    collision_model: str = _p(
        "rcss", "finite", "'rcss' (the server's, default) or 'pymunk'"
    )
    pymunk_substep_length: float = _p(
        0.04, "positive", "metres an object may move per pymunk sub-step (pymunk model)"
    )

    def __init__(self, **overrides: Any) -> None:
        """Build the parameter set; keyword ``overrides`` replace the 19.0.0 defaults.

        Raises:
            ValueError: an unknown name or an invalid value (the message names both).
        """
        _check_names(overrides)
        for f in dataclasses.fields(self):
            object.__setattr__(self, f.name, overrides.get(f.name, f.default))
        self.__post_init__()

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            _validate(f, value)
            if f.type == "float" and not isinstance(value, float):
                object.__setattr__(self, f.name, float(value))
            elif f.type == "int" and not isinstance(value, int):
                object.__setattr__(self, f.name, int(value))
        if self.collision_model not in COLLISION_MODELS:
            raise ValueError(
                f"collision_model must be one of {COLLISION_MODELS}, got {self.collision_model!r}"
            )
        for lo, hi in (
            ("minpower", "maxpower"),
            ("min_dash_power", "max_dash_power"),
            ("min_dash_angle", "max_dash_angle"),
            ("minmoment", "maxmoment"),
            ("minneckmoment", "maxneckmoment"),
            ("minneckang", "maxneckang"),
            ("min_catch_angle", "max_catch_angle"),
            ("effort_min", "effort_max"),
        ):
            if getattr(self, lo) > getattr(self, hi):
                raise ValueError(
                    f"{lo} ({getattr(self, lo)!r}) must not exceed {hi} ({getattr(self, hi)!r})"
                )
        for name, cycles in (
            ("half_time", self.half_time_cycles),
            ("extra_half_time", self.extra_half_time_cycles),
        ):
            if cycles >= 2**31:  # the server counts them in a C int
                raise ValueError(
                    f"parameter {name} = {getattr(self, name)!r} s is {cycles} cycles, more "
                    f"than the server's C int holds (2147483647)"
                )

    # ---------------------------------------------------------------------------------------
    @classmethod
    def names(cls) -> tuple[str, ...]:
        """All parameter names."""
        return tuple(f.name for f in dataclasses.fields(cls))

    def replace(self, **overrides: Any) -> ServerParams:
        """A copy with ``overrides`` applied (validated like the constructor)."""
        _check_names(overrides)
        return dataclasses.replace(self, **overrides)

    def to_dict(self) -> dict[str, Any]:
        """All parameters as a plain dict."""
        return {name: getattr(self, name) for name in self.names()}

    @classmethod
    def from_dict(
        cls, values: Mapping[str, Any], *, base: ServerParams | None = None
    ) -> ServerParams:
        """Parameters from a mapping of names to values (unknown names raise ValueError)."""
        _check_names(values)
        return (base or cls()).replace(**dict(values))

    @classmethod
    def from_toml(cls, path: str | Path, **overrides: Any) -> ServerParams:
        """Read parameters from a TOML file (flat keys, or a ``[server]`` table); keyword
        ``overrides`` win over the file."""
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
        values = data.get("server", data)
        if not isinstance(values, Mapping):
            raise ValueError(f"{path}: [server] must be a table, got {values!r}")
        return cls.from_dict({**values, **overrides})

    @classmethod
    def from_server_messages(
        cls,
        server_param: Mapping[str, Any],
        player_type_0: Mapping[str, Any] | None = None,
    ) -> ServerParams:
        """Parameters from the server's ``(server_param ...)`` / ``(player_type 0 ...)`` values
        (as stored in the rcss reference files); names this class does not model are ignored."""
        known = set(cls.names()) - set(NOT_MODELLED)
        values = {k: coerce_value(k, v) for k, v in server_param.items() if k in known}
        if player_type_0:
            for k in ("effort_max", "catchable_area_l_stretch"):
                if k in player_type_0:
                    values[k] = coerce_value(k, player_type_0[k])
        return cls.from_dict(values)

    # --- derived values ----------------------------------------------------------------------
    @property
    def kickable_area(self) -> float:
        """player_size + ball_size + kickable_margin (1.085 by default)."""
        return self.player_size + self.ball_size + self.kickable_margin

    @property
    def half_time_cycles(self) -> int:
        """Cycles per half (the server's ``half_time`` seconds · 1000 / simulator_step)."""
        return (
            int(self.half_time * 1000 // self.simulator_step)
            if self.half_time > 0
            else 0
        )

    @property
    def extra_half_time_cycles(self) -> int:
        """Cycles per extra half."""
        return int(self.extra_half_time * 1000 // self.simulator_step)

    @property
    def goal_post_positions(self) -> tuple[tuple[float, float], ...]:
        """Centres of the four posts: (±(52.5−0.06), ±(goal_width/2+0.06))."""
        x = PITCH_LENGTH / 2 - GOAL_POST_RADIUS
        y = self.goal_width / 2 + GOAL_POST_RADIUS
        return ((x, -y), (x, y), (-x, -y), (-x, y))

    def noise_off(self) -> ServerParams:
        """A copy with every actuator noise switched off (ball_rand, player_rand, kick_rand)."""
        return self.replace(ball_rand=0.0, player_rand=0.0, kick_rand=0.0)


_FIELD_TYPES = {f.name: f.type for f in dataclasses.fields(ServerParams)}


def _check_names(values: Mapping[str, Any]) -> None:
    for name in values:
        if name not in _FIELD_TYPES:
            raise ValueError(
                f"unknown parameter {name!r} (value {values[name]!r}); "
                f"see ServerParams.names() for the known ones"
            )


#: Server parameters the simulator accepts only at their default, with the reason: they
#: time the server process itself (its ``auto_mode``), which the env replaces.
NOT_MODELLED: dict[str, str] = {
    "kick_off_wait": "it times the server's auto_mode kick-off; the env starts its matches",
    "game_over_wait": "it times the server's exit after time_over; the env ends its matches",
}


def _validate(f: dataclasses.Field, value: Any) -> None:
    if f.name in NOT_MODELLED and value != f.default:
        raise ValueError(
            f"parameter {f.name} = {value!r} is not modelled ({NOT_MODELLED[f.name]}); "
            f"only its default {f.default!r} is accepted"
        )
    kind = f.type
    name = f.name
    if kind == "bool":
        if not isinstance(value, bool):
            raise ValueError(f"parameter {name} must be true or false, got {value!r}")
        return
    if kind == "str":
        if not isinstance(value, str):
            raise ValueError(f"parameter {name} must be a string, got {value!r}")
        return
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"parameter {name} must be a number, got {value!r}")
    if kind == "int" and value != int(value):
        raise ValueError(f"parameter {name} must be an integer, got {value!r}")
    if kind == "int" and not -(2**31) <= value < 2**31:
        raise ValueError(
            f"parameter {name} must be an integer that fits the server's C int "
            f"(-2147483648 to 2147483647), got {value!r}"
        )
    check, what = _CHECKS[f.metadata["check"]]
    if not check(float(value)):
        raise ValueError(f"parameter {name} must be {what}, got {value!r}")


def coerce_value(name: str, value: Any) -> Any:
    """Convert a value as the server prints it (0/1 for switches) to the field's type."""
    kind = _FIELD_TYPES.get(name)
    if kind == "bool" and isinstance(value, (int, float)) and value in (0, 1):
        return bool(value)
    if kind == "int" and isinstance(value, float) and value.is_integer():
        return int(value)
    return value
