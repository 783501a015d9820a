# @package _global_
# Every literal statement of the paper's text, 10 Hz decisions included.
profile_name: paper_text
fire:
  ignition: product
aircraft:
  decision_dt_s: 0.1
ekf:
  innovation: indicator
  threshold: 0.5
pf:
  cap_accuracy: false   # the literal 0.8 at every error rate
  ignition: product
  kernel_norm: 22.0
reward_ekf:             # the reward counts the paper's EKF map
  sigma0: 0.1
  mu0_start_block: 0.0
  innovation: indicator
  clip: false
  threshold: 0.5
