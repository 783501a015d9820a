# A smoke run: the whole training chain (episodes, replay, updates, checkpoint,
# curve, policy) in well under a minute, to check an installation or a change
# before a real run. Its network is updated some 300 times and learns little;
# its policy is <policy_dir>/dqn_<filter>_<penalty>_smoke.pt (docs/training.md).
defaults:
  - default
  - _self_

name_suffix: _smoke
samples: 3000
envs: 4
replay_size: 3000
learning_starts: 500
train_every: 8
target_sync: 100
eps_decay_samples: 2000
checkpoint_every: 1500
log_every: 1
