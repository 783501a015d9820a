description: How coverage and the map scale with the number of aircraft (1, 2, 4, 8), penalty off, 20 seeds, an EKF belief with a particle filter beside it for the wind. The baselines plan for however many aircraft fly; the DQN rows fly the policies trained with two aircraft (each aircraft sees its nearest other, as in training), with the EKF and with the PF.
dir: results/aircraft_count
overrides: [seeds=20, filter.passive_pf=true]
sweeps:
  - {controller: "random,heuristic,receding_horizon", aircraft.count: "1,2,4,8"}
  - {controller: dqn, filter: "ekf,pf", aircraft.count: "1,2,4,8"}
