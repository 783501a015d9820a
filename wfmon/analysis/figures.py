"""The paper's figures, drawn from frames and arrays handed in: Fig. 3 and Fig. 6, fidelity, trajectories,
belief maps and scaling (:mod:`wfmon.analysis.report` reads the folders; the training figures:
:mod:`wfmon.learn.figures`)."""

from __future__ import annotations

import itertools
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.figure import Figure

from wfmon.files import atomic_write
from wfmon.jobs.identity import NEUTRAL_COLUMNS
from wfmon.palette import LINE_STYLES, OKABE_ITO
from wfmon.sim.camera import PAPER_ERROR_RATE

# -- the paper's figures ------------------------------------------------------------------------------------------

METHODS = [  # (controller, filter, label, colour, marker): Fig. 3's curves
    ("dqn", "ekf", "DQN + EKF", OKABE_ITO["blue"], "o"),
    ("dqn", "pf", "DQN + PF", OKABE_ITO["vermillion"], "s"),
    ("dqn_finetune", "ekf", "DQN + EKF, earlier policies (fine-tuned)", OKABE_ITO["sky"], "o"),
    ("dqn_finetune", "pf", "DQN + PF, earlier policies (fine-tuned)", OKABE_ITO["purple"], "s"),
    ("dqn_wfmon", "ekf", "wfmon DQN + EKF (ours, train=wfmon)", "#EE3377", "P"),  # Tol's vibrant magenta
    ("dqn_wfmon", "pf", "wfmon DQN + PF (ours, train=wfmon)", "#009988", "X"),  # and teal
    ("dqn_4ac", "ekf", "DQN + EKF, trained with 4 aircraft", "#332288", "p"),  # Tol's muted indigo
    ("dqn_4ac", "pf", "DQN + PF, trained with 4 aircraft", "#999933", "h"),  # and olive
    ("receding_horizon", None, "Receding horizon", OKABE_ITO["green"], "^"),
    ("receding_horizon_reward", None, "Receding horizon, DQN reward", OKABE_ITO["orange"], "v"),
    ("heuristic", None, "Heuristic", OKABE_ITO["black"], "*"),
    ("random", None, "Random", OKABE_ITO["grey"], "D"),
]
OTHER_STYLES = [("#882255", "P"), ("#44AA99", "X"), ("#AA4499", "d"), ("#117733", "<"), ("#88CCEE", ">"),
                ("#DDCC77", "H")]
"""Colours (Tol's muted palette) and markers of the controllers :data:`METHODS` does not list (plug-ins)."""


def fig3_methods(data) -> list[tuple]:
    """:data:`METHODS`, then every other controller and filter in ``data`` (a plug-in's, or a DQN with a plug-in
    filter), each in a style of its own (one series per filter where a controller flew with several)."""
    def drawn(c: str, f: str) -> bool:
        return any(c == mc and (mf is None or f == mf) for mc, mf, *_ in METHODS)

    others = sorted({(str(c), str(f)) for c, f in zip(data.controller, data["filter"]) if not drawn(c, f)})
    several = {c for c, _ in others if sum(c == o for o, _ in others) > 1 or c in {m[0] for m in METHODS}}
    extra = []
    for c, f in others:
        colour, marker = OTHER_STYLES[len(extra) % len(OTHER_STYLES)]
        label = f"{method_label(c)} + {f.upper()}" if c in several else method_label(c)
        extra.append((c, f if c in several else None, label, colour, marker))
    return METHODS + extra


X_LABEL = "Fire cells flown over\n(burning cells within 40 m of an aircraft, every 0.5 s, summed)"
PANELS = [("fire_cells_observed", "Fire cells observed\n(distinct cells seen while burning)"),
          ("map_error", "Belief map error, PF map\n(cells wrong at the end: Hamming distance)"),
          ("wind_error", "Wind estimate error\n(norm of estimate minus true wind at the end; |w| <= 0.8)")]
"""Fig. 3's panels. The map error is the particle filter's map wherever one ran (passive beside the EKF:
every baseline and DQN + EKF, the paper's "EKF + PF"; the PF's own: DQN + PF), the source of
``comparison.md`` and ``claims.md``; DQN + EKF's own EKF map is drawn as a series of its own."""
MIN_SEEDS_FOR_CI = 5
"""Below this many seeds a point gets no interval bars and the figure says so."""
PAPER_TIME_LIMIT_S = 300.0


OTHER_LABELS = {"sb3": "Stable-Baselines3 model"}
"""Names of controllers outside :data:`METHODS` that do not read well capitalised."""


