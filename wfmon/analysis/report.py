"""``wfmon plot``: a results folder's figures and reports, from its gathered episodes.

It reads the folder (:mod:`wfmon.analysis.results`), checks the paper's claims (:mod:`wfmon.analysis.claims`),
tabulates our points beside the paper's (:mod:`wfmon.analysis.paper`) and hands the frames to the plotting
functions of :mod:`wfmon.analysis.figures`, which draw and write and know nothing of folders.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
from pathlib import Path

import numpy as np
import pandas as pd

from wfmon.analysis.claims import (
    ablation_claims,
    check_claims,
    claims_markdown,
    like_for_like,
    ours_claims,
    scaling_dominance,
    scaling_markdown,
    seed_sets,
)
from wfmon.analysis.fidelity import fidelity_markdown, fidelity_points, geometric_factors
from wfmon.analysis.figures import (
    METHODS,
    SCALING_KEYS,
    fig3_methods,
    method_label,
    paper_mismatch,
    paper_series,
    plot_belief_maps,
    plot_fidelity,
    plot_fig3,
    plot_fig6,
    plot_scaling,
    plot_trajectories,
)
from wfmon.analysis.methods import (
    METHOD_TESTS,
    MethodAnalysis,
    analyse,
    method_markdown,
    method_summary,
    network_rows,
    pair_rows,
    verdict_row,
)
from wfmon.analysis.paired import paired_markdown, paired_rows
from wfmon.analysis.paper import comparison_table, fig6_table, paper_episodes, profile_table
from wfmon.analysis.plan import PLAN_FILE, load_plan
from wfmon.analysis.results import gather, identity_keys, summarise
from wfmon.errors import UserError, first_line
from wfmon.files import atomic_write, write_csv
from wfmon.sim.camera import PAPER_ERROR_RATE
from wfmon.stats import TESTS

log = logging.getLogger(__name__)


class TraceMissing(Exception):
    """A job's kept seed (trace CSV or final maps) is missing or unreadable; its figure is skipped."""


def _seed_run(folder: Path):
    """A job's kept seed: its trace CSV's path, the trace and the final maps (``maps_seed<N>.npz``).

    Raises:
        TraceMissing: naming the file that is missing or cannot be read.
    """
    traces = sorted(folder.glob("trace_seed*.csv"))
    if not traces:
        raise TraceMissing(f"no trace_seed*.csv in {folder}")
    trace_path = traces[0]
    maps_path = folder / trace_path.name.replace("trace_", "maps_").replace(".csv", ".npz")
    try:
        trace = pd.read_csv(trace_path)
        if trace.empty or not {"aircraft", "x_m", "y_m"} <= set(trace.columns):
            raise ValueError("lacks the columns aircraft, x_m, y_m")
    except Exception as exc:  # pandas raises many types for a corrupt file
        raise TraceMissing(f"cannot read {trace_path}: {first_line(exc)}") from None
    if not maps_path.is_file():
        raise TraceMissing(f"cannot read {maps_path}: no such file")
    try:
        with np.load(maps_path) as archive:
            maps = {k: archive[k] for k in archive.files}
        if "burning" not in maps or "ever_burned" not in maps:
            raise ValueError("lacks the maps burning, ever_burned")
    except Exception as exc:  # numpy and zipfile raise many types for a corrupt file
        raise TraceMissing(f"cannot read {maps_path}: {first_line(exc)}") from None
    return trace_path, trace, maps


FIGURE_KEYS = ("controller", "filter", "penalty", "over_fire", "error_rate")
"""What the paper's figures show within one figure: a curve per method, a point per penalty, Fig. 6's error rates."""


def figure_groups(summary) -> tuple[list[str], list]:
    """Split the current configurations into the sets one set of figures can show.

    Every column beside :data:`FIGURE_KEYS` that varies (the profile, a swept key such as ``fire.wind_max``, a
    policy file given by hand) gets one set of figures per value, so no configuration is merged into
    another's point or left out.

    Returns:
        The columns split on, and ``(values, rows)`` per set.
    """
    candidates = [c for c in identity_keys(summary) if c not in FIGURE_KEYS]
    keys = [c for c in candidates if c != "policy" and summary[c].astype(str).nunique(dropna=False) > 1]
    if "profile" not in keys:
        keys.insert(0, "profile")
    groups = [(values, rows) for values, rows in summary.groupby(keys, dropna=False, sort=True)]
    if any(rows.duplicated(list(FIGURE_KEYS)).any() for _, rows in groups):  # the same point with two policies
        keys.append("policy")
        groups = [(values, rows) for values, rows in summary.groupby(keys, dropna=False, sort=True)]
    return keys, groups


