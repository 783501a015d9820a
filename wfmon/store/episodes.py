"""The results store: a job folder's ``episodes.csv``, append-only, locked, atomic.

What it promises:

- **Append-only.** Rows are only ever added. A row is keyed by ``(config_hash,
  seed)``; appending a key the file already holds keeps the row it has. Rows of
  another config hash (another configuration, or this one before a retrained
  policy) are never removed; the reader decides which hash of a configuration
  is current (:func:`wfmon.analysis.results.gather` keeps every row and marks
  those of all but the newest hash ``superseded``).
- **Appended, not rewritten.** A finished episode's row is one line written
  at the end of the file (``O_APPEND``, one ``write``, then ``fsync``) under the
  lock, so storing a row costs the same at 100 rows as at 100,000. The seeds
  already stored are known from a per-process index of the file that reads only
  the lines added since it last looked. A row with a column the header lacks
  (a new swept key in an old folder) rewrites the file once, atomically, with
  the wider header.
- **Read in one order.** Readers sort the rows as the file used to hold them:
  grouped by config hash in order of first appearance, each hash's by seed. So
  the order episodes finished in (two workers, two processes) changes nothing
  that is read or exported.
- **Locked.** Every write holds an exclusive lock on ``.episodes.csv.lock``
  beside the file, so processes writing into one folder never overwrite each
  other's rows. A reader that finds the last line without its line end (a row
  being written) reads again under the lock.
- **A torn last line.** A kill cannot cut a row short (one ``write`` of a line
  is not interrupted); a crash of the machine can. A full disk cannot: an
  append that fails cuts the file back to its last whole row. A last line
  without its line end, found while holding the lock, was cut off by a crash:
  readers report it (file and line) and change nothing; the first command that
  writes into the folder (:meth:`EpisodeStore.repair`, before it checks the
  folder) or the next append moves it to ``episodes.csv.torn`` with a warning
  naming its seed. Its episode was never marked stored, so it is flown again.
- **Claimed.** An episode being flown holds a lock on
  ``.claims/<config_hash>.seed<N>.lock``; a second process asked for the same
  episode skips it while the first flies it, and flies it itself only if the
  first died (the kernel drops a dead process's locks).
- **Atomic.** A rewrite (a new file, a wider header) goes through a temporary
  file and a rename, so a kill leaves the old file or the new one, never half of one.

Each config hash that wrote rows also leaves ``configs/<config_hash>.yaml``:
what it evaluated (the resolved config), its Hydra group choices and overrides,
when it first wrote and the code version. Readers fill an override column that
a row lacks from it, and take the newest hash of a configuration as current.
"""

from __future__ import annotations

import contextlib
import csv
import gc
import io
import logging
import math
import os
from collections.abc import Iterator
from dataclasses import dataclass, field, fields
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import pandas as pd
import yaml
from filelock import FileLock, Timeout

from wfmon.errors import HarnessError, first_line
from wfmon.files import atomic_write, sync_folder, write_csv
from wfmon.task.metrics import EpisodeMetrics

EPISODE_FILE = "episodes.csv"
TORN_FILE = "episodes.csv.torn"
CONFIG_COLUMNS = ["controller", "filter", "penalty", "over_fire", "error_rate", "profile"]
METRIC_COLUMNS = [f.name for f in fields(EpisodeMetrics)]
TAIL_COLUMNS = ["wall_time_s", "config_hash", "policy"]
COLUMNS = [*CONFIG_COLUMNS, "seed", *METRIC_COLUMNS, *TAIL_COLUMNS]
"""The columns every row has; a job's swept keys (``fire.wind_max``, ...) go between the config columns and seed."""
REQUIRED_COLUMNS = ["controller", "filter", "penalty", "error_rate", "profile", "seed", "fire_cells_flown_over",
                    "fire_cells_observed", "belief_map_error", "belief_map_error_mean", "wind_error",
                    "wind_error_mean", "fire_steps", "sim_time_s", "cells_burned_total", "wind_x", "wind_y",
                    "wall_time_s", "config_hash"]
TEXT_COLUMNS = ("controller", "filter", "penalty", "profile", "config_hash")
COUNT_COLUMNS = ("seed", "fire_cells_flown_over", "fire_cells_observed", "fire_steps", "cells_burned_total")
NONNEGATIVE_COLUMNS = ("over_fire", "belief_map_error", "belief_map_error_mean", "wind_error", "wind_error_mean",
                       "passive_map_error", "passive_map_error_mean", "sim_time_s", "wall_time_s",
                       "rewarded_false_cells")
