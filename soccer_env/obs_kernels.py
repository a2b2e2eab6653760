"""numba kernels of the environment layer: observations, action decoding, possession.

One call per step each, looping over agents; written as plain loops so that they also run
(slowly, with the same results) without numba. Frames: arrays come in the server's global
frame; ``side[i]`` is +1 (left) or −1 (right) and a team frame is the global frame
multiplied by it ((x, y) → (−x, −y) for the right team, body angle + π).
"""

from __future__ import annotations

import math

import numpy as np

from soccer_env.kernels import njit


@njit(cache=True)
def _clip(v, lo, hi):
    return min(max(v, lo), hi)


@njit(cache=True)
def _atan2_flat(y, x, out):
    for i in range(out.shape[0]):
        out[i] = math.atan2(y[i], x[i])


def atan2(y: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``np.arctan2(y, x)`` elementwise, in the inputs' float type, by the compiled
    ``math.atan2`` (libm's ``atan2f`` for float32), the function the action-map team's
    compiled world builder uses on the same numbers: numpy's own ``arctan2`` runs a SIMD
    version on some CPUs (AVX-512) whose last bits differ, and decoded observations must
    give the same angles as the batched decoding on every machine."""
    dtype = np.result_type(y, x, np.float32)
    yb, xb = np.broadcast_arrays(np.asarray(y, dtype), np.asarray(x, dtype))
    out = np.empty(yb.shape, dtype)
    flat = out.reshape(-1)  # a view: ``out`` is new and contiguous
    _atan2_flat(
        np.ascontiguousarray(yb).reshape(-1), np.ascontiguousarray(xb).reshape(-1), flat
    )
    return out


@njit(cache=True)
def kickable(pos, area2, holder, out):
    """``out[i]`` = the ball is in player i's kickable area; returns the nearest such
    player (the goalie holding the ball, if one does), or −1."""
    n = out.shape[0]
    best, best_d = -1, 1.0e300
    for i in range(n):
        dx = pos[0, 0] - pos[1 + i, 0]
        dy = pos[0, 1] - pos[1 + i, 1]
        d = dx * dx + dy * dy
        out[i] = d <= area2[i]
        if out[i] and d < best_d:
            best, best_d = i, d
    if holder >= 0:
        return holder
    return best


@njit(cache=True)
def full_obs(
    out,
    pos,
    vel,
    body,
    stamina,
    goalie,
    tackle_cycles,
    foul_cycles,
    kick,
    side,
    mate_idx,
    opp_idx,
    holder,
    mode_l,
    mode_r,
    mode_off,
    score_l,
    score_r,
    t_episode,
    t_match,
    consts,
    cos_b,
    sin_b,
):
    """The "full" observation of every agent (layout: ``soccer_env.observations``).

    ``mate_idx[i]`` / ``opp_idx[i]`` list the player indices shown in agent i's teammate
    and opponent slots (−1: an empty slot); ``mode_l`` / ``mode_r`` are the one-hot
    positions of the play mode in the left and the right team's own frame. ``consts``:
    the scales sx, sy (positions), pv, bv (player and ball velocities), rel (relative
    position), stamina_max and the limits pos, vel, rel, score, match. ``cos_b``,
    ``sin_b``: scratch of at least n_agents floats (the batched caller's, reused).
    """
    sx, sy, pv, bv, rel, stamina_max = (
        consts[0],
        consts[1],
        consts[2],
        consts[3],
        consts[4],
        consts[5],
    )
    lim_pos, lim_vel, lim_rel = consts[6], consts[7], consts[8]
    lim_score, lim_match = consts[9], consts[10]
    n = out.shape[0]
    out[:, :] = 0.0
    for i in range(n):
        cos_b[i] = math.cos(body[i])
        sin_b[i] = math.sin(body[i])
    for i in range(n):
        s = float(side[i])
        row = out[i]
        px, py = pos[1 + i, 0], pos[1 + i, 1]
        c, sn = cos_b[i], sin_b[i]
        # self
        row[0] = _clip(s * px / sx, -lim_pos, lim_pos)
        row[1] = _clip(s * py / sy, -lim_pos, lim_pos)
        row[2] = _clip(s * vel[1 + i, 0] / pv, -lim_vel, lim_vel)
        row[3] = _clip(s * vel[1 + i, 1] / pv, -lim_vel, lim_vel)
        row[4] = s * c
        row[5] = s * sn
        row[6] = _clip(stamina[i] / stamina_max, 0.0, 1.0)
        row[7] = 1.0 if goalie[i] else 0.0
        row[8] = 1.0 if kick[i] else 0.0
        row[9] = 1.0 if tackle_cycles[i] > 0 or foul_cycles[i] > 0 else 0.0
        # ball
        bx, by = pos[0, 0], pos[0, 1]
        row[10] = _clip(s * bx / sx, -lim_pos, lim_pos)
        row[11] = _clip(s * by / sy, -lim_pos, lim_pos)
        row[12] = _clip(s * vel[0, 0] / bv, -lim_vel, lim_vel)
        row[13] = _clip(s * vel[0, 1] / bv, -lim_vel, lim_vel)
        row[14] = _clip(s * (bx - px) / rel, -lim_rel, lim_rel)
        row[15] = _clip(s * (by - py) / rel, -lim_rel, lim_rel)
        if holder >= 0:
            if side[holder] == side[i]:
                row[16] = 1.0
            else:
                row[17] = 1.0
        # teammates, then opponents: present, x, y, vx, vy, cos, sin, stamina, goalie
        k = 18
        for slots in (mate_idx, opp_idx):
            for m in range(slots.shape[1]):
                j = slots[i, m]
                if j >= 0:
                    row[k] = 1.0
                    row[k + 1] = _clip(s * pos[1 + j, 0] / sx, -lim_pos, lim_pos)
                    row[k + 2] = _clip(s * pos[1 + j, 1] / sy, -lim_pos, lim_pos)
                    row[k + 3] = _clip(s * vel[1 + j, 0] / pv, -lim_vel, lim_vel)
                    row[k + 4] = _clip(s * vel[1 + j, 1] / pv, -lim_vel, lim_vel)
                    row[k + 5] = s * cos_b[j]
                    row[k + 6] = s * sin_b[j]
                    row[k + 7] = _clip(stamina[j] / stamina_max, 0.0, 1.0)
                    row[k + 8] = 1.0 if goalie[j] else 0.0
                k += 9
        # play mode (one-hot, team frame), then the match block
        if s > 0.0:
            row[mode_off + mode_l] = 1.0
            us, them = score_l, score_r
        else:
            row[mode_off + mode_r] = 1.0
            us, them = score_r, score_l
        k = out.shape[1] - 4
        row[k] = min(us / 10.0, lim_score)
        row[k + 1] = min(them / 10.0, lim_score)
        row[k + 2] = _clip(t_episode, 0.0, 1.0)
        row[k + 3] = _clip(t_match, 0.0, lim_match)


@njit(cache=True)
def commands_to_sim(buf, goalie, lo, hi, n_select, kind_map, kind, a0, a1):
    """The "commands" Box actions of every player → ``Simulator.act`` arrays.

    ``buf[i, :n_select]`` are the command scores (the largest picks the command; ties go
    to the first), ``buf[i, n_select + k]`` argument k in [−1, 1] (clipped), mapped
    affinely onto ``[lo[k], hi[k]]``. Argument k per command: dash 0 (power), 1
    (direction); turn 2; kick 3 (power), 4 (direction); tackle 5; catch 6. A catch by a
    field player is a no-op. Returns the first row with a NaN or infinity (−1: none);
    nothing is written then.
    """
    n = buf.shape[0]
    for i in range(n):
        for c in range(buf.shape[1]):
            if not math.isfinite(buf[i, c]):
                return i
    for i in range(n):
        best = 0
        for c in range(1, n_select):
            if buf[i, c] > buf[i, best]:
                best = c
        k = kind_map[best]
        x0, x1 = 0.0, 0.0
        if best == 1:  # dash
            x0 = _arg(buf[i, n_select + 0], lo[0], hi[0])
            x1 = _arg(buf[i, n_select + 1], lo[1], hi[1])
        elif best == 2:  # turn
            x0 = _arg(buf[i, n_select + 2], lo[2], hi[2])
        elif best == 3:  # kick
            x0 = _arg(buf[i, n_select + 3], lo[3], hi[3])
            x1 = _arg(buf[i, n_select + 4], lo[4], hi[4])
        elif best == 4:  # tackle
            x0 = _arg(buf[i, n_select + 5], lo[5], hi[5])
        elif best == 5:  # catch
            if goalie[i]:
                x0 = _arg(buf[i, n_select + 6], lo[6], hi[6])
            else:
                k = kind_map[0]
        kind[i] = k
        a0[i] = x0
        a1[i] = x1
    return -1


@njit(cache=True)
def _arg(v, lo, hi):
    v = min(max(v, -1.0), 1.0)
    return lo + (v + 1.0) * 0.5 * (hi - lo)


@njit(cache=True)
def table_to_sim(buf, goalie, t_kind, t_a0, t_a1, catch_kind, noop_kind, kind, a0, a1):
    """Discrete actions (indices into a command table) → ``Simulator.act`` arrays."""
    for i in range(buf.shape[0]):
        j = buf[i]
        k = t_kind[j]
        if k == catch_kind and not goalie[i]:
            k = noop_kind
        kind[i] = k
        a0[i] = t_a0[j]
        a1[i] = t_a1[j]


__all__ = ["commands_to_sim", "full_obs", "kickable", "table_to_sim"]
