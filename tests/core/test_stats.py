"""devdraw.stats against independent routes: the t CDF by numerical integration of the density,
textbook quantiles, Welch's test by hand, Wilson's interval by its closed form."""

from __future__ import annotations

import math

import numpy as np
import pytest
from devdraw import ConfigError
from devdraw.stats import mean_interval, t_cdf, t_quantile, welch_test, wilson_interval


def _t_cdf_by_integration(t: float, df: float) -> float:
    """P(T ≤ t) as 1/2 + ∫_0^t density (Simpson's rule, 20,001 points)."""
    c = math.exp(math.lgamma((df + 1) / 2) - math.lgamma(df / 2)) / math.sqrt(df * math.pi)
    x = np.linspace(0.0, abs(t), 20_001)
    f = c * (1 + x * x / df) ** (-(df + 1) / 2)
    h = x[1] - x[0]
    area = h / 3 * (f[0] + f[-1] + 4 * f[1:-1:2].sum() + 2 * f[2:-1:2].sum())
    return 0.5 + math.copysign(area, t)


@pytest.mark.parametrize("df", [1.0, 2.5, 7.0, 30.0])
@pytest.mark.parametrize("t", [-3.1, -0.4, 0.0, 1.2, 4.0])
def test_t_cdf_matches_the_integrated_density(t: float, df: float) -> None:
    assert t_cdf(t, df) == pytest.approx(_t_cdf_by_integration(t, df), abs=1e-9)


@pytest.mark.parametrize(
    ("df", "want"), [(1, 12.706204736), (5, 2.570581836), (10, 2.228138852), (math.inf, 1.959963985)]
)
def test_t_quantiles_are_the_textbook_values(df: float, want: float) -> None:
    assert t_quantile(0.975, df) == pytest.approx(want, abs=1e-8)
    assert t_quantile(0.025, df) == pytest.approx(-want, abs=1e-8)


def test_mean_interval_by_hand_and_nan_left_out() -> None:
    m = mean_interval([1.0, 2.0, 3.0, 4.0, 5.0, float("nan")])
    assert (m.mean, m.n) == (3.0, 5)
    assert m.sd == pytest.approx(math.sqrt(2.5))
    half = 2.776445105 * math.sqrt(2.5) / math.sqrt(5)  # t_{0.975, 4}
    assert (m.low, m.high) == pytest.approx((3 - half, 3 + half), abs=1e-8)
    one = mean_interval([2.0])
    assert one.n == 1 and one.mean == 2.0 and math.isnan(one.low)
    assert mean_interval([]).n == 0


def test_welch_test_by_hand() -> None:
    a, b = [1.0, 2.0, 3.0, 4.0, 5.0], [2.0, 4.0, 6.0, 8.0, 10.0]
    w = welch_test(a, b)
    va, vb = 2.5 / 5, 10.0 / 5
    assert w.t == pytest.approx(-3.0 / math.sqrt(va + vb))
    assert w.df == pytest.approx((va + vb) ** 2 / (va**2 / 4 + vb**2 / 4))
    assert w.p == pytest.approx(2 * _t_cdf_by_integration(w.t, w.df), abs=1e-9)
    assert 0.10 < w.p < 0.12
    assert welch_test(b, a).p == pytest.approx(w.p) and welch_test(b, a).t == pytest.approx(-w.t)
    # Far apart samples: tiny p; equal constant samples: p = 1; too few values: NaN.
    assert welch_test([0.0, 0.1, 0.2], [5.0, 5.1, 5.3]).p < 1e-3
    assert welch_test([1.0, 1.0], [1.0, 1.0]).p == 1.0
    assert math.isnan(welch_test([1.0], [1.0, 2.0]).p)


