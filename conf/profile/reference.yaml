# @package _global_
# Every choice of the authors' reference implementation (docs/model.md "Profiles").
profile_name: reference
policy_suffix: _reference   # a dqn job flies results/policies/dqn_<filter>_<penalty>_reference.pt, trained under this profile
fire:
  ignition: additive
ekf:
  sigma0: 0.01
  mu0_start_block: 1.0
  innovation: mean
  clip: true
  threshold: 0.6
pf:
  cap_accuracy: false   # the literal 0.8 at every error rate
  ignition: additive
  kernel_norm: 25.0
  resample_min_seen: 180
