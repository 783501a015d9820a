"""Confidence intervals and paired comparisons of controllers flown on the same seeds.

Every controller of a sweep meets the same fires and start poses (seed ``s``
is the same world for all), so two controllers are compared on their per-seed
differences, not on two separate intervals: the fire-to-fire spread, which
dominates each controller's own interval, cancels in the difference.

- :func:`paired`: the mean per-seed difference ``a - b`` under three tests of
  "no difference", each two-sided: the percentile bootstrap (a 95 % interval
  from 10,000 resamples of the seeds, a fixed random stream, so the same data
  give the same interval, and its p-value), the paired t test (its 95 %
  interval and p-value) and the Wilcoxon signed-rank test (its p-value,
  ``scipy.stats.wilcoxon``, zero differences dropped).
- :func:`paired_ratio`: ``mean(a) / mean(b)`` with the same bootstrap, the
  seeds resampled jointly (for "keeps 90 % of its observed cells at 35 %
  error": the same seeds at both error rates).
- :func:`dominates`: the one definition of "dominates" (docs/claims.md).
- :func:`bonferroni` and :func:`holm`: adjusted p-values over a family of
  comparisons, for a claim made of many (``wfmon.analysis.claims``).

A single difference is *significant* when its 95 % bootstrap interval excludes
zero; a family's members are significant when their adjusted p-value is at most
:data:`ALPHA`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np

BOOTSTRAP_RESAMPLES = 10_000
BOOTSTRAP_SEED = 20190610  # fixed: the same seeds' data always give the same interval
LEVEL = 0.95
ALPHA = 1.0 - LEVEL  # a family-wise error rate of 5 %, the interval's level as a test
TESTS = ("t", "wilcoxon", "bootstrap")  # the paired tests of a difference, in the order they are reported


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
    """A paired estimate over ``n`` seeds: ``estimate`` with its 95 % bootstrap interval ``[lo, hi]``.

    For a difference (:func:`paired`) also the two-sided p-values of its three tests and the t interval;
    NaN for a ratio (:func:`paired_ratio`).
    """

    n: int
    estimate: float
    lo: float
    hi: float
    p: float = float("nan")  # Wilcoxon signed-rank, two-sided
    rank_side: float = float("nan")  # the sign of Wilcoxon's ranks: +1 where the positive ranks outweigh the negative
    p_t: float = float("nan")  # paired t test, two-sided
    p_bootstrap: float = float("nan")  # percentile bootstrap, two-sided (:func:`bootstrap_p`)
    t_lo: float = float("nan")  # the paired t test's 95 % interval
    t_hi: float = float("nan")

    @property
    def significant(self) -> bool:
        """The bootstrap interval excludes zero (for a difference): uncorrected, one comparison alone."""
        return bool(self.lo > 0 or self.hi < 0)

    def pvalue(self, test: str) -> float:
        """The two-sided p-value of ``test``, one of :data:`TESTS`."""
        return {"t": self.p_t, "wilcoxon": self.p, "bootstrap": self.p_bootstrap}[test]

    def favours(self, test: str) -> bool:
        """Whether ``test`` sees the difference on the side of the estimate: the t test and the bootstrap test
        the mean, so always; Wilcoxon's ranks can point the other way (most seeds worse, a few far better)."""
        return test != "wilcoxon" or self.rank_side * self.estimate > 0

    def negated(self) -> Paired:
        """The same estimate of the opposite difference (b minus a): sign and intervals flipped, p-values kept."""
        return Paired(self.n, -self.estimate, -self.hi, -self.lo, self.p, -self.rank_side, self.p_t,
                      self.p_bootstrap, -self.t_hi, -self.t_lo)

    def text(self, digits: int = 0) -> str:
        return f"{self.estimate:+.{digits}f} [{self.lo:+.{digits}f}, {self.hi:+.{digits}f}]"


def _aligned(a, b) -> tuple[np.ndarray, np.ndarray]:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape != b.shape or a.ndim != 1:
        raise ValueError(f"paired samples must be 1-D and of one length, got {a.shape} and {b.shape}")
    if not (np.isfinite(a).all() and np.isfinite(b).all()):
        raise ValueError("paired samples must be finite (a NaN metric cannot be paired)")
    return a, b


