"""Compiled loops of the senses: the visual sensor and the ``"see"`` observation memory.

:func:`visual` is the body of :meth:`soccer_env.sensors.Senses.visual` (the rules are in
that module's docs; this is the same computation as plain loops over observers and
objects, in the server's operand order); :func:`take_in` is the memory update of
:class:`soccer_env.obs_see.SeeObservation`. Random numbers never come from here: the
caller passes the uniforms and normals (:class:`soccer_env.sensors.Draws`).
"""

from __future__ import annotations

import math

import numpy as np

from soccer_env.geometry import DEG2RAD, PI, RAD2DEG
from soccer_env.kernels import njit, normalize_angle
from soccer_env.params import EPS, HALF_LENGTH, HALF_WIDTH


# indices of the parameter vector ``prm`` (built by Senses)
(
    P_VIS_DIST,
    P_QSTEP,
    P_QSTEP_L,
    P_DIR_QSTEP,
    P_MAX_OBS,
    P_UNUM_FAR,
    P_UNUM_TOO_FAR,
    P_TEAM_FAR,
    P_TEAM_TOO_FAR,
    P_BALL_FAR,
    P_BALL_TOO_FAR,
    P_FLAG_FAR,
    P_FLAG_TOO_FAR,
    P_DIST_RATE,
    P_FOCUS_RATE,
    P_LAND_RATE,
    P_LAND_FOCUS_RATE,
    P_POINT_DURATION,
) = range(18)
N_PRM = 18


@njit(cache=True)
def _q(v, q):
    return np.rint(v / q) * q


@njit(cache=True)
def _noisy(d, f, qstep, rate, frate, z, gauss):
    if gauss:
        return max(0.0, d + z * (d * rate + f * frate))
    qd = math.exp(_q(math.log(d + EPS), qstep))
    qf = (
        qd if f == d else math.exp(_q(math.log(f + EPS), qstep))
    )  # focus at the eyes: f == d
    return _q(max(0.0, d - ((f - qf) + (d - qd)) / 2.0), 0.1)


@njit(cache=True)
def _drop(num, den, u):
    """``decide((num)/(den))`` of the server: True = the detail is dropped."""
    if den == 0.0:
        return num > 0.0  # +inf: dropped; -inf or NaN: kept
    p = num / den
    if p >= 1.0:
        return True
    if p <= 0.0:
        return False
    return u < p


@njit(cache=True)
def _vel(rx, ry, d, dobs, dvx, dvy, dir_qstep, gauss):
    """(dist_chg, dir_chg) of an object at (rx, ry), distance d, observed dobs."""
    if d == 0.0:
        return 0.0, 0.0
    ex, ey = rx / d, ry / d
    dist_chg = dvx * ex + dvy * ey
    dir_chg = (dvy * ex - dvx * ey) / d * RAD2DEG
    dir_chg = 0.0 if dir_chg == 0.0 else _q(dir_chg, dir_qstep)
    if gauss:
        dist_chg = _q(dist_chg * (dobs / d), 0.01)
    else:
        dist_chg = dobs * _q(dist_chg / d, 0.02)
    return dist_chg, dir_chg