MAX_SUFFIX = 120
"""The longest figure-file suffix (``fig3_extended`` + suffix + ``.png`` and a temporary file's ending fit
in a file name's 255 bytes); a longer one is cut and ends in a hash of the whole."""


def _group_names(keys: list[str], values, plain: bool) -> tuple[str, str, str]:
    """A set of figures' file suffix, markdown heading and figure-title note.

    ``plain``: the folder holds one set of figures, named as before any split (``fig3.png``).
    """
    values = values if isinstance(values, tuple) else (values,)
    swept = [f"{k}={_short(v)}" for k, v in zip(keys[1:], values[1:])]
    heading = ", ".join([f"Profile `{values[0]}`", *swept])
    if plain:
        return "", heading, ""
    suffix = "_" + "_".join("".join(ch if ch.isalnum() or ch in "=._-" else "-" for ch in p)
                            for p in [str(values[0]), *swept])
    if len(suffix) > MAX_SUFFIX:  # a file name has at most 255 bytes: the start, and a hash of the whole
        suffix = f"{suffix[:MAX_SUFFIX - 9]}-{hashlib.sha256(suffix.encode()).hexdigest()[:8]}"
    return suffix, heading, " (" + ", ".join([f"profile {values[0]}", *swept]) + ")"


def _short(value) -> str:
    return Path(value).stem if isinstance(value, str) and value.endswith(".pt") else str(value)