def method_label(controller: str, filt: str | None = None) -> str:
    """A controller's name as the figures print it (``receding_horizon`` -> ``Receding horizon``; a report's
    ``dqn + pf`` -> ``DQN + PF``)."""
    if filt is None and " + " in controller:
        controller, filt = controller.split(" + ", 1)
    for c, f, label, _, _ in METHODS:
        if c == controller and (f is None or f == filt):
            return label
    return OTHER_LABELS.get(controller, controller.replace("_", " ").capitalize())


def _with_map_error(summary):
    """``mean_map_error`` and ``ci95_map_error``: the PF map's error where one ran, else the belief's
    (claims.map_error)."""
    from wfmon.analysis.claims import map_error

    return summary.assign(mean_map_error=map_error(summary, "mean"), ci95_map_error=map_error(summary, "ci95"))


def _interval(rows, column: str) -> tuple[np.ndarray, np.ndarray, int]:
    """The lower and upper bar lengths of a 95 % t interval of a quantity that is never negative (a count, an
    error norm): the lower one cut where it would reach below zero; and how many were cut."""
    mean, half = rows[f"mean_{column}"].to_numpy(float), rows[f"ci95_{column}"].to_numpy(float)
    half = np.nan_to_num(half)
    return np.minimum(half, mean), half, int(np.count_nonzero(half > mean))


class LabelPlacer:
    """Point labels placed so that none covers another, nor a marker: each tries offsets around its point in
    turn and takes the first free one; a label with no free place is left out (and counted)."""

    OFFSETS = [(5, 4), (5, -10), (-5, 4), (-5, -10), (8, -3), (-8, -3), (0, 9), (0, -14)]

    def __init__(self, fig: Figure):
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        if not hasattr(fig.canvas, "get_renderer"):  # a bare Figure: a renderer to measure the labels with
            FigureCanvasAgg(fig)
        self.fig = fig
        self.taken: dict[object, list] = {}
        self.left_out = 0

    def block(self, ax, x: float, y: float, size_pt: float = 7.0) -> None:
        """Mark a marker's place as taken."""
        cx, cy = ax.transData.transform((x, y))
        half = size_pt * self.fig.dpi / 72.0 / 2.0
        self.taken.setdefault(ax, []).append(matplotlib.transforms.Bbox([[cx - half, cy - half],
                                                                          [cx + half, cy + half]]))

    def add(self, ax, x: float, y: float, text: str, colour: str) -> None:
        """Label the point ``(x, y)`` at the first offset where the label covers nothing already placed."""
        if not (np.isfinite(x) and np.isfinite(y)):
            return
        renderer = self.fig.canvas.get_renderer()
        boxes = self.taken.setdefault(ax, [])
        frame = ax.get_window_extent(renderer)
        for dx, dy in self.OFFSETS:
            label = ax.annotate(text, (x, y), xytext=(dx, dy), textcoords="offset points", fontsize=6.5,
                                color=colour, ha="left" if dx >= 0 else "right", gid="point-label")
            box = label.get_window_extent(renderer)
            inside = frame.x0 <= box.x0 and box.x1 <= frame.x1 and frame.y0 <= box.y0 and box.y1 <= frame.y1
            if inside and not any(box.overlaps(b) for b in boxes):
                boxes.append(box)
                return
            label.remove()
        self.left_out += 1

    def place(self, requests: list[tuple]) -> None:
        """Every marker of ``requests`` (``(ax, x, y, text, colour)``) blocked, then each label added; the figure
        is drawn first, so that the limits and the layout are the final ones."""
        self.fig.canvas.draw()
        for ax, x, y, _, _ in requests:
            if np.isfinite(x) and np.isfinite(y):
                self.block(ax, x, y)
        for ax, x, y, text, colour in requests:
            if text:
                self.add(ax, x, y, text, colour)


def _errorbar(ax, rows, y: str, label: str, colour: str, marker: str, bars: bool, labels: list, **kw) -> int:
    """One series, points in penalty order, each to be labelled with its penalty (appended to ``labels`` for
    :class:`LabelPlacer`); returns the intervals cut at 0."""
    rows = rows.sort_values("over_fire")
    x, ys = rows["mean_fire_cells_flown_over"], rows[f"mean_{y}"]
    cut = 0
    xerr = yerr = None
    if bars:
        *xerr, cx = _interval(rows, "fire_cells_flown_over")
        *yerr, cy = _interval(rows, y)
        cut = cx + cy
    ax.errorbar(x, ys, xerr=xerr, yerr=yerr, color=colour, marker=marker, ms=6, capsize=2, lw=1.3, label=label,
                **kw)
    labels += [(ax, float(xi), float(yi), _penalty_text(penalty), colour)
               for xi, yi, penalty in zip(x, ys, rows["penalty"], strict=True)]
    return cut


