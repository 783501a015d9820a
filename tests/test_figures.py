"""What the figures say: n, intervals that never go below zero for a count, no interval claimed from too few
seeds, the paper's points only where the settings are the paper's, labels, units, legends and colours."""

import io

import matplotlib.colors
import numpy as np
import pandas as pd
import pytest

from wfmon.analysis.figures import fig3_figure, fig6_figure, method_label, plot_trajectories, trajectories_figure
from wfmon.analysis.results import summarise
from wfmon.learn.figures import validation_figure
from wfmon.palette import OKABE_ITO
from wfmon.store.episodes import COLUMNS


def episodes(seeds: int, spread: float = 1.0, **extra) -> pd.DataFrame:
    """Two controllers at two penalties; counts near zero with a wide spread (t intervals reaching below 0)."""
    rng = np.random.default_rng(0)
    rows = []
    for controller, filt in (("dqn", "ekf"), ("random", "ekf")):
        for penalty, over in (("off", 0.0), ("high", 20.0)):
            for seed in range(seeds):
                row = {c: 0.0 for c in COLUMNS}
                row.update(controller=controller, filter=filt, penalty=penalty, over_fire=over, error_rate=0.1,
                           profile="default", seed=seed, config_hash=f"{controller}{penalty}", policy="",
                           fire_cells_flown_over=float(rng.integers(0, 40) * spread),
                           fire_cells_observed=float(rng.integers(0, 30) * spread),
                           belief_map_error=float(rng.integers(0, 50)), passive_map_error=float(rng.integers(0, 50)),
                           wind_error=float(rng.uniform(0, 0.05)), **extra)
                rows.append(row)
    return pd.DataFrame(rows)


def caption(fig) -> str:
    return " ".join(fig._suptitle.get_text().split())


def bar_segments(fig):
    """Every interval bar drawn: the (x, y) end points of each error-bar segment."""
    out = []
    for ax in fig.axes:
        for container in ax.containers:
            for collection in container.lines[2]:
                out += [np.asarray(seg) for seg in collection.get_segments()]
    return out


def test_fig3_shows_n_and_cuts_count_intervals_at_zero(capsys):
    e = episodes(8, spread=1.0)
    # Skewed counts: mostly 0 with a few large, so that mean - t s / sqrt(n) < 0.
    e.loc[e.seed > 1, ["fire_cells_flown_over", "fire_cells_observed"]] = 0.0
    fig = fig3_figure(summarise(e))
    text = caption(fig)
    assert "n = 8 seeds per point" in text and "95 % t intervals" in text
    cut = int(text.split(" cut)")[0].rsplit("(", 1)[1])
    assert cut > 0
    segments = bar_segments(fig)
    assert segments and min(seg.min() for seg in segments) >= 0.0  # no bar below zero, in x or y


def test_with_fewer_than_five_seeds_no_interval_is_drawn_or_claimed():
    fig = fig3_figure(summarise(episodes(2)))
    text = caption(fig)
    assert "n = 2 seeds per point" in text and "no interval bars" in text and "95 %" not in text
    assert bar_segments(fig) == []
    assert any("too few for confidence intervals" in t.get_text() for t in fig.texts)


def test_the_paper_s_points_only_where_the_settings_are_the_paper_s():
    same = fig3_figure(summarise(episodes(6)))
    labels = [t.get_text() for t in same.legends[0].get_texts()]
    paper = [lb for lb in labels if lb.startswith("paper: ")]
    assert len(paper) == len(set(paper)) >= 5  # one entry per paper series
    assert {"paper: DQN + EKF", "paper: Random", "paper: Heuristic"} <= set(paper)
    short = episodes(6)
    short["time_limit_s"] = 30.0  # a swept key, as wfmon evaluate time_limit_s=30 records it
    other = fig3_figure(summarise(short))
    assert not [t.get_text() for t in other.legends[0].get_texts() if t.get_text().startswith("paper")]
    assert "The paper's points are not drawn: episodes of 30.0 s (the paper's: 300 s)" in caption(other)
    wind = episodes(6)
    wind["fire.wind_max"] = 0.2
    assert "fire.wind_max=0.2" in caption(fig3_figure(summarise(wind)))
    passive = episodes(6)
    passive["filter.passive_pf"] = True  # which maps are kept: still the paper's setting
    assert "not drawn" not in caption(fig3_figure(summarise(passive)))


