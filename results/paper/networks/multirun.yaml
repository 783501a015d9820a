hydra:
  run:
    dir: ${evaluate.dir}
  sweep:
    dir: ${evaluate.dir}
    subdir: ${hydra.job.override_dirname}
  launcher:
    _target_: hydra_plugins.hydra_joblib_launcher.joblib_launcher.JoblibLauncher
    n_jobs: 2
    backend: null
    prefer: processes
    require: null
    verbose: 0
    timeout: null
    pre_dispatch: 2*n_jobs
    batch_size: auto
    temp_folder: null
    max_nbytes: null
    mmap_mode: r
  sweeper:
    _target_: hydra._internal.core_plugins.basic_sweeper.BasicSweeper
    max_batch_size: null
    params: null
  help:
    app_name: ${hydra.job.name}
    header: '${hydra.help.app_name} is powered by Hydra.

      '
    footer: 'Powered by Hydra (https://hydra.cc)

      Use --hydra-help to view Hydra specific help

      '
    template: '${hydra.help.header}

      == Configuration groups ==

      Compose your configuration from those groups (group=option)


      $APP_CONFIG_GROUPS


      == Config ==

      Override anything in the config (foo.bar=value)


      $CONFIG


      ${hydra.help.footer}

      '
  hydra_help:
    template: 'Hydra (${hydra.runtime.version})

      See https://hydra.cc for more info.


      == Flags ==

      $FLAGS_HELP


      == Configuration groups ==

      Compose your configuration from those groups (For example, append hydra/job_logging=disabled
      to command line)


      $HYDRA_CONFIG_GROUPS


      Use ''--cfg hydra'' to Show the Hydra config.

      '
    hydra_help: ???
  hydra_logging:
    version: 1
    formatters:
      simple:
        format: '[%(asctime)s][HYDRA] %(message)s'
    handlers:
      console:
        class: logging.StreamHandler
        formatter: simple
        stream: ext://sys.stdout
    root:
      level: INFO
      handlers:
      - console
    loggers:
      logging_example:
        level: DEBUG
    disable_existing_loggers: false
  job_logging:
    version: 1
    disable_existing_loggers: false
    formatters:
      line:
        (): wfmon.app.logs.OneLine
      file:
        format: '[%(asctime)s][%(name)s][%(levelname)s] - %(message)s'
    filters:
      below_warning:
        (): wfmon.app.logs.BelowWarning
    handlers:
      stdout:
        class: wfmon.app.logs.TerminalHandler
        stream: ext://sys.stdout
        formatter: line
        filters:
        - below_warning
        level: INFO
      stderr:
        class: wfmon.app.logs.TerminalHandler
        stream: ext://sys.stderr
        formatter: line
        level: WARNING
      file:
        class: wfmon.app.logs.FileLog
        formatter: file
        filename: ${hydra.runtime.output_dir}/${hydra.job.name}.log
        level: INFO
    loggers:
      wfmon:
        level: INFO
        handlers:
        - stdout
        - stderr
        - file
        propagate: false
    root:
      level: WARNING
      handlers:
      - stderr
      - file
  env: {}
  mode: MULTIRUN
  searchpath: []
  callbacks: {}
  output_subdir: .hydra
  overrides:
    hydra:
    - hydra.job_logging.handlers.stdout.level=INFO
    - hydra/launcher=joblib
    - hydra.launcher.n_jobs=2
    - hydra.mode=MULTIRUN
    task:
    - evaluate.dir=results/paper/networks
    - evaluate.skip_missing_policy=true
    - seeds=100
    - filter.passive_pf=true
    - evaluate.trace_seed=-1
    - profile=default
    - controller=dqn
    - filter=ekf,pf
    - penalty=off,low,high
    - policy_suffix=_s0,_s1,_s2
    - camera.error_rate=0.10,0.35
    - evaluate.n_jobs=2
    - evaluate.flown_file='/work/main/results/paper/networks/.wfmon-flown-4ld5wv_0.tmp'
  job:
    name: evaluate
    chdir: null
    override_dirname: camera.error_rate=0.10,0.35,controller=dqn,filter.passive_pf=true,filter=ekf,pf,penalty=off,low,high,policy_suffix=_s0,_s1,_s2,profile=default
    id: ???
    num: ???
    config_name: config
    env_set: {}
    env_copy: []
    config:
      override_dirname:
        kv_sep: '='
        item_sep: ','
        exclude_keys:
        - seeds
        - first_seed
        - evaluate.dir
        - evaluate.n_jobs
        - evaluate.threads
        - evaluate.trace_seed
        - evaluate.skip_missing_policy
        - evaluate.quiet
        - evaluate.flown_file
        - hydra.launcher.n_jobs
  runtime:
    version: 1.3.8
    version_base: '1.3'
    cwd: /work/main
    config_sources:
    - path: hydra.conf
      schema: pkg
      provider: hydra
    - path: wfmon.conf
      schema: pkg
      provider: main
    - path: ''
      schema: structured
      provider: schema
    output_dir: ???
    choices:
      profile: default
      train: default
      reward_model: null
      fire_model: null
      dqn: default
      reward: default
      penalty: 'off'
      controller: dqn
      pf: default
      ekf@reward_ekf: reference
      ekf: default
      filter: ekf
      camera: default
      aircraft: default
      fire: default
      hydra/env: default
      hydra/callbacks: null
      hydra/job_logging: wfmon
      hydra/hydra_logging: default
      hydra/hydra_help: default
      hydra/help: default
      hydra/sweeper: basic
      hydra/launcher: joblib
      hydra/output: default
  verbose: false
fire:
  size: 100
  cell_m: 10.0
  fuel_min: 15
  fuel_max: 20
  burn_rate: 1
  ignition: product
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
  error_rate: 0.1
filter:
  kind: ekf
  passive_pf: true
ekf:
  q: 0.01
  r: 0.25
  sigma0: 0.1
  mu0: 0.0
  mu0_start_block: 0.0
  innovation: indicator
  clip: false
  threshold: 0.5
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
  ignition: product
  kernel_norm: 22.0
  obs_accuracy: 0.8
  cap_accuracy: true
  likelihood_floor: 0.0002
  resample_every: 20
  resample_min_seen: 0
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
  name: 'off'
  over_fire: 0.0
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
profile_name: default
policy_suffix: ''
seed: 0
seeds: 100
first_seed: 0
time_limit_s: 300.0
out_dir: outputs/simulate/${now:%Y-%m-%d_%H-%M-%S}
