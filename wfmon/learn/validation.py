"""Choosing a training run's snapshot on validation seeds, by a rule fixed in advance.

A DQN's return keeps swinging after epsilon has reached its floor, so the last
network is not reliably the best one. Every ``train.validate_every`` samples
(a multiple of ``train.checkpoint_every``, whose checkpoints leave the
snapshots) and at the end, the run's snapshot flies the validation seeds
``train.validation_first_seed`` .. ``+ train.validation_seeds - 1`` (100-119
by default), greedily, with the run's own filter and penalty and no passive
filter, at the camera's error rate or at each of ``train.validation_error_rates``
(``train=wfmon``: 10 % and 35 %). The rule, the same for every run and fixed
before any test seed was flown:

    the snapshot with the highest mean validation return (the training
    objective: the reward with the run's own penalty), over every validation
    seed at every error rate, is the policy; a tie goes to the earlier snapshot.

The test seeds of the sweeps are 0-99 (``first_seed=0``, ``seeds`` up to 100)
and the training episodes' seeds start at 1,000,000, so the three sets are
disjoint. Every flown seed is one row of ``<run_dir>/validation.csv``, written
atomically after each snapshot: rerunning the same training resumes the
validation where a kill left it.

This module knows nothing of configs: :func:`wfmon.app.train.validate_snapshots` hands it
the snapshots and a function that flies one seed.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from wfmon.files import write_csv
from wfmon.stats import t_critical

COLUMNS = ["samples", "seed", "error_rate", "return_mean", "fire_cells_observed", "fire_cells_flown_over",
           "belief_map_error"]
METRICS = COLUMNS[3:]
RULE = "highest mean validation return; ties to the earlier snapshot"
COMPANIONS = ("curve.csv", "curve.png", "validation.csv", "validation_table.csv", "validation.png")
"""The files beside a policy ``<name>.pt`` that go where it goes: ``<name>.curve.csv`` ..."""


@dataclass(frozen=True)
class Selection:
    samples: int  # the chosen snapshot's sample count
    path: Path  # its policy file
    table: pd.DataFrame  # per snapshot: samples, return mean and 95 % CI half-width, observed, flown over
    rows: pd.DataFrame  # the episodes the table summarises (this run's snapshots, seeds and error rates)


def schedule(total: int, every: int) -> list[int]:
    """The sample counts whose snapshots are validated: every ``every`` samples, and the run's end."""
    points = list(range(every, total, every))
    return points + [total] if not points or points[-1] != total else points


def per_seed(rows: pd.DataFrame) -> pd.DataFrame:
    """Each (snapshot, seed)'s metrics averaged over the error rates it flew at (the rule's objective; one rate:
    the rows as they are)."""
    return rows.groupby(["samples", "seed"], as_index=False)[[m for m in METRICS if m in rows]].mean()


def summarise(rows: pd.DataFrame) -> pd.DataFrame:
    """Per snapshot: the mean return with its 95 % CI half-width (t) over the seeds (each seed's return averaged
    over its error rates first: one seed's rates are not independent samples), observed and flown-over cells."""
    g = per_seed(rows).groupby("samples")
    table = g[METRICS].mean()
    n = g.size()
    table["seeds"] = n
    table["return_ci95"] = (t_critical(n.to_numpy()) * g["return_mean"].std(ddof=1) / np.sqrt(n)).fillna(0.0)
    return table.reset_index()


def choose(table: pd.DataFrame) -> int:
    """The rule: the highest mean return, the earlier snapshot on a tie."""
    best = table["return_mean"].max()
    return int(table.loc[table["return_mean"] == best, "samples"].min())