@njit(cache=True)
def visual(
    obs,
    pos,
    vel,
    body,
    neck,
    half_angle,
    focus_dist,
    focus_dir,
    gauss_on,
    arm_timer,
    arm_dest,
    tackle_cycles,
    kicked,
    lm,
    prm,
    u,
    z,
    f_seen,
    f_close,
    f_dist,
    f_dir,
    f_vel,
    f_dc,
    f_ac,
    f_prob,
    f_true,
    f_focus,
    b_seen,
    b_close,
    b_dist,
    b_dir,
    b_vel,
    b_dc,
    b_ac,
    b_prob,
    b_true,
    b_focus,
    p_seen,
    p_close,
    p_team,
    p_unum,
    p_dist,
    p_dir,
    p_dc,
    p_ac,
    p_body,
    p_head,
    p_pointing,
    p_point,
    p_point_mean,
    p_sigma,
    p_marker,
    p_prob,
    p_true,
    p_focus,
    l_seen,
    l_dist,
    l_dir,
):
    m = obs.shape[0]
    n = body.shape[0]
    nl = lm.shape[0]
    vis_dist, max_obs = prm[P_VIS_DIST], prm[P_MAX_OBS]
    min_noise = 2.5 * DEG2RAD * 0.5
    for r in range(m):
        i = obs[r]
        px, py = pos[1 + i, 0], pos[1 + i, 1]
        vx, vy = vel[1 + i, 0], vel[1 + i, 1]
        b, nk = body[i], neck[i]
        half = half_angle[r]
        g = gauss_on[r]
        fa = b + nk + focus_dir[i]
        fdist = focus_dist[i]
        fpx, fpy = px + fdist * math.cos(fa), py + fdist * math.sin(fa)
        # a cheap test first: an object more than 0.01 rad outside the cone and beyond
        # visible_distance is in no form of this see (the exact test would agree)
        hx, hy = math.cos(b + nk), math.sin(b + nk)
        cos_cut = math.cos(min(half + 0.01, PI))
        # landmarks
        for j in range(nl):
            rx, ry = lm[j, 0] - px, lm[j, 1] - py
            d = math.sqrt(rx * rx + ry * ry)
            if d > vis_dist and rx * hx + ry * hy < d * cos_cut:
                f_true[r, j] = d
                f_dir[r, j] = 0
                f_seen[r, j] = f_close[r, j] = f_vel[r, j] = False
                f_dist[r, j] = f_dc[r, j] = f_ac[r, j] = f_prob[r, j] = f_focus[
                    r, j
                ] = 0.0
                continue
            ang = normalize_angle(normalize_angle(math.atan2(ry, rx) - b) - nk)
            f_true[r, j] = d
            f_dir[r, j] = np.int64(np.rint(ang * RAD2DEG))
            if not ((abs(ang) < half and d < max_obs) or d <= vis_dist):
                f_seen[r, j] = f_close[r, j] = f_vel[r, j] = False  # not in this see
                f_dist[r, j] = f_dc[r, j] = f_ac[r, j] = f_prob[r, j] = f_focus[
                    r, j
                ] = 0.0
                continue
            fx, fy = lm[j, 0] - fpx, lm[j, 1] - fpy
            f = math.sqrt(fx * fx + fy * fy)
            dobs = _noisy(
                d,
                f,
                prm[P_QSTEP_L],
                prm[P_LAND_RATE],
                prm[P_LAND_FOCUS_RATE],
                z[r, j],
                g,
            )
            seen = abs(ang) < half and d < max_obs
            f_seen[r, j] = seen
            f_close[r, j] = (not seen) and d <= vis_dist
            f_dist[r, j] = dobs
            num, den = dobs - prm[P_FLAG_FAR], prm[P_FLAG_TOO_FAR] - prm[P_FLAG_FAR]
            f_prob[r, j] = num / den if den != 0.0 else (np.inf if num > 0 else -np.inf)
            f_vel[r, j] = seen and not _drop(num, den, u[r, j])
            f_dc[r, j], f_ac[r, j] = _vel(
                rx, ry, d, dobs, 0.0 - vx, 0.0 - vy, prm[P_DIR_QSTEP], g
            )
            f_focus[r, j] = f
        # ball
        rx, ry = pos[0, 0] - px, pos[0, 1] - py
        d = math.sqrt(rx * rx + ry * ry)
        ang = normalize_angle(normalize_angle(math.atan2(ry, rx) - b) - nk)
        fx, fy = pos[0, 0] - fpx, pos[0, 1] - fpy
        f = math.sqrt(fx * fx + fy * fy)
        dobs = _noisy(
            d, f, prm[P_QSTEP], prm[P_DIST_RATE], prm[P_FOCUS_RATE], z[r, nl], g
        )
        seen = abs(ang) < half and d < max_obs
        b_seen[r] = seen
        b_close[r] = (not seen) and d <= vis_dist
        b_dist[r] = dobs
        b_dir[r] = np.int64(np.rint(ang * RAD2DEG))
        num, den = dobs - prm[P_BALL_FAR], prm[P_BALL_TOO_FAR] - prm[P_BALL_FAR]
        b_prob[r] = num / den if den != 0.0 else (np.inf if num > 0 else -np.inf)
        b_vel[r] = seen and not _drop(num, den, u[r, nl])
        b_dc[r], b_ac[r] = _vel(
            rx, ry, d, dobs, vel[0, 0] - vx, vel[0, 1] - vy, prm[P_DIR_QSTEP], g
        )
        b_true[r] = d
        b_focus[r] = f
        # players
        for j in range(n):
            rx, ry = pos[1 + j, 0] - px, pos[1 + j, 1] - py
            d = math.sqrt(rx * rx + ry * ry)
            if d > vis_dist and rx * hx + ry * hy < d * cos_cut:
                ang = 4.0  # outside: the branch below fills the slot with zeros
            else:
                ang = normalize_angle(normalize_angle(math.atan2(ry, rx) - b) - nk)
            p_true[r, j] = d
            p_dir[r, j] = np.int64(np.rint(ang * RAD2DEG))
            p_marker[r, j] = 2 if tackle_cycles[j] > 0 else (1 if kicked[j] else 0)
            p_pointing[r, j] = arm_timer[j] < prm[P_POINT_DURATION]
            if j == i or not ((abs(ang) < half and d < max_obs) or d <= vis_dist):
                p_seen[r, j] = p_close[r, j] = p_team[r, j] = p_unum[r, j] = False
                p_dist[r, j] = p_dc[r, j] = p_ac[r, j] = p_prob[r, j] = p_focus[
                    r, j
                ] = 0.0
                p_body[r, j] = p_head[r, j] = p_point[r, j] = p_dir[r, j] = 0
                p_point_mean[r, j] = p_sigma[r, j] = 0.0
                continue
            fx, fy = pos[1 + j, 0] - fpx, pos[1 + j, 1] - fpy
            f = math.sqrt(fx * fx + fy * fy)
            dobs = _noisy(
                d,
                f,
                prm[P_QSTEP],
                prm[P_DIST_RATE],
                prm[P_FOCUS_RATE],
                z[r, nl + 1 + j],
                g,
            )
            me = j == i
            seen = (not me) and abs(ang) < half and d < max_obs
            p_seen[r, j] = seen
            p_close[r, j] = (not me) and (not seen) and d <= vis_dist
            p_dist[r, j] = dobs
            team = not _drop(
                dobs - prm[P_TEAM_FAR], prm[P_TEAM_TOO_FAR] - prm[P_TEAM_FAR], 0.0
            )
            p_team[r, j] = team
            num, den = dobs - prm[P_UNUM_FAR], prm[P_UNUM_TOO_FAR] - prm[P_UNUM_FAR]
            p_prob[r, j] = num / den if den != 0.0 else (np.inf if num > 0 else -np.inf)
            p_unum[r, j] = team and not _drop(num, den, u[r, nl + 1 + j])
            p_dc[r, j], p_ac[r, j] = _vel(
                rx,
                ry,
                d,
                dobs,
                vel[1 + j, 0] - vx,
                vel[1 + j, 1] - vy,
                prm[P_DIR_QSTEP],
                g,
            )
            p_body[r, j] = np.int64(
                np.rint(normalize_angle(body[j] - b - nk) * RAD2DEG)
            )
            p_head[r, j] = np.int64(
                np.rint(normalize_angle(neck[j] + body[j] - b - nk) * RAD2DEG)
            )
            if p_pointing[r, j]:
                prh = body[j] + neck[j]
                ax, ay = arm_dest[j, 0] - pos[1 + j, 0], arm_dest[j, 1] - pos[1 + j, 1]
                a_rel = normalize_angle(math.atan2(ay, ax) - prh)
                mean = a_rel + prh - (b + nk)
                sigma = (d / prm[P_TEAM_TOO_FAR]) ** 4
                sigma = sigma * (PI - min_noise) + min_noise
                p_point_mean[r, j] = mean
                p_sigma[r, j] = sigma
                noisy = normalize_angle(mean + z[r, nl + 1 + n + j] * sigma)
                p_point[r, j] = np.int64(np.rint(noisy * RAD2DEG))
            else:
                p_point_mean[r, j] = p_sigma[r, j] = 0.0
                p_point[r, j] = 0
            p_focus[r, j] = f
        # lines l, r, t, b (sendLines / sendLine)
        head = b + nk
        inside = abs(px) < HALF_LENGTH and abs(py) < HALF_WIDTH
        max_lines = 1 if inside else 2
        count = 0
        for k in range(4):
            if k == 0:
                normal = 0.0 if px < -HALF_LENGTH else PI
                p2l = -HALF_LENGTH - px
            elif k == 1:
                normal = PI if px > HALF_LENGTH else 0.0
                p2l = HALF_LENGTH - px
            elif k == 2:
                normal = PI * 0.5 if py < -HALF_WIDTH else -PI * 0.5
                p2l = -HALF_WIDTH - py
            else:
                normal = -PI * 0.5 if py > HALF_WIDTH else PI * 0.5
                p2l = HALF_WIDTH - py
            s = normalize_angle(normal - head)
            l_dist[r, k] = _q(
                math.exp(_q(math.log(abs(p2l / math.cos(s)) + EPS), prm[P_QSTEP_L])),
                0.1,
            )
            if s > 0:
                l_dir[r, k] = np.int64(np.rint((s - PI * 0.5) * RAD2DEG))
            else:
                l_dir[r, k] = np.int64(np.rint((s + PI * 0.5) * RAD2DEG))
            ok = False
            if abs(s) < PI * 0.5:
                inter = p2l * math.tan(s)
                if k < 2:
                    inter = py - inter
                    ok = -HALF_WIDTH <= inter <= HALF_WIDTH
                else:
                    inter = inter + px
                    ok = -HALF_LENGTH <= inter <= HALF_LENGTH
            take = ok and count < max_lines
            l_seen[r, k] = take
            if take:
                count += 1


