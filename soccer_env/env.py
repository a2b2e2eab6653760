"""
# Soccer

| Import             | `import soccer_env; soccer_env.parallel_env("3v3")`                 |
|--------------------|----------------------------------------------------------------------|
| Registry           | `pettingzoo.make("parallel", "soccer_env/Soccer-v0", scenario="3v3")` (after `import soccer_env`) |
| Actions            | Continuous (`"commands"`, default) or discrete (`"discrete"`)        |
| Parallel API       | Yes (the AEC form: `soccer_env.env(...)`)                            |
| Manual Control     | No                                                                   |
| Agents             | `agents = ["left_1", ..., "left_N", "right_1", ..., "right_M"]`      |
| Agents (number)    | 1–22 (`team_size` 1–11 per side; a drill may field 0 on one side)   |
| Action Shape       | `(13,)` (`"commands"`) or `()` (`"discrete"`, 56 ids)                |
| Action Values      | `Box(-1, 1, (13,), float32)` or `Discrete(56)`                       |
| Observation Shape  | `(18 + 9·(2S−1) + 57 + 4,)`, S = player slots per team (268 for 11v11) |
| Observation Values | finite `Box`, float32 (bounds in `soccer_env.observations`)          |
| State Shape        | `(4 + 9·n_players + 57 + 4,)`                                        |

A multi-agent soccer match with the dynamics of the RoboCup soccer server (rcssserver
19.0.0, :class:`soccer_env.Simulator`) and, by default, its referee. One `step` is one
100 ms server cycle for every player at once; the roster is fixed and every agent
acts every cycle.

### Observations

One shared `Box` for all agents; its layout depends on the observation kind
(`obs_kind`). Each team sees the world turned so that it attacks +x: for the right team
(x, y) → (−x, −y) and body angles + π, as the server turns the world for its right-side
clients, so one policy can play either side. Kind `"full"` (default): self (position,
velocity, body angle as cos/sin, stamina, goalie, kickable, frozen), the ball (position,
velocity, position relative to self, held), every teammate and opponent in uniform order
(present, position, velocity, body, stamina, goalie), the play mode one-hot in the team's
own frame (`kick_in_us` / `kick_in_them` ...), the score (ours, theirs) and the time.
The exact layout is in `soccer_env.observations`; `env.decode_observation(obs)` returns a
structured view (metres, radians) so scripted agents can act from observations alone.
With heterogeneous `player_types` the full kind also carries each player's type (speed,
acceleration, dash and kick power rates, size, decay, stamina, effort, catch area, as
ratios to the default type; `soccer_env.obs_types`, kind `"full_types"`).
`state()` is the global state in the server's frame (`soccer_env.observations.global_state`).

### Actions

Kind `"commands"`: a score for each of no-op, dash, turn, kick, tackle, catch (the largest
wins) and the arguments dash power and direction, turn moment, kick power and direction,
tackle direction, catch direction, each in [−1, 1] and mapped onto the server's range;
catch is a no-op for field players. Kind `"discrete"`: 56 fixed commands (no-op, dashes
in 8 directions × 2 powers, 7 turns, kicks in 10 directions × 3 powers, tackle, catch).
Directions are body-relative, as in the server, so the right team needs no mirroring.
Out-of-range values are clipped as the server clips them; NaN/inf or a wrong shape raise
ValueError naming the agent; an agent missing from the action dict (or given `None`)
does nothing that cycle. `env.action_kind.encode(cmd)` / `.decode(action)` convert to and
from the typed commands of `soccer_env.commands`. Layouts: `soccer_env.actions`.

### Rewards

By default +1 to every player of the scoring team and −1 to every player of the other
team when a goal is scored. Shaped terms are selected and weighted in the `[rewards]`
table (`rewards={"ball_progress": 0.1}`): `scoring`, `ball_progress`, `possession`,
`first_touch`, `checkpoints` (GRF). Each selected term's unweighted value is in
`infos[agent]["reward_terms"]`; `infos[agent]["score"]` is (left goals, right goals).

### Starting State

The scenario's `[start]` table: a kick-off (players at formation spots in their own
halves, the ball at the centre, the referee's kick-off) or placed players and ball with
play on (drills); optional uniform jitter drawn from `np_random`.

### Episode End

All agents end together. Termination: the referee's `time_over` (the match is over);
the first goal if `end_on_goal`; play stopping if `end_on_out_of_play`; a change of
possession if `end_on_possession_change`. Truncation: after `max_cycles` steps
(`infos[agent]["TimeLimit.truncated"] = True`). `step` before `reset` or after the end
raises RuntimeError.

### Referee

With `referee = true` (default) `soccer_env.referee.Referee` runs the match: out of play,
set pieces, fouls, offside, back passes, half time; goals and the score come from its play
mode (`goal_l` / `goal_r`) and `referee.score`, and every ServerParams switch
(`use_offside`, `back_passes`, `free_kick_faults`, `half_time`, ...) passes through. With
`referee = false` the env is pure physics: `play_on` throughout, no out-of-play handling;
the env detects goals itself (the ball crossing a goal line between the posts, the
server's `crossGoalLine`) and, unless the episode ends, restarts from kick-off spots.

### Arguments

``` python
soccer_env.parallel_env(
    scenario=None,            # a name in configs/scenarios ("11v11", "3v3", "academy_penalty", ...) or a TOML path
    render_mode=None,         # None, "rgb_array" or "human"
    team_size=11,             # or team_size_left / team_size_right (0–11)
    goalies=True,             # or goalie_left / goalie_right
    max_cycles=8000,
    noise=True,
    collision_model="rcss",   # or "pymunk"
    obs_kind="full",
    action_kind="commands",   # or "discrete"
    obs_team_slots=0,         # 0: the bigger team's size; 11: one layout for every size
    rewards={"scoring": 1.0},
    referee=True,
    end_on_goal=False,
    end_on_out_of_play=False,
    end_on_possession_change=False,
    start={...},              # the [start] table: mode, ball, ball_vel, left, right, jitter, ball_jitter
    record_rcg=None,          # "match.rcg[.gz]" or "logs/ep{episode}.rcg": each episode's rcssserver game log
    record_rcl=False,         # True: its .rcl text log of the commands beside it (soccer_env.rcg)
    player_types="default",   # "hetero": the server's 18 types (seed 1), assigned as at its first kick-off; or a type id per player
    **server_params,          # any ServerParams name: use_offside=False, half_time=300, ...
)
```

`get_state()` / `set_state(s)` snapshot and restore the whole match (simulator, referee,
random generators); the restored env continues bitwise identically.

### Version History

* v0: initial release.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from typing import Any, cast

import gymnasium
import numpy as np
from gymnasium.utils import EzPickle, seeding
from pettingzoo import ParallelEnv
from pettingzoo.utils.conversions import parallel_to_aec_wrapper
from pettingzoo.utils.wrappers import OrderEnforcingWrapper

from soccer_env import obs_kernels
from soccer_env import possession
from soccer_env import hetero
from soccer_env import rcg
from soccer_env.actions import ACTION_KINDS
from soccer_env.config import EnvConfig, Roster, make_config
from soccer_env.observations import (
    OBSERVATION_KINDS,
    MatchView,
    global_state,
    state_space,
)
from soccer_env.play_modes import (
    BEFORE_KICK_OFF,
    PLAY_ON,
    TIME_OVER,
    PlayMode,
)
from soccer_env.referee import Judge, Referee, goal_scored
from soccer_env.rewards import Rewards, StepEvents
from soccer_env.scenarios import put_ball, put_players
from soccer_env.simulator import Simulator

FPS = 10  # one cycle is 100 ms
RENDER_WIDTH = 840

__all__ = ["SoccerParallelEnv", "env", "parallel_env", "raw_env"]


def parallel_env(
    scenario: str | None = None, *, render_mode: str | None = None, **overrides: Any
) -> SoccerParallelEnv:
    """The soccer environment, PettingZoo Parallel API (arguments: module docs)."""
    return SoccerParallelEnv(scenario, render_mode=render_mode, **overrides)


def raw_env(
    scenario: str | None = None, *, render_mode: str | None = None, **overrides: Any
) -> parallel_to_aec_wrapper:
    """The AEC form without the order-enforcing wrapper."""
    return parallel_to_aec_wrapper(
        parallel_env(scenario, render_mode=render_mode, **overrides)
    )


def env(
    scenario: str | None = None, *, render_mode: str | None = None, **overrides: Any
) -> OrderEnforcingWrapper:
    """The AEC form (``parallel_to_aec`` of :func:`parallel_env`, order enforced)."""
    return OrderEnforcingWrapper(
        raw_env(scenario, render_mode=render_mode, **overrides)
    )


class SoccerParallelEnv(ParallelEnv, EzPickle):
    """A soccer match as a PettingZoo ParallelEnv (spec: the module docstring).

    Args:
        scenario: a scenario name (``configs/scenarios``), a TOML path, or ``None`` for
            the defaults (``configs/env/default.toml``).
        render_mode: ``None``, ``"rgb_array"`` or ``"human"``.
        config: a ready :class:`~soccer_env.config.EnvConfig` (instead of ``scenario``).
        **overrides: configuration keys (module docs, :mod:`soccer_env.config`).

    Raises:
        ValueError: an unknown scenario, key or render mode, or a bad value.
    """

    metadata: dict[str, Any] = {
        "render_modes": ["human", "rgb_array"],
        "name": "soccer_v0",
        "is_parallelizable": True,
        "render_fps": FPS,
    }

    def __init__(
        self,
        scenario: str | None = None,
        *,
        render_mode: str | None = None,
        config: EnvConfig | None = None,
        **overrides: Any,
    ) -> None:
        EzPickle.__init__(
            self, scenario, render_mode=render_mode, config=config, **overrides
        )
        rcg_path, rcl = (
            overrides.pop("record_rcg", None),
            overrides.pop("record_rcl", False),
        )
        self._rcg = (
            rcg.EpisodeRecorder(rcg_path, rcl=rcl) if rcg_path is not None else None
        )
        self._player_types = overrides.pop(
            "player_types", "default"
        )  # soccer_env.hetero
        if config is not None:
            if scenario is not None:
                raise ValueError(
                    f"give a scenario ({scenario!r}) or a config, not both"
                )
            if not isinstance(config, EnvConfig):
                raise ValueError(f"config must be an EnvConfig, got {config!r}")
            cfg = config.replace(**overrides) if overrides else config
        else:
            cfg = make_config(scenario, **overrides)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode: {render_mode!r} is not supported; use one of "
                f"{self.metadata['render_modes']} or None"
            )
        self.config = cfg
        self.render_mode = render_mode
        self.params = cfg.params()
        self._type_table, self._type_ids = hetero.env_types(
            self._player_types, self.params, cfg
        )
        self.roster = roster = Roster.from_config(cfg)
        self.possible_agents = list(roster.agents)
        self.agents: list[str] = []
        self.max_cycles = cfg.max_cycles
        obs_kind = cfg.obs_kind
        if (
            obs_kind == "full" and self._type_ids is not None
        ):  # heterogeneous types: shown
            obs_kind = "full_types"
        self.observation_kind = OBSERVATION_KINDS[obs_kind](roster, self.params)
        kinds = ACTION_KINDS
        if (
            cfg.obs_kind == "see"
        ):  # the senses add turn_neck and change_view to the actions
            from soccer_env.actions_see import SENSOR_ACTION_KINDS

            kinds = {**ACTION_KINDS, **SENSOR_ACTION_KINDS}
        self.action_kind = kinds[cfg.action_kind](roster, self.params)
        self._to_senses = getattr(self.action_kind, "to_senses", None)
        obs_space, act_space = self.observation_kind.space, self.action_kind.space
        self.observation_spaces = dict.fromkeys(self.possible_agents, obs_space)
        self.action_spaces = dict.fromkeys(self.possible_agents, act_space)
        self.state_space = state_space(roster)
        self._rewards = Rewards(roster, self.params, cfg.rewards)
        n = roster.n
        self._buf = self.action_kind.new_buffer()
        self._kind = np.zeros(n, dtype=np.int64)
        self._a0 = np.zeros(n)
        self._a1 = np.zeros(n)
        self._area2 = np.full(n, self.params.kickable_area**2)
        self._side = roster.side
        self._match = MatchView(n, self.max_cycles)
        self._events = StepEvents()
        self._judge = Judge(self.params, self._place_players)
        self._max_ball_step2 = self._judge.max_ball_step2  # read by the batched env
        self._human = render_mode == "human"
        self.sim: Simulator | None = None
        # the compiled quiet cycle (soccer_env.vector_env.QuietCycle), made at the first
        # step where the configuration allows it; False: it does not
        self._quiet: Any = None
        self._score = [0, 0]
        self._possession = 0
        self._renderer: Any = None
        self._window: Any = None
        self.np_random, self.np_random_seed = seeding.np_random(None)

    # ------------------------------------------------------------------------------------
    # spaces
    def observation_space(self, agent: str) -> gymnasium.spaces.Space:
        """The (shared) observation space; ``ValueError`` for an unknown agent."""
        try:
            return self.observation_spaces[agent]
        except KeyError:
            raise ValueError(
                f"unknown agent {agent!r} (agents: {self.possible_agents})"
            ) from None

    def action_space(self, agent: str) -> gymnasium.spaces.Space:
        """The (shared) action space; ``ValueError`` for an unknown agent."""
        try:
            return self.action_spaces[agent]
        except KeyError:
            raise ValueError(
                f"unknown agent {agent!r} (agents: {self.possible_agents})"
            ) from None

    # ------------------------------------------------------------------------------------
    # episode
    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, dict[str, Any]]]:
        """Build a new match in the scenario's start state.

        Args:
            seed: reseeds ``np_random`` (every random draw of the episode derives from it).
            options: ``{"start": {...}}`` overrides the ``[start]`` table for this episode;
                other keys are ignored with a warning.

        Returns:
            Observations and infos of every agent.
        """
        if seed is not None:
            self.np_random, self.np_random_seed = seeding.np_random(seed)
        cfg = self.config
        if options:
            for key in options:
                if key != "start":
                    gymnasium.logger.warn(f"reset(): ignoring unknown option {key!r}")
            if "start" in options:
                cfg = cfg.replace(start=options["start"])
        rng = np.random.default_rng(int(self.np_random.integers(0, 2**63 - 1)))
        referee = cfg.referee
        sim = Simulator(
            self.params,
            n_left=cfg.team_size_left,
            n_right=cfg.team_size_right,
            goalies=cfg.goalies,
            team_names=("left", "right"),
            rng=rng,
            play_mode=BEFORE_KICK_OFF if referee else PLAY_ON,
        )
        if referee:
            Referee(sim)  # attaches itself to sim
        if (
            self._type_ids is not None
        ):  # player_types: each player's type (soccer_env.hetero)
            sim.set_type_table(self._type_table)
            for i, t in enumerate(self._type_ids):
                sim.change_player_type(i, t)
            self._area2[:] = sim.kickable_area**2
        obs = self._start_episode(sim, cfg)
        score = self._match.score
        infos = {a: {"score": score} for a in self.agents}
        if self._human:
            self.render()
        return dict(zip(self.agents, obs)), infos

    def _start_episode(self, sim: Simulator, cfg: EnvConfig) -> list[np.ndarray]:
        """The second half of :meth:`reset`, on a simulator just built for ``cfg``: the
        ball, the players, the kick-off, the env's bookkeeping; returns the agents'
        observations. ``SoccerVectorEnv``'s automatic resets renew a match's simulator in
        place and then call this."""
        kick_off = cfg.start.mode == "kick_off"
        put_ball(sim, cfg, self.np_random)  # first: placing players resolves collisions
        put_players(sim, cfg, self.np_random, kick_off_side=1 if kick_off else 0)
        if cfg.referee:
            if kick_off:
                sim.kick_off()
            else:
                sim.change_mode(PLAY_ON)
        self.sim = sim
        if self._rcg is not None:  # record_rcg: this episode's game log
            self._rcg.start(sim, self._current_score)
        self._episode_config = cfg
        self._score = [0, 0]
        self._cycle = 0
        m = self._match
        m.score, m.cycle, m.max_cycles = self._current_score(), 0, self.max_cycles
        # the player with the ball at his feet at the start owns it
        m.possessor = obs_kernels.kickable(
            sim.pos, self._area2, sim.ball_holder, m.kickable
        )
        self._possession = int(self._side[m.possessor]) if m.possessor >= 0 else 0
        self._rewards.reset(sim)
        self.observation_kind.reset(sim, self.np_random)
        self.agents = self.possible_agents[:]
        return self.observation_kind.observe(sim, m)

    def step(self, actions: Mapping[str, Any]) -> tuple[dict, dict, dict, dict, dict]:
        """One server cycle for every agent (actions: agent → action; missing: no-op).

        In order: the actions become commands (:meth:`_act`), the simulator runs its
        cycle, the judge rules on it and possession is updated (:meth:`_settle`), then the
        rewards, the observations and the infos. Where the configuration allows, the
        batched env's compiled cycle runs the commands to the rewards
        (``soccer_env.vector_env.QuietCycle``): bitwise these phases, in Python only from
        where something happens in the cycle.

        Raises:
            RuntimeError: before :meth:`reset`, or after the episode ended.
            ValueError: an unknown agent, or a malformed or non-finite action (the
                message names the agent).
        """
        sim = self._running_sim(actions)
        self.action_kind.fill(actions, self._buf)
        self.action_kind.to_sim(self._buf, self._kind, self._a0, self._a1)
        quiet = self._bound_quiet_cycle(sim)  # None: the Python phases below
        if quiet is not None:
            score, terminated, truncated, total, terms = quiet.step(self, sim)
        else:
            before = self._act()
            sim.step()
            score, terminated, truncated = self._settle(*before)
            total, terms = self._rewards.compute(sim, self._events)
        obs = self.observation_kind.observe(sim, self._match)
        infos = self._infos(self.agents, score, terms, truncated)
        out = (
            dict(zip(self.agents, obs)),
            dict(zip(self.agents, total)),
            dict.fromkeys(self.agents, terminated),
            dict.fromkeys(self.agents, truncated),
            infos,
        )
        if terminated or truncated:
            self._end_episode()
        if self._human:
            self.render()
        return out

    def _bound_quiet_cycle(self, sim: Simulator) -> Any:
        """The compiled cycle (``soccer_env.vector_env.QuietCycle``) bound to ``sim``,
        or None where this configuration or match needs the Python cycle throughout."""
        quiet = self._quiet
        if quiet is None:
            quiet = self._quiet_cycle()
        if not quiet:
            return None
        if (quiet.sim is not sim or quiet.rng is not sim.rng) and not quiet.bind(
            self, sim
        ):  # a new match (reset, set_state) it cannot run
            self._quiet = False
            return None
        return quiet

    def _quiet_cycle(self) -> Any:
        """The compiled quiet cycle of this env (``soccer_env.vector_env.QuietCycle``,
        made once); False where the configuration needs the Python cycle throughout."""
        from soccer_env.vector_env import QuietCycle  # it imports this module

        self._quiet = QuietCycle(self) if QuietCycle.supports(self) else False
        return self._quiet

    def _python_cycle(self) -> SoccerParallelEnv:
        """Make every later step of this env run the Python phases, never the compiled
        quiet cycle (for good: ``reset`` and ``set_state`` keep it so; a pickled copy
        does not). The reference the compiled paths, the single env's and the batched
        env's, are tested against (``tests/test_vector_env.py``). Returns the env."""
        self._quiet = False
        return self

    # ------------------------------------------------------------------------------------
    # the phases of step() (the batched env, soccer_env.vector_env, runs _act and _settle
    # per match around its own batched simulator step)
    def _running_sim(self, actions: Any) -> Simulator:
        """The match to step; errors for a step out of turn or actions that are no dict."""
        sim = self.sim
        if sim is None:
            raise RuntimeError("step() called before reset(); call reset() first")
        if not self.agents:
            raise RuntimeError("step() called after the episode ended; call reset()")
        if type(actions) is not dict and not isinstance(actions, Mapping):
            raise ValueError(
                f"actions must be a dict of agent -> action, got {actions!r}"
            )
        return sim

    def _act(self) -> tuple[PlayMode, float, float, frozenset[int]]:
        """The filled ``_kind``/``_a0``/``_a1`` commands given to the simulator; returns
        what :meth:`_settle` needs of the state before the cycle."""
        sim = self.sim
        if sim is None:
            raise RuntimeError("the env has no match yet; call reset() first")
        prev_mode = sim.play_mode
        pbx, pby = sim.pos[0].tolist()
        sim.act(self._kind, self._a0, self._a1)
        if self._to_senses is not None:  # obs_kind "see": turn_neck and change_view
            self._to_senses(self._buf, self.observation_kind.senses_of(sim))
        return prev_mode, pbx, pby, sim.kicked_by  # successful kicks and tackles

    def _settle(
        self, prev_mode: PlayMode, pbx: float, pby: float, kicked: frozenset[int]
    ) -> tuple[tuple[int, int], bool, bool]:
        """After the simulator's cycle: the judge's verdict, the score, possession, the
        step's events and the end of the episode; returns (score, terminated, truncated)."""
        sim = self.sim
        if sim is None:
            raise RuntimeError("the env has no match yet; call reset() first")
        cfg = self._episode_config
        self._cycle += 1
        bx, by = sim.pos[0].tolist()
        verdict = self._judge.judge(
            sim,
            prev_mode,
            (pbx, pby),
            (bx, by),
            restart_after_goal=not cfg.end_on_goal and not cfg.end_on_out_of_play,
        )
        if verdict.goal and sim.referee is None:
            self._score[0 if verdict.goal > 0 else 1] += 1
        m = self._match
        m.score = score = self._current_score()
        m.cycle = self._cycle
        prev_possession = self._possession
        toucher = self._update_possession(kicked)
        ev = self._events
        ev.goal, ev.prev_ball, ev.ball, ev.restarted = (
            verdict.goal,
            (pbx, pby),
            (bx, by),
            verdict.restarted,
        )
        ev.toucher, ev.possessor, ev.kicked = toucher, m.possessor, kicked
        ev.possession, ev.prev_possession = self._possession, prev_possession
        terminated = (
            (verdict.goal != 0 and cfg.end_on_goal)
            or sim.play_mode == TIME_OVER
            or (verdict.out_of_play and cfg.end_on_out_of_play)
            or (
                cfg.end_on_possession_change
                and prev_possession != 0
                and self._possession != prev_possession
            )
        )
        truncated = not terminated and self._cycle >= self.max_cycles
        return score, terminated, truncated

    def _update_possession(self, kicked: frozenset[int]) -> int:
        """Who can kick the ball (the observation's flags), who touched it and who has it
        now (``soccer_env.possession``); returns the cycle's toucher (−1: nobody)."""
        sim = self.sim
        if sim is None:
            raise RuntimeError("the env has no match yet; call reset() first")
        m = self._match
        obs_kernels.kickable(sim.pos, self._area2, sim.ball_holder, m.kickable)
        toucher = possession.toucher(sim, kicked)
        if toucher >= 0:
            m.possessor = toucher
            self._possession = possession.side_of(toucher, self._side)
        return toucher

    def _infos(
        self,
        agents: list[str],
        score: tuple[int, int],
        terms: Mapping[str, Any],
        truncated: bool,
    ) -> dict[str, dict[str, Any]]:
        """Every agent's info: its reward terms (unweighted), the score, the truncation."""
        names = tuple(terms)
        infos: dict[str, dict[str, Any]]
        if (
            not names
        ):  # every weight zero: no terms, but every agent still gets its info
            infos = {a: {"reward_terms": {}, "score": score} for a in agents}
        elif len(names) == 1:
            t0 = names[0]
            infos = {
                a: {"reward_terms": {t0: v}, "score": score}
                for a, v in zip(agents, terms[t0])
            }
        else:
            infos = {
                a: {"reward_terms": dict(zip(names, row)), "score": score}
                for a, row in zip(agents, zip(*terms.values()))
            }
        if truncated:
            for info in infos.values():
                info["TimeLimit.truncated"] = True
        return infos

    def _end_episode(self) -> None:
        """The episode is over: no agents are left; a running game log is closed."""
        self.agents = []
        if self._rcg is not None:
            self._rcg.finish()

    def _current_score(self) -> tuple[int, int]:
        """Goals (left, right): the referee's, or the judge's count with the referee off."""
        sim = self.sim
        if sim is None:
            raise RuntimeError("the env has no match yet; call reset() first")
        ref = sim.referee
        if ref is not None:
            left, right = cast(Referee, ref).score  # the env attaches this referee
            return (int(left), int(right))
        return (self._score[0], self._score[1])

    def _place_players(self, sim: Simulator, kick_off_side: int) -> None:
        """The judge's restarts: the players to this episode's start spots."""
        put_players(sim, self._episode_config, self.np_random, kick_off_side)

    def _crossed_goal_line(self, pbx: float, pby: float, bx: float, by: float) -> int:
        """The referee-off goal test (``soccer_env.referee.goal_scored``): +1 the ball went
        into the right goal (the left team scored), −1 into the left goal, 0 no goal."""
        p = self.params
        return goal_scored((pbx, pby), (bx, by), p.ball_size, p.goal_width)

    # ------------------------------------------------------------------------------------
    def state(self) -> np.ndarray:
        """The global state (server frame; layout: ``soccer_env.observations.global_state``)."""
        if self.sim is None:
            raise RuntimeError("state() called before reset()")
        return global_state(self.sim, self._match)

    def decode_observation(self, obs: np.ndarray) -> Any:
        """A structured view of an observation (see the observation kind's ``decode``)."""
        return self.observation_kind.decode(obs)

    @property
    def score(self) -> tuple[int, int]:
        """Goals (left, right) of the current episode."""
        return self._match.score

    def get_state(self) -> dict[str, Any]:
        """A snapshot of the whole match: simulator (every array, the referee, the pymunk
        world), random generators and the env's own counters.

        Raises:
            RuntimeError: before :meth:`reset`.
        """
        if self.sim is None:
            raise RuntimeError("get_state() called before reset()")
        m = self._match
        obs_state = getattr(self.observation_kind, "get_state", lambda: None)()
        return copy.deepcopy(
            {
                "sim": self.sim,
                "np_random": self.np_random,
                "cycle": self._cycle,
                "score": list(self._score),
                "possession": self._possession,
                "agents": list(self.agents),
                "rewards": self._rewards,
                "episode_config": self._episode_config,
                "max_cycles": self.max_cycles,
                "match": (
                    m.score,
                    m.cycle,
                    m.max_cycles,
                    m.kickable.copy(),
                    m.possessor,
                ),
                "obs_kind": obs_state,
            }
        )

    def set_state(self, state: Mapping[str, Any]) -> None:
        """Restore a :meth:`get_state` snapshot (it stays reusable); ``env.sim`` becomes a
        new object."""
        if not isinstance(state, Mapping) or "sim" not in state:
            raise ValueError("set_state() needs a snapshot from get_state()")
        s = copy.deepcopy(dict(state))
        if s["sim"].n_players != self.roster.n:
            raise ValueError("the snapshot is of a match with another roster")
        self.sim = s["sim"]
        self.np_random = s["np_random"]
        self._cycle = s["cycle"]
        self._score = s["score"]
        self._possession = s["possession"]
        self.agents = s["agents"]
        self._rewards = s["rewards"]
        self._episode_config = s["episode_config"]
        self.max_cycles = s["max_cycles"]
        m = self._match
        m.score, m.cycle, m.max_cycles, kick, m.possessor = s["match"]
        m.kickable[:] = kick
        if hasattr(self.observation_kind, "set_state"):
            self.observation_kind.set_state(s["obs_kind"])

    # ------------------------------------------------------------------------------------
    def render(self) -> np.ndarray | None:
        """``"rgb_array"``: an (H, W, 3) uint8 frame; ``"human"``: show it in a window."""
        if self.render_mode is None:
            gymnasium.logger.warn(
                "You are calling render method without specifying any render mode. "
                'Construct the env with render_mode="rgb_array" or "human".'
            )
            return None
        if self.sim is None:
            raise RuntimeError("render() called before reset()")
        try:
            from soccer_env import render
        except ImportError as e:  # pragma: no cover - depends on the installation
            raise gymnasium.error.DependencyNotInstalled(
                f"rendering needs soccer_env.render and its dependencies ({e}); "
                'install them with pip install "soccer-env[render]"'
            ) from e
        if self._renderer is None:
            self._renderer = render.Renderer(width=RENDER_WIDTH)
        frame = self._renderer.frame(self.sim, score=self._match.score)
        if self.render_mode == "rgb_array":
            return frame
        if self._window is None:
            self._window = render.HumanWindow(title="soccer_env")
        self._window.show(frame, fps=FPS)
        return None

    def close(self) -> None:
        """Close the render window, if one is open (and a running ``record_rcg`` log)."""
        if self._rcg is not None:
            self._rcg.finish()
        if self._window is not None:
            self._window.close()
            self._window = None
