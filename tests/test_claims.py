"""The paper's claims checker: on the paper's own points, on made-up per-seed results, paired by seed."""

import numpy as np
import pandas as pd
import pytest

from wfmon.analysis.claims import check_claims, claims_markdown, dominance, map_error, noise_robustness, pf_map_better
from wfmon.analysis.paper import FIG3, paper_episodes


def test_the_paper_s_own_points_bear_out_its_claims():
    ekf, pf, pf_map, noise, *ours = check_claims(paper_episodes(), "paper")
    assert [v.holds for v in ours] == [None, None]  # the paper ran no receding_horizon_reward
    assert pf.holds and pf_map.holds and noise.holds
    # Read strictly, one pair fails in the paper too: RH "low" maps 371.1 cells wrong at 1790 flown
    # over; the cheapest DQN + EKF point below it (EKF + PF map) 372.75.
    assert ekf.holds is False and "20 of 21" in ekf.evidence and "receding_horizon low (map error" in ekf.evidence
    assert "off: PF keeps 102%, EKF 79%" in noise.evidence and "the paper's means" in pf.evidence


def seeded(n=20, seed=0) -> pd.DataFrame:
    """Per-seed rows around the paper's points: each seed's fire shifts every controller alike."""
    rng = np.random.default_rng(seed)
    points = paper_episodes().drop(columns="seed")
    fire = rng.normal(0, 300, n)  # shared by all controllers on seed s
    rows = []
    for _, p in points.iterrows():
        for s in range(n):
            r = p.to_dict()
            r.update(seed=s, profile="default", fire_cells_observed=p.fire_cells_observed + fire[s] + rng.normal(0, 5),
                     fire_cells_flown_over=max(0.0, p.fire_cells_flown_over + rng.normal(0, 5)))
            rows.append(r)
    return pd.DataFrame(rows)


def test_a_small_paired_lead_is_significant_though_each_ci_is_wide():
    episodes = seeded()
    pf = dominance(episodes, "default")[1]
    assert pf.holds and "21 of 21" in pf.evidence and "significantly (20 seeds" in pf.evidence


def test_a_baseline_that_observes_more_breaks_dominance_and_names_the_best_dqn_point():
    episodes = seeded()
    better = episodes.controller.eq("heuristic") & episodes.penalty.eq("off")
    episodes.loc[better, "fire_cells_observed"] += 500
    pf = dominance(episodes, "default")[1]
    assert not pf.holds and "heuristic off (observed; best DQN point no more flown over: off" in pf.evidence
    assert "(paired 95 %)" in pf.evidence
    miss = pf.evidence.split("heuristic off (observed;")[1].split(")")[0]
    assert "DQN worse by +" in miss and "better" not in miss  # a deficit reads as one, with its own sign
    estimate, lo, hi = (float(x) for x in miss.split("by ")[1].replace("[", "").replace("]", "")
                        .replace(",", "").split()[:3])
    assert lo <= estimate <= hi  # the interval flipped with it


@pytest.mark.slow  # over 1.5 s: the quick subset stays under 2 minutes
def test_the_first_20_of_more_seeds_are_checked_alone():
    episodes = seeded(n=40)
    late = episodes.seed >= 20
    hit = late & episodes.controller.eq("dqn") & episodes["filter"].eq("pf")
    episodes.loc[hit, "fire_cells_observed"] -= 3000  # the DQN collapses on seeds 20-39 only
    assert dominance(episodes, "default", seeds=20)[1].holds
    assert not dominance(episodes, "default")[1].holds


def test_a_noise_hit_pf_fails_robustness_and_missing_results_are_untested():
    episodes = paper_episodes()
    hit = episodes["filter"].eq("pf") & np.isclose(episodes.error_rate, 0.35)
    episodes.loc[hit, "fire_cells_observed"] *= 0.5
    verdict = noise_robustness(episodes, "paper")
    assert verdict.holds is False and "high: PF keeps 47%" in verdict.evidence
    only_baselines = paper_episodes()[lambda d: d.controller != "dqn"]
    verdicts = check_claims(only_baselines, "paper")
    assert [v.holds for v in verdicts] == [None] * 6
    assert "not yet tested" in claims_markdown(verdicts)


def test_pf_map_claim_uses_the_ekf_s_own_map_and_others_the_pf_map():
    episodes = paper_episodes()
    verdict = pf_map_better(episodes, "paper")
    ekf_off = next(p for p in FIG3 if p[:2] == ("dqn_ekf", "off"))
    assert verdict.holds and f"off: PF - EKF {238.35 - ekf_off[4]:+.0f}" in verdict.evidence
    dqn_ekf = episodes.controller.eq("dqn") & episodes["filter"].eq("ekf") & episodes.penalty.eq("off")
    assert map_error(episodes[dqn_ekf & np.isclose(episodes.error_rate, 0.1)]).iloc[0] == ekf_off[6]


def test_a_claim_without_every_baseline_is_partial():
    episodes = seeded()
    only_random = episodes[episodes.controller.isin(["dqn", "random"])]
    pf = dominance(only_random, "default")[1]
    assert pf.holds and pf.partial == "only against random (heuristic, receding_horizon not run)"
    assert "holds (partial: only against random" in claims_markdown([pf])
    assert dominance(episodes, "default")[1].partial == ""


def test_an_ablation_family_of_dqn_points_gets_its_own_verdicts():
    from wfmon.analysis.claims import ablation_claims

    episodes = seeded()
    earlier = episodes[episodes.controller.eq("dqn")].assign(controller="dqn_finetune")
    earlier["fire_cells_observed"] -= 1000  # much worse than the headline policies
    both = pd.concat([episodes, earlier], ignore_index=True)
    assert dominance(both, "default")[1].holds  # the headline points are the "dqn" rows alone
    pf = ablation_claims(both, "default")[1]
    assert pf.claim.startswith("DQN (finetune) + PF") and not pf.holds


def test_the_controller_column_names_the_label():
    from wfmon.app.config import load_config

    _, cfg = load_config(["controller=dqn_finetune", "filter=pf", "penalty=low"])
    assert cfg.controller.results_name == "dqn_finetune"
    assert cfg.controller.policy == "results/policies/finetune/dqn_pf_low.pt"
    assert load_config(["controller=receding_horizon_reward"])[1].controller.results_name == "receding_horizon_reward"


@pytest.mark.slow  # over 1.5 s: the quick subset stays under 2 minutes
def test_our_extra_baseline_is_a_claim_of_its_own_and_leaves_the_paper_s_count_alone():
    episodes = seeded()
    rh = episodes[episodes.controller.eq("receding_horizon")]
    better = rh.assign(controller="receding_horizon_reward", fire_cells_observed=rh.fire_cells_observed + 2000)
    verdicts = check_claims(pd.concat([episodes, better], ignore_index=True), "default")
    pf, extra_pf = verdicts[1], verdicts[5]
    assert pf.holds and "21 of 21" in pf.evidence  # the paper's three baselines only
    assert extra_pf.claim == "DQN + PF dominates receding_horizon_reward on every metric"
    assert extra_pf.holds is False and "of 12 (baseline point, panel) pairs" in extra_pf.evidence
    table = claims_markdown(verdicts, check_claims(paper_episodes(), "paper"))
    assert table.count("| not in the paper |") == 2 and "not yet tested" not in table
