"""Compiled loops of the action maps (numba through ``soccer_env.kernels.njit``).

The numpy formulations of spec §2.2 broadcast over (objects, directions, speeds, time);
these kernels compute the same quantities with early exits, which is what makes 22
players' maps fit a few milliseconds. Each kernel has a numpy reference elsewhere
(:func:`agents.motion.trajectory_table`, :func:`agents.maps.propagate_reference`,
:func:`agents.maps.reach_times_reference`) that the tests compare against.

Conventions: times are in cycles (float, ``inf`` = not within the horizon), angles in
radians, positions in the team frame (metres).
"""

from __future__ import annotations

import math

import numpy as np

from soccer_env.kernels import njit

INF = math.inf
K_EXACT = 24  # dash-phase steps simulated exactly; beyond, the speed has converged


@njit(cache=True)
def _turns(angle, speed, decay, max_turn, inertia, limit):
    """Turn cycles to rotate by ``angle`` (≥ 0) at ``speed`` (the agent coasts)."""
    n = 0
    rem = angle
    s = speed
    while rem > 1e-6 and n < limit:
        step = max_turn / (1.0 + inertia * s)
        rem -= min(rem, step)
        s *= decay
        n += 1
    return n


@njit(cache=True)
def _entry(r0x, r0y, r1x, r1y, tol):
    """Sub-step fraction σ ∈ [0, 1] where |R0 + σ(R1 − R0)| first equals ``tol``, or −1."""
    dx = r1x - r0x
    dy = r1y - r0y
    c = r0x * r0x + r0y * r0y - tol * tol
    if c <= 0.0:
        return 0.0
    a = dx * dx + dy * dy
    if a <= 0.0:
        return -1.0
    b = r0x * dx + r0y * dy
    if b >= 0.0:
        return -1.0
    disc = b * b - a * c
    if disc < 0.0:
        return -1.0
    s = (-b - math.sqrt(disc)) / a
    if s > 1.0:
        return -1.0
    return s


@njit(cache=True)
def _along_table(w0, speeds, a_max, decay, sj, wm_last):
    """Along-track distance sj[k, j] after k dash cycles towards speed j from along-track
    speed w0; ``wm_last[j]``: the per-cycle displacement at the last row."""
    kx = sj.shape[0] - 1
    for j in range(speeds.shape[0]):
        v = speeds[j]
        w = w0
        s = 0.0
        sj[0, j] = 0.0
        wm = w
        for k in range(1, kx + 1):
            a = v - w
            if a < 0.0 or v <= 0.0:
                a = 0.0
            if a > a_max:
                a = a_max
            wm = w + a
            s += wm
            sj[k, j] = s
            w = decay * wm
        wm_last[j] = wm


@njit(cache=True)
def _finish_static(out, i, n, k, T, sj, wm_last, speeds, a, c, tol):
    """Reach times of row i's unhit speeds for a still object at along-track ``a`` and
    offset ``c``, once every speed runs steadily (step k > K_EXACT): the first segment
    [m−1, m], m ≥ k, whose entry test passes, found without stepping."""
    kx = sj.shape[0] - 1
    h2 = tol * tol - c * c
    for j in range(speeds.shape[0]):
        if out[i, j] < INF or speeds[j] <= 0.0:
            continue
        wm = wm_last[j]
        if wm <= 1e-12:
            continue
        base = sj[kx, j] - kx * wm  # s(m) = base + m·wm for m ≥ kx
        if h2 < 0.0:
            continue
        target = a - math.sqrt(h2)  # first along-track position within tol
        m = k
        s1 = base + m * wm
        if s1 < target:
            m = int(math.ceil((target - base) / wm))
            if m < k:
                m = k
        if n + m > T:
            continue
        s0 = base + (m - 1) * wm
        s1 = base + m * wm
        sg = _entry(s0 - a, c, s1 - a, c, tol)
        if sg < 0.0 and n + m + 1 <= T:  # rounding at the boundary: the next segment
            m += 1
            s0, s1 = s1, base + m * wm
            sg = _entry(s0 - a, c, s1 - a, c, tol)
        if sg >= 0.0:
            out[i, j] = n + m - 1 + sg


