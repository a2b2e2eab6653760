"""Reward terms: small per-agent functions of the cycle's events, weighted in config.

An agent's reward is ``sum(weight[t] * term[t])`` over the terms with a non-zero weight
(``[rewards]`` table, ``rewards=`` override); every such term's unweighted value is
reported in ``infos[agent]["reward_terms"]``. Default: ``scoring = 1``.

==================  ==========================================================================
term                per agent, per cycle
==================  ==========================================================================
``scoring``         +1 to every player of the team that scored, −1 to the other team.
``ball_progress``   the ball's advance towards the opponent goal, in half-pitch lengths
                    (Δx/52.5 in the team's frame); 0 in cycles where the ball was put in
                    place (a goal, a stoppage beginning, a restart, or any move longer
                    than physics allows). Zero-sum.
``possession``      +1 to every player of the team in possession, −1 to the other team, 0
                    while nobody has had the ball. Possession: the team of the last player
                    to touch the ball (a kick, a tackle, a collision with the ball, a
                    goalie holding it); at the start, of the player with the ball at his
                    feet.
``first_touch``     +1 to the player whose touch wins possession for his team (from the
                    other team, or the first possession of the episode).
``checkpoints``     Google Research Football's checkpoint reward: +0.1 each time the
                    player in possession first comes within 0.99 − 0.8·k/9 half-pitch
                    lengths (k = 0…9) of the opponent goal centre; a goal by the team pays
                    each player his uncollected checkpoints. At most 1 per player and
                    episode.
==================  ==========================================================================

A term is a class registered in :data:`REWARD_TERMS` (see :func:`register`) with
``reset(sim)`` and ``compute(sim, ev) -> (n_agents,) float64`` or ``None`` (all zero);
``ev`` is the :class:`StepEvents` of the cycle.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar, Protocol

import numpy as np

from soccer_env.config import Roster
from soccer_env.params import HALF_LENGTH, ServerParams

N_CHECKPOINTS = 10
CHECKPOINT_REWARD = 0.1

REWARD_TERMS: dict[str, type] = {}


def register(name: str):
    """Class decorator: make a reward term available under ``name`` in ``[rewards]``."""

    def deco(cls: type) -> type:
        setattr(
            cls, "name", name
        )  # the class attribute every kind has (setattr: for mypy)
        REWARD_TERMS[name] = cls
        return cls

    return deco


class StepEvents:
    """What happened in one cycle, as the reward terms and episode-end rules read it.

    Attributes:
        goal: +1 the left team scored, −1 the right team, 0 no goal.
        prev_ball: ball position before the cycle (global frame).
        ball: ball position after the cycle (before any restart placement).
        restarted: the ball may have been put in place this cycle (a goal, a stoppage
            beginning, a restart, a move longer than 2·ball_speed_max).
        toucher: the player who touched the ball this cycle (a kick, a tackle, a
            collision with it, a goalie holding it), −1 nobody.
        kicked: the players whose kick or tackle moved the ball this cycle.
        possessor: the player in possession after the cycle (the last to touch the ball,
            or at the start the player with the ball at his feet), −1 nobody yet.
        possession: the team in possession after the cycle (+1, −1; 0 nobody yet).
        prev_possession: the same before the cycle.
    """

    __slots__ = (
        "ball",
        "goal",
        "kicked",
        "possession",
        "possessor",
        "prev_ball",
        "prev_possession",
        "restarted",
        "toucher",
    )

    def __init__(self) -> None:
        self.goal = 0
        self.prev_ball = (0.0, 0.0)
        self.ball = (0.0, 0.0)
        self.restarted = False
        self.toucher = -1
        self.kicked: frozenset[int] = frozenset()
        self.possessor = -1
        self.possession = 0
        self.prev_possession = 0


class RewardTerm(Protocol):
    """What the env needs of a reward term."""

    name: ClassVar[str]

    def __init__(self, roster: Roster, params: ServerParams) -> None: ...
    def reset(self, sim: Any) -> None: ...
    def compute(self, sim: Any, ev: StepEvents) -> np.ndarray | None: ...


class _Term:
    name: ClassVar[str]

    def __init__(self, roster: Roster, params: ServerParams) -> None:
        self.roster = roster
        self.side = roster.side.astype(np.float64)
        self.zeros = np.zeros(roster.n)

    def reset(self, sim: Any) -> None:
        """No state to reset."""


@register("scoring")
class Scoring(_Term):
    """+1 to the scoring team, −1 to the other."""

    def compute(self, sim: Any, ev: StepEvents) -> np.ndarray | None:
        return self.side * float(ev.goal) if ev.goal else None


@register("ball_progress")
class BallProgress(_Term):
    """Ball advance towards the opponent goal, half-pitch lengths, team frame."""

    def compute(self, sim: Any, ev: StepEvents) -> np.ndarray | None:
        if ev.restarted:
            return None
        dx = (ev.ball[0] - ev.prev_ball[0]) / HALF_LENGTH
        return self.side * dx


@register("possession")
class Possession(_Term):
    """+1 to the team in possession, −1 to the other."""

    def compute(self, sim: Any, ev: StepEvents) -> np.ndarray | None:
        return self.side * float(ev.possession) if ev.possession else None


@register("first_touch")
class FirstTouch(_Term):
    """+1 to the player who wins the ball for his team."""

    def compute(self, sim: Any, ev: StepEvents) -> np.ndarray | None:
        if ev.toucher >= 0 and ev.possession != ev.prev_possession:
            r = self.zeros.copy()
            r[ev.toucher] = 1.0
            return r
        return None


@register("checkpoints")
class Checkpoints(_Term):
    """GRF's CheckpointRewardWrapper, per player (team frame, half-pitch units)."""

    def __init__(self, roster: Roster, params: ServerParams) -> None:
        super().__init__(roster, params)
        self.collected = np.zeros(roster.n, dtype=np.int64)
        k = np.arange(N_CHECKPOINTS)
        self.thresholds = 0.99 - 0.8 / (N_CHECKPOINTS - 1) * k

    def reset(self, sim: Any) -> None:
        self.collected[:] = 0

    def compute(self, sim: Any, ev: StepEvents) -> np.ndarray | None:
        r = self.zeros.copy()
        if ev.goal:
            scorers = self.side == ev.goal
            r[scorers] = CHECKPOINT_REWARD * (N_CHECKPOINTS - self.collected[scorers])
            self.collected[scorers] = N_CHECKPOINTS
            return r
        i = ev.possessor
        if i < 0 or self.collected[i] >= N_CHECKPOINTS:
            return None
        s = self.side[i]
        x, y = s * sim.pos[1 + i, 0], s * sim.pos[1 + i, 1]
        d = np.sqrt((x - HALF_LENGTH) ** 2 + y * y) / HALF_LENGTH
        reached = int(np.count_nonzero(self.thresholds >= d))  # thresholds decrease
        gain = reached - self.collected[i]
        if gain > 0:
            r[i] = CHECKPOINT_REWARD * gain
            self.collected[i] = reached
            return r
        return None


class Rewards:
    """The weighted sum of the selected terms (weights from config; 0 = not selected)."""

    def __init__(
        self, roster: Roster, params: ServerParams, weights: Mapping[str, float]
    ) -> None:
        self.roster = roster
        self.weights = {t: float(w) for t, w in weights.items() if w != 0.0}
        self.terms = {t: REWARD_TERMS[t](roster, params) for t in self.weights}
        self._items = [(t, self.weights[t], term) for t, term in self.terms.items()]
        self._zeros = [0.0] * roster.n

    def reset(self, sim: Any) -> None:
        for term in self.terms.values():
            term.reset(sim)

    def compute(
        self, sim: Any, ev: StepEvents
    ) -> tuple[list[float], dict[str, list[float]]]:
        """Total reward per agent and each term's unweighted values, as lists of floats
        in agent order (the lists may be shared: read them, do not change them)."""
        total = None
        values = {}
        for t, w, term in self._items:
            v = term.compute(sim, ev)
            if v is None:
                values[t] = self._zeros
                continue
            values[t] = v.tolist()
            total = w * v if total is None else total + w * v
        return (self._zeros if total is None else total.tolist()), values


__all__ = ["REWARD_TERMS", "RewardTerm", "Rewards", "StepEvents", "register"]
