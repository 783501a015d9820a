# The paper's training, as the authors' code runs it: 1,000,000 samples from a
# random network, epsilon 1 -> 0.1 over the first 500,000, replay 70,000,
# random actions for the first 35,000, one Adamax (2e-3) step on a batch of 32
# per 10 samples, the target network synced every 1,000 updates, Huber loss on
# the raw reward, no Double DQN, one-step targets. The policy is the snapshot
# (every 100,000 samples and the last) with the highest mean return on the
# validation seeds 100-119 (docs/training.md "Choosing the snapshot").
defaults:
  - default
  - _self_

validate_every: 100000
validation_seeds: 20
validation_first_seed: 100
