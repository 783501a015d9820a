"""The commands on results and policies: ``export``, ``verify``, ``promote``, ``ablation``, ``export-policy`` and
``plot``, thin over :mod:`wfmon.analysis`, :mod:`wfmon.app.verify` and :mod:`wfmon.learn.validation`."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from wfmon.app.user_errors import fail, reported
from wfmon.cli.base import Quiet, app
from wfmon.logs import level_for
from wfmon.logs import setup as setup_logging


@app.command()
def export(
    folder: Annotated[Path, typer.Argument(help="A results folder: every episodes.csv below it.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="The gathered CSV; the summary goes beside it.")],
    long: Annotated[bool, typer.Option("--long", help="Also FILE_summary_long.csv: one row per configuration and "
                                                      "metric (mean, std, ci_low, ci_high, n).")] = False,
) -> None:
    """Gather the episodes CSVs under FOLDER into one CSV, and a summary (mean, std, 95 % CI per configuration)."""
    from wfmon.analysis.results import export as run

    with reported(out):
        episodes, summaries, n = run(folder, out, long=long)
    typer.echo(f"{n} episodes: {episodes}")
    for summary in summaries:
        typer.echo(f"summary: {summary}")


@app.command()
def verify(
    folder: Annotated[Path, typer.Argument(help="A results folder: every config hash of every job below it.")],
    seeds: Annotated[int, typer.Option("--seeds", min=1, help="Stored seeds flown again per config hash.")] = 1,
    exact: Annotated[bool, typer.Option("--exact", help="A float off by rounding counts as a difference.")] = False,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="Only the differences and the count.")] = False,
) -> None:
    """Fly stored episodes again from their config records; exit 1 if a metric differs (beyond rounding), 3 if
    none differs but some config hash could not be checked (each named on a `not checked:` line)."""
    from wfmon.app.verify import verify as run
    from wfmon.runtime import configure

    configure(slot=True)

    def show(check) -> None:
        where = f"{check.job_dir} {check.digest}"
        if check.skipped:
            typer.echo(f"not checked: {where}: {check.skipped}")
        elif check.mismatches:
            typer.echo(f"DIFFERS: {where}: " + "; ".join(check.mismatches), err=True)
        elif not quiet:
            rounding = f" (to rounding: {'; '.join(check.rounded)})" if check.rounded else " (to the bit)"
            typer.echo(f"same: {where}, seeds {', '.join(map(str, check.seeds))}{rounding}")

    with reported(folder, "read"):
        checks = run(folder, seeds, show, exact)
    bit = sum(c.ok and not c.rounded for c in checks)
    rounded = sum(c.ok and bool(c.rounded) for c in checks)
    differ = sum(bool(c.mismatches) for c in checks)
    typer.echo(f"{bit + rounded} config hashes reproduce ({bit} to the bit, {rounded} to rounding), {differ} differ, "
               f"{len(checks) - bit - rounded - differ} could not be checked")
    if differ:
        raise typer.Exit(1)
    if len(checks) > bit + rounded:  # asked to check them all: a partial check is no pass
        raise typer.Exit(UNCHECKED_EXIT)


UNCHECKED_EXIT = 3
"""``wfmon verify``'s exit status when nothing differs but some config hash could not be checked."""


@app.command()
def promote(
    policies: Annotated[list[Path], typer.Argument(help="Policies of one filter and penalty, one per training seed.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="The policy file the sweeps read, e.g. "
                                                          "results/policies/dqn_ekf_low.pt.")],
) -> None:
    """Copy the training seed whose chosen snapshot validated best to OUT (docs/training.md)."""
    from wfmon.learn.validation import promote as run

    with reported(out):
        try:
            best, score = run(policies, out)
        except ValueError as exc:
            fail(str(exc))
    typer.echo(f"{best} (validation return {score:.1f}) -> {out}")


@app.command()
def ablation(
    policies: Annotated[list[Path], typer.Argument(help="Validated policies (the first is the reference), each with "
                                                        "its .validation.csv and .validation_table.csv beside it.")],
    late_from: Annotated[int | None, typer.Option(min=0, help="Also each seed's return averaged over the snapshots "
                                                           "from this many samples on (no snapshot choice).")] = None,
    out: Annotated[Path | None, typer.Option("--out", "-o", help="Write OUT.csv (the table) and OUT.png (each "
                                                                 "run's validation against samples).")] = None,
) -> None:
    """Compare training runs on their validation seeds: each run's chosen snapshot against the first's, paired by
    seed (docs/training.md "Ablation, on validation seeds")."""
    from wfmon.files import write_csv
    from wfmon.learn.figures import plot_validation_runs
    from wfmon.learn.validation import ablation_table, validation_tables

    runs = {p.stem: p for p in policies}
    if len(runs) < 2:
        fail("ablation needs two policies or more (the first is the reference)")
    with reported(policies[0], "read"):
        try:
            table = ablation_table(runs, policies[0].stem, late_from)
            tables = validation_tables(runs)
        except (KeyError, ValueError, IndexError) as exc:
            fail(f"{' '.join(map(str, policies))}: not validated policies of one set of seeds: {exc}")
    typer.echo(table.to_string(index=False, float_format=lambda x: f"{x:.4g}"))
    if out is not None:
        with reported(out):
            for path in (write_csv(table, out.with_suffix(".csv")),
                         plot_validation_runs(tables, out.with_suffix(".png"), late_from)):
                typer.echo(f"wrote {path}")


@app.command("export-policy")
def export_policy(
    policy: Annotated[Path, typer.Argument(help="A policy file (results/policies/*.pt).")],
    out: Annotated[Path, typer.Option("--out", "-o", help="The folder for the exported files.")] = Path("."),
) -> None:
    """Write a DQN policy as files other tools load without wfmon: a state_dict, a torch.export program and a
    JSON description of its inputs and outputs."""
    from wfmon.control.dqn import export_policy as export_files

    with reported(out):
        for path in export_files(policy, out):
            typer.echo(f"wrote {path}")


@app.command()
def plot(
    folder: Annotated[Path, typer.Argument(help="A results folder (as written by wfmon evaluate).")],
    against: Annotated[str | None, typer.Option("--against", metavar="CONTROLLER", help="Also paired.md and "
                                                "paired.csv: every configuration minus this controller (as "
                                                "heuristic), paired by seed, with 95 % intervals.")] = None,
    quiet: Quiet = False,
) -> None:
    """Draw the paper's figures and tables from FOLDER's episodes (PNG, PDF and markdown into FOLDER/figures/).

    Fig. 3 (fig3.png) shows every controller FOLDER holds; in a folder with an analysis plan (results/paper) it
    keeps the paper's five series, and fig3_extended.png shows them all.
    """
    from wfmon.analysis.report import plot_results

    setup_logging(level_for(quiet))
    with reported(folder / "figures"):
        written = plot_results(folder, show_progress=not quiet, against=against)
    if quiet:
        typer.echo(f"{len(written)} files: {folder / 'figures'}")
        return
    for path in written:
        typer.echo(f"{WRITTEN_KINDS.get(path.suffix, 'file')}: {path}")


WRITTEN_KINDS = {".png": "figure", ".pdf": "figure", ".md": "table", ".csv": "table", ".txt": "caption"}
"""What ``wfmon plot`` calls each file it lists, by its ending."""
