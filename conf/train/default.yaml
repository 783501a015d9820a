# Deep Q-learning (docs/model.md "DQN controller").
name: ""                  # run and policy name; empty: dqn_<filter>_<penalty><name_suffix>
name_suffix: ""           # the default name's ending (train=wfmon: _wfmon)
samples: 1000000          # aircraft decisions (two per env step)
envs: 8                   # episodes stepped side by side, one forward pass for all
gamma: 0.99
lr: 0.002                 # Adamax
batch_size: 32
replay_size: 70000
learning_starts: 35000    # random actions until then
train_every: 10           # samples per gradient step
target_sync: 1000         # updates between target-network syncs
eps_start: 1.0
eps_end: 0.1
eps_decay_samples: 500000
init_policy: ""            # a policy file to start from (fine-tuning: no random-action phase); see train=finetune
checkpoint_every: 50000
log_every: 10             # episodes between rewrites of <run_dir>/<name>/curve.csv (and at every checkpoint)
tensorboard: false        # true: TensorBoard scalars in <run_dir>/<name>/tensorboard (pip install 'wfmon[tensorboard]')
overwrite: false          # true: replace an existing policy file <policy_dir>/<name>.pt
double_dqn: false         # stabilisers, off in the paper's training (docs/training.md "Stabilisers"):
n_step: 1                 #   Double DQN targets, n-step returns,
reward_scale: 1.0         #   rewards times this in the targets (the Huber loss then sees smaller errors)
error_rate_range: []      # [low, high]: each training episode's image error rate drawn uniformly in it (train=wfmon)
validate_every: 0         # 0: the last network is the policy; N (a multiple of checkpoint_every): the snapshot
                          # every N samples with the best mean return on the validation seeds (train=paper)
validation_seeds: 20
validation_first_seed: 100  # validation seeds 100-119: disjoint from the test seeds 0-99 and the training seeds
validation_error_rates: []  # the image error rates each validation seed flies at; []: camera.error_rate
seed: 0
threads: 0                # 0: share the cores with what runs beside (two alone, one beside another training)
device: cpu               # cpu, cuda or cuda:N
run_dir: outputs/train    # checkpoints and curves go to <run_dir>/<name>/
policy_dir: outputs/policies  # a new policy; the committed ones are results/policies (docs/configuration.md)
