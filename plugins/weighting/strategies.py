"""beta = beta0 * (1 + k * rho) when rho > rho_th, else beta0 (SPEC §4.4, our reading).

The paper compares a fixed weight with three adaptive strategies of rising magnitude and adopts
strategy 2; its formulas are lost. The k of each strategy (0.75 / 1.5 / 3.0) is a default in the
useful range of SPEC §4.4 ([0.5, 3], rising). On `paper-corridor` (2 m corridor, 30 jittered runs)
k does not separate the strategies' speeds: beta scales every candidate alike, and in a straight
corridor the endpoint gap does not depend on the candidate's speed, so beta changes the clearance
kept to a moving square (min gap 0.19 m fixed -> 0.44 m adaptive-2/3), not the speed (all
0.400-0.403 m/s). The k are therefore not calibrated on speed (maps/README.md, paper-corridor).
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
    Params = _adaptive_params(0.75)


@register("weighting", "adaptive-2")
class Adaptive2(_Adaptive):
    summary = "strategy 2 (the paper's choice): a moderate rise"
    Params = _adaptive_params(1.5)


@register("weighting", "adaptive-3")
class Adaptive3(_Adaptive):
    summary = "strategy 3: a strong rise"
    Params = _adaptive_params(3.0)