@njit(cache=True)
def reach_times(
    px,
    py,
    ux,
    uy,
    body,
    dirs,
    speeds,
    a_max,
    decay,
    max_turn,
    inertia,
    X,
    r,
    tanhalf,
    out,
):
    """Earliest time each velocity cell reaches a moving object (spec §1.6.4), model M1.

    Args:
        px, py, ux, uy, body: the agent (position, reported velocity, body angle).
        dirs: (D,) cell directions relative to the body; speeds: (S,) cell speeds.
        a_max: the agent's full-power dash acceleration; decay: player_decay.
        max_turn: the largest turn (rad) at rest; inertia: inertia_moment.
        X: (T+1, 2) predicted object positions, X[0] = now.
        r: reach radius; tanhalf: tan(half a direction bin), the bin tolerance.
        out: (D, S) output, times in cycles (sub-cycle: entry on the segment).
    """
    D = dirs.shape[0]
    S = speeds.shape[0]
    T = X.shape[0] - 1
    dx0 = X[0, 0] - px
    dy0 = X[0, 1] - py
    if dx0 * dx0 + dy0 * dy0 <= r * r:
        out[:, :] = 0.0
        return
    out[:, :] = INF
    speed0 = math.sqrt(ux * ux + uy * uy)
    # the coasting path (no command): used during every direction's turn phase
    cx = np.empty(T + 1)
    cy = np.empty(T + 1)
    x, y, vx, vy = px, py, ux, uy
    cx[0] = x
    cy[0] = y
    for t in range(1, T + 1):
        x += vx
        y += vy
        vx *= decay
        vy *= decay
        cx[t] = x
        cy[t] = y
    tols = np.empty(T + 1)
    for t in range(T + 1):
        gx = X[t, 0] - px
        gy = X[t, 1] - py
        tols[t] = r + tanhalf * math.sqrt(gx * gx + gy * gy)
    t_coast = INF
    for t in range(1, T + 1):
        tol = tols[t]
        sg = _entry(
            cx[t - 1] - X[t - 1, 0],
            cy[t - 1] - X[t - 1, 1],
            cx[t] - X[t, 0],
            cy[t] - X[t, 1],
            tol,
        )
        if sg >= 0.0:
            t_coast = t - 1 + sg
            break
    kx = K_EXACT
    v_top = 0.0
    moving = 0
    for j in range(S):
        v_top = max(v_top, speeds[j])
        if speeds[j] > 0.0:
            moving += 1
    sj = np.empty((kx + 1, S))
    wm_last = np.empty(S)
    for i in range(D):
        th = dirs[i]
        n = _turns(abs(th), speed0, decay, max_turn, inertia, T)
        if t_coast <= n:
            for j in range(S):
                out[i, j] = t_coast
            continue
        for j in range(S):  # standing still is coasting, whatever the direction
            if speeds[j] <= 0.0:
                out[i, j] = t_coast
        f = decay**n
        unx = ux * f
        uny = uy * f
        ex = math.cos(body + th)
        ey = math.sin(body + th)
        w0 = unx * ex + uny * ey
        qvx = unx - w0 * ex
        qvy = uny - w0 * ey
        table_ready = False
        s_lo = min(0.0, w0 / (1.0 - decay))  # coasting backwards at most this far
        step_hi = max(w0, v_top)  # no cycle moves further along the track
        qx = cx[n]
        qy = cy[n]
        relx = X[n, 0] - qx
        rely = X[n, 1] - qy
        a_prev = relx * ex + rely * ey
        c_prev = ex * rely - ey * relx
        remaining = moving
        for k in range(1, T - n + 1):
            t = n + k
            qx += qvx
            qy += qvy
            qvx *= decay
            qvy *= decay
            relx = X[t, 0] - qx
            rely = X[t, 1] - qy
            a_c = relx * ex + rely * ey
            c_c = ex * rely - ey * relx
            tol = tols[t]
            # along-track bounds of every speed's position on this segment
            behind = a_c + tol < s_lo and a_prev + tol < s_lo
            ahead = min(a_c, a_prev) - tol > k * step_hi
            if behind or ahead:
                a_prev = a_c
                c_prev = c_c
                continue
            still = (
                X[t, 0] == X[t - 1, 0]
                and X[t, 1] == X[t - 1, 1]
                and abs(qvx) + abs(qvy) < 1e-5
                and abs(c_c - c_prev) < 1e-5
            )
            if abs(c_c) >= tol and abs(c_prev) >= tol and c_c * c_prev >= 0.0:
                # out of the band; it stays so once the object and the drift are still
                # (the drift left is < 2e-5 m)
                if still:
                    break
                a_prev = a_c
                c_prev = c_c
                continue
            if still and k > kx and tols[t] == tols[t - 1]:
                # a still object and a straight, steady run: the rest in closed form
                if not table_ready:
                    _along_table(w0, speeds, a_max, decay, sj, wm_last)
                    table_ready = True
                _finish_static(out, i, n, k, T, sj, wm_last, speeds, a_c, c_c, tol)
                break
            if abs(c_c) < tol or abs(c_prev) < tol or c_c * c_prev < 0.0:
                if not table_ready:  # along-track distances, built on first need
                    _along_table(w0, speeds, a_max, decay, sj, wm_last)
                    table_ready = True
                for j in range(S):
                    if out[i, j] < INF or speeds[j] <= 0.0:
                        continue
                    if k <= kx:
                        s1 = sj[k, j]
                    else:
                        s1 = sj[kx, j] + (k - kx) * wm_last[j]
                    if k - 1 <= kx:
                        s0 = sj[k - 1, j]
                    else:
                        s0 = sj[kx, j] + (k - 1 - kx) * wm_last[j]
                    sg = _entry(s0 - a_prev, c_prev, s1 - a_c, c_c, tol)
                    if sg >= 0.0:
                        out[i, j] = t - 1 + sg
                        remaining -= 1
                if remaining == 0:
                    break
            a_prev = a_c
            c_prev = c_c


@njit(cache=True)
def propagate_times(t, pen_dir, pen_speed, out):
    """L1 min-plus dilation of a time map (spec §3), circular in direction.

    ``out[c] = min_r t[r] + pen_dir·dθ(c, r) + pen_speed·dv(c, r)`` over the reaching
    cells r (finite t); reaching cells keep their own time.
    """
    D = t.shape[0]
    S = t.shape[1]
    for i in range(D):
        for j in range(S):
            out[i, j] = t[i, j]
    for i in range(D):
        for j in range(1, S):
            v = out[i, j - 1] + pen_speed
            if v < out[i, j]:
                out[i, j] = v
        for j in range(S - 2, -1, -1):
            v = out[i, j + 1] + pen_speed
            if v < out[i, j]:
                out[i, j] = v
    for j in range(S):
        prev = out[D - 1, j]
        for lap in range(2):
            for i in range(D):
                v = prev + pen_dir
                if v < out[i, j]:
                    out[i, j] = v
                prev = out[i, j]
        prev = out[0, j]
        for lap in range(2):
            for i in range(D - 1, -1, -1):
                v = prev + pen_dir
                if v < out[i, j]:
                    out[i, j] = v
                prev = out[i, j]
    for i in range(D):
        for j in range(S):
            if t[i, j] < INF:
                out[i, j] = t[i, j]


@njit(cache=True)
def _dash_dist(table, k, v_max):
    """D(k): metres of a full-power dash in k cycles from rest (0 for k ≤ 0)."""
    if k <= 0:
        return 0.0
    n = table.shape[0] - 1
    if k <= n:
        return table[k]
    return table[n] + (k - n) * v_max


