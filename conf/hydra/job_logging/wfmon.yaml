# Where a Hydra job's log records go (wfmon.logs): information to stdout, warnings to stderr, one line
# each; everything from INFO on, with time and logger, into the job's folder as <job name>.log.
# -q / -v set handlers.stdout.level (WARNING / DEBUG) as overrides of this node.
version: 1
disable_existing_loggers: false
formatters:
  line:
    (): wfmon.logs.OneLine
  file:
    format: "[%(asctime)s][%(name)s][%(levelname)s] - %(message)s"
filters:
  below_warning:
    (): wfmon.logs.BelowWarning
handlers:
  stdout:
    class: wfmon.logs.TerminalHandler
    stream: ext://sys.stdout
    formatter: line
    filters: [below_warning]
    level: INFO
  stderr:
    class: wfmon.logs.TerminalHandler
    stream: ext://sys.stderr
    formatter: line
    level: WARNING
  file:
    class: wfmon.logs.FileLog   # a full disk stops the file, not the job, and is reported as one line
    formatter: file
    filename: ${hydra.runtime.output_dir}/${hydra.job.name}.log
    level: INFO
loggers:
  wfmon:
    level: INFO
    handlers: [stdout, stderr, file]
    propagate: false
root:
  level: WARNING
  handlers: [stderr, file]
