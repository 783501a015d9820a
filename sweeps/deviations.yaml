description: Ablations behind docs/reproducing.md "What still differs", on the validation seeds 100-119 (never the test seeds 0-99). Each block varies one choice the paper leaves open or one key where the two profiles differ; wfmon's own value is in the first block of its group.
dir: results/deviations
overrides: [seeds=20, first_seed=100, filter.passive_pf=true]
sweeps:
  # The receding horizon and the heuristic under profile=reference, the profile closest to the paper.
  - {profile: reference, controller: receding_horizon, penalty: "off,low,high,max"}
  - {profile: reference, controller: receding_horizon, penalty: "off", controller.receding_horizon.front_cells: "4,8,16,50"}
  - {profile: reference, controller: receding_horizon, penalty: "low,high,max", controller.receding_horizon.front_cells: "8,16"}
  - {profile: reference, controller: receding_horizon, penalty: "off", controller.receding_horizon.stale_s: "10,120"}
  - {profile: reference, controller: receding_horizon, penalty: "off", controller.receding_horizon.horizon: "10,40"}
  - {profile: reference, controller: receding_horizon, penalty: "max", penalty.over_fire: "50,100"}
  - {profile: reference, controller: heuristic, penalty: "off,high"}
  - {profile: reference, controller: heuristic, penalty: "high", controller.heuristic.standoff_m: "60,180"}
  # The map error under profile=default: each of the reference profile's particle-filter and fire keys alone.
  - {profile: default, controller: "heuristic,receding_horizon", penalty: "off"}
  - {profile: default, controller: "heuristic,receding_horizon", penalty: "off", pf.ignition: additive, pf.kernel_norm: "25"}
  - {profile: default, controller: "heuristic,receding_horizon", penalty: "off", pf.resample_min_seen: "180"}
  - {profile: default, controller: "heuristic,receding_horizon", penalty: "off", fire.ignition: additive}
  - {profile: reference, controller: "receding_horizon", penalty: "off", pf.ignition: product, pf.kernel_norm: "22", pf.resample_min_seen: "0"}
  # The DQN + EKF points at 35 % image error (profile=reference, the policies trained at 10 %): the EKF's
  # observation-noise variance r, which the paper does not give per error rate (reference: 0.25 at every rate).
  - {profile: reference, controller: dqn, filter: ekf, penalty: "low,high", camera.error_rate: "0.35"}
  - {profile: reference, controller: dqn, filter: ekf, penalty: "high", camera.error_rate: "0.35", ekf.r: "0.09,1.0"}
  # DQN + PF high under noise (profile=reference, its policy trained at 10 %): the reference PF trusts every
  # image at the literal 0.8, also where the camera is right only 75 % (25 %) or 65 % (35 %) of the time;
  # and the policy trained under profile=default flown on the same beliefs (policy_suffix='').
  - {profile: reference, controller: dqn, filter: pf, penalty: "high", camera.error_rate: "0.1,0.25,0.35"}
  - {profile: reference, controller: dqn, filter: pf, penalty: "high", camera.error_rate: "0.25,0.35", pf.cap_accuracy: "true"}
  - {profile: reference, controller: dqn, filter: pf, penalty: "high", camera.error_rate: "0.1,0.25,0.35", policy_suffix: "''"}
