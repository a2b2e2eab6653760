"""The opponents of a group of training matches: who plays each match, and their decisions.

A training vector env (:class:`~training.batched_vec_env.BatchedSoccerVecEnv`, or the
:class:`~training.vec_matches.MatchGroup` of :class:`~training.vec_env.SoccerVecEnv`)
draws each match's opponent from its pool and then, every step, needs that opponent's
actions for the observations of the step before. Both hosts here have one interface:

* ``pick(i, spec, seed)``: match i is now played by ``spec`` (a policy spec; one policy
  object per match and spec, kept across episodes), reset with ``seed``;
* ``submit(obs)``: the matches' observations ``(n, agents, dim)`` the opponents decide
  on next (every agent's rows, in the env's agent order);
* ``collect()``: their actions, one ``{agent: action}`` per match
  (:func:`agents.action_map.decide_many`: the action-map teams of all matches decided
  together).

:class:`Opponents` decides in this process, at ``submit``. :class:`OpponentProcess`
hosts the same object in a worker process: ``submit`` sends the observations and
returns at once, so the opponents decide while the learner's policy runs its forward
pass on the same observations (SB3 calls ``step`` only after it), and ``collect`` waits
for the answer. On two cores that hides most of the scripted opponents' cost. An
opponent's decision depends only on the observations it is given and its own state,
and both hosts decide the same observations in the same order, so the actions and every
trajectory are the same bit for bit (``tests/test_opponent_host.py``).

This module imports neither torch nor SB3 (``sb3:`` opponents import them when built).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

import soccer_env
from agents.action_map import decide_many
from training.opponents import make_team_policy
from training.workers import Worker, context


class Opponents:
    """The opponents of ``len(envs)`` matches, deciding in this process (module docs).

    Args:
        envs: one env per match (its agents and parameters build the policies; the same
            env may serve several matches).
        side: the opponents' side, ``"left"`` or ``"right"``.
        agents: the env's agents, in the order of ``submit``'s rows.
    """

    def __init__(self, envs: Sequence[Any], side: str, agents: Sequence[str]) -> None:
        self.envs = list(envs)
        self.side = side
        self.agents = list(agents)
        self.policies: list[Any] = [None] * len(self.envs)
        self._cache: list[dict[str, Any]] = [{} for _ in self.envs]
        self._result: list[dict[str, Any]] | None = None

    def pick(self, i: int, spec: str, seed: int) -> None:
        """Match ``i`` is played by ``spec`` from now on, reset with ``seed``."""
        cache = self._cache[i]
        if spec not in cache:
            cache[spec] = make_team_policy(spec, env=self.envs[i], side=self.side)
        self.policies[i] = cache[spec]
        self.policies[i].reset(seed)

    def submit(self, obs: np.ndarray) -> None:
        """Decide on the observations ``(n, agents, dim)`` now; :meth:`collect` returns
        the actions (a result never collected is dropped by the next ``submit``, as
        :class:`OpponentProcess` drops it)."""
        agents = self.agents
        self._result = decide_many(
            self.policies, [dict(zip(agents, obs[i])) for i in range(len(obs))]
        )

    def collect(self) -> list[dict[str, Any]]:
        """The opponents' actions on the submitted observations (``{}`` for every match
        before the first ``submit``)."""
        out, self._result = self._result, None
        return out if out is not None else [{} for _ in self.policies]

    @property
    def pids(self) -> list[int]:
        """Process ids of the worker processes deciding here (none)."""
        return []

    def close(self) -> None:
        """Nothing to release (the interface of :class:`OpponentProcess`)."""


class OpponentServer(Opponents):
    """The :class:`Opponents` a worker process hosts: ``n`` matches of ``scenario``
    (one env of the scenario serves all of them)."""

    def __init__(
        self,
        scenario: str,
        n: int,
        side: str,
        agents: Sequence[str],
        overrides: dict[str, Any],
    ) -> None:
        env = soccer_env.parallel_env(scenario, **overrides)
        super().__init__([env] * n, side, agents)

    def decide_packed(
        self, picks: Sequence[tuple[int, str, int]], obs: np.ndarray
    ) -> tuple:
        """The picks made since the last call, then the actions on ``obs``, packed for
        the pipe (:func:`pack_actions`): what :class:`OpponentProcess` asks for."""
        for i, spec, seed in picks:
            self.pick(i, spec, seed)
        self.submit(obs)
        return pack_actions(self.collect(), self.agents)


def pack_actions(actions: list[dict[str, Any]], agents: Sequence[str]) -> tuple:
    """``actions`` (one ``{agent: action}`` per match) as ``("arrays", rows, values)``
    where every action is an array of one shape and dtype (``rows``: per match the
    indices in ``agents`` of its acting agents, ``values``: their actions stacked, in
    that order), which pickles in one piece; else ``("dicts", actions)``."""
    flat = [v for d in actions for v in d.values()]
    if not flat or not all(isinstance(v, np.ndarray) for v in flat):
        return ("dicts", actions)
    first = flat[0]
    if any(v.shape != first.shape or v.dtype != first.dtype for v in flat):
        return ("dicts", actions)
    index = {a: k for k, a in enumerate(agents)}
    rows = [[index[a] for a in d] for d in actions]
    return ("arrays", rows, np.stack(flat))


def unpack_actions(packed: tuple, agents: Sequence[str]) -> list[dict[str, Any]]:
    """The actions of :func:`pack_actions` (the arrays are rows of one array)."""
    if packed[0] == "dicts":
        return packed[1]
    _, rows, values = packed
    out: list[dict[str, Any]] = []
    k = 0
    for r in rows:
        out.append({agents[j]: values[k + n] for n, j in enumerate(r)})
        k += len(r)
    return out


class OpponentProcess:
    """The opponents of ``n`` matches, deciding in a worker process (module docs).

    Args:
        scenario: the env scenario; ``overrides`` its configuration.
        n: the number of matches.
        side: the opponents' side.
        agents: the env's agents, in the order of ``submit``'s rows.
        start_method: the multiprocessing start method (:func:`training.workers.context`).

    Raises:
        RuntimeError: the worker could not build the opponents (its traceback).
    """

    def __init__(
        self,
        scenario: str,
        n: int,
        side: str,
        agents: Sequence[str],
        overrides: dict[str, Any],
        start_method: str | None = None,
    ) -> None:
        self.n = n
        self.agents = list(agents)
        self._picks: list[tuple[int, str, int]] = []
        self._pending = False
        self._worker: Worker | None = Worker(
            context(start_method),
            OpponentServer,
            dict(
                scenario=scenario,
                n=n,
                side=side,
                agents=list(agents),
                overrides=dict(overrides),
            ),
        )

    @property
    def pid(self) -> int:
        """The worker's process id (for CPU accounting)."""
        if self._worker is None:
            raise RuntimeError("the opponent process is closed")
        return int(self._worker.process.pid)

    @property
    def pids(self) -> list[int]:
        """``[pid]``."""
        return [self.pid]

    def pick(self, i: int, spec: str, seed: int) -> None:
        """As :meth:`Opponents.pick` (sent with the next ``submit``)."""
        self._picks.append((i, spec, int(seed)))

    def submit(self, obs: np.ndarray) -> None:
        """Send the observations; the worker starts deciding at once. A decision
        submitted before and never collected is waited for and dropped first."""
        if self._worker is None:
            raise RuntimeError("the opponent process is closed")
        if self._pending:
            self._worker.receive()
        picks, self._picks = self._picks, []
        self._worker.send("decide_packed", picks, np.ascontiguousarray(obs))
        self._pending = True

    def collect(self) -> list[dict[str, Any]]:
        """The actions of the last ``submit`` (waits for the worker)."""
        if self._worker is None:
            raise RuntimeError("the opponent process is closed")
        if not self._pending:
            return [{} for _ in range(self.n)]
        self._pending = False
        return unpack_actions(self._worker.receive(), self.agents)

    def close(self) -> None:
        """End the worker process."""
        worker, self._worker = self._worker, None
        if worker is not None:
            if self._pending:
                try:
                    worker.receive()
                except RuntimeError:
                    pass
            worker.close()