@cache
def _resample_index(n: int) -> np.ndarray:
    """``(BOOTSTRAP_RESAMPLES, n)`` seed indices, the same for every comparison of ``n`` seeds (read-only)."""
    index = np.random.default_rng(BOOTSTRAP_SEED).integers(0, n, size=(BOOTSTRAP_RESAMPLES, n))
    index.setflags(write=False)
    return index


def _interval(values: np.ndarray, level: float = LEVEL) -> tuple[float, float]:
    q = (1.0 - level) / 2.0
    lo, hi = np.quantile(values, [q, 1.0 - q])
    return float(lo), float(hi)


def bootstrap_p(resampled: np.ndarray) -> float:
    """Two-sided p-value of "the mean difference is zero" from its bootstrap means ``(B,)``.

    ``2 min(P(boot <= 0), P(boot >= 0))``, each share counted as ``(k + 1) / (B + 1)`` so that a finite
    resample never gives p = 0 (its floor is ``2 / (B + 1)``, 2e-4 at 10,000). It is the smallest level at
    which the percentile interval excludes zero, up to that count and the quantiles' interpolation.
    """
    tail = min(np.count_nonzero(resampled <= 0), np.count_nonzero(resampled >= 0))
    return float(min(1.0, 2.0 * (tail + 1) / (len(resampled) + 1)))


def t_test(d: np.ndarray) -> tuple[float, float, float]:
    """The paired t test of ``mean(d) = 0``: two-sided p-value and 95 % interval ``(p, lo, hi)``.

    ``t = mean / (sd / sqrt(n))`` on n - 1 degrees of freedom. Differences all equal have no spread: p is 1
    when they are zero and 0 otherwise, the interval that one value. NaN for fewer than 2 seeds.
    """
    from scipy.stats import t

    n = len(d)
    if n < 2:
        return float("nan"), float("nan"), float("nan")
    mean, se = float(d.mean()), float(d.std(ddof=1) / np.sqrt(n))
    if se == 0:
        return (1.0 if mean == 0 else 0.0), mean, mean
    half = float(t_critical(np.array(n))) * se
    return float(2.0 * t.sf(abs(mean / se), n - 1)), mean - half, mean + half


def paired(a, b) -> Paired:
    """``mean(a - b)`` over seeds: its bootstrap 95 % interval and p-value, the t test's, and Wilcoxon's p-value.

    Args:
        a, b: ``(n,)`` one metric of two controllers, element ``i`` on the same seed for both.
    """
    from scipy.stats import wilcoxon

    a, b = _aligned(a, b)
    d = a - b
    n = len(d)
    if n == 0:
        return Paired(0, float("nan"), float("nan"), float("nan"))
    resampled = d[_resample_index(n)].mean(axis=1)
    lo, hi = _interval(resampled)
    p = float(wilcoxon(d).pvalue) if np.any(d != 0) else 1.0
    p_t, t_lo, t_hi = t_test(d)
    return Paired(n, float(d.mean()), lo, hi, p, _rank_side(d), p_t, bootstrap_p(resampled), t_lo, t_hi)


def _rank_side(d: np.ndarray) -> float:
    """The sign of Wilcoxon's signed-rank sum (positive ranks minus negative, zeros dropped): the side its
    two-sided p-value speaks for."""
    from scipy.stats import rankdata

    d = d[d != 0]
    ranks = rankdata(np.abs(d))
    return float(np.sign(ranks[d > 0].sum() - ranks[d < 0].sum()))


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


def bonferroni(p) -> np.ndarray:
    """Bonferroni-adjusted p-values of a family: each ``p`` times the family's size, capped at 1.

    The family's smallest adjusted value is the p-value of "none of them differs" (used for "some DQN point
    dominates": the best candidate's p times the number of candidates).
    """
    p = np.asarray(p, dtype=float)
    return np.minimum(1.0, p * p.size)