@njit(cache=True)
def _n_turn(bx, by, x, y, body, speed, radius, decay, max_turn, inertia):
    """librcsc's turn rule of the reach test: no turn while the point is within
    max(15°, asin(r/dist)) of the body direction."""
    dx = bx - x
    dy = by - y
    dist = math.sqrt(dx * dx + dy * dy)
    if dist <= radius:
        return 0
    ang = abs(math.atan2(dy, dx) - body)
    while ang > math.pi:
        ang = abs(ang - 2.0 * math.pi)
    thr = max(math.radians(15.0), math.asin(min(1.0, radius / dist)))
    if ang <= thr:
        return 0
    return _turns(ang - thr, speed, decay, max_turn, inertia, 8)


@njit(cache=True)
def intercept_steps(
    B,
    P,
    U,
    body,
    radius,
    bonus,
    delay,
    realistic,
    decay,
    max_turn,
    inertia,
    table,
    v_max,
    out,
):
    """First step at which each player reaches the free ball (the reach test of §4.6).

    Player q reaches ball step t iff ``|B_t − x_q(t)| ≤ radius_q + D(t + bonus_q −
    delay_q − n_turn_q(t))`` (x_q: inertia path; n_turn only where ``realistic_q``).

    Args:
        B: (T+1, 2) ball positions; P, U: (n, 2) players' positions and velocities.
        body: (n,); radius, bonus: (n,); delay: (n,) cycles before q may dash.
        realistic: (n,) bool, count turn cycles.
        table: the dash distance table; v_max: speed beyond it.
        out: (n,) steps (inf if not within the horizon).
    """
    T = B.shape[0] - 1
    n = P.shape[0]
    for q in range(n):
        out[q] = INF
        x, y = P[q, 0], P[q, 1]
        vx, vy = U[q, 0], U[q, 1]
        speed = math.sqrt(vx * vx + vy * vy)
        t = 0
        # positions of the inertia path are built incrementally; keep them in step
        tx = 0
        while t <= T:
            while tx < t:
                x += vx
                y += vy
                vx *= decay
                vy *= decay
                tx += 1
            dx = B[t, 0] - x
            dy = B[t, 1] - y
            dist = math.sqrt(dx * dx + dy * dy)
            nt = 0
            if realistic[q]:
                nt = _n_turn(
                    B[t, 0],
                    B[t, 1],
                    x,
                    y,
                    body[q],
                    speed,
                    radius[q],
                    decay,
                    max_turn,
                    inertia,
                )
            reach = radius[q] + _dash_dist(table, t + bonus[q] - delay[q] - nt, v_max)
            f = dist - reach
            if f <= 0.0:
                out[q] = t
                break
            if t < T:
                bsx = B[t + 1, 0] - B[t, 0]
                bsy = B[t + 1, 1] - B[t, 1]
                bound = (
                    math.sqrt(bsx * bsx + bsy * bsy) + 2.0 * v_max + abs(vx) + abs(vy)
                )
                jump = int(f / bound)
                t += max(1, jump)
            else:
                t += 1


@njit(cache=True)
def _turns_needed(dx, dy, dist, cb, sb, radius, c1, s1, c2, s2):
    """Turn cycles of the reach test (librcsc's rule), from dot products only: none
    while the point lies within thr = max(15°, asin(r/dist)) of the body direction
    (cb, sb); else 1, 2 or 3 as the angle exceeds thr by at most the turn capacities
    cap1 ≤ cap2 (given as their cosines and sines c1, s1, c2, s2)."""
    if dist <= radius:
        return 0
    cosang = (dx * cb + dy * sb) / dist
    x = radius / dist
    if x > SIN15:
        cos_thr = math.sqrt(max(0.0, 1.0 - x * x))
        sin_thr = x
    else:
        cos_thr = COS15
        sin_thr = SIN15
    if cosang >= cos_thr:
        return 0
    if cosang >= cos_thr * c1 - sin_thr * s1:  # cos(thr + cap1)
        return 1
    if cosang >= cos_thr * c2 - sin_thr * s2:
        return 2
    return 3


COS15 = math.cos(math.radians(15.0))
SIN15 = math.sin(math.radians(15.0))


