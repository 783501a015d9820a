"""The paper's results, read from the pgfplots coordinates of its Figs. 3 and 6.

Each curve's points run from the most to the least penalised level; the levels
are matched to this project's ``penalty`` options (DQN: high, low, off;
receding horizon: max, high, low, off; heuristic: high, off). For DQN + EKF,
``passive_map_error`` is the paper's "EKF + PF" curve and ``wind_error`` that
particle filter's.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from wfmon.sim.camera import PAPER_ERROR_RATE

FIG3_COLUMNS = ("method", "penalty", "fire_cells_flown_over", "fire_cells_observed", "belief_map_error", "wind_error",
                "passive_map_error")
FIG3 = [
    ('dqn_ekf', 'high', 23.6, 2044.35, 1257.6, 0.1924, 395.85),
    ('dqn_ekf', 'low', 1230.8, 2377.15, 933.75, 0.2123, 372.75),
    ('dqn_ekf', 'off', 3368.15, 2745.6, 531.55, 0.1851, 240.5),
    ('dqn_pf', 'high', 35.3, 2089.25, 393.45, 0.1832, None),
    ('dqn_pf', 'low', 1508.35, 2424.4, 343.6, 0.1676, None),
    ('dqn_pf', 'off', 4583.75, 2761.9, 238.35, 0.1464, None),
    ('receding_horizon', 'max', 139.5, 1358.05, 665.45, 0.3065, None),
    ('receding_horizon', 'high', 504.8, 1652.35, 547.2, 0.3071, None),
    ('receding_horizon', 'low', 1790.3, 2268.1, 371.1, 0.253, None),
    ('receding_horizon', 'off', 8073.0, 2415.85, 337.1, 0.2171, None),
    ('heuristic', 'high', 1548.95, 1680.35, 555.15, 0.2446, None),
    ('heuristic', 'off', 5952.35, 2662.5, 291.35, 0.2526, None),
    ('random', 'off', 1869.25, 1237.3, 859.0, 0.3682, None),
]
"""(method, penalty, flown over, observed, map error, wind error, EKF + PF map error) per Fig. 3 point."""

FIG6_COLUMNS = ("filter", "error_rate", "penalty", "fire_cells_flown_over", "fire_cells_observed", "map_error",
                "wind_error")
FIG6 = [
    ('ekf', 0.1, 'high', 23.6, 2044.35, 395.85, 0.1924),
    ('ekf', 0.1, 'low', 1230.8, 2377.15, 372.75, 0.2123),
    ('ekf', 0.1, 'off', 3368.15, 2745.6, 240.5, 0.1851),
    ('pf', 0.1, 'high', 35.3, 2089.25, 393.45, 0.1832),
    ('pf', 0.1, 'low', 1508.35, 2424.4, 343.6, 0.1676),
    ('pf', 0.1, 'off', 4583.75, 2761.9, 238.35, 0.1464),
    ('ekf', 0.15, 'high', 4.6, 1686.8, 513.75, 0.2557),
    ('ekf', 0.15, 'low', 1413.85, 2202.6, 475.85, 0.3097),
    ('ekf', 0.15, 'off', 3603.45, 2733.6, 268.0, 0.2519),
    ('pf', 0.15, 'high', 41.8, 2088.0, 386.7, 0.2401),
    ('pf', 0.15, 'low', 1380.7, 2417.05, 364.2, 0.2259),
    ('pf', 0.15, 'off', 4148.7, 2762.2, 258.75, 0.1921),
    ('ekf', 0.25, 'high', 356.3, 1686.8, 513.75, 0.2557),
    ('ekf', 0.25, 'low', 3250.45, 2202.6, 475.85, 0.3097),
    ('ekf', 0.25, 'off', 4257.45, 2733.6, 268.0, 0.2519),
    ('pf', 0.25, 'high', 38.4, 2088.0, 386.7, 0.2401),
    ('pf', 0.25, 'low', 1317.7, 2417.05, 364.2, 0.2259),
    ('pf', 0.25, 'off', 4376.25, 2762.2, 258.75, 0.1921),
    ('ekf', 0.35, 'high', 1511.75, 1061.9, 2422.85, 0.9068),
    ('ekf', 0.35, 'low', 3193.5, 1871.3, 2446.95, 0.6507),
    ('ekf', 0.35, 'off', 4137.4, 2164.75, 2535.7, 0.6926),
    ('pf', 0.35, 'high', 147.85, 1954.0, 2798.1, 0.7391),
    ('pf', 0.35, 'low', 677.35, 2416.4, 2532.1, 0.4218),
    ('pf', 0.35, 'off', 3288.0, 2823.45, 2045.2, 0.4446),
]
"""The DQN controllers at each observation error rate (Fig. 6); the EKF's map error is its passive PF's."""


def split_method(method: str) -> tuple[str, str]:
    """A Fig. 3 method's controller and filter: ``dqn_pf`` -> ``("dqn", "pf")``, a baseline's filter ``""``."""
    controller, _, filt = method.partition("_") if method.startswith("dqn") else (method, "", "")
    return controller, filt


def paper_summary():
    """Figs. 3 and 6 as a summary frame (the ``mean_`` columns of :func:`wfmon.analysis.results.summarise`;
    profile "paper")."""
    import pandas as pd

    rows = []
    for method, penalty, flown, observed, error, wind, passive in FIG3:
        controller, filt = split_method(method)
        filt = filt or "ekf"  # the baselines fly the EKF
        rows.append(dict(controller=controller, filter=filt, penalty=penalty, error_rate=PAPER_ERROR_RATE,
                         mean_fire_cells_flown_over=flown, mean_fire_cells_observed=observed,
                         mean_belief_map_error=error, mean_wind_error=wind,
                         mean_passive_map_error=np.nan if passive is None else passive))
    for filt, rate, penalty, flown, observed, error, wind in FIG6:
        if not np.isclose(rate, PAPER_ERROR_RATE):
            rows.append(dict(controller="dqn", filter=filt, penalty=penalty, error_rate=rate,
                             mean_fire_cells_flown_over=flown, mean_fire_cells_observed=observed,
                             mean_belief_map_error=error, mean_wind_error=wind,
                             mean_passive_map_error=error if filt == "ekf" else np.nan))
    return pd.DataFrame(rows).assign(profile="paper")


def paper_episodes():
    """Figs. 3 and 6 as an episodes frame: one row ("seed" 0) per point, the metrics as the paper plots them.

    The paper gives means only, so comparisons on it are on means (``wfmon.analysis.claims``)."""
    summary = paper_summary()
    out = summary.rename(columns=lambda c: c.removeprefix("mean_"))
    return out.assign(seed=0)


def _mean_ci(row, column: str, digits: int) -> str:
    """A summary row's ``column`` as ``mean +- 95 % half-width``."""
    return f"{row[f'mean_{column}']:.{digits}f} +- {row[f'ci95_{column}']:.{digits}f}"


