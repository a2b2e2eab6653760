"""The per-cycle kernels of the simulator, compiled with numba.

Each function is a plain loop over objects written like the server's C++ (same formulas,
same operand order, ``sqrt(x*x + y*y)`` for lengths), so a reader can hold it next to
``src/player.cpp`` / ``src/object.cpp`` / ``src/stadium.cpp``. numba compiles them to
machine code (``cache=True``: once per installation); without numba they run as plain
Python, with the same results, only slower. Random numbers never come from here: the
caller draws uniforms from the match's seeded ``numpy.random.Generator`` and passes them in.

Object arrays are (n_objects, 2) with the ball at row 0 and player ``i`` at row ``1 + i``.
"""

from __future__ import annotations

import math

import numpy as np

from soccer_env.geometry import DEG2RAD, PI  # Deg2Rad(a) = a * DEG2RAD, as the server
from soccer_env.params import EPS, KICK_EFFECT_LOSS

try:  # pragma: no cover - exercised implicitly
    from numba import njit
except ImportError:  # pragma: no cover

    def njit(*args, **kwargs):  # type: ignore[no-redef]
        """Fallback: run the kernels as plain Python."""
        if args and callable(args[0]):
            return args[0]
        return lambda f: f


TWO_PI = 2.0 * PI
BOX_TOL = 1.0e-9  # see between()


@njit(cache=True)
def normalize_angle(a):
    """``normalize_angle`` of ``src/utility.h``: to [−π, π]."""
    if abs(a) > TWO_PI:
        a = np.fmod(a, TWO_PI)
    if a < -PI:
        a += TWO_PI
    if a > PI:
        a -= TWO_PI
    return a


# --- step 1: dashes ---------------------------------------------------------------------
@njit(cache=True)
def dash_effects(
    leg_on,
    leg_power,
    leg_dir,
    leg_rate,
    stamina,
    extra_stamina,
    effort,
    dash_power_rate,
    pos,
    vel,
    acc,
    body,
    body_c,
    psize,
    slowness,
    rand,
    u,
    min_power,
    max_power,
    dash_count,
):
    """``Player::applyDashEffect`` for every player with a stored dash (spec §4.1).

    ``u[i]`` is a uniform in [0, 1) for player i's rotation noise.
    """
    for i in range(stamina.shape[0]):
        on_l, on_r = leg_on[i, 0], leg_on[i, 1]
        if not (on_l or on_r):
            continue
        dash_count[i] += 1  # counted even when the dash has no effect
        p_l = leg_power[i, 0] if on_l else 0.0
        p_r = leg_power[i, 1] if on_r else 0.0
        c_l = -p_l if p_l < 0.0 else 0.5 * p_l
        c_r = -p_r if p_r < 0.0 else 0.5 * p_r
        cons = c_l + c_r
        if cons < 1.0e-5:
            continue
        cons = min(cons, stamina[i] + extra_stamina[i])
        c_l = cons * c_l / (c_l + c_r)
        c_r = cons * c_r / (c_l + c_r)  # the server's quirk: uses the rescaled c_l
        o = 1 + i
        bc = body_c[i]
        vx, vy = vel[o, 0], vel[o, 1]
        ax = np.zeros(2)
        ay = np.zeros(2)
        for leg in range(2):
            p = p_l if leg == 0 else p_r
            c = c_l if leg == 0 else c_r
            power = -c if p < 0.0 else 2.0 * c
            power = min(max(power, min_power), max_power)
            mag = abs(effort[i] * power * leg_rate[i, leg] * dash_power_rate[i])
            if pos[o, 1] < 0.0:
                mag /= slowness[i]
            ang = normalize_angle(bc + leg_dir[i, leg])
            ax[leg] = mag * math.cos(ang)
            ay[leg] = mag * math.sin(ang)
            if power < 0.0:
                ax[leg] = -ax[leg]
                ay[leg] = -ay[leg]
        vlx, vly = vx + ax[0], vy + ay[0]
        vrx, vry = vx + ax[1], vy + ay[1]
        acc[o, 0] += (vlx + vrx) / 2.0 - vx
        acc[o, 1] += (vly + vry) / 2.0 - vy
        if on_l:  # the bipedal rotation (the server tests the left leg twice)
            ux, uy = math.cos(bc), math.sin(bc)
            omega = ((vlx * ux + vly * uy) - (vrx * ux + vry * uy)) / (2.0 * psize[i])
            r = rand[o]
            factor = 1.0 + (-r + 2.0 * r * u[i]) if r > 0.0 else 1.0
            body[i] = normalize_angle(bc + factor * omega)
        stamina[i] = max(0.0, stamina[i] - cons)


