"""The kick-off circle decided at the last bit, as rcssserver 19.0.0 decides it.

During a kick-off the side that does not kick is held out of the centre circle every
cycle, twice: ``OffsideRef`` (``placePlayersInTheirField``) moves a player inside the
9.15 + size circle onto its edge with its velocity kept, then ``FreeKickRef``
(``clearPlayersFromBall``) places a player found within the same distance at rest just
outside it (+1e-5). Whether the second test finds the edge point inside is decided by
its last bit, so it depends on every bit of the player's position and body angle, the
server's degree conversion among them: ``Deg2Rad(a) = a * DEG2RAD`` with
``DEG2RAD = M_PI / 180.0`` (``src/utility.h``), which differs from ``a * M_PI / 180``
in the last bit for about one integer angle in four (−51 among them).
"""

from __future__ import annotations

import math

from soccer_env.geometry import DEG2RAD, deg2rad, rad2deg
from soccer_env.params import ServerParams
from soccer_env.referee import Referee
from soccer_env.simulator import Simulator

CLEAR_R = 9.15 + 0.3  # KICK_OFF_CLEAR_DISTANCE + player_size

# match_5v5_s4, player l5 from cycle 450 (just put on the circle's edge after a goal, at
# rest): its command, then the recorded position and whether it was at rest (cleared)
# after the step (positions as recorded, 6 significant digits).
L5_AFTER_THE_GOAL = [
    ("(turn -51)", -7.6757, 5.51238, True),
    ("(dash 60)", -7.67764, 5.50968, True),
    ("(dash 80)", -7.68036, 5.50588, True),
    ("(dash 60)", -7.68247, 5.50292, False),
    ("(dash 80)", -7.6864, 5.49743, False),
    ("(dash 100)", -7.69229, 5.48921, True),
    ("(dash 80)", -7.69578, 5.48431, True),
    ("(dash 80)", -7.69945, 5.47914, False),
    ("(dash 60)", -7.70394, 5.47284, True),
    ("(dash 100)", -7.70914, 5.46551, True),
    ("(dash 60)", -7.71238, 5.46094, True),
    ("(dash 60)", -7.71574, 5.45619, True),
    ("(dash 60)", -7.71924, 5.45124, True),
    ("(dash 100)", -7.72544, 5.44243, False),
    ("(dash 80)", -7.7335, 5.43098, False),
    ("(dash 100)", -7.74444, 5.41538, True),
    ("(dash 60)", -7.74904, 5.40879, True),
    ("(dash 80)", -7.75549, 5.39953, False),
    ("(dash 80)", -7.7652, 5.38557, True),
    ("(dash 60)", -7.77058, 5.37779, False),
]


def _kick_off_r_with_l1_on_the_circle() -> Simulator:
    """The 5v5 recording's l5 at cycle 450, bit for bit, as a 1 v 1's left player."""
    sim = Simulator(
        ServerParams().noise_off(), n_left=1, n_right=1, rng=0, play_mode="play_on"
    )
    sim.referee = Referee(sim)
    sim.trainer("(move (player right 1) 10 0 180 0 0)")
    sim.trainer("(change_mode kick_off_r)")
    sim.pos[1] = (
        float.fromhex("-0x1.eb3e8c37ca8cap+2"),
        float.fromhex("0x1.60cab32003a22p+2"),
    )
    sim.vel[1] = 0.0
    sim.body[0] = sim.body_c[0] = float.fromhex("0x1.08a128e23cc07p-2")
    return sim


def test_a_player_dashing_at_the_kick_off_ball_is_cleared_as_the_server_clears_it():
    """Each dash moves l5 inside the circle; the server puts it on the edge and then
    either finds it inside (placed at rest at 9.45001 m) or not (velocity kept): 13 of
    these 20 cycles one way, 7 the other, matched cycle by cycle. Converting the first
    turn's −51° as −51·π/180 instead changes the body angle by one bit, and cycle 458 is
    decided the other way."""
    sim = _kick_off_r_with_l1_on_the_circle()
    assert sim.play_mode == "kick_off_r"
    for k, (command, x, y, at_rest) in enumerate(L5_AFTER_THE_GOAL, start=451):
        sim.command(0, command)
        sim.step()
        px, py = (float(v) for v in sim.pos[1])
        assert abs(px - x) < 1.0e-5 and abs(py - y) < 1.0e-5, (k, px, py)
        assert (tuple(sim.vel[1]) == (0.0, 0.0)) == at_rest, k
        r = math.hypot(px, py)
        assert r > CLEAR_R + 5.0e-6 if at_rest else abs(r - CLEAR_R) < 1.0e-12, (k, r)
    assert sim.play_mode == "kick_off_r"


def test_degrees_convert_with_the_servers_factor():
    assert DEG2RAD == math.pi / 180.0
    for a in (-51.0, 23.0, 178.0):  # angles where a * pi / 180 rounds differently
        assert a * math.pi / 180.0 != a * DEG2RAD
        assert deg2rad(a) == a * DEG2RAD
    assert rad2deg(1.0) == 180.0 / math.pi