@njit(cache=True)
def impulse_table(
    bx,
    by,
    bvx,
    bvy,
    body,
    dirs,
    mags,
    ball_decay,
    ball_speed_max,
    T,
    P,
    U,
    pbody,
    radius,
    bonus,
    delay,
    realistic,
    group,
    decay,
    max_turn,
    inertia,
    table,
    v_max,
    goal_x,
    goal_half,
    own_half,
    reach_out,
    goal_out,
    own_out,
    vel_out,
):
    """Reach times of every kicked ball (impulse cell) by every player, and goal times.

    For cell (i, k) the ball gets ``v' = v_b + m_k ê(body + φ_i)`` (clipped to
    ball_speed_max) and rolls freely for ``T`` cycles. ``reach_out[q, i, k]`` is the
    first step at which player q reaches it (the reach test of :func:`intercept_steps`),
    ``goal_out[i, k]`` the time the ball crosses x = goal_x with |y| ≤ goal_half,
    ``own_out[i, k]`` the time it crosses x = −goal_x with |y| ≤ own_half (our goal),
    and ``vel_out[i, k]`` is v'.

    ``group[q]`` > 0 marks players of which only the earliest matters (the opponents):
    within such a group a player's scan stops at the group's best time so far, and its
    entry is ``inf`` unless it improves on it (so ``reach_out[group].min(0)`` is exact).
    Players ``group[q] == 0`` are all exact.
    """
    D = dirs.shape[0]
    K = mags.shape[0]
    n = P.shape[0]
    # inertia paths of the players
    XP = np.empty((n, T + 1, 2))
    for q in range(n):
        x, y = P[q, 0], P[q, 1]
        vx, vy = U[q, 0], U[q, 1]
        for t in range(T + 1):
            XP[q, t, 0] = x
            XP[q, t, 1] = y
            x += vx
            y += vy
            vx *= decay
            vy *= decay
    speeds = np.empty(n)
    cbs = np.empty(n)
    sbs = np.empty(n)
    cap1 = np.empty(n)
    cap2 = np.empty(n)
    sin1 = np.empty(n)
    sin2 = np.empty(n)
    for q in range(n):
        speeds[q] = math.sqrt(U[q, 0] ** 2 + U[q, 1] ** 2)
        cbs[q] = math.cos(pbody[q])
        sbs[q] = math.sin(pbody[q])
        a1 = min(max_turn / (1.0 + inertia * speeds[q]), math.pi)
        a2 = min(a1 + max_turn / (1.0 + inertia * speeds[q] * decay), math.pi)
        cap1[q] = math.cos(a1)
        cap2[q] = math.cos(a2)
        sin1[q] = math.sin(a1)
        sin2[q] = math.sin(a2)
    dd = np.empty(T + 2)  # dash distances D(k), k = 0..T+1 (+ extrapolation below)
    for k in range(T + 2):
        dd[k] = _dash_dist(table, k, v_max)
    fac = np.empty(T + 1)
    pw = 1.0
    for t in range(T + 1):
        fac[t] = (1.0 - pw) / (1.0 - ball_decay)
        pw *= ball_decay
    # scan order: nearest players first, so group bests are found early
    d0 = np.empty(n)
    for q in range(n):
        d0[q] = (P[q, 0] - bx) ** 2 + (P[q, 1] - by) ** 2
    order = np.argsort(d0)
    n_groups = 0
    for q in range(n):
        n_groups = max(n_groups, group[q])
    # the scans of one direction's K cells run interleaved (lane by lane, each lane
    # exactly the scan of its cell), so that their latencies overlap
    best = np.empty((n_groups + 1, K))
    cvx = np.empty(K)
    cvy = np.empty(K)
    csp = np.empty(K)
    lane_t = np.empty(K, dtype=np.int64)
    lane_limit = np.empty(K, dtype=np.int64)
    lanes = np.empty(K, dtype=np.int64)  # the cells still scanning, in cell order
    for i in range(D):
        ex = math.cos(body + dirs[i])
        ey = math.sin(body + dirs[i])
        for k in range(K):
            vx = bvx + mags[k] * ex
            vy = bvy + mags[k] * ey
            sp = math.sqrt(vx * vx + vy * vy)
            if sp > ball_speed_max:
                vx *= ball_speed_max / sp
                vy *= ball_speed_max / sp
                sp = ball_speed_max
            vel_out[i, k, 0] = vx
            vel_out[i, k, 1] = vy
            cvx[k] = vx
            cvy[k] = vy
            csp[k] = sp
            # goal crossing (closed form on the straight, decaying path)
            goal_out[i, k] = INF
            if vx > 1e-9 and bx < goal_x:
                dist_x = goal_x - bx
                frac = dist_x / vx * (1.0 - ball_decay)
                if frac < 1.0:
                    tg = math.log(1.0 - frac) / math.log(ball_decay)
                    yg = by + vy * dist_x / vx
                    if abs(yg) <= goal_half and tg <= T:
                        goal_out[i, k] = tg
            # own goal: the line x = −goal_x between the posts (widened by own_half)
            own_out[i, k] = INF
            if vx < -1e-9 and bx > -goal_x:
                dist_x = bx + goal_x
                frac = dist_x / (-vx) * (1.0 - ball_decay)
                if frac < 1.0:
                    tg = math.log(1.0 - frac) / math.log(ball_decay)
                    yg = by + vy * dist_x / (-vx)
                    if abs(yg) <= own_half and tg <= T:
                        own_out[i, k] = tg
            for g in range(n_groups + 1):
                best[g, k] = INF
        for oi in range(n):
            q = order[oi]
            g = group[q]
            # the player's constants (the same values as indexed in the scan)
            real_q = realistic[q]
            rad_q = radius[q]
            shift_q = bonus[q] - delay[q]
            cb_q, sb_q = cbs[q], sbs[q]
            c1_q, s1_q, c2_q, s2_q = cap1[q], sin1[q], cap2[q], sin2[q]
            half_speed_q = 0.5 * speeds[q]
            active = 0
            for k in range(K):
                reach_out[q, i, k] = INF
                limit = T
                if g > 0 and best[g, k] < INF:
                    limit = int(best[g, k]) - 1
                lane_limit[k] = limit
                lane_t[k] = 1
                if 1 <= limit:
                    lanes[active] = k
                    active += 1
            while active > 0:
                kept = 0
                for li in range(active):
                    k = lanes[li]
                    t = lane_t[k]
                    vx = cvx[k]
                    vy = cvy[k]
                    qx = XP[q, t, 0]
                    qy = XP[q, t, 1]
                    ft = fac[t]
                    dx = bx + vx * ft - qx
                    dy = by + vy * ft - qy
                    dist = math.sqrt(dx * dx + dy * dy)
                    nt = 0
                    if real_q:
                        nt = _turns_needed(
                            dx, dy, dist, cb_q, sb_q, rad_q, c1_q, s1_q, c2_q, s2_q
                        )
                    kk = t + shift_q - nt
                    reach = rad_q + (
                        dd[kk]
                        if 0 < kk <= T + 1
                        else (0.0 if kk <= 0 else _dash_dist(table, kk, v_max))
                    )
                    f = dist - reach
                    if f <= 0.0:
                        reach_out[q, i, k] = t
                        if g > 0 and t < best[g, k]:
                            best[g, k] = t
                        continue
                    bound = (
                        csp[k] * (fac[min(t + 1, T)] - ft) + 2.0 * v_max + half_speed_q
                    )
                    jump = int(f / max(bound, 1e-6))
                    t += max(1, jump)
                    if t <= lane_limit[k]:
                        lane_t[k] = t
                        lanes[kept] = k
                        kept += 1
                active = kept