COMPARISON_NOTE = ("Each cell: the mean over the test seeds +- the half-width of its 95 % t interval (unpaired; "
                   "`wfmon plot DIR --against CONTROLLER` writes `paired.md`, the differences to one controller "
                   "paired by seed)")


def comparison_table(summary, series: list[tuple], reason: str = "") -> str:
    """A markdown table of every configuration at the paper's 10 % error (mean +- 95 % CI), the paper's value
    beside ours (``ours / paper``) where the point is one the paper drew and the settings are the paper's.

    Args:
        summary: :func:`wfmon.analysis.results.summarise` rows of one set of figures.
        series: ``(controller, filter or None, label, ...)`` in the figures' order (``figures.fig3_methods``):
            the rows' order and names.
        reason: why the settings are not the paper's (``figures.paper_mismatch``); then no paper value is shown.

    The map error is the particle filter's map wherever one ran (passive beside the EKF for the baselines
    and DQN + EKF, the paper's "EKF + PF"; the PF's own for DQN + PF), the source ``claims.md`` uses; DQN +
    EKF's own EKF map follows on a row of its own.
    """
    metrics = [("fire_cells_flown_over", 2, "flown over", 0), ("fire_cells_observed", 3, "observed", 0),
               ("map_error", 4, "map error, PF map", 0), ("wind_error", 5, "wind error", 3)]
    papers = {} if reason else {(split_method(p[0])[0], split_method(p[0])[1] or None, p[1]): p for p in FIG3}
    beside = " (ours / paper)" if papers else ""
    lines = ["| method | penalty | n | " + " | ".join(f"{name}{beside}" for _, _, name, _ in metrics) + " |",
             "|---|---|---|" + "---|" * len(metrics)]
    data = summary[np.isclose(summary.error_rate, PAPER_ERROR_RATE)]
    for controller, filt, label, *_ in series:
        rows = data[(data.controller == controller) & ((data["filter"] == filt) if filt else True)]
        several = rows.duplicated(["penalty"], keep=False)
        for (_, row), twin in zip(rows.sort_values(["over_fire", "penalty"]).iterrows(), several, strict=True):
            point = papers.get((controller, filt, row.penalty)) or (
                papers.get((controller, None, "off")) if controller == "random" else None)
            passive = np.isfinite(row.get("mean_passive_map_error", np.nan))
            cells = []
            for column, k, _, digits in metrics:
                paper = None if point is None else point[6] if column == "map_error" and point[0] == "dqn_ekf" \
                    else point[k]
                if column == "map_error":
                    column = "passive_map_error" if passive else "belief_map_error"
                cells.append(_mean_ci(row, column, digits) + ("" if paper is None else f" / {paper:.{digits}f}"))
            name = label + (f" ({Path(str(row.policy)).stem})" if twin and str(row.get("policy", "")) else "")
            lines.append(f"| {name} | {row.penalty} | {int(row.n)} | " + " | ".join(cells) + " |")
            if controller == "dqn" and filt == "ekf" and passive:
                own = _mean_ci(row, "belief_map_error", 0) + ("" if point is None else f" / {point[4]:.0f}")
                lines.append(f"| {name}, EKF's own map | {row.penalty} | {int(row.n)} | | | {own} | |")
    note = f"{COMPARISON_NOTE}. " + (f"The paper's values are left out: {reason}." if reason else
                                     "`/ paper`: the paper's Fig. 3 value, where it drew that point.")
    return "\n".join(lines) + f"\n\n{note}\n"


