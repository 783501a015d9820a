description: The paper's Fig. 6. The DQN controllers (trained at 10 %) at 10, 15, 25 and 35 % observation error, 20 seeds.
dir: results/paper/fig6
overrides: [seeds=20, filter.passive_pf=true]
sweeps:
  - {controller: dqn, filter: "ekf,pf", penalty: "off,low,high", camera.error_rate: "0.10,0.15,0.25,0.35"}
