"""Paired comparisons on the same seeds, their three tests, corrections over a family, and "dominates"."""

import numpy as np
import pytest

from wfmon import stats
from wfmon.stats import ALPHA, TESTS, bonferroni, bootstrap_p, dominates, holm, paired, paired_ratio, t_test


def test_pairing_sees_a_small_shift_that_two_separate_intervals_miss():
    rng = np.random.default_rng(1)
    fire = rng.normal(1000, 400, 20)  # the seed-to-seed spread both controllers share
    a, b = fire + 50 + rng.normal(0, 20, 20), fire
    d = paired(a, b)
    assert d.significant and d.lo > 0 and d.p < 0.01
    assert d.estimate == pytest.approx(np.mean(a - b))
    hw = [np.std(x, ddof=1) / np.sqrt(20) * 2.09 for x in (a, b)]  # each side's own 95 % t interval
    assert a.mean() - hw[0] < b.mean() + hw[1]  # they overlap: "within the CIs"


def test_no_difference_is_not_significant_and_intervals_are_repeatable():
    rng = np.random.default_rng(2)
    a = rng.normal(0, 1, 30)
    b = a + rng.normal(0, 1, 30) * 1e-9
    assert not paired(a, b).significant
    assert paired(a, a).estimate == 0 and paired(a, a).p == 1.0
    x, y = rng.normal(size=20), rng.normal(size=20)
    assert paired(x, y) == paired(x, y)


def test_bad_pairs_are_refused():
    with pytest.raises(ValueError, match="one length"):
        paired([1, 2], [1])
    with pytest.raises(ValueError, match="finite"):
        paired([1, np.nan], [1, 2])


def test_ratio_of_means_with_joint_resampling():
    a, b = np.array([9.0, 18, 27, 36]), np.array([10.0, 20, 30, 40])
    r = paired_ratio(a, b)
    assert r.estimate == pytest.approx(0.9) and r.lo == pytest.approx(0.9) and r.hi == pytest.approx(0.9)


def test_dominance_on_means_and_significant():
    rng = np.random.default_rng(3)
    base = rng.normal(1000, 300, 20)
    flown_b = rng.integers(100, 200, 20).astype(float)
    strong = dominates(flown_b - 10, flown_b, base + 100, base, higher_is_better=True)
    assert strong.on_means and strong.significant
    weak = dominates(flown_b, flown_b, base + rng.normal(1, 200, 20), base, True)
    assert weak.verdict in ("dominates (means)", "no") and not weak.significant
    flies_more = dominates(flown_b + 1, flown_b, base + 100, base, True)
    assert not flies_more.on_means and flies_more.verdict == "no"
    lower_error = dominates(flown_b, flown_b, base - 50, base, higher_is_better=False)
    assert lower_error.metric.estimate == pytest.approx(50) and lower_error.significant


def test_wilcoxon_counts_for_dominance_only_when_its_ranks_side_with_the_mean():
    """Most seeds a little worse, two far better: the mean says better and Wilcoxon's two-sided p is small, but
    its ranks speak for "worse", so it is no evidence of dominance; the negated difference keeps the side."""
    flown = np.full(20, 100.0)
    base = np.full(20, 1000.0)
    mixed = base + np.r_[np.full(18, -10.0), 200.0, 200.0]
    d = dominates(flown, flown, mixed, base, higher_is_better=True)
    assert d.on_means and d.metric.p < 0.05 and d.metric.rank_side == -1.0
    assert d.p("wilcoxon") == 1.0 and d.p("t") == d.metric.p_t
    lower = dominates(flown, flown, 2 * base - mixed, base, higher_is_better=False)  # the same as an error
    assert lower.on_means and lower.metric.rank_side == -1.0 and lower.p("wilcoxon") == 1.0
    clean = dominates(flown, flown, base + np.linspace(1, 20, 20), base, higher_is_better=True)
    assert clean.p("wilcoxon") == clean.metric.p < 0.05