def profile_table(summary, profiles: tuple[str, str] = ("default", "reference")) -> str:
    """The configurations flown under both ``profiles`` (10 % error), each metric's means side by side.

    Cells read ``a +- ci / b +- ci (b - a)``: the two profiles' means with their 95 % half-widths, and the
    difference. The profiles change the fire model too, so a seed's fire differs between them: the rows are
    not paired, and a difference within about the root sum of squares of the two half-widths is noise.
    """
    metrics = [("fire_cells_flown_over", "flown over", 0), ("fire_cells_observed", "observed", 0),
               ("belief_map_error", "map error", 0), ("passive_map_error", "passive PF map error", 0),
               ("wind_error", "wind error", 3)]
    data = summary[np.isclose(summary.error_rate, PAPER_ERROR_RATE)]
    keys = ["controller", "filter", "penalty"]
    a, b = (data[data.profile == p].set_index(keys) for p in profiles)
    common = [k for k in a.index if k in b.index]
    head = "| method | penalty | n | " + " | ".join(f"{name} ({profiles[0]} / {profiles[1]})" for _, name, _ in
                                                   metrics) + " |"
    lines = [head, "|---|---|---|" + "---|" * len(metrics)]
    for key in common:
        x, y = a.loc[[key]].iloc[0], b.loc[[key]].iloc[0]
        cells = []
        for column, _, d in metrics:
            mx, my = x[f"mean_{column}"], y[f"mean_{column}"]
            cells.append("" if not (np.isfinite(mx) and np.isfinite(my)) else
                         f"{_mean_ci(x, column, d)} / {_mean_ci(y, column, d)} ({my - mx:+.{d}f})")
        controller, filt, penalty = key
        method = controller if controller != "dqn" else f"dqn {filt}"
        lines.append(f"| {method} | {penalty} | {int(x.n)} / {int(y.n)} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def fig6_table(summary) -> str:
    """A markdown table of our DQN points at each observation error rate beside the paper's Fig. 6.

    The map error is the particle filter's (passive beside the EKF, or the PF's own), as in Fig. 6.
    """
    metrics = [("fire_cells_flown_over", 3, "flown over", 0), ("fire_cells_observed", 4, "observed", 0),
               ("map_error", 5, "map error", 0), ("wind_error", 6, "wind error", 3)]
    lines = ["| filter | error | penalty | n | " + " | ".join(f"{name} (ours / paper)" for _, _, name, _ in metrics)
             + " |", "|---|---|---|---|" + "---|" * len(metrics)]
    data = summary[summary.controller == "dqn"]
    for point in FIG6:
        filt, rate, penalty = point[:3]
        rows = data[(data["filter"] == filt) & np.isclose(data.error_rate, rate) & (data.penalty == penalty)]
        if rows.empty:
            continue
        row = rows.iloc[0]
        cells = []
        for column, k, _, d in metrics:
            if column == "map_error":
                column = "passive_map_error" if filt == "ekf" else "belief_map_error"
            cells.append(f"{_mean_ci(row, column, d)} / {point[k]:.{d}f}")
        lines.append(f"| {filt} | {rate:.0%} | {penalty} | {int(row.n)} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
