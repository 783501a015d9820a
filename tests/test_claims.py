"""The paper's claims checker: on the paper's own points, on made-up per-seed results, paired by seed."""

import numpy as np
import pandas as pd
import pytest

from wfmon.analysis.claims import (
    check_claims,
    claims_markdown,
    dominance,
    like_for_like,
    map_error,
    noise_robustness,
    pf_map_better,
    seed_sets,
)
from wfmon.analysis.paper import FIG3, paper_episodes


def test_the_paper_s_own_points_bear_out_its_claims():
    ekf, pf, pf_map, noise, *ours = check_claims(paper_episodes(), "paper")
    assert [v.holds for v in ours] == [None, None]  # the paper ran no receding_horizon_reward
    assert pf.holds and pf_map.holds and noise.holds
    # Read strictly, one pair fails in the paper too: RH "low" maps 371.1 cells wrong at 1790 flown
    # over; the cheapest DQN + EKF point below it (EKF + PF map) 372.75.
    assert ekf.holds is False and "20 of 21" in ekf.evidence and "receding_horizon low (map error" in ekf.evidence
    assert "off: PF keeps 102%, EKF 79%" in noise.evidence and "the paper's means" in pf.evidence
    assert ekf.tally.significant is None and pf_map.tally.significant is None  # one "seed": means, no test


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
    assert pf.holds and pf.evidence.startswith("21 of 21 (baseline point, panel) pairs dominated on means")
    assert "significantly, t / Wilcoxon / bootstrap: 21 / 21 / 21 of 21" in pf.evidence
    assert "Holm over 21 pairs" in pf.evidence and "20 seeds, 0-19" in pf.evidence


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


def test_a_point_on_fewer_seeds_makes_the_claim_partial_and_is_paired_on_its_own():
    episodes = seeded()
    few = episodes.controller.eq("dqn") & episodes["filter"].eq("pf") & episodes.penalty.eq("low")
    episodes = episodes[~few | (episodes.seed < 5)]
    ekf, pf = dominance(episodes, "default")
    assert ekf.partial == "" and pf.partial == "on fewer than 20 seeds: DQN + PF low (5)"
    assert "holds (partial: on fewer than 20 seeds" in claims_markdown([pf])
    from wfmon.analysis.claims import ablation_claims

    ablated = episodes[episodes.controller == "dqn"].assign(controller="dqn_finetune")
    _, finetune = ablation_claims(pd.concat([episodes, ablated]), "default")
    assert finetune.partial == "on fewer than 20 seeds: DQN (finetune) + PF low (5)"


def test_a_baseline_flown_with_another_filter_too_is_compared_as_the_paper_flew_it():
    episodes = seeded()
    rh = episodes[episodes.controller.eq("receding_horizon")]
    with_pf = rh.assign(filter="pf", fire_cells_observed=rh.fire_cells_observed + 5000)
    for both in (pd.concat([episodes, with_pf]), pd.concat([with_pf, episodes])):
        assert [v.evidence for v in dominance(both, "default")] == [v.evidence for v in dominance(episodes, "default")]


def test_flown_over_and_the_metric_are_paired_on_the_same_seeds():
    """Where the DQN's wind error is missing its flown-over cells do not count: on the seeds with both, it flies
    over less and estimates the wind better, though on its seed without a wind error it flew over far more."""
    from wfmon.analysis.claims import against_family

    rows = []
    for s in range(10):
        for controller, flown, wind in (("dqn", 50.0, 0.2), ("dqn_wfmon", 40.0 if s else 5000.0, 0.1 if s else np.nan)):
            rows.append(dict(controller=controller, filter="pf", penalty="off", seed=s, fire_cells_flown_over=flown,
                             fire_cells_observed=1000.0 + s, belief_map_error=np.nan, wind_error=wind + 0.01 * s))
    episodes = pd.DataFrame(rows).assign(profile="default", error_rate=0.1)
    _, pf = against_family(episodes)
    assert pf.tally.of == 2 and pf.tally.on_means == 1 and "off (observed" in pf.detail  # wind: dominated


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
    from wfmon.compose.config import load_config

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


def frame(dqn: dict[str, tuple[np.ndarray, float]], base_observed: np.ndarray) -> pd.DataFrame:
    """Episodes of random (off) and DQN + PF at ``dqn``'s levels, observed cells only (the other panels NaN).

    ``dqn``: level -> (observed cells per seed, cells flown over); random flies over 100 cells on every seed.
    """
    rows = [dict(controller="random", filter="ekf", penalty="off", seed=s, fire_cells_observed=o,
                 fire_cells_flown_over=100.0) for s, o in enumerate(base_observed)]
    rows += [dict(controller="dqn", filter="pf", penalty=level, seed=s, fire_cells_observed=o, fire_cells_flown_over=f)
             for level, (observed, f) in dqn.items() for s, o in enumerate(observed)]
    return pd.DataFrame(rows).assign(profile="default", error_rate=0.1, belief_map_error=np.nan, wind_error=np.nan)


