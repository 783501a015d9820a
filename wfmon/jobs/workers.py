"""Worker processes that do not outlive their parent.

joblib's loky workers finish the task they hold and then idle for minutes when
the process that started them is killed with SIGKILL (no Python code of the
parent runs, so nothing shuts them down). Each task calls :func:`watch_parent`
first: a daemon thread in the worker ends the worker as soon as its parent is
gone, mid-episode included. Nothing is lost: an episode's row is stored only
when the episode is complete.
"""

from __future__ import annotations

import os
import socket
import threading
import time

POLL_S = 0.5
ENV_PARENT = "WFMON_PARENT"
"""``host:pid`` of the ``wfmon`` command, set by the CLI for the processes it starts (Hydra's launchers')."""
_watched: set[int] = set()


def mark_parent() -> None:
    """Record this process as the one every worker below it must not outlive."""
    os.environ[ENV_PARENT] = f"{socket.gethostname()}:{os.getpid()}"


def watch_cli() -> None:
    """In a process that the ``wfmon`` command started on this machine, exit when that command is gone.

    A job that a cluster launcher runs on another machine has no such parent here and is left alone.
    """
    host, _, pid = os.environ.get(ENV_PARENT, "").rpartition(":")
    if host == socket.gethostname() and pid.isdigit():
        watch_parent(int(pid))


def watch_parent(pid: int, poll_s: float = POLL_S) -> None:
    """In a worker process, exit as soon as process ``pid`` (the one that started the work) is gone.

    Does nothing in ``pid`` itself, and starts one watcher per worker process.
    """
    if os.getpid() == pid or pid in _watched:
        return
    _watched.add(pid)
    threading.Thread(target=_watch, args=(pid, poll_s), name=f"watch-parent-{pid}", daemon=True).start()


def _watch(pid: int, poll_s: float) -> None:
    while _alive(pid):
        time.sleep(poll_s)
    os._exit(1)  # noqa: SLF001 - the parent is gone: no cleanup can report to it


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists, owned by another user
        return True
    return _not_zombie(pid)


def _not_zombie(pid: int) -> bool:
    """A killed parent not yet reaped by its own parent is a zombie: gone for our purpose."""
    try:
        with open(f"/proc/{pid}/stat") as handle:
            return handle.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return True  # no /proc (macOS): os.kill said it exists