def paper_mismatch(data) -> str:
    """Why the paper's points would not be comparable with these (empty when the settings are the paper's):
    episodes not 300 s long, or a swept key that changes the simulated setting."""
    from wfmon.analysis.results import swept_keys

    reasons = []
    for key in swept_keys(data):
        if key in NEUTRAL_COLUMNS or data[key].isna().all():
            continue
        values = sorted({str(v) for v in data[key].dropna()})
        if key == "time_limit_s":
            if any(not np.isclose(float(v), PAPER_TIME_LIMIT_S) for v in values):
                reasons.append(f"episodes of {', '.join(values)} s (the paper's: {PAPER_TIME_LIMIT_S:.0f} s)")
        else:
            reasons.append(f"{key}={','.join(values)} (not the paper's setting)")
    return "; ".join(reasons)


def _with_bars(data) -> bool:
    """Whether the points get interval bars: every one from at least :data:`MIN_SEEDS_FOR_CI` seeds."""
    return bool(len(data)) and int(data["n"].min()) >= MIN_SEEDS_FOR_CI


def _caption(title: str, data, bars: bool, cut: int, paper: bool, reason: str, paper_look: str = "hollow grey",
             labels: str = "; labels: over-fire penalty") -> str:
    lo, hi = int(data["n"].min()), int(data["n"].max())
    n = f"n = {lo} seeds per point" if lo == hi else f"n = {lo} to {hi} seeds per point"
    bar_text = (f"bars: 95 % t intervals, cut at 0 where they would go below ({cut} cut)" if bars
                else f"no interval bars: fewer than {MIN_SEEDS_FOR_CI} seeds")
    if not paper:
        paper_text = ""
    elif reason:
        paper_text = f"\nThe paper's points are not drawn: {reason}."
    else:
        paper_text = f"; {paper_look}: the paper's points"
    return f"{title}: means, {n}; {bar_text}{labels}{paper_text}"


def _finish(fig, axes, data, bars: bool, panels: list = PANELS, x_label: str = X_LABEL) -> None:
    """Each panel's labels, zero-based axes (x too when it is linear), letter and grid; the few-seeds warning."""
    for letter, ax, (_, ylabel) in zip("abcd", axes, panels):
        ax.set_xlabel(x_label, fontsize=8)
        ax.set_ylabel(ylabel, fontsize=8)
        ax.set_ylim(bottom=0)
        if ax.get_xscale() == "linear":
            ax.set_xlim(left=0)
        ax.grid(alpha=0.3)
        ax.set_title(f"({letter})", loc="left", fontweight="bold", fontsize=10)
    if not bars:
        fig.text(0.5, 0.5, f"only {int(data['n'].min())} seed(s) per point:\ntoo few for confidence intervals",
                 ha="center", va="center", fontsize=16, color=OKABE_ITO["vermillion"], alpha=0.55, rotation=12)


def _legend_below(fig, axes) -> None:
    """One legend for the three panels, below them (every series, ours and the paper's, once)."""
    seen: dict[str, object] = {}
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            seen.setdefault(label, handle)
    fig.legend(list(seen.values()), list(seen), loc="outside lower center", ncol=4, fontsize=7)


def _penalty_text(penalty) -> str:
    text = str(penalty)
    return f"λ={text[6:]}" if text.startswith("lambda") else text


def _paper_points(axes) -> None:
    """The paper's Fig. 3 as hollow grey markers, one legend entry per paper series."""
    from wfmon.analysis.paper import FIG3

    columns = {"fire_cells_observed": 3, "map_error": 4, "wind_error": 5}
    for controller, filt, label, _, marker in METHODS:
        method = f"{controller}_{filt}" if filt else controller
        points = [p for p in FIG3 if p[0] == method]
        if not points:
            continue
        for ax, (y, _) in zip(axes, PANELS):
            xs = [p[2] for p in points]
            # DQN + EKF's PF map is the paper's "EKF + PF" curve; its own EKF map is drawn below
            ys = [p[6] if y == "map_error" and p[6] is not None else p[columns[y]] for p in points]
            ax.plot(xs, ys, marker=marker, ls=":", color="0.55", mfc="none", ms=7, lw=0.9,
                    label=f"paper: {label}" if y == "map_error" else None, zorder=1)
    ekf_own = [p for p in FIG3 if p[6] is not None]
    axes[1].plot([p[2] for p in ekf_own], [p[4] for p in ekf_own], marker="o", ls="--", color="0.55", mfc="none",
                 ms=7, lw=0.9, zorder=1, label="paper: DQN + EKF, EKF's own map")