@njit(cache=True)
def take_in(
    due,
    side,
    lm,
    max_age,
    f_seen,
    f_dist,
    f_dir,
    b_seen,
    b_close,
    b_dist,
    b_dir,
    b_vel,
    b_dc,
    b_ac,
    p_seen,
    p_close,
    p_unum,
    p_dist,
    p_dir,
    p_dc,
    p_ac,
    p_body,
    self_pos,
    self_head,
    localised,
    see_age,
    own_vel,
    ball_pos,
    ball_vel,
    ball_age,
    ball_dist,
    pl_pos,
    pl_vel,
    pl_body,
    pl_age,
    updated,
    scratch,
):
    """The ``"see"`` memory update of the agents ``due`` with their new see (rows)."""
    n = side.shape[0]
    nl = lm.shape[0]
    for r in range(due.shape[0]):
        i = due[r]
        see_age[i] = 0
        # self-localisation: rotation + translation of the seen flags onto their spots
        cnt = 0
        rmx = rmy = gmx = gmy = 0.0
        for j in range(nl):
            if f_seen[r, j]:
                a = f_dir[r, j] * DEG2RAD
                scratch[j, 0] = f_dist[r, j] * math.cos(a)
                scratch[j, 1] = f_dist[r, j] * math.sin(a)
                rmx += scratch[j, 0]
                rmy += scratch[j, 1]
                gmx += lm[j, 0]
                gmy += lm[j, 1]
                cnt += 1
        if cnt >= 2:
            rmx /= cnt
            rmy /= cnt
            gmx /= cnt
            gmy /= cnt
            re = im = 0.0
            for j in range(nl):
                if f_seen[r, j]:
                    cx = scratch[j, 0] - rmx
                    cy = scratch[j, 1] - rmy
                    gx, gy = lm[j, 0] - gmx, lm[j, 1] - gmy
                    re += cx * gx + cy * gy
                    im += cx * gy - cy * gx
            mag = math.sqrt(re * re + im * im)
            if mag > 0.0:
                re /= mag
                im /= mag
                self_pos[i, 0] = gmx - (re * rmx - im * rmy)
                self_pos[i, 1] = gmy - (re * rmy + im * rmx)
                self_head[i] = math.atan2(im, re)
                localised[i] = True
        mx, my = self_pos[i, 0], self_pos[i, 1]
        head = self_head[i]
        ovx, ovy = own_vel[i, 0], own_vel[i, 1]
        # the ball
        if b_seen[r] or b_close[r]:
            d = b_dist[r]
            a = head + b_dir[r] * DEG2RAD
            c, s = math.cos(a), math.sin(a)
            ball_pos[i, 0] = mx + d * c
            ball_pos[i, 1] = my + d * s
            if b_vel[r]:
                tan = b_ac[r] * DEG2RAD * d
                ball_vel[i, 0] = ovx + b_dc[r] * c - tan * s
                ball_vel[i, 1] = ovy + b_dc[r] * s + tan * c
            ball_age[i] = 0
            ball_dist[i] = d
        else:
            ball_dist[i] = np.inf
        # players: named first
        for j in range(n):
            updated[j] = False
        for j in range(n):
            if p_seen[r, j] and p_unum[r, j]:
                d = p_dist[r, j]
                a = head + p_dir[r, j] * DEG2RAD
                c, s = math.cos(a), math.sin(a)
                pl_pos[i, j, 0] = mx + d * c
                pl_pos[i, j, 1] = my + d * s
                tan = p_ac[r, j] * DEG2RAD * d
                pl_vel[i, j, 0] = ovx + p_dc[r, j] * c - tan * s
                pl_vel[i, j, 1] = ovy + p_dc[r, j] * s + tan * c
                pl_body[i, j] = head + p_body[r, j] * DEG2RAD
                pl_age[i, j] = 0
                updated[j] = True
        # then the anonymous ones: the nearest prediction of their team (any team for (P))
        for j in range(n):
            if not (p_seen[r, j] and not p_unum[r, j]) and not p_close[r, j]:
                continue
            team = side[j] if p_seen[r, j] else 0
            d = p_dist[r, j]
            a = head + p_dir[r, j] * DEG2RAD
            qx, qy = mx + d * math.cos(a), my + d * math.sin(a)
            best, best_d, first = -1, np.inf, -1
            for k in range(n):
                if k == i or updated[k] or (team != 0 and side[k] != team):
                    continue
                if first < 0:
                    first = k
                if pl_age[i, k] <= max_age:
                    dd = (pl_pos[i, k, 0] - qx) ** 2 + (pl_pos[i, k, 1] - qy) ** 2
                    if dd < best_d:
                        best, best_d = k, dd
            if best < 0:
                if team == 0:
                    continue  # a close player of unknown team and nothing to match
                best = first
            if best < 0:
                continue
            pl_pos[i, best, 0] = qx
            pl_pos[i, best, 1] = qy
            pl_age[i, best] = 0
            updated[best] = True