def test_one_candidate_significant_alone_is_not_after_bonferroni_over_six():
    rng = np.random.default_rng(5)
    base = rng.normal(1000, 300, 20)
    z = rng.normal(0, 1, 20)
    lead = base + 13 + 25 * (z - z.mean()) / z.std(ddof=1)  # t = 13 / (25 / sqrt 20) = 2.33: p about 0.03
    levels = ("off", "lambda0.1", "lambda0.25", "lambda0.5", "low", "high")
    six = dominance(frame({level: (lead, 100.0) for level in levels}, base))[1]
    one = dominance(frame({"off": (lead, 100.0)}, base))[1]
    assert one.tally.of == six.tally.of == 1 and one.tally.on_means == six.tally.on_means == 1
    assert one.tally.uncorrected == six.tally.uncorrected == 1  # each bootstrap interval alone excludes zero
    assert one.tally.significant == (1, 1, 1)  # one candidate, one pair: the test's own p, below 5 %
    assert six.tally.significant == (0, 0, 0)  # the same p times six candidates: above 5 % under every test
    assert "(Bonferroni over 6 DQN points, Holm over 1 pairs, 5 %)" in six.evidence


def test_a_candidate_that_flies_over_more_is_no_candidate():
    rng = np.random.default_rng(6)
    base = rng.normal(1000, 300, 20)
    strong = base + 200 + rng.normal(0, 5, 20)
    z = rng.normal(0, 1, 20)
    noise = base + 3 + 25 * (z - z.mean()) / z.std(ddof=1)  # t = 3 / (25 / sqrt 20) = 0.54
    verdict = dominance(frame({"off": (strong, 101.0), "low": (noise, 100.0)}, base))[1]
    # "off" would be significant, but flies over more: only "low" is a candidate, and its lead is noise.
    assert verdict.tally.significant == (0, 0, 0) and verdict.tally.on_means == 1


def test_the_bonferroni_family_is_every_dqn_point_flown_not_those_that_dominate():
    rng = np.random.default_rng(5)
    base = rng.normal(1000, 300, 20)
    z = rng.normal(0, 1, 20)
    lead = base + 13 + 25 * (z - z.mean()) / z.std(ddof=1)  # p about 0.03: significant alone
    levels = ("lambda0.1", "lambda0.25", "lambda0.5", "low", "high")
    # one point dominates on means; five more fly over more fire (none dominates): still six candidates
    six = dominance(frame({"off": (lead, 100.0), **{level: (lead, 150.0) for level in levels}}, base))[1]
    assert six.tally.on_means == 1 and six.tally.uncorrected == 1
    assert six.tally.significant == (0, 0, 0)  # 0.03 x 6, though only one point dominates on means


def test_the_like_for_like_count_ignores_the_lambda_levels():
    rng = np.random.default_rng(7)
    base = rng.normal(1000, 300, 20)
    ahead = base + 200 + rng.normal(0, 5, 20)
    episodes = frame({"off": (ahead, 150.0), "low": (ahead, 150.0), "high": (ahead, 150.0),  # fly over more
                      "lambda0.1": (ahead, 90.0), "lambda0.5": (ahead, 90.0)}, base)
    dense, grid = dominance(episodes)[1], like_for_like(episodes)[1]
    assert dense.holds and dense.tally.on_means == 1 and dense.tally.significant == (1, 1, 1)
    assert "DQN levels high, lambda0.1, lambda0.5, low, off" in dense.detail
    assert grid.claim == "DQN + PF at off, low, high dominates every baseline on every metric"
    assert not grid.holds and grid.tally.on_means == 0 and grid.tally.significant == (0, 0, 0)
    assert "DQN levels high, low, off;" in grid.detail and "every DQN point flies over more" in grid.detail
    assert like_for_like(episodes[~episodes.penalty.str.startswith("lambda")]) == []  # the two would be one


def test_seeds_20_to_99_are_checked_apart_from_the_first_20():
    assert seed_sets(range(20)) == [("20 seeds", None)]
    names, sets = zip(*seed_sets(range(100)))
    assert names == ("the first 20 seeds", "100 seeds", "seeds 20-99 (80, disjoint from the first 20)")
    assert sets == (range(0, 20), None, range(20, 100))
    rng = np.random.default_rng(8)
    base = rng.normal(1000, 300, 100)
    dqn = base + 200 + rng.normal(0, 5, 100)
    dqn[:20] -= 400  # the DQN observes less on seeds 0-19 only
    episodes = frame({"off": (dqn, 100.0)}, base)
    later, first = dominance(episodes, seeds=sets[2])[1], dominance(episodes, seeds=sets[0])[1]
    assert later.holds and "80 seeds, 20-99" in later.detail
    assert not first.holds and "20 seeds, 0-19" in first.detail
    assert dominance(episodes, seeds=20)[1].detail == first.detail  # a count: the first n seeds, as before