@njit(cache=True)
def forbidden_sector(
    px, py, ux, uy, bx, by, vel, decay_ball, decay_player, T, min_dist, out
):
    """ForbiddenSector mask (spec §4.5): 0 where the kicked ball (velocity ``vel[i, k]``)
    passes within ``min_dist`` of the kicker's inertia path in the next T cycles."""
    D = vel.shape[0]
    K = vel.shape[1]
    for i in range(D):
        for k in range(K):
            vx = vel[i, k, 0]
            vy = vel[i, k, 1]
            b_x, b_y = bx, by
            p_x, p_y = px, py
            pvx, pvy = ux, uy
            ok = 1.0
            for t in range(1, T + 1):
                nbx = b_x + vx
                nby = b_y + vy
                npx = p_x + pvx
                npy = p_y + pvy
                r0x = b_x - p_x
                r0y = b_y - p_y
                r1x = nbx - npx
                r1y = nby - npy
                ddx = r1x - r0x
                ddy = r1y - r0y
                a = ddx * ddx + ddy * ddy
                s = 0.0
                if a > 0.0:
                    s = -(r0x * ddx + r0y * ddy) / a
                    s = min(max(s, 0.0), 1.0)
                mx = r0x + s * ddx
                my = r0y + s * ddy
                if mx * mx + my * my < min_dist * min_dist:
                    ok = 0.0
                    break
                b_x, b_y = nbx, nby
                p_x, p_y = npx, npy
                vx *= decay_ball
                vy *= decay_ball
                pvx *= decay_player
                pvy *= decay_player
            out[i, k] = ok


@njit(cache=True)
def avoid_times(
    px,
    py,
    ux,
    uy,
    body,
    dirs,
    speeds,
    a_max,
    decay,
    max_turn,
    inertia,
    paths,
    use,
    cull,
    r,
    tanhalf,
    pen_dir,
    pen_speed,
    horizon,
    out,
):
    """Filtered, propagated times of a group of obstacles, merged by MAV (spec §4.2–4.3).

    For every obstacle q with ``use[q]`` and within ``cull[q]`` metres: reach times of
    its path ``paths[q]`` (:func:`reach_times`), propagated (:func:`propagate_times`),
    filtered at ``horizon`` plus each direction row's turn cycles; ``out`` is the
    per-cell minimum over the group (``inf``: no obstacle within the filter).
    """
    D = dirs.shape[0]
    S = speeds.shape[0]
    lim = np.empty(D)
    speed0 = math.sqrt(ux * ux + uy * uy)
    for i in range(D):
        lim[i] = (
            horizon + _turns(abs(dirs[i]), speed0, decay, max_turn, inertia, 8) + 1e-9
        )
    out[:, :] = INF
    tmp = np.empty((D, S))
    prop = np.empty((D, S))
    T = paths.shape[1] - 1
    # how far the agent can get in t cycles: coasting plus a full-power dash from rest
    v_top = 0.0
    for j in range(S):
        v_top = max(v_top, speeds[j])
    reach_max = np.empty(T + 1)
    w = 0.0
    s = 0.0
    f = 1.0
    reach_max[0] = 0.0
    for t in range(1, T + 1):
        w = min(v_top, w + a_max)
        s += w
        w *= decay
        f *= decay
        reach_max[t] = s + speed0 * (1.0 - f) / (1.0 - decay) + v_top
    for q in range(paths.shape[0]):
        if not use[q]:
            continue
        dx = paths[q, 0, 0] - px
        dy = paths[q, 0, 1] - py
        if dx * dx + dy * dy > cull[q] * cull[q]:
            continue
        near = False
        for t in range(T + 1):  # can the agent be near the obstacle's path at all?
            gx = paths[q, t, 0] - px
            gy = paths[q, t, 1] - py
            g = math.sqrt(gx * gx + gy * gy)
            step = 0.0
            if t > 0:
                sx = paths[q, t, 0] - paths[q, t - 1, 0]
                sy = paths[q, t, 1] - paths[q, t - 1, 1]
                step = math.sqrt(sx * sx + sy * sy)
            if g * (1.0 - tanhalf) <= reach_max[t] + r + step:
                near = True
                break
        if not near:
            continue
        # an obstacle already within the radius (bin tolerance included) would make every
        # action collide at t = 0 and freeze the player: it counts only for approaching
        # it further
        d0 = math.sqrt(dx * dx + dy * dy)
        rq = min(r, 0.8 * d0 / (1.0 + tanhalf))
        if rq < 1e-6:
            continue
        reach_times(
            px,
            py,
            ux,
            uy,
            body,
            dirs,
            speeds,
            a_max,
            decay,
            max_turn,
            inertia,
            paths[q],
            rq,
            tanhalf,
            tmp,
        )
        any_hit = False
        for i in range(D):
            for j in range(S):
                if tmp[i, j] < INF:
                    any_hit = True
                    break
            if any_hit:
                break
        if not any_hit:
            continue
        propagate_times(tmp, pen_dir, pen_speed, prop)
        for i in range(D):
            for j in range(S):
                v = prop[i, j]
                if v <= lim[i] and v < out[i, j]:
                    out[i, j] = v


@njit(cache=True)
def turn_rows(dirs, speed, decay, max_turn, inertia):
    """Turn cycles before each direction row of a velocity grid starts moving."""
    out = np.empty(dirs.shape[0], dtype=np.int64)
    for i in range(dirs.shape[0]):
        out[i] = _turns(abs(dirs[i]), speed, decay, max_turn, inertia, 8)
    return out


