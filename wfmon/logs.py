"""Where wfmon's log records go: Python ``logging``, one line per record, set up once per command.

Every module logs to ``logging.getLogger(__name__)`` (all under ``wfmon``). A command's records go to the
terminal, information to stdout and warnings and errors to stderr as ``warning: ...``, one line each. Inside a
Hydra job (``wfmon evaluate``) Hydra applies ``hydra.job_logging`` from ``conf/config.yaml``: the same two
terminal streams and, in the job's folder, ``evaluate.log`` with a time and the logger's name on every line.

``-q`` shows warnings only, ``-v`` adds debug records (:func:`level_for`); inside Hydra jobs they travel as
:func:`hydra_overrides` (overrides of the ``hydra`` node, so no config hash changes).
"""

from __future__ import annotations

import contextlib
import logging
import logging.config
import re
import sys

LOGGER = "wfmon"


class OneLine(logging.Formatter):
    """``message`` for information, ``warning: message`` (``error: ...``) above it; whitespace folded to one line."""

    def format(self, record: logging.LogRecord) -> str:
        text = " ".join(record.getMessage().split())
        return text if record.levelno < logging.WARNING else f"{record.levelname.lower()}: {text}"


class TerminalHandler(logging.StreamHandler):
    """A terminal stream's handler: a record is written on a line of its own above any progress bar (the bar
    cleared, then drawn again below it), and dropped once the stream's reader has gone (``wfmon ... | head``),
    where logging would print a traceback for each record; any other failure to write is reported as usual."""

    def emit(self, record: logging.LogRecord) -> None:
        tqdm = getattr(sys.modules.get("tqdm"), "tqdm", None)  # no bar before tqdm is imported: no import here
        if not getattr(tqdm, "_instances", None):  # no bar on screen (and no tqdm lock made for nothing)
            super().emit(record)
            return
        with tqdm.external_write_mode(file=self.stream):
            super().emit(record)

    def handleError(self, record: logging.LogRecord) -> None:
        if not isinstance(sys.exc_info()[1], BrokenPipeError):
            super().handleError(record)


class FileLog(logging.FileHandler):
    """A job's log file (``evaluate.log``) that a full disk cannot turn into a traceback: the first record it
    cannot write stops the file (what it holds stays) and is remembered (:func:`failed_file`), for the job to
    report as one line when it ends; every other record still reaches the terminal."""

    failures: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        if getattr(self, "_broken", False):
            return
        super().emit(record)

    def handleError(self, record: logging.LogRecord) -> None:
        exc = sys.exc_info()[1]
        if not isinstance(exc, OSError):
            super().handleError(record)
            return
        self._broken = True
        FileLog.failures.append(f"cannot write {self.baseFilename}: {exc.strerror or exc}")
        with contextlib.suppress(OSError):
            self.close()


def failed_file() -> str:
    """The first log file a job could not write (``cannot write F: reason``), "" when none; and forget it."""
    out = FileLog.failures[0] if FileLog.failures else ""
    FileLog.failures.clear()
    return out


class BelowWarning(logging.Filter):
    """Keeps debug and information records (stdout's); warnings and errors go to stderr."""

    def filter(self, record: logging.LogRecord) -> bool:
        return record.levelno < logging.WARNING


class LauncherLines(logging.Filter):
    """Hydra's launcher lines as a user reads them: the joblib launcher's record of its
    ``Joblib.Parallel(n_jobs=2,backend=loky,...)`` arguments left out, and each job's listed overrides without
    the ones wfmon adds for itself (``evaluate.flown_file``)."""

    INTERNAL = re.compile(r" evaluate\.flown_file=\S+")

    def filter(self, record: logging.LogRecord) -> bool:
        message = record.getMessage()
        if message.startswith("Joblib.Parallel("):
            return False
        if "evaluate.flown_file=" in message:
            record.msg, record.args = self.INTERNAL.sub("", message), ()
        return True


def level_for(quiet: bool = False, verbose: bool = False) -> str:
    """The terminal's level: WARNING with ``-q``, DEBUG with ``-v``, else INFO."""
    return "DEBUG" if verbose else "WARNING" if quiet else "INFO"


def terminal_config(level: str = "INFO") -> dict:
    """The :func:`logging.config.dictConfig` of a command outside Hydra: stdout and stderr, nothing to a file."""
    return {
        "version": 1,
        "disable_existing_loggers": False,
        "formatters": {"line": {"()": OneLine}},
        "filters": {"below_warning": {"()": BelowWarning}},
        "handlers": {
            "stdout": {"class": "wfmon.logs.TerminalHandler", "stream": sys.stdout, "formatter": "line",
                       "filters": ["below_warning"], "level": level},
            "stderr": {"class": "wfmon.logs.TerminalHandler", "stream": sys.stderr, "formatter": "line",
                       "level": "WARNING"},
        },
        "loggers": {LOGGER: {"level": "DEBUG", "handlers": ["stdout", "stderr"], "propagate": False}},
    }


def setup(level: str = "INFO") -> None:
    """Route the ``wfmon`` loggers to this process's terminal streams at ``level`` (again at every command, so
    that a test running many commands in one process writes to each command's streams)."""
    logging.config.dictConfig(terminal_config(level))


def hydra_overrides(level: str) -> list[str]:
    """The overrides that give a Hydra job's terminal output ``level``; its log file keeps INFO and above
    (DEBUG too with ``-v``)."""
    out = [f"hydra.job_logging.handlers.stdout.level={level}"]
    if level == "WARNING":  # Hydra's own lines ("Launching 2 jobs locally") too
        out.append("hydra.hydra_logging.root.level=WARNING")
    if level == "DEBUG":
        out += ["hydra.job_logging.loggers.wfmon.level=DEBUG", "hydra.job_logging.handlers.file.level=DEBUG"]
    return out