# --- step 2: motion ---------------------------------------------------------------------
@njit(cache=True)
def accelerate(acc, vel, pos, accel_max, speed_max, slowness):
    """Accel cap, ``vel += accel``, speed cap, only where accel ≠ 0 (``MPObject::_inc``)."""
    for o in range(acc.shape[0]):
        ax, ay = acc[o, 0], acc[o, 1]
        if ax == 0.0 and ay == 0.0:
            continue
        max_a, max_s = accel_max[o], speed_max[o]
        if o > 0 and pos[o, 1] < 0.0:
            max_a *= slowness[o - 1]
            max_s *= slowness[o - 1]
        r = math.sqrt(ax * ax + ay * ay)
        if r > max_a:
            k = max_a / r
            ax *= k
            ay *= k
        vx, vy = vel[o, 0] + ax, vel[o, 1] + ay
        s = math.sqrt(vx * vx + vy * vy)
        if s > max_s:
            k = max_s / s
            vx *= k
            vy *= k
        vel[o, 0], vel[o, 1] = vx, vy


@njit(cache=True)
def add_noise(vel, rand, u):
    """``vel += polar(U[0, rand·|vel|], U[−π, π])``; ``u`` is (n, 2) uniforms in [0, 1)."""
    for o in range(vel.shape[0]):
        if rand[o] <= 0.0:
            continue
        vx, vy = vel[o, 0], vel[o, 1]
        r = rand[o] * math.sqrt(vx * vx + vy * vy) * u[o, 0]
        th = -PI + 2.0 * PI * u[o, 1]
        vel[o, 0] = vx + r * math.cos(th)
        vel[o, 1] = vy + r * math.sin(th)


@njit(cache=True)
def nearest_post(x, y, px, py):
    """``nearestPost``: the post on the side of the signs of (x, y)."""
    return (px if x > 0.0 else -px), (py if y > 0.0 else -py)


@njit(cache=True)
def between(px, py, bx, by, ex, ey):
    """``PVector::between``: p inside the box spanned by b and e.

    The server compares exactly, so for exactly axis-parallel motion its answer depends on
    the last bit of the intersection arithmetic (spec §3); the recordings show such hits
    bouncing, so the box is grown by ``BOX_TOL`` to make the answer robust.
    """
    if bx > ex:
        bx, by, ex, ey = ex, ey, bx, by
    if bx - BOX_TOL <= px <= ex + BOX_TOL:
        if by < ey:
            return by - BOX_TOL <= py <= ey + BOX_TOL
        return by + BOX_TOL >= py >= ey - BOX_TOL
    return False


