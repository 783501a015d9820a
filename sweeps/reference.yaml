description: The random and DQN rows under profile=reference (every choice of the authors' code), with the policies trained under the default profile, 20 seeds, a particle filter beside every EKF.
dir: results/paper/reference
overrides: [seeds=20, filter.passive_pf=true, profile=reference]
sweeps:
  - {controller: random}
  - {controller: dqn, filter: "ekf,pf", penalty: "off,low,high"}
