"""Benchmark: the cost of one control step on a fine map with a large robot, against the paper's.

Subject: the Jackal-class robot (``configs/robots/jackal.toml``: a 0.51 x 0.43 m rectangle, two
cover circles, 11 x 21 samples, 2 s horizon) crossing generated clutter fields at 0.05 m per cell
(``configs/scenarios/clutter.toml``, scene seeds 1000-1002). Reference, measured in the same run:
``paper-30x30-s2`` (1 m per cell) with the paper's robot (a 0.4 m disc, its own window of about
55 candidates, 3 s horizon) and its moving squares.

Method: each scenario is simulated once to record its states; then ``LocalPlanner.decide`` is
replayed over every recorded step (the same states, local goals, moving squares and occupancy
points the run saw), ``runs`` times, alternating subject and reference so that both see the same
machine load. The figure is CPU time per step (``time.process_time``), the median over the
repeats; the ratio is subject / reference. The table also shows the work per step: candidates
(median and maximum against the window's bound, ``v_samples * w_samples``), poses per rollout,
cover circles, and their product, the circle-poses whose clearance a step computes.

A second set of rows replays the same Jackal states with the paper robot's rollout count (5 speeds
x 11 turn rates, ``EQUAL_SAMPLES``; the robot file keeps its own): the same number of rollouts on
a map twenty times finer, so that ratio shows what the map's resolution and the footprint cost,
apart from how many rollouts the robot file asks for.
"""

from __future__ import annotations

import gc
import statistics
import time

from .common import Table

REFERENCE = ("paper-30x30-s2", [])
SUBJECTS = [("clutter", ["scene.seed=1000"]), ("clutter", ["scene.seed=1001"]), ("clutter", ["scene.seed=1002"])]
PLANNERS = ("ea-dfa+", "ea-dfa", "dwa")
TARGET = 2.0  # issue 13: a Jackal step costs at most 2x a paper step
EQUAL_SAMPLES = {"v_samples": 5, "w_samples": 11}  # the paper robot's window at paper-30x30-s2: 55


class _Replay:
    """One recorded run, ready to replay its control steps."""

    def __init__(self, name: str, sets: list[str], planner: str, replay: dict | None = None):
        import numpy as np

        from eadfa_cli.local_planner import LocalPlanner
        from eadfa_cli.render.run import recorded_obstacles, step_state
        from eadfa_cli.sim import simulate
        from eadfa_cli.world import load_world

        world = load_world(name, [f'planner="{planner}"', *sets], {}, seed=0)
        scn, grid = world.scenario, world.grid
        result = simulate(scn, grid)
        rec = {"steps": result.steps, "seed": result.seed}
        s = result.steps
        obs = recorded_obstacles(rec, scn)
        self.label = name + (f" {sets[0].split('=')[1]}" if sets else "")
        self.outcome = result.metrics.outcome
        lp = scn.local_planner.model_copy(update=replay) if replay else scn.local_planner
        if replay:
            self.label += f" at {lp.v_samples} x {lp.w_samples}"
        self.planner = LocalPlanner(lp, scn.robot, grid)
        self.states = [step_state(rec, k) for k in range(len(s))]
        self.dyn = [obs.states(float(t)) for t in s["t"]]
        self.goals = list(zip(s["goal_x"].tolist(), s["goal_y"].tolist()))
        self.rhos = list(zip(s["rho_x"].tolist(), s["rho_y"].tolist()))
        self.target = tuple(scn.goal)
        self.bound = lp.v_samples * lp.w_samples
        self.n_cand = np.asarray(s["n_cand"])
        if replay:  # the candidates of the replayed window, not of the recorded run's
            self.n_cand = np.asarray([len(self.planner.rollouts(st, d)[0]) for st, d in zip(self.states, self.dyn)])
        self.poses = max(1, round(lp.predict_time / lp.dt))
        self.circles = len(self.planner.circles)
        self.res = grid.res
        self.dynamic = len(scn.obstacles)

    def once(self) -> float:
        """CPU seconds per step, one pass over the recorded steps."""
        lp = self.planner
        t0 = time.process_time()
        for k in range(len(self.states)):
            lp.decide(self.states[k], self.goals[k], self.target, self.dyn[k], self.rhos[k])
        return (time.process_time() - t0) / len(self.states)

    def row(self, planner: str, per_step: float, ref: float | None) -> dict:
        import numpy as np

        med = float(np.median(self.n_cand))
        work = med * self.poses * self.circles
        return {"planner": planner, "scenario": self.label, "res": self.res, "outcome": self.outcome,
                "steps": len(self.states), "moving": self.dynamic, "cand": f"{med:.0f} / {int(self.n_cand.max())}",
                "bound": self.bound, "within": bool(self.n_cand.max() <= self.bound), "poses": self.poses,
                "circles": self.circles, "work": work, "us": per_step * 1e6, "ns_per": per_step * 1e9 / work,
                "ratio": None if ref is None else per_step / ref}