def test_fig3_labels_points_letters_panels_and_gives_units():
    fig = fig3_figure(summarise(episodes(6)))
    axes = fig.axes[:3]
    assert [ax.get_title(loc="left") for ax in axes] == ["(a)", "(b)", "(c)"]
    notes = set()
    for ax in axes:
        assert "(" in ax.get_xlabel() and "(" in ax.get_ylabel()  # a definition or unit in every label
        notes |= {t.get_text() for t in ax.texts}
    assert {"off", "high"} <= notes  # points carry their penalty (where a label has room beside its point)
    assert "40 m" in axes[0].get_xlabel() and "Hamming" in axes[1].get_ylabel()


def test_fig3_labels_of_coinciding_points_do_not_overprint():
    """Two series on the very same points (a plug-in that flies as the heuristic): each label finds a free
    place, or is left out; none is drawn over another."""
    e = episodes(6)
    twin = e[e.controller == "heuristic"].assign(controller="twin", config_hash=lambda f: f.config_hash + "t")
    fig = fig3_figure(summarise(pd.concat([e, twin])), extended=True)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    for ax in fig.axes[:3]:
        boxes = [t.get_window_extent(renderer) for t in ax.texts if t.get_gid() == "point-label"]
        assert boxes and not any(a.overlaps(b) for i, a in enumerate(boxes) for b in boxes[i + 1:])


def test_every_series_colour_is_colour_blind_safe():
    e = episodes(6)
    rates = []
    for rate in (0.1, 0.2, 0.35):
        part = e[e.controller == "dqn"].copy()
        part["error_rate"], part["config_hash"] = rate, part.config_hash + str(rate)
        rates.append(part)
    allowed = {matplotlib.colors.to_hex(c) for c in OKABE_ITO.values()}
    for fig in (fig3_figure(summarise(e)), fig6_figure(summarise(pd.concat(rates)))):
        for ax in fig.axes:
            for line in ax.get_lines():
                colour = matplotlib.colors.to_hex(line.get_color())
                r, g, b = matplotlib.colors.to_rgb(colour)
                assert colour in allowed or r == g == b, colour  # a palette colour, or a grey
    yellow = "#f0e442"
    assert yellow not in allowed  # too pale on white (Fig. 6's 35 % series was)


def test_trajectory_figures_have_metres_readable_names_and_a_key(tmp_path):
    trace = pd.DataFrame({"aircraft": [0, 0, 1, 1], "x_m": [100.0, 200.0, 800.0, 700.0],
                          "y_m": [100.0, 300.0, 900.0, 600.0]})
    maps = {"burning": np.zeros((100, 100), bool), "ever_burned": np.zeros((100, 100), bool)}
    maps["burning"][40:50, 40:50] = True
    maps["ever_burned"][35:55, 35:55] = True
    jobs = [("receding_horizon", (tmp_path / "trace_seed3.csv", trace, maps)),
            ("dqn + pf", (tmp_path / "trace_seed3.csv", trace, maps))]
    written = plot_trajectories(jobs, tmp_path / "t", "Trajectories")
    assert all(p.stat().st_size > 0 for p in written)
    fig = trajectories_figure(jobs, "Trajectories")  # two panels: the key still whole on the canvas
    fig.savefig(io.BytesIO(), format="png")
    key = fig.legends[0].get_window_extent()
    assert fig.bbox.x0 <= key.x0 and key.x1 <= fig.bbox.x1 and fig.bbox.y0 <= key.y0
    assert method_label("receding_horizon") == "Receding horizon" and method_label("dqn + pf") == "DQN + PF"
    assert method_label("dqn_finetune + ekf") == "DQN + EKF, earlier policies (fine-tuned)"