def test_holm_and_bonferroni_on_hand_computed_families():
    p = [0.01, 0.04, 0.03, 0.005]
    # Sorted 0.005, 0.01, 0.03, 0.04 times 4, 3, 2, 1 = 0.02, 0.03, 0.06, 0.04; running maximum 0.02, 0.03, 0.06, 0.06.
    assert holm(p) == pytest.approx([0.03, 0.06, 0.06, 0.02])
    assert list(holm(p) <= ALPHA) == [True, False, False, True]
    assert bonferroni(p) == pytest.approx([0.04, 0.16, 0.12, 0.02])
    # Holm rejects all three where Bonferroni keeps the last: 0.01 x 3, 0.012 x 2, 0.04 x 1.
    assert holm([0.01, 0.012, 0.04]) == pytest.approx([0.03, 0.03, 0.04])
    assert list(bonferroni([0.01, 0.012, 0.04]) <= ALPHA) == [True, True, False]
    assert bonferroni([0.3, 0.6]) == pytest.approx([0.6, 1.0])  # capped at 1
    assert holm([0.2, 0.9, 0.5]) == pytest.approx([0.6, 1.0, 1.0])  # 0.6, 1.0 (capped), max(0.9, 1.0)


def test_t_test_against_a_hand_computed_case():
    d = np.array([1.0, 2, 3, 4, 5])  # mean 3, sd sqrt(2.5), t = 3 / sqrt(0.5) = 4.2426 on 4 df
    p, lo, hi = t_test(d)
    assert p == pytest.approx(0.013236, abs=1e-5)  # 2 P(T_4 > 4.2426)
    assert (lo, hi) == pytest.approx((3 - 2.776445 * np.sqrt(0.5), 3 + 2.776445 * np.sqrt(0.5)), rel=1e-6)
    assert t_test(np.full(4, 2.0))[0] == 0.0 and t_test(np.zeros(4))[0] == 1.0  # no spread
    assert np.isnan(t_test(np.array([1.0]))[0])
    r = paired(d, np.zeros(5))
    assert r.pvalue("t") == pytest.approx(p) and (r.t_lo, r.t_hi) == pytest.approx((lo, hi))
    flipped = r.negated()
    assert (flipped.t_lo, flipped.t_hi) == pytest.approx((-hi, -lo)) and flipped.pvalue("t") == r.pvalue("t")


def test_bootstrap_p_is_two_sided_and_never_zero():
    assert bootstrap_p(np.ones(9999)) == pytest.approx(2 / 10000)  # no resample at or below zero
    assert bootstrap_p(np.r_[-np.ones(250), np.ones(9750)]) == pytest.approx(2 * 251 / 10001)
    assert bootstrap_p(np.r_[np.ones(250), -np.ones(9750)]) == pytest.approx(2 * 251 / 10001)  # either side
    assert bootstrap_p(np.zeros(100)) == 1.0
    rng = np.random.default_rng(4)
    d = paired(rng.normal(0.5, 1, 30), np.zeros(30))
    assert (d.p_bootstrap < 0.05) == d.significant  # the p-value agrees with the interval here
    assert all(0 < d.pvalue(test) <= 1 for test in TESTS)


# --- a method of several networks: the two-level bootstrap ------------------------------------------------------

def _networks(offsets, n_seeds=100, seed=0, spread=50.0):
    """(networks, seeds): each network its own offset, every seed a shared fire effect and a little noise."""
    rng = np.random.default_rng(seed)
    fire = rng.normal(0, spread, n_seeds)
    return np.array([o + fire + rng.normal(0, 5, n_seeds) for o in offsets])


def test_the_method_mean_is_the_mean_of_networks_and_seeds_and_is_reproducible():
    d = _networks([10.0, 20.0, 30.0, 40.0, 50.0])
    a, b = stats.method_mean(d), stats.method_mean(d)
    assert (a.lo, a.hi, a.p) == (b.lo, b.hi, b.p)  # a fixed stream: the same data give the same interval
    assert a.estimate == pytest.approx(d.mean()) and a.lo < a.estimate < a.hi
    assert a.per_network == pytest.approx(tuple(d.mean(axis=1)))
    assert (a.networks, a.seeds) == (5, 100)