OPTIONAL_VALUES = ("belief_map_error", "belief_map_error_mean", "wind_error", "wind_error_mean", "passive_map_error",
                   "passive_map_error_mean", "return_mean", "rewarded_false_cells", "over_fire")
"""Metrics that a configuration may not have (no belief filter, no passive PF, no reward map): empty fields."""
CONFIG_DIR = "configs"
LOCK_TIMEOUT_S = 600.0


_RANGES = {
    **{c: (lambda v: (v >= 0) & (np.floor(v) == v), "must be a whole number >= 0") for c in COUNT_COLUMNS},
    **{c: (lambda v: v >= 0, "must be >= 0") for c in NONNEGATIVE_COLUMNS},
    "error_rate": (lambda v: (v >= 0) & (v <= 1), "must be in [0, 1]"),
}
"""Per numeric column: what its values must satisfy, and how to say it."""


def _check(path: Path, frame: pd.DataFrame, bad: pd.Series, say) -> None:
    """Raise naming the file line of the first row where ``bad`` holds; ``say(i)`` tells what is wrong with it."""
    if bad.any():
        i = int(np.argmax(bad.to_numpy()))
        raise HarnessError(f"{path}, line {int(frame.index[i]) + 2}: {say(i)}")  # line 1 is the header


def validate_rows(frame: pd.DataFrame, path: Path) -> pd.DataFrame:
    """Check an episodes frame's columns, types, ranges and missing fields; numeric columns become numbers.

    Raises:
        HarnessError: naming ``path``, the line and the column of the first bad row.
    """
    missing = [c for c in REQUIRED_COLUMNS if c not in frame.columns]
    if missing:
        raise HarnessError(f"{path} lacks the columns {', '.join(missing)}")
    frame = frame.copy()
    for column in TEXT_COLUMNS:
        _check(path, frame, frame[column].isna() | (frame[column].astype(str).str.strip() == ""),
               lambda i: f"empty field {column}")
        frame[column] = frame[column].astype(str)
    for column in [c for c in frame.columns if c in METRIC_COLUMNS or c in ("seed", "over_fire", "error_rate",
                                                                             "wall_time_s")]:
        text, values = frame[column], pd.to_numeric(frame[column], errors="coerce")
        _check(path, frame, values.isna() & text.notna(), lambda i: f"{column}={text.iloc[i]!r} is not a number")
        if column not in OPTIONAL_VALUES:
            _check(path, frame, values.isna(), lambda i: f"empty field {column}")
        _check(path, frame, np.isinf(values), lambda i: f"{column}={values.iloc[i]} is not finite")
        if column in _RANGES:
            allowed, rule = _RANGES[column]
            _check(path, frame, values.notna() & ~allowed(values), lambda i: f"{column}={values.iloc[i]} {rule}")
        frame[column] = values
    _check(path, frame, frame.duplicated(["config_hash", "seed"]),
           lambda i: f"seed {int(frame.seed.iloc[i])} of config {frame.config_hash.iloc[i]} appears twice")
    return frame


log = logging.getLogger(__name__)


def read_episodes(path: str | os.PathLike) -> pd.DataFrame:
    """One episodes CSV, every row validated (:func:`validate_rows`), in the canonical order (module docstring).

    Raises:
        HarnessError: the file cannot be read or parsed, or a row is bad; the message names the file (and line).
    """
    path = Path(path)
    if _unterminated(path):  # a row being appended, or one a crash cut off: look again with no writer at work
        with _folder_lock(path.parent, quiet=True):
            return _read_episodes(path)
    return _read_episodes(path)


def _unterminated(path: Path) -> bool:
    """Whether the file's last byte is not a line end (False when it cannot be read: the reader says why)."""
    try:
        with open(path, "rb") as handle:
            handle.seek(0, os.SEEK_END)
            if handle.tell() == 0:
                return False
            handle.seek(-1, os.SEEK_END)
            return handle.read(1) != b"\n"
    except OSError:
        return False