def test_the_table_shows_each_test_s_corrected_count_and_the_correction():
    episodes = seeded()
    table = claims_markdown([*dominance(episodes), pf_map_better(episodes), noise_robustness(episodes)])
    head, rule, *rows = table.splitlines()[:6]
    assert "| on means | significant: t / Wilcoxon / bootstrap | correction | bootstrap, uncorrected |" in head
    assert rule.count("|") == head.count("|")
    assert "| holds | 21 of 21 | 21 / 21 / 21 of 21 | Bonferroni over 3 DQN points, Holm over 21 pairs " \
           "| 21 of 21 |" in rows[1]
    assert "| Holm over 3 levels |" in rows[2] and "| on means only | none: on means |" in rows[3]
    assert "Significant: a two-sided p-value at most 5 % after the correction named" in table


def test_the_scaling_table_says_at_each_count_which_dqn_dominates_the_receding_horizon_paired():
    """At one aircraft the DQN observes 100 more cells on every seed and flies over no more; at four the
    receding horizon observes 100 more. A second DQN family flies at one count only ("not flown" at four)."""
    from wfmon.analysis.claims import scaling_dominance, scaling_markdown

    rng = np.random.default_rng(0)
    fire = rng.normal(1000, 300, 20)  # each seed's fire, shared by every controller at a count
    rows = []
    for count, lead in ((1, 100.0), (4, -100.0)):
        for s in range(20):
            common = dict(seed=s, penalty="off", **{"aircraft.count": count}, fire_cells_flown_over=50.0)
            rows.append(dict(controller="receding_horizon", filter="ekf", fire_cells_observed=fire[s], **common))
            rows.append(dict(controller="dqn", filter="pf", fire_cells_observed=fire[s] + lead + rng.normal(0, 5),
                             **common))
            if count == 1:
                rows.append(dict(controller="dqn_4ac", filter="pf", fire_cells_observed=fire[s] - 1.0, **common))
    episodes = pd.DataFrame(rows).assign(profile="default", error_rate=0.1, belief_map_error=np.nan,
                                         wind_error=np.nan)
    table = scaling_dominance(episodes)
    observed = table[table.panel == "observed"].set_index(["aircraft.count", "controller"])
    assert observed.loc[(1, "dqn"), "on_means"] == 1 and observed.loc[(1, "dqn"), "significant_t"] == 1
    assert observed.loc[(4, "dqn"), "on_means"] == 0 and observed.loc[(1, "dqn_4ac"), "on_means"] == 0
    assert set(table.panel) == {"observed"}  # no map or wind error flown: no such panel
    text = scaling_markdown(table)
    assert "| 1 | 1 of 1 (1 / 1 / 1) | 0 of 1 (0 / 0 / 0) |" in text
    assert "| 4 | 0 of 1 (0 / 0 / 0) | not flown |" in text


def test_the_wfmon_dqn_gets_its_own_verdicts_against_the_baselines_the_paper_dqn_and_noise():
    """The wfmon DQN observes 50 more cells than the paper-procedure DQN at each level and maps and estimates the
    wind better, flying over no more; at 35 % error its PF keeps 95 % of its cells and its EKF 80 %."""
    from wfmon.analysis.claims import ablation_claims, against_family, keeps_observing, ours_claims

    base = seeded()
    dqn = base[(base.controller == "dqn") & np.isclose(base.error_rate, 0.1)]
    ours = dqn.assign(controller="dqn_wfmon", fire_cells_observed=dqn.fire_cells_observed + 50.0,
                      belief_map_error=dqn.belief_map_error - 20.0, passive_map_error=dqn.passive_map_error - 20.0,
                      wind_error=dqn.wind_error * 0.9)
    noisy = ours.assign(error_rate=0.35, fire_cells_observed=np.where(ours["filter"] == "pf", 0.95, 0.8)
                        * ours.fire_cells_observed)
    episodes = pd.concat([base, ours, noisy], ignore_index=True)
    ekf, pf = against_family(episodes)
    assert ekf.holds and pf.holds and "the paper-procedure DQN + PF at the same penalty" in pf.claim
    assert pf.tally.of == pf.tally.on_means == 9 and pf.tally.correction == "Holm over 9 pairs"  # 3 levels, 3 panels
    noise = keeps_observing(episodes)
    assert noise.holds is False and "PF high: 95%" in noise.evidence and "EKF high: 80%" in noise.evidence
    assert noise.partial == ""
    pf_only_clean = episodes[~((episodes.controller == "dqn_wfmon") & ((episodes["filter"] == "ekf") | (
        (episodes.penalty == "low") & np.isclose(episodes.error_rate, 0.35))))]
    partly = keeps_observing(pf_only_clean)
    assert partly.holds and partly.tally.of == 2  # PF off and high keep 95 %: but low is untested, EKF missing
    assert partly.partial == "not flown at 35 %: PF low; no EKF points"
    verdicts = ours_claims(episodes)
    assert [v.claim.split(" dominates")[0] for v in verdicts[:2]] == ["wfmon DQN + EKF", "wfmon DQN + PF"]
    assert len(verdicts) == 5 and verdicts[-1].claim == noise.claim
    assert not [v for v in ablation_claims(episodes) if "wfmon" in v.claim]  # ours is not an ablation
