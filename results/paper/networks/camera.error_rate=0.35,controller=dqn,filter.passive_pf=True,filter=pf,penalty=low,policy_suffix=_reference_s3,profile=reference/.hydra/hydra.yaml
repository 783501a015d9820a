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
    - evaluate.skip_missing_policy=True
    - seeds=100
    - filter.passive_pf=True
    - evaluate.trace_seed=-1
    - profile=reference
    - controller=dqn
    - filter=pf
    - penalty=low
    - policy_suffix=_reference_s3
    - camera.error_rate=0.35
    - evaluate.n_jobs=2
    - evaluate.flown_file='/work/main/results/paper/networks/.wfmon-flown-4ld5wv_0.tmp'
  job:
    name: evaluate
    chdir: null
    override_dirname: camera.error_rate=0.35,controller=dqn,filter.passive_pf=True,filter=pf,penalty=low,policy_suffix=_reference_s3,profile=reference
    id: evaluate_47
    num: 47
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
    output_dir: /work/main/results/paper/networks/camera.error_rate=0.35,controller=dqn,filter.passive_pf=True,filter=pf,penalty=low,policy_suffix=_reference_s3,profile=reference
    choices:
      profile: reference
      train: default
      reward_model: null
      fire_model: null
      dqn: default
      reward: default
      penalty: low
      controller: dqn
      pf: default
      ekf@reward_ekf: reference
      ekf: default
      filter: pf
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
