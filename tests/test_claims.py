"""The paper's claims checker: on the paper's own points, and on made-up results where a baseline wins."""

import numpy as np

from wfmon.claims import check_claims, claims_markdown, dominance, noise_robustness, pf_map_better
from wfmon.paper import FIG3, paper_summary


def test_the_paper_s_own_points_bear_out_its_claims():
    ekf, pf, pf_map, noise = check_claims(paper_summary(), "paper")
    assert pf.holds and pf_map.holds and noise.holds
    # Read strictly, one pair fails in the paper too: RH "low" maps 371.1 cells wrong at 1790 flown
    # over; the cheapest DQN + EKF point below it (EKF + PF map) 372.75.
    assert ekf.holds is False and "20 of 21" in ekf.evidence and "receding_horizon low (map error)" in ekf.evidence
    assert "off: PF keeps 102%, EKF 79%" in noise.evidence


def test_a_baseline_that_observes_more_breaks_dominance():
    summary = paper_summary()
    better = summary.controller.eq("heuristic") & summary.penalty.eq("off")
    summary.loc[better, "fire_cells_observed_mean"] = 5000.0
    ekf, pf = dominance(summary, "paper")
    assert not pf.holds and "heuristic off (observed)" in pf.evidence


def test_a_noise_hit_pf_fails_robustness_and_missing_results_are_untested():
    summary = paper_summary()
    hit = summary["filter"].eq("pf") & np.isclose(summary.error_rate, 0.35)
    summary.loc[hit, "fire_cells_observed_mean"] *= 0.5
    assert noise_robustness(summary, "paper").holds is False
    only_baselines = paper_summary()[lambda d: d.controller != "dqn"]
    verdicts = check_claims(only_baselines, "paper")
    assert [v.holds for v in verdicts] == [None] * 4
    assert "not yet tested" in claims_markdown(verdicts)


def test_pf_map_claim_uses_the_ekf_s_own_map():
    summary = paper_summary()
    assert pf_map_better(summary, "paper").holds
    # The EKF + PF (passive) map would be much closer; the claim is about the EKF's own map.
    ekf_off = next(p for p in FIG3 if p[:2] == ("dqn_ekf", "off"))
    assert "EKF 532" in pf_map_better(summary, "paper").evidence and ekf_off[4] == 531.55


def test_a_miss_inside_the_confidence_intervals_is_marked():
    summary = paper_summary()
    better = summary.controller.eq("heuristic") & summary.penalty.eq("off")
    summary.loc[better, "fire_cells_observed_mean"] = 2800.0  # DQN + PF off: 2762 at fewer cells flown over
    summary["fire_cells_observed_ci95"] = 100.0
    pf = dominance(summary, "paper")[1]
    assert not pf.holds and "1 of 1 within the 95 % CIs: heuristic off (observed)" in pf.evidence
    summary.loc[better, "fire_cells_observed_mean"] = 3000.0  # 238 above: beyond sqrt(2) * 100
    assert "within the 95 % CIs" not in dominance(summary, "paper")[1].evidence