@njit(cache=True)
def intersect(bx, by, ex, ey, cx, cy, r):
    """The server's segment/circle ``intersect()``: (hit, x, y) of the first crossing."""
    if bx == ex and by == ey:
        return False, 0.0, 0.0
    if (
        math.sqrt((bx - ex) ** 2 + (by - ey) ** 2)
        < math.sqrt((bx - cx) ** 2 + (by - cy) ** 2) - r
    ):
        return False, 0.0, 0.0
    bx, by, ex, ey = bx - cx, by - cy, ex - cx, ey - cy
    dx, dy = ex - bx, ey - by
    dr = math.sqrt(dx * dx + dy * dy)
    d = bx * ey - ex * by
    disc = r * r * dr * dr - d * d
    if disc <= 0.0:
        return False, 0.0, 0.0
    disc = math.sqrt(disc)
    x1 = (d * dy + dx * disc) / (dr * dr)
    x2 = (d * dy - dx * disc) / (dr * dr)
    y1 = (-d * dx + abs(dy) * disc) / (dr * dr)
    y2 = (-d * dx - abs(dy) * disc) / (dr * dr)
    if dy < 0.0:
        fx, fy, sx, sy = x2, y1, x1, y2
    else:
        fx, fy, sx, sy = x1, y1, x2, y2
    f_in = between(fx, fy, bx, by, ex, ey)
    s_in = between(sx, sy, bx, by, ex, ey)
    if not f_in and not s_in:
        return False, 0.0, 0.0
    if not f_in:
        ix, iy, sx, sy = sx, sy, fx, fy
    elif not s_in:
        ix, iy = fx, fy
    elif math.sqrt((bx - fx) ** 2 + (by - fy) ** 2) < math.sqrt(
        (bx - sx) ** 2 + (by - sy) ** 2
    ):
        ix, iy = fx, fy
    else:
        ix, iy, sx, sy = sx, sy, fx, fy
    at_begin = abs(ix - bx) <= BOX_TOL and abs(iy - by) <= BOX_TOL
    if at_begin and not between(sx, sy, bx, by, ex, ey):
        return False, 0.0, 0.0  # tangent, or leaving the circle it sits on
    return True, ix + cx, iy + cy


@njit(cache=True)
def reflect(vx, vy, nx, ny):
    """Rotate v by −th(n), negate x, rotate back (``PVector::rotate`` arithmetic)."""
    th = math.atan2(ny, nx)
    r = math.sqrt(vx * vx + vy * vy)
    t = math.atan2(vy, vx)
    x, y = r * math.cos(t + -th), r * math.sin(t + -th)
    x = -x
    r = math.sqrt(x * x + y * y)
    t = math.atan2(y, x)
    return r * math.cos(t + th), r * math.sin(t + th)


@njit(cache=True)
def post_motion(pos, vel, o, radius, px, py, u):
    """Goal-post handling and ``pos += vel`` of ``MPObject::_inc`` for object ``o``."""
    x, y = pos[o, 0], pos[o, 1]
    vx, vy = vel[o, 0], vel[o, 1]
    hit = False
    cx, cy = nearest_post(x, y, px, py)
    while math.sqrt((x - cx) ** 2 + (y - cy) ** 2) < radius:  # already inside: push out
        dx, dy = x - cx, y - cy
        if dx == 0.0 and dy == 0.0:
            a = -PI + 2.0 * PI * u
            dx, dy = radius * math.cos(a), radius * math.sin(a)
        else:
            k = radius / math.sqrt(dx * dx + dy * dy)
            dx, dy = dx * k, dy * k
        x, y = cx + dx, cy + dy
        while math.sqrt((x - cx) ** 2 + (y - cy) ** 2) < radius:
            length = math.sqrt(dx * dx + dy * dy)
            k = length * 1.01 / length
            dx, dy = dx * k, dy * k
            x, y = cx + dx, cy + dy
        if vx != 0.0 or vy != 0.0:
            vx, vy = reflect(vx, vy, cx - x, cy - y)
        cx, cy = nearest_post(x, y, px, py)
        hit = True
    nx, ny = x + vx, y + vy
    c2x, c2y = nearest_post(nx, ny, px, py)
    while not (x == nx and y == ny):
        second = False
        ok, ix, iy = intersect(x, y, nx, ny, cx, cy, radius)
        if not ok and (c2x != cx or c2y != cy):
            ok, ix, iy = intersect(x, y, nx, ny, c2x, c2y, radius)
            second = ok
        if not ok:
            break
        x, y = ix, iy
        rx, ry = nx - x, ny - y
        if second:
            rx, ry = reflect(rx, ry, c2x - x, c2y - y)
        else:
            rx, ry = reflect(rx, ry, cx - x, cy - y)
        nx, ny = x + rx, y + ry
        cx, cy = nearest_post(x, y, px, py)
        c2x, c2y = nearest_post(nx, ny, px, py)
        speed = math.sqrt(vx * vx + vy * vy)
        th = math.atan2(ry, rx)
        vx, vy = speed * math.cos(th), speed * math.sin(th)
        hit = True
    pos[o, 0], pos[o, 1] = nx, ny
    vel[o, 0], vel[o, 1] = vx, vy
    return hit


