"""Many matches per call: the batched soccer env.

``soccer_env.vector_env(scenario, num_envs=N, **overrides)`` steps N independent matches
of one scenario in lockstep. Every match is the single :func:`soccer_env.parallel_env`
(the reference): for the same seeds and actions its trajectory is bitwise the one of N
single envs (``tests/test_vector_env.py`` checks observations, rewards, reward terms,
ends, scores and the whole simulator state over thousands of cycles, referee on, 1v1 and
11v11, through automatic resets).

What is batched:

* the simulator state: every array of :class:`~soccer_env.simulator.Simulator`
  (positions, velocities, angles, stamina, legs, flags, counters) lives in one array
  with the match as its first axis (``venv.state["pos"]`` is (N, n + 1, 2)); each
  match's ``Simulator`` works on views of it;
* the cycle's physics, in compiled kernels over all matches
  (:mod:`soccer_env.vector_kernels`): action decoding, dash effects, command flags,
  acceleration, noise, moving (goal posts), decay, the "rcss" collisions, stamina, the
  observations. Each match's random draws come from its own seeded generator, in the
  single simulator's order.

What runs per match, in Python: the commands with a referee callback (``Simulator.act``:
kicks, tackles, catches, moves), the referee (``Referee.analyse`` and its hooks, every
play mode), the env's bookkeeping (goals, possession, episode end) and the reward terms.
They are the single env's own code, called on each match.

A match's ``get_state``/``set_state`` are not supported inside a vector env (a restored
simulator would leave the batched arrays). The kernels that draw random numbers are
compiled once per process (a few seconds at
the first step: the generator's C function is a constant of the compiled code).

Refused clearly: ``collision_model="pymunk"`` (not batched: use ``parallel_env``), wind,
``obs_kind`` other than ``"full"``, rendering and ``record_rcg``.

Gymnasium's vector conventions, mapped onto many agents (``A`` agents per match in
``venv.agents`` order, left team then right, ``D`` the observation length)::

    venv.num_envs                    N
    venv.single_observation_space    one agent's Box (D,) float32
    venv.single_action_space         one agent's Box (13,) float32 or Discrete(56)
    venv.observation_space           Box (N, A, D) float32
    venv.action_space                Box (N, A, 13) or MultiDiscrete (N, A); sample()
                                     is a valid action for every agent of every match
    reset(seed=s)                    match m is seeded s + m (a list: one seed each;
                                     None: each continues its own generator)
                                     -> obs (N, A, D), infos {"score": (N, 2)}
    step(actions)                    actions (N, A, 13) / (N, A) ints
                                     -> obs (N, A, D) float32, rewards (N, A) float64,
                                        terminations (N,) bool, truncations (N,) bool,
                                        infos: "score" (N, 2) int64 (left, right goals
                                        at the end of the step), "reward_terms"
                                        {term: (N, A) float64}; in a step where a
                                        match ended also "final_obs" (N, A, D) and
                                        its mask "_final_obs" (N,) bool

All agents of a match end together, so ends are per match. Automatic reset is
Gymnasium's ``AutoresetMode.SAME_STEP`` (``venv.metadata["autoreset_mode"]``): a match
that ends in a step is reset in that step (its generator continues, as a single env's
``reset()`` without a seed); ``obs[m]`` is then the new episode's first observation,
``infos["final_obs"][m]`` the last one of the ended episode, and ``score`` /
``reward_terms`` / ``rewards`` those of the ended episode's last step.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium
import numpy as np
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from soccer_env import vector_kernels as VK
from soccer_env.actions import _SELECT_KIND, SELECT
from soccer_env.env import SoccerParallelEnv
from soccer_env.observations import MODE_CODE
from soccer_env.params import EPS, GOAL_POST_RADIUS
from soccer_env.simulator import (
    CATCH, DASH, KICK, KICK_REFUSED_MODES, MOVE, NOOP, STOPPAGE_MODES, TACKLE, TURN,
    Simulator,
)  # fmt: skip

__all__ = ["SoccerVectorEnv", "vector_env"]

#: Simulator arrays held batched (``Simulator._STATE_ARRAYS``)
STATE_ARRAYS: tuple[str, ...] = Simulator._STATE_ARRAYS

_MODE_CLASS: dict[str, int] = {
    **dict.fromkeys(STOPPAGE_MODES, VK.STOPPAGE),
    "before_kick_off": VK.BEFORE_KICK_OFF,
    "time_over": VK.TIME_OVER,
}


def _act_rest(sim: Simulator, kind: np.ndarray, a0: np.ndarray, a1: np.ndarray) -> None:
    """``Simulator.act``'s tackles, catches and moves (after its dashes, turns, kicks)."""
    for i in np.flatnonzero(kind >= TACKLE):
        if sim.command_done[i]:
            continue
        k = kind[i]
        if k == TACKLE:
            sim._tackle(int(i), float(a0[i]), False)
        elif k == CATCH:
            sim._catch(int(i), float(a0[i]))
        elif k == MOVE:
            sim._move(int(i), float(a0[i]), float(a1[i]))


