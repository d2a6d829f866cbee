"""`eadfa_cli.stats`: the mean, std, Student-t CI and Wilson interval of every sweep table and report,
against values computed by hand and against scipy's t distribution."""

from __future__ import annotations

import math

import pytest

from eadfa_cli.stats import Z975, mean_ci95, summarise, t975, wilson_interval


def test_t975_matches_scipy_for_every_df_up_to_300():
    from scipy.stats import t

    # df <= 30 come from the table, above from the Cornish-Fisher expansion: both within 3e-8
    worst = max((abs(t975(df) - float(t.ppf(0.975, df))), df) for df in range(1, 301))
    assert worst[0] < 3e-8, worst
    assert t975(1) == pytest.approx(12.706204736, abs=1e-9) and t975(3) == pytest.approx(3.182446305, abs=1e-9)
    assert math.isnan(t975(0)) and math.isnan(t975(-1))


def test_mean_std_ci_of_a_small_sample_by_hand():
    # [1, 2, 3, 4]: mean 2.5; squared deviations 2.25 + 0.25 + 0.25 + 2.25 = 5, s = sqrt(5 / 3);
    # CI half-width = t975(3) * s / sqrt(4) = 3.1824463 * 1.2909944 / 2
    s = summarise([1.0, 2.0, 3.0, 4.0])
    assert s.n == 4 and s.mean == 2.5
    assert s.std == pytest.approx(1.2909944487, abs=1e-9)
    assert s.ci95 == pytest.approx(2.0542602568, abs=1e-9)
    assert mean_ci95([4.0, 3.0, 2.0, 1.0]) == pytest.approx((2.5, 2.0542602568), abs=1e-9)
    # [10, 12, 14, 16]: mean 13, s = sqrt((9 + 1 + 1 + 9) / 3) = 2.5819889, half-width 3.1824463 * s / 2
    s = summarise([10.0, 12.0, 14.0, 16.0])
    assert (s.mean, round(s.std, 7), round(s.ci95, 7)) == (13.0, 2.5819889, 4.1085205)


def test_one_value_has_zero_spread_and_none_has_no_summary():
    s = summarise([0.37])
    assert (s.n, s.mean, s.std, s.ci95) == (1, 0.37, 0.0, 0.0)
    assert summarise([]) is None and mean_ci95([]) == (None, None)


def test_wilson_interval_by_hand():
    # centre = (k + z²/2) / (n + z²), half-width = z * sqrt(k (n - k) / n + z²/4) / (n + z²), z = 1.959964:
    # k = 7, n = 10: centre = 8.9207294 / 13.8414588 = 0.6444934, half-width = 0.2477153
    lo, hi = wilson_interval(7, 10)
    assert lo == pytest.approx(0.396778147, abs=1e-6) and hi == pytest.approx(0.892208733, abs=1e-6)
    # k = 0: the interval is [0, z² / (n + z²)] = [0, 3.8414588 / 8.8414588]; k = n mirrors it
    assert wilson_interval(0, 5) == pytest.approx((0.0, 0.434482465), abs=1e-6)
    assert wilson_interval(5, 5) == pytest.approx((0.565517535, 1.0), abs=1e-6)
    assert Z975 ** 2 == pytest.approx(3.8414588, abs=1e-7)
    assert wilson_interval(0, 0) == (0.0, 0.0)


def test_t_tail_against_closed_forms():
    from eadfa_cli.stats import t_sf

    # df = 1 is the Cauchy distribution: P(T > t) = 1/2 - atan(t) / pi
    for t in (0.0, 0.5, 1.0, 3.0, -2.0):
        assert t_sf(t, 1) == pytest.approx(0.5 - math.atan(t) / math.pi, abs=1e-13)
    # df = 2: P(T > t) = 1/2 - t / (2 sqrt(t^2 + 2))
    for t in (0.0, 0.7, 2.0, 9.0, -1.3):
        assert t_sf(t, 2) == pytest.approx(0.5 - t / (2 * math.sqrt(t * t + 2)), abs=1e-13)
    assert t_sf(math.inf, 3) == 0.0 and t_sf(-math.inf, 3) == 1.0
    assert t_sf(1.959963984540054, math.inf) == pytest.approx(0.025, abs=1e-12)


