"""The safety weight (SPEC §4.4, our reading): beta = beta0 * (1 + k * rho) when rho > rho_th,
else beta0. ``fixed`` is k = 0; the paper's three strategies rise in magnitude and it adopts
strategy 2. Its formulas are lost; the gains 1.5 / 2.0 / 3.0 are calibrated on paper-corridor-b
(table5-gain-scan) and judged on paper-corridor (docs/variation-and-calibration.md).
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
        return np.full(np.shape(rho), beta0, dtype=np.float64) if isinstance(rho, np.ndarray) else float(beta0)


def _adaptive_params(k_default: float) -> type[BaseModel]:
    class AdaptiveParams(BaseModel):
        model_config = ConfigDict(extra="forbid")
        k: float = param(k_default, "gain on the occupancy: beta = beta0 * (1 + k * rho)", "", ge=0)
        rho_th: float = param(0.0, "occupancy above which the weight adapts", "fraction", ge=0, le=1)

    return AdaptiveParams


class _Adaptive(Weighting):
    def beta(self, beta0: float, rho):
        k, th = self.params.k, self.params.rho_th
        if isinstance(rho, np.ndarray):
            return np.where(rho > th, beta0 * (1.0 + k * rho), beta0)
        return beta0 * (1.0 + k * rho) if rho > th else float(beta0)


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
