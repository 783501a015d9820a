"""The fidelity measure: ours over the paper's per point and metric, the floor for counts near zero, the
geometric-mean factor, and what ``wfmon plot`` writes from it."""

import numpy as np
import pandas as pd
import pytest

from wfmon.analysis.fidelity import (
    COUNT_FLOOR,
    FIG3_ALL,
    GROUPS,
    fidelity_markdown,
    fidelity_points,
    geometric_factors,
    paper_points,
)
from wfmon.analysis.figures import fidelity_figure, fig3_figure, paper_series
from wfmon.analysis.paper import FIG3, paper_summary

METRIC_COLUMNS = ("fire_cells_flown_over", "fire_cells_observed", "belief_map_error", "passive_map_error",
                  "wind_error")


def as_ours(summary: pd.DataFrame, n: int = 100) -> pd.DataFrame:
    """The paper's own points as a summary of ours (n seeds, half-widths 1 %), profile "default"."""
    out = summary.assign(profile="default", n=n)
    for m in METRIC_COLUMNS:
        out[f"ci95_{m}"] = 0.01 * out[f"mean_{m}"]
    return out


def test_the_paper_against_itself_is_a_factor_one_everywhere():
    points = fidelity_points(as_ours(paper_summary()))
    # 13 Fig. 3 points x 4 metrics; Fig. 6: 6 points at 15 and 35 % x 4, at 25 % the cells flown over only
    assert len(points) == 13 * 4 + 2 * 6 * 4 + 6
    assert np.allclose(points.factor, 1.0) and np.allclose(points.ratio, 1.0)
    factors = geometric_factors(points)
    assert list(factors.group) == [*GROUPS, FIG3_ALL] and list(factors.points) == [7, 6, 18, 13]
    assert np.allclose(factors.drop(columns=["group", "points"]).to_numpy(float), 1.0)


def test_a_factor_is_symmetric_and_its_geometric_mean_does_not_cancel():
    ours = as_ours(paper_summary())
    baselines = ours.controller != "dqn"
    ours.loc[baselines & (ours.controller == "random"), "mean_fire_cells_observed"] *= 2.0
    ours.loc[baselines & (ours.controller == "heuristic") & (ours.penalty == "off"), "mean_fire_cells_observed"] /= 2
    points = fidelity_points(ours)
    observed = points[(points.metric == "fire_cells_observed") & (points.group == GROUPS[0])].set_index("method")
    assert observed.loc["random", "factor"] == pytest.approx(2.0)
    assert observed.loc["random", "ratio"] == pytest.approx(2.0)
    heuristic = observed.loc["heuristic"].set_index("penalty")
    assert heuristic.loc["off", "factor"] == pytest.approx(2.0) and heuristic.loc["off", "ratio"] == pytest.approx(0.5)
    factors = geometric_factors(points).set_index("group")
    # two points off by 2 (one each way) among 7: exp(2 ln 2 / 7), not 1; among Fig. 3's 13: exp(2 ln 2 / 13)
    assert factors.loc[GROUPS[0], "observed"] == pytest.approx(np.exp(2 * np.log(2) / 7))
    assert factors.loc[FIG3_ALL, "observed"] == pytest.approx(np.exp(2 * np.log(2) / 13))


def test_a_count_near_zero_is_compared_with_the_floor():
    ours = as_ours(paper_summary())
    high = (ours.controller == "dqn") & (ours["filter"] == "ekf") & (ours.penalty == "high") & (ours.error_rate == 0.1)
    ours.loc[high, "mean_fire_cells_flown_over"] = 268.0  # the paper's: 23.6
    points = fidelity_points(ours)
    row = points[(points.method == "dqn_ekf") & (points.penalty == "high") & (points.error_rate == 0.1)
                 & (points.metric == "fire_cells_flown_over")].iloc[0]
    assert row.ratio == pytest.approx(268.0 / 23.6)  # 11.4: the raw ratio is kept in the table
    assert row.factor == pytest.approx((268.0 + COUNT_FLOOR) / (23.6 + COUNT_FLOOR))  # 2.98
    observed = points[(points.metric == "fire_cells_observed")]
    assert np.allclose(observed.factor, 1.0)  # no floor on the other metrics


def test_the_map_error_is_the_particle_filter_s_and_the_copied_points_are_left_out():
    ours = as_ours(paper_summary())
    ekf = (ours.controller == "dqn") & (ours["filter"] == "ekf") & (ours.error_rate == 0.1)
    ours.loc[ekf, "mean_belief_map_error"] *= 3.0  # DQN + EKF's own map: not what the PF map panel compares
    points = fidelity_points(ours)
    assert np.allclose(points[points.metric == "map_error"].factor, 1.0)
    copied = points[np.isclose(points.error_rate, 0.25)]
    assert set(copied.metric) == {"fire_cells_flown_over"}
    assert len(paper_points()) == len(points)