@njit(cache=True)
def move_objects(pos, vel, size, post_radius, px, py, post_hit, u_post):
    """Posts, ``pos += vel`` for every object (the rest of ``MPObject::_inc`` but decay)."""
    for o in range(pos.shape[0]):
        vx, vy = vel[o, 0], vel[o, 1]
        reach = post_radius + size[o] + math.sqrt(vx * vx + vy * vy) + 1.0e-6
        if abs(abs(pos[o, 0]) - px) < reach and abs(abs(pos[o, 1]) - py) < reach:
            if post_motion(pos, vel, o, post_radius + size[o], px, py, u_post):
                post_hit[o] = True
        else:
            pos[o, 0] += vx
            pos[o, 1] += vy


@njit(cache=True)
def decay(vel, acc, decays):
    """``vel *= decay; accel = 0``."""
    for o in range(vel.shape[0]):
        vel[o, 0] *= decays[o]
        vel[o, 1] *= decays[o]
        acc[o, 0] = 0.0
        acc[o, 1] = 0.0


# --- collisions (the "rcss" model, spec §5) --------------------------------------------
@njit(cache=True)
def _overlap(pos, size, holder, a, b):
    """(overlapping, dx, dy) of objects ``a < b`` at their positions, (dx, dy) = pos[a] −
    pos[b]; the ball and the goalie holding it (row ``1 + holder``) never overlap."""
    dx, dy = pos[a, 0] - pos[b, 0], pos[a, 1] - pos[b, 1]
    if a == 0 and b == 1 + holder:
        return False, dx, dy
    r = size[a] + size[b]
    return dx * dx + dy * dy < r * r, dx, dy


@njit(cache=True)
def any_overlap(pos, size, holder):
    """Whether any ball–player or player–player pair overlaps (end positions)."""
    n = pos.shape[0]
    for a in range(n - 1):
        for b in range(a + 1, n):
            if _overlap(pos, size, holder, a, b)[0]:
                return True
    return False


@njit(cache=True)
def _separate(ax, ay, bx, by, ra, rb, u):
    """``Stadium::calcCollisionPos`` for one pair; u: a uniform for coincident objects."""
    mx, my = (ax + bx) / 2.0, (ay + by) / 2.0
    max_, may = ax - mx, ay - my
    mbx, mby = bx - mx, by - my
    half = (ra + rb) / 2.0 + EPS
    la = math.sqrt(max_ * max_ + may * may)
    lb = math.sqrt(mbx * mbx + mby * mby)
    if (ax == bx and ay == by) or (la < EPS and lb < EPS):
        a_ang = -PI + 2.0 * PI * u
        b_ang = normalize_angle(a_ang + PI)
        max_, may = half * math.cos(a_ang), half * math.sin(a_ang)
        mbx, mby = half * math.cos(b_ang), half * math.sin(b_ang)
    else:
        max_, may = max_ * (half / la), may * (half / la)
        mbx, mby = mbx * (half / lb), mby * (half / lb)
    nax, nay, nbx, nby = mx + max_, my + may, mx + mbx, my + mby
    need = (ra + rb) * (ra + rb)
    count = 0
    while (nax - nbx) ** 2 + (nay - nby) ** 2 < need and count < 10:
        la = math.sqrt(max_ * max_ + may * may)
        lb = math.sqrt(mbx * mbx + mby * mby)
        max_, may = max_ * (la * 1.0001 / la), may * (la * 1.0001 / la)
        mbx, mby = mbx * (lb * 1.0001 / lb), mby * (lb * 1.0001 / lb)
        nax, nay, nbx, nby = mx + max_, my + may, mx + mbx, my + mby
        count += 1
    return nax, nay, nbx, nby