@njit(cache=True)
def velocity_composite(
    px,
    py,
    ux,
    uy,
    body,
    dirs,
    speeds,
    a_max,
    decay,
    max_turn,
    inertia,
    target,
    target_r,
    tanhalf,
    pen_dir,
    pen_speed,
    paths,
    use_team,
    use_opp,
    cull,
    obs_r,
    pen_dir_avoid,
    pen_speed_avoid,
    h_team,
    h_opp,
    ball,
    ball_r,
    h_ball,
    v_cap,
    tau,
    w_out,
):
    """A velocity composite in one pass (spec §5.2), equal to the operator form
    ``MAV(Goto, F(AvoidTeam_all), F(AvoidOpp_all)[, F(AvoidBall)]) ⊙ stamina``:

    the target's reach times (``target`` path, radius ``target_r``), propagated; the
    teammates' and opponents' filtered, propagated avoid times (:func:`avoid_times`);
    optionally the ball's (``h_ball`` > 0); MAV in the time domain (the earlier event
    wins, ties to the obstacle); cells faster than ``v_cap`` set to 0. Returns the
    propagated target times; the weights go to ``w_out``.
    """
    D = dirs.shape[0]
    S = speeds.shape[0]
    raw = np.empty((D, S))
    reach_times(
        px,
        py,
        ux,
        uy,
        body,
        dirs,
        speeds,
        a_max,
        decay,
        max_turn,
        inertia,
        target,
        target_r,
        tanhalf,
        raw,
    )
    tg = np.empty((D, S))
    propagate_times(raw, pen_dir, pen_speed, tg)
    obs = np.empty((D, S))
    tmp = np.empty((D, S))
    avoid_times(
        px,
        py,
        ux,
        uy,
        body,
        dirs,
        speeds,
        a_max,
        decay,
        max_turn,
        inertia,
        paths,
        use_team,
        cull,
        obs_r,
        tanhalf,
        pen_dir_avoid,
        pen_speed_avoid,
        h_team,
        obs,
    )
    avoid_times(
        px,
        py,
        ux,
        uy,
        body,
        dirs,
        speeds,
        a_max,
        decay,
        max_turn,
        inertia,
        paths,
        use_opp,
        cull,
        obs_r,
        tanhalf,
        pen_dir_avoid,
        pen_speed_avoid,
        h_opp,
        tmp,
    )
    for i in range(D):
        for j in range(S):
            if tmp[i, j] < obs[i, j]:
                obs[i, j] = tmp[i, j]
    if h_ball > 0.0:
        bpaths = np.empty((1, ball.shape[0], 2))
        bpaths[0] = ball
        one = np.ones(1, dtype=np.bool_)
        far = np.full(1, 1e9)
        avoid_times(
            px,
            py,
            ux,
            uy,
            body,
            dirs,
            speeds,
            a_max,
            decay,
            max_turn,
            inertia,
            bpaths,
            one,
            far,
            ball_r,
            tanhalf,
            pen_dir_avoid,
            pen_speed_avoid,
            h_ball,
            tmp,
        )
        for i in range(D):
            for j in range(S):
                if tmp[i, j] < obs[i, j]:
                    obs[i, j] = tmp[i, j]
    for i in range(D):
        for j in range(S):
            if speeds[j] > v_cap + 1e-9:
                w_out[i, j] = 0.0
            elif obs[i, j] <= tg[i, j] and obs[i, j] < INF:
                w_out[i, j] = -math.exp(-obs[i, j] / tau)
            elif tg[i, j] < INF:
                w_out[i, j] = math.exp(-tg[i, j] / tau)
            else:
                w_out[i, j] = 0.0
    return tg


@njit(cache=True)
def best_cell(w, dirs, dither_eps, tie):
    """The readout of spec §1.4: the heaviest cell (ties: smallest |direction|, then the
    lowest speed/magnitude), the dither guard towards direction 0; (−1, −1) if no weight
    is positive."""
    D = w.shape[0]
    S = w.shape[1]
    top = -INF
    for i in range(D):
        for j in range(S):
            if w[i, j] > top:
                top = w[i, j]
    if not top > 0.0:
        return -1, -1
    bi, bj = -1, -1
    bd = INF
    for i in range(D):
        ad = abs(dirs[i])
        for j in range(S):
            if w[i, j] >= top - tie:
                if ad < bd - 1e-12 or (abs(ad - bd) <= 1e-12 and j < bj):
                    bi, bj, bd = i, j, ad
    if bi != 0 and dither_eps > 0.0:
        k = 0
        for j in range(1, S):
            if w[0, j] > w[0, k]:
                k = j
        if w[0, k] >= (1.0 - dither_eps) * top:
            return 0, k
    return bi, bj


__all__ = [
    "avoid_times",
    "best_cell",
    "forbidden_sector",
    "impulse_table",
    "intercept_steps",
    "propagate_times",
    "reach_times",
    "turn_rows",
    "velocity_composite",
]


@njit(cache=True)
def obstacle_paths(P, U, t, f, decay, speed_max, out):
    """Predicted positions of players as obstacles, ``out`` (n, T+1, 2): the same
    arithmetic as :func:`agents.motion.obstacle_path` (its reference), per player.

    Args:
        P, U: (n, 2) positions and velocities.
        t, f: (T+1,) the steps and the coasting factors ``(1 − decay^t)/(1 − decay)``.
        decay: player_decay; speed_max: player_speed_max.
    """
    for q in range(P.shape[0]):
        ux = U[q, 0]
        uy = U[q, 1]
        speed = np.hypot(ux, uy)
        sx = ux / decay
        sy = uy / decay
        step_len = speed / decay
        scale = speed_max / max(step_len, 1e-12) if step_len > speed_max else 1.0
        ax = sx * scale
        ay = sy * scale
        if step_len > 0.2:  # running: keeps its per-cycle displacement
            for i in range(t.shape[0]):
                out[q, i, 0] = P[q, 0] + t[i] * ax
                out[q, i, 1] = P[q, 1] + t[i] * ay
        else:  # coasting
            for i in range(t.shape[0]):
                out[q, i, 0] = P[q, 0] + f[i] * ux
                out[q, i, 1] = P[q, 1] + f[i] * uy