def paper_series(summary):
    """The rows of the points the paper drew in Fig. 3: its methods (the two DQNs, the receding horizon, the
    heuristic, random) at its penalty levels, none of our extra series (other policies, objectives, plug-ins)."""
    return summary[_paper_drawn(summary)]


def _paper_drawn(summary) -> np.ndarray:
    """Per row: whether the paper drew its point in Fig. 3."""
    from wfmon.analysis.paper import FIG3, split_method

    drawn = {(*split_method(m), penalty) for m, penalty, *_ in FIG3}
    keys = zip(summary.controller.astype(str), summary["filter"].astype(str), summary.penalty.astype(str), strict=True)
    return np.array([(c, f if c == "dqn" else "", p) in drawn for c, f, p in keys], dtype=bool)


def fig3_figure(summary, paper: bool = True, extended: bool = False) -> Figure:
    """Fig. 3: observed, map error and wind error against fire cells flown over; points are penalty levels.

    The paper's series alone (:func:`paper_series`), or with ``extended`` every series the summary has (wfmon's
    own DQN, :data:`wfmon.jobs.identity.OURS`, with its own legend entries; our dense penalty front, earlier
    policies, the receding horizon on the DQN's reward, plug-ins).

    With ``paper``, the paper's own points are drawn too, hollow and grey, when the settings are the paper's
    (:func:`paper_mismatch`); otherwise the caption says why not.
    """
    data = _with_map_error(summary[np.isclose(summary.error_rate, PAPER_ERROR_RATE)])
    data = data if extended else data[_paper_drawn(data)]
    bars = _with_bars(data)
    fig = Figure(figsize=(15, 6.4), layout="constrained")
    axes = fig.subplots(1, 3)
    cut = 0
    labels: list[tuple] = []
    for controller, filt, label, colour, marker in fig3_methods(data):
        rows = data[(data.controller == controller) & ((data["filter"] == filt) if filt else True)]
        if rows.empty:
            continue
        for ax, (y, _) in zip(axes, PANELS):
            if rows[f"mean_{y}"].notna().any():
                cut += _errorbar(ax, rows, y, label, colour, marker, bars, labels)
    ekf = data[(data.controller == "dqn") & (data["filter"] == "ekf")]
    if not ekf.empty and ekf["mean_passive_map_error"].notna().any():
        cut += _errorbar(axes[1], ekf, "belief_map_error", "DQN + EKF, EKF's own map", OKABE_ITO["blue"], "o",
                         bars, labels, mfc="white", ls="--")
    reason = paper_mismatch(data) if paper else ""
    if paper and not reason:
        _paper_points(axes)
    _finish(fig, axes, data, bars)
    _legend_below(fig, axes)
    title = "Simulation results, every series" if extended else "Simulation results, the paper's series"
    fig.suptitle(_caption(title, data, bars, cut, paper, reason), fontsize=9)
    LabelPlacer(fig).place(labels)  # last: the layout is final, and no label covers another or a marker
    return fig


def plot_fig3(summary, path: Path, paper: bool = True, extended: bool = False) -> list[Path]:
    """:func:`fig3_figure`, saved as ``path.png`` and ``path.pdf``, its legend's entries as their description."""
    fig = fig3_figure(summary, paper, extended)
    series = [t.get_text() for legend in fig.legends for t in legend.get_texts()]
    return _save(fig, path, "Series: " + "; ".join(series))


FIDELITY_STYLE = {f"{c}_{f}" if f else c: (label, colour, marker) for c, f, label, colour, marker in METHODS
                  if c in ("dqn", "receding_horizon", "heuristic", "random")}
"""Label, colour and marker of each of the paper's methods (``FIG3``'s names) in the fidelity figure."""


