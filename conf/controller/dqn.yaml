# A trained deep Q-network (wfmon train); by default the policy trained under
# the same filter and penalty.
kind: dqn
policy: results/policies/dqn_${filter.kind}_${penalty.name}.pt
