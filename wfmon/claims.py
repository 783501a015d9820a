"""The paper's three claims, checked against a results summary (``wfmon plot`` writes them to ``claims.md``).

1. Both DQN controllers dominate every baseline on every metric (Fig. 3): in each
   panel (observed, map error, wind error against fire cells flown over), every
   baseline point has a DQN point that flies over no more fire and is at least
   as good on the panel's metric.
2. The particle filter's map is better than the EKF's: at each penalty level,
   DQN + PF's map error is below DQN + EKF's.
3. With 35 % observation error the PF controller keeps observing fire while the
   EKF controller's count drops (Fig. 6): observed at 35 % over observed at 10 %,
   per filter and penalty level.

Comparisons are of means over the seeds; each verdict lists the numbers it rests on.
A missed dominance pair is also marked "within the CIs" when the baseline's edge
over the best cheaper DQN point is smaller than their combined 95 % confidence
half-widths (``sqrt(ci_b**2 + ci_d**2)``): a difference 20 seeds cannot resolve.
Map errors compare like with like: where a particle filter runs (passively beside
an EKF, or as the belief) its map is used, as in the paper's "EKF + PF" curve;
claim 2 compares the EKF's own map with the PF's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

BASELINES = ("random", "heuristic", "receding_horizon")
FILTERS = ("ekf", "pf")
PENALTIES = ("off", "low", "high")
PANELS = (("fire_cells_observed", +1, "observed"), ("map_error", -1, "map error"), ("wind_error", -1, "wind error"))
NOISY_RATE, BASE_RATE = 0.35, 0.10
KEEPS_OBSERVING = 0.9  # the PF "keeps observing": at least 90 % of its count at 10 % error


@dataclass(frozen=True)
class Verdict:
    claim: str
    holds: bool | None  # None: the results needed are not there
    evidence: str


def _points(summary: pd.DataFrame, profile: str, rate: float) -> pd.DataFrame:
    """One row per (controller, filter, penalty) at an error rate, with ``map_error`` the PF's map where one ran."""
    data = summary[(summary.profile == profile) & np.isclose(summary.error_rate, rate)].copy()
    nan = pd.Series(np.nan, index=data.index)
    passive = data.get("passive_map_error_mean", nan)
    data["map_error_mean"] = passive.where(passive.notna(), data.belief_map_error_mean)
    data["map_error_ci95"] = data.get("passive_map_error_ci95", nan).where(
        passive.notna(), data.get("belief_map_error_ci95", nan))
    return data


def _within_cis(baseline, best, column: str) -> bool:
    """Whether the gap between a baseline point and a DQN point is inside their combined 95 % CIs."""
    ci_b, ci_d = baseline.get(f"{column}_ci95", np.nan), best.get(f"{column}_ci95", np.nan)
    gap = abs(baseline[f"{column}_mean"] - best[f"{column}_mean"])
    return bool(np.isfinite(ci_b) and np.isfinite(ci_d) and gap <= np.hypot(ci_b, ci_d))


def _label(row) -> str:
    name = row.controller if row.controller != "dqn" else f"DQN + {row['filter'].upper()}"
    return f"{name} {row.penalty}"


def dominance(summary: pd.DataFrame, profile: str = "default") -> list[Verdict]:
    """Claim 1, once per DQN filter."""
    data = _points(summary, profile, BASE_RATE)
    baselines = data[data.controller.isin(BASELINES)]
    out = []
    for filt in FILTERS:
        dqn = data[(data.controller == "dqn") & (data["filter"] == filt)]
        claim = f"DQN + {filt.upper()} dominates every baseline on every metric"
        if dqn.empty or baselines.empty:
            out.append(Verdict(claim, None, f"needs DQN + {filt.upper()} and baseline results"))
            continue
        failures, ties, checked, missed = [], [], 0, 0
        for _, b in baselines.iterrows():
            cheaper = dqn[dqn.fire_cells_flown_over_mean <= b.fire_cells_flown_over_mean]
            lost = []
            for column, sign, name in PANELS:
                if not np.isfinite(b[f"{column}_mean"]):
                    continue
                checked += 1
                if cheaper[sign * (cheaper[f"{column}_mean"] - b[f"{column}_mean"]) >= 0].empty:
                    lost.append(name)
                    if len(cheaper) and _within_cis(b, cheaper.loc[(sign * cheaper[f"{column}_mean"]).idxmax()], column):
                        ties.append(f"{_label(b)} ({name})")
            if lost:
                missed += len(lost)
                failures.append(f"{_label(b)} ({', '.join(lost)})")
        levels = ", ".join(sorted(dqn.penalty))
        evidence = (f"{checked - missed} of {checked} (baseline point, panel) pairs dominated (DQN levels {levels})"
                    + ("; not: " + "; ".join(failures) if failures else "")
                    + (f"; of these, {len(ties)} of {missed} within the 95 % CIs: " + "; ".join(ties) if ties else ""))
        out.append(Verdict(claim, not failures, evidence))
    return out


