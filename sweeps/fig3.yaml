description: The paper's Fig. 3, with a dense DQN penalty front and both receding-horizon objectives. Every controller at its over-fire penalty levels, 100 seeds (claims.md checks the first 20, the paper's count, and all 100), a particle filter beside every EKF (EKF + PF), DQN with the EKF and with the PF.
dir: results/paper/fig3
overrides: [seeds=100, filter.passive_pf=true]
sweeps:
  - {controller: random}
  - {controller: heuristic, penalty: "off,high"}
  - {controller: "receding_horizon,receding_horizon_reward", penalty: "off,low,high,max"}
  - {controller: dqn, filter: "ekf,pf", penalty: "off,lambda0.1,lambda0.25,lambda0.5,low,high"}
  - {controller: dqn_finetune, filter: "ekf,pf", penalty: "off,low,high"}   # the earlier policies, an ablation row (results/policies/finetune/)
  - {controller: dqn_wfmon, filter: "ekf,pf", penalty: "off,low,high"}   # wfmon's own DQN (train=wfmon), beside the paper-procedure policies