def vector_env(scenario: str | None = None, *, num_envs: int = 8, **overrides: Any) -> SoccerVectorEnv:
    """N matches of ``scenario`` stepped in lockstep (spec: the module docstring)."""
    return SoccerVectorEnv(scenario, num_envs=num_envs, **overrides)


class SoccerVectorEnv:
    """N soccer matches in lockstep with batched state and kernels (module docs).

    Args:
        scenario: a scenario name or TOML path (as for ``parallel_env``).
        num_envs: the number of matches N (≥ 1).
        autoreset: reset a match in the step it ends (``SAME_STEP``); ``False``: an
            ended match waits for :meth:`reset_match` (``step`` refuses to run until
            then; its rows of the step's outputs are its last ones).
        **overrides: configuration keys, as for ``parallel_env``.

    Raises:
        ValueError: a bad ``num_envs``, or a configuration the batched env does not run
            (the message says which and what to use instead).
    """

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(
        self, scenario: str | None = None, *, num_envs: int = 8, autoreset: bool = True,
        **overrides: Any,
    ) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs must be an integer >= 1, got {num_envs!r}")
        for key in ("render_mode", "record_rcg", "record_rcl"):
            if overrides.get(key):
                raise ValueError(f"vector_env does not support {key}; use parallel_env for it")
        n_envs = int(num_envs)
        self.envs = [SoccerParallelEnv(scenario, **overrides) for _ in range(n_envs)]
        e0 = self.envs[0]
        cfg, p = e0.config, e0.params
        if cfg.obs_kind != "full":
            raise ValueError(
                f"vector_env runs obs_kind='full' only, got {cfg.obs_kind!r}; use parallel_env"
            )
        if p.collision_model != "rcss":
            raise ValueError(
                f"vector_env runs collision_model='rcss' only, got {p.collision_model!r} "
                "(the pymunk solver is not batched); use parallel_env for it"
            )
        probe = Simulator(
            p, n_left=cfg.team_size_left, n_right=cfg.team_size_right, goalies=cfg.goalies,
            rng=0,
        )  # fmt: skip
        if probe._wind_rand >= EPS:
            raise ValueError("vector_env does not run wind; set wind_none=True or use parallel_env")
        self.config = cfg
        self.num_envs = n_envs
        self.agents = list(e0.possible_agents)
        self.possible_agents = self.agents
        n = len(self.agents)
        self.single_observation_space = e0.observation_kind.space
        self.single_action_space = e0.action_kind.space
        self.observation_space = batch_space(batch_space(self.single_observation_space, n), n_envs)
        self.action_space = batch_space(batch_space(self.single_action_space, n), n_envs)
        self._discrete = cfg.action_kind == "discrete"
        # --- batched state: every Simulator array with a match axis -----------------------
        self.state: dict[str, np.ndarray] = {
            name: np.zeros((n_envs,) + getattr(probe, name).shape, getattr(probe, name).dtype)
            for name in STATE_ARRAYS
        }
        self._probe = probe
        self._kind = np.zeros((n_envs, n), dtype=np.int64)
        self._a0 = np.zeros((n_envs, n))
        self._a1 = np.zeros((n_envs, n))
        self._kickable = np.zeros((n_envs, n), dtype=bool)
        for m, e in enumerate(self.envs):  # the envs' command arrays and flags are views
            e._kind, e._a0, e._a1 = self._kind[m], self._a0[m], self._a1[m]
            e._match.kickable = self._kickable[m]
        self._addr = np.zeros(n_envs, dtype=np.uint64)
        self._kick_accel = np.zeros((n_envs, n, 2))
        self._kick_state = np.zeros((n_envs, n), dtype=np.int64)
        self._kick_allowed = np.zeros(n_envs, dtype=bool)
        self._kicks = np.zeros(n_envs, dtype=bool)
        self._extra = np.zeros(n_envs, dtype=bool)
        self._cls = np.zeros(n_envs, dtype=np.int64)
        self._play_on = np.zeros(n_envs, dtype=bool)
        self._holder = np.zeros(n_envs, dtype=np.int64)
        self._touched = np.zeros((n_envs, n), dtype=np.int64)
        self._overlap = np.zeros(n_envs, dtype=bool)
        self._active = np.ones(n_envs, dtype=bool)
        self._bad = np.zeros(n_envs, dtype=np.int64)
        self._score = np.zeros((n_envs, 2), dtype=np.int64)
        self._mode_l = np.zeros(n_envs, dtype=np.int64)
        self._mode_r = np.zeros(n_envs, dtype=np.int64)
        self._t_episode = np.zeros(n_envs)
        self._t_match = np.zeros(n_envs)
        ok = e0.observation_kind
        self._obs_kind = ok
        self._obs_shape = (n_envs, n, ok.dim)
        self._reward_names = tuple(e0._rewards.weights) or ()
        self._next_double = VK.next_double_address(np.random.default_rng(0))
        self._ready = False
        self.autoreset = bool(autoreset)
        self._ended = np.zeros(n_envs, dtype=bool)

    # ------------------------------------------------------------------------------------
    def _seeds(self, seed: int | Sequence[int | None] | None) -> list[int | None]:
        if seed is None:
            return [None] * self.num_envs
        if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            return [int(seed) + m for m in range(self.num_envs)]
        seeds = list(seed)
        if len(seeds) != self.num_envs:
            raise ValueError(f"reset(seed=...) needs {self.num_envs} seeds, got {len(seeds)}")
        return seeds

    def _bind(self, m: int) -> None:
        """Match m's new Simulator onto row m of the batched arrays (its arrays become views)."""
        sim = self.envs[m].sim
        if VK.next_double_address(sim.rng) != self._next_double:
            raise ValueError("vector_env needs PCG64 generators in its matches")
        for name, arr in self.state.items():
            row = arr[m]
            row[...] = getattr(sim, name)
            setattr(sim, name, row)
        sim._kick_accel, sim._kick_state = self._kick_accel[m], self._kick_state[m]
        self._addr[m] = VK.state_address(sim.rng)

    def reset(
        self, seed: int | Sequence[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset every match (seeds: module docs; ``options`` as for ``parallel_env``)."""
        seeds = self._seeds(seed)
        obs = np.empty(self._obs_shape, dtype=np.float32)
        agents = self.agents
        for m, e in enumerate(self.envs):
            o, _ = e.reset(seed=seeds[m], options=options)
            self._bind(m)
            obs[m] = np.stack([o[a] for a in agents])
            self._score[m] = e._match.score
        self._ready = True
        self._ended[:] = False
        if seed is not None:
            self.action_space.seed(None if seeds[0] is None else seeds[0])
        return obs, {"score": self._score.copy()}

    def reset_match(
        self, m: int, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> np.ndarray:
        """Reset match ``m`` alone (``seed``: its env's ``reset(seed=)``); returns its
        observations (A, D)."""
        if not self._ready:
            raise RuntimeError("reset_match() before reset(); call reset() first")
        e = self.envs[m]
        o, _ = e.reset(seed=seed, options=options)
        self._bind(m)
        self._score[m] = e._match.score
        self._ended[m] = False
        return np.stack([o[a] for a in self.agents])

    def _decode(self, actions: Any) -> None:
        act = self.envs[0].action_kind
        if self._discrete:
            a = np.asarray(actions)
            if a.shape != self._kind.shape or a.dtype.kind not in "iu":
                raise ValueError(
                    f"actions must be integers of shape {self._kind.shape} (matches, agents), "
                    f"got {a.dtype} {a.shape}"
                )
            bad = (a < 0) | (a >= act._n)
            if bad.any():
                m, i = (int(v) for v in np.argwhere(bad)[0])
                raise ValueError(
                    f"action for match {m}, agent {self.agents[i]!r} must be in "
                    f"0..{act._n - 1}, got {int(a[m, i])}"
                )
            VK.decode_table(a.astype(np.int64), act._goalie, act.t_kind, act.t_a0, act.t_a1,
                            CATCH, NOOP, self._kind, self._a0, self._a1)  # fmt: skip
            return
        a = np.asarray(actions)
        shape = self._kind.shape + act.space.shape
        if a.shape != shape or a.dtype.kind not in "biuf":
            raise ValueError(
                f"actions must be numbers of shape {shape} (matches, agents, values), "
                f"got {a.dtype} {a.shape}"
            )
        VK.decode_commands(a.astype(np.float64), act._goalie, act.lo, act.hi, len(SELECT),
                           _SELECT_KIND, self._kind, self._a0, self._a1, self._bad)  # fmt: skip
        if (self._bad >= 0).any():
            m = int(np.flatnonzero(self._bad >= 0)[0])
            i = int(self._bad[m])
            raise ValueError(
                f"action for match {m}, agent {self.agents[i]!r} is not finite: "
                f"{a[m, i].tolist()} (NaN and infinity are refused)"
            )

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict]:
        """One server cycle of every match (arrays: module docs).

        Raises:
            RuntimeError: before :meth:`reset`.
            ValueError: actions of the wrong shape or type, out of range or not finite
                (the message names the match and the agent).
        """
        if not self._ready:
            raise RuntimeError("step() called before reset(); call reset() first")
        if self._ended.any():
            m = int(np.flatnonzero(self._ended)[0])
            raise RuntimeError(f"match {m} has ended; call reset_match({m}) (autoreset=False)")
        self._decode(actions)
        envs = self.envs
        n_envs = self.num_envs
        cls, play_on, holder = self._cls, self._play_on, self._holder
        st, pr = self.state, self._probe
        kick_ok = self._kick_allowed
        prev_modes = []
        for m, e in enumerate(envs):
            mode = e.sim.play_mode
            prev_modes.append(mode)
            kick_ok[m] = mode not in KICK_REFUSED_MODES
        prev_ball = st["pos"][:, 0].tolist()
        kinds = self._kind
        VK.act_basic(
            kinds, self._a0, self._a1, kick_ok, self._addr, st["command_done"], st["leg_on"],
            st["leg_busy"], st["leg_power"], st["leg_dir"], st["leg_rate"], st["dash_cycles"],
            st["pos"], st["vel"], st["acc"], st["body"], st["body_c"], self._kick_accel,
            self._kick_state, self._kicks, self._extra, pr.inertia, pr.rand, pr.kickable_area,
            pr.psize, pr.kick_power_rate, pr.kickable_margin, pr.kick_rand, pr._dash_limits,
            pr._turn_limits, pr._kick_limits, pr.params.ball_size, pr.params.ball_speed_max,
            pr.params.ball_decay, pr.params.side_dash_rate, pr.params.back_dash_rate,
            pr._player_rand, pr._kick_rand, TURN, KICK, DASH, TACKLE,
        )  # fmt: skip
        kicks, extra = self._kicks, self._extra
        before = []
        for m, e in enumerate(envs):  # the rest of Simulator.act, then the mode class
            sim = e.sim
            if kicks[m]:
                sim._after_kicks()
            if extra[m]:
                _act_rest(sim, kinds[m], self._a0[m], self._a1[m])
            pbx, pby = prev_ball[m]
            before.append((prev_modes[m], pbx, pby, sim.kicked_by))
            mode = sim.play_mode
            c = _MODE_CLASS.get(mode, VK.PLAYING)
            if c == VK.STOPPAGE:
                sim.ball_holder = -1
            cls[m] = c
            play_on[m] = mode == "play_on"
            holder[m] = sim.ball_holder
        st, pr = self.state, self._probe
        VK.cycle_motion(
            cls, play_on, holder, self._addr, st["pos"], st["vel"], st["acc"], st["body"],
            st["body_c"], st["neck"], st["neck_c"], st["stamina"], st["effort"], st["leg_on"],
            st["leg_power"], st["leg_dir"], st["leg_rate"], st["leg_busy"],
            st["turn_neck_done"], st["dash_cycles"], st["tackle_cycles"], st["foul_cycles"],
            st["command_done"], st["dash_count"], st["collided"], st["post_collided"],
            self._touched, self._overlap, pr.extra_stamina, pr.dash_power_rate, pr.psize,
            pr.slowness, pr.rand, pr.accel_max, pr.speed_max, pr.size, pr.decay,
            GOAL_POST_RADIUS, pr._post_x, pr._post_y, pr.params.min_dash_power,
            pr.params.max_dash_power, pr._player_rand, pr._any_rand,
        )  # fmt: skip
        touched, overlap = self._touched, self._overlap
        for m, e in enumerate(envs):  # the held ball, the referee and the clock, per match
            sim = e.sim
            ref = sim.referee
            c = cls[m]
            if overlap[m] and ref is not None:
                for i in np.flatnonzero(touched[m]):
                    ref.ball_touched(int(i))
            if c == VK.PLAYING:
                if sim.ball_holder >= 0:
                    sim._place_held_ball()
                sim.time += 1
                sim.stoppage = 0
                if ref is not None:
                    ref.analyse()
            elif c == VK.STOPPAGE:
                if sim.ball_holder >= 0:
                    sim._place_held_ball()
                sim.stoppage += 1
                if ref is not None and ref.analyse():
                    sim.time += 1
                    sim.stoppage = 0
            else:
                sim.stoppage += 1
                if c == VK.BEFORE_KICK_OFF and ref is not None:
                    ref.analyse()
        p = pr.params
        VK.cycle_stamina(
            self._active, st["stamina"], st["effort"], st["recovery"], st["capacity"],
            st["catch_ban"], pr.effort_min, pr.effort_max, pr.stamina_inc_max, p.stamina_max,
            p.recover_dec_thr, p.recover_dec, p.recover_min, p.effort_dec_thr, p.effort_dec,
            p.effort_inc_thr, p.effort_inc, p.stamina_capacity,
        )  # fmt: skip
        n = len(self.agents)
        rewards = np.zeros((n_envs, n))
        terms_out = {t: np.zeros((n_envs, n)) for t in self._reward_names}
        terminated = np.zeros(n_envs, dtype=bool)
        truncated = np.zeros(n_envs, dtype=bool)
        ok = self._obs_kind
        mode_l, mode_r, reg = ok._mode_l, ok._mode_r, ok._regulation
        for m, e in enumerate(envs):  # the env's bookkeeping and rewards, per match
            sim = e.sim
            sim.kicked_by = frozenset()
            sim.recorded_tackles.clear()
            sim.cycle += 1
            score, terminated[m], truncated[m] = e._settle(*before[m])
            total, terms = e._rewards.compute(sim, e._events)
            rewards[m] = total
            for t, v in terms.items():
                terms_out[t][m] = v
            self._score[m] = score
            holder[m] = sim.ball_holder
            code = MODE_CODE[sim.play_mode]
            self._mode_l[m] = mode_l[code]
            self._mode_r[m] = mode_r[code]
            mv = e._match
            self._t_episode[m] = mv.cycle / mv.max_cycles
            self._t_match[m] = sim.time / reg if reg > 0 else 0.0
        obs = self._observe()
        done = terminated | truncated
        infos: dict[str, Any] = {"score": self._score.copy(), "reward_terms": terms_out}
        if done.any() and not self.autoreset:
            self._ended |= done
            for m in np.flatnonzero(done):
                envs[m].agents = []
                if envs[m]._rcg is not None:
                    envs[m]._rcg.finish()
        elif done.any():
            infos["final_obs"] = np.where(done[:, None, None], obs, 0.0).astype(np.float32)
            infos["_final_obs"] = done.copy()
            agents = self.agents
            for m in np.flatnonzero(done):
                e = envs[m]
                e.agents = []
                if e._rcg is not None:
                    e._rcg.finish()
                o, _ = e.reset()
                self._bind(int(m))
                obs[m] = np.stack([o[a] for a in agents])
        return obs, rewards, terminated, truncated, infos

    def _observe(self) -> np.ndarray:
        ok, st, pr = self._obs_kind, self.state, self._probe
        out = np.empty(self._obs_shape, dtype=np.float32)
        VK.full_obs_batch(
            out, st["pos"], st["vel"], st["body"], st["stamina"], pr.goalie,
            st["tackle_cycles"], st["foul_cycles"], self._kickable, pr.side, ok.mate_idx,
            ok.opp_idx, self._holder, self._mode_l, self._mode_r, ok.mode_offset, self._score,
            self._t_episode, self._t_match, ok._consts,
        )  # fmt: skip
        return out

    def close(self) -> None:
        """Close every match."""
        for e in self.envs:
            e.close()

    def __repr__(self) -> str:
        return f"SoccerVectorEnv(num_envs={self.num_envs}, agents={len(self.agents)})"