def plot_results(folder: str | os.PathLike, show_progress: bool = False, against: str | None = None) -> list[Path]:
    """Every figure the episodes under ``folder`` allow, into ``folder/figures/``, with ``comparison.md``
    (our Fig. 3 points beside the paper's), ``claims.md`` and ``claims.csv`` (the paper's claims checked, per set
    of figures), ``fidelity.md``, ``fidelity.csv`` and ``fidelity_factors.csv`` (how far each point the paper drew
    is from ours, :mod:`wfmon.analysis.fidelity`; for sets at the paper's settings) and, when the folder holds
    both, ``profiles.md`` (each configuration under the default and the reference profile); with ``against``,
    ``paired.md`` and ``paired.csv``: every configuration minus that controller, paired by seed
    (:mod:`wfmon.analysis.paired`).

    Fig. 3 (``fig3<suffix>``) draws every controller the folder holds, except in a folder with an analysis plan
    (``plan.yaml``: the paper's own, ``results/paper``), whose headline keeps the paper's five series and draws
    the rest in ``fig3_extended<suffix>``.

    Superseded config hashes (:func:`wfmon.analysis.results.gather`) are left out, with a warning naming them. A set of
    figures is drawn per value of every varied key the figures cannot show (:func:`figure_groups`). A missing or
    unreadable trace or map file skips the figure that needs it, with a warning. ``show_progress``: a bar over
    the sets of figures, naming the step it is at (the claims of a 100-seed set take most of a minute).

    Raises:
        HarnessError: no episodes, or a CSV with a bad row.
        UserError: ``against`` names a controller the folder has no episodes of.
    """
    from tqdm import tqdm

    folder = Path(folder)
    gathered = gather(folder)
    episodes = gathered[~gathered.superseded]
    if against is not None and not (episodes.controller == against).any():
        raise UserError(f"--against {against}: {folder} has no episodes of controller {against} (it has "
                        f"{', '.join(sorted(set(episodes.controller)))})")
    plan = load_plan(folder / PLAN_FILE) if (folder / PLAN_FILE).is_file() else None
    everything, judged = episodes, set()
    if plan is not None:  # the plan's networks are judged as methods; every other figure shows one network a point
        nets = network_rows(episodes, plan)
        judged = set(episodes.profile[nets]) & set(plan.profiles)  # the profiles whose Fig. 3 is the methods'
        held_back = episodes.seed.isin(list(plan.confirmation_seeds))  # the methods' confirmation alone reads them
        episodes = episodes[~nets & ~held_back]
    summary = summarise(episodes.drop(columns="_dir"))
    out = folder / "figures"
    keys, groups = figure_groups(summary)
    plain = len(groups) == 1 and keys == ["profile"]
    if len(keys) > 1:
        log.warning(f"{folder}: the figures cannot show {', '.join(keys[1:])} in one plot: a set of figures per value "
                    f"({len(groups)} sets)")
    written: list[Path] = []
    tables, claims, claim_rows, fidelity, pairs = [], [], [], [], []
    paper = check_claims(paper_episodes(), "paper")  # the same tests on the paper's own points, beside ours
    with tqdm(total=len(groups) + 1, desc=f"plot {folder}", unit="set", disable=not show_progress) as bar:
        for values, data in groups:
            suffix, heading, _ = _group_names(keys, values, plain)
            step = heading.replace("`", "") or "figures"
            bar.set_postfix_str(f"{step}: Fig. 3, Fig. 6, fidelity")
            at_paper_rate = data[np.isclose(data.error_rate, PAPER_ERROR_RATE)]
            if len(at_paper_rate):
                drawn = len(paper_series(at_paper_rate))  # points of the paper's series
                by_plan = bool(drawn) and str(values[0] if isinstance(values, tuple) else values) in judged
                paper_only = plan is not None and bool(drawn)  # the paper's folder: its headline is the paper's
                if not by_plan:  # with a plan, fig3<suffix> is the methods' figure (below)
                    written += plot_fig3(data, out / f"fig3{suffix}", extended=not paper_only)
                if by_plan or (paper_only and drawn < len(at_paper_rate)):  # and a figure of every series
                    written += plot_fig3(data, out / f"fig3_extended{suffix}", extended=True)
            else:
                log.warning(f"{folder}{heading and f' ({heading})'}: no configuration at the paper's "
                            f"{PAPER_ERROR_RATE:.0%} observation error, so no Fig. 3")
            table = comparison_table(data, fig3_methods(at_paper_rate), paper_mismatch(at_paper_rate))
            if data[data.controller == "dqn"].error_rate.nunique() > 1:
                written += plot_fig6(data, out / f"fig6{suffix}")
                table += f"\nFig. 6:\n\n{fig6_table(data)}"
            tables.append((heading, table))
            points = fidelity_points(data) if not paper_mismatch(data) else None
            if points is not None and len(points):
                fidelity.append((heading, points))
                written += plot_fidelity(points, out / f"fidelity{suffix}", heading.replace("`", ""))
            bar.set_postfix_str(f"{step}: claims")
            mine = episodes[episodes.config_hash.isin(data.config_hash)]
            if against is not None:
                pairs.append((heading, paired_rows(mine.drop(columns="_dir"), against)))
            sections, rows = _claims(mine, data.profile.iloc[0], heading, paper)
            claims += sections
            claim_rows += rows
            bar.update(1)
        bar.set_postfix_str("reports, scaling, seed runs")
        for key in SCALING_KEYS:  # a figure across the values of a swept number, beside the per-value sets
            if key in summary and summary[key].nunique() > 1:
                points = _scaling_points(summary, folder)
                if points[key].nunique() > 1:
                    written += plot_scaling(points, key, out / key.replace(".", "_"))
                written += _write_scaling(out, episodes, key)
        if plan is not None:
            bar.set_postfix_str("the plan's methods")
            analysis = analyse(everything, plan)
            commit = plan.commit()
            claims.insert(0, method_markdown(analysis, commit) + "\n# Single networks (one trained network a point: "
                                                                "the promoted policy; not a verdict on the method)\n\n")
            claim_rows = [{**row, "unit": "one network"} for row in claim_rows]
            claim_rows += [verdict_row(v, plan, commit) for v in analysis.verdicts]
            written += _write_methods(out, analysis)
        written += _write_reports(out, tables, claims, summary if keys == ["profile"] else None)
        if claim_rows:
            counts = ["of", "on_means", *[f"significant_{t}" for t in TESTS], "uncorrected_bootstrap",
                      *[f"significant_{t}" for t in METHOD_TESTS], "every_network"]
            frame = pd.DataFrame(claim_rows)
            written.append(write_csv(frame.astype({c: "Int64" for c in counts if c in frame}), out / "claims.csv"))
        if fidelity:
            written += _write_fidelity(out, fidelity)
        if against is not None:
            written += _write_paired(out, pairs, against)
        written += _plot_seed_runs(episodes, keys, plain, out)
        written.append(_write_manifest(out, gathered, written))
        bar.update(1)
    return written