def test_the_spread_of_networks_widens_the_interval_that_a_seed_bootstrap_would_not():
    same = _networks([30.0] * 5)
    spread = _networks([-20.0, 0.0, 30.0, 60.0, 80.0])  # the same mean, networks far apart
    narrow, wide = stats.method_mean(same), stats.method_mean(spread)
    assert wide.hi - wide.lo > 3 * (narrow.hi - narrow.lo)
    seed_only = stats.paired(spread.mean(axis=0), np.zeros(100))  # networks averaged, seeds resampled alone
    assert wide.hi - wide.lo > 3 * (seed_only.hi - seed_only.lo)
    assert wide.p_networks > narrow.p_networks


def test_the_baseline_s_fire_cancels_in_a_paired_method_difference():
    rng = np.random.default_rng(1)
    fire = rng.normal(0, 400, 100)  # the seed's fire: the baseline and every network alike
    method = np.array([fire + 25 + rng.normal(0, 3, 100) for _ in range(5)])
    paired = stats.method_mean(method - (fire + rng.normal(0, 3, 100))[None, :])
    assert paired.lo > 15 and paired.hi < 35 and paired.p < 0.01


def test_the_interquartile_mean_and_probability_of_improvement_are_rliable_s():
    from rliable import metrics

    rng = np.random.default_rng(2)
    x = rng.normal(0, 1, (5, 100))
    y = rng.normal(-0.3, 1, (3, 100))
    assert stats.method_iqm(x).estimate == pytest.approx(metrics.aggregate_iqm(x))
    one = y[:1]
    mine = stats.probability_of_improvement(stats.improvement_indicator(x, one, higher_is_better=True))
    assert mine.estimate == pytest.approx(metrics.probability_of_improvement(x, one))
    assert mine.lo < mine.estimate < mine.hi
    assert stats.methods_improvement(x, y, higher_is_better=True).estimate == pytest.approx(
        metrics.probability_of_improvement(x, y))
    lower = stats.methods_improvement(-x, -y, higher_is_better=False).estimate  # an error: lower is better
    assert lower == pytest.approx(metrics.probability_of_improvement(x, y))


def test_two_methods_are_resampled_apart_and_paired_by_seed():
    a = _networks([0.0, 5.0, 10.0], seed=3)
    b = _networks([40.0, 45.0, 50.0], seed=3)  # the same fires: seed 3's stream
    d = stats.methods_difference(a, b)
    assert d.estimate == pytest.approx(a.mean() - b.mean()) and d.hi < 0 and d.p < 0.01
    assert len(d.per_network) == 9 and max(d.per_network) < 0


def test_a_ratio_is_each_network_s_averaged_and_a_network_s_seeds_stay_its_own():
    low = np.full((4, 50), 100.0)
    high = np.array([np.full(50, 100.0 * r) for r in (0.5, 0.7, 0.9, 1.1)])
    r = stats.method_ratio(high, low)
    assert r.estimate == pytest.approx(0.8) and r.per_network == pytest.approx((0.5, 0.7, 0.9, 1.1))
    assert r.lo < 0.8 < r.hi and r.lo >= 0.5 and r.hi <= 1.1  # only the networks vary


def test_a_corrected_interval_is_wider_and_bad_matrices_are_refused():
    d = _networks([10.0, 20.0, 30.0])
    e = stats.method_mean(d, corrected_level=1 - 0.05 / 63)
    assert e.lo_corrected < e.lo < e.hi < e.hi_corrected
    with pytest.raises(ValueError, match="finite"):
        stats.method_mean(np.array([[1.0, np.nan]]))
    with pytest.raises(ValueError, match="networks, seeds"):
        stats.method_mean(np.ones(5))
