fire:
  size: 100
  cell_m: 10.0
  fuel_min: 15
  fuel_max: 20
  burn_rate: 1
  ignition: additive
  kernel_norm: 22.0
  wind_max: 0.8
  start_block: 5
  pre_steps: 30
  step_s: 2.5
  edge_margin: 6
  width: 0
  fuel_map: ''
  wind_field: ''
aircraft:
  count: 2
  speed_m_s: 20.0
  gravity_m_s2: 9.81
  altitude_m: 200.0
  bank_step_deg: 5.0
  bank_limit_deg: 50.0
  integration_dt_s: 0.1
  decision_dt_s: 0.5
  start_distance_min_m: 150.0
  start_distance_max_m: 300.0
camera:
  roll_deg:
  - -40.0
  - -13.0
  - 13.0
  - 40.0
  tilt_deg: 30.0
  focal_mm: 50.0
  film_width_mm: 36.0
  film_height_mm: 24.0
  pixels_x: 30
  pixels_y: 20
  range_m: 300.0
  error_rate: 0.35
filter:
  kind: ekf
  passive_pf: true
ekf:
  q: 0.01
  r: 0.25
  sigma0: 0.01
  mu0: 0.0
  mu0_start_block: 1.0
  innovation: mean
  clip: true
  threshold: 0.6
reward_ekf:
  q: 0.01
  r: 0.25
  sigma0: 0.01
  mu0: 0.0
  mu0_start_block: 1.0
  innovation: mean
  clip: true
  threshold: 0.6
pf:
  particles: 40
  wind_init_max: 1.0
  wind_walk_var: 0.001
  wind_limit: 1.0
  ignition: additive
  kernel_norm: 25.0
  obs_accuracy: 0.8
  cap_accuracy: false
  likelihood_floor: 0.0002
  resample_every: 20
  resample_min_seen: 180
  resample_without_evidence: false
  threshold: 0.5
  prune_below: 1.0e-06
controller:
  kind: dqn
  heuristic:
    standoff_m: 120.0
    gain: 2.0
  receding_horizon:
    horizon: 20
    execute: 5
    restarts: 5
    max_sweeps: 50
    stale_s: 30.0
    front_cells: 2
    template_stride: 2
  policy: results/policies/dqn_${oc.select:filter.kind,${oc.select:filter.name,plugin}}_${penalty.name}${policy_suffix}.pt
  label: ''
penalty:
  name: low
  over_fire: 1.0
reward:
  proximity_weight: 1.5
  proximity_scale_m: 100.0
  over_radius_m: 40.0
reward_model: null
fire_model: null
dqn:
  image_size: 50
  view_m: 1000.0
  stale_scale_s: 60.0
  conv_filters: 16
  conv_layers: 3
  image_dense: 128
  scalar_dense: 64
  head_dense: 128
  ever_source: reward
  others: nearest
train:
  name: ''
  name_suffix: ''
  samples: 1000000
  envs: 8
  gamma: 0.99
  lr: 0.002
  batch_size: 32
  replay_size: 70000
  learning_starts: 35000
  train_every: 10
  target_sync: 1000
  eps_start: 1.0
  eps_end: 0.1
  eps_decay_samples: 500000
  init_policy: ''
  checkpoint_every: 50000
  log_every: 10
  tensorboard: false
  overwrite: false
  double_dqn: false
  n_step: 1
  reward_scale: 1.0
  error_rate_range: []
  validate_every: 0
  validation_seeds: 20
  validation_first_seed: 100
  validation_error_rates: []
  seed: 0
  threads: 0
  device: cpu
  run_dir: outputs/train
  policy_dir: results/policies
render:
  gif: true
  frame_every_s: 2.5
  fps: 8
  dpi: 80
evaluate:
  dir: results/paper/networks
  n_jobs: 2
  threads: 0
  trace_seed: -1
  skip_missing_policy: true
  quiet: false
  flown_file: /work/main/results/paper/networks/.wfmon-flown-4ld5wv_0.tmp
profile_name: reference
policy_suffix: _reference_s4
seed: 0
seeds: 100
first_seed: 0
time_limit_s: 300.0
out_dir: outputs/simulate/${now:%Y-%m-%d_%H-%M-%S}
