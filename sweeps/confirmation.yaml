description: The analysis plan's held-back confirmation (results/paper/plan.yaml, seeds.confirmation). Fig. 3 under the primary profile (reference) at 10 % image error on seeds 200-299, never flown before the verdicts on the test seeds 0-99 were committed; every baseline point of the plan and every network of each method point. wfmon plot results/paper reports the same method-level analysis on these seeds beside the headline, never in its place.
dir: results/paper/confirmation
overrides: [first_seed=200, seeds=100, filter.passive_pf=true, profile=reference, evaluate.trace_seed=-1]
sweeps:
  - {controller: random}
  - {controller: heuristic, penalty: "off,high"}
  - {controller: receding_horizon, penalty: "off,low,high,max"}
  - {controller: dqn, filter: "ekf,pf", penalty: "off,low,high", policy_suffix: "_reference_s0,_reference_s1,_reference_s2,_reference_s3,_reference_s4"}