def test_wilson_interval_closed_form() -> None:
    lo, hi = wilson_interval(16, 20)
    z = 1.959963985
    p, n = 0.8, 20
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    assert (lo, hi) == pytest.approx((centre - half, centre + half), abs=1e-8)
    assert 0.58 < lo < 0.59 and 0.91 < hi < 0.93  # the 58–92 % the paper-2 issue quotes
    assert wilson_interval(0, 10)[0] == 0.0 and wilson_interval(10, 10)[1] == 1.0
    # exactly 0 and 1 at the ends, whatever n (centre - half missed 0 by 7e-18 at 0 of 50)
    assert all(wilson_interval(0, n)[0] == 0.0 and wilson_interval(n, n)[1] == 1.0 for n in range(1, 501))


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: t_quantile(1.0, 3), "a quantile needs 0 < p < 1, got 1.0"),
        (lambda: t_cdf(0.0, 0.0), "degrees of freedom must be positive, got 0.0"),
        (lambda: wilson_interval(3, 2), r"successes \(3\) cannot exceed n \(2\)"),
        (lambda: mean_interval([1.0, float("inf")]), "values holds an infinite value"),
        (lambda: mean_interval([1.0], level=1.5), r"level must lie in \(0, 1\), got 1.5"),
    ],
)
def test_bad_inputs_are_config_errors(call, message) -> None:
    with pytest.raises(ConfigError, match=message):
        call()


# --- the cluster bootstrap ----------------------------------------------------------------------


def test_cluster_bootstrap_of_singletons_is_the_ordinary_bootstrap_near_wilson() -> None:
    from devdraw.stats import cluster_bootstrap_interval, wilson_interval

    rng = np.random.default_rng(0)
    trials = (rng.random(400) < 0.7).astype(int)
    lo, hi = cluster_bootstrap_interval(trials, np.ones_like(trials))
    wlo, whi = wilson_interval(int(trials.sum()), trials.size)
    assert lo < trials.mean() < hi
    assert lo == pytest.approx(wlo, abs=0.015) and hi == pytest.approx(whi, abs=0.015)


def test_replicated_clusters_count_once() -> None:
    """Ten demonstrations, each recorded five times with one outcome: the interval is that of ten
    trials, not of fifty (the effective n is the number of clusters)."""
    from devdraw.stats import cluster_bootstrap_interval

    outcome = np.array([1, 1, 1, 1, 1, 1, 0, 0, 0, 1])
    lo5, hi5 = cluster_bootstrap_interval(5 * outcome, np.full(10, 5))
    lo1, hi1 = cluster_bootstrap_interval(outcome, np.ones(10, dtype=int))
    assert (lo5, hi5) == pytest.approx((lo1, hi1), abs=1e-12)  # the same resampled proportions
    naive = cluster_bootstrap_interval(np.repeat(outcome, 5), np.ones(50, dtype=int))
    assert hi5 - lo5 > 1.8 * (naive[1] - naive[0])  # replicas counted as trials: an interval too narrow


def test_cluster_bootstrap_covers_the_truth_at_its_level() -> None:
    """Correlated clusters (a cluster-level success probability drawn per cluster): the 95 %
    interval covers the population proportion in about 95 % of simulated studies."""
    from devdraw.stats import cluster_bootstrap_interval

    rng = np.random.default_rng(1)
    hits = 0
    studies = 200
    for s in range(studies):
        p = rng.beta(2.0, 1.0, size=30)  # population mean 2/3
        n = np.full(30, 4)
        k = rng.binomial(n, p)
        lo, hi = cluster_bootstrap_interval(k, n, n_resamples=2000, seed=s)
        hits += lo <= 2 / 3 <= hi
    assert 0.88 <= hits / studies <= 0.99


def test_cluster_bootstrap_checks_its_input() -> None:
    from devdraw.stats import cluster_bootstrap_interval

    assert all(np.isnan(cluster_bootstrap_interval([], [])))
    assert cluster_bootstrap_interval([3], [4]) == (0.75, 0.75)
    with pytest.raises(ConfigError, match="exceed"):
        cluster_bootstrap_interval([5], [4])
    with pytest.raises(ConfigError, match="one per cluster"):
        cluster_bootstrap_interval([1, 2], [4])
    with pytest.raises(ConfigError, match="level"):
        cluster_bootstrap_interval([1], [4], level=1.5)
