"""The pymunk Space of a match, and the ``"pymunk"`` collision model.

The Space holds the ball, the players and the four goal posts (static circles), built
once per match in a fixed order. In the ``"rcss"`` model it is only a mirror of the
simulator's state (:attr:`Simulator.space` synchronises it on access, for queries and
drawing). In the ``"pymunk"`` model it moves the objects through each cycle:

1. The simulator has done the server's part of ``_inc``: accel cap, speed cap, noise.
2. For every pair of objects (and every object and post) the time of first contact under
   straight motion is solved in closed form, vectorised over pairs. Without any contact
   the objects move ``pos += vel``, exactly as in the ``"rcss"`` model.
3. Otherwise pymunk steps the cycle in sub-steps short enough that no object moves more
   than ``pymunk_substep_length`` metres in one, plus one sub-step boundary inside every
   predicted contact interval, so that even a grazing 3 m/cycle ball is seen touching
   (there is no continuous collision detection in pymunk itself).
4. Positions and velocities are read back; the simulator applies the decay.

Masses are ``ball_weight`` and ``player_weight``; the moments are infinite (nothing
spins, as in the server). Restitution: ball–post 1.0 (the server's posts are elastic),
ball–player 0.1 and player–post 0.1 (the server's ``vel *= -0.1``), player–player 0.01.
Outside ``play_on`` the ball is kinematic, so players bounce off it and it is never
pushed, as in the server. A player who kicks or tackles the ball does not collide with it
in that cycle: the kick is the interaction, and the server's model lets a kicked ball
leave through the kicker (a kick of a ball behind the body).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pymunk

from soccer_env import kernels
from soccer_env.params import CYCLE_SECONDS, GOAL_POST_RADIUS
from soccer_env.play_modes import (
    PLAY_ON,
)

if TYPE_CHECKING:  # pragma: no cover
    from soccer_env.simulator import Simulator

BALL, PLAYER, POST = 1, 2, 3
ELASTICITY = {BALL: 1.0, PLAYER: 0.1, POST: 1.0}
SLOP = 1.0e-4  # metres of overlap pymunk tolerates (its default, 0.1, is bigger than the ball)
MAX_SUBSTEPS = 400


class PymunkWorld:
    """One pymunk Space with a body per simulator object and the four posts."""

    def __init__(self, sim: Simulator) -> None:
        self.solver_cycles = 0  # cycles that needed the contact solver
        self._weight = sim.weight.copy()
        self._size = sim.size.copy()
        self._posts = np.asarray(sim.posts, dtype=float)
        self._touches: list[int] = []
        self._exempt: frozenset[int] = frozenset()
        self._post_hits: list[int] = []
        self._contacts: list[tuple[int, int]] = []
        self._build_space()
        # pair tables for separate(): objects × objects (i < j)
        iu, ju = np.triu_indices(len(sim.pos), 1)
        self._pi, self._pj = iu, ju
        self._radius_pairs = sim.size[iu] + sim.size[ju]

    def _build_space(self) -> None:
        """A fresh Space in a fixed insertion order: the ball, the players, the posts.

        The model builds it anew for every cycle that needs the solver, so that no cached
        contact (pymunk's warm start) carries from one cycle to another: a cycle's result
        depends only on the simulator's state, which is what snapshots capture.
        """
        space = self.space = pymunk.Space()
        space.gravity = (0.0, 0.0)
        space.collision_slop = SLOP
        space.collision_bias = 1.0e-6  # close penetrations quickly (metres, 10 Hz)
        space.iterations = 20
        self.bodies: list[pymunk.Body] = []
        self.shapes: list[pymunk.Circle] = []
        for o in range(len(self._size)):
            kind = BALL if o == 0 else PLAYER
            body = pymunk.Body(float(self._weight[o]), float("inf"))
            shape = pymunk.Circle(body, float(self._size[o]))
            shape.elasticity = ELASTICITY[kind]
            shape.friction = 0.0
            shape.collision_type = kind
            space.add(body, shape)
            self.bodies.append(body)
            self.shapes.append(shape)
        self.post_shapes = []
        for x, y in self._posts:
            post = pymunk.Circle(
                space.static_body, GOAL_POST_RADIUS, offset=(float(x), float(y))
            )
            post.elasticity = ELASTICITY[POST]
            post.friction = 0.0
            post.collision_type = POST
            space.add(post)
            self.post_shapes.append(post)
        self._index: dict[pymunk.Shape, int] = {
            shape: o for o, shape in enumerate(self.shapes)
        }
        space.on_collision(BALL, PLAYER, begin=self._on_ball_player)
        space.on_collision(None, None, begin=self._on_any)

    # --- callbacks (they only record) ---------------------------------------------------
    def _on_ball_player(
        self, arbiter: pymunk.Arbiter, space: pymunk.Space, data
    ) -> None:
        a, b = arbiter.shapes
        i = self._index[b] - 1
        if i in self._exempt:
            arbiter.process_collision = False
            return
        self._touches.append(i)

    def _on_any(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data) -> None:
        a, b = arbiter.shapes
        ia, ib = self._index.get(a), self._index.get(b)
        if ia is None or ib is None:
            o = ia if ib is None else ib
            if o is not None:
                self._post_hits.append(o)
        else:
            self._contacts.append((ia, ib))

    # --- state transfer -------------------------------------------------------------------
    def sync(self, sim: Simulator) -> None:
        """Copy positions and velocities (m/s) of the simulator into the bodies."""
        vel = sim.vel / CYCLE_SECONDS
        for o, body in enumerate(self.bodies):
            body.position = (float(sim.pos[o, 0]), float(sim.pos[o, 1]))
            body.velocity = (float(vel[o, 0]), float(vel[o, 1]))
        ball = self.bodies[0]
        ball_type = (
            pymunk.Body.DYNAMIC if sim.play_mode == PLAY_ON else pymunk.Body.KINEMATIC
        )
        if ball.body_type != ball_type:
            ball.body_type = ball_type
            if ball_type == pymunk.Body.DYNAMIC:
                ball.mass = float(sim.weight[0])
                ball.moment = float("inf")
        holder = sim.ball_holder
        for o, shape in enumerate(self.shapes):
            shape.sensor = o == 0 and holder >= 0

    # --- the cycle ------------------------------------------------------------------------
    def advance(self, sim: Simulator) -> None:
        """Move every object through one cycle; contacts through pymunk's solver."""
        pos, vel = sim.pos, sim.vel
        if sim.ball_holder >= 0:  # the held ball goes where the goalie goes
            vel[0] = vel[1 + sim.ball_holder]
        exempt = np.zeros(sim.n_players, dtype=bool)
        for (
            i
        ) in sim.kicked_by:  # a kicker and the ball it kicks do not collide that cycle
            exempt[i] = True
        enter, leave = kernels.first_contact(
            pos, vel, sim.size, self._posts, GOAL_POST_RADIUS, exempt
        )
        if enter > 1.0:
            pos += vel
            return
        speed = float(np.sqrt((vel * vel).sum(axis=1)).max())
        n = max(2, math.ceil(2.0 * speed / sim.params.pymunk_substep_length))
        # Chipmunk detects contacts at the end of a sub-step and warm-starts with impulses
        # scaled by dt/prev_dt, so the sub-steps must be equal. Motion is straight until
        # the first contact: advance analytically by tau, then take n equal sub-steps
        # placed so that the first one ends inside the earliest contact interval.
        if enter == 0.0:
            n = max(n, math.ceil(1.0 / max(leave, 1e-9)))
        n = min(MAX_SUBSTEPS, n)
        sample = min(enter + 0.5 / n, 0.5 * (enter + leave))
        tau = max(0.0, (sample - 1.0 / n) / (1.0 - 1.0 / n))
        if tau > 0.0:
            pos += vel * tau
        self.solver_cycles += 1
        self._build_space()
        self.sync(sim)
        self._touches.clear()
        self._post_hits.clear()
        self._contacts.clear()
        self._exempt = sim.kicked_by
        dt = (1.0 - tau) / n * CYCLE_SECONDS
        for _ in range(n):
            self.space.step(dt)
        for o, body in enumerate(self.bodies):
            p, v = body.position, body.velocity
            pos[o] = (p.x, p.y)
            vel[o] = (v.x * CYCLE_SECONDS, v.y * CYCLE_SECONDS)
        for o in self._post_hits:
            sim.post_collided[o] = True
        for a, b in self._contacts:
            sim.collided[a] = sim.collided[b] = True
        if sim.referee is not None:
            for i in self._touches:
                sim.referee.ball_touched(i)

    def separate(self, sim: Simulator) -> None:
        """Resolve overlaps made by teleports (trainer/player moves, catches).

        A teleport has no velocity to bounce with, so the overlapping objects are pushed
        apart along the line of centres in proportion to the other's mass, and keep their
        velocities.
        """
        pos = sim.pos
        n = len(pos)
        inv = 1.0 / sim.weight
        if sim.play_mode != PLAY_ON or sim.ball_holder >= 0:
            inv = inv.copy()
            inv[0] = 0.0  # the ball is not pushed outside play_on, nor when held
        for _ in range(10):
            dp = pos[self._pi] - pos[self._pj]
            d = np.sqrt((dp * dp).sum(axis=1))
            gap = self._radius_pairs - d
            hit = np.flatnonzero(gap > SLOP)
            if sim.ball_holder >= 0:
                hit = hit[
                    ~((self._pi[hit] == 0) & (self._pj[hit] == 1 + sim.ball_holder))
                ]
            if hit.size == 0:
                return
            a, b = self._pi[hit], self._pj[hit]
            normal = dp[hit] / np.maximum(d[hit], 1e-12)[:, None]
            normal[d[hit] < 1e-12] = (1.0, 0.0)
            w = inv[a] + inv[b]
            push = (
                (gap[hit] + SLOP)[:, None] * normal / np.where(w > 0, w, 1.0)[:, None]
            )
            delta = np.zeros((n, 2))
            np.add.at(delta, a, push * inv[a][:, None])
            np.add.at(delta, b, -push * inv[b][:, None])
            pos += delta


def touch_interval(dp: np.ndarray, dv: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """(enter, exit) fractions of the cycle for relative motion ``dp + t·dv`` inside ``radius``.

    Only the pairs that touch for some t in [0, 1] are returned.
    """
    a = (dv * dv).sum(axis=1)
    b = 2.0 * (dp * dv).sum(axis=1)
    c = (dp * dp).sum(axis=1) - radius * radius
    disc = b * b - 4.0 * a * c
    moving = a > 0.0
    touch = (c <= 0.0) | (moving & (disc >= 0.0))
    if not touch.any():
        return np.empty((0, 2))
    a, b, c, disc = a[touch], b[touch], c[touch], disc[touch]
    root = np.sqrt(np.maximum(disc, 0.0))
    safe = np.where(a > 0.0, 2.0 * a, 1.0)
    enter = np.where(a > 0.0, (-b - root) / safe, 0.0)
    leave = np.where(a > 0.0, (-b + root) / safe, 1.0)
    enter = np.where(c <= 0.0, 0.0, enter)
    keep = (leave >= 0.0) & (enter <= 1.0) & ((c <= 0.0) | (leave > enter))
    return np.stack(
        (np.clip(enter[keep], 0.0, 1.0), np.clip(leave[keep], 0.0, 1.0)), axis=1
    )
