"""A results folder read back: every job's episodes gathered into one tidy frame, summarised, exported.

A folder holds one ``episodes.csv`` per job (:mod:`wfmon.store.episodes`), each with the job's swept keys as
columns. :func:`gather` concatenates them, fills the swept columns a job did not set from its config record,
and marks the rows of a configuration that a newer config hash replaced (``superseded``).
"""

from __future__ import annotations

import collections
import logging
import os
from pathlib import Path

import numpy as np
import pandas as pd

from wfmon.errors import HarnessError, first_line
from wfmon.files import write_csv
from wfmon.jobs.identity import folder_overrides, is_column_key
from wfmon.stats import t_critical
from wfmon.store.episodes import (
    COLUMNS,
    CONFIG_COLUMNS,
    EPISODE_FILE,
    METRIC_COLUMNS,
    is_missing,
    lookup,
    read_episodes,
    read_registry,
)

log = logging.getLogger(__name__)


def gather(folder: str | os.PathLike) -> pd.DataFrame:
    """Every episodes CSV under ``folder``, concatenated, each (config hash, seed) once, tidy.

    Every swept key of any job is a column; a row without it (a job that did not override it) takes the value
    its config hash evaluated (``configs/<hash>.yaml``). The column ``superseded`` marks the rows of a config
    hash that a newer hash of the same configuration replaced (a retrained policy, a changed default).

    Raises:
        HarnessError: the folder is missing or unreadable, holds no episodes, or a CSV has a bad row.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise HarnessError(f"no results folder {folder}")
    try:
        paths = sorted(folder.rglob(EPISODE_FILE))
    except OSError as exc:
        raise HarnessError(f"cannot read {folder}: {exc.strerror or first_line(exc)}") from exc
    frames = []
    for path in paths:
        frame = read_episodes(path)
        if len(frame):
            frames.append(frame.assign(_dir=str(path.parent)))
    if not frames:
        raise HarnessError(f"no episodes under {folder} (no non-empty {EPISODE_FILE})")
    episodes = pd.concat(frames, ignore_index=True)
    if "policy" in episodes:
        episodes["policy"] = [("" if is_missing(p) else str(p)) for p in episodes["policy"]]
    _add_folder_columns(episodes)
    _fill_swept(episodes)
    # the same configuration and seed flown in two sweeps (Fig. 3's DQN rows are Fig. 6's 10 % rows) count once
    episodes = episodes.drop_duplicates(["config_hash", "seed"], ignore_index=True)
    episodes["superseded"] = _superseded(episodes)
    return episodes


def swept_keys(episodes: pd.DataFrame) -> list[str]:
    """The override columns of a gathered frame (not the fixed ones)."""
    fixed = set(COLUMNS) | {"superseded", "_dir", "n"}
    return [c for c in episodes.columns if c not in fixed and not is_statistic(c)]


def identity_keys(episodes: pd.DataFrame) -> list[str]:
    """The columns that tell one configuration from another."""
    return [*CONFIG_COLUMNS, *swept_keys(episodes), "policy"]


def _add_folder_columns(episodes: pd.DataFrame) -> None:
    """Give each key a job folder's name overrides a column when no row stored it (rows written before such a
    key had a column of its own, e.g. ``ekf@reward_ekf``); :func:`_fill_swept` then fills it from the name."""
    keys = {k for d in episodes["_dir"].unique() for k in folder_overrides(Path(d))}
    for key in sorted(k for k in keys - set(episodes.columns) if is_column_key(k)):
        episodes[key] = None


def _fill_swept(episodes: pd.DataFrame) -> None:
    """Fill the swept columns a row lacks from its config hash's record, else from its job folder's name.

    Rows written before the records existed have neither the record nor, for some, the column; a sweep job's
    folder is named by its overrides, so that name says what every row in it flew.
    """
    for key in swept_keys(episodes):
        missing = episodes[key].map(is_missing)
        for (folder, digest), idx in episodes[missing].groupby(["_dir", "config_hash"]).groups.items():
            record = read_registry(Path(folder), digest)
            value = lookup(record, key) if record else None
            if value is None:
                value = folder_overrides(Path(folder)).get(key)
            if value is not None:
                episodes.loc[idx, key] = value


def _created(episodes: pd.DataFrame) -> dict[str, str]:
    """When each config hash first wrote (its earliest record; "" without one), for telling the newest."""
    out: dict[str, str] = {}
    for (folder, digest), _ in episodes.groupby(["_dir", "config_hash"]):
        created = str((read_registry(Path(folder), digest) or {}).get("created", ""))
        out[digest] = min(out[digest], created) if out.get(digest) else created
    return out


def _superseded(episodes: pd.DataFrame) -> pd.Series:
    """Rows of a config hash whose configuration has a newer hash (by first-written time, then file order).

    A configuration is its identity columns (:func:`identity_keys`); within one sweep job's folder it is also so
    when only the policy file differs: the folder is named by the job's overrides, so a policy it does not name
    is the one those overrides resolved to, and a newer one (a profile's own policies) replaces it. A folder not
    named by overrides (``evaluate.dir`` given), or one naming ``controller.policy``, keeps each policy's rows.
    """
    keys = identity_keys(episodes)
    created = _created(episodes)
    order = {h: i for i, h in enumerate(dict.fromkeys(episodes.config_hash))}
    out = pd.Series(False, index=episodes.index)
    overrides = {d: folder_overrides(Path(d)) for d in episodes["_dir"].unique()}
    named = {d: bool(o) and "controller.policy" not in o for d, o in overrides.items()}
    jobs = episodes[episodes["_dir"].map(named)]
    same_job = [k for k in keys if k != "policy"] + ["_dir"]
    groups = [rows for frame, key in ((episodes, keys), (jobs, same_job))
              for _, rows in frame.groupby(key, dropna=False, sort=False)]
    seen: set[frozenset] = set()
    notes: list[tuple[str, str]] = []
    for rows in groups:
        hashes = list(dict.fromkeys(rows.config_hash))
        if len(hashes) < 2 or frozenset(hashes) in seen:
            continue
        seen.add(frozenset(hashes))
        current = max(hashes, key=lambda h: (created.get(h, ""), order[h]))
        out[rows.index[rows.config_hash != current]] = True
        left = ", ".join(f"{h} ({(rows.config_hash == h).sum()} episodes)" for h in hashes if h != current)
        label = "/".join(str(v) for v in rows.iloc[0][keys[:3]])
        notes.append((label, f"{label}: rows of {len(hashes)} config hashes; using the newest, {current} "
                             f"({(rows.config_hash == current).sum()} episodes), not the superseded {left}"))
    if len(notes) == 1:
        log.warning(notes[0][1])
    elif notes:  # one line for them all (the export's `superseded` column marks each row)
        for _, note in notes:
            log.debug(note)
        counts = collections.Counter(label for label, _ in notes)  # one label per method and penalty, counted
        named = ", ".join(label if n == 1 else f"{label} x{n}" for label, n in counts.items())
        log.warning(f"{len(notes)} configurations have rows of an older config hash, {int(out.sum())} episodes "
                    f"left out for the newest: {named} (the export's `superseded` column marks "
                    f"each)")
    return out


STATISTICS = ("mean", "std", "ci95")
"""A summary's statistics over a configuration's episodes, each a column ``<statistic>_<metric>``: the mean, the
standard deviation and the half-width of the 95 % t interval of the mean (``mean_fire_cells_observed``;
``mean_belief_map_error_mean`` is the mean over episodes of each episode's time-mean map error)."""


def is_statistic(column: str) -> bool:
    """Whether ``column`` is one of a summary's statistic columns (``mean_fire_cells_observed``, ...), not a
    configuration key (those with a dot are a group's: ``fire.wind_max``)."""
    statistic, _, metric = column.partition("_")
    return statistic in STATISTICS and bool(metric) and "." not in metric


def summarise(episodes: pd.DataFrame) -> pd.DataFrame:
    """The :data:`STATISTICS` of each metric, per configuration and config hash: ``n`` and ``mean_<metric>``,
    ``std_<metric>``, ``ci95_<metric>``.

    Groups by every configuration column (swept keys included) and the config hash, so two configurations, or
    two hashes of one, are never merged; ``superseded`` (when the frame has it) is kept per group.
    """
    keys = [c for c in [*identity_keys(episodes), "config_hash"] if c in episodes.columns]
    if "superseded" in episodes.columns:
        keys.append("superseded")
    metrics = [c for c in METRIC_COLUMNS if c in episodes.columns]
    grouped = episodes.groupby(keys, dropna=False, sort=True)
    out = grouped.size().rename("n").reset_index()
    for m in metrics:
        stats = grouped[m].agg(["mean", "std", "count"]).reset_index(drop=True)
        out[f"mean_{m}"] = stats["mean"].to_numpy()
        out[f"std_{m}"] = stats["std"].to_numpy()
        out[f"ci95_{m}"] = t_critical(stats["count"].to_numpy()) * stats["std"].to_numpy() / np.sqrt(
            stats["count"].to_numpy())
    return out


def summarise_long(episodes: pd.DataFrame) -> pd.DataFrame:
    """:func:`summarise` in long ("tidy") form: one row per (configuration, config hash, metric) with ``mean``,
    ``std``, the 95 % t interval ``ci_low`` .. ``ci_high`` and ``n`` (seaborn's and pandas' habit)."""
    wide = summarise(episodes)
    keys = [c for c in wide.columns if c != "n" and not is_statistic(c)]
    metrics = [c for c in METRIC_COLUMNS if f"mean_{c}" in wide.columns]
    parts = []
    for m in metrics:
        part = wide[keys].copy()
        part["metric"] = m
        part["mean"], part["std"] = wide[f"mean_{m}"], wide[f"std_{m}"]
        part["ci_low"], part["ci_high"] = wide[f"mean_{m}"] - wide[f"ci95_{m}"], wide[f"mean_{m}"] + wide[f"ci95_{m}"]
        part["n"] = wide["n"]
        parts.append(part)
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(columns=[*keys, "metric", "mean", "std",
                                                                                   "ci_low", "ci_high", "n"])


def export(folder: str | os.PathLike, out: str | os.PathLike, long: bool = False) -> tuple[Path, list[Path], int]:
    """Write every episode under ``folder`` to ``out`` and the per-configuration summary beside it
    (``long``: also ``<out>_summary_long.csv``, :func:`summarise_long`)."""
    episodes = gather(folder).drop(columns="_dir")
    out = Path(out)
    suffix = out.suffix or ".csv"
    write_csv(episodes, out)
    written = [write_csv(summarise(episodes), out.with_name(f"{out.stem}_summary{suffix}"))]
    if long:
        written.append(write_csv(summarise_long(episodes), out.with_name(f"{out.stem}_summary_long{suffix}")))
    return out, written, len(episodes)
