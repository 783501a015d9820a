"""The training figures: the learning curve, the validation of a run's snapshots, and runs side by side."""

from __future__ import annotations

import itertools
import os
from pathlib import Path

from matplotlib.figure import Figure

from wfmon.files import atomic_write
from wfmon.palette import LINE_STYLES, OKABE_ITO


def plot_training_curve(curve, path: str | os.PathLike) -> Path:
    """Episode return (and its rolling mean), loss and epsilon against samples; written atomically."""
    fig = Figure(figsize=(7, 6), constrained_layout=True)
    (ax_r, ax_l) = fig.subplots(2, 1, sharex=True)
    ax_r.plot(curve.samples, curve.return_mean, ".", ms=3, alpha=0.35, color="#56B4E9", label="episode")
    window = max(1, len(curve) // 20)
    ax_r.plot(curve.samples, curve.return_mean.rolling(window, min_periods=1).mean(), color="#0072B2",
              label=f"mean of {window}")
    ax_r.set_ylabel("return (mean over aircraft)")
    ax_r.legend(fontsize=8)
    ax_e = ax_r.twinx()
    ax_e.plot(curve.samples, curve.epsilon, color="0.6", lw=1)
    ax_e.set_ylabel("epsilon", color="0.5")
    ax_e.set_ylim(0, 1.05)
    ax_l.plot(curve.samples, curve.loss, color="#D55E00")
    ax_l.set_ylabel("Huber loss (last 200 updates)")
    ax_l.set_xlabel("samples")
    ax_l.set_yscale("log")
    path = Path(path)
    with atomic_write(path, "wb") as handle:
        fig.savefig(handle, format="png", dpi=100)
    return path


def plot_validation(table, path: str | os.PathLike, title: str = "", rows=None) -> Path:
    """Mean validation return (95 % CI) and observed / flown-over cells against samples, the chosen snapshot
    ringed; written atomically. ``rows``: the run's validation episodes; where they fly several image error
    rates, the cells are drawn per rate (solid: the lowest, then dashed, dotted), as the return averages them."""
    path = Path(path)
    with atomic_write(path, "wb") as handle:
        validation_figure(table, title, rows).savefig(handle, format="png", dpi=100)
    return path


def validation_figure(table, title: str = "", rows=None) -> Figure:
    """The figure of :func:`plot_validation`."""
    rates = sorted(rows.error_rate.unique()) if rows is not None and "error_rate" in rows else []
    fig = Figure(figsize=(7, 5.5), constrained_layout=True)
    (ax_r, ax_c) = fig.subplots(2, 1, sharex=True)
    each = f" (each at {', '.join(f'{r * 100:g} %' for r in rates)} error)" if len(rates) > 1 else ""
    ax_r.errorbar(table.samples, table.return_mean, yerr=table.return_ci95, marker="o", ms=4, capsize=2,
                  color="#0072B2", label=f"mean over {int(table.seeds.max())} validation seeds{each}, 95 % CI")
    chosen = table[table.chosen]
    ax_r.plot(chosen.samples, chosen.return_mean, "o", ms=12, mfc="none", mec="#D55E00", mew=2, label="chosen")
    ax_r.set_ylabel("validation return")
    ax_r.legend(fontsize=8)
    if len(rates) > 1:
        by_rate = rows.groupby(["error_rate", "samples"])[["fire_cells_observed", "fire_cells_flown_over"]].mean()
        for rate, style in zip(rates, itertools.cycle(LINE_STYLES)):
            at = by_rate.loc[rate]
            ax_c.plot(at.index, at.fire_cells_observed, "o" + style, color="#009E73",
                      label=f"fire cells observed, {rate * 100:g} % error")
            ax_c.plot(at.index, at.fire_cells_flown_over, "s" + style, color="#E69F00",
                      label=f"fire cells flown over, {rate * 100:g} % error")
    else:
        ax_c.plot(table.samples, table.fire_cells_observed, "o-", color="#009E73", label="fire cells observed")
        ax_c.plot(table.samples, table.fire_cells_flown_over, "s-", color="#E69F00", label="fire cells flown over")
    ax_c.set_ylabel("cells (mean)")
    ax_c.set_xlabel("training samples")
    ax_c.legend(fontsize=8)
    if title:
        ax_r.set_title(title, fontsize=9)
    return fig


def plot_validation_runs(tables: dict, path: str | os.PathLike, late_from: int | None = None) -> Path:
    """Training runs side by side on their validation seeds: each run's mean validation return (95 % CI) and
    its fire cells observed against samples, its chosen snapshot ringed (``late_from``: the start of the
    snapshots averaged without choice, shaded); written atomically."""
    fig = Figure(figsize=(8, 6), constrained_layout=True)
    ax_r, ax_c = fig.subplots(2, 1, sharex=True)
    colours = [OKABE_ITO[c] for c in ("blue", "vermillion", "green", "orange", "purple", "sky", "black", "grey")]
    for (label, table), colour in zip(tables.items(), colours * (len(tables) // len(colours) + 1)):
        ax_r.errorbar(table.samples, table.return_mean, yerr=table.return_ci95, marker="o", ms=4, capsize=2,
                      color=colour, label=label)
        ax_c.plot(table.samples, table.fire_cells_observed, "o-", ms=4, color=colour, label=label)
        chosen = table[table.chosen]
        for ax, y in ((ax_r, "return_mean"), (ax_c, "fire_cells_observed")):
            ax.plot(chosen.samples, chosen[y], "o", ms=11, mfc="none", mec=colour, mew=1.8)
    for ax in (ax_r, ax_c):
        if late_from is not None:
            ax.axvspan(late_from, max(t.samples.max() for t in tables.values()), color="0.92", zorder=0)
        ax.grid(alpha=0.3)
    seeds = int(max(t.seeds.max() for t in tables.values()))
    ax_r.set_ylabel(f"validation return\n(mean over {seeds} seeds, 95 % CI)")
    ax_c.set_ylabel("fire cells observed (mean)")
    ax_c.set_xlabel("training samples")
    ax_r.legend(fontsize=8)
    ax_r.set_title("rings: each run's chosen snapshot" + ("; shaded: the snapshots averaged without choice"
                                                          if late_from is not None else ""), fontsize=9)
    path = Path(path)
    with atomic_write(path, "wb") as handle:
        fig.savefig(handle, format="png", dpi=100)
    return path
