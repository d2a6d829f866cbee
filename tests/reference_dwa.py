"""Plain-Python twin of ``eadfa_cli.kernels.rollout.dwa_rollouts``, written for clarity.

Brute force: every circle of every pose is measured against every blocked square, the map border
and every dynamic square; no pruning, no caps except the final saturation.
Conventions (window sampling, pose numbering, update order) are those of the kernel's module
docstring; this file restates them in the most literal form.
"""

from __future__ import annotations

import math

TOL = 1e-9


def window_axis(cur, lim_lo, lim_hi, acc, dt, step, max_samples=0):
    """lo, lo+step, ... (integer multiples), then hi itself unless already within TOL (the last
    sample is then replaced by hi); values within TOL of zero become exactly zero. A step that
    would give more than ``max_samples`` (> 1) samples widens to (hi - lo) / (max_samples - 1)."""
    lo = max(lim_lo, cur - acc * dt)
    hi = min(lim_hi, cur + acc * dt)
    if lo > hi:  # the state lies outside the limits: the one reachable value nearest them
        return [cur - acc * dt if cur - acc * dt > lim_hi else cur + acc * dt]
    if max_samples > 1 and step > 0 and (hi - lo) / step + 1 > max_samples + TOL:
        step = (hi - lo) / (max_samples - 1)
    values = [lo]
    i = 1
    while step > 0 and lo + i * step <= hi + TOL:
        values.append(lo + i * step)
        i += 1
    if hi - values[-1] > TOL:
        values.append(hi)
    else:
        values[-1] = hi
    return [0.0 if abs(s) <= TOL else s for s in values]  # an exact straight candidate


def point_box(px, py, x0, y0, x1, y1):
    dx = max(x0 - px, 0.0, px - x1)
    dy = max(y0 - py, 0.0, py - y1)
    return math.hypot(dx, dy)


def static_clearance(occ, res, ox, oy, px, py):
    rows, cols = len(occ), len(occ[0])
    best = max(0.0, min(px - ox, ox + cols * res - px, py - oy, oy + rows * res - py))
    for r in range(rows):
        for c in range(cols):
            if occ[r][c]:
                best = min(best, point_box(px, py, ox + c * res, oy + r * res,
                                           ox + (c + 1) * res, oy + (r + 1) * res))
    return best


def dynamic_clearance(obstacles, mode, px, py, t):
    """obstacles: list of (x, y, vx, vy, half side[, disc]) at time 0; a disc's half side is its
    radius, its distance the centre distance minus the radius (0 inside)."""
    best = math.inf
    if mode == 0:
        return best
    for cx, cy, vx, vy, h, *disc in obstacles:
        if mode == 2:
            cx, cy = cx + vx * t, cy + vy * t
        if disc and disc[0]:
            best = min(best, max(0.0, math.hypot(px - cx, py - cy) - h))
        else:
            best = min(best, point_box(px, py, cx - h, cy - h, cx + h, cy + h))
    return best


def field_clearance(field, res, ox, oy, px, py):
    """The clearance field's lower bound at (px, py): over the four cell centres around the point,
    the best of (the centre's exact clearance - its distance to the point), at least 0; 0 off the
    map."""
    rows, cols = len(field), len(field[0])
    if not (ox <= px < ox + cols * res and oy <= py < oy + rows * res):
        return 0.0
    c0, r0 = math.floor((px - ox) / res - 0.5), math.floor((py - oy) / res - 0.5)
    bounds = [field[r][c] - math.hypot(px - (ox + (c + 0.5) * res), py - (oy + (r + 0.5) * res))
              for r in (r0, r0 + 1) for c in (c0, c0 + 1) if 0 <= r < rows and 0 <= c < cols]
    return max([0.0, *bounds])


def rollouts(occ, res, ox, oy, state, limits, dt, predict_time, circles, gap_cap, obstacles, mode, field=None):
    """state = (x, y, theta, v_c, w_c); limits = dict(v_min, v_max, w_max, a_v, a_w, v_res, w_res);
    circles = [(x, y, r), ...] in the robot frame; with ``field`` (the clearance field, as a list
    of rows) static clearances are its lower bound instead of the exact distance.

    Returns a list of dicts, one per candidate (v outer, w inner), with the kernel's outputs and
    the poses 0..n under "traj".
    """
    x0, y0, th0, v_c, w_c = state
    vs = window_axis(v_c, limits["v_min"], limits["v_max"], limits["a_v"], dt, limits["v_res"],
                     limits.get("v_samples", 0))
    ws = window_axis(w_c, -limits["w_max"], limits["w_max"], limits["a_w"], dt, limits["w_res"],
                     limits.get("w_samples", 0))
    n = max(1, int(math.floor(predict_time / dt + 0.5)))
    max_turn = limits.get("max_turn", 0.0)
    out = []
    for v in vs:
        for w in ws:
            x, y, th = x0, y0, th0
            traj = [(x, y, th)]
            static, dynamic, combined = [], [], []  # per pose: the least gap over the circles
            # a rollout that would turn more than max_turn stops at the pose where it has
            n_w = n
            if max_turn > 0 and abs(w) * dt * n > max_turn * (1 + 1e-12):
                n_w = max(1, math.floor(max_turn / (abs(w) * dt) * (1 + 1e-12)))
            for j in range(1, n_w + 1):
                x += v * dt * math.cos(th)  # x and y move along the old heading
                y += v * dt * math.sin(th)
                th += w * dt
                traj.append((x, y, th))
                gs = gd = math.inf
                for cx, cy, r in circles:
                    px = x + cx * math.cos(th) - cy * math.sin(th)
                    py = y + cx * math.sin(th) + cy * math.cos(th)
                    cap = r + gap_cap
                    if field is None:
                        s = min(static_clearance(occ, res, ox, oy, px, py), cap)
                    else:
                        s = min(field_clearance(field, res, ox, oy, px, py), cap)
                    d = min(dynamic_clearance(obstacles, mode, px, py, j * dt), cap)
                    gs, gd = min(gs, s - r), min(gd, d - r)
                static.append(gs)
                dynamic.append(gd)
                combined.append(min(gs, gd))
            contacts = [j for j, g in enumerate(combined, start=1) if g <= 0]
            out.append(dict(
                v=v, w=w, end=(x, y, th),
                end_gap=combined[-1],
                min_gap=min(combined),
                static_gap=min(static),
                dynamic_gap=min(dynamic),
                first_contact=contacts[0] if contacts else -1,
                traj=traj + [traj[-1]] * (n - n_w),  # a stopped rollout stays at its last pose
            ))
    return out