@njit(cache=True)
def collisions_rcss(pos, vel, size, holder, play_on, collided, touched, u):
    """``Stadium::collisions``: ≤ 10 passes of overlap resolution, then vel ×= −0.1.

    Every pass tests the positions of its start; each object moves to the mean of the
    positions proposed for it. Outside play_on the ball stays and the player is pushed.
    ``touched[i]`` counts the ball–player overlaps of player i; ``u`` holds uniforms for
    coincident objects.
    """
    n = pos.shape[0]
    acc = np.zeros((n, 2))
    cnt = np.zeros(n)
    k = 0
    for _ in range(10):
        acc[:, :] = 0.0
        cnt[:] = 0.0
        found = False
        for a in range(n - 1):
            for b in range(a + 1, n):
                hit, dx, dy = _overlap(pos, size, holder, a, b)
                if not hit:
                    continue
                found = True
                uk = u[k % u.shape[0]]
                k += 1
                if a == 0:
                    touched[b - 1] += 1
                if a == 0 and not play_on:
                    if dx == 0.0 and dy == 0.0:
                        ang = -PI + 2.0 * PI * uk
                        ex, ey = math.cos(ang), math.sin(ang)
                        length = 1.0
                    else:
                        ex, ey = -dx, -dy
                        length = math.sqrt(dx * dx + dy * dy)
                    s = (size[0] + size[b] + EPS) / length
                    nax, nay = pos[0, 0], pos[0, 1]
                    nbx, nby = pos[0, 0] + ex * s, pos[0, 1] + ey * s
                else:
                    nax, nay, nbx, nby = _separate(
                        pos[a, 0], pos[a, 1], pos[b, 0], pos[b, 1], size[a], size[b], uk
                    )
                acc[a, 0] += nax
                acc[a, 1] += nay
                cnt[a] += 1.0
                acc[b, 0] += nbx
                acc[b, 1] += nby
                cnt[b] += 1.0
        if not found:
            break
        for o in range(n):
            if cnt[o] > 0.0:
                pos[o, 0] = acc[o, 0] / cnt[o]
                pos[o, 1] = acc[o, 1] / cnt[o]
                collided[o] = True
    for o in range(n):
        if collided[o]:
            vel[o, 0] *= -0.1
            vel[o, 1] *= -0.1


@njit(cache=True)
def any_outside(pos, max_x, max_y):
    """Whether any player (rows 1..) is outside [−max_x, max_x] × [−max_y, max_y]."""
    for o in range(1, pos.shape[0]):
        if abs(pos[o, 0]) > max_x or abs(pos[o, 1]) > max_y:
            return True
    return False


# --- step 3: stamina --------------------------------------------------------------------
@njit(cache=True)
def update_stamina(
    stamina,
    effort,
    recovery,
    capacity,
    effort_min,
    effort_max,
    stamina_inc_max,
    stamina_max,
    recover_dec_thr,
    recover_dec,
    recover_min,
    effort_dec_thr,
    effort_dec,
    effort_inc_thr,
    effort_inc,
    stamina_capacity,
):
    """``Player::updateStamina`` for every player (spec §6)."""
    for i in range(stamina.shape[0]):
        st = stamina[i]
        if st <= recover_dec_thr * stamina_max:
            recovery[i] = max(recover_min, recovery[i] - recover_dec)
        if st <= effort_dec_thr * stamina_max:
            effort[i] = max(effort_min[i], effort[i] - effort_dec)
        if st >= effort_inc_thr * stamina_max:
            effort[i] = min(effort_max[i], effort[i] + effort_inc)
        inc = min(recovery[i] * stamina_inc_max[i], stamina_max - st)
        if stamina_capacity >= 0.0:
            inc = min(inc, capacity[i])
        stamina[i] = min(stamina_max, st + inc)
        if stamina_capacity >= 0.0:
            capacity[i] = max(0.0, capacity[i] - inc)


