"""The results store: a job folder's ``episodes.csv``, append-only, locked, atomic.

What it promises:

- **Append-only.** Rows are only ever added. A row is keyed by ``(config_hash,
  seed)``; appending a key the file already holds keeps the row it has. Rows of
  another config hash (another configuration, or this one before a retrained
  policy) are never removed; the reader decides which hash of a configuration
  is current (:func:`wfmon.analysis.results.gather` keeps every row and marks
  those of all but the newest hash ``superseded``).
- **Locked.** Every read-merge-write holds an exclusive lock on
  ``.episodes.csv.lock`` beside the file, so processes writing into one folder
  never overwrite each other's rows.
- **Claimed.** An episode being flown holds a lock on
  ``.claims/<config_hash>.seed<N>.lock``; a second process asked for the same
  episode skips it while the first flies it, and flies it itself only if the
  first died (the kernel drops a dead process's locks).
- **Atomic.** The file is rewritten through a temporary file and a rename, so a
  kill leaves the old file or the new one, never half of one.

Each config hash that wrote rows also leaves ``configs/<config_hash>.yaml``:
what it evaluated (the resolved config), its Hydra group choices and overrides,
when it first wrote and the code version. Readers fill an override column that
a row lacks from it, and take the newest hash of a configuration as current.
"""

from __future__ import annotations

import contextlib
import csv
import math
import os
from collections.abc import Iterator
from dataclasses import dataclass, fields
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import pandas as pd
import yaml
from filelock import FileLock, Timeout

from wfmon.errors import HarnessError, first_line
from wfmon.files import atomic_write, write_csv
from wfmon.task.metrics import EpisodeMetrics

EPISODE_FILE = "episodes.csv"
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


def read_episodes(path: str | os.PathLike) -> pd.DataFrame:
    """One episodes CSV, every row validated (:func:`validate_rows`).

    Raises:
        HarnessError: the file cannot be read or parsed, or a row is bad; the message names the file (and line).
    """
    path = Path(path)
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
    return validate_rows(frame, path)


def _check_field_counts(path: Path) -> None:
    """Every row has as many fields as the header (pandas would shift or drop the fields of a row that has not)."""
    with open(path, newline="", encoding="utf-8") as handle:
        reader = csv.reader(handle)
        header = next(reader, None)
        if header is None:
            raise pd.errors.EmptyDataError
        for values in reader:
            if values and len(values) != len(header):
                raise HarnessError(f"{path}, line {reader.line_num}: {len(values)} fields where the header has "
                                   f"{len(header)} (a truncated or damaged row)")


def order_columns(columns) -> list[str]:
    """Config columns, then the swept keys in name order, then seed, the metrics and the tail."""
    extra = sorted(c for c in columns if c not in COLUMNS)
    return [*CONFIG_COLUMNS, *extra, "seed", *METRIC_COLUMNS, *TAIL_COLUMNS]


@dataclass(frozen=True)
class EpisodeStore:
    """The episodes CSV of one job folder (see the module docstring)."""

    job_dir: Path

    @property
    def path(self) -> Path:
        return self.job_dir / EPISODE_FILE

    @contextlib.contextmanager
    def locked(self) -> Iterator[None]:
        """Hold the folder's write lock (waits for another process's read-merge-write)."""
        self.job_dir.mkdir(parents=True, exist_ok=True)
        lock = FileLock(self.job_dir / f".{EPISODE_FILE}.lock", timeout=LOCK_TIMEOUT_S)
        try:
            with lock:
                yield
        except Timeout:
            raise HarnessError(f"{self.path} stayed locked by another process for {LOCK_TIMEOUT_S:.0f} s") from None

    def read(self) -> pd.DataFrame:
        """Every row the file holds (an empty frame when there is no file)."""
        return read_episodes(self.path) if self.path.exists() else pd.DataFrame(columns=COLUMNS)

    def seeds(self, digest: str) -> set[int]:
        """The seeds of ``digest`` the file holds."""
        rows = self.read()
        return set(rows.seed[rows.config_hash == digest].astype(int)) if len(rows) else set()

    def append(self, rows: list[dict]) -> int:
        """Add ``rows`` under the lock, keeping every row already there; returns how many were new."""
        with self.locked():
            old = self.read()
            new = pd.DataFrame(rows)
            merged = pd.concat([old, new], ignore_index=True) if len(old) else new
            merged = merged.drop_duplicates(["config_hash", "seed"], keep="first", ignore_index=True)
            # rows stay grouped by config hash (in order of first appearance), each hash's sorted by seed, so the
            # file is the same whatever the order the episodes finished in
            rank = {h: i for i, h in enumerate(dict.fromkeys(merged.config_hash))}
            merged = merged.assign(_rank=merged.config_hash.map(rank)).sort_values(["_rank", "seed"], kind="stable")
            merged = merged.drop(columns="_rank")
            merged = merged.reindex(columns=order_columns(merged.columns))
            write_csv(merged, self.path)
            return len(merged) - len(old)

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
