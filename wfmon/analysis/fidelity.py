"""How far our Figs. 3 and 6 are from the paper's: ours over the paper's, per point and metric, and the
per-metric geometric-mean factor (``wfmon plot`` writes ``fidelity.md``, ``fidelity.csv`` and the figures).

A point is one the paper drew (:mod:`wfmon.analysis.paper`): Fig. 3's seven baseline and six DQN points at
10 % image error, and Fig. 6's DQN points at 15, 25 and 35 %. For each metric the *factor* between our mean
and the paper's is

    factor = max(r, 1 / r),   r = (ours + floor) / (paper + floor),

1 for a perfect match, 2 for a point off by a factor two either way. A group's factor is the geometric mean of
its points' factors (the mean of the log factors, exponentiated), so a point twice too high and one twice too
low make 2, not 1.

The floor is :data:`COUNT_FLOOR` cells for the fire cells flown over and 0 for the other metrics. A policy that
keeps off the fire flies over a few dozen cells (the paper's DQN + EKF high: 24), and at that size a ratio says
nothing: 24 against 268 would be a factor 11 for a difference of less than three seconds over the fire. Every
0.5 s decision an aircraft spends over fully burning ground adds up to the 50 cells of the 40 m disc the
count looks at, so the floor of 100 cells is about one second of one aircraft over the fire: counts below it
are compared as "kept off the fire", counts far above it as ratios. The raw ratio ``ours / paper`` is in the
table too.

The paper's 25 % points repeat its 15 % points' observed cells, map error and wind error (only the cells flown
over differ; docs/reproducing.md), so at 25 % only the cells flown over are compared.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from wfmon.analysis.paper import FIG3, FIG6, split_method
from wfmon.sim.camera import PAPER_ERROR_RATE

COUNT_FLOOR = 100.0
"""Cells added to both counts of fire cells flown over before they are compared (see the module docstring)."""
METRICS = (("fire_cells_flown_over", "flown over", COUNT_FLOOR), ("fire_cells_observed", "observed", 0.0),
           ("map_error", "PF map error", 0.0), ("wind_error", "wind error", 0.0))
"""(metric, name, floor): the four metrics of Fig. 3, the map error the particle filter's wherever one ran."""
COPIED_RATE = 0.25
"""The paper's Fig. 6 error rate whose observed, map and wind values copy the 15 % ones."""
GROUPS = ("Fig. 3 baselines", "Fig. 3 DQN", "Fig. 6 DQN (15-35 %)")
FIG3_ALL = "Fig. 3, all points"
"""The row of :func:`geometric_factors` over both Fig. 3 groups: a profile's one number for Fig. 3."""
METHOD_NAMES = {"dqn_ekf": "DQN + EKF", "dqn_pf": "DQN + PF", "receding_horizon": "RH", "heuristic": "heuristic",
                "random": "random"}


def paper_points() -> pd.DataFrame:
    """Every point the paper drew, one row per point and metric: ``group``, ``method``, ``controller``,
    ``filter``, ``penalty``, ``error_rate``, ``metric``, ``paper``."""
    rows = []
    for method, penalty, flown, observed, error, wind, passive in FIG3:
        controller, filt = split_method(method)
        group = GROUPS[1] if controller == "dqn" else GROUPS[0]
        values = (flown, observed, error if passive is None else passive, wind)
        rows += [(group, method, controller, filt, penalty, PAPER_ERROR_RATE, m, v)
                 for (m, _, _), v in zip(METRICS, values, strict=True)]
    for filt, rate, penalty, flown, observed, error, wind in FIG6:
        if np.isclose(rate, PAPER_ERROR_RATE):
            continue  # Fig. 3's DQN points again
        values = (flown, observed, error, wind)
        for (m, _, _), v in zip(METRICS, values, strict=True):
            if np.isclose(rate, COPIED_RATE) and m != "fire_cells_flown_over":
                continue
            rows.append((GROUPS[2], f"dqn_{filt}", "dqn", filt, penalty, rate, m, v))
    return pd.DataFrame(rows, columns=["group", "method", "controller", "filter", "penalty", "error_rate", "metric",
                                       "paper"])


