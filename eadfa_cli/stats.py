"""Sample statistics shared by the sweep tables and the report.

A mean is given with its sample standard deviation (n - 1 in the denominator) and the half-width
of its two-sided 95 % Student-t confidence interval; a rate k / n with its 95 % Wilson score
interval, which stays inside [0, 1] and is not degenerate at k = 0 or k = n, where the normal
approximation's interval has zero width. A single value has std and half-width 0.0 (not nan), so
a one-run cell prints as ``x ± 0.00``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

# the standard normal's 0.975 quantile
Z975 = 1.959963984540054

# Student-t 0.975 quantiles for df = 1..30, to double precision. Above 30 the Cornish-Fisher
# expansion in 1/df of t975 is within 3e-8 of the exact quantile. A table instead of
# scipy.stats because importing scipy.stats costs ~0.6 s in every sweep and report.
_T975 = (
    12.706204736174694, 4.302652729749462, 3.1824463052837078, 2.7764451051977934, 2.5705818356363146,
    2.4469118511449786, 2.364624251592784, 2.306004135204166, 2.262157162798205, 2.228138851986274,
    2.200985160091639, 2.1788128296672284, 2.1603686564627913, 2.144786687917804, 2.131449545559776,
    2.1199052992212546, 2.1098155778333156, 2.1009220402410382, 2.0930240544083087, 2.085963447265864,
    2.0796138447276795, 2.0738730679040254, 2.0686576104190486, 2.0638985616280245, 2.0595385527532972,
    2.0555294386428735, 2.0518305164802846, 2.0484071417952454, 2.045229642132703, 2.0422724563012378,
)


def t975(df: int) -> float:
    """The Student-t distribution's 0.975 quantile for ``df`` degrees of freedom (nan for df < 1):
    the factor of a two-sided 95 % confidence interval."""
    if df < 1:
        return math.nan
    if df <= len(_T975):
        return _T975[df - 1]
    z = Z975
    return (z + (z ** 3 + z) / (4 * df) + (5 * z ** 5 + 16 * z ** 3 + 3 * z) / (96 * df ** 2)
            + (3 * z ** 7 + 19 * z ** 5 + 17 * z ** 3 - 15 * z) / (384 * df ** 3)
            + (79 * z ** 9 + 776 * z ** 7 + 1482 * z ** 5 - 1920 * z ** 3 - 945 * z) / (92160 * df ** 4))


@dataclass(frozen=True)
class Summary:
    """Mean, sample standard deviation and 95 % CI half-width of ``n`` values."""

    n: int
    mean: float
    std: float
    ci95: float


def summarise(values: Sequence[float]) -> Summary | None:
    """The sample's summary, or None for no values."""
    n = len(values)
    if n == 0:
        return None
    mean = sum(values) / n
    if n == 1:
        return Summary(1, mean, 0.0, 0.0)
    std = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1))
    return Summary(n, mean, std, t975(n - 1) * std / math.sqrt(n))


def mean_ci95(values: Sequence[float]) -> tuple[float | None, float | None]:
    """(mean, 95 % CI half-width), (None, None) for no values."""
    s = summarise(values)
    return (None, None) if s is None else (s.mean, s.ci95)


def wilson_interval(successes: int, n: int) -> tuple[float, float]:
    """The 95 % Wilson score interval (low, high) of the rate successes / n; (0, 0) for n = 0."""
    if n == 0:
        return 0.0, 0.0
    z = Z975
    p = successes / n
    den = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return max(0.0, centre - half), min(1.0, centre + half)
