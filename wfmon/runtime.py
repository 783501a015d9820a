"""How each wfmon process computes: its thread counts (torch, numba, BLAS) and its allocator.

Two cores shared by two processes that each start two threads run four
threads on two cores: torch's and numba's thread pools spin at their
barriers and a training slows several-fold. So every process that computes
sets its own counts from the cores it may use (:func:`usable_cores`) and
how many wfmon processes compute beside it:

- a training, or an evaluation job, takes a *compute slot*: a lock file in
  :func:`slot_dir` held for as long as the process lives (the kernel frees it
  when the process dies, however it dies). :func:`active_slots` counts the
  held ones, this process's included;
- its threads are ``usable_cores() // max(active_slots(), workers)``, at least
  one: a training alone gets two threads on two cores, a training beside
  another gets one, and each of a job's two worker processes (or each of two
  jobs under Hydra's joblib launcher) gets one;
- a training counts again every 2 seconds (``wfmon.learn.trainer.THREAD_CHECK_S``),
  so the first of two trainings gives a thread back when the second starts.

An explicit ``train.threads`` (or ``threads`` argument) wins over all this.

The allocator: glibc returns every freed buffer above 128 KiB (up to a
dynamic 32 MiB) to the kernel and maps it again on the next allocation, so
each 5 MB activation of a training step costs a page fault per 4 KiB. In a
virtual machine those faults are dear: they can be a large share of a DQN update
(``wfmon bench`` shows it: ``dqn_update`` with and without
:func:`tune_allocator`). :func:`tune_allocator` keeps buffers up to 32 MiB in
the heap and the heap from shrinking below 512 MiB. It changes no result.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys
import tempfile
from pathlib import Path

SLOT_DIR_ENV = "WFMON_SLOT_DIR"
"""An environment variable naming the folder of compute slots (default: one per user in the temp folder)."""
MAX_SLOTS = 64
MMAP_THRESHOLD_BYTES = 32 * 2**20  # glibc's ceiling for M_MMAP_THRESHOLD on 64-bit
TRIM_THRESHOLD_BYTES = 512 * 2**20
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3  # from glibc's malloc.h

_held: list = []  # this process's slot lock (kept open for the life of the process)
_tuned: list[bool] = []


def usable_cores() -> int:
    """The cores this process may run on (its affinity mask, where the OS has one)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # macOS, Windows
        return max(1, os.cpu_count() or 1)


def tune_allocator() -> bool:
    """Keep freed buffers in glibc's heap instead of unmapping them; returns whether it applied (glibc only)."""
    if _tuned:
        return _tuned[0]
    ok = False
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
            ok = bool(libc.mallopt(_M_MMAP_THRESHOLD, MMAP_THRESHOLD_BYTES)) and bool(
                libc.mallopt(_M_TRIM_THRESHOLD, TRIM_THRESHOLD_BYTES))
        except (OSError, AttributeError):  # musl or another libc: leave the allocator alone
            ok = False
    _tuned.append(ok)
    return ok


def slot_dir() -> Path:
    """The folder of compute-slot lock files shared by every wfmon process of this user on this machine."""
    env = os.environ.get(SLOT_DIR_ENV)
    if env:
        return Path(env)
    uid = os.getuid() if hasattr(os, "getuid") else os.getlogin()
    return Path(tempfile.gettempdir()) / f"wfmon-slots-{uid}"


def _lock(path: Path):
    from filelock import FileLock, Timeout

    lock = FileLock(path, timeout=0, thread_local=False)
    try:
        lock.acquire()
    except Timeout:
        return None
    return lock


def take_slot() -> bool:
    """Hold a compute slot for the rest of this process's life; returns False if every slot is taken."""
    if _held:
        return True
    folder = slot_dir()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        for k in range(MAX_SLOTS):
            lock = _lock(folder / f"slot{k}.lock")
            if lock is not None:
                _held.append(lock)
                return True
    except OSError:  # an unwritable temp folder: count on the cores alone
        return False
    return False


def release_slot() -> None:
    """Give this process's slot back (tests, and the bench between rows; a slot is otherwise freed when its
    process ends)."""
    while _held:
        _held.pop().release()
    _last_configured.clear()  # the next configure_now_and_then takes a slot again


def active_slots() -> int:
    """How many wfmon processes hold a compute slot now, this one included."""
    folder = slot_dir()
    if not folder.is_dir():
        return len(_held)
    held = len(_held)
    mine = {Path(lock.lock_file).name for lock in _held}
    try:
        names = [p.name for p in folder.glob("slot*.lock")]
    except OSError:
        return held
    for name in names:
        if name in mine:
            continue
        lock = _lock(folder / name)
        if lock is None:
            held += 1
        else:
            lock.release()
    return held


def share_threads(workers: int = 1) -> int:
    """Threads for one of ``workers`` processes of this job, beside every other wfmon process computing now."""
    return max(1, usable_cores() // max(active_slots(), workers, 1))


_blas_threads: list[int] = []  # the count this process last gave the BLAS/OpenMP libraries


def set_threads(n: int, torch_threads: int | None = None) -> int:
    """Use ``n`` threads in torch (if loaded; ``torch_threads`` if given), numba and the BLAS/OpenMP libraries;
    returns ``n``."""
    if n < 1:
        raise ValueError(f"threads={n} must be at least 1")
    import numba

    numba.set_num_threads(min(n, numba.config.NUMBA_NUM_THREADS))
    if _blas_threads != [n]:  # threadpoolctl looks through every loaded library: milliseconds a call
        try:
            from threadpoolctl import threadpool_limits

            threadpool_limits(n)
            _blas_threads[:] = [n]
        except ImportError:  # threadpoolctl is a dependency; without it BLAS keeps its own count
            pass
    # torch last: threadpoolctl's limit reaches torch's OpenMP pool too
    if "torch" in sys.modules:
        import torch

        want = min(n, torch_threads) if torch_threads else n
        if torch.get_num_threads() != want:
            torch.set_num_threads(want)
    return n


_last_configured: dict = {}


def configure_now_and_then(every_s: float, workers: int = 1, torch_threads: int | None = None,
                           threads: int = 0) -> int:
    """:func:`configure` with a slot, again only when ``every_s`` seconds have passed or the arguments changed
    (an evaluation worker calls it per episode; counting the slots costs a few milliseconds a call)."""
    import time

    now, key = time.monotonic(), (workers, torch_threads, threads)
    if _last_configured.get("key") != key or now - _last_configured["at"] >= every_s:
        _last_configured.update(key=key, at=now, threads=configure(threads, workers=workers, slot=True,
                                                                    torch_threads=torch_threads))
    return _last_configured["threads"]


def configure(threads: int = 0, workers: int = 1, slot: bool = False, torch_threads: int | None = None) -> int:
    """Set this process up to compute: the allocator, a slot if asked, and its threads; returns the count.

    Args:
        threads: an explicit count (``train.threads``); 0 shares the cores as the module docstring says.
        workers: processes of this same job computing side by side (its joblib workers or launcher jobs).
        slot: take a compute slot (trainings and evaluation jobs: the processes that others must make room for).
        torch_threads: at most this many for torch (a DQN controller's forward pass of two states gains
            nothing from more), the others keeping the shared count.
    """
    tune_allocator()
    if slot:
        take_slot()
    return set_threads(threads if threads > 0 else share_threads(workers), torch_threads)
