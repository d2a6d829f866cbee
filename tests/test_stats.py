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
