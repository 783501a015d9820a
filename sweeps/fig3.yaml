description: The paper's Fig. 3. Every controller at its over-fire penalty levels, 20 seeds, a particle filter beside every EKF (EKF + PF), DQN with the EKF and with the PF.
dir: results/paper/fig3
overrides: [seeds=20, filter.passive_pf=true]
sweeps:
  - {controller: random}
  - {controller: heuristic, penalty: "off,high"}
  - {controller: receding_horizon, penalty: "off,low,high,max"}
  - {controller: dqn, filter: "ekf,pf", penalty: "off,low,high"}