def select_snapshot(snapshots: dict[int, Path], episode: Callable[[Path, int, float], dict], seeds: Iterable[int],
                    error_rates: list[float], out_csv: Path, progress: Callable[[int], None] | None = None,
                    camera_rate: float | None = None) -> Selection:
    """Fly every snapshot on every validation seed at every error rate (resuming ``out_csv``), then apply the rule.

    Args:
        snapshots: sample count -> policy file, the snapshots of :func:`schedule`.
        episode: flies one policy file on one seed at one image error rate; returns at least the metrics of
            :data:`METRICS`.
        seeds: the validation seeds.
        error_rates: the image error rates each seed flies at.
        out_csv: the run's ``validation.csv``; its rows for other seeds, rates or snapshots are kept.
        progress: called with 1 after each flown seed.
        camera_rate: the camera's error rate, which the rows of a ``validation.csv`` written before its
            ``error_rate`` column existed were flown at (None: ``error_rates[0]``).

    Raises:
        FileNotFoundError: a snapshot's policy file is missing (naming it).
    """
    seeds = list(seeds)
    rows = pd.read_csv(out_csv) if out_csv.exists() else pd.DataFrame(columns=COLUMNS)
    if "error_rate" not in rows:
        rows.insert(2, "error_rate", error_rates[0] if camera_rate is None else camera_rate)
    done = set(zip(rows["samples"].astype(int), rows["seed"].astype(int), rows["error_rate"].astype(float),
                   strict=True))
    for samples, path in sorted(snapshots.items()):
        todo = [(s, e) for e in error_rates for s in seeds if (samples, s, float(e)) not in done]
        if not todo:
            continue
        if not path.is_file():
            raise FileNotFoundError(2, "snapshot missing; rerun the training to write it", str(path))
        new = []
        for seed, rate in todo:
            metrics = episode(path, seed, rate)
            new.append({"samples": samples, "seed": seed, "error_rate": rate, **{k: metrics[k] for k in METRICS}})
            if progress:
                progress(1)
        rows = pd.concat([rows, pd.DataFrame(new, columns=COLUMNS)], ignore_index=True) if len(rows) else \
            pd.DataFrame(new, columns=COLUMNS)
        write_csv(rows.sort_values(["samples", "error_rate", "seed"]), out_csv)
    mine = rows[rows["samples"].isin(list(snapshots)) & rows["seed"].isin(seeds)
                & rows["error_rate"].astype(float).isin([float(e) for e in error_rates])]
    table = summarise(mine)
    chosen = choose(table)
    return Selection(chosen, snapshots[chosen], table, mine)


def promote(policies: list[Path], out: Path) -> tuple[Path, float]:
    """Copy the policy with the highest validation return among training seeds of one run to ``out``.

    Each policy must be a ``train.validate_every`` run's, with its ``<name>.validation_table.csv`` beside
    it; the rule is the snapshot rule's, over seeds and snapshots together. The curve and validation
    files travel with it (``<out stem>.curve.csv`` ...).

    Returns:
        The chosen policy and its chosen snapshot's mean validation return.

    Raises:
        ValueError: a policy without its validation table, or tables of different validation seeds (naming it).
    """
    import shutil

    from wfmon.files import atomic_write

    scores, seeds = [], None
    for policy in policies:
        table_path = policy.with_name(f"{policy.stem}.validation_table.csv")
        if not table_path.is_file():
            raise ValueError(f"{policy} has no {table_path.name} beside it: train it with train=paper "
                             "(train.validate_every)")
        chosen = pd.read_csv(table_path).query("chosen")
        if len(chosen) != 1:
            raise ValueError(f"{table_path} does not mark exactly one chosen snapshot")
        mine = tuple(sorted(chosen_rows(policy).index.astype(int)))
        if seeds is not None and mine != seeds:
            raise ValueError(f"{policy} was validated on other seeds than {policies[0]}")
        seeds = mine
        scores.append((float(chosen["return_mean"].iloc[0]), policy))
    best_score = max(score for score, _ in scores)
    best = next(policy for score, policy in scores if score == best_score)  # ties: the first given
    for suffix in (".pt", *(f".{c}" for c in COMPANIONS)):
        src = best.with_name(best.stem + suffix)
        if src.exists():
            with atomic_write(out.with_name(out.stem + suffix), "wb") as handle, open(src, "rb") as source:
                shutil.copyfileobj(source, handle)
    return best, best_score