def holm(p) -> np.ndarray:
    """Holm's step-down adjusted p-values of a family, in the order given.

    Sorted ascending, the ``i``-th smallest (from 0) is multiplied by ``m - i`` and the running maximum
    taken, so the adjusted values keep the p-values' order. Rejecting where the adjusted value is at most
    alpha controls the family-wise error at alpha, as Bonferroni does, and never rejects fewer.
    """
    p = np.asarray(p, dtype=float)
    order = np.argsort(p, kind="stable")
    stepped = np.maximum.accumulate(np.minimum(1.0, p[order] * np.arange(p.size, 0, -1)))
    out = np.empty_like(p)
    out[order] = stepped
    return out


@dataclass(frozen=True)
class Dominance:
    """One DQN point against one baseline point, on one panel's metric."""

    flown: Paired  # DQN - baseline, fire cells flown over (lower is better)
    metric: Paired  # DQN - baseline on the panel's metric, signed so that > 0 is better for the DQN
    on_means: bool  # flown-over mean no higher and the metric's mean better
    significant: bool  # on_means, and the metric's difference significant

    def p(self, test: str) -> float:
        """The metric's two-sided p-value under ``test`` (one of :data:`TESTS`); 1 where it does not dominate on
        means, or where the test sees the difference on the other side (:meth:`Paired.favours`), so a candidate
        that does not dominate is never a significant one."""
        return self.metric.pvalue(test) if self.on_means and self.metric.favours(test) else 1.0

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


# --- a training method: several networks, each flown on the same test seeds ---------------------------------------

TWO_LEVEL_SEED = 20261224  # the analysis plan's stream (results/paper/plan.yaml, bootstrap.seed)


@dataclass(frozen=True)
class MethodEstimate:
    """A method's estimate over its networks and the test seeds, with its two-level bootstrap 95 % interval.

    ``per_network``: each network's own estimate (its mean over the seeds; its own ratio). ``p``: the two-level
    bootstrap's two-sided p-value of "zero" (:func:`bootstrap_p`; NaN for a ratio or a probability).
    ``p_networks``: the t test of the networks' own estimates against zero (``networks - 1`` degrees of freedom;
    NaN below two networks), the cautious test at a handful of networks.
    """

    networks: int
    seeds: int
    estimate: float
    lo: float
    hi: float
    per_network: tuple[float, ...]
    p: float = float("nan")
    p_networks: float = float("nan")
    lo_corrected: float = float("nan")  # the interval at a corrected level (method_mean's ``corrected_level``)
    hi_corrected: float = float("nan")

    @property
    def significant(self) -> bool:
        """The two-level interval excludes zero, one comparison alone."""
        return bool(self.lo > 0 or self.hi < 0)

    def negated(self) -> MethodEstimate:
        return MethodEstimate(self.networks, self.seeds, -self.estimate, -self.hi, -self.lo,
                              tuple(-v for v in self.per_network), self.p, self.p_networks, -self.hi_corrected,
                              -self.lo_corrected)

    def text(self, digits: int = 0) -> str:
        return f"{self.estimate:+.{digits}f} [{self.lo:+.{digits}f}, {self.hi:+.{digits}f}]"


def resample_counts(n: int, draws: int, rng: np.random.Generator) -> np.ndarray:
    """``(draws, n)``: how often each of ``n`` items is drawn in each resample of ``n`` with replacement."""
    return rng.multinomial(n, np.full(n, 1.0 / n), size=draws).astype(float)


@cache
def _two_level_weights(shape: tuple[int, ...], seed: int, resamples: int) -> tuple[np.ndarray, ...]:
    """The two-level bootstrap's draws for groups of ``shape[:-1]`` networks on ``shape[-1]`` seeds: one
    ``(resamples, n)`` count matrix per group of networks, each drawn on its own, then one for the seeds, shared by
    every group (so that whatever is compared stays paired by seed). Fixed by ``seed``; read-only."""
    rng = np.random.default_rng([seed, *shape])
    out = tuple(resample_counts(n, resamples, rng) for n in shape)
    for w in out:
        w.setflags(write=False)
    return out


def _check_matrix(values) -> np.ndarray:
    values = np.asarray(values, dtype=float)
    if values.ndim != 2 or values.shape[0] < 1 or values.shape[1] < 1:
        raise ValueError(f"a method's values are (networks, seeds), got shape {values.shape}")
    if not np.isfinite(values).all():
        raise ValueError("a method's values must be finite (pair its networks on the seeds all flew)")
    return values


