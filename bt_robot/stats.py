"""Means with 95 % intervals over seeds: the one way the project reports a learning figure.

A mean over ``n`` seeds is given with Student's t interval (``mean ± t(0.975, n-1) * sd / sqrt(n)``,
scipy's t quantile); a statistic that is no mean (a ratio of crossing points, say) gets a
percentile bootstrap interval over seeds (``bootstrap``; ``paired_bootstrap`` where two settings
are paired by seed).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Interval:
    """A figure and its interval (``low``, ``high``) over ``n`` seeds."""

    mean: float
    low: float
    high: float
    n: int

    @property
    def half(self) -> float:
        """Half the interval's width: the ``± x`` of a mean."""
        return (self.high - self.low) / 2

    def excludes(self, value: float) -> bool:
        """Whether ``value`` lies outside the interval."""
        return not self.low <= value <= self.high

    def fmt(self, nd: int = 3) -> str:
        """``mean ± half`` with ``nd`` decimals (``–`` for no seed)."""
        if self.n == 0 or math.isnan(self.mean):
            return "–"
        if self.n == 1 or math.isnan(self.half):
            return f"{self.mean:.{nd}f} (1 seed)"
        return f"{self.mean:.{nd}f} ± {self.half:.{nd}f}"


def mean_ci(values: Sequence[float], level: float = 0.95) -> Interval:
    """The mean of ``values`` (NaNs left out) with its Student's t interval."""
    from scipy import stats

    v = np.asarray([x for x in values if x is not None and not math.isnan(x)], dtype=float)
    n = len(v)
    if n == 0:
        return Interval(float("nan"), float("nan"), float("nan"), 0)
    m = float(v.mean())
    if n == 1:
        return Interval(m, float("nan"), float("nan"), 1)
    half = float(stats.t.ppf(0.5 + level / 2, n - 1) * v.std(ddof=1) / math.sqrt(n))
    return Interval(m, m - half, m + half, n)


def bootstrap(groups: Sequence[Sequence], statistic: Callable[..., float], reps: int = 2000,
              level: float = 0.95, seed: int = 0) -> Interval:
    """``statistic(*groups)`` with a percentile interval: each group (e.g. one rule's runs, one
    per seed) resampled with replacement ``reps`` times. Infinite or NaN resamples count (an
    interval that reaches infinity says the target was missed in that many resamples)."""
    rng = np.random.default_rng(seed)
    point = float(statistic(*groups))
    draws = []
    for _ in range(reps):
        picked = [[g[i] for i in rng.integers(0, len(g), len(g))] for g in groups]
        draws.append(float(statistic(*picked)))
    d = np.asarray(draws, dtype=float)
    d = np.where(np.isnan(d), np.inf, d)
    lo, hi = np.quantile(d, [0.5 - level / 2, 0.5 + level / 2], method="nearest")  # inf-safe
    return Interval(point, float(lo), float(hi), min(len(g) for g in groups))


def paired_bootstrap(samples: Sequence[Sequence[float]], statistic: Callable[..., float], reps: int = 2000,
                     level: float = 0.95, seed: int = 0) -> Interval:
    """``statistic(*samples)`` with a percentile interval from scipy's paired bootstrap
    (``scipy.stats.bootstrap(paired=True)``): the samples are per seed, and each resample draws
    the same seeds for all of them. Infinite values count (a seed that never reached a target);
    a resample whose statistic is NaN counts as infinite, and so does an interval end scipy
    could only give as NaN (between infinite resamples)."""
    from scipy import stats

    arrays = [np.asarray(s, dtype=float) for s in samples]
    n = min(len(a) for a in arrays)
    point = float(statistic(*arrays))
    if n < 2:
        return Interval(point, float("nan"), float("nan"), n)

    def stat(*xs) -> float:
        v = float(statistic(*xs))
        return math.inf if math.isnan(v) else v

    with np.errstate(invalid="ignore"):
        res = stats.bootstrap(tuple(arrays), stat, paired=True, vectorized=False, n_resamples=reps,
                              confidence_level=level, method="percentile", random_state=seed)
    lo, hi = (math.inf if math.isnan(x) else float(x) for x in (res.confidence_interval.low, res.confidence_interval.high))
    return Interval(point, lo, hi, n)
