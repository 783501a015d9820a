"""How a command says that its input was bad: one line on stderr, exit status 2 (the CLI, and the ``python -m``
scripts beside it)."""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Iterator

import typer

from wfmon.errors import JobFailed, UserError, os_error_message


def fail(message: str) -> None:
    """Print one line to stderr and exit with status 2."""
    typer.echo(f"error: {' '.join(str(message).split())}", err=True)
    raise typer.Exit(2)


@contextlib.contextmanager
def reported(path: object, verb: str = "write", kept: str | Callable[[], str] = "") -> Iterator[None]:
    """Turn a user error raised inside into its one line and exit status 2 (``path``: the file an OSError meant;
    ``kept``: what the command keeps and how to go on, added to an OSError's line: a full disk, say; a callable
    says it when the error comes, "" when there is nothing kept yet)."""
    try:
        yield
    except UserError as exc:
        fail(str(exc))
    except JobFailed as exc:
        fail(exc.message)
    except BrokenPipeError as exc:
        if stdout_closed():  # its reader went away (`| head`), no file's fault: the command line ends quietly
            raise
        fail(os_error_message(exc, path, verb))
    except OSError as exc:
        note = kept() if callable(kept) else kept
        fail(os_error_message(exc, path, verb) + (f" ({note})" if note else ""))


def stdout_closed() -> bool:
    """Whether stdout is a pipe whose reader has closed it (poll reports an error on the writing end)."""
    import select

    if not hasattr(select, "poll"):
        return False
    try:
        poller = select.poll()
        poller.register(sys.stdout.fileno(), select.POLLOUT)
        return any(events & select.POLLERR for _, events in poller.poll(0))
    except (OSError, ValueError):  # no file descriptor (a test's captured stream)
        return False


def check_overrides(args: list[str]) -> list[str]:
    """The config overrides of a command line; one line and exit status 2 for anything that looks like an option."""
    bad = [a for a in args if a.startswith("-")]
    if bad:
        fail(f"unknown option {bad[0]!r}; config overrides look like key=value")
    return list(args)