@njit(cache=True)
def vc_shared(
    P, U, t, f, decay, speed_max, v_max, h, obs_r, cull_margin, paths_out, cull_out
):
    """What every velocity composite of one world shares: the players' obstacle paths
    (:func:`obstacle_paths`, into ``paths_out``) and their cull distances
    ``(v_max + |u|/decay)·h + obs_r + cull_margin`` (``cull_out``; the same arithmetic
    as the numpy form, hypot included)."""
    obstacle_paths(P, U, t, f, decay, speed_max, paths_out)
    for q in range(P.shape[0]):
        cull_out[q] = (v_max + np.hypot(U[q, 0], U[q, 1]) / decay) * h + obs_r
        cull_out[q] = cull_out[q] + cull_margin


@njit(cache=True)
def far_times(bx, by, vel, fac, goal_x, goal_y, d0, progress, out):
    """KickFar's times: per impulse cell the first step t at which the kicked ball
    ``b + v'·fac[t]`` is ``progress`` m nearer the goal ``(goal_x, goal_y)`` than the
    ball now (``d0`` away), ``inf`` if never within ``fac``; the same arithmetic as the
    numpy form of :meth:`agents.primitives.MapContext.kick_far`."""
    for i in range(vel.shape[0]):
        for k in range(vel.shape[1]):
            vx = vel[i, k, 0]
            vy = vel[i, k, 1]
            out[i, k] = INF
            for t in range(fac.shape[0]):
                x = bx + vx * fac[t]
                y = by + vy * fac[t]
                if d0 - np.hypot(x - goal_x, y - goal_y) >= progress:
                    out[i, k] = t
                    break


