"""The paper's three claims, checked on the episodes of a sweep (``wfmon plot`` writes them to ``claims.md``).

1. Both DQN controllers dominate every baseline on every metric (Fig. 3). A
   baseline point (controller and penalty level) is dominated on a panel
   (observed cells, map error, wind error) when some DQN point of that filter
   dominates it in the sense of :func:`wfmon.stats.dominates`: no more fire
   cells flown over on average, better on the panel's metric on average
   ("on means"). Each pair is counted both ways. The paper's three baselines
   make the claim; ``receding_horizon_reward``, which the paper did not run,
   is checked as a claim of its own. The claim is checked on the dense front
   (every DQN level flown) and, like for like, on the paper's three penalties
   alone (:func:`like_for_like`).
2. The particle filter's map is better than the EKF's: at each penalty level,
   DQN + PF's map error against DQN + EKF's own EKF map, paired by seed.
3. With 35 % observation error the PF controller keeps observing fire while the
   EKF controller's count drops (Fig. 6): per filter and level, the paired ratio
   of observed cells at 35 % to those at 10 % on the same seeds; "keeps" is a
   ratio of at least 90 % on means, and the EKF's ratio must be below the PF's.

Every comparison pairs two controllers on the seeds both flew (the same fires and
start poses). A claim's verdict ("holds", "fails") is on means. Beside it, each
claim made of many comparisons counts how many are significant under each of
three paired tests (t, Wilcoxon, bootstrap: :data:`wfmon.stats.TESTS`) after a
stated correction for their number, at a family-wise 5 %:

- claim 1: a pair's p-value is Bonferroni's over the front's DQN points (the
  smallest p times their number, capped at 1; a point that does not dominate
  on means has p = 1), and Holm's step-down runs over the claim's pairs (21 for the paper's
  three baselines);
- claim 2: Holm over the penalty levels (a level counts where the PF's mean is
  below the EKF's);
- claim 3: on means only; its intervals are each ratio's own, uncorrected.

The count of pairs whose bootstrap interval alone excludes zero (no correction)
is kept beside them, for continuity with the counts reported before.

Claims are checked on the seed sets of :func:`seed_sets`: the first 20 (the
paper's count), all (up to 100, for power), and those after the first 20 (a
confirmation disjoint from the first 20, which the all-seeds set contains).

Map errors come from one source throughout (here and in ``comparison.md``):
the particle filter's map wherever one ran, passively beside an EKF (every
baseline and DQN + EKF: the paper's "EKF + PF") or as the belief (DQN + PF).
Claim 2 alone compares the EKF's own map with the PF's.

A claim tested without one of the paper's baselines (random, heuristic,
receding horizon) is reported as partial, naming what it was tested against.

Beside the paper's claims, wfmon's own:

- the wfmon DQN (``dqn_wfmon``, ``train=wfmon``): claim 1 for it, against
  the paper-procedure DQN of the same filter and penalty on every panel
  (:func:`against_family`), and keeping at least 90 % of its observed cells
  at 35 % error with both filters (:func:`keeps_observing`);
- the scaling table (:func:`scaling_dominance`): at each aircraft count,
  which DQN controller dominates the receding horizon on each panel.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np
import pandas as pd

from wfmon.jobs.identity import OURS
from wfmon.sim.camera import PAPER_ERROR_RATE
from wfmon.stats import ALPHA, TESTS, Dominance, Paired, bonferroni, dominates, holm, paired, paired_ratio

PAPER_BASELINES = ("random", "heuristic", "receding_horizon")
EXTRA_BASELINES = ("receding_horizon_reward",)  # ours, not the paper's: a dominance claim of their own
PAPER_PENALTIES = ("off", "low", "high")  # the paper's DQN points; the dense front adds the lambda levels
FILTERS = ("ekf", "pf")
PANELS = (("fire_cells_observed", True, "observed"), ("map_error", False, "map error"),
          ("wind_error", False, "wind error"))
NOISY_RATE, BASE_RATE = 0.35, PAPER_ERROR_RATE
KEEPS_OBSERVING = 0.9  # the PF "keeps observing": at least 90 % of its count at 10 % error
PAPER_SEED_COUNT = 20  # the paper's seeds per point
TEST_NAMES = {"t": "t", "wilcoxon": "Wilcoxon", "bootstrap": "bootstrap"}
FAMILY_NAMES = {"dqn": "the paper-procedure DQN", "dqn_4ac": "DQN (trained with 4)", "dqn_wfmon": "wfmon DQN"}
"""What verdicts call a DQN family (``dqn_<label>`` otherwise: ``DQN (<label>)``)."""

BASELINE_FILTER = "ekf"
"""The belief filter of a baseline point where one was flown with several (the paper's baselines ran an EKF;
without an EKF's rows, the first filter by name)."""

Seeds = int | range | None  # all seeds (None), the first n flown (int), or those seed numbers (range)


@dataclass(frozen=True)
class Tally:
    """A claim's comparisons counted: on means, and significant under each test of :data:`wfmon.stats.TESTS`."""

    of: int  # comparisons checked
    on_means: int
    what: str  # what ``on_means`` counts: "(baseline point, panel) pairs dominated"
    significant: tuple[int, ...] | None = None  # per test, after ``correction``; None: on means only
    uncorrected: int | None = None  # comparisons whose bootstrap interval alone excludes zero
    correction: str = "none: on means"

    def text(self) -> str:
        out = f"{self.on_means} of {self.of} {self.what} on means"
        if self.significant is None:
            return out
        tests = " / ".join(TEST_NAMES[t] for t in TESTS)
        counts = " / ".join(str(k) for k in self.significant)
        return (out + f"; significantly, {tests}: {counts} of {self.of} ({self.correction}, 5 %); "
                      f"{self.uncorrected} of {self.of} by each bootstrap interval alone")


@dataclass(frozen=True)
class Verdict:
    claim: str
    holds: bool | None  # on means; None: the results needed are not there
    detail: str  # on what: the seeds, the points, the misses
    partial: str = ""  # what a claim was tested against when that is not every baseline of the paper
    tally: Tally | None = None

    @property
    def evidence(self) -> str:
        """The counts, then the detail: the verdict in one sentence."""
        return f"{self.tally.text()}; {self.detail}" if self.tally else self.detail


def map_error(frame: pd.DataFrame, statistic: str = "") -> pd.Series:
    """The one map error of every comparison but claim 2: the particle filter's map where one ran.

    ``statistic``: of a summary's columns (``mean``, ``ci95``); the source is chosen by where the passive
    filter's mean (or the episode's value) exists, so a summary's mean and half-width come from one map.
    """
    prefix = f"{statistic}_" if statistic else ""
    belief = frame[f"{prefix}belief_map_error"]
    if f"{prefix}passive_map_error" not in frame:
        return belief
    ran = frame[f"{'mean_' if statistic else ''}passive_map_error"].notna()
    return frame[f"{prefix}passive_map_error"].where(ran, belief)


def seed_sets(seeds: Iterable[int]) -> list[tuple[str, range | None]]:
    """The seed sets a sweep's claims are checked on, each with its name, given the seeds it flew.

    All of them; where there are more than the paper's 20, first the first 20 (the paper's count) and last
    every seed after them (20-99 of 100): a confirmation disjoint from the first 20, which "all" contains.
    """
    flown = np.unique(np.asarray(list(seeds), dtype=int))
    if flown.size <= PAPER_SEED_COUNT:
        return [(f"{flown.size} seeds", None)]
    first, last = int(flown[0]), int(flown[-1])
    later = range(first + PAPER_SEED_COUNT, last + 1)
    return [(f"the first {PAPER_SEED_COUNT} seeds", range(first, first + PAPER_SEED_COUNT)),
            (f"{flown.size} seeds", None),
            (f"seeds {later.start}-{last} ({np.isin(flown, later).sum()}, disjoint from the first "
             f"{PAPER_SEED_COUNT})", later)]


def _select(data: pd.DataFrame, seeds: Seeds) -> pd.DataFrame:
    """The rows on ``seeds``: all (None), the first n from the smallest flown (int), or those numbers (range)."""
    if seeds is None or not len(data):
        return data
    if isinstance(seeds, range):
        return data[data.seed.isin(list(seeds))]
    return data[data.seed < data.seed.min() + seeds]


def points_at(episodes: pd.DataFrame, profile: str, rate: float, seeds: Seeds) -> dict[tuple, pd.DataFrame]:
    """(controller, filter, penalty) -> that point's episodes on ``seeds`` (:data:`Seeds`), indexed by seed."""
    data = episodes[(episodes.profile == profile) & np.isclose(episodes.error_rate, rate)]
    data = _select(data, seeds).copy()
    data["map_error"] = map_error(data)
    out = {}
    for (controller, filt, penalty), rows in data.groupby(["controller", "filter", "penalty"], sort=True):
        key = (controller, filt if controller.startswith("dqn") else "", penalty)
        if key in out and filt != BASELINE_FILTER:  # a baseline flown with several belief filters: the paper's
            continue
        out[key] = rows.drop_duplicates("seed").set_index("seed")
    return out


def _pair(a: pd.DataFrame, b: pd.DataFrame, *columns: str) -> tuple[np.ndarray, ...]:
    """``a``'s and ``b``'s values of each column in turn (``a1, b1, a2, b2, ...``) on the seeds both flew where
    every one of them is finite: the columns of one comparison are paired on one set of seeds."""
    common = a.index.intersection(b.index)
    values = [frame.loc[common, c].to_numpy(float) for c in columns for frame in (a, b)]
    ok = np.logical_and.reduce([np.isfinite(v) for v in values])
    return tuple(v[ok] for v in values)


def _label(key: tuple) -> str:
    controller, filt, penalty = key
    if controller == "dqn":
        return f"DQN + {filt.upper()} {penalty}"
    return f"{_family_name(controller)} + {filt.upper()} {penalty}" if filt else f"{controller} {penalty}"


def _family_name(family: str) -> str:
    """A DQN family as verdicts name it (:data:`FAMILY_NAMES`; ``dqn_<label>`` otherwise: ``DQN (<label>)``)."""
    return FAMILY_NAMES.get(family, f"DQN ({family.removeprefix('dqn_')})")


def _n_seeds(points: dict) -> int:
    return max((len(p) for p in points.values()), default=0)


def _seeds_text(points: dict) -> str:
    """"100 seeds, 0-99": how many seeds a point has at most, and the seed numbers they span."""
    seeds = [s for p in points.values() for s in p.index]
    return f"{_n_seeds(points)} seeds, {min(seeds)}-{max(seeds)}" if seeds else "no seeds"


def _partial(baselines: list[tuple], against: tuple[str, ...]) -> str:
    """Which of the claim's baselines ``against`` have no results ("" when every one ran)."""
    present = sorted({k[0] for k in baselines})
    missing = [b for b in against if b not in present]
    return f"only against {', '.join(present)} ({', '.join(missing)} not run)" if missing else ""


def _short(points: dict, keys: Iterable[tuple]) -> str:
    """Which of a claim's points have fewer seeds than its best-covered one ("" when none): a verdict on them is
    partial, and paired on the seeds they flew."""
    keys = list(keys)
    n = max((len(points[k]) for k in keys), default=0)
    short = [f"{_label(k)} ({len(points[k])})" for k in keys if len(points[k]) < n]
    return f"on fewer than {n} seeds: {', '.join(short)}" if short else ""


def _partly(*notes: str) -> str:
    return "; ".join(n for n in notes if n)


def _nan_as_one(p: float) -> float:
    """An untestable comparison (too few seeds) is no evidence: p = 1."""
    return 1.0 if np.isnan(p) else p


def _pair_p(results: list[tuple[tuple, Dominance]], test: str) -> float:
    """One (baseline point, panel) pair's p-value under ``test``: Bonferroni over every DQN point of the front
    (the smallest p times the number of points, capped at 1; a point that does not dominate on means has p 1),
    1 where none dominates. The family is every point flown, fixed before any result, not those that happen
    to dominate on these seeds."""
    p = [_nan_as_one(r.p(test)) for _, r in results]
    return float(bonferroni(p).min()) if p else 1.0


def _holm_count(p: list[float]) -> int:
    """How many of a family's p-values Holm's step-down rejects at :data:`wfmon.stats.ALPHA`."""
    return int(np.count_nonzero(holm(p) <= ALPHA)) if p else 0


def _tally(dominated: list[bool], what: str, n_seeds: int, p_of: Callable[[str], list[float]], uncorrected: int,
           correction: str) -> Tally:
    """A claim's count of pairs dominated on means and, with more than one seed, significantly under each of
    :data:`wfmon.stats.TESTS` (Holm's step-down over ``p_of(test)``, the family's p-values) and ``uncorrected``:
    the pairs whose bootstrap intervals alone exclude zero."""
    if n_seeds <= 1:
        return Tally(len(dominated), sum(dominated), what)
    return Tally(len(dominated), sum(dominated), what, tuple(_holm_count(p_of(test)) for test in TESTS),
                 uncorrected, correction)


def _front(points: dict, dqn: list[tuple], baselines: list[tuple]) -> tuple[list[tuple], list[list]]:
    """Every (baseline point, panel) pair with a finite metric, and for each every DQN point of ``dqn`` against
    it (:func:`_against`)."""
    pairs = [(b, column, higher, name) for b in baselines for column, higher, name in PANELS
             if np.isfinite(points[b][column]).any()]
    return pairs, [_against(points, dqn, b, column, higher) for b, column, higher, _ in pairs]


def _against(points: dict, dqn: list[tuple], b: tuple, column: str, higher: bool) -> list[tuple[tuple, Dominance]]:
    """Every DQN point of ``dqn`` against baseline point ``b`` on one panel, on the seeds both flew."""
    out = []
    for d in dqn:
        paired_values = _pair(points[d], points[b], "fire_cells_flown_over", column)
        if len(paired_values[0]):
            out.append((d, dominates(*paired_values, higher_is_better=higher)))
    return out


def _miss(b: tuple, column: str, name: str, results: list[tuple[tuple, Dominance]]) -> str:
    """Why no DQN point dominates ``b`` on a panel: the best of those flying over no more, or that none does."""
    cheaper = [(d, r) for d, r in results if r.flown.estimate <= 0]
    if not cheaper:
        return f"{_label(b)} ({name}; every DQN point flies over more)"
    d, r = max(cheaper, key=lambda dr: dr[1].metric.estimate)
    return f"{_label(b)} ({name}; best DQN point no more flown over: {d[2]}, {_signed(r.metric, column)})"


def dominance(episodes: pd.DataFrame, profile: str = "default", seeds: Seeds = None, family: str = "dqn",
              against: tuple[str, ...] = PAPER_BASELINES, levels: tuple[str, ...] | None = None) -> list[Verdict]:
    """Claim 1, once per DQN filter, on ``seeds`` (:data:`Seeds`; all: None).

    ``family``: the DQN points' ``controller`` name: ``dqn``, or an ablation's such as ``dqn_finetune``.
    ``against``: the baselines: the paper's three (the claim itself), or others such as
    ``receding_horizon_reward``, checked as a claim of their own so the paper's count stays the paper's.
    ``levels``: the DQN penalty levels that may dominate (None: every one flown, the dense front;
    :data:`PAPER_PENALTIES`: like for like with the paper).

    A pair is significant under a test when its p-value (Bonferroni over the front's DQN points) survives
    Holm's step-down over the claim's pairs at 5 %.
    """
    points = points_at(episodes, profile, BASE_RATE, seeds)
    baselines = [k for k in points if k[0] in against]
    n = _n_seeds(points)
    who = "DQN" if family == "dqn" else _family_name(family)
    whom = "every baseline" if against == PAPER_BASELINES else " and ".join(against)
    grid = "" if levels is None else f" at {', '.join(levels)}"
    out = []
    for filt in FILTERS:
        dqn = [k for k in points if k[0] == family and k[1] == filt and (levels is None or k[2] in levels)]
        claim = f"{who} + {filt.upper()}{grid} dominates {whom} on every metric"
        if not dqn or not baselines:
            out.append(Verdict(claim, None, f"needs {who} + {filt.upper()}{grid} and {', '.join(against)} results"))
            continue
        pairs, results = _front(points, dqn, baselines)
        dominated = [any(r.on_means for _, r in rs) for rs in results]
        misses = [_miss(b, column, name, rs) for (b, column, _, name), rs, ok in zip(pairs, results, dominated)
                  if not ok]
        tally = _tally(dominated, "(baseline point, panel) pairs dominated", n,
                       lambda test: [_pair_p(rs, test) for rs in results],
                       sum(any(r.significant for _, r in rs) for rs in results),
                       f"Bonferroni over {len(dqn)} DQN points, Holm over {len(pairs)} pairs")
        seeds_text = _seeds_text(points) if n > 1 else "the paper's means"
        detail = (f"{seeds_text}; DQN levels {', '.join(sorted({k[2] for k in dqn}))}"
                  + ("; not: " + "; ".join(misses) if misses else ""))
        out.append(Verdict(claim, all(dominated), detail,
                           _partly(_partial(baselines, against), _short(points, dqn + baselines)), tally))
    return out


def like_for_like(episodes: pd.DataFrame, profile: str = "default", seeds: Seeds = None) -> list[Verdict]:
    """Claim 1 with the DQN at the paper's three penalties alone (:data:`PAPER_PENALTIES`), to set beside the
    dense front's of :func:`check_claims`; [] where the DQN flew no other level (the two would be one)."""
    flown = set(episodes.penalty[episodes.controller.eq("dqn")])
    return dominance(episodes, profile, seeds, levels=PAPER_PENALTIES) if flown - set(PAPER_PENALTIES) else []


def _signed(p: Paired, column: str) -> str:
    """A paired metric difference oriented better-is-positive, worded "DQN better by" or "DQN worse by"."""
    digits = 3 if column == "wind_error" else 0
    word = "better" if p.estimate > 0 else "worse" if p.estimate < 0 else "no better"
    q = p.negated() if p.estimate < 0 else p
    if p.n < 2:
        return f"DQN {word} by {q.estimate:.{digits}f} (means)"
    return f"DQN {word} by {q.text(digits)} (paired 95 %)"


def pf_map_better(episodes: pd.DataFrame, profile: str = "default", seeds: Seeds = None) -> Verdict:
    """Claim 2: DQN + PF's map error minus DQN + EKF's (the EKF's own map), level by level, paired.

    A level is significant under a test when the PF's mean is below the EKF's and its p-value survives Holm's
    step-down over the levels at 5 %.
    """
    points = points_at(episodes, profile, BASE_RATE, seeds)
    claim = "the PF's map error is below the EKF's"
    diffs: dict[str, Paired] = {}
    for penalty in sorted({k[2] for k in points if k[0] == "dqn"}):
        ekf, pf = points.get(("dqn", "ekf", penalty)), points.get(("dqn", "pf", penalty))
        if ekf is not None and pf is not None:
            diffs[penalty] = paired(*_pair(pf, ekf, "belief_map_error"))
    if not diffs:
        return Verdict(claim, None, "needs DQN + EKF and DQN + PF at a common penalty level")
    below = [d.estimate < 0 for d in diffs.values()]
    what = "levels with the PF's map below the EKF's"
    n = _n_seeds(points)
    if n > 1:
        tally = Tally(len(diffs), sum(below), what,
                      tuple(_holm_count([_nan_as_one(d.pvalue(test)) if d.estimate < 0 else 1.0
                                         for d in diffs.values()]) for test in TESTS),
                      sum(d.hi < 0 for d in diffs.values()), f"Holm over {len(diffs)} levels")
    else:
        tally = Tally(len(diffs), sum(below), what)
    parts = [f"{penalty}: PF - EKF {d.estimate:+.0f}" + (f" [{d.lo:+.0f}, {d.hi:+.0f}]" if d.n > 1 else "")
             for penalty, d in diffs.items()]
    return Verdict(claim, all(below), "; ".join(parts) + (f" ({_seeds_text(points)})" if n > 1 else " (means)"),
                   tally=tally)


def noise_robustness(episodes: pd.DataFrame, profile: str = "default", seeds: Seeds = None) -> Verdict:
    """Claim 3: observed at 35 % error over observed at 10 %, per filter and level, paired by seed.

    On means only: a level holds where the PF's ratio is at least :data:`KEEPS_OBSERVING` and the EKF's below
    it; the intervals shown are each ratio's own bootstrap interval, uncorrected, and no significance is counted.
    """
    base = points_at(episodes, profile, BASE_RATE, seeds)
    noisy = points_at(episodes, profile, NOISY_RATE, seeds)
    claim = "at 35 % observation error the PF controller keeps observing fire, the EKF controller's count drops"
    ratios: dict[tuple[str, str], Paired] = {}
    for key in noisy:
        if key[0] == "dqn" and key in base:
            ratios[key[1], key[2]] = paired_ratio(*_pair(noisy[key], base[key], "fire_cells_observed"))
    levels = sorted({p for f, p in ratios if ("ekf", p) in ratios and ("pf", p) in ratios})
    if not levels:
        return Verdict(claim, None, "needs both DQN controllers at 10 % and 35 % error (sweeps/fig6.yaml)")
    keeps = [ratios["pf", p].estimate >= KEEPS_OBSERVING and ratios["ekf", p].estimate < ratios["pf", p].estimate
             for p in levels]

    def text(r: Paired) -> str:
        return f"{r.estimate:.0%}" + (f" [{r.lo:.0%}, {r.hi:.0%}]" if r.n > 1 else "")

    detail = "; ".join(f"{p}: PF keeps {text(ratios['pf', p])}, EKF {text(ratios['ekf', p])}" for p in levels)
    tally = Tally(len(levels), sum(keeps), f"levels where the PF keeps >= {KEEPS_OBSERVING:.0%} and the EKF less")
    return Verdict(claim, all(keeps), detail + f" (observed at 35 % over at 10 %, same seeds; 'keeps': >= "
                                               f"{KEEPS_OBSERVING:.0%} on means)", tally=tally)


def against_family(episodes: pd.DataFrame, family: str = "dqn_wfmon", reference: str = "dqn",
                   profile: str = "default", seeds: Seeds = None) -> list[Verdict]:
    """``family``'s point against ``reference``'s at the same filter and penalty, per filter, paired by seed.

    A (level, panel) pair is dominated when ``family``'s point flies over no more fire cells on average and is
    better on the panel's metric (:func:`wfmon.stats.dominates`); significant under a test when its p-value
    survives Holm's step-down over the filter's pairs at 5 % (one candidate per pair: no Bonferroni).
    """
    points = points_at(episodes, profile, BASE_RATE, seeds)
    who = _family_name(family)
    out = []
    for filt in FILTERS:
        levels = sorted(k[2] for k in points if k[:2] == (family, filt) and (reference, filt, k[2]) in points)
        claim = f"{who} + {filt.upper()} dominates {_family_name(reference)} + {filt.upper()} " \
                f"at the same penalty on every metric"
        if not levels:
            out.append(Verdict(claim, None, f"needs {who} + {filt.upper()} and {reference} + {filt.upper()} at a "
                                            f"common penalty level"))
            continue
        results, names = [], []
        for level in levels:
            mine, base = points[family, filt, level], points[reference, filt, level]
            for column, higher, name in PANELS:
                if not (np.isfinite(mine[column]).any() and np.isfinite(base[column]).any()):
                    continue
                results.append(dominates(*_pair(mine, base, "fire_cells_flown_over", column),
                                         higher_is_better=higher))
                names.append(f"{level} ({name}; {_signed(results[-1].metric, column)}, flown over "
                             f"{results[-1].flown.estimate:+.0f})")
        if not results:
            out.append(Verdict(claim, None, f"{who} + {filt.upper()} and {reference} + {filt.upper()} share no seed "
                                            f"with a finite metric"))
            continue
        dominated = [r.on_means for r in results]
        tally = _tally(dominated, "(penalty level, panel) pairs dominated", _n_seeds(points),
                       lambda test: [_nan_as_one(r.p(test)) for r in results], sum(r.significant for r in results),
                       f"Holm over {len(results)} pairs")
        misses = [name for name, ok in zip(names, dominated, strict=True) if not ok]
        detail = f"{_seeds_text(points)}; levels {', '.join(levels)}" + ("; not: " + "; ".join(misses) if misses
                                                                           else "")
        compared = [(f, filt, level) for level in levels for f in (family, reference)]
        out.append(Verdict(claim, all(dominated), detail, _short(points, compared), tally))
    return out


def keeps_observing(episodes: pd.DataFrame, family: str = "dqn_wfmon", profile: str = "default",
                    seeds: Seeds = None) -> Verdict:
    """Whether ``family`` keeps at least :data:`KEEPS_OBSERVING` of its observed cells at 35 % error, at every
    filter and penalty level: observed at 35 % over observed at 10 %, paired by seed, on means (the intervals
    shown are each ratio's own bootstrap interval, uncorrected)."""
    base = points_at(episodes, profile, BASE_RATE, seeds)
    noisy = points_at(episodes, profile, NOISY_RATE, seeds)
    who = _family_name(family)
    claim = f"at 35 % observation error {who} keeps >= {KEEPS_OBSERVING:.0%} of its observed cells at 10 %"
    ratios = {(k[1], k[2]): paired_ratio(*_pair(noisy[k], base[k], "fire_cells_observed"))
              for k in sorted(noisy) if k[0] == family and k in base}
    if not ratios:
        return Verdict(claim, None, f"needs {who} at 10 % and 35 % error (sweeps/fig6.yaml)")
    keeps = [r.estimate >= KEEPS_OBSERVING for r in ratios.values()]
    detail = "; ".join(f"{f.upper()} {p}: {r.estimate:.0%}" + (f" [{r.lo:.0%}, {r.hi:.0%}]" if r.n > 1 else "")
                       for (f, p), r in ratios.items())
    tally = Tally(len(ratios), sum(keeps), f"(filter, level) points keeping >= {KEEPS_OBSERVING:.0%}")
    unpaired = [f"{k[1].upper()} {k[2]}" for k in sorted(base) if k[0] == family and k not in noisy]
    no_filter = [f.upper() for f in FILTERS if not any(k[:2] == (family, f) for k in base)]
    most = max(r.n for r in ratios.values())
    short = [f"{f.upper()} {p} ({r.n})" for (f, p), r in ratios.items() if r.n < most]
    partial = _partly(unpaired and f"not flown at 35 %: {', '.join(unpaired)}",
                      no_filter and f"no {' or '.join(no_filter)} points",
                      short and f"paired on fewer than {most} seeds: {', '.join(short)}")
    return Verdict(claim, all(keeps), f"{detail} (observed at 35 % over at 10 %, same seeds; {_seeds_text(noisy)})",
                   partial, tally)


def check_claims(episodes: pd.DataFrame, profile: str = "default", seeds: Seeds = None) -> list[Verdict]:
    """The paper's claims (dominance of its three baselines, the PF map, noise), then dominance of our other
    baselines (``receding_horizon_reward``), which the paper did not run; on ``seeds`` (:data:`Seeds`)."""
    return [*dominance(episodes, profile, seeds), pf_map_better(episodes, profile, seeds),
            noise_robustness(episodes, profile, seeds), *dominance(episodes, profile, seeds, against=EXTRA_BASELINES)]


def ablation_claims(episodes: pd.DataFrame, profile: str = "default", seeds: Seeds = None) -> list[Verdict]:
    """Claim 1 for every other DQN family present (``dqn_<label>``: earlier or ablated policies), but ours
    (:data:`OURS`, :func:`ours_claims`)."""
    families = sorted({c for c in episodes.controller.unique() if c.startswith("dqn_") and c not in OURS})
    return [v for family in families for v in dominance(episodes, profile, seeds, family)]


def ours_claims(episodes: pd.DataFrame, profile: str = "default", seeds: Seeds = None) -> list[Verdict]:
    """The wfmon DQN's verdicts, where it flew: claim 1 for it (every baseline point, every panel), against the
    paper-procedure DQN of the same filter and penalty (:func:`against_family`), and its noise claim at 35 %
    (:func:`keeps_observing`)."""
    out = []
    for family in OURS:
        if family in set(episodes.controller):
            out += [*dominance(episodes, profile, seeds, family),
                    *against_family(episodes, family, "dqn", profile, seeds),
                    keeps_observing(episodes, family, profile, seeds)]
    return out


CLAIMS_NOTE = ("\"here\" and \"on means\" are on means. Significant: a two-sided p-value at most 5 % after the "
               "correction named (Bonferroni over the front's DQN points, Holm over the pairs), under the "
               "paired t test, the Wilcoxon signed-rank test and the percentile bootstrap. Uncorrected: bootstrap "
               "intervals excluding zero, each alone. Each row is its own family.\n")


def claims_markdown(verdicts: list[Verdict], paper: list[Verdict] | None = None) -> str:
    """A markdown table of verdicts; with ``paper``, the same tests on the paper's own points beside them."""
    mark = {True: "holds", False: "fails", None: "not yet tested"}
    tests = " / ".join(TEST_NAMES[t] for t in TESTS)
    head = (f"| the paper's claim | here | on means | significant: {tests} | correction | bootstrap, uncorrected "
            f"| on what |" + (" paper's data |" if paper else ""))
    lines = [head, "|---|---|---|---|---|---|---|" + ("---|" if paper else "")]
    for i, v in enumerate(verdicts):
        here = mark[v.holds] + (f" (partial: {v.partial})" if v.partial and v.holds is not None else "")
        t = v.tally
        on_means = f"{t.on_means} of {t.of}" if t else ""
        significant = "" if t is None else "on means only" if t.significant is None else \
            " / ".join(str(k) for k in t.significant) + f" of {t.of}"
        correction = "" if t is None else t.correction
        alone = "" if t is None or t.uncorrected is None else f"{t.uncorrected} of {t.of}"
        theirs = paper[i] if paper else None
        extra = "" if theirs is None else (" not in the paper |" if theirs.holds is None
                                           else f" {mark[theirs.holds]}: {theirs.evidence} |")
        lines.append(f"| {v.claim} | {here} | {on_means} | {significant} | {correction} | {alone} | {v.detail} |"
                     f"{extra}")
    return "\n".join(lines) + "\n\n" + CLAIMS_NOTE


SCALING_NAMES = {**FAMILY_NAMES, "dqn": "DQN (trained with 2)"}
"""The scaling table's column names: there the paper-procedure DQN is the one trained with two aircraft."""


def scaling_dominance(episodes: pd.DataFrame, key: str = "aircraft.count", against: tuple[str, ...] =
                      ("receding_horizon",), profile: str = "default", seeds: Seeds = None) -> pd.DataFrame:
    """At each value of ``key`` (each aircraft count), which DQN controller dominates the ``against`` points.

    One row per (value, DQN controller and filter, panel): of the baseline points flown at that value, how many
    some DQN point of that controller and filter dominates on means (:func:`wfmon.stats.dominates`: no more fire
    cells flown over, better on the panel), and how many significantly under each of :data:`wfmon.stats.TESTS`
    after claim 1's correction, applied per value and controller: Bonferroni over its DQN points, Holm over its
    (baseline point, panel) pairs. Every comparison is paired on the seeds both flew.
    """
    rows = []
    for value, at in episodes.groupby(key, sort=True):
        points = points_at(at, profile, BASE_RATE, seeds)
        baselines = [k for k in points if k[0] in against]
        families = sorted({(k[0], k[1]) for k in points if k[0].startswith("dqn")})
        for family, filt in families:
            dqn = [k for k in points if (k[0], k[1]) == (family, filt)]
            pairs, results = _front(points, dqn, baselines)
            p = {test: holm([_pair_p(rs, test) for rs in results]) if results else [] for test in TESTS}
            for column, _, name in PANELS:
                mine = [i for i, pair in enumerate(pairs) if pair[1] == column]
                if not mine:
                    continue
                rows.append({key: value, "controller": family, "filter": filt, "panel": name,
                             "dqn_levels": " ".join(sorted(k[2] for k in dqn)),
                             "baseline_points": " ".join(_label(pairs[i][0]) for i in mine), "of": len(mine),
                             "on_means": sum(any(r.on_means for _, r in results[i]) for i in mine),
                             **{f"significant_{test}": int(sum(p[test][i] <= ALPHA for i in mine)) for test in TESTS},
                             "seeds": _n_seeds(points)})
    return pd.DataFrame(rows)


def scaling_markdown(table: pd.DataFrame, key: str = "aircraft.count") -> str:
    """:func:`scaling_dominance` as one markdown table per panel: a row per value of ``key``, a column per DQN
    controller, each cell ``dominated on means / of`` and the significant counts."""
    if table.empty:
        return "No value of the key has both a DQN controller's and a receding-horizon point.\n"
    tests = " / ".join(TEST_NAMES[t] for t in TESTS)
    out = []
    for panel, rows in table.groupby("panel", sort=False):
        columns = sorted({(c, f) for c, f in zip(rows.controller, rows["filter"], strict=True)})
        head = [f"{SCALING_NAMES.get(c, c)} + {f.upper()}" for c, f in columns]
        lines = [f"### {panel} against fire cells flown over", "",
                 f"| {key} | " + " | ".join(head) + " |", "|---|" + "---|" * len(head)]
        for value, at in rows.groupby(key, sort=True):
            cells = []
            for c, f in columns:
                r = at[(at.controller == c) & (at["filter"] == f)]
                if r.empty:
                    cells.append("not flown")
                    continue
                r = r.iloc[0]
                sig = " / ".join(str(r[f"significant_{t}"]) for t in TESTS)
                cells.append(f"{r.on_means} of {r.of} ({sig})")
            lines.append(f"| {value} | " + " | ".join(cells) + " |")
        out.append("\n".join(lines))
    n = int(table.seeds.max())
    return ("\n\n".join(out) + f"\n\nEach cell: of the receding-horizon points flown at that count, how many some "
            f"point of the column's controller dominates on means (no more fire cells flown over, better on the "
            f"panel), and in brackets how many significantly ({tests}; Bonferroni over the controller's points, "
            f"Holm over its pairs at that count, 5 %). Paired on up to {n} seeds.\n")