@njit(cache=True)
def dead_reckon(
    cycles,
    vel,
    body,
    neck,
    last_body,
    last_neck,
    player_decay,
    ball_decay,
    self_pos,
    self_head,
    own_vel,
    ball_pos,
    ball_vel,
    ball_age,
    pl_pos,
    pl_vel,
    pl_age,
    see_age,
):
    """Carry every agent's memory over ``cycles`` cycles without a see.

    Own head: + the change of the player's own body and neck (what its turn and turn_neck
    did); own velocity: the sense_body speed (``Quantize(|v|, 0.01)``) in the truncated
    direction relative to the head; own position: + velocity / decay (the stored velocity
    is after the decay). Ball and players: ``pos += vel``, ``vel *= decay`` per cycle.
    """
    n = body.shape[0]
    for i in range(n):
        self_head[i] = (
            self_head[i]
            + normalize_angle(body[i] - last_body[i])
            + (neck[i] - last_neck[i])
        )
        last_body[i] = body[i]
        last_neck[i] = neck[i]
        vx, vy = vel[1 + i, 0], vel[1 + i, 1]
        speed = np.rint(math.sqrt(vx * vx + vy * vy) / 0.01) * 0.01
        rel = np.trunc(
            normalize_angle(math.atan2(vy, vx) - body[i] - neck[i]) * RAD2DEG
        )
        a = self_head[i] + rel * DEG2RAD
        own_vel[i, 0] = speed * math.cos(a)
        own_vel[i, 1] = speed * math.sin(a)
        self_pos[i, 0] += own_vel[i, 0] / player_decay
        self_pos[i, 1] += own_vel[i, 1] / player_decay
        see_age[i] += cycles
        ball_age[i] += cycles
        for _ in range(cycles):
            ball_pos[i, 0] += ball_vel[i, 0]
            ball_pos[i, 1] += ball_vel[i, 1]
            ball_vel[i, 0] *= ball_decay
            ball_vel[i, 1] *= ball_decay
        for j in range(n):
            pl_age[i, j] += cycles
            for _ in range(cycles):
                pl_pos[i, j, 0] += pl_vel[i, j, 0]
                pl_pos[i, j, 1] += pl_vel[i, j, 1]
                pl_vel[i, j, 0] *= player_decay
                pl_vel[i, j, 1] *= player_decay