@njit(cache=True)
def team_worlds(O, teams, uidx, layout, consts, table, f_ball):
    """The world models of several teams from their stacked "full" observations, in one
    pass: the arithmetic of ``FullObservation.decode`` + :func:`agents.world.build_world`
    (arrangement by uniform number), :meth:`agents.world.World.ball_path` and
    :meth:`~agents.world.World.intercepts`, and the players' distances to the ball.

    Args:
        O: (R, dim) float64 observations; team t has rows ``teams[t, 0] .. teams[t, 0]
            + teams[t, 1] − 1`` and ``teams[t, 2]`` players; row r is of the agent of
            uniform index ``uidx[r]`` (0-based); a team's first row gives the
            teammates, the ball, the opponents and the mode.
        layout: (slots S, mode_offset, number of modes, index of score_us).
        consts: the layout's scales (x, y, player speed, ball speed, stamina), an
            unseen teammate's stamina, the own penalty area (x_hi, x_lo, |y| max) as
            ``in_penalty_area`` tests a point, a goalie's reach in its area, the
            interception radii (ours, theirs), player_decay, the turn limit (rad),
            inertia_moment, v_max (:func:`agents.world.world_constants`).
        table: the dash distance table; f_ball: (H+1,) coasting factors of the ball.

    Returns:
        us_pos, us_vel (T, S, 2), us_body, us_stamina, us_goalie, us_kick (T, S);
        them_pos, them_vel (T, S, 2), them_body, them_goalie (T, S) compacted, n_them
        (T,); ball, ball_vel (T, 2), held (T, 2) (us, them), mode (T,), score (T, 2);
        path (T, H+1, 2), icpt (T, 2S) (ours, then theirs), d_us, d_them (T, S).
    """
    slots, mode_offset, n_modes, score_at = layout[0], layout[1], layout[2], layout[3]
    sx, sy, pv, bv, smax = consts[0], consts[1], consts[2], consts[3], consts[4]
    stamina_max = consts[5]
    catch_r = consts[9]
    decay, max_turn, inertia, v_max = consts[12], consts[13], consts[14], consts[15]
    n_t = teams.shape[0]
    S = slots
    H = f_ball.shape[0] - 1
    us_pos = np.zeros((n_t, S, 2))
    us_vel = np.zeros((n_t, S, 2))
    us_body = np.zeros((n_t, S))
    us_stamina = np.full((n_t, S), stamina_max)
    us_goalie = np.zeros((n_t, S), dtype=np.bool_)
    us_kick = np.zeros((n_t, S), dtype=np.bool_)
    them_pos = np.zeros((n_t, S, 2))
    them_vel = np.zeros((n_t, S, 2))
    them_body = np.zeros((n_t, S))
    them_goalie = np.zeros((n_t, S), dtype=np.bool_)
    n_them = np.zeros(n_t, dtype=np.int64)
    ball = np.empty((n_t, 2))
    ball_vel = np.empty((n_t, 2))
    held = np.zeros((n_t, 2), dtype=np.bool_)
    mode = np.zeros(n_t, dtype=np.int64)
    score = np.zeros((n_t, 2))
    path = np.empty((n_t, H + 1, 2))
    icpt = np.full((n_t, 2 * S), INF)
    d_us = np.zeros((n_t, S))
    d_them = np.zeros((n_t, S))
    mates_at = 18
    opps_at = 18 + 9 * (slots - 1)
    for t in range(n_t):
        b = teams[t, 0]
        n = teams[t, 2]
        k0 = uidx[b]
        # teammates from the first row's view, in uniform order (self left out)
        s = 0
        for k in range(n):
            if k == k0:
                continue
            if s >= slots - 1:
                break
            c = mates_at + 9 * s
            if O[b, c] > 0.5:
                us_pos[t, k, 0] = O[b, c + 1] * sx
                us_pos[t, k, 1] = O[b, c + 2] * sy
                us_vel[t, k, 0] = O[b, c + 3] * pv
                us_vel[t, k, 1] = O[b, c + 4] * pv
                us_body[t, k] = math.atan2(O[b, c + 6], O[b, c + 5]) * 1.0
                us_stamina[t, k] = O[b, c + 7] * smax
                us_goalie[t, k] = O[b, c + 8] > 0.5
            s += 1
        # every agent's own view of itself
        for r in range(b, b + teams[t, 1]):
            k = uidx[r]
            us_pos[t, k, 0] = O[r, 0] * sx
            us_pos[t, k, 1] = O[r, 1] * sy
            us_vel[t, k, 0] = O[r, 2] * pv
            us_vel[t, k, 1] = O[r, 3] * pv
            us_body[t, k] = math.atan2(O[r, 5], O[r, 4])
            us_stamina[t, k] = O[r, 6] * smax
            us_goalie[t, k] = O[r, 7] > 0.5
            us_kick[t, k] = O[r, 8] > 0.5
        ball[t, 0] = O[b, 10] * sx
        ball[t, 1] = O[b, 11] * sy
        ball_vel[t, 0] = O[b, 12] * bv
        ball_vel[t, 1] = O[b, 13] * bv
        held[t, 0] = O[b, 16] > 0.5
        held[t, 1] = O[b, 17] > 0.5
        q = 0
        for s in range(slots):
            c = opps_at + 9 * s
            if O[b, c] > 0.5:
                them_pos[t, q, 0] = O[b, c + 1] * sx
                them_pos[t, q, 1] = O[b, c + 2] * sy
                them_vel[t, q, 0] = O[b, c + 3] * pv
                them_vel[t, q, 1] = O[b, c + 4] * pv
                them_body[t, q] = math.atan2(O[b, c + 6], O[b, c + 5]) * 1.0
                them_goalie[t, q] = O[b, c + 8] > 0.5
                q += 1
        n_them[t] = q
        best = 0
        for i in range(1, n_modes):  # argmax: the first maximum
            if O[b, mode_offset + i] > O[b, mode_offset + best]:
                best = i
        mode[t] = best
        score[t, 0] = np.rint(O[b, score_at] * 10.0)
        score[t, 1] = np.rint(O[b, score_at + 1] * 10.0)
        # the free-ball path (a held ball stays put)
        vx = ball_vel[t, 0]
        vy = ball_vel[t, 1]
        if held[t, 0] or held[t, 1]:
            vx = 0.0
            vy = 0.0
        for i in range(H + 1):
            path[t, i, 0] = ball[t, 0] + f_ball[i] * vx
            path[t, i, 1] = ball[t, 1] + f_ball[i] * vy
        # every player's interception step (World.intercepts)
        m = n + q
        P = np.empty((m, 2))
        U = np.empty((m, 2))
        body = np.empty(m)
        radius = np.empty(m)
        own = np.zeros(m, dtype=np.bool_)
        zeros = np.zeros(m, dtype=np.int64)
        for k in range(m):
            if k < n:
                P[k, 0], P[k, 1] = us_pos[t, k, 0], us_pos[t, k, 1]
                U[k, 0], U[k, 1] = us_vel[t, k, 0], us_vel[t, k, 1]
                body[k] = us_body[t, k]
                own[k] = True
                radius[k] = consts[10]
                goalie = us_goalie[t, k]
                x = P[k, 0]
            else:
                P[k, 0], P[k, 1] = them_pos[t, k - n, 0], them_pos[t, k - n, 1]
                U[k, 0], U[k, 1] = them_vel[t, k - n, 0], them_vel[t, k - n, 1]
                body[k] = them_body[t, k - n]
                radius[k] = consts[11]
                goalie = them_goalie[t, k - n]
                x = -P[k, 0]
            if (
                goalie
                and x <= consts[6]
                and x >= consts[7]
                and abs(P[k, 1]) <= consts[8]
            ):
                radius[k] = catch_r
        out = np.empty(m)
        intercept_steps(
            path[t],
            P,
            U,
            body,
            radius,
            zeros,
            zeros,
            own,
            decay,
            max_turn,
            inertia,
            table,
            v_max,
            out,
        )
        for k in range(m):
            icpt[t, k] = out[k]
        for k in range(n):
            d_us[t, k] = math.hypot(
                us_pos[t, k, 0] - ball[t, 0], us_pos[t, k, 1] - ball[t, 1]
            )
        for k in range(q):
            d_them[t, k] = math.hypot(
                them_pos[t, k, 0] - ball[t, 0], them_pos[t, k, 1] - ball[t, 1]
            )
    return (
        us_pos,
        us_vel,
        us_body,
        us_stamina,
        us_goalie,
        us_kick,
        them_pos,
        them_vel,
        them_body,
        them_goalie,
        n_them,
        ball,
        ball_vel,
        held,
        mode,
        score,
        path,
        icpt,
        d_us,
        d_them,
    )


@njit(cache=True)
def mav3(a, b, c, out):
    """:func:`agents.maps.mav_weights` of the stack (a, b, c) (pass b twice for two maps),
    elementwise with the same comparisons: the weight of largest magnitude, ties to the
    negative one; ``out`` flat."""
    fa = a.reshape(-1)
    fb = b.reshape(-1)
    fc = c.reshape(-1)
    for i in range(fa.shape[0]):
        top = -1.0
        neg = -1.0
        pos = -1.0
        for w in (fa[i], fb[i], fc[i]):
            x = abs(w)
            if x > top:
                top = x
            if w < 0.0 and x > neg:
                neg = x
            if w > 0.0 and x > pos:
                pos = x
        if top > 0.0:
            out[i] = -top if neg >= top else (top if pos >= top else 0.0)
        else:
            out[i] = 0.0
