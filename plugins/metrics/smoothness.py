"""Smoothness: rates of the commanded speeds (acceleration, jerk), the geometry of the driven
polyline (curvature, roughness, cusps) and turning (irregularity, oscillation). Formulas:
``eadfa_cli.metrics.smoothness``."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict

from eadfa_cli.metrics import smoothness as sm
from eadfa_cli.plugin_api import Metric, MetricInfo, RunData, param
from eadfa_cli.registry import register

from .references import ARENA, BENCH_MR, GUZZI, OURS


class SmoothnessParams(BaseModel):
    model_config = ConfigDict(extra="forbid")
    min_segment: float = param(1e-6, "positions closer than this to the previous one add no vertex", "m", gt=0)
    cusp_angle_deg: float = param(90.0, "a turn between two driven segments sharper than this is a cusp", "deg",
                                  gt=0, lt=180)
    oscillation_threshold: float = param(0.05, "turn rates at or below this count as straight driving", "rad/s",
                                         ge=0)


@register("metric", "smoothness")
class Smoothness(Metric):
    summary = "jerk, acceleration, curvature, roughness, path irregularity, cusps, oscillations"
    Params = SmoothnessParams
    requires = ("dt", "x", "y", "theta", "v", "w", "final_pose")
    outputs = (
        MetricInfo("accel_mean", "m/s^2", "mean |dv/dt| between consecutive steps", ARENA),
        MetricInfo("accel_max", "m/s^2", "largest |dv/dt| between consecutive steps", ARENA),
        MetricInfo("jerk_mean", "m/s^3", "mean |d2v/dt2| over consecutive steps", ARENA),
        MetricInfo("jerk_max", "m/s^3", "largest |d2v/dt2| over consecutive steps", ARENA),
        MetricInfo("angular_accel_mean", "rad/s^2", "mean |dw/dt| between consecutive steps", ARENA),
        MetricInfo("angular_accel_max", "rad/s^2", "largest |dw/dt| between consecutive steps", ARENA),
        MetricInfo("angular_jerk_mean", "rad/s^3", "mean |d2w/dt2| over consecutive steps", ARENA),
        MetricInfo("angular_jerk_max", "rad/s^3", "largest |d2w/dt2| over consecutive steps", ARENA),
        MetricInfo("curvature_mean", "1/m", "mean Menger curvature of three consecutive driven positions",
                   f"{ARENA}; {BENCH_MR}"),
        MetricInfo("curvature_integral", "rad", "sum of Menger curvature x the path length each vertex stands for",
                   f"{ARENA}; {BENCH_MR}"),
        MetricInfo("roughness", "", "mean 2A/|ac|^2 of three consecutive driven positions a, b, c", ARENA),
        MetricInfo("path_irregularity", "rad/m", "total |heading change| (turns in place included) / driven length",
                   GUZZI),
        MetricInfo("cusps", "count", "turns sharper than cusp_angle_deg between driven segments (reversals)",
                   BENCH_MR),
        MetricInfo("oscillations", "count", "sign changes of w among steps turning faster than the threshold", OURS),
    )

    def compute(self, run: RunData) -> dict[str, float | int | None]:
        p = self.params
        acc = sm.rate(run.v, run.dt)
        ang_acc = sm.rate(run.w, run.dt)
        out = {}
        for prefix, first in (("accel", acc), ("jerk", sm.rate(acc, run.dt)), ("angular_accel", ang_acc),
                              ("angular_jerk", sm.rate(ang_acc, run.dt))):
            out[f"{prefix}_mean"], out[f"{prefix}_max"] = sm.mean_max_abs(first)
        pts = sm.distinct(run.positions, p.min_segment)
        kappa, ds = sm.menger_curvature(pts)
        rough = sm.roughness(pts)
        turned = float(abs(sm.turning(run.headings)).sum())
        out.update(curvature_mean=float(kappa.mean()) if len(kappa) else None,
                   curvature_integral=float((kappa * ds).sum()),
                   roughness=float(rough.mean()) if len(rough) else None,
                   path_irregularity=turned / run.length if run.length > 0 else None,
                   cusps=sm.cusps(pts, p.cusp_angle_deg),
                   oscillations=sm.oscillations(run.w, p.oscillation_threshold))
        return out