def test_t_quantile_agrees_with_the_table_and_refuses_the_lower_half():
    from eadfa_cli.stats import t_quantile

    for df in range(1, 31):
        assert t_quantile(0.975, df) == pytest.approx(t975(df), abs=1e-9)
    # df = 2 inverts in closed form: t = (2p - 1) / sqrt(2 p (1 - p)) at p = 0.975
    assert t_quantile(0.975, 2) == pytest.approx(0.95 / math.sqrt(2 * 0.975 * 0.025), abs=1e-9)
    with pytest.raises(ValueError):
        t_quantile(0.2, 3)


def test_welch_by_hand():
    from eadfa_cli.stats import welch

    # a = [1, 2, 3], b = [4, 5, 6]: means 2 and 5, variances 1 and 1; se^2 = 1/3 + 1/3 = 2/3,
    # t = -3 / sqrt(2/3) = -3.6742346; df = (2/3)^2 / ((1/3)^2/2 + (1/3)^2/2) = 4. With
    # u = t^2 / (t^2 + 4), P(|T| > |t|) = 1 - sqrt(u) (1 + (1 - u) / 2) for df = 4: 0.0213116
    d = welch([1.0, 2.0, 3.0], [4.0, 5.0, 6.0])
    t = -3 / math.sqrt(2 / 3)
    u = t * t / (t * t + 4)
    assert (d.diff, d.n_a, d.n_b) == (-3.0, 3, 3) and d.df == pytest.approx(4.0, abs=1e-12)
    assert d.t == pytest.approx(t, abs=1e-12)
    assert d.p == pytest.approx(1 - math.sqrt(u) * (1 + (1 - u) / 2), abs=1e-12)
    assert d.p == pytest.approx(0.0213116411, abs=1e-9) and d.significant
    # the CI of the difference: t975(4) * sqrt(2/3) = 2.7764451 * 0.8164966
    assert d.ci95 == pytest.approx(2.7764451052 * math.sqrt(2 / 3), abs=1e-9)
    # unequal sizes and variances: a = [1, 3] (var 2), b = [2, 2, 2, 6] (var 4): se^2 = 1 + 1 = 2,
    # t = (2 - 3) / sqrt(2); df = 4 / (1/1 + 1/3) = 3
    d = welch([1.0, 3.0], [2.0, 2.0, 2.0, 6.0])
    assert d.diff == -1.0 and d.df == pytest.approx(3.0, abs=1e-12) and d.t == pytest.approx(-1 / math.sqrt(2))
    assert not d.significant and d.ci95 == pytest.approx(3.1824463053 * math.sqrt(2), abs=1e-9)


def test_welch_against_scipy_and_the_degenerate_cases():
    from scipy.stats import ttest_1samp, ttest_ind

    from eadfa_cli.stats import welch

    a, b = [1.2, 2.5, 3.1, 0.7, 2.2], [4.0, 5.0, 6.5, 2.0]
    d, ref = welch(a, b), ttest_ind(a, b, equal_var=False)
    assert d.t == pytest.approx(ref.statistic, abs=1e-12) and d.p == pytest.approx(ref.pvalue, abs=1e-10)
    assert d.df == pytest.approx(ref.df, abs=1e-10)
    # a mean against a bound: the bound is a sample of one exact value, the one-sample t-test
    d, ref = welch([1.0, 2.0, 3.0], [1.0]), ttest_1samp([1.0, 2.0, 3.0], 1.0)
    assert d.p == pytest.approx(ref.pvalue, abs=1e-10) and d.df == 2.0
    # no spread on either side: exact, distinguishable unless equal
    same, apart = welch([3.0, 3.0, 3.0], [3.0]), welch([2.0, 2.0], [3.0])
    assert (same.p, same.diff, same.significant) == (1.0, 0.0, False)
    assert (apart.p, apart.diff, apart.significant) == (0.0, -1.0, True)
    assert welch([], [1.0]) is None
