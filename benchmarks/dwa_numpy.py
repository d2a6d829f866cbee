"""Our vectorised-numpy reference for benchmark 3 (written for the benchmark, not a peer's code).

It computes what ``eadfa_cli.kernels.rollout.dwa_rollouts`` computes (same window sampling, same
pose update, same exact clearances to blocked cell squares, the map border and moving squares,
capped at ``cap``) with whole-array numpy operations: all candidates × all poses at once, one
broadcast distance array against the blocked squares that any pose can see and one against the
moving squares that can come near. It is the "best plain numpy" baseline, so it gets the same
pruning the kernel does (squares beyond ``reach`` are dropped before the broadcast).

Returns the kernel's tuple without trajectories:
``v, w, end, end_gap, min_gap, static_gap, dynamic_gap, first_contact``.
"""

from __future__ import annotations

import math

import numpy as np

TOL = 1e-9


def window_samples(cur, lim_lo, lim_hi, acc, dt, step):
    lo = max(lim_lo, cur - acc * dt)
    hi = min(lim_hi, cur + acc * dt)
    if lo > hi:
        return np.array([cur - acc * dt if cur - acc * dt > lim_hi else cur + acc * dt])
    count = int(math.floor((hi - lo + TOL) / step)) if step > 0 else 0
    out = lo + np.arange(count + 1) * step
    if hi - out[-1] > TOL:
        out = np.append(out, hi)
    else:
        out[-1] = hi
    out[np.abs(out) <= TOL] = 0.0
    return out


def blocked_squares(occ, res, ox, oy):
    """(M, 4) x0, y0, x1, y1 of every blocked cell; computed once per map (outside the timing)."""
    r, c = np.nonzero(occ)
    return np.stack([ox + c * res, oy + r * res, ox + (c + 1) * res, oy + (r + 1) * res], axis=1).astype(float)


def _box_d2(px, py, x0, y0, x1, y1):
    dx = np.maximum(np.maximum(x0 - px, px - x1), 0.0)
    dy = np.maximum(np.maximum(y0 - py, py - y1), 0.0)
    return dx * dx + dy * dy


def dwa_rollouts_numpy(squares, shape, res, ox, oy, x, y, theta, v_c, w_c, v_min, v_max, w_max, a_v, a_w,
                       v_res, w_res, dt, predict_time, radius, cap, dyn_x, dyn_y, dyn_vx, dyn_vy, dyn_h, dyn_mode):
    vs = window_samples(v_c, v_min, v_max, a_v, dt, v_res)
    ws = window_samples(w_c, -w_max, w_max, a_w, dt, w_res)
    n = max(1, int(math.floor(predict_time / dt + 0.5)))
    V = np.repeat(vs, ws.size)  # candidate i = iv*nw + iw
    W = np.tile(ws, vs.size)
    k = np.arange(n)
    th_k = theta + W[:, None] * dt * k[None, :]  # heading used by the update into pose k+1
    step = (V * dt)[:, None]
    px = x + np.cumsum(step * np.cos(th_k), axis=1)  # (nc, n): poses 1..n
    py = y + np.cumsum(step * np.sin(th_k), axis=1)
    th_end = theta + W * dt * n

    # static: border + the blocked squares any pose can meet below cap
    rows, cols = shape
    border = np.minimum(np.minimum(px - ox, ox + cols * res - px), np.minimum(py - oy, oy + rows * res - py))
    s = np.minimum(np.maximum(border, 0.0), cap)
    reach = float(np.abs(vs).max()) * dt * n * (1.0 + 1e-9) + cap + 1e-9
    sq = squares[_box_d2(x, y, squares[:, 0], squares[:, 1], squares[:, 2], squares[:, 3]) <= reach * reach]
    if sq.shape[0]:
        d2 = _box_d2(px[..., None], py[..., None], sq[:, 0], sq[:, 1], sq[:, 2], sq[:, 3]).min(axis=2)
        s = np.minimum(s, np.sqrt(d2))

    # dynamic squares, moved by velocity * t_j (mode 2) or standing (mode 1)
    d = np.full_like(s, cap)
    if dyn_mode != 0 and len(dyn_x):
        horizon = n * dt
        travel = np.hypot(dyn_vx, dyn_vy) * horizon if dyn_mode == 2 else np.zeros(len(dyn_x))
        d0 = np.sqrt(_box_d2(x, y, dyn_x - dyn_h, dyn_y - dyn_h, dyn_x + dyn_h, dyn_y + dyn_h))
        keep = d0 <= reach + travel * (1.0 + 1e-9) + 1e-9
        if keep.any():
            t = (k + 1.0) * dt if dyn_mode == 2 else np.zeros(n)
            cx = dyn_x[keep][None, :] + dyn_vx[keep][None, :] * t[:, None]  # (n, K)
            cy = dyn_y[keep][None, :] + dyn_vy[keep][None, :] * t[:, None]
            h = dyn_h[keep][None, :]
            d2 = _box_d2(px[..., None], py[..., None], (cx - h)[None], (cy - h)[None], (cx + h)[None],
                         (cy + h)[None]).min(axis=2)
            d = np.minimum(d, np.sqrt(d2))

    both = np.minimum(s, d)
    contact = both <= radius
    first = np.where(contact.any(axis=1), contact.argmax(axis=1) + 1, -1).astype(np.int64)
    s_min = s.min(axis=1)
    d_min = d.min(axis=1)
    end = np.stack([px[:, -1], py[:, -1], th_end], axis=1)
    return (V, W, end, both[:, -1] - radius, np.minimum(s_min, d_min) - radius, s_min - radius,
            d_min - radius, first)
