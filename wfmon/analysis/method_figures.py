"""The analysis plan's figures: Fig. 3 with every network beside its method's mean, and the forest plot of the
paired differences the method-level verdicts rest on (:mod:`wfmon.analysis.methods` computes, these draw).

Each figure is saved as PNG and as a vector PDF with its fonts embedded (TrueType), and its caption is written
beside it as ``<name>.txt``: a figure for a paper carries no title, its caption goes under it.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from wfmon.analysis.figures import METHODS, X_LABEL, LabelPlacer, _save
from wfmon.analysis.methods import MethodAnalysis, _label
from wfmon.files import atomic_write
from wfmon.palette import OKABE_ITO

PAPER_METHODS = [m for m in METHODS if m[0] in ("dqn", "receding_horizon", "heuristic", "random")]
"""The paper's five series, in its order, with the styles every figure gives them."""

LEVEL_ORDER = {"off": 0, "low": 1, "high": 2, "max": 3}
LEVEL_COLOURS = {"off": OKABE_ITO["sky"], "low": OKABE_ITO["blue"], "high": OKABE_ITO["vermillion"]}


def _panels(analysis: MethodAnalysis) -> list[tuple[str, str]]:
    plan = analysis.plan
    wind = plan.wind_primary
    wind_text = "time mean over the episode" if wind.endswith("_mean") else "at the episode's end"
    return [("fire_cells_observed", "Fire cells observed\n(distinct cells seen while burning)"),
            ("map_error", "Belief map error, PF map\n(cells wrong at the end: Hamming distance)"),
            (wind, f"Wind estimate error\n(norm of estimate minus true wind, {wind_text})")]


def _value(frame: pd.DataFrame, metric: str, what: str = "mean") -> float:
    rows = frame[frame.metric == metric]
    return float(rows[what].iloc[0]) if len(rows) else float("nan")


def _bar(value: float, lo: float, hi: float) -> list[list[float]]:
    return [[max(value - lo, 0.0)], [max(hi - value, 0.0)]]


def method_fig3_figure(analysis: MethodAnalysis, profile: str) -> tuple[Figure, str]:
    """Fig. 3 under ``profile``: the paper's five series; each DQN network's point small and faint, its method's
    mean large with the two-level 95 % interval; the baselines' means with 95 % t intervals; the paper's own
    points hollow grey. Returns the figure and its caption."""
    panels = _panels(analysis)
    points = analysis.points[analysis.points.profile == profile]
    bases = analysis.baselines[analysis.baselines.profile == profile]
    fig = Figure(figsize=(12.5, 4.9), layout="constrained")
    FigureCanvasAgg(fig)  # a renderer to measure the labels with
    axes = fig.subplots(1, 3)
    handles: dict[str, object] = {}
    series = []  # (axis, x, y, text, colour) of every label, drawn once the axes' limits are set
    for controller, filt, label, colour, marker in PAPER_METHODS:
        if controller == "dqn":
            rows = points[points["filter"] == filt]
            levels = sorted(set(rows.level), key=lambda lv: LEVEL_ORDER.get(lv, 9))
            frames = [(lv, rows[rows.level == lv]) for lv in levels]
        else:
            rows = bases[bases.controller == controller]
            levels = sorted(set(rows.penalty), key=lambda lv: LEVEL_ORDER.get(lv, 9))
            frames = [(lv, rows[rows.penalty == lv]) for lv in levels]
        if not frames:
            continue
        for ax, (metric, _) in zip(axes, panels, strict=True):
            xs = [_value(f, "fire_cells_flown_over") for _, f in frames]
            ys = [_value(f, metric) for _, f in frames]
            if not np.isfinite(ys).any():
                continue
            line, = ax.plot(xs, ys, color=colour, lw=1.2, zorder=3)
            for (lv, f), x, y in zip(frames, xs, ys, strict=True):
                xerr = _bar(x, _value(f, "fire_cells_flown_over", "mean_lo"), _value(f, "fire_cells_flown_over",
                                                                                      "mean_hi"))
                yerr = _bar(y, _value(f, metric, "mean_lo"), _value(f, metric, "mean_hi"))
                ax.errorbar([x], [y], xerr=xerr, yerr=yerr, color=colour, marker=marker, ms=7 if controller ==
                            "dqn" else 6, capsize=2, lw=1.0, zorder=4, mec="white" if controller == "dqn" else
                            colour, mew=0.6)
                if controller == "dqn":
                    nx = _networks(f, "fire_cells_flown_over")
                    ny = _networks(f, metric)
                    if len(nx) == len(ny):
                        ax.scatter(nx, ny, s=10, color=colour, alpha=0.35, marker=marker, lw=0, zorder=2)
                series.append((ax, x, y, "" if controller == "random" else lv, colour))
            handles.setdefault(label, (line, marker, colour))
    _paper_hollow(axes, panels)
    for ax, (_, ylabel), letter in zip(axes, panels, "abc", strict=True):
        ax.set_xlabel(X_LABEL, fontsize=8)
        ax.set_ylabel(ylabel, fontsize=8)
        ax.set_ylim(bottom=0)
        ax.set_xlim(left=0)
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=7)
        ax.set_title(f"({letter})", loc="left", fontweight="bold", fontsize=10)
    labels = LabelPlacer(fig)
    labels.place(series)  # once the limits and the layout are fixed
    _legend(fig, handles)
    return fig, _fig3_caption(analysis, profile, labels.left_out)


