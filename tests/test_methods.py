"""Verdicts about training methods (wfmon.analysis.methods): the analysis plan read, then applied to made-up
networks and baselines whose per-seed results are known, paired by seed."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from wfmon.analysis import methods
from wfmon.analysis.plan import load_plan
from wfmon.errors import HarnessError

ROOT = Path(__file__).resolve().parents[1]
PLAN = ROOT / "results" / "paper" / "plan.yaml"


@pytest.fixture(scope="module")
def plan():
    """The committed plan with fewer resamples (the verdicts of these worlds do not hang on the last digit), enough
    that the smallest p-value, 2 / (B + 1), survives Bonferroni over 3 points and Holm over 21 pairs."""
    return replace(load_plan(PLAN), resamples=4000)  # above 2 x 63 / 0.05: the bootstrap p-value's floor survives


def test_the_committed_plan_names_five_networks_a_point_under_its_primary_profile(plan):
    assert plan.profiles == ("reference", "default")
    assert plan.wind_primary == "wind_error_mean" and plan.wind_secondary == "wind_error"
    assert set(plan.filters) == {"ekf", "pf"} and plan.levels == {"off": 0.0, "low": 1.0, "high": 5.0}
    nets = plan.networks("reference")
    assert len(nets) == 6 and all(len(files) == 5 for files in nets.values())
    assert nets["pf", "low"][3] == "dqn_pf_low_reference_s3.pt"
    assert plan.networks("default")["ekf", "off"] == {0: "dqn_ekf_off_s0.pt", 1: "dqn_ekf_off_s1.pt",
                                                       2: "dqn_ekf_off_s2.pt"}
    assert len(plan.baselines) * len(plan.panels) == 21
    assert not set(plan.test_seeds) & set(plan.confirmation_seeds) and not set(plan.test_seeds) & set(
        plan.validation_seeds) and not set(plan.confirmation_seeds) & set(plan.validation_seeds)
    for level in plan.levels:  # the plan's lambda is the penalty file's
        text = (ROOT / "conf" / "penalty" / f"{level}.yaml").read_text()
        assert f"over_fire: {plan.levels[level]}" in text


@pytest.mark.parametrize(("edit", "message"), [
    (("seeds:", "seedz:"), "unknown key 'seedz'"),
    (("  alpha: 0.05", "  alpha: 5"), "dominance.alpha must be a number in"),
    (("  primary: reference", "  primary: nowhere"), "no profile 'nowhere'"),
    (("reference: [0, 1, 2, 3, 4]", "reference: [0, -1]"), r"training_seeds.reference\[1\] must be an integer"),
    (("test: [0, 99]", "test: [99, 0]"), "seeds.test must be"),
    (("  resamples: 10000", ""), "missing key bootstrap.resamples"),
])
def test_a_bad_plan_is_one_line_naming_the_key_and_the_file(tmp_path, edit, message):
    bad = tmp_path / "plan.yaml"
    bad.write_text(PLAN.read_text().replace(*edit))
    with pytest.raises(HarnessError, match=message) as info:
        load_plan(bad)
    assert str(bad) in str(info.value) and "\n" not in str(info.value)


def test_a_plan_that_is_not_yaml_or_not_there_is_named(tmp_path):
    with pytest.raises(HarnessError, match="cannot read the analysis plan"):
        load_plan(tmp_path / "nope.yaml")
    (tmp_path / "plan.yaml").write_text("a: [\n")
    with pytest.raises(HarnessError, match="not YAML"):
        load_plan(tmp_path / "plan.yaml")


def world(plan, n_seeds=30, profile="reference", seed=0, network_offsets=None) -> pd.DataFrame:
    """Baselines and every planned network under ``profile`` on seeds 0..n-1 at 10 % error: each seed's fire
    moves every controller alike; the DQN observes 400 cells more than any baseline, maps 100 cells and the
    wind 0.02 better, and flies over less than the baselines at every level."""
    rng = np.random.default_rng(seed)
    fire = rng.normal(0, 300, n_seeds)
    rows = []

    def add(controller, filt, penalty, policy, observed, flown, map_err, wind, rate=0.1):
        for s in range(n_seeds):
            rows.append({"controller": controller, "filter": filt, "penalty": penalty, "profile": profile,
                         "error_rate": rate, "seed": s, "policy": policy,
                         "fire_cells_observed": observed + fire[s] + rng.normal(0, 10),
                         "fire_cells_flown_over": max(0.0, flown + rng.normal(0, 10)),
                         "belief_map_error": map_err + 300 + rng.normal(0, 10),
                         "passive_map_error": map_err + fire[s] / 10 + rng.normal(0, 5),
                         "wind_error": wind + rng.normal(0, 0.005), "wind_error_mean": wind + rng.normal(0, 0.005)})

    flown = {"off": 3000.0, "low": 1000.0, "high": 100.0, "max": 50.0}
    for controller, penalty in plan.baselines:
        add(controller, "ekf", penalty, "", 1500.0, flown[penalty] + 500, 600.0, 0.25)
    for (filt, level), files in plan.networks(profile).items():
        for seed_, name in files.items():
            offset = (network_offsets or {}).get((filt, level, seed_), 0.0)
            add("dqn", filt, level, f"results/policies/{name}", 1900.0 + offset, flown[level], 500.0, 0.23)
            add("dqn", filt, level, f"results/policies/{name}", (1900.0 + offset) * 0.8, flown[level], 500.0, 0.23,
                rate=0.35)
    return pd.DataFrame(rows)


def test_a_method_that_leads_every_baseline_dominates_all_21_pairs_in_every_network(plan):
    episodes = world(plan)
    ekf, pf = methods.method_dominance(episodes, plan, "reference", plan.wind_primary, range(30), "test", 0.1)
    for v in (ekf, pf):
        assert (v.of, v.on_means, v.holds) == (21, 21, True)
        assert v.significant == {"two_level": 21, "network_t": 21}
        assert v.network_share == 1.0 and v.every_network == 21 and v.improvement > 0.95
        assert not v.partial and v.networks.count("5/5") == 3


def test_one_network_that_fails_shows_in_the_share_not_the_method_s_mean(plan):
    offsets = {("pf", level, 4): -900.0 for level in plan.levels}  # one training seed observes far less
    episodes = world(plan, network_offsets=offsets)
    pf = methods.method_dominance(episodes, plan, "reference", plan.wind_primary, range(30), "test", 0.1)[1]
    assert pf.on_means == 21  # the mean over five networks still leads: 400 - 900 / 5 > 0
    observed = [p for p in pf.pairs if p.panel.name == "observed"]
    assert all(p.deciding.dominating_networks == 4 for p in observed)
    assert pf.every_network == 14 and pf.network_share == pytest.approx((14 + 7 * 0.8) / 21)
    assert pf.significant["network_t"] < pf.significant["two_level"] or pf.significant["network_t"] < 21


def test_networks_not_yet_flown_make_the_verdict_partial_and_are_named(plan):
    episodes = world(plan)
    episodes = episodes[~episodes.policy.str.endswith(("ekf_high_reference_s3.pt", "ekf_high_reference_s4.pt"))]
    ekf = methods.method_dominance(episodes, plan, "reference", plan.wind_primary, range(30), "test", 0.1)[0]
    assert "networks not flown: EKF high s3, EKF high s4" in ekf.partial and "EKF high 3/5" in ekf.networks


def test_the_secondary_wind_reading_is_a_verdict_of_its_own(plan):
    episodes = world(plan)
    episodes.loc[episodes.controller.eq("receding_horizon"), "wind_error"] = 0.1  # the end: RH better
    primary, secondary = (methods.method_dominance(episodes, plan, "reference", w, range(30), "test", 0.1)[0]
                          for w in (plan.wind_primary, plan.wind_secondary))
    assert primary.on_means == 21 and secondary.on_means == 17
    assert "receding horizon off (wind error" in secondary.detail


def test_the_map_and_noise_claims_at_the_method_level(plan):
    episodes = world(plan)
    pf = episodes["filter"].eq("pf") & episodes.controller.eq("dqn")
    episodes.loc[pf, "belief_map_error"] -= 500  # the PF's own map: 300 cells better than the EKF's own
    noisy = pf & np.isclose(episodes.error_rate, 0.35)
    episodes.loc[noisy, "fire_cells_observed"] /= 0.8 / 0.95  # the PF keeps 95 %, the EKF 80 %
    map_claim = methods.method_map_claim(episodes, plan, "reference", range(30), "test", 0.1)
    assert (map_claim.of, map_claim.on_means) == (3, 3) and map_claim.significant["two_level"] == 3
    assert map_claim.improvement == 1.0 and "PF - EKF -" in map_claim.detail
    noise = methods.method_noise_claim(episodes, plan, "reference", range(30), "test")
    assert (noise.of, noise.on_means, noise.holds) == (3, 3, True) and "PF keeps 95 %" not in noise.detail
    assert "PF keeps 95%" in noise.detail and "EKF 80%" in noise.detail


@pytest.mark.slow  # over 1.5 s: the quick subset stays under 2 minutes
def test_the_analysis_writes_every_pair_and_point(plan):
    episodes = world(plan, n_seeds=100)
    analysis = methods.analyse(episodes, plan)
    assert {v.profile for v in analysis.verdicts} == {"reference", "default"}
    headline = analysis.headline()
    assert [v.claim.split(" (")[0] for v in headline][:2] == ["DQN + EKF", "DQN + PF"] and len(headline) == 4
    rows = pd.DataFrame([r for v in analysis.verdicts for r in methods.pair_rows(v)])
    ref = rows[(rows.profile == "reference") & (rows.wind == plan.wind_primary)]
    assert len(ref) == 2 * 21 * 3 and ref.groupby(["filter", "baseline", "panel"]).deciding.sum().eq(1).all()
    points = analysis.points[analysis.points.profile == "reference"]
    assert len(points) == 6 * len(methods.POINT_COLUMNS) and set(points.networks) == {5}
    text = methods.method_markdown(analysis, "abc1234 2026-12-24")
    assert "commit abc1234" in text and "| 21 of 21 |" in text


@pytest.mark.slow  # over 1.5 s: the quick subset stays under 2 minutes
def test_fig3_of_the_methods_shows_the_paper_s_series_with_no_label_over_another(plan, tmp_path):
    from wfmon.analysis.method_figures import method_fig3_figure, plot_forest, plot_method_fig3

    analysis = methods.analyse(world(plan, n_seeds=20), plan)
    fig, caption = method_fig3_figure(analysis, "reference")
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    legend = fig.legends[0]
    assert [t.get_text() for t in legend.get_texts()] == ["DQN + EKF", "DQN + PF", "Receding horizon", "Heuristic",
                                                           "Random", "one network (DQN)", "the paper's point"]
    for ax in fig.axes:
        boxes = [t.get_window_extent(renderer) for t in ax.texts if t.get_gid() == "point-label"]
        assert boxes and not any(a.overlaps(b) for i, a in enumerate(boxes) for b in boxes[i + 1:])
        assert ax.get_title(loc="center") == ""  # no title: the caption goes under the figure
    assert fig._suptitle is None and "5 train=paper networks" in caption and "two-level bootstrap" in caption
    written = plot_method_fig3(analysis, "reference", tmp_path / "fig3_reference")
    pdf = (tmp_path / "fig3_reference.pdf").read_bytes()
    assert b"/FontFile2" in pdf and b"/Type3" not in pdf  # TrueType fonts, embedded
    assert (tmp_path / "fig3_reference.txt").read_text().strip() == caption and len(written) == 3
    forest = plot_forest(analysis, "reference", tmp_path / "forest_reference")
    assert [p.suffix for p in forest] == [".png", ".pdf", ".txt"]
    assert "Bonferroni over the 63 comparisons" in forest[2].read_text()