def test_only_the_points_we_have_are_compared():
    ours = as_ours(paper_summary())
    ours = ours[(ours.controller == "random")]
    points = fidelity_points(ours)
    assert set(points.method) == {"random"} and len(points) == 4
    assert list(geometric_factors(points).group) == [GROUPS[0]]


def test_the_markdown_and_the_figure_name_every_group_and_point():
    points = fidelity_points(as_ours(paper_summary()))
    text = fidelity_markdown([("Profile `default`", points)])
    assert "| Profile `default`, Fig. 3 baselines | 7 | 100 | 1.00 | 1.00 | 1.00 | 1.00 | 1.00 |" in text
    assert "| RH max | 100 | 140 / 140 = 1.00 (x1.00) |" in text
    fig = fidelity_figure(points, "Profile default")
    assert len(fig.axes) == 8  # Fig. 3 and Fig. 6, a panel per metric
    labels = {t.get_text() for ax in fig.axes for t in ax.texts}
    assert {"RH max", "DQN + PF low", "DQN + EKF high 35%"} <= labels
    for ax in fig.axes:
        assert ax.get_xscale() == ax.get_yscale() == "log"


def test_the_headline_fig3_draws_the_paper_s_series_only():
    ours = as_ours(paper_summary())
    at_10 = ours[np.isclose(ours.error_rate, 0.1)]
    extra = pd.concat([at_10[(at_10.controller == "dqn")].assign(penalty="lambda0.5"),
                       at_10[at_10.controller == "receding_horizon"].assign(controller="receding_horizon_reward"),
                       at_10[at_10.controller == "random"].assign(controller="frontier")])
    summary = pd.concat([at_10, extra], ignore_index=True).assign(over_fire=0.0)
    assert len(paper_series(summary)) == len(FIG3)

    def labels(fig):
        return {t.get_text() for legend in fig.legends for t in legend.get_texts()}

    def penalties(fig):
        return {t.get_text() for ax in fig.axes for t in ax.texts}

    headline, extended = fig3_figure(summary), fig3_figure(summary, extended=True)
    assert not {"Frontier", "Receding horizon, DQN reward"} & labels(headline)
    assert "λ=0.5" not in penalties(headline)
    assert {"Frontier", "Receding horizon, DQN reward"} <= labels(extended) and "λ=0.5" in penalties(extended)
    assert "the paper's series" in headline._suptitle.get_text()


@pytest.mark.slow  # every figure of a folder, drawn
def test_plot_writes_the_fidelity_and_claims_files_where_the_settings_are_the_paper_s(tmp_path):
    from wfmon.analysis.report import plot_results
    from wfmon.store.episodes import COLUMNS

    rng = np.random.default_rng(0)
    rows = []
    for method, penalty, flown, observed, error, wind, passive in FIG3:  # the paper's means, with noise
        controller, _, filt = method.partition("_") if method.startswith("dqn") else (method, "", "ekf")
        for seed in range(6):
            row = {c: 0.0 for c in COLUMNS}
            row.update(controller=controller, filter=filt, penalty=penalty, over_fire=0.0, error_rate=0.1,
                       profile="default", seed=seed, config_hash=f"{method}{penalty}", policy="",
                       fire_cells_flown_over=round(flown * rng.uniform(0.9, 1.1)), fire_cells_observed=round(observed),
                       belief_map_error=round(error), passive_map_error=round(passive or error), wind_error=wind)
            rows.append(row)
    (tmp_path / "job").mkdir()
    pd.DataFrame(rows).to_csv(tmp_path / "job" / "episodes.csv", index=False)
    plot_results(tmp_path)
    figures = tmp_path / "figures"
    factors = pd.read_csv(figures / "fidelity_factors.csv")
    assert list(factors.group) == [*GROUPS[:2], FIG3_ALL] and set(factors.set) == {"Profile default"}
    assert factors["observed"].tolist() == pytest.approx([1.0, 1.0, 1.0], abs=1e-3)  # the paper's means, rounded
    assert 1.0 < factors["flown over"].max() < 1.1
    points = pd.read_csv(figures / "fidelity.csv")
    assert len(points) == 13 * 4 and (figures / "fidelity.png").stat().st_size > 5000
    claims = pd.read_csv(figures / "claims.csv")
    # the DQN flew the paper's three penalties only: no second, like-for-like set of rows
    assert set(claims.dqn_points) == {"all levels flown"} and set(claims.seeds) == {"6 seeds"}
    first = claims[claims.claim == "DQN + EKF dominates every baseline on every metric"].iloc[0]
    assert (first.of, first.on_means) == (21, 20)  # as the paper's own means give (receding horizon low's map)
    assert {"significant_t", "significant_wilcoxon", "significant_bootstrap"} <= set(claims.columns)
