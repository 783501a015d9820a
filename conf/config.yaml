# wfmon's primary config. Each group sets one piece of the model; a profile
# switches every choice where the paper and the authors' code disagree
# (../shared/SPEC.md): profile=default | reference | paper_text.
defaults:
  - base_config
  - fire: default
  - aircraft: default
  - camera: default
  - filter: ekf
  - ekf: default
  - pf: default
  - controller: random
  - penalty: "off"
  - reward: default
  - dqn: default
  - train: default
  - profile: default
  - _self_

seed: 0
time_limit_s: 300.0          # flight time limit per episode (s)
out_dir: outputs/simulate/${now:%Y-%m-%d_%H-%M-%S}

render:
  gif: true
  frame_every_s: 2.5         # one GIF frame per fire step
  fps: 8
  dpi: 80
