"""Confidence intervals and paired comparisons of controllers flown on the same seeds.

Every controller of a sweep meets the same fires and start poses (seed ``s``
is the same world for all), so two controllers are compared on their per-seed
differences, not on two separate intervals: the fire-to-fire spread, which
dominates each controller's own interval, cancels in the difference.

- :func:`paired`: the mean per-seed difference ``a - b`` with a 95 %
  percentile bootstrap interval (10,000 resamples of the seeds, a fixed
  random stream, so the same data give the same interval) and the two-sided
  Wilcoxon signed-rank p-value (``scipy.stats.wilcoxon``, zero differences
  dropped).
- :func:`paired_ratio`: ``mean(a) / mean(b)`` with the same bootstrap, the
  seeds resampled jointly (for "keeps 90 % of its observed cells at 35 %
  error": the same seeds at both error rates).
- :func:`dominates`: the one definition of "dominates" (docs/claims.md).

A difference is *significant* when its 95 % interval excludes zero.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

BOOTSTRAP_RESAMPLES = 10_000
BOOTSTRAP_SEED = 20190610  # fixed: the same seeds' data always give the same interval
LEVEL = 0.95


def t_critical(n: np.ndarray) -> np.ndarray:
    """Two-sided 95 % Student-t quantile for n samples (n - 1 degrees of freedom); NaN for n < 2."""
    from scipy.stats import t

    n = np.asarray(n, dtype=float)
    out = np.full(n.shape, np.nan)
    ok = n > 1
    out[ok] = t.ppf(0.975, n[ok] - 1)
    return out


@dataclass(frozen=True)
class Paired:
    """A paired estimate over ``n`` seeds: ``estimate`` with its 95 % bootstrap interval ``[lo, hi]``."""

    n: int
    estimate: float
    lo: float
    hi: float
    p: float = float("nan")  # Wilcoxon signed-rank, two-sided (differences only)

    @property
    def significant(self) -> bool:
        """The interval excludes zero (for a difference)."""
        return bool(self.lo > 0 or self.hi < 0)

    def negated(self) -> Paired:
        """The same estimate of the opposite difference (b minus a): sign and interval flipped."""
        return Paired(self.n, -self.estimate, -self.hi, -self.lo, self.p)

    def text(self, digits: int = 0) -> str:
        return f"{self.estimate:+.{digits}f} [{self.lo:+.{digits}f}, {self.hi:+.{digits}f}]"


def _aligned(a, b) -> tuple[np.ndarray, np.ndarray]:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape != b.shape or a.ndim != 1:
        raise ValueError(f"paired samples must be 1-D and of one length, got {a.shape} and {b.shape}")
    if not (np.isfinite(a).all() and np.isfinite(b).all()):
        raise ValueError("paired samples must be finite (a NaN metric cannot be paired)")
    return a, b


def _resample_index(n: int) -> np.ndarray:
    """``(BOOTSTRAP_RESAMPLES, n)`` seed indices, the same for every comparison of ``n`` seeds."""
    return np.random.default_rng(BOOTSTRAP_SEED).integers(0, n, size=(BOOTSTRAP_RESAMPLES, n))


def _interval(values: np.ndarray) -> tuple[float, float]:
    q = (1.0 - LEVEL) / 2.0
    lo, hi = np.quantile(values, [q, 1.0 - q])
    return float(lo), float(hi)


def paired(a, b) -> Paired:
    """``mean(a - b)`` over seeds, its bootstrap 95 % interval and the Wilcoxon signed-rank p-value.

    Args:
        a, b: ``(n,)`` one metric of two controllers, element ``i`` on the same seed for both.
    """
    from scipy.stats import wilcoxon

    a, b = _aligned(a, b)
    d = a - b
    n = len(d)
    if n == 0:
        return Paired(0, float("nan"), float("nan"), float("nan"))
    lo, hi = _interval(d[_resample_index(n)].mean(axis=1))
    p = float(wilcoxon(d).pvalue) if np.any(d != 0) else 1.0
    return Paired(n, float(d.mean()), lo, hi, p)


def paired_ratio(a, b) -> Paired:
    """``mean(a) / mean(b)`` with a bootstrap 95 % interval, seeds resampled jointly for ``a`` and ``b``."""
    a, b = _aligned(a, b)
    n = len(a)
    if n == 0 or b.sum() == 0:
        return Paired(n, float("nan"), float("nan"), float("nan"))
    idx = _resample_index(n)
    den = b[idx].sum(axis=1)
    ratios = np.where(den > 0, a[idx].sum(axis=1) / np.where(den > 0, den, 1.0), np.nan)
    lo, hi = _interval(ratios[np.isfinite(ratios)])
    return Paired(n, float(a.sum() / b.sum()), lo, hi)


@dataclass(frozen=True)
class Dominance:
    """One DQN point against one baseline point, on one panel's metric."""

    flown: Paired  # DQN - baseline, fire cells flown over (lower is better)
    metric: Paired  # DQN - baseline on the panel's metric, signed so that > 0 is better for the DQN
    on_means: bool  # flown-over mean no higher and the metric's mean better
    significant: bool  # on_means, and the metric's difference significant

    @property
    def verdict(self) -> str:
        return "dominates (significant)" if self.significant else "dominates (means)" if self.on_means else "no"


def dominates(dqn_flown, base_flown, dqn_metric, base_metric, higher_is_better: bool) -> Dominance:
    """The definition of "a DQN point dominates a baseline point on a panel", on the same seeds.

    On means: the DQN flies over no more fire cells than the baseline (mean per-seed difference <= 0) and
    is better on the panel's metric (more fire cells observed; lower map or wind error). Significant: in
    addition, the paired 95 % interval of the metric's difference excludes zero. (Flying over *fewer* cells
    is not required to be significant: "no worse" is the condition, and a baseline that never flies over
    the fire can only be matched.)
    """
    flown = paired(dqn_flown, base_flown)
    raw = paired(dqn_metric, base_metric)
    metric = raw if higher_is_better else raw.negated()
    on_means = bool(flown.estimate <= 0 and metric.estimate > 0)
    return Dominance(flown, metric, on_means, bool(on_means and metric.lo > 0))