def _networks(frame: pd.DataFrame, metric: str) -> list[float]:
    rows = frame[frame.metric == metric]
    return [float(v) for v in str(rows.network_means.iloc[0]).split()] if len(rows) else []


def _paper_hollow(axes, panels) -> None:
    """The paper's own Fig. 3 points, hollow grey, in each series' marker (DQN + EKF's map: its EKF + PF map)."""
    from wfmon.analysis.paper import FIG3

    columns = {"fire_cells_observed": 3, "map_error": 6}
    for controller, filt, _, _, marker in PAPER_METHODS:
        method = f"{controller}_{filt}" if filt else controller
        pts = [p for p in FIG3 if p[0] == method]
        for ax, (metric, _) in zip(axes, panels, strict=True):
            col = columns.get(metric, 5)
            ys = [p[col] if p[col] is not None else p[4] for p in pts]
            ax.scatter([p[2] for p in pts], ys, marker=marker, facecolors="none", edgecolors="0.55", s=36, lw=0.9,
                       zorder=1)


def _legend(fig: Figure, handles: dict) -> None:
    from matplotlib.lines import Line2D

    entries = [Line2D([], [], color=colour, marker=marker, lw=1.2, ms=6) for _, marker, colour in handles.values()]
    names = list(handles)
    entries += [Line2D([], [], color=OKABE_ITO["blue"], marker="o", lw=0, ms=4, alpha=0.35),
                Line2D([], [], color="0.55", marker="o", mfc="none", lw=0, ms=6)]
    names += ["one network (DQN)", "the paper's point"]
    fig.legend(entries, names, loc="outside lower center", ncol=len(names), fontsize=7.5, frameon=False)


def _fig3_caption(analysis: MethodAnalysis, profile: str, left_out: int) -> str:
    plan = analysis.plan
    points = analysis.points[(analysis.points.profile == profile)
                             & (analysis.points.metric == "fire_cells_flown_over")]
    nets = sorted(set(points.networks)) if len(points) else [0]
    seeds = sorted(set(points.seeds)) if len(points) else [0]
    n_nets = f"{nets[0]}" if len(nets) == 1 else f"{nets[0]} to {nets[-1]}"
    n_seeds = f"{seeds[0]}" if len(seeds) == 1 else f"{seeds[0]} to {seeds[-1]}"
    planned = len(plan.training_seeds[profile])
    role = "the plan's primary profile" if profile == plan.primary else "the plan's secondary profile"
    wind = "the time mean over the episode" if plan.wind_primary.endswith("_mean") else "the error at the end"
    return (f"Fig. 3 under profile {profile} ({role}), test seeds {plan.test_seeds.start}-{plan.test_seeds[-1]}, "
            f"{plan.noise_rates[0] * 100:.0f} % image error. Each DQN method point (EKF, PF at penalty off, low, "
            f"high) is {n_nets} train=paper networks of distinct training seeds (the plan asks {planned}), each "
            f"flown on {n_seeds} test seeds: the small faint markers are the networks' means, the large marker "
            f"their mean with its two-level bootstrap 95 % interval (networks, then seeds, resampled). The "
            f"baselines (receding horizon, heuristic, random) are means over the same seeds with 95 % t "
            f"intervals; hollow grey markers are the paper's own points, in each series' shape. Labels: the "
            f"over-fire penalty. (a) fire cells observed, (b) the particle filter's map error wherever one ran "
            f"(passive beside every EKF), (c) the wind estimate's error, {wind} (the plan's primary reading)."
            + (f" {left_out} label(s) left out where no free place was found." if left_out else ""))


def plot_method_fig3(analysis: MethodAnalysis, profile: str, path: Path) -> list[Path]:
    """:func:`method_fig3_figure`, saved as ``path.png``, ``path.pdf`` and its caption ``path.txt``."""
    if analysis.points[analysis.points.profile == profile].empty:
        return []
    fig, caption = method_fig3_figure(analysis, profile)
    return _save_with_caption(fig, caption, path)