@njit(cache=True)
def _clip(x, lo, hi):
    return min(max(x, lo), hi)


@njit(cache=True)
def vector(
    out,
    side,
    slot_of,
    neck,
    stamina,
    effort,
    goalie,
    view,
    see_age,
    localised,
    own_vel,
    self_pos,
    self_head,
    ball_pos,
    ball_vel,
    ball_age,
    ball_dist,
    pl_pos,
    pl_vel,
    pl_body,
    pl_age,
    max_age,
    consts,
    mode_l,
    mode_r,
    mode_offset,
    score_l,
    score_r,
    episode_time,
    match_time,
):
    """Every agent's ``"see"`` observation row (layout: soccer_env.obs_see).

    consts: half length, half width, player speed max, ball speed max, relative scale,
    stamina max, kickable area, lim pos, lim vel, lim rel, lim score, lim match.
    """
    n = side.shape[0]
    sx, sy, pv, bv, rs, smax, ka = (
        consts[0],
        consts[1],
        consts[2],
        consts[3],
        consts[4],
        consts[5],
        consts[6],
    )
    lp, lv, lr, ls, lm = consts[7], consts[8], consts[9], consts[10], consts[11]
    nb = 18  # ball block offset
    for i in range(n):
        for k in range(out.shape[1]):
            out[i, k] = 0.0
        sg = 1.0 if side[i] > 0 else -1.0
        turn = 0.0 if side[i] > 0 else PI
        x, y = sg * self_pos[i, 0], sg * self_pos[i, 1]
        head = self_head[i] + turn
        body = head - neck[i]
        out[i, 0] = _clip(x / sx, -lp, lp)
        out[i, 1] = _clip(y / sy, -lp, lp)
        out[i, 2] = math.cos(head)
        out[i, 3] = math.sin(head)
        out[i, 4] = math.cos(body)
        out[i, 5] = math.sin(body)
        out[i, 6] = np.trunc(neck[i] * RAD2DEG) / 90.0
        out[i, 7] = _clip(sg * own_vel[i, 0] / pv, -lv, lv)
        out[i, 8] = _clip(sg * own_vel[i, 1] / pv, -lv, lv)
        out[i, 9] = _clip(stamina[i] / smax, 0.0, 1.0)
        out[i, 10] = effort[i]
        out[i, 11 + view[i]] = 1.0
        out[i, 14] = min(see_age[i], 3) / 3.0
        out[i, 15] = 1.0 if goalie[i] else 0.0
        out[i, 16] = 1.0 if localised[i] else 0.0
        out[i, 17] = 1.0 if ball_dist[i] <= ka else 0.0
        if ball_age[i] <= max_age:
            bx, by = sg * ball_pos[i, 0], sg * ball_pos[i, 1]
            out[i, nb] = 1.0
            out[i, nb + 1] = 1.0 if ball_age[i] == 0 else 0.0
            out[i, nb + 2] = ball_age[i] / max_age
            out[i, nb + 3] = _clip(bx / sx, -lp, lp)
            out[i, nb + 4] = _clip(by / sy, -lp, lp)
            out[i, nb + 5] = _clip(sg * ball_vel[i, 0] / bv, -lv, lv)
            out[i, nb + 6] = _clip(sg * ball_vel[i, 1] / bv, -lv, lv)
            out[i, nb + 7] = _clip((bx - x) / rs, -lr, lr)
            out[i, nb + 8] = _clip((by - y) / rs, -lr, lr)
        for j in range(n):
            o = slot_of[i, j]
            if o < 0 or pl_age[i, j] > max_age:
                continue
            out[i, o] = 1.0
            out[i, o + 1] = 1.0 if pl_age[i, j] == 0 else 0.0
            out[i, o + 2] = pl_age[i, j] / max_age
            out[i, o + 3] = _clip(sg * pl_pos[i, j, 0] / sx, -lp, lp)
            out[i, o + 4] = _clip(sg * pl_pos[i, j, 1] / sy, -lp, lp)
            out[i, o + 5] = _clip(sg * pl_vel[i, j, 0] / pv, -lv, lv)
            out[i, o + 6] = _clip(sg * pl_vel[i, j, 1] / pv, -lv, lv)
            out[i, o + 7] = math.cos(pl_body[i, j] + turn)
            out[i, o + 8] = math.sin(pl_body[i, j] + turn)
        m = mode_l if side[i] > 0 else mode_r
        out[i, mode_offset + m] = 1.0
        k = out.shape[1] - 4
        us, them = (score_l, score_r) if side[i] > 0 else (score_r, score_l)
        out[i, k] = min(us / 10.0, ls)
        out[i, k + 1] = min(them / 10.0, ls)
        out[i, k + 2] = _clip(episode_time, 0.0, 1.0)
        out[i, k + 3] = _clip(match_time, 0.0, lm)


