"""agents.control: commands built within the server's limits of the match's parameters."""

from __future__ import annotations

import math

from agents.control import catch_command
from agents.motion import make_model
from soccer_env.params import ServerParams


def test_catch_direction_is_clipped_to_the_servers_catch_angles():
    default = make_model()
    assert math.isclose(catch_command(math.radians(30.0), default).direction, 30.0)
    assert catch_command(math.radians(170.0), default).direction == 90.0
    assert catch_command(math.radians(-170.0), default).direction == -90.0
    narrow = make_model(ServerParams(min_catch_angle=-45.0, max_catch_angle=60.0))
    assert catch_command(math.radians(170.0), narrow).direction == 60.0
    assert catch_command(math.radians(-170.0), narrow).direction == -45.0
