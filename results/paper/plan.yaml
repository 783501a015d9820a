# The analysis plan of the paper's claims: what is judged, on which flights, by which statistics.
# Fixed on 2026-12-24, before any flight of the networks it judges (docs/claims.md, "The analysis plan", gives
# the rationale). `wfmon plot results/paper` reads it; claims.md names the commit that last changed it. A change
# to this file after its flights is a new plan: say so in its commit and keep the old verdicts beside the new.
version: 1

profiles:
  primary: reference     # every choice of the authors' code: the setting that produced the paper's figures
  secondary: default     # the paper's equations, wfmon's choices where the text is silent

# The method points: each filter at the paper's three penalty levels. The paper gives no value of lambda; these
# are conf/penalty/{off,low,high}.yaml, fixed before any train=paper policy flew a test seed, and kept (no level
# is mapped to another lambda). The dense front's levels (lambda 0.1, 0.25, 0.5) were added after test rows had
# been seen: they are no method point and no headline.
filters: [ekf, pf]
levels: {"off": 0.0, low: 1.0, high: 5.0}

# The networks of a method point: train=paper runs from a random network, one per training seed, each its own
# policy file and config hash; the snapshot chosen on the validation seeds by docs/training.md's rule. Every
# network trained counts: none is dropped or chosen after its test flights. The promoted copies
# (dqn_<filter>_<level><suffix>.pt) are the same networks again, not seeds of their own.
networks:
  procedure: train=paper
  training_seeds: {reference: [0, 1, 2, 3, 4], default: [0, 1, 2]}
  policy: "results/policies/dqn_{filter}_{level}{suffix}_s{seed}.pt"   # suffix: the profile's policy_suffix

# The baseline points every method point is compared with: 7 points x 3 panels = 21 pairs per filter.
baselines:
  random: ["off"]
  heuristic: ["off", high]
  receding_horizon: ["off", low, high, max]

metrics:
  flown_over: fire_cells_flown_over
  panels:
    observed: {column: fire_cells_observed, higher_is_better: true}
    map_error: {column: map_error, higher_is_better: false}    # the particle filter's map wherever one ran
    wind_error: {column: wind_error_mean, higher_is_better: false}
  # "the fourth metric computes the average error in predicted wind": every panel of Fig. 3 is a mean over
  # runs alike, so the "average" the sentence gives the wind alone is read as one within an episode, over time.
  wind_primary: wind_error_mean
  wind_secondary: wind_error          # the error at the episode's end, the single-network verdicts' metric

seeds:
  test: [0, 99]             # the headline
  confirmation: [200, 299]  # held back: flown once, after the test-seed verdicts are committed (Fig. 3, primary)
  validation: [100, 119]    # snapshot choice only; never a verdict

# What "a method point dominates a baseline point on a panel" means. On means: the mean over the point's networks
# of each network's mean paired difference (method minus baseline, on the test seeds both flew) is <= 0 for the
# cells flown over and on the better side for the panel's metric. Significantly: in addition, the panel
# difference's two-level bootstrap p-value, corrected, is at most alpha.
dominance:
  flown_over: no_more_on_means
  test: two_level_bootstrap
  secondary_tests: [network_t]   # the t test of the networks' mean differences, n_networks - 1 degrees of freedom
  alpha: 0.05
  within_pair: bonferroni        # over the filter's three method points: "some point dominates"
  across_pairs: holm             # over the filter's 21 pairs; each filter and profile is a family of its own

bootstrap:
  resamples: 10000
  seed: 20261224
  levels: [networks, test_seeds]   # networks with replacement, then test seeds with replacement, one draw of the
                                   # seeds for every network and the baseline (the comparison stays paired)
  interval: 0.95

# The other two claims at the method level.
map_claim:       # the PF's map is better than the EKF's: PF minus EKF networks' own final map error, per level
  column: belief_map_error
  correction: holm               # over the three levels
noise_claim:     # at 35 % error the PF keeps >= 90 % of its observed cells at 10 %, the EKF less
  rates: [0.10, 0.35]
  keeps: 0.90
  ratio: mean_of_networks        # each network's ratio (its seeds' sum at 35 % over the same at 10 %), averaged

# The numbers the write-up leads with: under the primary profile and wind metric, on the test seeds, per
# filter, the pairs of 21 dominated on means and significantly (corrected), the per-network share, the
# probability of improvement; then the map and noise claims. Everything else is secondary and labelled so.
headline:
  profile: primary
  wind: primary
  seeds: test
  target: {ekf: 20, pf: 20}      # the paper's own points: 20 (EKF) and 21 (PF) of 21

# Choices made after test rows had been seen, and so not blind:
informed_by_test_rows:
  - "profiles.primary: the single networks' counts under both profiles (18 and 19 of 21 under default, 18 and 15
    under reference) were known; reference is the primary because it is the authors' setting, and is the
    profile on which the single networks did worse"
  - "metrics.wind_primary: the counts with either wind metric were known (17 and 17 with the time mean); the time
    mean is the reading of the paper's sentence, and is the metric on which the single networks did worse"
  - "the dense front's levels (lambda 0.1, 0.25, 0.5): added after test rows; left out of the method points"
