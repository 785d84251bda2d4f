"""Small statistics both papers report: the mean with its Student-t 95 % interval
(:func:`mean_interval`), Welch's unequal-variance t-test (:func:`welch_test`), Wilson's interval
of a proportion (:func:`wilson_interval`), and the cluster bootstrap interval of a proportion
whose trials come in correlated clusters (:func:`cluster_bootstrap_interval`).

Written on numpy alone (no scipy): the Student t distribution's CDF through the regularized
incomplete beta function (continued fraction, Lentz's method), and its quantiles by bisection of
the CDF. NaN values are left out (and counted out of ``n``) everywhere.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from devdraw._checks import integer, number
from devdraw.codec import Codec
from devdraw.errors import ConfigError

__all__ = [
    "MeanInterval",
    "WelchTest",
    "mean_interval",
    "welch_test",
    "wilson_interval",
    "cluster_bootstrap_interval",
    "BOOTSTRAP_RESAMPLES",
    "t_cdf",
    "t_quantile",
]

BOOTSTRAP_RESAMPLES = 10_000
"""Resamples of :func:`cluster_bootstrap_interval` (fixed before any run it judges)."""


def _betacf(a: float, b: float, x: float) -> float:
    """The continued fraction of the regularized incomplete beta function (modified Lentz)."""
    tiny, eps = 1e-300, 1e-15
    qab, qap, qam = a + b, a + 1.0, a - 1.0
    c, d = 1.0, 1.0 - qab * x / qap
    d = 1.0 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 10_000):
        m2 = 2 * m
        aa = m * (b - m) * x / ((qam + m2) * (a + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > tiny else tiny)
        c = 1.0 + aa / c
        c = c if abs(c) > tiny else tiny
        h *= d * c
        aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > tiny else tiny)
        c = 1.0 + aa / c
        c = c if abs(c) > tiny else tiny
        delta = d * c
        h *= delta
        if abs(delta - 1.0) < eps:
            break
    return h


def _betainc(a: float, b: float, x: float) -> float:
    """I_x(a, b), the regularized incomplete beta function, for a, b > 0 and 0 ≤ x ≤ 1."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    ln_front = math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log1p(-x)
    if x < (a + 1.0) / (a + b + 2.0):
        return math.exp(ln_front) * _betacf(a, b, x) / a
    return 1.0 - math.exp(ln_front) * _betacf(b, a, 1.0 - x) / b


def t_cdf(t: float, df: float) -> float:
    """P(T ≤ t) for Student's t with ``df`` > 0 degrees of freedom (``df`` = inf: the normal)."""
    if not df > 0:
        raise ConfigError(f"degrees of freedom must be positive, got {df}")
    if math.isnan(t):
        return float("nan")
    if math.isinf(df):
        return 0.5 * math.erfc(-t / math.sqrt(2.0))
    tail = 0.5 * _betainc(0.5 * df, 0.5, df / (df + t * t))
    return 1.0 - tail if t > 0 else tail


def t_quantile(p: float, df: float) -> float:
    """The t with P(T ≤ t) = ``p`` (0 < p < 1), by bisection of :func:`t_cdf` to 1e-12."""
    if not 0.0 < p < 1.0:
        raise ConfigError(f"a quantile needs 0 < p < 1, got {p}")
    if p == 0.5:
        return 0.0
    lo, hi = -1.0, 1.0
    while t_cdf(lo, df) > p:
        lo *= 2.0
    while t_cdf(hi, df) < p:
        hi *= 2.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if t_cdf(mid, df) < p:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-12 * max(1.0, abs(mid)):
            break
    return 0.5 * (lo + hi)


def _finite(values: Sequence[float] | np.ndarray, name: str) -> np.ndarray:
    a = np.asarray(values, dtype=np.float64).reshape(-1)
    if np.isinf(a).any():
        raise ConfigError(f"{name} holds an infinite value")
    return a[np.isfinite(a)]


@dataclass(frozen=True)
class MeanInterval(Codec):
    """``mean`` and ``sd`` (ddof 1) of the ``n`` finite values, and the Student-t interval
    [``low``, ``high``] of the mean at ``level`` (NaN bounds when n < 2; all NaN when n = 0)."""

    mean: float
    sd: float
    n: int
    low: float
    high: float
    level: float = 0.95


def mean_interval(values: Sequence[float] | np.ndarray, *, level: float = 0.95) -> MeanInterval:
    """The mean of the finite ``values`` with its two-sided Student-t interval at ``level``."""
    level = number(level, "level")
    if not 0.0 < level < 1.0:
        raise ConfigError(f"level must lie in (0, 1), got {level}")
    a = _finite(values, "values")
    n = int(a.size)
    if n == 0:
        return MeanInterval(float("nan"), float("nan"), 0, float("nan"), float("nan"), level)
    mean = float(a.mean())
    if n == 1:
        return MeanInterval(mean, float("nan"), 1, float("nan"), float("nan"), level)
    sd = float(a.std(ddof=1))
    half = t_quantile(0.5 + level / 2.0, n - 1) * sd / math.sqrt(n)
    return MeanInterval(mean, sd, n, mean - half, mean + half, level)