@contextlib.contextmanager
def _folder_lock(job_dir: Path, quiet: bool = False) -> Iterator[None]:
    """The folder's write lock; ``quiet``: a reader's, taken only where a writer made the lock file (else none)."""
    path = job_dir / f".{EPISODE_FILE}.lock"
    if quiet and not path.exists():  # no writer has worked here (a reader leaves nothing behind)
        yield
        return
    lock = FileLock(path, timeout=LOCK_TIMEOUT_S)
    try:
        lock.acquire()
    except Timeout:
        raise HarnessError(f"{job_dir / EPISODE_FILE} stayed locked by another process for {LOCK_TIMEOUT_S:.0f} s"
                           ) from None
    except OSError:
        if not quiet:
            raise
        yield  # a read-only folder: nobody writes there either
        return
    try:
        yield
    finally:
        lock.release()


@contextlib.contextmanager
def _no_gc() -> Iterator[None]:
    """No garbage collection while a file's lines are cut up: they make tens of thousands of small objects, none
    of them cyclic, and each collection they set off walks every object of the process (0.1 s at 10,000 rows)."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def canonical_order(frame: pd.DataFrame) -> pd.DataFrame:
    """Rows grouped by config hash in order of first appearance, each hash's sorted by seed (stable)."""
    if frame.empty:
        return frame
    rank = {h: i for i, h in enumerate(dict.fromkeys(frame.config_hash))}
    ordered = frame.assign(_rank=frame.config_hash.map(rank)).sort_values(["_rank", "seed"], kind="stable")
    return ordered.drop(columns="_rank").reset_index(drop=True)


