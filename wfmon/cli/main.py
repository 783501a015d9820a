"""The ``wfmon`` command line: the entry point (``wfmon``, ``python -m wfmon.cli``) over the commands of
:mod:`wfmon.cli.run`, :mod:`wfmon.cli.results` and :mod:`wfmon.cli.bench` (registered in that order, as
``--help`` lists them).

Config overrides are Hydra's syntax (``fire.wind_max=0.5 profile=reference``).
A bad config, count or file ends with a one-line ``error:`` and exit code 2.
"""

from __future__ import annotations

import gc
import os
import signal
import sys

import typer

# isort: off
import wfmon.cli.run  # noqa: F401  (each registers its commands, in this order: --help's)
import wfmon.cli.results  # noqa: F401
import wfmon.cli.bench  # noqa: F401
# isort: on
from wfmon.app.user_errors import stdout_closed
from wfmon.cli.base import RESUME, app
from wfmon.errors import JobFailed
from wfmon.logs import setup as setup_logging


def _terminate(signum, frame) -> None:
    """SIGTERM (``kill``, a cluster's preemption or time limit): unwound as Ctrl-C is, saying what was kept."""
    RESUME["terminated"] = True
    raise KeyboardInterrupt


def main() -> None:
    """Console-script entry point: one line and exit status 2 for a user error, 130 after Ctrl-C, 143 after
    SIGTERM (both saying what was kept and how to resume)."""
    from wfmon.jobs.workers import mark_parent
    from wfmon.runtime import tune_allocator

    signal.signal(signal.SIGTERM, _terminate)
    mark_parent()
    tune_allocator()  # no result changes; fewer page faults in a DQN update (wfmon.runtime)
    setup_logging()
    try:
        # the name, not Click's guess from how Python was started (`python -m pytest` would make it the
        # completion variable's name and the usage line's)
        code = app(prog_name="wfmon", standalone_mode=False)
    except KeyboardInterrupt:  # Ctrl-C outside Typer's own handling
        _interrupted()
    except BrokenPipeError:  # the reader went away (`wfmon evaluate --info | head`)
        _pipe_closed()
    except JobFailed as exc:  # raised where no command's guard was
        typer.echo(f"error: {exc.message}", err=True)
        _exit(2)
    except Exception as exc:
        if not (hasattr(exc, "format_message") and hasattr(exc, "exit_code")):  # not a usage error: a bug
            raise
        if not exc.format_message().strip():  # no arguments: the help was shown
            _exit(exc.exit_code)
        ctx = getattr(exc, "ctx", None)
        where = f" (see `{ctx.command_path} --help`)" if ctx is not None else ""
        typer.echo(f"error: {' '.join(exc.format_message().split())}{where}", err=True)
        _exit(2)
    if code == 130:  # Typer turns Ctrl-C into a silent exit 130
        _interrupted()
    _exit(code if isinstance(code, int) else 0)


def _exit(code: int) -> None:
    """Exit with ``code``, without the interpreter's last garbage collection over every object the command
    made (``gc.freeze``): a visible share of a short evaluation's time, with nothing left to free but the
    process."""
    gc.freeze()
    try:
        sys.stdout.flush()
    except BrokenPipeError:
        _pipe_closed(code)
    if stdout_closed():  # the reader left while a write's error was dropped on the way (Hydra's logging, --info)
        _pipe_closed(code)
    sys.exit(code)


def _pipe_closed(code: int = 1) -> None:
    """End quietly once stdout's reader has closed it, with status ``code`` (1, as Click gives inside a command,
    unless the command had failed): what is left to print goes nowhere, instead of a traceback at the
    interpreter's last flush."""
    os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    sys.exit(code or 1)


def _interrupted() -> None:
    terminated = RESUME.get("terminated", False)
    typer.echo(f"{'terminated' if terminated else 'interrupted'}: {RESUME['hint'] or 'nothing was written'}",
               err=True)
    sys.exit(143 if terminated else 130)