@pytest.mark.parametrize("label", ["dqn + ekf", "heuristic"])
def test_the_trajectory_figure_s_artists(tmp_path, label, monkeypatch):
    import wfmon.analysis.figures as figures

    kept = {}
    monkeypatch.setattr(figures, "_save", lambda fig, path: kept.setdefault("fig", fig) and [])
    trace = pd.DataFrame({"aircraft": [0, 1], "x_m": [100.0, 800.0], "y_m": [100.0, 900.0]})
    maps = {"burning": np.zeros((100, 100), bool), "ever_burned": np.zeros((100, 100), bool)}
    figures.plot_trajectories([(label, (tmp_path / "trace_seed0.csv", trace, maps))], tmp_path / "t", "T")
    fig = kept["fig"]
    ax = fig.axes[0]
    assert ax.get_title() == f"{method_label(label)}, seed 0" and "_" not in ax.get_title()
    assert ax.get_xlabel() == "East (m)" and ax.get_ylabel() == "North (m)"
    assert list(ax.get_xticks()) == [0, 500, 1000] and list(ax.get_yticks()) == [0, 500, 1000]
    key = [t.get_text() for t in fig.legends[0].get_texts()]
    assert key[:3] == ["unburnt (fuel left)", "burning", "burnt out"]
    assert key[3].startswith("aircraft 1") and key[4].startswith("aircraft 2")


def test_a_folder_without_the_paper_s_error_rate_plots_without_fig3(cli, tmp_path):
    e = episodes(6)
    e["error_rate"] = 0.25
    (tmp_path / "job").mkdir()
    e.to_csv(tmp_path / "job" / "episodes.csv", index=False)
    run = cli("plot", str(tmp_path))
    assert run.returncode == 0, run.stderr
    assert "no Fig. 3" in run.stderr and not (tmp_path / "figures" / "fig3.png").exists()


def test_a_long_set_of_swept_keys_names_its_figures_within_a_file_name_and_apart():
    """results/deviations splits by eleven keys: the figure names are cut, and a hash keeps them apart."""
    from wfmon.analysis.report import MAX_SUFFIX, _group_names

    keys = ["profile", *(f"controller.receding_horizon.key_{i}" for i in range(11))]
    one, _, _ = _group_names(keys, ("reference", *range(11)), plain=False)
    other, _, _ = _group_names(keys, ("reference", *range(10), 99), plain=False)
    assert len(one) == len(other) == MAX_SUFFIX and one != other and one[:60] == other[:60]
    short, _, _ = _group_names(["profile", "aircraft.count"], ("default", 4), plain=False)
    assert short == "_default_aircraft.count=4"  # the names committed figures have


def test_the_wfmon_dqn_has_its_own_legend_entries_in_the_extended_fig3_and_in_fig6_not_in_the_paper_s_fig3():
    e = episodes(6)
    ours = e[e.controller == "dqn"].assign(controller="dqn_wfmon", config_hash=lambda d: d.config_hash + "w")
    both = pd.concat([e, ours])
    labels = {t.get_text() for t in fig3_figure(summarise(both), extended=True).legends[0].get_texts()}
    assert {"DQN + EKF", "wfmon DQN + EKF (ours, train=wfmon)"} <= labels
    paper_only = {t.get_text() for t in fig3_figure(summarise(both)).legends[0].get_texts()}
    assert "DQN + EKF" in paper_only and not any("wfmon" in label for label in paper_only)
    noisy = pd.concat([both[both.controller.str.startswith("dqn")].assign(
        error_rate=rate, config_hash=lambda d, r=rate: d.config_hash + str(r)) for rate in (0.1, 0.35)])
    labels = {t.get_text() for t in fig6_figure(summarise(noisy)).legends[0].get_texts()}
    assert {"DQN + EKF, 35% error", "wfmon DQN + EKF (ours), 35% error", "wfmon DQN + EKF (ours), 10% error"} <= labels


