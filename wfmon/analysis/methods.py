"""Verdicts about training methods: each method point is several networks, judged as the analysis plan says.

A *method point* is a filter at a penalty level trained by ``train=paper``; its *networks* are the runs of the
plan's training seeds, each flown on the test seeds as a point of its own (``sweeps/networks.yaml``). Every
estimate here averages over the networks and the seeds, and its 95 % interval comes from the two-level bootstrap
of :mod:`wfmon.stats` (networks resampled, then seeds, one draw of the seeds for every network and the baseline).

- :func:`method_dominance`: claim 1. A method point dominates a baseline point on a panel on means when, averaged
  over its networks, it flies over no more fire cells and is better on the panel's metric; significantly when the
  panel difference's two-level p-value survives Bonferroni over the filter's points and Holm over its 21 pairs.
  Beside it: how many of the point's networks dominate the pair alone, the probability that one of its networks
  beats the baseline on a seed (rliable's probability of improvement, the seeds as tasks), and the same count
  under the networks' t test.
- :func:`method_map_claim`: claim 2, PF networks against EKF networks at each level, each side resampled on its
  own, the seeds once for both; Holm over the levels.
- :func:`method_noise_claim`: claim 3, each network's observed cells at 35 % over those at 10 % on the same seeds,
  averaged over networks.

Nothing here chooses: the points, the networks, the metrics, the tests and the corrections are the plan's
(:mod:`wfmon.analysis.plan`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from wfmon.analysis.claims import map_error, points_at
from wfmon.analysis.plan import Panel, Plan
from wfmon.stats import (
    MethodEstimate,
    bonferroni,
    holm,
    improvement_indicator,
    method_iqm,
    method_mean,
    method_ratio,
    methods_difference,
    methods_improvement,
    probability_of_improvement,
    t_critical,
)

METHOD_TESTS = ("two_level", "network_t")
"""The method-level tests, in the order reported: the two-level bootstrap (the plan's) and the t test of the
networks' mean differences."""
TEST_NAMES = {"two_level": "two-level bootstrap", "network_t": "t over networks"}


def network_rows(episodes: pd.DataFrame, plan: Plan) -> pd.Series:
    """Which rows fly one of the plan's networks (a DQN whose policy file is a network of a method point)."""
    files = {f for profile in plan.training_seeds for nets in plan.networks(profile).values()
             for f in nets.values()}
    if "policy" not in episodes:
        return pd.Series(False, index=episodes.index)
    names = episodes["policy"].map(lambda p: Path(str(p)).name if p else "")
    return episodes.controller.eq("dqn") & names.isin(files)


@dataclass(frozen=True)
class Network:
    filter: str
    level: str
    seed: int  # its training seed
    rows: pd.DataFrame  # its episodes at one error rate, indexed by test seed


def networks_at(episodes: pd.DataFrame, plan: Plan, profile: str, rate: float, seeds: range
                ) -> dict[tuple[str, str], list[Network]]:
    """(filter, level) -> the networks of the plan flown under ``profile`` at image error ``rate`` on ``seeds``
    (those not flown there are absent), each network's rows indexed by test seed, with the comparison map error."""
    data = episodes[(episodes.profile == profile) & np.isclose(episodes.error_rate, rate)
                    & episodes.seed.isin(list(seeds)) & episodes.controller.eq("dqn")]
    names = data["policy"].map(lambda p: Path(str(p)).name if p else "")
    out: dict[tuple[str, str], list[Network]] = {}
    for point, files in plan.networks(profile).items():
        nets = []
        for seed, name in files.items():
            rows = data[names == name]
            if len(rows):
                rows = rows.assign(map_error=map_error(rows)).drop_duplicates("seed").set_index("seed").sort_index()
                nets.append(Network(point[0], point[1], seed, rows))
        if nets:
            out[point] = nets
    return out


def baselines_at(episodes: pd.DataFrame, plan: Plan, profile: str, rate: float, seeds: range
                 ) -> dict[tuple[str, str], pd.DataFrame]:
    """(controller, penalty) -> the plan's baseline point's rows under ``profile`` at ``rate`` on ``seeds``."""
    controllers = {c for c, _ in plan.baselines}
    data = episodes[episodes.controller.isin(controllers)]
    points = points_at(data, profile, rate, seeds)
    return {(c, p): points[c, "", p] for c, p in plan.baselines if (c, "", p) in points}


def _matrix(nets: list[Network], other: pd.DataFrame | None, *columns: str) -> tuple[np.ndarray, ...]:
    """Each column as ``(networks, seeds)`` on the seeds every network (and ``other``) flew with every column
    finite, then ``other``'s ``(seeds,)`` values of each column: one set of seeds for the whole comparison."""
    frames = [n.rows for n in nets] + ([other] if other is not None else [])
    common = frames[0].index
    for f in frames[1:]:
        common = common.intersection(f.index)
    ok = np.ones(len(common), dtype=bool)
    for f in frames:
        for c in columns:
            ok &= np.isfinite(f.loc[common, c].to_numpy(float))
    seeds = common[ok]
    out = [np.stack([n.rows.loc[seeds, c].to_numpy(float) for n in nets]) for c in columns]
    if other is not None:
        out += [other.loc[seeds, c].to_numpy(float) for c in columns]
    return tuple(out)


@dataclass(frozen=True)
class MethodPair:
    """One method point against one baseline point on one panel."""

    level: str
    networks: tuple[int, ...]  # the training seeds flown
    flown: MethodEstimate  # method minus baseline, fire cells flown over (lower is better)
    metric: MethodEstimate  # method minus baseline on the panel, signed so that > 0 is better for the method
    improvement: MethodEstimate  # P(a network beats the baseline on a seed), on the panel's metric

    @property
    def on_means(self) -> bool:
        return bool(self.flown.estimate <= 0 and self.metric.estimate > 0)

    @property
    def dominating_networks(self) -> int:
        """How many of the point's networks dominate the pair alone, on their own means."""
        return sum(f <= 0 and m > 0 for f, m in zip(self.flown.per_network, self.metric.per_network, strict=True))

    def p(self, test: str) -> float:
        """The panel difference's p-value under ``test`` (:data:`METHOD_TESTS`); 1 where it does not dominate on
        means (a candidate that does not dominate is never a significant one)."""
        if not self.on_means:
            return 1.0
        value = self.metric.p if test == "two_level" else self.metric.p_networks
        return 1.0 if np.isnan(value) else float(value)


@dataclass(frozen=True)
class PairVerdict:
    """A (baseline point, panel) pair of claim 1: every method point of the filter against it."""

    baseline: tuple[str, str]
    panel: Panel
    candidates: tuple[MethodPair, ...]
    p: dict[str, float] = field(default_factory=dict)  # per test: Bonferroni over the candidates, then Holm

    @property
    def on_means(self) -> bool:
        return any(c.on_means for c in self.candidates)

    @property
    def deciding(self) -> MethodPair:
        """The candidate the pair's verdict rests on: of those dominating on means, the one with the smallest
        two-level p-value; without one, of those flying over no more, the best on the metric; else the one flying
        over least."""
        winners = [c for c in self.candidates if c.on_means]
        if winners:
            return min(winners, key=lambda c: (c.p("two_level"), -c.metric.estimate))
        cheaper = [c for c in self.candidates if c.flown.estimate <= 0]
        if cheaper:
            return max(cheaper, key=lambda c: c.metric.estimate)
        return min(self.candidates, key=lambda c: c.flown.estimate)

    @property
    def share(self) -> tuple[int, int]:
        """How many of the deciding point's networks dominate the pair alone, of its networks."""
        return self.deciding.dominating_networks, len(self.deciding.networks)

    def significant(self, test: str, alpha: float) -> bool:
        return bool(self.p.get(test, 1.0) <= alpha)


@dataclass(frozen=True)
class MethodVerdict:
    """One method-level claim: its pairs (claim 1) or levels (claims 2 and 3), counted."""

    claim: str
    filter: str  # "" for a claim of both filters
    profile: str
    wind: str
    seeds: str
    of: int
    on_means: int
    significant: dict[str, int]  # per test of METHOD_TESTS, after the correction; {} for a claim on means only
    correction: str
    network_share: float  # the mean over the comparisons of the share of networks that hold alone (claim 1: of the
    every_network: int  # deciding point); and the comparisons that every such network holds alone
    improvement: float  # the mean probability of improvement over the comparisons (NaN where none applies)
    networks: str  # the networks flown per point
    detail: str
    partial: str = ""
    pairs: tuple[PairVerdict, ...] = ()

    @property
    def holds(self) -> bool:
        return self.on_means == self.of and self.of > 0


def _networks_text(nets: dict[tuple[str, str], list[Network]], plan: Plan, profile: str, filt: str | None) -> str:
    planned = len(plan.training_seeds[profile])
    return ", ".join(f"{f.upper()} {lv} {len(nets.get((f, lv), []))}/{planned}" for f in plan.filters
                     for lv in plan.levels if filt is None or f == filt)


def _short_points(nets: dict[tuple[str, str], list[Network]], plan: Plan, profile: str, filt: str | None,
                  seeds: range) -> str:
    """What a verdict lacks: planned networks not flown, and networks with fewer seeds than the set."""
    planned = plan.training_seeds[profile]
    missing, short = [], []
    for (f, lv) in [(f, lv) for f in plan.filters for lv in plan.levels if filt is None or f == filt]:
        flown = {n.seed: n for n in nets.get((f, lv), [])}
        missing += [f"{f.upper()} {lv} s{s}" for s in planned if s not in flown]
        short += [f"{f.upper()} {lv} s{s} ({len(n.rows)})" for s, n in flown.items() if len(n.rows) < len(seeds)]
    return "; ".join(x for x in (missing and f"networks not flown: {', '.join(missing)}",
                                 short and f"on fewer than {len(seeds)} seeds: {', '.join(short)}") if x)


def _label(baseline: tuple[str, str]) -> str:
    controller, penalty = baseline
    return controller if controller == "random" else f"{controller.replace('_', ' ')} {penalty}"


def method_dominance(episodes: pd.DataFrame, plan: Plan, profile: str, wind: str, seeds: range, seeds_name: str,
                     rate: float) -> list[MethodVerdict]:
    """Claim 1 at the method level, once per filter (see the module's docstring)."""
    nets = networks_at(episodes, plan, profile, rate, seeds)
    bases = baselines_at(episodes, plan, profile, rate, seeds)
    panels = plan.panels_with(wind)
    out = []
    for filt in plan.filters:
        claim = f"DQN + {filt.upper()} (the method, {len(plan.levels)} points) dominates every baseline on every metric"
        points = [(lv, nets[filt, lv]) for lv in plan.levels if (filt, lv) in nets]
        if not points or not bases:
            out.append(MethodVerdict(claim, filt, profile, wind, seeds_name, 0, 0, {}, "", float("nan"), 0,
                                     float("nan"), _networks_text(nets, plan, profile, filt),
                                     "needs the plan's networks and baselines flown (sweeps/networks.yaml)"))
            continue
        pairs, flown_memo = [], {}  # a point's flown-over difference, the same on every panel paired on its seeds
        for base, rows in bases.items():
            for panel in panels:
                if not np.isfinite(rows[panel.column].to_numpy(float)).any():
                    continue
                candidates = tuple(_method_pair(lv, level_nets, rows, plan, panel, flown_memo)
                                   for lv, level_nets in points)
                candidates = tuple(c for c in candidates if c is not None)
                if candidates:
                    pairs.append(PairVerdict(base, panel, candidates))
        p = {test: holm([float(bonferroni([c.p(test) for c in pair.candidates]).min()) for pair in pairs])
             for test in METHOD_TESTS}
        pairs = [PairVerdict(pair.baseline, pair.panel, pair.candidates, {t: float(p[t][i]) for t in METHOD_TESTS})
                 for i, pair in enumerate(pairs)]
        shares = [pair.share for pair in pairs]
        misses = [_miss(pair) for pair in pairs if not pair.on_means]
        out.append(MethodVerdict(
            claim, filt, profile, wind, seeds_name, len(pairs), sum(pair.on_means for pair in pairs),
            {t: sum(pair.significant(t, plan.alpha) for pair in pairs) for t in METHOD_TESTS},
            f"Bonferroni over {len(points)} points, Holm over {len(pairs)} pairs",
            float(np.mean([k / n for k, n in shares])), sum(k == n for k, n in shares),
            float(np.mean([pair.deciding.improvement.estimate for pair in pairs])),
            _networks_text(nets, plan, profile, filt),
            "not: " + "; ".join(misses) if misses else "every pair on means",
            _short_points(nets, plan, profile, filt, seeds), tuple(pairs)))
    return out


def _method_pair(level: str, nets: list[Network], base: pd.DataFrame, plan: Plan, panel: Panel,
                 flown_memo: dict | None = None) -> MethodPair | None:
    flown, metric, base_flown, base_metric = _matrix(nets, base, plan.flown_over, panel.column)
    if flown.shape[1] == 0:
        return None
    signed = 1.0 if panel.higher_is_better else -1.0
    kwargs = {"seed": plan.bootstrap_seed, "resamples": plan.resamples}
    better = improvement_indicator(metric, base_metric[None, :], panel.higher_is_better)
    difference = flown - base_flown[None, :]
    key = (difference.shape, difference.tobytes())
    memo = {} if flown_memo is None else flown_memo
    if key not in memo:
        memo[key] = method_mean(difference, **kwargs)
    return MethodPair(level, tuple(n.seed for n in nets), memo[key],
                      method_mean(signed * (metric - base_metric[None, :]), **kwargs,
                                  corrected_level=1.0 - plan.alpha / plan.comparisons),
                      probability_of_improvement(better, **kwargs))


def _digits(column: str) -> int:
    return 3 if column.startswith("wind") else 0


def _miss(pair: PairVerdict) -> str:
    c = pair.deciding
    d = _digits(pair.panel.column)
    word = "better" if c.metric.estimate > 0 else "worse"
    metric = c.metric if c.metric.estimate > 0 else c.metric.negated()
    return (f"{_label(pair.baseline)} ({pair.panel.name.replace('_', ' ')}; {c.level}: {word} by "
            f"{metric.text(d).lstrip('+')}, flown over {c.flown.text(0)}; "
            f"{c.dominating_networks} of {len(c.networks)} networks dominate)")


def method_map_claim(episodes: pd.DataFrame, plan: Plan, profile: str, seeds: range, seeds_name: str,
                     rate: float) -> MethodVerdict:
    """Claim 2 at the method level: at each level, PF networks' own map error minus EKF networks', paired by seed;
    a level holds where the PF's mean over networks is below the EKF's; significant after Holm over the levels."""
    nets = networks_at(episodes, plan, profile, rate, seeds)
    claim = "the PF's map error is below the EKF's (the method)"
    levels = [lv for lv in plan.levels if ("ekf", lv) in nets and ("pf", lv) in nets]
    if not levels:
        return MethodVerdict(claim, "", profile, "", seeds_name, 0, 0, {}, "", float("nan"), 0, float("nan"),
                             _networks_text(nets, plan, profile, None), "needs EKF and PF networks at a level")
    kwargs = {"seed": plan.bootstrap_seed, "resamples": plan.resamples}
    diffs, better = {}, {}
    for lv in levels:
        pf, ekf = nets["pf", lv], nets["ekf", lv]
        both = _matrix(pf + ekf, None, plan.map_column)[0]
        a, b = both[:len(pf)], both[len(pf):]
        diffs[lv] = methods_difference(a, b, **kwargs)
        better[lv] = methods_improvement(a, b, higher_is_better=False, **kwargs)
    below = {lv: d.estimate < 0 for lv, d in diffs.items()}
    significant = {}
    for test in METHOD_TESTS:
        p = [(d.p if test == "two_level" else d.p_networks) if below[lv] else 1.0 for lv, d in diffs.items()]
        significant[test] = int(np.count_nonzero(holm(np.nan_to_num(p, nan=1.0)) <= plan.alpha))
    shares = [float(np.mean(np.asarray(d.per_network) < 0)) for d in diffs.values()]
    detail = "; ".join(f"{lv}: PF - EKF {d.text(0)}, P(PF network better) {better[lv].estimate:.2f} "
                       f"[{better[lv].lo:.2f}, {better[lv].hi:.2f}]" for lv, d in diffs.items())
    return MethodVerdict(claim, "", profile, "", seeds_name, len(diffs), sum(below.values()), significant,
                         f"Holm over {len(diffs)} levels", float(np.mean(shares)),
                         sum(s == 1.0 for s in shares), float(np.mean([b.estimate for b in better.values()])),
                         _networks_text(nets, plan, profile, None), detail,
                         _short_points(nets, plan, profile, None, seeds))


def method_noise_claim(episodes: pd.DataFrame, plan: Plan, profile: str, seeds: range, seeds_name: str
                       ) -> MethodVerdict:
    """Claim 3 at the method level: per filter and level, each network's observed cells at the noisy rate over
    those at the base rate on the same seeds, averaged over networks; a level holds where the PF's ratio is at
    least the plan's ``keeps`` and the EKF's below the PF's (on means: no test)."""
    base_rate, noisy_rate = plan.noise_rates
    base = networks_at(episodes, plan, profile, base_rate, seeds)
    noisy = networks_at(episodes, plan, profile, noisy_rate, seeds)
    claim = (f"at {noisy_rate * 100:.0f} % observation error the PF controller keeps observing fire, the EKF "
             f"controller's count drops (the method)")
    kwargs = {"seed": plan.bootstrap_seed, "resamples": plan.resamples}
    ratios: dict[tuple[str, str], MethodEstimate] = {}
    for point in base:
        if point not in noisy:
            continue
        pairs = [(b, n) for b in base[point] for n in noisy[point] if b.seed == n.seed]
        if not pairs:
            continue
        common = pairs[0][0].rows.index
        for b, n in pairs:
            common = common.intersection(b.rows.index).intersection(n.rows.index)
        low = np.stack([b.rows.loc[common, "fire_cells_observed"].to_numpy(float) for b, _ in pairs])
        high = np.stack([n.rows.loc[common, "fire_cells_observed"].to_numpy(float) for _, n in pairs])
        if len(common):
            ratios[point] = method_ratio(high, low, **kwargs)
    levels = [lv for lv in plan.levels if ("ekf", lv) in ratios and ("pf", lv) in ratios]
    if not levels:
        return MethodVerdict(claim, "", profile, "", seeds_name, 0, 0, {}, "", float("nan"), 0, float("nan"),
                             _networks_text(noisy, plan, profile, None),
                             f"needs EKF and PF networks at {base_rate * 100:.0f} % and {noisy_rate * 100:.0f} % error")
    keeps = [ratios["pf", lv].estimate >= plan.keeps and ratios["ekf", lv].estimate < ratios["pf", lv].estimate
             for lv in levels]
    shares = [float(np.mean(np.asarray(ratios["pf", lv].per_network) >= plan.keeps)) for lv in levels]

    def text(r: MethodEstimate) -> str:
        spread = ", ".join(f"{v:.0%}" for v in r.per_network)
        return f"{r.estimate:.0%} [{r.lo:.0%}, {r.hi:.0%}] (networks: {spread})"

    detail = "; ".join(f"{lv}: PF keeps {text(ratios['pf', lv])}, EKF {text(ratios['ekf', lv])}" for lv in levels)
    return MethodVerdict(claim, "", profile, "", seeds_name, len(levels), sum(keeps), {},
                         f"on means; 'keeps': >= {plan.keeps * 100:.0f} %", float(np.mean(shares)),
                         sum(s == 1.0 for s in shares), float("nan"), _networks_text(noisy, plan, profile, None),
                         detail, _short_points(noisy, plan, profile, None, seeds))


POINT_COLUMNS = ("fire_cells_flown_over", "fire_cells_observed", "map_error", "belief_map_error", "wind_error_mean",
                 "wind_error")
"""The metrics of :func:`method_points`: the cells flown over, Fig. 3's panels (both wind readings) and the
belief's own map."""


POINT_TABLE = ("profile", "filter", "level", "error_rate", "metric", "networks", "training_seeds", "seeds", "mean",
               "mean_lo", "mean_hi", "iqm", "iqm_lo", "iqm_hi", "network_means")
BASELINE_TABLE = ("profile", "controller", "penalty", "metric", "seeds", "mean", "mean_lo", "mean_hi")


def method_points(episodes: pd.DataFrame, plan: Plan, profile: str, seeds: range, rate: float) -> pd.DataFrame:
    """Every method point's metrics, one row per (filter, level, metric): the mean over networks and seeds and
    the interquartile mean of every (network, seed) value, each with its two-level 95 % interval, and each
    network's own mean (``network_means``, in training-seed order)."""
    kwargs = {"seed": plan.bootstrap_seed, "resamples": plan.resamples}
    rows = []
    for (filt, level), nets in networks_at(episodes, plan, profile, rate, seeds).items():
        for column in POINT_COLUMNS:
            (values,) = _matrix(nets, None, column)
            if values.shape[1] == 0:
                continue
            mean, iqm = method_mean(values, **kwargs), method_iqm(values, **kwargs)
            rows.append({"profile": profile, "filter": filt, "level": level, "error_rate": rate, "metric": column,
                         "networks": mean.networks, "training_seeds": " ".join(str(n.seed) for n in nets),
                         "seeds": mean.seeds, "mean": mean.estimate, "mean_lo": mean.lo, "mean_hi": mean.hi,
                         "iqm": iqm.estimate, "iqm_lo": iqm.lo, "iqm_hi": iqm.hi,
                         "network_means": " ".join(f"{v:.6g}" for v in mean.per_network)})
    return pd.DataFrame(rows, columns=POINT_TABLE)


def pair_rows(verdict: MethodVerdict) -> list[dict]:
    """A claim-1 verdict's pairs, one row per (baseline point, panel, method point): the differences with their
    intervals and p-values, the pair's corrected p-values, the networks dominating alone and the probability of
    improvement (``method_pairs.csv``)."""
    out = []
    for pair in verdict.pairs:
        deciding = pair.deciding
        for c in pair.candidates:
            out.append({
                "profile": verdict.profile, "wind": verdict.wind, "seeds": verdict.seeds, "filter": verdict.filter,
                "baseline": _label(pair.baseline), "panel": pair.panel.name, "column": pair.panel.column,
                "level": c.level, "deciding": c is deciding, "networks": len(c.networks),
                "flown_over": c.flown.estimate, "flown_over_lo": c.flown.lo, "flown_over_hi": c.flown.hi,
                "better_by": c.metric.estimate, "better_by_lo": c.metric.lo, "better_by_hi": c.metric.hi,
                "better_by_lo_corrected": c.metric.lo_corrected, "better_by_hi_corrected": c.metric.hi_corrected,
                "p_two_level": c.metric.p, "p_network_t": c.metric.p_networks, "on_means": c.on_means,
                "dominating_networks": c.dominating_networks,
                "probability_of_improvement": c.improvement.estimate,
                "probability_of_improvement_lo": c.improvement.lo, "probability_of_improvement_hi": c.improvement.hi,
                "pair_on_means": pair.on_means,
                **{f"pair_p_{t}": pair.p[t] for t in METHOD_TESTS},
                "network_better_by": " ".join(f"{v:.6g}" for v in c.metric.per_network),
                "network_flown_over": " ".join(f"{v:.6g}" for v in c.flown.per_network)})
    return out


@dataclass(frozen=True)
class MethodAnalysis:
    """Everything the plan asks, on the flights there are: verdicts, their pairs' rows, the method points."""

    plan: Plan
    verdicts: tuple[MethodVerdict, ...]
    points: pd.DataFrame  # method_points of every profile, test seeds, the base rate
    baselines: pd.DataFrame  # baseline_points of every profile, likewise

    def headline(self) -> list[MethodVerdict]:
        return [v for v in self.verdicts if v.profile == self.plan.primary and v.seeds == seeds_name(
            self.plan.test_seeds, "test") and v.wind in ("", self.plan.wind_primary)]


def seeds_name(seeds: range, what: str) -> str:
    return f"{what} seeds {seeds.start}-{seeds[-1]}"


def analyse(episodes: pd.DataFrame, plan: Plan) -> MethodAnalysis:
    """The plan applied: per profile (primary first), per seed set (the test seeds; the confirmation seeds where
    any were flown), claim 1 under each wind reading (primary first), then claims 2 and 3."""
    base_rate = plan.noise_rates[0]
    verdicts, points, bases = [], [], []
    for profile in plan.profiles:
        sets = [(plan.test_seeds, seeds_name(plan.test_seeds, "test"))]
        if episodes.seed.isin(list(plan.confirmation_seeds)).any():
            sets.append((plan.confirmation_seeds, seeds_name(plan.confirmation_seeds, "confirmation")))
        for seeds, name in sets:
            for wind in (plan.wind_primary, plan.wind_secondary):
                verdicts += method_dominance(episodes, plan, profile, wind, seeds, name, base_rate)
            verdicts.append(method_map_claim(episodes, plan, profile, seeds, name, base_rate))
            verdicts.append(method_noise_claim(episodes, plan, profile, seeds, name))
        points.append(method_points(episodes, plan, profile, plan.test_seeds, base_rate))
        bases.append(baseline_points(episodes, plan, profile, plan.test_seeds, base_rate))
    return MethodAnalysis(plan, tuple(verdicts), pd.concat(points, ignore_index=True),
                          pd.concat(bases, ignore_index=True))


def baseline_points(episodes: pd.DataFrame, plan: Plan, profile: str, seeds: range, rate: float) -> pd.DataFrame:
    """Every baseline point's metrics, one row per (controller, penalty, metric): the mean over the seeds and its
    95 % t interval (a baseline is no training method: one episode a seed)."""
    rows = []
    for (controller, penalty), frame in baselines_at(episodes, plan, profile, rate, seeds).items():
        for column in POINT_COLUMNS:
            values = frame[column].to_numpy(float)
            values = values[np.isfinite(values)]
            if not len(values):
                continue
            half = float(t_critical(np.array(len(values))) * values.std(ddof=1) / np.sqrt(len(values))) \
                if len(values) > 1 else float("nan")
            mean = float(values.mean())
            rows.append({"profile": profile, "controller": controller, "penalty": penalty, "metric": column,
                         "seeds": len(values), "mean": mean, "mean_lo": mean - half, "mean_hi": mean + half})
    return pd.DataFrame(rows, columns=BASELINE_TABLE)


def _wind_name(plan: Plan, wind: str) -> str:
    if not wind:
        return ""
    role = "primary" if wind == plan.wind_primary else "secondary"
    return f"wind error {'as the time mean' if wind.endswith('_mean') else 'at the end'} ({role}, `{wind}`)"


def verdict_row(v: MethodVerdict, plan: Plan, commit: str) -> dict:
    """A method verdict as a ``claims.csv`` row (beside the single networks' rows: ``unit`` tells them apart)."""
    return {"set": f"Profile {v.profile}", "seeds": v.seeds, "dqn_points": "method points (the plan)",
            "claim": v.claim, "holds": v.holds if v.of else None, "of": v.of or None, "on_means": v.on_means if v.of
            else None, "unit": "method", "wind": v.wind,
            **{f"significant_{t}": v.significant.get(t) for t in METHOD_TESTS},
            "correction": v.correction, "network_share": v.network_share, "every_network": v.every_network if v.of
            else None, "probability_of_improvement": v.improvement, "networks": v.networks, "partial": v.partial,
            "profile_role": "primary" if v.profile == plan.primary else "secondary", "plan": commit}


def method_markdown(analysis: MethodAnalysis, commit: str) -> str:
    """The method-level verdicts as markdown: the headline first, then the secondary readings, then the pairs of
    every claim-1 verdict."""
    plan = analysis.plan
    tests = " / ".join(TEST_NAMES[t] for t in METHOD_TESTS)
    out = [f"# Verdicts about the methods (the analysis plan)\n\nThe plan: `{plan.path.name}`"
           + (f", commit {commit}" if commit else "") + ". Each method point is its `train=paper` networks, one per "
           "training seed, each flown on the same seeds; every estimate averages over networks and seeds, every "
           "interval is the two-level bootstrap's (networks, then seeds), 95 %. Significant: a pair's p-value at "
           f"most {plan.alpha:g} after Bonferroni over the filter's points and Holm over its pairs, under the "
           f"{tests}. Share: of the deciding point's networks, how many dominate the pair alone. P(improvement): "
           "that one of its networks beats the baseline on a seed.\n"]
    head = (f"| claim | reading | holds | on means | significant: {tests} | correction | share of networks | "
            f"every network | P(improvement) | networks | partial |\n|---|---|---|---|---|---|---|---|---|---|---|")
    groups: dict[tuple[str, str], list[MethodVerdict]] = {}
    for v in analysis.verdicts:
        groups.setdefault((v.profile, v.seeds), []).append(v)
    for (profile, seeds), verdicts in groups.items():
        role = "primary" if profile == plan.primary else "secondary"
        out.append(f"## Profile `{profile}` ({role}), {seeds}\n\n{head}")
        for v in verdicts:
            sig = " / ".join(str(v.significant.get(t, "")) for t in METHOD_TESTS) if v.significant else "on means only"
            share = "" if np.isnan(v.network_share) else f"{v.network_share:.0%}"
            improvement = "" if np.isnan(v.improvement) else f"{v.improvement:.2f}"
            holds = "not yet tested" if not v.of else "holds" if v.holds else "fails"
            out.append(f"| {v.claim} | {_wind_name(plan, v.wind)} | {holds} | {v.on_means} of {v.of} | {sig} | "
                       f"{v.correction} | {share} | {v.every_network} of {v.of} | {improvement} | {v.networks} | "
                       f"{v.partial} |")
        out.append("")
        for v in verdicts:
            if v.pairs:
                out.append(f"{v.claim}, {_wind_name(plan, v.wind)}:\n\n{_pairs_markdown(v)}")
            elif v.of:
                out.append(f"{v.claim}: {v.detail}\n")
    return "\n".join(out) + "\n"


def _pairs_markdown(v: MethodVerdict) -> str:
    lines = ["| baseline point | panel | deciding point | better by [95 %] | flown over [95 %] | networks dominating "
             "alone | P(improvement) [95 %] | corrected p: two-level / t | dominated |",
             "|---|---|---|---|---|---|---|---|---|"]
    for pair in v.pairs:
        c = pair.deciding
        d = _digits(pair.panel.column)
        lines.append(f"| {_label(pair.baseline)} | {pair.panel.name.replace('_', ' ')} | {c.level} | "
                     f"{c.metric.text(d)} | {c.flown.text(0)} | {c.dominating_networks} of {len(c.networks)} | "
                     f"{c.improvement.estimate:.2f} [{c.improvement.lo:.2f}, {c.improvement.hi:.2f}] | "
                     f"{pair.p['two_level']:.2g} / {pair.p['network_t']:.2g} | "
                     f"{'yes' if pair.on_means else 'no'} |")
    return "\n".join(lines) + "\n"


def method_summary(analysis: MethodAnalysis, profile: str) -> pd.DataFrame:
    """The method points and baselines of ``profile`` as a summary frame (``mean_<metric>``, ``ci95_<metric>``, ``n``)
    that the fidelity table reads (:func:`wfmon.analysis.fidelity.fidelity_points`): a DQN point is its mean over
    networks, its half-width half its two-level interval; the wind error is the plan's primary reading."""
    plan = analysis.plan
    rename = {"fire_cells_flown_over": "fire_cells_flown_over", "fire_cells_observed": "fire_cells_observed",
              "map_error": "passive_map_error", "belief_map_error": "belief_map_error",
              plan.wind_primary: "wind_error"}
    points = analysis.points[analysis.points.profile == profile].assign(controller="dqn")
    bases = analysis.baselines[analysis.baselines.profile == profile].rename(columns={"penalty": "level"})
    rows = []
    for frame in (points, bases.assign(filter="ekf")):
        for (controller, filt, level), part in frame.groupby(["controller", "filter", "level"], sort=True):
            row = {"controller": controller, "filter": filt, "penalty": level, "error_rate": plan.noise_rates[0],
                   "n": int(part.seeds.min())}
            for r in part.itertuples(index=False):
                if r.metric in rename:
                    row[f"mean_{rename[r.metric]}"] = r.mean
                    row[f"ci95_{rename[r.metric]}"] = (r.mean_hi - r.mean_lo) / 2
            rows.append(row)
    return pd.DataFrame(rows)
