"""Who touched the ball in a cycle, and which team has it.

The rule (the env's, not the server's: rcssserver keeps no possession):

* **the toucher** of a cycle is the goalie holding the ball, else — if the ball collided
  with players — the nearest of those players, else — if players kicked or tackled it
  successfully — the nearest of those, else nobody (−1);
* **the possessor** is the last toucher; a cycle without a toucher keeps him. At the
  start of an episode it is the player who can kick the ball (the nearest one if several
  can), or nobody;
* **possession** is the possessor's side (+1 left, −1 right), 0 before anyone had it.

"Nearest" is by the squared distance between the player's and the ball's centres after
the cycle (an exact tie goes to the first candidate in the order they are listed). The env keeps the possessor in its
:class:`~soccer_env.observations.MatchView` and the possession beside it; the reward
terms (``possession``, ``first_touch``) and ``end_on_possession_change`` read them from
the step's :class:`~soccer_env.rewards.StepEvents`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from soccer_env.simulator import Simulator


def toucher(sim: Simulator, kicked: frozenset[int]) -> int:
    """The player who touched the ball in the cycle just simulated (−1: nobody).

    Args:
        sim: the match, after its cycle.
        kicked: the players whose kick or tackle of this cycle took effect
            (``Simulator.kicked_by`` before the step).
    """
    holder = sim.ball_holder
    if holder >= 0:
        return int(holder)
    collided = sim.collided
    if collided[
        0
    ]:  # the ball collided: with players (a pair marks both of its objects)
        candidates = np.flatnonzero(collided[1:])
    elif kicked:
        candidates = np.fromiter(kicked, dtype=np.int64)
    else:
        return -1
    if candidates.size == 1:
        return int(candidates[0])
    d = sim.pos[1 + candidates] - sim.pos[0]
    return int(candidates[np.argmin(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1])])


def side_of(player: int, sides: np.ndarray) -> int:
    """The possession of ``player`` (his side, +1 or −1), 0 for nobody (−1)."""
    return int(sides[player]) if player >= 0 else 0


__all__ = ["side_of", "toucher"]
