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
  ignition: product
  kernel_norm: 22.0