@njit(cache=True)
def reset_command_flags(
    leg_on,
    leg_busy,
    turn_neck_done,
    dash_cycles,
    tackle_cycles,
    foul_cycles,
    command_done,
):
    """``Player::resetCommandFlags``: legs and flags reset; tackle/foul freezes count down."""
    for i in range(command_done.shape[0]):
        leg_on[i, 0] = leg_on[i, 1] = False
        leg_busy[i, 0] = leg_busy[i, 1] = False
        turn_neck_done[i] = False
        if dash_cycles[i] >= 0:
            dash_cycles[i] -= 1
        if tackle_cycles[i] > 0:
            tackle_cycles[i] -= 1
        if foul_cycles[i] > 0:
            foul_cycles[i] -= 1
        command_done[i] = tackle_cycles[i] > 0 or foul_cycles[i] > 0


# --- commands (parse time) ----------------------------------------------------------------
@njit(cache=True)
def main_commands(
    kind,
    arg0,
    arg1,
    command_done,
    leg_on,
    leg_busy,
    leg_power,
    leg_dir,
    leg_rate,
    dash_cycles,
    pos,
    vel,
    acc,
    body,
    body_c,
    inertia,
    rand,
    kickable_area,
    psize,
    kick_power_rate,
    kickable_margin,
    kick_rand,
    kicks_allowed,
    u_turn,
    u_kick,
    kick_accel,
    kick_state,
    dash_limits,
    turn_limits,
    kick_limits,
    ball_size,
    ball_speed_max,
    ball_decay,
    side_rate,
    back_rate,
):
    """Dashes, turns and kicks of one cycle, one per player (``Player::dash/turn/kick``).

    ``kind`` codes: 1 dash, 2 turn, 3 kick (others are left to the caller). ``kick_state[i]``
    is set to 1 for a kick taken, −1 for a kick of a ball out of reach (0: no kick), and
    ``kick_accel[i]`` to the acceleration given to the ball.
    """
    min_p, max_p, min_d, max_d, step = (
        dash_limits[0],
        dash_limits[1],
        dash_limits[2],
        dash_limits[3],
        dash_limits[4],
    )
    for i in range(kind.shape[0]):
        k = kind[i]
        if k < 1 or k > 3 or command_done[i]:
            continue
        command_done[i] = True
        o = 1 + i
        if k == 1:  # Player::dash → both legs (Leg::dash)
            d = min(max(arg1[i], min_d), max_d)
            if step >= EPS:
                d = step * np.rint(d / step)
            ad = abs(d)
            if ad > 90.0:
                rate = back_rate - (back_rate - side_rate) * (1.0 - (ad - 90.0) / 90.0)
            else:
                rate = side_rate + (1.0 - side_rate) * (1.0 - ad / 90.0)
            rate = min(max(rate, 0.0), 1.0)
            p = min(max(arg0[i], min_p), max_p)
            for leg in range(2):
                if not leg_busy[i, leg]:
                    leg_power[i, leg] = p
                    leg_dir[i, leg] = d * DEG2RAD
                    leg_rate[i, leg] = rate
                    leg_on[i, leg] = True
                    leg_busy[i, leg] = True
            dash_cycles[i] = 1
        elif k == 2:  # Player::turn
            m = min(max(arg0[i], turn_limits[0]), turn_limits[1]) * DEG2RAD
            r = rand[o]
            if r > 0.0:
                m = (1.0 + (-r + 2.0 * r * u_turn[i])) * m
            speed = math.sqrt(vel[o, 0] * vel[o, 0] + vel[o, 1] * vel[o, 1])
            body[i] = normalize_angle(body_c[i] + m / (1.0 + inertia[i] * speed))
            leg_busy[i, 0] = True
            leg_busy[i, 1] = True
        else:  # Player::kick
            if not kicks_allowed:
                continue
            rx, ry = pos[0, 0] - pos[o, 0], pos[0, 1] - pos[o, 1]
            d2 = rx * rx + ry * ry
            if d2 > kickable_area[i] * kickable_area[i]:
                kick_state[i] = -1
                continue
            power = min(max(arg0[i], kick_limits[0]), kick_limits[1])
            direction = min(max(arg1[i], kick_limits[2]), kick_limits[3]) * DEG2RAD
            bc = body_c[i]
            dir_diff = abs(normalize_angle(math.atan2(ry, rx) - bc))
            dist_ball = math.sqrt(d2) - psize[i] - ball_size
            km = kickable_margin[i]
            eff = (
                power
                * kick_power_rate[i]
                * (
                    1.0
                    - KICK_EFFECT_LOSS * dir_diff / PI
                    - KICK_EFFECT_LOSS * dist_ball / km
                )
            )
            ax = eff * math.cos(direction + bc)
            ay = eff * math.sin(direction + bc)
            if kick_rand[i] > 0.0:
                pos_rate = 0.5 + 0.25 * (dir_diff / PI + dist_ball / km)
                bv = math.sqrt(vel[0, 0] * vel[0, 0] + vel[0, 1] * vel[0, 1])
                speed_rate = 0.5 + 0.5 * bv / (ball_speed_max * ball_decay)
                max_rand = abs(
                    kick_rand[i] * (power / kick_limits[1]) * (pos_rate + speed_rate)
                )
                nr = max_rand * u_kick[i, 0]
                nt = -PI + 2.0 * PI * u_kick[i, 1]
                ax += nr * math.cos(nt)
                ay += nr * math.sin(nt)
            acc[0, 0] += ax
            acc[0, 1] += ay
            kick_accel[i, 0] = ax
            kick_accel[i, 1] = ay
            kick_state[i] = 1