def _save_with_caption(fig: Figure, caption: str, path: Path) -> list[Path]:
    with matplotlib.rc_context({"pdf.fonttype": 42}):  # TrueType fonts embedded: a vector PDF for a paper
        written = _save(fig, path)
    out = path.parent / f"{path.name}.txt"
    with atomic_write(out) as handle:
        handle.write(caption + "\n")
    return [*written, out]


def forest_figure(analysis: MethodAnalysis, profile: str) -> tuple[Figure, str] | None:
    """The paired differences of claim 1 under ``profile`` (the primary wind reading, the test seeds): a panel per
    (metric, filter), a row per baseline point, a marker per method point: its mean over networks of "better
    by" (method minus baseline, signed so that right is better for the method) with its two-level interval at
    the Bonferroni level over the filter's comparisons. Filled: the point flies over no more fire cells than
    the baseline (it may dominate); hollow: it flies over more (it cannot)."""
    plan = analysis.plan
    verdicts = [v for v in analysis.verdicts if v.profile == profile and v.wind == plan.wind_primary and v.pairs
                and v.seeds.startswith("test")]
    if not verdicts:
        return None
    panels = [p.name for p in plan.panels]
    fig = Figure(figsize=(10, 8.2), layout="constrained")
    axes = fig.subplots(len(panels), len(verdicts), squeeze=False, sharey=True)
    axes[0][0].invert_yaxis()  # shared: the first baseline point on top in every panel
    baselines = [_label(b) for b in plan.baselines]
    offsets = {lv: (i - (len(plan.levels) - 1) / 2) * 0.24 for i, lv in enumerate(plan.levels)}
    for col, v in enumerate(verdicts):
        for row, panel in enumerate(panels):
            ax = axes[row][col]
            ax.axvline(0, color="0.3", lw=0.8)
            for pair in (p for p in v.pairs if p.panel.name == panel):
                y = baselines.index(_label(pair.baseline))
                for c in pair.candidates:
                    m = c.metric
                    yy = y + offsets[c.level]
                    colour = LEVEL_COLOURS.get(c.level, "0.4")
                    lo, hi = (m.lo_corrected, m.hi_corrected) if np.isfinite(m.lo_corrected) else (m.lo, m.hi)
                    ax.plot([lo, hi], [yy, yy], color=colour, lw=1.3)
                    ax.plot([m.estimate], [yy], marker="o", ms=5, color=colour,
                            mfc=colour if c.flown.estimate <= 0 else "white", mew=1.1)
                if pair.significant("two_level", plan.alpha):
                    ax.text(1.01, y, "*", transform=ax.get_yaxis_transform(), va="center", fontsize=10)
            ax.set_yticks(range(len(baselines)))
            ax.set_yticklabels(baselines, fontsize=7)
            ax.tick_params(axis="x", labelsize=7)
            ax.grid(axis="x", alpha=0.3)
            unit = "cells" if panel != "wind_error" else "wind units, |w| <= 0.8"
            ax.set_xlabel(f"{panel.replace('_', ' ')}: better by ({unit})", fontsize=7.5)
            if row == 0:
                ax.set_title(f"DQN + {v.filter.upper()}", fontsize=9, fontweight="bold")
    from matplotlib.lines import Line2D

    entries = [Line2D([], [], color=LEVEL_COLOURS[lv], marker="o", lw=1.3, ms=5) for lv in plan.levels]
    entries += [Line2D([], [], color="0.4", marker="o", mfc="white", lw=0, ms=5)]
    fig.legend(entries, [f"penalty {lv}" for lv in plan.levels] + ["hollow: flies over more fire (cannot dominate)"],
               loc="outside lower center", ncol=4, fontsize=7.5, frameon=False)
    level = 1 - plan.alpha / plan.comparisons
    caption = (f"Paired differences behind claim 1 under profile {profile}, test seeds {plan.test_seeds.start}-"
               f"{plan.test_seeds[-1]}: each DQN method point against each baseline point, method minus baseline "
               f"averaged over its networks, signed so that right of 0 is better for the method (more cells "
               f"observed; less map or wind error; the wind error as the plan's primary reading, "
               f"`{plan.wind_primary}`). Bars: two-level bootstrap intervals at {level:.2%}, Bonferroni over the "
               f"{plan.comparisons} comparisons of a filter. Filled: the point flies over no more fire cells than "
               f"the baseline, so it may dominate; hollow: it flies over more. *: the pair is dominated "
               f"significantly (two-level bootstrap, Bonferroni over the points, Holm over the pairs, "
               f"{plan.alpha:g}).")
    return fig, caption


def plot_forest(analysis: MethodAnalysis, profile: str, path: Path) -> list[Path]:
    """:func:`forest_figure`, saved as ``path.png``, ``path.pdf`` and its caption ``path.txt``."""
    drawn = forest_figure(analysis, profile)
    return [] if drawn is None else _save_with_caption(*drawn, path)
