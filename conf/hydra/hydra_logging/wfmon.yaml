# Hydra's own records ("Launching jobs, sweep output dir", each job's overrides) as wfmon prints its own: one
# line each, with no timestamp, warnings to stderr; the joblib launcher's line of Parallel(...) arguments is
# left out, and wfmon's own overrides in the job list (wfmon.logs.LauncherLines). -q sets root.level=WARNING.
version: 1
disable_existing_loggers: false
formatters:
  line:
    (): wfmon.logs.OneLine
filters:
  below_warning:
    (): wfmon.logs.BelowWarning
  launcher_lines:
    (): wfmon.logs.LauncherLines
handlers:
  stdout:
    class: wfmon.logs.TerminalHandler
    stream: ext://sys.stdout
    formatter: line
    filters: [below_warning, launcher_lines]
  stderr:
    class: wfmon.logs.TerminalHandler
    stream: ext://sys.stderr
    formatter: line
    level: WARNING
root:
  level: INFO
  handlers: [stdout, stderr]
