"""beta = beta0 * (1 + k * rho) when rho > rho_th, else beta0 (SPEC §4.4, our reading).

The paper compares a fixed weight with three adaptive strategies of rising magnitude and adopts
strategy 2; its formulas are lost. The gains k of the three strategies, 1.5 / 2.0 / 3.0, are
calibrated on `paper-corridor` (30 jittered runs per value, `configs/sweeps/table5-gain-scan.toml`):
- With SPEC's reading of rho (one value per step, at the end of the chosen trajectory) no k
  moves the speed: 0.3997 m/s at k = 0, 0.395-0.4025 for every k up to 30. beta then scales
  every candidate alike, and in a straight corridor the endpoint gap does not depend on the
  candidate's speed; k changes only the clearance kept (min gap 0.28 m at k = 0 -> 0.58 at 30).
- With the per-candidate reading (`rho_mode = "per-candidate"`) the speed falls with k:
  0.3997 (k 0), 0.4023 (0.75), 0.4015 (1), 0.3967 (1.5), 0.3821 (2), 0.3779 (2.25), 0.3742 (2.5),
  0.3655 (3, 29/30 reached), 0.261 (10, 4/30), 0.222 (30, 0/30: it strays into the Target
  room's corners).
  1.5 / 2.0 / 3.0 are the three rising gains in SPEC's useful range [0.5, 3] that give the
  paper's order fixed > 1 > 2 > 3 with strategy 2 still reaching in every run.
"""

from __future__ import annotations

import numpy as np
from pydantic import BaseModel, ConfigDict

from eadfa_cli.plugin_api import Weighting, param
from eadfa_cli.registry import register


@register("weighting", "fixed")
class Fixed(Weighting):
    summary = "beta = beta0 always (k = 0)"

    def beta(self, beta0: float, rho):
        return beta0 * np.ones_like(rho, dtype=np.float64) if np.ndim(rho) else beta0


def _adaptive_params(k_default: float) -> type[BaseModel]:
    class AdaptiveParams(BaseModel):
        model_config = ConfigDict(extra="forbid")
        k: float = param(k_default, "gain on the occupancy: beta = beta0 * (1 + k * rho)", "", ge=0)
        rho_th: float = param(0.0, "occupancy above which the weight adapts", "fraction", ge=0, le=1)

    return AdaptiveParams


class _Adaptive(Weighting):
    def beta(self, beta0: float, rho):
        k, th = self.params.k, self.params.rho_th
        rho = np.asarray(rho, dtype=np.float64)
        out = np.where(rho > th, beta0 * (1.0 + k * rho), beta0)
        return float(out) if out.ndim == 0 else out


@register("weighting", "adaptive-1")
class Adaptive1(_Adaptive):
    summary = "strategy 1: a gentle rise of the safety weight with the occupancy"
    Params = _adaptive_params(1.5)


@register("weighting", "adaptive-2")
class Adaptive2(_Adaptive):
    summary = "strategy 2 (the paper's choice): a moderate rise"
    Params = _adaptive_params(2.0)


@register("weighting", "adaptive-3")
class Adaptive3(_Adaptive):
    summary = "strategy 3: a strong rise"
    Params = _adaptive_params(3.0)
