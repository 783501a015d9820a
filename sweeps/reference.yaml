description: Figs. 3 and 6 under profile=reference (every choice of the authors' code), 100 seeds, a particle filter beside every EKF. The DQN flies the policies trained under this profile (results/policies/dqn_<filter>_<penalty>_reference.pt, the paper's three penalties); the rows its earlier runs flew with the default profile's policies stay in the job folders, superseded.
dir: results/paper/reference
overrides: [seeds=100, filter.passive_pf=true, profile=reference]
sweeps:
  - {controller: random}
  - {controller: heuristic, penalty: "off,high"}
  - {controller: "receding_horizon,receding_horizon_reward", penalty: "off,low,high,max"}
  - {controller: dqn, filter: "ekf,pf", penalty: "off,low,high"}
  - {controller: dqn, filter: "ekf,pf", penalty: "off,low,high", camera.error_rate: "0.15,0.25,0.35"}   # Fig. 6
