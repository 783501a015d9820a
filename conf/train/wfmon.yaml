# wfmon's own DQN, labelled as ours and never in the paper-procedure policies'
# place: train=paper's schedule, network and snapshot choice, plus what the
# validation seeds showed helps (docs/training.md "The wfmon DQN"):
# - the stabilisers: Double DQN targets, 3-step returns, rewards x 0.1;
# - image noise drawn per training episode across the paper's range, 10-35 %,
#   so that one policy serves every noise level;
# - the snapshot chosen on the validation seeds 100-119 flown at 10 % and at
#   35 % (the highest mean return over both).
# Its policies are results/policies/dqn_<filter>_<penalty>_wfmon.pt; they fly
# as controller=dqn_wfmon.
defaults:
  - paper
  - _self_

name_suffix: _wfmon       # policies dqn_<filter>_<penalty>_wfmon.pt, as controller=dqn_wfmon flies them
double_dqn: true
n_step: 3
reward_scale: 0.1
error_rate_range: [0.1, 0.35]
validation_error_rates: [0.1, 0.35]
