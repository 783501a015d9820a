description: The networks of the analysis plan (results/paper/plan.yaml). Every train=paper network of each method point (EKF and PF at off, low and high) flown as a point of its own, its own policy file and config hash, on the test seeds 0-99 at 10 % and 35 % image error, a particle filter beside every EKF; five networks a point under profile=reference (the primary), three under default. A network not yet trained is skipped with the command that trains it; rerun the sweep when it is.
dir: results/paper/networks
overrides: [seeds=100, filter.passive_pf=true, evaluate.trace_seed=-1]
sweeps:
  - {profile: reference, controller: dqn, filter: "ekf,pf", penalty: "off,low,high", policy_suffix: "_reference_s0,_reference_s1,_reference_s2,_reference_s3,_reference_s4", camera.error_rate: "0.10,0.35"}
  - {profile: default, controller: dqn, filter: "ekf,pf", penalty: "off,low,high", policy_suffix: "_s0,_s1,_s2", camera.error_rate: "0.10,0.35"}
