"""``wfmon verify``: fly stored episodes again from their config records and compare every metric, to the bit.

Each job folder keeps, beside its ``episodes.csv``, the record of every config hash it holds
(``configs/<hash>.yaml``: the overrides it was composed from). For each hash this recomposes the config from
those overrides, checks that it still hashes the same (the defaults and the bytes of the files it reads, a DQN
policy, an SB3 model, a fuel map, are part of the hash), flies the first ``seeds`` of its stored seeds again and
compares each metric column with the stored value. A hash whose config or files changed since cannot be checked
and is reported as such, not as a mismatch.

On the machine and library versions that wrote them, the numbers come back to the last bit. Elsewhere a sum
may be added in another order (NumPy picks its vector instructions by CPU, and releases change them), so a
float can come back a few units in its last place away: such a value is counted as the same to rounding
(relative difference at most :data:`ROUNDING`), and ``--exact`` counts it as a difference.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from wfmon.compose.build import uses_torch
from wfmon.compose.config import ConfigError, compose_config, to_params
from wfmon.errors import HarnessError, UserError, first_line
from wfmon.jobs.evaluate import episode_row
from wfmon.jobs.identity import config_hash
from wfmon.runtime import configure
from wfmon.store.episodes import EPISODE_FILE, METRIC_COLUMNS, read_registry

ROUNDING = 1e-12
"""The largest relative difference taken for rounding: about 5,000 units in the last place of a double, and a
billionth of the smallest difference any table of wfmon's reports."""


@dataclass
class Check:
    """One config hash of one job folder, checked (or why it could not be)."""

    job_dir: Path
    digest: str
    seeds: list[int] = field(default_factory=list)
    mismatches: list[str] = field(default_factory=list)
    rounded: list[str] = field(default_factory=list)  # the same to rounding, not to the bit
    skipped: str = ""

    @property
    def ok(self) -> bool:
        return not self.skipped and not self.mismatches


def _same(stored: float, new: float) -> bool:
    return (math.isnan(stored) and math.isnan(new)) or stored == new


def _rounding(stored: float, new: float) -> bool:
    return math.isfinite(stored) and math.isfinite(new) and abs(stored - new) <= ROUNDING * max(abs(stored), abs(new))


def _value(text: str) -> float:
    return float(text) if text != "" else math.nan


def _read_exact(path: Path) -> pd.DataFrame:
    """The stored rows as text: each number is parsed by :func:`float`, back to the very double that was written
    (pandas' own parser may be a unit in the last place off)."""
    try:
        return pd.read_csv(path, dtype=str, keep_default_na=False)
    except Exception as exc:  # pandas raises many types for a corrupt file
        raise HarnessError(f"cannot read {path}: {first_line(exc)}") from exc


def check_hash(job_dir: Path, digest: str, rows: pd.DataFrame, seeds: int, exact: bool = False) -> Check:
    """Fly the first ``seeds`` stored seeds of one config hash again and compare their metrics (``exact``: a
    difference of rounding is a difference too)."""
    check = Check(job_dir, digest)
    record = read_registry(job_dir, digest)
    if not record or "overrides" not in record:
        check.skipped = "no config record"
        return check
    try:
        raw = compose_config([str(o) for o in record["overrides"]])
        cfg = to_params(raw)
    except ConfigError as exc:
        check.skipped = f"its overrides no longer compose: {exc}"
        return check
    configure(torch_threads=1 if uses_torch(cfg) else None)  # as evaluate flies it
    now = config_hash(raw)
    if now != digest:
        check.skipped = f"its config or policy file changed since (it hashes to {now} now)"
        return check
    for seed in sorted(rows.seed.astype(int))[:seeds]:
        stored = rows[rows.seed.astype(int) == seed].iloc[0]
        try:
            new, _, _ = episode_row(cfg, seed, keep_trace=False)
        except UserError as exc:  # a plug-in that no longer builds, a policy gone: not checkable
            check.skipped = f"it no longer flies: {exc}"
            return check
        check.seeds.append(seed)
        for column in METRIC_COLUMNS:
            if column not in stored:
                continue
            a, b = _value(stored[column]), float(new[column])
            if _same(a, b):
                continue
            what = f"seed {seed} {column}: stored {a!r}, flown {b!r}"
            (check.rounded if _rounding(a, b) and not exact else check.mismatches).append(what)
    return check


def verify(folder: str | os.PathLike, seeds: int = 1, progress: Callable[[Check], None] | None = None,
           exact: bool = False) -> list[Check]:
    """Check every config hash under ``folder`` (its first ``seeds`` stored seeds; ``exact``: to the bit).

    Raises:
        HarnessError: no such folder, or no episodes in it.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise HarnessError(f"no results folder {folder}")
    paths = sorted(folder.rglob(EPISODE_FILE))
    checks = []
    for path in paths:
        rows = _read_exact(path)
        for digest in dict.fromkeys(rows.get("config_hash", pd.Series(dtype=str)).astype(str)):
            check = check_hash(path.parent, digest, rows[rows.config_hash.astype(str) == digest], seeds,
                               exact)
            checks.append(check)
            if progress:
                progress(check)
    if not checks:
        raise HarnessError(f"no episodes under {folder} (no non-empty {EPISODE_FILE})")
    return checks
