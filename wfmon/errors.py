"""Errors a user can act on, and their one-line messages.

Every error wfmon reports to a user is one line naming the key or the file,
with exit status 2 (:mod:`wfmon.cli.main`). Errors raised inside a Hydra job travel
out of it as :class:`JobFailed`, which Hydra's launchers do not catch and print
as a traceback (they catch ``Exception``; this is a ``BaseException``, like
``KeyboardInterrupt``).
"""

from __future__ import annotations


class UserError(ValueError):
    """Bad input a user can fix (a config key, a file, a count); the message is one line naming it."""


class HarnessError(UserError):
    """Bad harness input (sweep file, results folder, CSV); the message is one line naming the file."""


class ConfigError(UserError):
    """A bad config: the message is one line that names the key."""


class PolicyError(UserError):
    """A missing, corrupt or mismatched policy or checkpoint file; the message is one line naming it."""


class JobFailed(BaseException):
    """A Hydra job stopped on a user error; ``args[0]`` is its one-line message."""

    def __init__(self, message: str):
        super().__init__(message)

    @property
    def message(self) -> str:
        return str(self.args[0])


def first_line(exc: BaseException, limit: int = 200) -> str:
    """The first non-empty line of an exception's message, or its type's name when it has none."""
    lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip()]
    text = lines[0] if lines else type(exc).__name__
    return text if len(text) <= limit else text[: limit - 3] + "..."


def os_error_message(exc: OSError, fallback: object, verb: str = "write") -> str:
    """``cannot <verb> <file>: <reason>`` for an OSError (the file it names, else ``fallback``)."""
    return f"cannot {verb} {exc.filename or fallback}: {exc.strerror or first_line(exc)}"
