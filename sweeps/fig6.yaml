description: The paper's Fig. 6. The DQN controllers (trained at 10 %) at 10, 15, 25 and 35 % observation error on the dense penalty front, 100 seeds (the noise claim pairs each seed's 35 % and 10 % episodes).
dir: results/paper/fig6
overrides: [seeds=100, filter.passive_pf=true]
sweeps:
  - {controller: dqn, filter: "ekf,pf", penalty: "off,lambda0.1,lambda0.25,lambda0.5,low,high", camera.error_rate: "0.10,0.15,0.25,0.35"}
  - {controller: dqn_wfmon, filter: "ekf,pf", penalty: "off,low,high", camera.error_rate: "0.10,0.15,0.25,0.35"}   # wfmon's own DQN (train=wfmon: trained across 10-35 %)