def fidelity_points(summary: pd.DataFrame) -> pd.DataFrame:
    """Our mean beside the paper's for every point the paper drew that ``summary`` has (one profile's set of
    figures: at most one row per controller, filter, penalty and error rate).

    Returns:
        One row per point and metric: the columns of :func:`paper_points`, then ``point`` (its name,
        :func:`point_label`), ``name`` (the metric's), ``n`` (our seeds), ``ours``, ``ours_ci95`` (the 95 % t
        half-width), ``ratio`` (ours / paper) and ``factor``.
    """
    from wfmon.analysis.claims import map_error

    data = summary.assign(mean_map_error=map_error(summary, "mean"), ci95_map_error=map_error(summary, "ci95"))
    floors = {m: floor for m, _, floor in METRICS}
    names = {m: name for m, name, _ in METRICS}
    paper = paper_points()
    out = []
    for point in paper.itertuples(index=False):
        match = data[(data.controller == point.controller) & (data.penalty.astype(str) == point.penalty)
                     & np.isclose(data.error_rate, point.error_rate)]
        if point.filter:
            match = match[match["filter"] == point.filter]
        if match.empty or not np.isfinite(match[f"mean_{point.metric}"].iloc[0]):
            continue
        row = match.iloc[0]
        ours, theirs, floor = float(row[f"mean_{point.metric}"]), float(point.paper), floors[point.metric]
        r = (ours + floor) / (theirs + floor)
        out.append({**point._asdict(), "point": point_label(point), "name": names[point.metric], "n": int(row.n),
                    "ours": ours, "ours_ci95": float(row[f"ci95_{point.metric}"]),
                    "ratio": ours / theirs if theirs else np.nan, "factor": max(r, 1.0 / r)})
    columns = [*paper.columns, "point", "name", "n", "ours", "ours_ci95", "ratio", "factor"]
    return pd.DataFrame(out, columns=columns)


def geometric_factors(points: pd.DataFrame) -> pd.DataFrame:
    """Per group of points and metric, the geometric mean of the factors, and over the four metrics together.

    Returns:
        One row per group present, and one (:data:`FIG3_ALL`) over every Fig. 3 point where both Fig. 3 groups
        are: ``group``, ``points`` (how many points the group has), then one column per metric name of
        :data:`METRICS` and ``all four``.
    """
    present = [g for g in GROUPS if g in set(points.group)]
    groups = [(g, [g]) for g in present]
    if set(GROUPS[:2]) <= set(present):
        groups.append((FIG3_ALL, list(GROUPS[:2])))
    rows = []
    for group, members in groups:
        part = points[points.group.isin(members)]
        row = {"group": group, "points": part.groupby(["method", "penalty", "error_rate"]).ngroups}
        for metric, name, _ in METRICS:
            row[name] = geometric_mean(part.loc[part.metric == metric, "factor"])
        row["all four"] = geometric_mean(part.factor)
        rows.append(row)
    return pd.DataFrame(rows, columns=["group", "points", *[name for _, name, _ in METRICS], "all four"])


def geometric_mean(values) -> float:
    """exp(mean(log(values))); NaN for none."""
    values = np.asarray(values, dtype=float)
    return float(np.exp(np.log(values).mean())) if values.size else float("nan")


def point_label(row) -> str:
    """A point's short name in the table and the figure: ``RH max``, ``DQN + PF low``, ``DQN + EKF off, 35 %``."""
    name = f"{METHOD_NAMES.get(row.method, row.method)} {row.penalty}"
    return name if np.isclose(row.error_rate, PAPER_ERROR_RATE) else f"{name}, {row.error_rate:.0%}"


def _cell(row) -> str:
    digits = 3 if row.metric == "wind_error" else 0
    return f"{row.ours:.{digits}f} / {row.paper:.{digits}f} = {row.ratio:.2f} (x{row.factor:.2f})"


def fidelity_markdown(profiles: list[tuple[str, pd.DataFrame]]) -> str:
    """``fidelity.md``: the factors per profile and group, then each profile's points, ours / paper per metric.

    Args:
        profiles: ``(heading, fidelity_points frame)`` per set of figures with the paper's settings.
    """
    names = [name for _, name, _ in METRICS]
    lines = ["Ours against the paper's points: per metric, the geometric mean over the points of "
             "max(r, 1/r), r = (ours + floor) / (paper + floor); the floor is "
             f"{COUNT_FLOOR:.0f} cells for the cells flown over, 0 for the rest (wfmon/analysis/fidelity.py). "
             "The paper's 25 % points compare the cells flown over only.", "",
             "| set | points | n | " + " | ".join(names) + " | all four |",
             "|---|---|---|" + "---|" * (len(names) + 1)]
    for heading, points in profiles:
        for row in geometric_factors(points).itertuples(index=False):
            members = points.group.isin(GROUPS[:2]) if row.group == FIG3_ALL else points.group == row.group
            n = points.loc[members, "n"]
            seeds = f"{n.min()}" if n.min() == n.max() else f"{n.min()}-{n.max()}"
            cells = " | ".join(f"{v:.2f}" for v in row[2:])
            lines.append(f"| {heading}, {row.group} | {row.points} | {seeds} | {cells} |")
    for heading, points in profiles:
        lines += ["", f"{heading}: ours / paper = ratio (factor, with the floor)", "",
                  "| point | n | " + " | ".join(names) + " |", "|---|---|" + "---|" * len(names)]
        for _, part in points.groupby(["group", "method", "penalty", "error_rate"], sort=False):
            by_metric = {r.metric: _cell(r) for r in part.itertuples(index=False)}
            first = part.iloc[0]
            lines.append(f"| {point_label(first)} | {first.n} | "
                         + " | ".join(by_metric.get(m, "") for m, _, _ in METRICS) + " |")
    return "\n".join(lines) + "\n"
