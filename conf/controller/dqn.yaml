# A trained deep Q-network (wfmon train); by default the policy trained under
# the same filter and penalty.
defaults:
  - base_controller   # the schema of the built-in controllers (wfmon.control.ControllerParams)
  - _self_

kind: dqn
policy: results/policies/dqn_${filter.kind}_${penalty.name}.pt