@njit(cache=True)
def sensor_commands(
    moment,
    width,
    neck,
    neck_c,
    turn_neck_done,
    view,
    counts,
    neck_col,
    view_col,
    limits,
):
    """Every player's ``turn_neck`` (moment 0: none) and ``change_view`` (width −1 or the
    current one: none), as ``Player::turn_neck`` / ``change_view`` do them.

    limits: min/max neck moment, min/max neck angle (degrees). Returns whether a player
    whose view changed has a focus direction to re-clamp (the caller does that).
    """
    lo_m, hi_m = limits[0], limits[1]
    lo_a, hi_a = limits[2] * DEG2RAD, limits[3] * DEG2RAD
    for i in range(moment.shape[0]):
        if moment[i] != 0.0 and not turn_neck_done[i]:
            m = min(max(moment[i], lo_m), hi_m) * DEG2RAD
            neck[i] = min(max(neck_c[i] + m, lo_a), hi_a)
            turn_neck_done[i] = True
            counts[i, neck_col] += 1
    changed = False
    for i in range(width.shape[0]):
        if width[i] >= 0 and width[i] != view[i]:
            view[i] = width[i]
            counts[i, view_col] += 1
            changed = True
    return changed


@njit(cache=True)
def after_step(
    arm_timer, point_duration, see_timer, view, intervals, due, kicked, kick_cmd
):
    """The sensor timers of one cycle: arm age, see timer (due when it reaches the view's
    interval), and the ``k`` marker of this cycle's kick commands."""
    for i in range(arm_timer.shape[0]):
        arm_timer[i] = min(arm_timer[i] + 1, point_duration)
        see_timer[i] += 1
        due[i] = see_timer[i] >= intervals[view[i]]
        if due[i]:
            see_timer[i] = 0
        kicked[i] = kick_cmd[i]
        kick_cmd[i] = False


@njit(cache=True)
def commands_to_senses(buf, neck_col, view_col, neck_lo, neck_hi, moment, width):
    """The sensor part of "commands" actions (already checked finite): the turn_neck
    moment of column ``neck_col`` ([-1, 1] → [neck_lo, neck_hi]) and the view of the
    largest score of columns ``view_col .. view_col + 3`` (keep, narrow, normal, wide)."""
    for i in range(buf.shape[0]):
        v = min(max(buf[i, neck_col], -1.0), 1.0)
        moment[i] = neck_lo + (v + 1.0) * 0.5 * (neck_hi - neck_lo)
        best = 0
        for c in range(1, 4):
            if buf[i, view_col + c] > buf[i, view_col + best]:
                best = c
        width[i] = best - 1
