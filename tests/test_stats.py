"""Paired comparisons on the same seeds, and the one definition of "dominates"."""

import numpy as np
import pytest

from wfmon.stats import dominates, paired, paired_ratio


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