def fidelity_figure(points, title: str) -> Figure:
    """Ours against the paper's, one panel a metric (log axes): the identity line, factors 1.5 either way
    dashed, each point labelled; a row for Fig. 3's points and one for Fig. 6's (15 to 35 % error) where there
    are any. Each panel's title gives its groups' geometric-mean factors (:mod:`wfmon.analysis.fidelity`).

    Args:
        points: :func:`wfmon.analysis.fidelity.fidelity_points` of one set of figures.
        title: the figure's title.
    """
    from matplotlib.lines import Line2D
    from matplotlib.ticker import FuncFormatter

    from wfmon.analysis.fidelity import GROUPS, METRICS, geometric_factors, point_label

    rows = [("Fig. 3", GROUPS[:2]), ("Fig. 6", GROUPS[2:])]
    rows = [(name, groups) for name, groups in rows if points.group.isin(groups).any()]
    fig = Figure(figsize=(16, 4.6 * len(rows) + 0.6), layout="constrained")
    axes = np.asarray(fig.subplots(len(rows), len(METRICS), squeeze=False))
    factors = geometric_factors(points).set_index("group")
    plain = FuncFormatter(lambda v, _: f"{v:g}")
    letters = iter("abcdefgh")
    for ax_row, (figure, groups) in zip(axes, rows, strict=True):
        for ax, (metric, name, floor) in zip(ax_row, METRICS, strict=True):
            part = points[(points.metric == metric) & points.group.isin(groups)]
            for row in part.itertuples(index=False):
                _, colour, marker = FIDELITY_STYLE[row.method]
                half = row.ours_ci95 if np.isfinite(row.ours_ci95) else 0.0
                ax.errorbar([row.paper], [row.ours], yerr=[[min(half, 0.95 * row.ours)], [half]], color=colour,
                            marker=marker, ms=6, capsize=1.5, lw=0.8, zorder=3)
                ax.annotate(point_label(row).replace(f", {row.error_rate:.0%}", f" {row.error_rate:.0%}"),
                            (row.paper, row.ours), xytext=(3, 2), textcoords="offset points", fontsize=5.5,
                            color=colour)
            values = points.loc[points.metric == metric, ["paper", "ours"]].to_numpy(float).ravel()
            values = values[np.isfinite(values) & (values > 0)]  # a log axis draws no zero
            lo, hi = (values.min() / 1.6, values.max() * 1.6) if values.size else (0.1, 10.0)
            line = np.array([lo, hi])
            ax.plot(line, line, color="0.3", lw=0.9, zorder=1, label="ours = paper")
            for k in (1.5, 1 / 1.5):
                ax.plot(line, line * k, color="0.6", lw=0.8, ls="--", zorder=1, label="factor 1.5" if k > 1 else None)
            if floor:
                ax.axvspan(lo, floor, color="0.9", zorder=0, label=f"paper below the {floor:.0f}-cell floor")
            ax.set(xscale="log", yscale="log", xlim=(lo, hi), ylim=(lo, hi))
            for axis in (ax.xaxis, ax.yaxis):
                axis.set_major_formatter(plain)
                axis.set_minor_formatter(FuncFormatter(lambda v, _: ""))
            ax.set_xlabel(f"paper: {name}", fontsize=8)
            ax.set_ylabel(f"ours: {name}\n(mean, 95 % t interval)", fontsize=8)
            ax.grid(alpha=0.3, which="both")
            summary = ", ".join(f"{g.removeprefix(figure + ' ')} x{factors.loc[g, name]:.2f}" for g in groups
                                if g in factors.index and np.isfinite(factors.loc[g, name]))
            ax.set_title(f"({next(letters)}) {figure}, {name}\n{summary}", loc="left", fontsize=8)
    handles = [Line2D([], [], color=c, marker=m, ls="", label=label) for label, c, m in FIDELITY_STYLE.values()]
    seen = dict(zip(*reversed(axes[0, 0].get_legend_handles_labels()), strict=True))
    fig.legend(handles + list(seen.values()), [h.get_label() for h in handles] + list(seen), fontsize=7,
               loc="outside lower center", ncol=8)
    n = points.n
    seeds = f"n = {n.min()} seeds per point" if n.min() == n.max() else f"n = {n.min()} to {n.max()} seeds per point"
    fig.suptitle(f"{title}: our means against the paper's, {seeds}; panel titles: the geometric mean over the "
                 f"points of max(r, 1/r), r = ours / paper (the cells flown over with a 100-cell floor)", fontsize=9)
    return fig


def plot_fidelity(points, path: Path, title: str) -> list[Path]:
    """:func:`fidelity_figure`, saved as ``path.png`` and ``path.pdf``."""
    return _save(fidelity_figure(points, title), path)


RATE_COLOURS = [OKABE_ITO[c] for c in ("blue", "vermillion", "green", "orange", "purple", "sky", "black")]


FIG6_SERIES = {  # (controller, filter): label, marker, line style; one colour per error rate
    ("dqn", "ekf"): ("DQN + EKF", "o", "-"), ("dqn", "pf"): ("DQN + PF", "s", "--"),
    ("dqn_wfmon", "ekf"): ("wfmon DQN + EKF (ours)", "P", "-."),
    ("dqn_wfmon", "pf"): ("wfmon DQN + PF (ours)", "X", ":"),
}


