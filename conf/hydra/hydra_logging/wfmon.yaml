# Hydra's own records ("Launching jobs, sweep output dir", each job's overrides) as wfmon prints its own: one
# line each, with no timestamp, warnings to stderr; the joblib launcher's line of Parallel(...) arguments is
# left out, and wfmon's own overrides in the job list (wfmon.app.logs.LauncherLines). -q sets root.level=WARNING.
version: 1
disable_existing_loggers: false
formatters:
  line:
    (): wfmon.app.logs.OneLine
filters:
  below_warning:
    (): wfmon.app.logs.BelowWarning
  launcher_lines:
    (): wfmon.app.logs.LauncherLines
handlers:
  stdout:
    class: wfmon.app.logs.TerminalHandler
    stream: ext://sys.stdout
    formatter: line
    filters: [below_warning, launcher_lines]
  stderr:
    class: wfmon.app.logs.TerminalHandler
    stream: ext://sys.stderr
    formatter: line
    level: WARNING
root:
  level: INFO
  handlers: [stdout, stderr]