def run(quick: bool, out: dict) -> list[Table]:
    runs = 3 if quick else 7
    subjects = SUBJECTS[:1] if quick else SUBJECTS
    planners = PLANNERS[:1] if quick else PLANNERS
    cols = [("planner", "planner", "s"), ("scenario", "scenario", "s"), ("res", "m/cell", "f2s"),
            ("outcome", "outcome", "s"), ("steps", "steps", "d"), ("moving", "moving squares", "d"),
            ("cand", "candidates med / max", "s"), ("bound", "sample bound", "d"), ("poses", "poses", "d"),
            ("circles", "circles", "d"), ("work", "circle-poses / step", "f0"), ("us", "µs / step", "f1"),
            ("ns_per", "ns / circle-pose", "f1"), ("ratio", "× reference", "x")]
    table = Table(f"Control step cost (LocalPlanner.decide replayed, CPU time, median of {runs})", cols)
    ratios: dict[str, list[float]] = {}
    for planner in planners:
        ref = _Replay(*REFERENCE, planner)
        subs = [_Replay(name, sets, planner) for name, sets in subjects]
        subs += [_Replay(name, sets, planner, EQUAL_SAMPLES) for name, sets in subjects]
        for r in (ref, *subs):
            r.once()  # warm: compiled kernels, caches
        times: dict[int, list[float]] = {i: [] for i in range(len(subs) + 1)}
        gc.collect()
        gc.disable()
        try:
            for _ in range(runs):
                for i, r in enumerate((ref, *subs)):
                    times[i].append(r.once())
        finally:
            gc.enable()
        ref_s = statistics.median(times[0])
        table.rows.append(ref.row(planner, ref_s, None))
        for i, r in enumerate(subs, start=1):
            s = statistics.median(times[i])
            table.rows.append(r.row(planner, s, ref_s))
            key = "equal" if i > len(subjects) else "own"
            ratios.setdefault(key, {}).setdefault(planner, []).append(s / ref_s)
    for planner, rs in ratios["own"].items():
        table.notes.append(f"{planner}: a Jackal step on 0.05 m clutter costs {statistics.median(rs):.2f}× a "
                           f"paper-30x30-s2 step (median over {len(rs)} fields; target ≤ {TARGET:g}×)")
    n_eq = EQUAL_SAMPLES["v_samples"] * EQUAL_SAMPLES["w_samples"]
    for planner, rs in ratios["equal"].items():
        table.notes.append(f"{planner}: with the paper robot's {n_eq} rollouts, a Jackal step on 0.05 m clutter "
                           f"costs {statistics.median(rs):.2f}× a paper-30x30-s2 step (the same states replayed)")
    table.notes.append("candidates never exceed the sample bound when 'max' ≤ 'sample bound'; the paper robot's "
                       "window is bounded by its resolutions (v_res, w_res) before the counts")
    out["ratios"] = {p: statistics.median(r) for p, r in ratios["own"].items()}
    out["ratios_equal_samples"] = {p: statistics.median(r) for p, r in ratios["equal"].items()}
    return [table]