def _network_t(per_network: np.ndarray) -> float:
    return t_test(per_network)[0] if len(per_network) > 1 else float("nan")


def method_mean(differences, seed: int = TWO_LEVEL_SEED, resamples: int = BOOTSTRAP_RESAMPLES,
                corrected_level: float | None = None) -> MethodEstimate:
    """The mean over networks and seeds of ``differences`` ``(networks, seeds)``, each row one network's per-seed
    differences against the same baseline (or one network's metric), with the two-level bootstrap: networks
    resampled with replacement, then seeds, one draw of the seeds for every network.

    Each replicate's mean is ``w_net @ D @ w_seed / (N S)`` with the two draws' counts, so no resampled matrix is
    ever built. ``corrected_level``: also the percentile interval at that level (``1 - alpha / m`` for a family
    of ``m``: Bonferroni's simultaneous intervals)."""
    d = _check_matrix(differences)
    n, s = d.shape
    w_net, w_seed = _two_level_weights((n, s), seed, resamples)
    replicates = np.einsum("bn,ns,bs->b", w_net, d, w_seed) / (n * s)
    lo, hi = _interval(replicates)
    c_lo, c_hi = _interval(replicates, corrected_level) if corrected_level else (float("nan"), float("nan"))
    per_network = d.mean(axis=1)
    return MethodEstimate(n, s, float(d.mean()), lo, hi, tuple(per_network.tolist()), bootstrap_p(replicates),
                          _network_t(per_network), c_lo, c_hi)


def method_iqm(values, seed: int = TWO_LEVEL_SEED, resamples: int = BOOTSTRAP_RESAMPLES) -> MethodEstimate:
    """The interquartile mean of every (network, seed) value pooled (rliable's ``aggregate_iqm``: the mean of the
    middle 50 %, ``scipy.stats.trim_mean(..., 0.25)``), with the same two-level bootstrap as :func:`method_mean`."""
    from scipy.stats import trim_mean

    v = _check_matrix(values)
    n, s = v.shape
    w_net, w_seed = _two_level_weights((n, s), seed, resamples)
    replicates = np.empty(resamples)
    net = _indices(w_net)
    seeds = _indices(w_seed)
    for start in range(0, resamples, 1000):  # in blocks: a replicate's (N, S) matrix is N S values
        stop = min(start + 1000, resamples)
        block = v[net[start:stop, :, None], seeds[start:stop, None, :]]
        replicates[start:stop] = trim_mean(block.reshape(stop - start, -1), 0.25, axis=1)
    lo, hi = _interval(replicates)
    per_network = trim_mean(v, 0.25, axis=1)
    return MethodEstimate(n, s, float(trim_mean(v, 0.25, axis=None)), lo, hi, tuple(per_network.tolist()))


def _indices(counts: np.ndarray) -> np.ndarray:
    """A count matrix ``(B, n)`` as the drawn indices ``(B, n)`` (each row's indices in order): the same draws."""
    draws, n = counts.shape
    return np.repeat(np.tile(np.arange(n), draws), counts.astype(int).ravel()).reshape(draws, n)


def probability_of_improvement(better, seed: int = TWO_LEVEL_SEED,
                               resamples: int = BOOTSTRAP_RESAMPLES) -> MethodEstimate:
    """The probability that a network of the method beats the other side on a seed drawn at random.

    ``better``: ``(networks, seeds)``, 1 where the network beat the other side on that seed, 0.5 for a tie, 0
    otherwise; its mean is rliable's ``probability_of_improvement`` with the seeds as tasks and the other side one
    run (a baseline is no training method: each seed is one episode). The interval is the two-level bootstrap's."""
    e = method_mean(better, seed, resamples)
    return MethodEstimate(e.networks, e.seeds, e.estimate, e.lo, e.hi, e.per_network)


