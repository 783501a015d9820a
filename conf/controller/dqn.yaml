# A trained deep Q-network (wfmon train); by default the policy trained under
# the same filter, penalty and profile (policy_suffix: "" under profile=default,
# _reference under profile=reference).
defaults:
  - base_controller   # the schema of the built-in controllers (wfmon.control.ControllerParams)
  - _self_

kind: dqn
policy: results/policies/dqn_${oc.select:filter.kind,${oc.select:filter.name,plugin}}_${penalty.name}${policy_suffix}.pt  # a plug-in filter: its name