def fig6_figure(summary, paper: bool = True) -> Figure:
    """Fig. 6: the DQN controllers at each observation error rate, the paper-procedure policies and wfmon's own
    (with ``paper``, the paper's points too, hollow, when the settings are the paper's)."""
    data = _with_map_error(summary[summary.controller.isin({c for c, _ in FIG6_SERIES})])
    rates = sorted(data.error_rate.unique())
    bars = _with_bars(data)
    fig = Figure(figsize=(15, 6.4), layout="constrained")
    axes = fig.subplots(1, 3)
    styles = {filt: (marker, ls) for (c, filt), (_, marker, ls) in FIG6_SERIES.items() if c == "dqn"}
    colour = {rate: RATE_COLOURS[i % len(RATE_COLOURS)] for i, rate in enumerate(rates)}
    cut = 0
    labels: list[tuple] = []
    for rate in rates:
        for (controller, filt), (label, marker, ls) in FIG6_SERIES.items():
            rows = data[np.isclose(data.error_rate, rate) & (data["filter"] == filt) & (data.controller == controller)]
            if rows.empty:
                continue
            for ax, (y, _) in zip(axes, PANELS):
                if rows[f"mean_{y}"].notna().any():
                    cut += _errorbar(ax, rows, y, f"{label}, {rate:.0%} error", colour[rate], marker, bars, labels,
                                     ls=ls)
    reason = paper_mismatch(data[data.controller == "dqn"]) if paper else ""
    if paper and not reason:
        from wfmon.analysis.paper import FIG6

        for rate in rates:
            for filt, (marker, _) in styles.items():
                points = [p for p in FIG6 if p[0] == filt and np.isclose(p[1], rate)]
                for ax, k in zip(axes, (4, 5, 6)):
                    ax.plot([p[3] for p in points], [p[k] for p in points], marker=marker, ls=":", mfc="none",
                            color=colour[rate], alpha=0.5, ms=7, lw=0.9, zorder=1,
                            label=f"paper: DQN + {filt.upper()}, {rate:.0%}" if k == 5 and points else None)
    _finish(fig, axes, data, bars)
    _legend_below(fig, axes)
    title = "DQN controllers with observation errors (EKF's map error: its passive PF's)"
    fig.suptitle(_caption(title, data, bars, cut, paper, reason, paper_look="hollow dotted"), fontsize=9)
    LabelPlacer(fig).place(labels)
    return fig


def plot_fig6(summary, path: Path, paper: bool = True) -> list[Path]:
    """:func:`fig6_figure`, saved as ``path.png`` and ``path.pdf``."""
    return _save(fig6_figure(summary, paper), path)


def map_extent(maps) -> tuple[float, float, float, float]:
    """``(0, x, 0, y)`` metres of a seed's maps (``cell_m`` stored with them; 10 m in files from before)."""
    rows, cols = np.shape(maps["burning"])
    cell_m = float(maps["cell_m"]) if "cell_m" in maps else 10.0
    return 0.0, cols * cell_m, 0.0, rows * cell_m


def _draw_flights(ax, trace, extent: tuple[float, float, float, float] = (0.0, 1000.0, 0.0, 1000.0)) -> None:
    """Each aircraft's path and a dot where it ended, on a panel with metre axes."""
    from wfmon.task.render import AIRCRAFT_COLOURS

    for i, rows in trace.groupby("aircraft"):
        colour = AIRCRAFT_COLOURS[int(i) % len(AIRCRAFT_COLOURS)]
        ax.plot(rows.x_m, rows.y_m, color=colour, lw=1.2, label=f"aircraft {int(i) + 1}")
        ax.plot(rows.x_m.iloc[-1], rows.y_m.iloc[-1], "o", color=colour, mec="black", mew=0.5)
    ax.set_xlim(0, extent[1])
    ax.set_ylim(0, extent[3])
    ax.set_xticks([0, extent[1] / 2, extent[1]])
    ax.set_yticks([0, extent[3] / 2, extent[3]])
    ax.tick_params(labelsize=7)
    ax.set_xlabel("East (m)", fontsize=8)
    ax.set_ylabel("North (m)", fontsize=8)


