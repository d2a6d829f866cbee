"""Plain-Python twin of the DWA scorer (``eadfa_cli.kernels.scoring``), written from SPEC §4 for
clarity: one candidate at a time, no arrays, no shortcuts.

``tests/test_step.py`` compares the kernels with it to a stated tolerance (not bit for bit).
"""

from __future__ import annotations

import math


def wrap(a):
    """An angle in [-pi, pi)."""
    return (a + math.pi) % (2 * math.pi) - math.pi


def blocked(occ, c, r):
    return not (0 <= r < len(occ) and 0 <= c < len(occ[0])) or occ[r][c] != 0


def occupancy(occ, res, ox, oy, x, y, squares):
    """rho: blocked cells (outside the map, or overlapped by a moving square) among the 8
    neighbours of the cell holding (x, y), over 8."""
    c, r = math.floor((x - ox) / res), math.floor((y - oy) / res)
    count = 0
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            if (dr, dc) == (0, 0):
                continue
            cc, rr = c + dc, r + dr
            centre = (ox + (cc + 0.5) * res, oy + (rr + 0.5) * res)
            under_square = any(abs(s["x"] - centre[0]) < s["half"] + res / 2 and
                               abs(s["y"] - centre[1]) < s["half"] + res / 2 for s in squares)
            count += blocked(occ, cc, rr) or under_square
    return count / 8


def goal_cap(cfg, d_goal, err):
    """The goal-approach speed cap: stop within reach of the Target, and turn onto the goal on the
    arc tangent to the heading (radius d / (2 |sin err|); the tightest turn when it lies behind)."""
    s = abs(math.sin(err)) if abs(err) <= math.pi / 2 else 1.0
    cap = math.sqrt(2 * cfg["a_v"] * d_goal)
    return min(cap, cfg["w_max"] * d_goal / (2 * s)) if s > 0 else cap


def reason(cand, cfg, slowest, d_goal, goal_off_heading, goal_err):
    """Why the candidate is not admissible ("" when it is)."""
    brake_gap = cand["end_gap"] if cfg["safety_form"] == "endpoint" else cand["min_gap"]
    if cfg.get("oncoming_only") and cfg["safety_form"] != "endpoint" and cand["min_gap"] > 0:
        brake_gap = cand["static_gap"]  # only squares coming at the robot near it: brake for the walls
    if not cand["v"] ** 2 / (2 * cfg["a_v"]) < brake_gap:
        if cfg["safety_form"] != "endpoint" and cand["min_gap"] <= 0:
            return "contact along the rollout"
        return "cannot brake before the obstacle"
    if cfg["goal_speed_cap"] and cand["v"] > max(goal_cap(cfg, d_goal, goal_err), slowest) + 1e-12:
        return "above the goal-approach speed cap"
    if cfg["turn_limit"] is not None and goal_off_heading > cfg["turn_limit"] \
            and cand["v"] > max(cfg["turn_speed"], slowest) + 1e-12:
        return "local goal behind: turning slowly"
    if cfg.get("face_turn") is not None and not (cand["v"] <= slowest + 1e-12
                                                 and cand["w"] * math.copysign(1.0, goal_err) >= cfg["face_turn"]):
        return "near the Target: turning onto it in place"
    return ""


def raw_term(name, cand, cfg, goal, pose=(0.0, 0.0)):
    if name == "heading":
        bearing = math.atan2(goal[1] - cand["end_y"], goal[0] - cand["end_x"])
        return math.pi - abs(wrap(bearing - cand["end_theta"]))
    if name == "safety":
        dist = cand["min_gap"] if cfg["safety_form"] == "trajectory" else cand["end_gap"]
        return min(max(dist, 0.0), cfg["d_sat"])
    if name == "velocity":
        return cand["v"]
    if name == "progress":  # closer to the goal at the end than now, offset by the farthest reach
        return cfg["reach"] + math.dist(pose, goal) - math.dist((cand["end_x"], cand["end_y"]), goal)
    raise KeyError(name)