@dataclass(frozen=True)
class WelchTest(Codec):
    """Welch's test of mean(a) = mean(b): ``difference`` mean(a) − mean(b), statistic ``t``,
    Welch–Satterthwaite ``df``, two-sided ``p``, and the sample sizes (NaN where undefined)."""

    difference: float
    t: float
    df: float
    p: float
    n_a: int
    n_b: int


def welch_test(a: Sequence[float] | np.ndarray, b: Sequence[float] | np.ndarray) -> WelchTest:
    """Welch's unequal-variance t-test on the finite values of ``a`` and ``b`` (each needs ≥ 2
    for a p value). Two samples without any spread give p = 1 when their means agree, 0 if not."""
    x, y = _finite(a, "a"), _finite(b, "b")
    nan = float("nan")
    diff = float(x.mean() - y.mean()) if x.size and y.size else nan
    if x.size < 2 or y.size < 2:
        return WelchTest(diff, nan, nan, nan, int(x.size), int(y.size))
    va, vb = float(x.var(ddof=1)) / x.size, float(y.var(ddof=1)) / y.size
    se2 = va + vb
    if se2 == 0.0:
        return WelchTest(diff, nan, nan, 1.0 if diff == 0.0 else 0.0, int(x.size), int(y.size))
    t = diff / math.sqrt(se2)
    df = se2 * se2 / (va * va / (x.size - 1) + vb * vb / (y.size - 1))
    p = 2.0 * t_cdf(-abs(t), df)
    return WelchTest(diff, t, df, min(1.0, p), int(x.size), int(y.size))


def wilson_interval(successes: int, n: int, *, level: float = 0.95) -> tuple[float, float]:
    """Wilson's score interval (low, high) of a proportion ``successes`` / ``n`` at ``level``
    ((NaN, NaN) when n = 0)."""
    n = integer(n, "n", low=0)
    k = integer(successes, "successes", low=0)
    if k > n:
        raise ConfigError(f"successes ({k}) cannot exceed n ({n})")
    if n == 0:
        return float("nan"), float("nan")
    z = t_quantile(0.5 + number(level, "level") / 2.0, math.inf)
    phat = k / n
    denom = 1.0 + z * z / n
    centre = (phat + z * z / (2 * n)) / denom
    half = z * math.sqrt(phat * (1 - phat) / n + z * z / (4 * n * n)) / denom
    # the bounds at k = 0 and k = n are exactly 0 and 1; centre ∓ half can miss them by a rounding
    low = 0.0 if k == 0 else max(0.0, centre - half)
    high = 1.0 if k == n else min(1.0, centre + half)
    return low, high


def cluster_bootstrap_interval(
    successes: Sequence[int],
    sizes: Sequence[int],
    *,
    level: float = 0.95,
    n_resamples: int = BOOTSTRAP_RESAMPLES,
    seed: int = 0,
) -> tuple[float, float]:
    """The percentile bootstrap interval (low, high) at ``level`` of a pooled proportion
    sum(successes) / sum(sizes) whose trials come in clusters (cluster i: ``successes[i]`` of
    ``sizes[i]`` trials), resampling whole clusters with replacement ``n_resamples`` times (seeded
    with ``seed``). Trials within a cluster may be correlated (recordings that replay one
    demonstration); the clusters must be independent, and their count is the effective n. With one
    trial per cluster it is the ordinary bootstrap of a proportion. (NaN, NaN) without trials; a
    single cluster gives its proportion at both ends (no spread can be estimated from one)."""
    k = np.asarray([integer(v, "successes", low=0) for v in successes], dtype=np.int64)
    n = np.asarray([integer(v, "sizes", low=1) for v in sizes], dtype=np.int64)
    if k.shape != n.shape:
        raise ConfigError(f"successes and sizes must be one per cluster, got {k.size} and {n.size}")
    if np.any(k > n):
        raise ConfigError("a cluster's successes cannot exceed its size")
    lv = number(level, "level")
    if not 0.0 < lv < 1.0:
        raise ConfigError(f"level must lie in (0, 1), got {level}")
    if n.size == 0:
        return float("nan"), float("nan")
    rng = np.random.default_rng(seed)
    pick = rng.integers(0, n.size, size=(integer(n_resamples, "n_resamples", low=1), n.size))
    p = k[pick].sum(axis=1) / n[pick].sum(axis=1)
    lo, hi = np.quantile(p, [(1.0 - lv) / 2.0, (1.0 + lv) / 2.0])
    return float(lo), float(hi)