def _read_episodes(path: Path) -> pd.DataFrame:
    try:
        _check_field_counts(path)
        frame = pd.read_csv(path, dtype={c: str for c in TEXT_COLUMNS}, index_col=False)
    except HarnessError:
        raise
    except pd.errors.EmptyDataError:
        raise HarnessError(f"cannot read {path}: the file is empty") from None
    except (OSError, pd.errors.ParserError, UnicodeDecodeError, ValueError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else first_line(exc)
        raise HarnessError(f"cannot read {path}: {reason}") from exc
    return canonical_order(validate_rows(frame, path))


def _check_field_counts(path: Path) -> None:
    """Every row has as many fields as the header (pandas would shift or drop the fields of a row that has not);
    a last row without its line end is reported as cut off, whatever its fields."""
    torn = _unterminated(path)
    with open(path, newline="", encoding="utf-8") as handle:
        reader = csv.reader(handle)
        header = next(reader, None)
        if header is None:
            raise pd.errors.EmptyDataError
        previous = None
        for values in reader:
            if previous is not None:
                _check_width(path, *previous, len(header))
            previous = (values, reader.line_num)
        if previous is not None and not torn:
            _check_width(path, *previous, len(header))
    if torn:
        raise HarnessError(f"{path}, line {reader.line_num}: the last row lacks its line end (cut off by a crash or "
                           f"a full disk; the next wfmon evaluate into this folder moves it to {TORN_FILE})")


def _check_width(path: Path, values: list[str], line: int, width: int) -> None:
    if values and len(values) != width:
        raise HarnessError(f"{path}, line {line}: {len(values)} fields where the header has {width} (a truncated "
                           f"or damaged row)")


def order_columns(columns) -> list[str]:
    """Config columns, then the swept keys in name order, then seed, the metrics and the tail."""
    extra = sorted(c for c in columns if c not in COLUMNS)
    return [*CONFIG_COLUMNS, *extra, "seed", *METRIC_COLUMNS, *TAIL_COLUMNS]


@dataclass
class _Index:
    """What this process knows of one episodes CSV without reading it again: its header, its keys, how far it read.

    ``refresh`` reads only the bytes added since the last call, and starts over when the file was replaced (a
    rewrite) or its header changed.
    """

    header: bytes = b""
    columns: list[str] = field(default_factory=list)
    identity: tuple[int, int] = (-1, -1)  # (device, inode)
    offset: int = 0  # the end of the last whole line read
    keys: dict[str, set[int]] = field(default_factory=dict)
    rows: int = 0

    def reset(self, identity: tuple[int, int] = (-1, -1)) -> None:
        """Forget the file (it was replaced, or is gone)."""
        self.header, self.columns, self.identity, self.offset, self.keys, self.rows = b"", [], identity, 0, {}, 0

    def refresh(self, path: Path) -> int:
        """Read the lines added since the last call; returns the file's size (beyond ``offset``: a torn tail)."""
        try:
            stat = os.stat(path)
        except FileNotFoundError:
            self.reset()
            return 0
        with open(path, "rb") as handle:
            if (stat.st_dev, stat.st_ino) != self.identity or stat.st_size < self.offset or (
                    self.header and handle.read(len(self.header)) != self.header):
                self.reset((stat.st_dev, stat.st_ino))
            handle.seek(self.offset)
            data = handle.read()
        size = self.offset + len(data)
        whole = data.rfind(b"\n") + 1
        if whole:
            self._add(path, data[:whole])
        return size

    def _add(self, path: Path, chunk: bytes) -> None:
        if not self.header:
            end = chunk.index(b"\n") + 1
            self.header, chunk = chunk[:end], chunk[end:]
            self.columns = _columns(self.header[:-1], path)
            self.offset += end
        for n, digest, seed in _line_keys(chunk[:-1].split(b"\n") if chunk else [], self.columns):
            if n == len(self.columns):  # a damaged line is the validating reader's to report
                with contextlib.suppress(ValueError):
                    self.keys.setdefault(digest, set()).add(int(float(seed)))
                    self.rows += 1
        self.offset += len(chunk)

    def add(self, rows: list[dict], written: int) -> None:
        for r in rows:
            self.keys.setdefault(str(r["config_hash"]), set()).add(int(r["seed"]))
        self.rows += len(rows)
        self.offset += written


def _columns(header: bytes, path: Path) -> list[str]:
    """The header line's column names; the file must have the two key columns."""
    columns = next(csv.reader([header.decode("utf-8", errors="replace")]))
    if "config_hash" not in columns or "seed" not in columns:
        raise HarnessError(f"{path} lacks the columns config_hash, seed")
    return columns


def _line_keys(lines: list[bytes], columns: list[str]) -> list[tuple[int, str, str]]:
    """Each line's field count, config hash and seed (as text), the lines given without their line ends.

    With no quoted field in them (no field holds a comma), the two keys are cut out of each line: splitting every
    field made 0.3 s of garbage collection at 10,000 rows. Otherwise the csv module reads them.
    """
    width, at_hash, at_seed = len(columns), columns.index("config_hash"), columns.index("seed")
    after = width - 1 - at_hash  # the fields after the hash
    out = []
    with _no_gc():
        if any(b'"' in line for line in lines):
            for r in csv.reader(line.decode("utf-8", errors="replace") for line in lines):
                out.append((len(r), r[at_hash], r[at_seed]) if len(r) == width else (len(r), "", ""))
            return out
        for line in lines:
            n = line.count(b",") + 1
            out.append((n, line.rsplit(b",", after + 1)[1].decode(), line.split(b",", at_seed + 1)[at_seed].decode())
                       if n == width else (n, "", ""))
    return out


_INDEXES: dict[Path, _Index] = {}
"""This process's index of each episodes CSV it has read or written, by absolute path."""


def _index(path: Path) -> _Index:
    return _INDEXES.setdefault(path.absolute(), _Index())


def _field(value) -> str:
    """A value as ``DataFrame.to_csv`` writes it: empty for None and NaN, floats by their shortest repr."""
    if value is None:
        return ""
    if isinstance(value, (bool, np.bool_)):
        return str(bool(value))
    if isinstance(value, (np.integer, int)):
        return str(int(value))
    if isinstance(value, (np.floating, float)):
        return "" if math.isnan(value) else repr(float(value))
    return str(value)


@dataclass(frozen=True)
class EpisodeStore:
    """The episodes CSV of one job folder (see the module docstring)."""

    job_dir: Path

    @property
    def path(self) -> Path:
        return self.job_dir / EPISODE_FILE

    @contextlib.contextmanager
    def locked(self) -> Iterator[None]:
        """Hold the folder's write lock (waits for another process's write)."""
        self.job_dir.mkdir(parents=True, exist_ok=True)
        with _folder_lock(self.job_dir):
            yield

    def read(self) -> pd.DataFrame:
        """Every row the file holds, validated, in the canonical order (an empty frame when there is no file)."""
        return read_episodes(self.path) if self.path.exists() else pd.DataFrame(columns=COLUMNS)

    def _fresh_index(self) -> _Index:
        index = _index(self.path)
        index.refresh(self.path)
        return index

    def seeds(self, digest: str) -> set[int]:
        """The seeds of ``digest`` the file holds (from this process's index: only new lines are read)."""
        return set(self._fresh_index().keys.get(digest, ()))

    def held(self) -> dict[str, set[int]]:
        """The seeds the file holds of each config hash (as :meth:`seeds`)."""
        return {digest: set(seeds) for digest, seeds in self._fresh_index().keys.items()}

    def holds(self, digest: str, seed: int) -> bool:
        """Whether the file holds ``seed`` of ``digest`` (as :meth:`seeds`, without copying them)."""
        return seed in self._fresh_index().keys.get(digest, ())

    def count(self, digest: str | None = None) -> int:
        """How many rows the file holds, of ``digest`` or of every hash (as :meth:`seeds`)."""
        index = self._fresh_index()
        return index.rows if digest is None else len(index.keys.get(digest, ()))

    def append(self, rows: list[dict]) -> int:
        """Add ``rows`` under the lock, keeping every row already there; returns how many were new."""
        with self.locked():
            index = _index(self.path)
            size = index.refresh(self.path)
            if not index.header:
                return self._rewrite(rows)
            if size > index.offset:
                self._set_aside_torn_tail(index.offset)
            new, seen = [], set()
            for r in rows:
                key = (str(r["config_hash"]), int(r["seed"]))
                if key[1] not in index.keys.get(key[0], ()) and key not in seen:
                    seen.add(key)
                    new.append(r)
            if not new:
                return 0
            if any(set(r) - set(index.columns) for r in new):
                return self._rewrite(new)
            out = io.StringIO()
            writer = csv.writer(out, lineterminator="\n")
            for r in new:
                writer.writerow([_field(r.get(c)) for c in index.columns])
            data = out.getvalue().encode("utf-8")
            _append_undoably(self.path, data)  # a full disk mid-row cuts the file back to its last whole row
            index.add(new, len(data))
            return len(new)

    def repair(self) -> bool:
        """Set aside a last line a crash cut off (:meth:`_set_aside_torn_tail`), under the lock, so that the
        folder reads again; whether there was one. Every command that writes into a folder calls this before it
        reads the folder (a reader only reports such a line)."""
        if not _unterminated(self.path):
            return False
        with self.locked():  # an append in progress holds the lock: a line still unterminated now was cut off
            if not _unterminated(self.path):
                return False
            data = self.path.read_bytes()
            try:
                self._set_aside_torn_tail(data.rfind(b"\n") + 1)
            except OSError as exc:
                raise HarnessError(f"cannot set the cut-off last line of {self.path} aside into "
                                   f"{self.job_dir / TORN_FILE}: {exc.strerror or exc}") from None
            _index(self.path).reset()
            return True

    def settle(self) -> bool:
        """Put the file's lines in the canonical order, once a job's appends are done; whether it was rewritten.

        The lines are moved as they are (no value is parsed and written again), by one atomic rewrite, and only
        when they are out of order.
        """
        with self.locked():
            if not self.path.exists():
                return False
            data = self.path.read_bytes()
            if not data.endswith(b"\n"):
                return False  # a torn tail: the next append sets it aside, then a settle orders the rest
            header, *lines = data[:-1].split(b"\n")
            columns = _columns(header, self.path)
            records = _line_keys(lines, columns)
            if any(n != len(columns) for n, _, _ in records):
                return False  # a damaged line (or a field holding a line end): the validating reader reports it
            rank: dict[str, int] = {}
            keys = [(rank.setdefault(digest, len(rank)), float(seed)) for _, digest, seed in records]
            order = sorted(range(len(lines)), key=keys.__getitem__)
            if order == list(range(len(lines))):
                return False
            with atomic_write(self.path, "wb") as handle:
                handle.write(b"\n".join([header, *(lines[i] for i in order)]) + b"\n")
            index = _index(self.path)
            stat = os.stat(self.path)
            index.identity, index.offset = (stat.st_dev, stat.st_ino), stat.st_size
            return True

    def _rewrite(self, rows: list[dict]) -> int:
        """Merge ``rows`` into the file by a whole atomic rewrite (a new file, or a column the header lacks)."""
        old = self.read()
        new = pd.DataFrame(rows)
        merged = pd.concat([old, new], ignore_index=True) if len(old) else new
        merged = canonical_order(merged.drop_duplicates(["config_hash", "seed"], keep="first", ignore_index=True))
        merged = merged.reindex(columns=order_columns(merged.columns))
        write_csv(merged, self.path)
        _index(self.path).reset()
        return len(merged) - len(old)

    def _set_aside_torn_tail(self, end: int) -> None:
        """Move the bytes after the last whole line (a write a crash cut off) to ``episodes.csv.torn``.

        The tail is added to the ``.torn`` file first and cut from the episodes file after, so a failure between
        leaves it in both, never in neither; a failed write to the ``.torn`` file takes back what it added (no
        empty ``.torn`` file is left)."""
        torn_path = self.job_dir / TORN_FILE
        with open(self.path, "rb+") as handle:
            handle.seek(end)
            tail = handle.read()
            if tail:
                _append_undoably(torn_path, tail + b"\n")
            handle.truncate(end)
            handle.flush()
            os.fsync(handle.fileno())
        if tail:
            log.warning(f"{self.path}: its last line{_seed_of(tail, self.path)} was cut off (a crash or a full disk "
                        f"while it was written); moved to {torn_path}, its episode is flown again")

    def ensure_file(self) -> None:
        """Create an empty episodes CSV (header only) if there is none."""
        with self.locked():
            if not self.path.exists():
                write_csv(pd.DataFrame(columns=COLUMNS), self.path)

    @contextlib.contextmanager
    def claim(self, digest: str, seed: int, wait: bool = False) -> Iterator[bool]:
        """Hold the lock of one episode; yields whether it was taken (``wait``: block until it is)."""
        claims = self.job_dir / ".claims"
        claims.mkdir(parents=True, exist_ok=True)
        lock = FileLock(claims / f"{digest}.seed{seed}.lock", timeout=-1 if wait else 0)
        try:
            lock.acquire()
        except Timeout:
            yield False
            return
        try:
            yield True
        finally:
            lock.release()

    def register(self, digest: str, record: dict) -> None:
        """Write ``configs/<digest>.yaml`` once: what the hash evaluated, first written at, code version."""
        path = self.job_dir / CONFIG_DIR / f"{digest}.yaml"
        if path.exists():
            return
        record = {"config_hash": digest, "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
                  **record}
        with atomic_write(path) as handle:
            yaml.safe_dump(record, handle, sort_keys=False)


def _append_undoably(path: Path, data: bytes) -> None:
    """Append ``data`` to ``path`` and sync it; on failure cut the file back, which needs no space (and remove it
    if this made it)."""
    existed = path.exists()
    fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o666)
    try:
        before = os.fstat(fd).st_size
        try:
            written = 0
            while written < len(data):  # one write of a line; a loop only for a write the kernel cut short
                written += os.write(fd, data[written:])
            os.fsync(fd)
        except OSError:
            os.ftruncate(fd, before)
            raise
    except OSError:
        os.close(fd)
        if not existed:
            with contextlib.suppress(OSError):
                path.unlink()
        raise
    os.close(fd)
    if not existed:  # its name reaches the disk before the tail leaves the episodes file
        sync_folder(path.parent)