def least_bad(cands):
    """The fallback with predictive obstacles when nothing is admissible (or None: brake)."""
    if all(c["first_contact"] == 1 for c in cands):  # touching already: farthest clear at the end
        return min(range(len(cands)), key=lambda i: (-cands[i]["end_gap"], abs(cands[i]["w"]), i))
    if not any(c["dynamic_gap"] <= 0 for c in cands):
        return None

    def key(i):
        c = cands[i]
        contact = c["first_contact"] if c["first_contact"] >= 0 else math.inf
        return (-contact, -c["min_gap"], c["v"], abs(c["w"]), i)

    return min(range(len(cands)), key=key)


def step(cands, cfg, terms, weights, beta_of, state, goal, target, occ, res, ox, oy, squares, rho_point):
    """The scorer on ``cands`` (a list of dicts with the CANDIDATE fields).

    ``cfg``: safety_form, d_sat, a_v, a_w, w_max, dt, goal_speed_cap, turn_limit (rad or None),
    turn_speed, rho_per_candidate, least_bad, reach, face_limit (rad or None), face_radius, face_horizon (s),
    walls_only_oncoming; ``terms``: term names in order; ``weights``: name ->
    weight (the safety weight is replaced by ``beta_of(rho)``). Returns a dict of reasons, raw,
    rho, beta, norm, score (lists per candidate) and chosen, v, w.
    """
    x, y, theta, v_c, w_c = state
    d_goal = math.hypot(target[0] - x, target[1] - y)
    err = wrap(math.atan2(goal[1] - y, goal[0] - x) - theta)
    slowest = min(c["v"] for c in cands)
    if cfg.get("walls_only_oncoming"):
        near = [o for o in squares if math.hypot(x - o["x"], y - o["y"]) < cfg["reach"] + o["half"]]
        coming = [o for o in near if o["vx"] * (x - o["x"]) + o["vy"] * (y - o["y"]) > 0]
        cfg = {**cfg, "oncoming_only": bool(near) and len(coming) == len(near)}
    reasons = [reason(c, cfg, slowest, d_goal, abs(err), err) for c in cands]
    if cfg.get("face_limit") is not None and d_goal < cfg["face_radius"] and abs(err) > cfg["face_limit"]:
        # near the Target: stop and turn toward the local goal, if such a turn is admissible
        # ... at least fast enough to face it within the horizon, or as fast as the window turns
        sign = math.copysign(1.0, err)
        fastest = max([c["w"] * sign for c in cands if c["v"] <= slowest + 1e-12], default=0.0)  # the window's
        if fastest > 0:
            turning = {**cfg, "face_turn": min(abs(err) / cfg["face_horizon"], fastest) - 1e-12}
            faced = [reason(c, turning, slowest, d_goal, abs(err), err) for c in cands]
            if any(not why for why in faced):
                reasons = faced
    raw = {t: [raw_term(t, c, cfg, goal, (x, y)) for c in cands] for t in terms}
    if cfg["rho_per_candidate"]:
        rho = [occupancy(occ, res, ox, oy, c["end_x"], c["end_y"], squares) for c in cands]
    else:
        rho = [occupancy(occ, res, ox, oy, rho_point[0], rho_point[1], squares)] * len(cands)
    beta = [beta_of(r) for r in rho]
    norm = {}
    score = [0.0] * len(cands)
    for t in terms:
        total = sum(r for r, why in zip(raw[t], reasons) if not why)
        norm[t] = [r / total if total != 0 else 0.0 for r in raw[t]]
        for i in range(len(cands)):
            score[i] += (beta[i] if t == "safety" else weights[t]) * norm[t][i]
    admissible = [i for i, why in enumerate(reasons) if not why]
    chosen = None
    if admissible:
        chosen = max(admissible, key=lambda i: (score[i], -abs(cands[i]["w"]), cands[i]["v"], -i))
    elif cfg["least_bad"]:
        chosen = least_bad(cands)
    if chosen is None:
        v = max(0.0, v_c - cfg["a_v"] * cfg["dt"])
        w = math.copysign(max(0.0, abs(w_c) - cfg["a_w"] * cfg["dt"]), w_c)
        chosen = -1
    else:
        v, w = cands[chosen]["v"], cands[chosen]["w"]
    return dict(reasons=reasons, raw=raw, rho=rho, beta=beta, norm=norm, score=score, chosen=chosen, v=v, w=w)
