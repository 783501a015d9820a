config_hash: f33881b273d2
created: '2026-12-24T16:53:18+00:00'
version: 0.1.0+f4839d0
overrides:
- evaluate.dir=results/paper/networks
- evaluate.skip_missing_policy=True
- seeds=100
- filter.passive_pf=True
- evaluate.trace_seed=-1
- profile=reference
- controller=dqn
- filter=ekf
- penalty=high
- policy_suffix=_reference_s0
- camera.error_rate=0.35
- evaluate.n_jobs=1
- evaluate.flown_file='/work/main/results/paper/networks/.wfmon-flown-pdwpq7fl.tmp'
choices:
  profile: reference
  train: default
  reward_model: null
  fire_model: null
  dqn: default
  reward: default
  penalty: high
  controller: dqn
  pf: default
  ekf@reward_ekf: reference
  ekf: default
  filter: ekf
  camera: default
  aircraft: default
  fire: default
config:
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
    policy: results/policies/dqn_ekf_high_reference_s0.pt
    label: ''
  penalty:
    name: high
    over_fire: 5.0
  reward:
    proximity_weight: 1.5
    proximity_scale_m: 100.0
    over_radius_m: 40.0
  profile_name: reference
  time_limit_s: 300.0
