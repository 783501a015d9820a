# wfmon's own DQN (train=wfmon: the stabilisers, image noise drawn per
# training episode in 10-35 %, the snapshot chosen at 10 % and 35 %), flown
# beside the paper-procedure policies, never in their place: its episodes are
# controller "dqn_wfmon" (docs/training.md "The wfmon DQN").
defaults:
  - dqn
  - _self_

label: wfmon
policy: results/policies/dqn_${oc.select:filter.kind,${oc.select:filter.name,plugin}}_${penalty.name}_wfmon${policy_suffix}.pt  # a plug-in filter: its name
