"""Paired comparisons on the same seeds, their three tests, corrections over a family, and "dominates"."""

import numpy as np
import pytest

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