def pf_map_better(summary: pd.DataFrame, profile: str = "default") -> Verdict:
    """Claim 2: DQN + PF's map error against DQN + EKF's (the EKF's own map), level by level."""
    data = _points(summary, profile, BASE_RATE)
    dqn = data[data.controller == "dqn"].set_index(["filter", "penalty"])
    pairs = []
    for penalty in PENALTIES:
        if ("ekf", penalty) in dqn.index and ("pf", penalty) in dqn.index:
            ekf, pf = dqn.loc[("ekf", penalty)], dqn.loc[("pf", penalty)]
            pairs.append((penalty, pf.belief_map_error_mean, ekf.belief_map_error_mean))
    claim = "the PF's map error is below the EKF's"
    if not pairs:
        return Verdict(claim, None, "needs DQN + EKF and DQN + PF at a common penalty level")
    evidence = "; ".join(f"{p}: PF {a:.0f} vs EKF {b:.0f}" for p, a, b in pairs)
    return Verdict(claim, all(a < b for _, a, b in pairs), evidence)


def noise_robustness(summary: pd.DataFrame, profile: str = "default") -> Verdict:
    """Claim 3: observed at 35 % error over observed at 10 %, per filter and level."""
    base = _points(summary, profile, BASE_RATE)
    noisy = _points(summary, profile, NOISY_RATE)
    claim = "at 35 % observation error the PF controller keeps observing fire, the EKF controller's count drops"
    ratios: dict[tuple[str, str], float] = {}
    for filt in FILTERS:
        for penalty in PENALTIES:
            pick = lambda d: d[(d.controller == "dqn") & (d["filter"] == filt) & (d.penalty == penalty)]  # noqa: E731
            a, b = pick(noisy), pick(base)
            if not a.empty and not b.empty:
                ratios[filt, penalty] = a.fire_cells_observed_mean.iloc[0] / b.fire_cells_observed_mean.iloc[0]
    levels = [p for p in PENALTIES if ("ekf", p) in ratios and ("pf", p) in ratios]
    if not levels:
        return Verdict(claim, None, "needs both DQN controllers at 10 % and 35 % error (sweeps/fig6.yaml)")
    holds = all(ratios["pf", p] >= KEEPS_OBSERVING and ratios["ekf", p] < ratios["pf", p] for p in levels)
    evidence = "; ".join(f"{p}: PF keeps {ratios['pf', p]:.0%}, EKF {ratios['ekf', p]:.0%}" for p in levels)
    return Verdict(claim, holds, evidence + f" (observed at 35 % over at 10 %; 'keeps': >= {KEEPS_OBSERVING:.0%})")


def check_claims(summary: pd.DataFrame, profile: str = "default") -> list[Verdict]:
    return [*dominance(summary, profile), pf_map_better(summary, profile), noise_robustness(summary, profile)]


def claims_markdown(verdicts: list[Verdict], paper: list[Verdict] | None = None) -> str:
    """A markdown table of verdicts; with ``paper``, the same tests on the paper's own points beside them."""
    mark = {True: "holds", False: "fails", None: "not yet tested"}
    head = "| the paper's claim | here | on what |" + (" paper's data |" if paper else "")
    lines = [head, "|---|---|---|" + ("---|" if paper else "")]
    for i, v in enumerate(verdicts):
        extra = f" {mark[paper[i].holds]}: {paper[i].evidence} |" if paper else ""
        lines.append(f"| {v.claim} | {mark[v.holds]} | {v.evidence} |{extra}")
    return "\n".join(lines) + "\n"