def chosen_rows(policy: Path) -> pd.DataFrame:
    """A validated policy's per-seed validation rows at its chosen snapshot (averaged over its error rates),
    indexed by seed."""
    table = pd.read_csv(policy.with_name(f"{policy.stem}.validation_table.csv"))
    chosen = int(table.loc[table["chosen"], "samples"].iloc[0])
    rows = pd.read_csv(policy.with_name(f"{policy.stem}.validation.csv"))
    return per_seed(rows[rows["samples"] == chosen]).set_index("seed")


def validation_tables(policies: dict[str, Path]) -> dict[str, pd.DataFrame]:
    """Each validated policy's per-snapshot table (``<stem>.validation_table.csv``)."""
    return {label: pd.read_csv(p.with_name(f"{p.stem}.validation_table.csv")) for label, p in policies.items()}


def late_returns(policy: Path, late_from: int) -> pd.Series:
    """A validated policy's per-seed validation return averaged over its snapshots at ``late_from`` or later
    (and over its error rates).

    Free of the choice of one snapshot: a run whose return swings from snapshot to snapshot scores its
    average, not its best. Indexed by seed.
    """
    rows = pd.read_csv(policy.with_name(f"{policy.stem}.validation.csv"))
    late = rows[rows["samples"] >= late_from]
    if late.empty:
        raise ValueError(f"{policy.stem}.validation.csv has no snapshot at or after {late_from} samples")
    return per_seed(late).groupby("seed")["return_mean"].mean()


def _paired_on_seeds(mine: pd.Series, base: pd.Series):
    """``paired`` over the seeds both per-seed series have a finite value for (a map error is NaN without a
    belief map)."""
    from wfmon.stats import paired

    common = mine.index.intersection(base.index)
    ok = np.isfinite(mine.loc[common].to_numpy(float)) & np.isfinite(base.loc[common].to_numpy(float))
    return paired(mine.loc[common][ok], base.loc[common][ok])


def ablation_table(policies: dict[str, Path], reference: str, late_from: int | None = None) -> pd.DataFrame:
    """Each validated policy's chosen snapshot against ``reference``'s, paired on the validation seeds.

    Returns one row per policy: its chosen snapshot, mean return, observed and flown-over cells, and the
    paired difference in return to the reference with its 95 % bootstrap interval and Wilcoxon p (and in
    observed cells and map error, with their intervals). With
    ``late_from`` (for example the sample at which epsilon reaches its floor), also each seed's return
    averaged over the snapshots from there on (``late_return``), paired the same way (``late_vs_reference``,
    ``late_lo``, ``late_hi``, ``late_p``): the chosen snapshot is the best of several on these same seeds,
    the average is not chosen at all.
    """
    reference_rows = chosen_rows(policies[reference])
    base = reference_rows["return_mean"]
    late_base = late_returns(policies[reference], late_from) if late_from is not None else None
    out = []
    for label, policy in policies.items():
        rows = chosen_rows(policy)
        d = _paired_on_seeds(rows["return_mean"], base)
        row = {"run": label, "snapshot": int(rows["samples"].iloc[0]), "seeds": len(rows),
               "return": rows["return_mean"].mean(), "observed": rows["fire_cells_observed"].mean(),
               "flown_over": rows["fire_cells_flown_over"].mean(),
               "return_vs_reference": d.estimate, "lo": d.lo, "hi": d.hi, "p": d.p}
        for column, name in (("fire_cells_observed", "observed"), ("belief_map_error", "map_error")):
            if column in rows and column in reference_rows:
                d = _paired_on_seeds(rows[column], reference_rows[column])
                row.update({f"{name}_vs_reference": d.estimate, f"{name}_lo": d.lo, f"{name}_hi": d.hi})
        if late_base is not None:
            late = late_returns(policy, late_from)
            d = _paired_on_seeds(late, late_base)
            row.update(late_return=late.mean(), late_vs_reference=d.estimate,
                       late_lo=d.lo, late_hi=d.hi, late_p=d.p)
        out.append(row)
    return pd.DataFrame(out)