def _key(fig, labels_colours: list[tuple[str, object]], aircraft: int, extra: list | None = None) -> None:
    """One legend below the panels: the map's colours (and ``extra`` handles) and each aircraft's line."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    from wfmon.task.render import AIRCRAFT_COLOURS

    handles = [Patch(facecolor=c, edgecolor="0.3", label=label) for label, c in labels_colours] + (extra or [])
    handles += [Line2D([], [], color=AIRCRAFT_COLOURS[i % len(AIRCRAFT_COLOURS)], lw=2, marker="o", mec="black",
                       mew=0.5, label=f"aircraft {i + 1} (dot: where it ended)") for i in range(aircraft)]
    width = fig.get_figwidth()  # entries a row holds without running past the canvas (about 2.6 in each)
    fig.legend(handles=handles, loc="outside lower center", ncol=max(1, min(len(handles), 5, int(width / 2.6))),
               fontsize=8)


def _seed_name(trace_path: Path) -> str:
    digits = "".join(ch for ch in trace_path.stem.rsplit("_", 1)[-1] if ch.isdigit())
    return f"seed {digits}" if digits else trace_path.stem


TRAJECTORY_COLUMNS = 4
"""Panels a row of the trajectory figure holds; more controllers take more rows."""


def plot_trajectories(jobs: list[tuple[str, tuple]], path: Path, title: str) -> list[Path]:
    """:func:`trajectories_figure`, saved as ``path.png`` and ``path.pdf``."""
    return _save(trajectories_figure(jobs, title), path)


def trajectories_figure(jobs: list[tuple[str, tuple]], title: str) -> Figure:
    """Figs. 4-5: one seed's trajectories over its final fire, a panel per controller (``jobs``: label, seed run),
    :data:`TRAJECTORY_COLUMNS` a row, the key below them within the canvas."""
    from wfmon.task.render import FIRE_CMAP, FIRE_STATES

    columns = min(len(jobs), TRAJECTORY_COLUMNS)
    rows = -(-len(jobs) // columns)
    fig = Figure(figsize=(3.6 * columns, 4.0 * rows + 0.9), layout="constrained")
    axes = fig.subplots(rows, columns, squeeze=False).ravel()
    for ax in axes[len(jobs):]:
        ax.set_axis_off()
    aircraft = 0
    for ax, (label, run) in zip(axes, jobs):
        trace_path, trace, maps = run
        state = np.where(maps["burning"], 1, np.where(maps["ever_burned"], 2, 0))
        ax.imshow(state, cmap=FIRE_CMAP, vmin=0, vmax=2, origin="lower", extent=map_extent(maps),
                  interpolation="nearest")
        _draw_flights(ax, trace, map_extent(maps))
        aircraft = max(aircraft, trace.aircraft.nunique())
        ax.set_title(f"{method_label(label)}, {_seed_name(trace_path)}", fontsize=9)
    _key(fig, list(zip(FIRE_STATES, FIRE_CMAP.colors, strict=True)), aircraft)
    fig.suptitle(title, fontsize=10)
    return fig


def plot_belief_maps(jobs: dict[tuple[str, float], tuple], path: Path, title: str) -> list[Path]:
    """One seed's final belief map per DQN controller (rows) and observation error (columns), with the outline
    of what truly burned and the flights: where a controller thought the fire was."""
    from matplotlib.lines import Line2D

    labels = sorted({label for label, _ in jobs})
    rates = sorted({rate for _, rate in jobs})
    fig = Figure(figsize=(2.9 * len(rates), 3.2 * len(labels) + 0.8), layout="constrained")
    axes = fig.subplots(len(labels), len(rates), squeeze=False)
    aircraft = 0
    for (r, label), (c, rate) in itertools.product(enumerate(labels), enumerate(rates)):
        ax = axes[r, c]
        ax.set_title(f"{method_label(label)}, {rate:.0%} error", fontsize=9)
        if (label, rate) not in jobs:
            ax.set_axis_off()
            continue
        _, trace, maps = jobs[label, rate]
        if "belief" not in maps:
            ax.set_axis_off()
            continue
        extent = map_extent(maps)
        ax.imshow(maps["belief"], cmap="Oranges", vmin=0, vmax=1.4, origin="lower", extent=extent,
                  interpolation="nearest")
        ax.contour(maps["ever_burned"].astype(float), levels=[0.5], colors="k", linewidths=0.8, origin="lower",
                   extent=extent)
        _draw_flights(ax, trace, extent)
        aircraft = max(aircraft, trace.aircraft.nunique())
    _key(fig, [("believed burning at the end", matplotlib.colormaps["Oranges"](1 / 1.4)),
               ("believed not burning", matplotlib.colormaps["Oranges"](0.0))], aircraft,
         extra=[Line2D([], [], color="k", lw=0.8, label="what truly burned (outline)")])
    fig.suptitle(title, fontsize=10)
    return _save(fig, path)


STABLE_METADATA = {".png": None, ".pdf": {"CreationDate": None}}
"""A PDF stamps the time it was drawn unless told not to: without it, the same results draw the same bytes."""


def _save(fig, path: Path, description: str = "") -> list[Path]:
    """``fig`` as ``path.png`` and ``path.pdf``; ``description`` (its series) in the files' own metadata (PNG
    ``Description``, PDF ``Subject``), which a reader or a test reads without looking at the pixels."""
    written = []
    for suffix, metadata in STABLE_METADATA.items():
        out = path.parent / f"{path.name}{suffix}"  # not with_suffix: "fire.wind_max=0.2" has a dot of its own
        if description:
            metadata = {**(metadata or {}), ("Description" if suffix == ".png" else "Subject"): description}
        with atomic_write(out, "wb") as handle:
            fig.savefig(handle, format=suffix[1:], dpi=110, metadata=metadata)
        written.append(out)
    return written




SCALING_KEYS = {"aircraft.count": "Number of aircraft"}
"""Swept keys with a figure of their own (:func:`scaling_figure`): each metric against the key's value."""
SCALING_PANELS = [PANELS[0], PANELS[1], ("fire_cells_flown_over", X_LABEL)]
PER_AIRCRAFT = ("observed_per_aircraft", "Fire cells observed per aircraft\n(observed / aircraft.count)")
"""The aircraft count's extra panel: what each aircraft adds (a team that splits the fire keeps it level)."""


