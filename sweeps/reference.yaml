description: Every Fig. 3 controller under profile=reference (every choice of the authors' code), the DQN with the policies trained under the default profile, 20 seeds, a particle filter beside every EKF.
dir: results/paper/reference
overrides: [seeds=20, filter.passive_pf=true, profile=reference]
sweeps:
  - {controller: random}
  - {controller: heuristic, penalty: "off,high"}
  - {controller: "receding_horizon,receding_horizon_reward", penalty: "off,low,high,max"}
  - {controller: dqn, filter: "ekf,pf", penalty: "off,low,high"}
