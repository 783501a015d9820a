# wfmon's primary config. Each group sets one piece of the model; a profile
# switches every choice where the paper and the authors' code disagree
# (docs/model.md, "Profiles"): profile=default | reference | paper_text.
defaults:
  - base_config
  - fire: default
  - aircraft: default
  - camera: default
  - filter: ekf
  - ekf: default
  - ekf@reward_ekf: reference   # the EKF whose map the reward counts (docs/model.md, "The reward's EKF")
  - pf: default
  - controller: random
  - penalty: "off"
  - reward: default
  - dqn: default
  - fire_model: null            # a fire model of your own instead of wfmon's (docs/extending.md): fire_model=my_fire
  - reward_model: null          # a reward of your own instead of the paper's (docs/extending.md): reward_model=my_reward
  - train: default
  - profile: default
  - override hydra/job_logging: wfmon   # conf/hydra/job_logging/wfmon.yaml: one line per record, and a log file
  - override hydra/hydra_logging: wfmon   # conf/hydra/hydra_logging/wfmon.yaml: Hydra's own lines, the same way
  - _self_

seed: 0                     # wfmon simulate: the episode's seed
seeds: 20                    # wfmon evaluate: seeds first_seed .. first_seed + seeds - 1, the same for every controller
first_seed: 0
time_limit_s: 300.0          # flight time limit per episode (s)
out_dir: outputs/simulate/${now:%Y-%m-%d_%H-%M-%S}

render:
  gif: true
  frame_every_s: 2.5         # one GIF frame per fire step
  fps: 8
  dpi: 80

evaluate:
  dir: outputs/evaluate/default  # a run's folder, or a multirun's (one subfolder per job); wfmon evaluate names it by its overrides
  n_jobs: 2                  # processes for one job's episodes (a multirun's launcher takes them instead)
  threads: 0                 # threads of each of them; 0: the cores shared among the processes computing now
  trace_seed: 0              # keep this seed's trajectory and final maps for the trajectory figures (-1: none)
  skip_missing_policy: false # sweeps: skip a dqn job whose policy is not trained yet
  quiet: false
  flown_file: ""             # wfmon evaluate sets it: where its jobs count the episodes they fly themselves

hydra:
  run:
    dir: ${evaluate.dir}
  sweep:
    dir: ${evaluate.dir}
    subdir: ${hydra.job.override_dirname}
  job:
    config:
      override_dirname:
        kv_sep: "="
        item_sep: ","
        exclude_keys: [seeds, first_seed, evaluate.dir, evaluate.n_jobs, evaluate.threads, evaluate.trace_seed,
                       evaluate.skip_missing_policy, evaluate.quiet, evaluate.flown_file, hydra.launcher.n_jobs]