def scaling_figure(summary, key: str) -> Figure:
    """Fire cells observed, the map error and the cells flown over against a swept number (``aircraft.count``;
    then also the cells observed per aircraft), one line per controller (and filter) at each penalty, with 95 % t
    intervals."""
    data = _with_map_error(summary.assign(_x=summary[key].astype(float)))
    panels = SCALING_PANELS
    if key == "aircraft.count":  # a mean and its interval, per aircraft
        data = data.assign(mean_observed_per_aircraft=data.mean_fire_cells_observed / data["_x"],
                           ci95_observed_per_aircraft=data.ci95_fire_cells_observed / data["_x"])
        panels = [PANELS[0], PER_AIRCRAFT, *SCALING_PANELS[1:]]
    bars = _with_bars(data)
    fig = Figure(figsize=(5 * len(panels), 5.6), layout="constrained")
    axes = fig.subplots(1, len(panels))
    cut = 0
    penalties = sorted(data.penalty.astype(str).unique(), key=lambda p: (p != "off", p))  # off first, solid
    styles = dict(zip(penalties, itertools.cycle(LINE_STYLES)))
    trained_with_4 = (data.controller == "dqn_4ac").any()
    for controller, filt, label, colour, marker in fig3_methods(data):
        rows = data[(data.controller == controller) & ((data["filter"] == filt) if filt else True)]
        if controller == "dqn" and trained_with_4:
            label += ", trained with 2 aircraft"
        for penalty in penalties:
            line = rows[rows.penalty.astype(str) == penalty].sort_values("_x")
            if line.empty:
                continue
            name = label if len(penalties) == 1 else f"{label}, {_penalty_text(penalty)}"
            for ax, (y, _) in zip(axes, panels):
                lo, hi, c = _interval(line, y) if bars else (None, None, 0)
                cut += c
                ax.errorbar(line["_x"], line[f"mean_{y}"], yerr=None if lo is None else [lo, hi], color=colour,
                            marker=marker, ms=6, capsize=2, lw=1.3, ls=styles[penalty], label=name)
    ticks = sorted(data["_x"].unique())
    for ax in axes:  # counts that double: 1, 2, 4, 8 evenly spaced
        ax.set_xscale("log", base=2)
        ax.set_xticks(ticks, [f"{t:g}" for t in ticks])
        ax.minorticks_off()
    _finish(fig, axes, data, bars, panels, SCALING_KEYS.get(key, key))
    _legend_below(fig, axes)
    fig.suptitle(_caption(SCALING_KEYS.get(key, key), data, bars, cut, paper=False, reason="",
                          labels=f"; penalty {penalties[0]}" if len(penalties) == 1 else ""), fontsize=9)
    return fig


def plot_scaling(summary, key: str, path: Path) -> list[Path]:
    """:func:`scaling_figure`, saved as ``path.png`` and ``path.pdf``."""
    return _save(scaling_figure(summary, key), path)
