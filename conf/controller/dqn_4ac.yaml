# The DQN policies trained with four aircraft (train=paper, aircraft.count=4,
# each aircraft's nearest other in its scalars, as with two), flown at any
# count beside those trained with two: their episodes are controller
# "dqn_4ac" (docs/training.md "Many aircraft").
defaults:
  - dqn
  - _self_

label: 4ac
policy: results/policies/dqn_${oc.select:filter.kind,${oc.select:filter.name,plugin}}_${penalty.name}_4ac${policy_suffix}.pt  # a plug-in filter: its name