def _seed_of(tail: bytes, path: Path) -> str:
    """`` (seed N, config H)`` of a cut-off line, as far as its fields reach; "" when they do not reach the seed."""
    try:
        with open(path, "rb") as handle:
            columns = _columns(handle.readline().rstrip(b"\n"), path)
        values = next(csv.reader([tail.decode("utf-8", errors="replace")]))
    except (OSError, HarnessError, StopIteration, csv.Error):
        return ""
    at = columns.index("seed")
    if len(values) <= at or not values[at].strip():
        return ""
    return f" (seed {values[at]})"


def read_registry(job_dir: Path, digest: str) -> dict | None:
    """``configs/<digest>.yaml`` of a job folder, or None if it is missing or unreadable."""
    path = job_dir / CONFIG_DIR / f"{digest}.yaml"
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError, UnicodeDecodeError):
        return None
    return data if isinstance(data, dict) else None


def lookup(record: dict, key: str):
    """The value of an override column in a registry record: a dotted key, or a config group's choice."""
    if key in (record.get("choices") or {}):
        return record["choices"][key]
    node = record.get("config") or {}
    for part in key.split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return None if isinstance(node, (dict, list)) else node


def is_missing(value) -> bool:
    return value is None or (isinstance(value, float) and math.isnan(value))