MANIFEST = "plotted.json"
"""What a figures folder was drawn from and by: its episodes' digest and the drawing code's (a docs test checks
that each figure the docs cite is what ``wfmon plot`` draws today)."""


def episodes_digest(episodes: pd.DataFrame) -> str:
    """A digest of which episodes a folder holds: its distinct (config hash, seed) pairs."""
    pairs = sorted({f"{h},{int(s)}" for h, s in zip(episodes.config_hash, episodes.seed, strict=True)})
    return hashlib.sha256("\n".join(pairs).encode()).hexdigest()[:16]


def drawing_code_digest() -> str:
    """A digest of the code that turns episodes into figures and tables (``wfmon/analysis`` and
    ``wfmon/stats.py``): a change to it may change what a figure shows."""
    here = Path(__file__).resolve().parent
    sources = sorted(here.glob("*.py")) + [here.parent / "stats.py"]
    digest = hashlib.sha256()
    for path in sources:
        digest.update(path.name.encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()[:16]


def _write_manifest(out: Path, episodes: pd.DataFrame, written: list[Path]) -> Path:
    manifest = {"episodes": int(len(episodes)), "episodes_digest": episodes_digest(episodes),
                "drawn_by": drawing_code_digest(), "files": sorted(p.name for p in written)}
    with atomic_write(out / MANIFEST) as handle:
        handle.write(json.dumps(manifest, indent=1) + "\n")
    return out / MANIFEST


def _write_methods(out: Path, analysis: MethodAnalysis) -> list[Path]:
    """The plan's tables and figures: ``method_pairs.csv`` (every method point against every baseline pair),
    ``method_points.csv`` (each point's mean and IQM over networks), and per profile ``fig3_<profile>`` (the
    paper's series, each network faint beside its method's mean) and ``forest_<profile>`` (the paired
    differences the verdicts rest on), each with its caption as ``.txt``."""
    from wfmon.analysis.method_figures import plot_forest, plot_method_fig3

    pairs = [row for v in analysis.verdicts for row in pair_rows(v)]
    written = [write_csv(pd.DataFrame(pairs), out / "method_pairs.csv"),
               write_csv(analysis.points, out / "method_points.csv")]
    fidelity = []
    for profile in analysis.plan.profiles:  # a profile with no network flown keeps its single networks' Fig. 3
        written += plot_method_fig3(analysis, profile, out / f"fig3_{profile}")
        written += plot_forest(analysis, profile, out / f"forest_{profile}")
        if not analysis.points[analysis.points.profile == profile].empty:
            fidelity.append((f"Profile `{profile}`, method means", fidelity_points(method_summary(analysis, profile))))
    if fidelity:
        with atomic_write(out / "fidelity_methods.md") as handle:
            handle.write("# Fidelity with the method means\n\nEach DQN point is its mean over the plan's networks on "
                         f"the test seeds; the wind error is the plan's primary reading (`{analysis.plan.wind_primary}"
                         "`).\n\n" + fidelity_markdown(fidelity))
        written.append(out / "fidelity_methods.md")
        written += [write_csv(pd.concat([p.assign(set=h.replace("`", "")) for h, p in fidelity], ignore_index=True),
                              out / "fidelity_methods.csv"),
                    write_csv(pd.concat([geometric_factors(p).assign(set=h.replace("`", "")) for h, p in fidelity],
                                        ignore_index=True), out / "fidelity_methods_factors.csv")]
    return written


def _scaling_points(summary: pd.DataFrame, folder: Path) -> pd.DataFrame:
    """The points the scaling figure draws: those its dominance table compares (profile ``default`` at the paper's
    error rate), so that no line runs through two settings at one count; a warning says how many are left out."""
    keep = (summary.profile == "default") & np.isclose(summary.error_rate, PAPER_ERROR_RATE)
    if not keep.all():
        log.warning(f"{folder}: the scaling figure and table show profile default at {PAPER_ERROR_RATE:.0%} error "
                    f"only ({int((~keep).sum())} of {len(summary)} points left out)")
    return summary[keep]


def _write_scaling(out: Path, episodes: pd.DataFrame, key: str) -> list[Path]:
    """``<key>_dominance.md`` and ``.csv``: which DQN controller dominates the receding horizon at each value."""
    table = scaling_dominance(episodes, key)
    stem = out / f"{key.replace('.', '_')}_dominance"
    with atomic_write(stem.with_suffix(".md")) as handle:
        handle.write(f"# Which controller dominates the receding horizon at each {key}\n\n"
                     f"{scaling_markdown(table, key)}")
    return [stem.with_suffix(".md"), write_csv(table, stem.with_suffix(".csv"))]


def _claims(mine: pd.DataFrame, profile: str, heading: str, paper: list) -> tuple[list[str], list[dict]]:
    """One set of figures' claims checked on each of its seed sets (:func:`wfmon.analysis.claims.seed_sets`: the
    first 20, all, and those after the first 20), claim 1 also like for like with the paper's three penalties.

    Returns:
        The markdown sections, and one row per verdict for ``claims.csv`` (:func:`_verdict_row`).
    """
    out, rows = [], []
    for name, seeds in seed_sets(mine.seed):
        verdicts = check_claims(mine, profile, seeds)
        out.append(f"{heading}, {name}:\n\n{claims_markdown(verdicts, paper)}\n")
        grid = like_for_like(mine, profile, seeds)
        if grid:  # the paper's two claim-1 rows are its like for like: it flew those three penalties alone
            out.append(f"Claim 1, the DQN at the paper's penalties only ({heading}, {name}):\n\n"
                       f"{claims_markdown(grid, paper[:len(grid)])}\n")
        ablations = ablation_claims(mine, profile, seeds)
        if ablations:
            out.append(f"Ablations ({heading}, {name}):\n\n{claims_markdown(ablations)}\n")
        ours = ours_claims(mine, profile, seeds)
        if ours:
            out.append(f"The wfmon DQN, ours, not the paper's ({heading}, {name}):\n\n{claims_markdown(ours)}\n")
        for front, group in (("all levels flown", verdicts), ("paper's penalties", grid), ("ablation", ablations),
                             ("wfmon DQN", ours)):
            rows += [_verdict_row(heading, name, front, v) for v in group]
    return out, rows


def _verdict_row(heading: str, seeds: str, front: str, verdict) -> dict:
    """A verdict as a ``claims.csv`` row: the set of figures, the seed set, which DQN points, the claim, whether
    it holds on means, the counts (on means, significant per test after the correction, uncorrected)."""
    tally = verdict.tally
    significant = dict(zip(TESTS, tally.significant)) if tally and tally.significant else {}
    return {"set": heading.replace("`", ""), "seeds": seeds, "dqn_points": front, "claim": verdict.claim,
            "holds": verdict.holds, "of": tally.of if tally else None, "on_means": tally.on_means if tally else None,
            **{f"significant_{t}": significant.get(t) for t in TESTS},
            "uncorrected_bootstrap": tally.uncorrected if tally else None,
            "correction": tally.correction if tally else ""}


def _write_reports(out: Path, tables: list[tuple[str, str]], claims: list[str], summary: pd.DataFrame | None
                   ) -> list[Path]:
    """``comparison.md``, ``claims.md`` and, for a folder of both profiles in one set of figures (``summary``),
    ``profiles.md``."""
    written = []
    with atomic_write(out / "comparison.md") as handle:
        handle.write(tables[0][1] if len(tables) == 1 else "\n".join(f"{h}:\n\n{t}" for h, t in tables))
    written.append(out / "comparison.md")
    if summary is not None and {"default", "reference"} <= set(summary.profile):
        with atomic_write(out / "profiles.md") as handle:
            handle.write(profile_table(summary))
        written.append(out / "profiles.md")
    with atomic_write(out / "claims.md") as handle:
        handle.write("".join(claims))
    written.append(out / "claims.md")
    return written


def _write_paired(out: Path, pairs: list[tuple[str, pd.DataFrame]], against: str) -> list[Path]:
    """``paired.md`` (a table per set of figures) and ``paired.csv`` (their rows, ``set`` naming the set)."""
    text = "".join((f"{heading}:\n\n" if heading else "") + paired_markdown(rows, against, method_label) + "\n"
                   for heading, rows in pairs)
    with atomic_write(out / "paired.md") as handle:
        handle.write(text)
    frame = pd.concat([rows.assign(set=heading.replace("`", "")) for heading, rows in pairs if len(rows)],
                      ignore_index=True) if any(len(rows) for _, rows in pairs) else pd.DataFrame()
    return [out / "paired.md", write_csv(frame, out / "paired.csv")]


def _write_fidelity(out: Path, fidelity: list[tuple[str, pd.DataFrame]]) -> list[Path]:
    """``fidelity.md`` (:func:`wfmon.analysis.fidelity.fidelity_markdown`) and ``fidelity.csv``: every set of
    figures' points, ours beside the paper's, one row per point and metric (``set`` names the set)."""
    with atomic_write(out / "fidelity.md") as handle:
        handle.write(fidelity_markdown(fidelity))
    def tagged(frames) -> pd.DataFrame:  # each set's rows, the set's name first
        rows = pd.concat([f.assign(set=heading.replace("`", "")) for heading, f in frames], ignore_index=True)
        return rows[["set", *rows.columns[:-1]]]

    return [out / "fidelity.md", write_csv(tagged(fidelity), out / "fidelity.csv"),
            write_csv(tagged((h, geometric_factors(p)) for h, p in fidelity), out / "fidelity_factors.csv")]


def _plot_seed_runs(episodes, keys: list[str], plain: bool, out: Path) -> list[Path]:
    """The trajectory figures (per penalty) and belief-map figures (per penalty, DQN at each error rate)."""
    by_penalty: dict[tuple, list[tuple[str, tuple]]] = {}
    by_error: dict[tuple, dict[tuple[str, float], tuple]] = {}
    heads = episodes.drop_duplicates("config_hash")
    for _, row in heads.iterrows():
        job = Path(row["_dir"])
        if not any(job.glob("trace_seed*.csv")):
            continue
        try:
            run = _seed_run(job)
        except TraceMissing as exc:
            log.warning(f"{exc}; its trajectory figure leaves it out")
            continue
        stored = run[2].get("config_hash")
        if stored is not None and str(stored) != row.config_hash:  # the folder's trace is another config's
            continue
        values = tuple(row[k] for k in keys)
        label = f"{row.controller} + {row['filter']}" if str(row.controller).startswith("dqn") else row.controller
        key = (values, str(row.penalty))
        if row.controller == "dqn":
            by_error.setdefault(key, {}).setdefault((label, round(float(row.error_rate), 4)), run)
        if not np.isclose(row.error_rate, PAPER_ERROR_RATE):
            continue
        jobs = by_penalty.setdefault(key, [])
        if label not in [j[0] for j in jobs]:  # one job per method (a config swept twice is drawn once)
            jobs.append((label, run))
    order = [m[0] for m in METHODS]
    written = []
    for (values, penalty), jobs in sorted(by_penalty.items(), key=lambda kv: str(kv[0])):
        jobs.sort(key=lambda j: order.index(j[0].split(" ")[0]) if j[0].split(" ")[0] in order else 99)
        suffix, _, note = _group_names(keys, values, plain)
        written += plot_trajectories(jobs, out / f"trajectories_{penalty}{suffix}",
                                     f"Trajectories, over-fire penalty {penalty!r}: final fire, one seed{note}")
    for (values, penalty), grid in sorted(by_error.items(), key=lambda kv: str(kv[0])):
        if len({rate for _, rate in grid}) > 1:
            suffix, _, note = _group_names(keys, values, plain)
            written += plot_belief_maps(grid, out / f"beliefs_{penalty}{suffix}",
                                        f"Final belief maps (orange) and what truly burned (black outline), "
                                        f"penalty {penalty!r}, one seed{note}")
    return written