def improvement_indicator(a, b, higher_is_better: bool) -> np.ndarray:
    """1 where ``a`` is better than ``b`` (broadcast), 0.5 where they tie, 0 where it is worse."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    sign = np.sign(a - b) if higher_is_better else np.sign(b - a)
    return (sign + 1.0) / 2.0


def method_ratio(numerator, denominator, seed: int = TWO_LEVEL_SEED,
                 resamples: int = BOOTSTRAP_RESAMPLES) -> MethodEstimate:
    """Each network's ratio ``sum(numerator) / sum(denominator)`` over its seeds (the same seeds in both: observed
    at 35 % over observed at 10 %), averaged over networks, with the two-level bootstrap (a network whose
    resampled denominator is zero is left out of that replicate)."""
    a, b = _check_matrix(numerator), _check_matrix(denominator)
    if a.shape != b.shape:
        raise ValueError(f"a ratio's two matrices must be of one shape, got {a.shape} and {b.shape}")
    n, s = a.shape
    w_net, w_seed = _two_level_weights((n, s), seed, resamples)
    den = w_seed @ b.T  # (B, N): each network's resampled sum
    ratios = np.where(den > 0, (w_seed @ a.T) / np.where(den > 0, den, 1.0), np.nan)
    weights = np.where(np.isfinite(ratios), w_net, 0.0)
    replicates = np.nansum(weights * np.nan_to_num(ratios), axis=1) / weights.sum(axis=1)
    lo, hi = _interval(replicates[np.isfinite(replicates)])
    with np.errstate(invalid="ignore", divide="ignore"):
        per_network = a.sum(axis=1) / b.sum(axis=1)
    return MethodEstimate(n, s, float(np.nanmean(per_network)), lo, hi, tuple(per_network.tolist()))


def methods_difference(a, b, seed: int = TWO_LEVEL_SEED, resamples: int = BOOTSTRAP_RESAMPLES) -> MethodEstimate:
    """Method ``a``'s mean minus method ``b``'s, ``(networks_a, seeds)`` and ``(networks_b, seeds)`` on the same
    seeds: two independently trained sets of networks, paired by seed. Each side's networks are resampled on their
    own, the seeds once for both. ``per_network``: every (a, b) pair of networks' difference, a-major; the
    t-test p-value is Welch's, on the two sides' network means."""
    from scipy.stats import ttest_ind

    a, b = _check_matrix(a), _check_matrix(b)
    if a.shape[1] != b.shape[1]:
        raise ValueError(f"two methods are paired on one set of seeds, got {a.shape[1]} and {b.shape[1]}")
    (na, s), nb = a.shape, b.shape[0]
    w_a, w_b, w_seed = _two_level_weights((na, nb, s), seed, resamples)
    replicates = (np.einsum("bn,ns,bs->b", w_a, a, w_seed) / (na * s)
                  - np.einsum("bn,ns,bs->b", w_b, b, w_seed) / (nb * s))
    lo, hi = _interval(replicates)
    ma, mb = a.mean(axis=1), b.mean(axis=1)
    p_networks = float(ttest_ind(ma, mb, equal_var=False).pvalue) if na > 1 and nb > 1 else float("nan")
    return MethodEstimate(na + nb, s, float(ma.mean() - mb.mean()), lo, hi,
                          tuple((ma[:, None] - mb[None, :]).ravel().tolist()), bootstrap_p(replicates), p_networks)


def methods_improvement(a, b, higher_is_better: bool, seed: int = TWO_LEVEL_SEED,
                        resamples: int = BOOTSTRAP_RESAMPLES) -> MethodEstimate:
    """The probability that a network of ``a`` beats a network of ``b`` on a seed (rliable's probability of
    improvement, the seeds as tasks), with the two-level bootstrap of :func:`methods_difference`."""
    a, b = _check_matrix(a), _check_matrix(b)
    (na, s), nb = a.shape, b.shape[0]
    better = improvement_indicator(a[:, None, :], b[None, :, :], higher_is_better)  # (na, nb, s)
    w_a, w_b, w_seed = _two_level_weights((na, nb, s), seed, resamples)
    replicates = np.einsum("bi,bj,bs,ijs->b", w_a, w_b, w_seed, better) / (na * nb * s)
    lo, hi = _interval(replicates)
    return MethodEstimate(na + nb, s, float(better.mean()), lo, hi, tuple(better.mean(axis=2).ravel().tolist()))
