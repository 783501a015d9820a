description: The scaling protocol. Every baseline and every DQN policy (trained with two aircraft, and with four) flown at 1, 2, 3, 4, 6, 8 and 9 aircraft, penalty off and low, 40 seeds, paired (each count's controllers fly the same seeds), an EKF belief with a particle filter beside it for the wind. wfmon plot draws the per-aircraft coverage and the map error against the count (scaling.png) and writes which controller dominates the receding horizon at each count (scaling.md).
dir: results/scaling
overrides: [seeds=40, filter.passive_pf=true]
sweeps:
  - {controller: "random,heuristic", penalty: "off", aircraft.count: "1,2,3,4,6,8,9"}
  - {controller: "receding_horizon", penalty: "off,low", aircraft.count: "1,2,3,4,6,8,9"}
  - {controller: dqn, filter: "ekf,pf", penalty: "off,low", aircraft.count: "1,2,3,4,6,8,9"}
  - {controller: dqn_4ac, filter: ekf, penalty: "off,low", aircraft.count: "1,2,3,4,6,8,9"}   # trained with 4 aircraft
  - {controller: dqn_4ac, filter: pf, penalty: "off", aircraft.count: "1,2,3,4,6,8,9"}