# --- the pymunk model's contact test --------------------------------------------------------
@njit(cache=True)
def _touch(dpx, dpy, dvx, dvy, r):
    """(enter, leave) fractions of the cycle in which |dp + t·dv| ≤ r, or (2, 2)."""
    a = dvx * dvx + dvy * dvy
    b = 2.0 * (dpx * dvx + dpy * dvy)
    c = dpx * dpx + dpy * dpy - r * r
    if c <= 0.0:
        if a == 0.0:
            return 0.0, 1.0
        leave = (-b + math.sqrt(max(b * b - 4.0 * a * c, 0.0))) / (2.0 * a)
        return 0.0, min(max(leave, 0.0), 1.0)
    if a == 0.0:
        return 2.0, 2.0
    disc = b * b - 4.0 * a * c
    if disc < 0.0:
        return 2.0, 2.0
    root = math.sqrt(disc)
    enter = (-b - root) / (2.0 * a)
    leave = (-b + root) / (2.0 * a)
    if leave < 0.0 or enter > 1.0 or not leave > enter:
        return 2.0, 2.0
    return max(enter, 0.0), min(leave, 1.0)


@njit(cache=True)
def first_contact(pos, vel, size, posts, post_radius, exempt):
    """The earliest (enter, leave) contact interval of the cycle under straight motion.

    Over ball–player, player–player (``exempt[i]``: player i ignores the ball) and
    object–post pairs; (2, 2) when nothing touches.
    """
    n = pos.shape[0]
    best_e, best_l = 2.0, 2.0
    for a in range(n):
        for b in range(a + 1, n):
            if a == 0 and exempt[b - 1]:
                continue
            e, le = _touch(
                pos[a, 0] - pos[b, 0],
                pos[a, 1] - pos[b, 1],
                vel[a, 0] - vel[b, 0],
                vel[a, 1] - vel[b, 1],
                size[a] + size[b],
            )
            if e < best_e:
                best_e, best_l = e, le
        for q in range(posts.shape[0]):
            e, le = _touch(
                pos[a, 0] - posts[q, 0],
                pos[a, 1] - posts[q, 1],
                vel[a, 0],
                vel[a, 1],
                size[a] + post_radius,
            )
            if e < best_e:
                best_e, best_l = e, le
    return best_e, best_l