def test_a_validation_at_two_error_rates_draws_each_rate_s_cells():
    """A run validated at 10 % and 35 % error chooses on the mean over both: its figure draws the cells of each
    rate apart, each point the mean of that rate's seeds at that snapshot."""
    rows = pd.DataFrame([{"samples": n, "seed": seed, "error_rate": rate, "return_mean": 1.0,
                          "fire_cells_observed": (100 if rate == 0.1 else 60) + seed + n // 1000,
                          "fire_cells_flown_over": 10.0, "belief_map_error": 1.0}
                         for n in (1000, 2000) for seed in (0, 2) for rate in (0.1, 0.35)])
    table = pd.DataFrame({"samples": [1000, 2000], "return_mean": [1.0, 1.0], "return_ci95": [0.1, 0.1],
                          "fire_cells_observed": [81.0, 82.0], "fire_cells_flown_over": [10.0, 10.0], "seeds": 2,
                          "chosen": [False, True]})
    fig = validation_figure(table, rows=rows)
    lines = {line.get_label(): line for line in fig.axes[1].get_lines()}
    assert sorted(lines) == sorted(f"fire cells {what}, {rate} % error" for what in ("observed", "flown over")
                                   for rate in (10, 35))
    assert list(lines["fire cells observed, 10 % error"].get_ydata()) == [102, 103]  # seeds 0 and 2: + 1
    assert list(lines["fire cells observed, 35 % error"].get_ydata()) == [62, 63]
    assert "each at 10 %, 35 % error" in fig.axes[0].get_legend().get_texts()[-1].get_text()
    one = validation_figure(table, rows=rows[rows.error_rate == 0.1])
    assert [line.get_label() for line in one.axes[1].get_lines()] == ["fire cells observed", "fire cells flown over"]


def test_plot_draws_the_scaling_figure_and_table_from_the_points_its_table_compares(tmp_path, monkeypatch, caplog):
    """A folder flown at one and two aircraft, the DQN also at 35 % error: ``aircraft_count.png`` and the
    dominance table are written, and the figure's lines run through the 10 % points alone."""
    import wfmon.analysis.report as report

    for count in (1, 2):
        for rate in (0.1, 0.35):
            e = episodes(6, **{"aircraft.count": count}).assign(error_rate=rate)
            e = e[(e.controller == "dqn") | (rate == 0.1)].replace({"controller": {"random": "receding_horizon"}})
            for (controller, penalty), rows in e.groupby(["controller", "penalty"]):
                job = tmp_path / f"aircraft.count={count},{controller},{penalty},{rate}"
                job.mkdir()
                rows.assign(config_hash=job.name).to_csv(job / "episodes.csv", index=False)
    drawn, plot = [], report.plot_scaling

    def recorded(points, key, path):
        drawn.append(points)
        return plot(points, key, path)

    monkeypatch.setattr(report, "plot_scaling", recorded)
    written = {p.name for p in report.plot_results(tmp_path)}
    assert {"aircraft_count.png", "aircraft_count_dominance.md", "aircraft_count_dominance.csv"} <= written
    assert len(drawn) == 1 and set(drawn[0].error_rate) == {0.1} and len(drawn[0]) == 8  # 2 counts x 4 points
    assert "show profile default at 10% error only (4 of 12 points left out)" in caplog.text
    table = (tmp_path / "figures" / "aircraft_count_dominance.md").read_text()
    assert "| 1 | " in table and "| 2 | " in table
    from wfmon.analysis.figures import scaling_figure

    lines = {bars.get_label(): bars.lines[0] for bars in scaling_figure(drawn[0], "aircraft.count").axes[0].containers}
    assert lines["DQN + EKF, off"].get_linestyle() == "-" and lines["DQN + EKF, high"].get_linestyle() == "--"
