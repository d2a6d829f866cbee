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


# ---------------------------------------------------------------------------------------------
# Student-t tail probabilities and Welch's t-test


def _incomplete_beta(a: float, b: float, x: float) -> float:
    """The regularised incomplete beta function I_x(a, b), by its continued fraction (modified
    Lentz), on the side of x where the fraction converges fast (I_x(a, b) = 1 - I_{1-x}(b, a))."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    if x > (a + 1.0) / (a + b + 2.0):
        return 1.0 - _incomplete_beta(b, a, 1.0 - x)
    log_front = a * math.log(x) + b * math.log1p(-x) - (math.lgamma(a) + math.lgamma(b) - math.lgamma(a + b))
    tiny = 1e-300
    c, d = 1.0, 1.0 - (a + b) * x / (a + 1.0)
    d = 1.0 / (d if abs(d) > tiny else tiny)
    frac = d
    for m in range(1, 1000):
        # the even term m (b - m) x / ((a + 2m - 1)(a + 2m)), then the odd one
        for num in (m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m)),
                    -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1))):
            d = 1.0 + num * d
            d = 1.0 / (d if abs(d) > tiny else tiny)
            c = 1.0 + num / c
            c = c if abs(c) > tiny else tiny
            frac *= c * d
        if abs(c * d - 1.0) < 1e-15:
            break
    return math.exp(log_front) * frac / a


def t_sf(t: float, df: float) -> float:
    """P(T > t) for Student's t with ``df`` (> 0, not necessarily whole) degrees of freedom."""
    if math.isinf(t):
        return 0.0 if t > 0 else 1.0
    if math.isinf(df):
        return 0.5 * math.erfc(t / math.sqrt(2.0))
    tail = 0.5 * _incomplete_beta(0.5 * df, 0.5, df / (df + t * t))
    return tail if t >= 0 else 1.0 - tail


def t_quantile(q: float, df: float) -> float:
    """The ``q`` quantile (0.5 <= q < 1) of Student's t with ``df`` degrees of freedom, by
    bisection on :func:`t_sf` (whole df up to 30 at q = 0.975 agree with :func:`t975`)."""
    if not 0.5 <= q < 1.0:
        raise ValueError(f"t_quantile takes 0.5 <= q < 1, got {q}")
    tail = 1.0 - q
    lo, hi = 0.0, 1.0
    while t_sf(hi, df) > tail:
        lo, hi = hi, 2.0 * hi
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if t_sf(mid, df) > tail:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-12 * max(1.0, hi):
            break
    return 0.5 * (lo + hi)


ALPHA = 0.05  # the significance level of every "indistinguishable" verdict


@dataclass(frozen=True)
class Difference:
    """Welch's two-sample t-test of mean(a) - mean(b): the difference, its 95 % CI half-width,
    t, the Welch-Satterthwaite degrees of freedom and the two-sided p-value."""

    diff: float
    ci95: float
    t: float
    df: float
    p: float
    n_a: int
    n_b: int

    @property
    def significant(self) -> bool:
        """The difference is not zero at ALPHA (two-sided): its 95 % CI excludes 0."""
        return self.p < ALPHA


def welch(a: Sequence[float], b: Sequence[float]) -> Difference | None:
    """Welch's t-test of mean(a) vs mean(b) (None when a sample is empty).

    A sample of one value has variance 0: it is taken as exact (a deterministic cell, or a bound
    to test a mean against). When both variances are 0 the difference is exact: p = 1 if it is
    0, else p = 0."""
    sa, sb = summarise(a), summarise(b)
    if sa is None or sb is None:
        return None
    va, vb = sa.std ** 2 / sa.n, sb.std ** 2 / sb.n  # the squared standard errors of the means
    diff = sa.mean - sb.mean
    se2 = va + vb
    if se2 == 0.0:
        return Difference(diff, 0.0, 0.0 if diff == 0 else math.copysign(math.inf, diff), math.inf,
                          1.0 if diff == 0 else 0.0, sa.n, sb.n)
    df = se2 ** 2 / sum(v ** 2 / (n - 1) for v, n in ((va, sa.n), (vb, sb.n)) if v > 0)
    se = math.sqrt(se2)
    t = diff / se
    return Difference(diff, t_quantile(0.975, df) * se, t, df, min(1.0, 2.0 * t_sf(abs(t), df)), sa.n, sb.n)