class SplitOpponents:
    """The opponents of the first ``remote.n`` matches decide in a worker process
    (``remote``), those of the others in this process (``local``), at the same time.

    The process's share is started first at ``submit``; this process then decides its
    own share while the worker computes, and ``collect`` joins the two. Each match's
    opponent depends on its own observations only, so any split gives the same actions.
    """

    def __init__(self, remote: OpponentProcess, local: Opponents) -> None:
        self.remote, self.local = remote, local
        self.m = remote.n

    @property
    def pids(self) -> list[int]:
        """The worker's process id."""
        return self.remote.pids

    def pick(self, i: int, spec: str, seed: int) -> None:
        """As :meth:`Opponents.pick`."""
        if i < self.m:
            self.remote.pick(i, spec, seed)
        else:
            self.local.pick(i - self.m, spec, seed)

    def submit(self, obs: np.ndarray) -> None:
        """The worker's matches are sent, then this process decides its own."""
        self.remote.submit(obs[: self.m])
        self.local.submit(obs[self.m :])

    def collect(self) -> list[dict[str, Any]]:
        """The actions of every match, in match order."""
        return self.remote.collect() + self.local.collect()

    def close(self) -> None:
        """End the worker process."""
        self.remote.close()


def make_opponents(
    share: float,
    *,
    envs: Sequence[Any],
    side: str,
    agents: Sequence[str],
    scenario: str,
    overrides: dict[str, Any],
) -> Opponents | OpponentProcess | SplitOpponents:
    """The opponent host of ``len(envs)`` matches: the first ``round(share · n)`` of
    them decide in a worker process, the others in this one (``share`` 0: no worker;
    1 or ``True``: every match in the worker)."""
    share = float(share)
    if not 0.0 <= share <= 1.0:
        raise ValueError(
            f"opponent_worker = {share!r}: the share of the matches whose opponents "
            "decide in a worker process must be in [0, 1] (0: none, 1: all)"
        )
    n = len(envs)
    m = max(1, round(share * n)) if share else 0
    if m == 0:
        return Opponents(envs, side, agents)
    remote = OpponentProcess(scenario, m, side, agents, overrides)
    if m == n:
        return remote
    return SplitOpponents(remote, Opponents(envs[m:], side, agents))


__all__ = [
    "OpponentProcess",
    "OpponentServer",
    "Opponents",
    "SplitOpponents",
    "make_opponents",
    "pack_actions",
    "unpack_actions",
]
