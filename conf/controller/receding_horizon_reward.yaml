# The receding horizon's search (conf/controller/receding_horizon.yaml: the same
# horizon, restarts and sweeps) on the DQN's own reward: expected newly believed
# burning cells under the belief's calm-air forecast, less proximity and lambda
# times the cells flown over (docs/model.md "Receding horizon").
defaults:
  - receding_horizon
  - _self_

kind: receding_horizon_reward
