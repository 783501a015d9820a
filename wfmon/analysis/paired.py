"""Every configuration of a results folder against one chosen controller, paired by seed (``wfmon plot DIR
--against CONTROLLER``): for each metric the mean over the seeds both flew of (configuration minus that
controller), with its 95 % paired bootstrap interval, the way a reader compares their own controller with a
baseline. Unlike ``comparison.md`` (each configuration's own mean and interval) the fires cancel: every
controller meets the same fire and start on the same seed.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from wfmon.analysis.claims import map_error
from wfmon.stats import BOOTSTRAP_RESAMPLES, paired

METRICS = [("fire_cells_flown_over", "flown over", 0), ("fire_cells_observed", "observed", 0),
           ("map_error", "map error, PF map", 0), ("wind_error", "wind error", 3)]
"""(column, name, digits) of each metric compared: Fig. 3's, the map error the particle filter's map wherever one
ran (:func:`wfmon.analysis.claims.map_error`)."""


def _key_columns(episodes: pd.DataFrame) -> list[str]:
    from wfmon.analysis.results import identity_keys

    return [c for c in identity_keys(episodes) if c in episodes.columns and c != "seed"]


def _reference_for(row: pd.Series, references: pd.DataFrame) -> pd.DataFrame | None:
    """The reference controller's configuration to pair ``row``'s with: the same setting and penalty, else (a
    controller that flew one penalty only, such as random) its only one; None when neither exists."""
    same = references[(references.profile == row.profile) & np.isclose(references.error_rate, row.error_rate)]
    at_penalty = same[same.penalty == row.penalty]
    if len(at_penalty):
        return at_penalty
    return same if same.penalty.nunique() == 1 else None


def paired_rows(episodes: pd.DataFrame, against: str) -> pd.DataFrame:
    """One row per configuration (and metric) of ``episodes`` other than ``against``'s own: the paired
    difference to ``against`` at the same profile, error rate and penalty.

    Args:
        episodes: one set of figures' episodes (:func:`wfmon.analysis.results.gather`, superseded rows out).
        against: the ``controller`` every configuration is compared with.

    Returns:
        Columns: the configuration's keys, ``against``, ``against_penalty``, ``metric``, ``n`` (seeds both
        flew), ``difference``, ``ci_low``, ``ci_high`` (95 % bootstrap), ``p_bootstrap``.
    """
    keys = _key_columns(episodes)  # before the map error's column, which is no key
    data = episodes.assign(map_error=map_error(episodes))
    references = data[data.controller == against]
    rows = []
    for values, config in data[data.controller != against].groupby(keys, dropna=False, sort=True):
        first = config.iloc[0]
        reference = _reference_for(first, references)
        if reference is None:
            continue
        a = config.drop_duplicates("seed").set_index("seed")
        b = reference.drop_duplicates("seed").set_index("seed")
        common = a.index.intersection(b.index)
        for column, _, _ in METRICS:
            x, y = a.loc[common, column].to_numpy(float), b.loc[common, column].to_numpy(float)
            ok = np.isfinite(x) & np.isfinite(y)
            if not ok.any():
                continue
            estimate = paired(x[ok], y[ok])
            rows.append({**dict(zip(keys, values if isinstance(values, tuple) else (values,), strict=True)),
                         "against": against, "against_penalty": str(reference.penalty.iloc[0]), "metric": column,
                         "n": estimate.n, "difference": estimate.estimate, "ci_low": estimate.lo,
                         "ci_high": estimate.hi, "p_bootstrap": estimate.p_bootstrap})
    return pd.DataFrame(rows)


def paired_markdown(rows: pd.DataFrame, against: str, label) -> str:
    """:func:`paired_rows` as a markdown table, one line per configuration, a column per metric.

    Args:
        label: ``(controller, filter) -> name`` (the figures' series names).
    """
    lines = [f"Each configuration minus `{against}` at the same profile, error rate and penalty, on the seeds "
             f"both flew: the mean difference over those seeds [its 95 % paired bootstrap interval, "
             f"{BOOTSTRAP_RESAMPLES:,} resamples]; * where the interval excludes zero (one comparison alone, "
             "uncorrected). Fewer cells flown over and a lower map or wind error are better; more cells "
             "observed is better.", ""]
    if rows.empty:
        return "\n".join(lines + [f"No configuration shares a setting with `{against}`.", ""])
    lines += ["| method | penalty | error | against | n | " + " | ".join(name for _, name, _ in METRICS) + " |",
              "|---|---|---|---|---|" + "---|" * len(METRICS)]
    keys = [c for c in rows.columns if c not in ("against", "against_penalty", "metric", "n", "difference",
                                                 "ci_low", "ci_high", "p_bootstrap")]
    for _, config in rows.groupby(keys, dropna=False, sort=False):
        first = config.iloc[0]
        cells = []
        for column, _, digits in METRICS:
            hit = config[config.metric == column]
            if hit.empty:
                cells.append("")
                continue
            r = hit.iloc[0]
            star = "*" if r.ci_low > 0 or r.ci_high < 0 else ""
            cells.append(f"{r.difference:+.{digits}f} [{r.ci_low:+.{digits}f}, {r.ci_high:+.{digits}f}]{star}")
        lines.append(f"| {label(first.controller, first['filter'])} | {first.penalty} | {first.error_rate:.0%} | "
                     f"{against} {first.against_penalty} | {int(config.n.max())} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
