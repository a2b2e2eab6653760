"""The action-map team's memory (effort, play-mode clock, catch ban, stuck ball, last
touch, set-piece taker) is the rule written out plainly on arrays: every cycle of
recorded matches, :meth:`ActionMapPolicy._update_memory` leaves exactly the state the
reference below computes from the same state, world and previous world."""

from __future__ import annotations

import copy
import math
from types import SimpleNamespace

import numpy as np
import pytest

import agents
import soccer_env
from agents.action_map import TOUCH_NOISE, ActionMapPolicy
from soccer_env.observations import RelativeMode

STATE = (
    "effort",
    "last_stamina",
    "mode",
    "mode_cycles",
    "taker_lock",
    "last_touch_us",
    "catch_ban",
    "stuck_ref",
    "stuck_count",
)


def _reference_touches(m, prev, w):
    if prev is None or w.held_us or w.held_them or prev.n_them != w.n_them:
        return np.zeros(w.n_us, bool), np.zeros(w.n_them, bool)
    pvx, pvy = prev.ball_vel.tolist()
    wvx, wvy = w.ball_vel.tolist()
    decay = m.ball_decay
    change = float(np.hypot(wvx - pvx * decay, wvy - pvy * decay))
    speed = float(np.hypot(pvx, pvy))
    if not change > TOUCH_NOISE * speed + 0.03:
        return np.zeros(w.n_us, bool), np.zeros(w.n_them, bool)
    reach = m.kickable_area + 0.2
    d_us, d_them = prev.ball_dists()
    near_us = d_us <= reach
    near_them = d_them <= reach if prev.n_them else np.zeros(0, bool)
    return near_us, near_them


def _reference_update(s, w, m, p, prev, kicked):
    """The memory rule (the team's code before it was written on floats)."""
    st = w.us_stamina
    low, high = m.effort_dec_thr * m.stamina_max, m.effort_inc_thr * m.stamina_max
    effort = s.effort.copy()
    for k in range(len(st)):
        e = effort[k]
        if st[k] <= low:
            e = max(m.effort_min, e - m.effort_dec)
        if st[k] >= high:
            e = min(m.effort_max, e + m.effort_inc)
        if st[k] > s.last_stamina[k] + m.stamina_inc_max + 1.0:
            e = m.effort_max
        effort[k] = e
    s.effort = effort
    s.last_stamina = st.copy()
    if w.mode != s.mode:
        s.mode = w.mode
        s.mode_cycles = 0
        if w.mode != RelativeMode.PLAY_ON:
            s.taker_lock = -1
            s.last_touch_us = False
    else:
        s.mode_cycles += 1
    s.catch_ban = max(0, s.catch_ban - 1)
    if (
        w.mode != RelativeMode.PLAY_ON
        or math.hypot(*(w.ball - s.stuck_ref).tolist()) > p.ball_stuck_area
    ):
        s.stuck_ref, s.stuck_count = w.ball.copy(), 0
    else:
        s.stuck_count += 1
        if p.drop_ball_time > 0 and s.stuck_count >= p.drop_ball_time:
            s.stuck_ref, s.stuck_count = w.ball.copy(), 0
            s.taker_lock = -1
            s.last_touch_us = False
    touch_us, touch_them = _reference_touches(m, prev, w)
    if kicked or touch_us.any():
        s.last_touch_us = True
    if touch_them.any() and not kicked:
        s.last_touch_us = False
    if w.held_them:
        s.last_touch_us = False
    if s.taker_lock >= 0:
        others = kicked - {s.taker_lock}
        touch_us[s.taker_lock] = False
        if others or touch_us.any() or touch_them.any():
            s.taker_lock = -1
    return bool(touch_us.any() or touch_them.any())


def _same(a, b):
    if isinstance(a, np.ndarray):
        return a.dtype == np.asarray(b).dtype and a.tobytes() == np.asarray(b).tobytes()
    return type(a) is type(b) and a == b


@pytest.mark.parametrize(
    "scenario,opponent", [("1v1", "chaser"), ("3v3", "action_map")]
)
def test_memory_is_the_reference_rule(monkeypatch, scenario, opponent):
    seen = {"cycles": 0, "touches": 0, "changes": 0}
    real = ActionMapPolicy._update_memory

    def checked(self, w):
        ref = SimpleNamespace(**{a: copy.copy(getattr(self, a)) for a in STATE})
        before = (self.last_touch_us, self.taker_lock)
        touched = _reference_update(
            ref, w, self.model, self.params, self.prev_world, set(self.kicked)
        )
        real(self, w)
        for a in STATE:
            assert _same(getattr(self, a), getattr(ref, a)), (a, getattr(self, a))
        seen["cycles"] += 1
        seen["touches"] += touched
        seen["changes"] += before != (self.last_touch_us, self.taker_lock)

    monkeypatch.setattr(ActionMapPolicy, "_update_memory", checked)
    for seed in range(2):
        env = soccer_env.parallel_env(scenario, max_cycles=400)
        left = agents.make_policy("action_map", env=env, side="left", seed=seed)
        right = agents.make_policy(opponent, env=env, side="right", seed=seed)
        obs, _ = env.reset(seed=seed)
        left.reset(seed)
        right.reset(seed)
        while env.agents:
            a = left.act(obs)
            a.update(right.act(obs))
            obs, *_ = env.step(a)
    # the recorded matches exercise the touch inference and the memory's changes
    assert seen["cycles"] >= 800
    assert seen["touches"] > 0 and seen["changes"] > 0, seen
