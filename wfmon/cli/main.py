"""The ``wfmon`` command line: thin Typer commands over :mod:`wfmon.app.simulate`, :mod:`~wfmon.app.train`,
:mod:`~wfmon.jobs.evaluate`, :mod:`~wfmon.app.verify`, :mod:`wfmon.analysis.results` and :mod:`~wfmon.analysis.report`.

Config overrides are Hydra's syntax (``fire.wind_max=0.5 profile=reference``).
A bad config, count or file ends with a one-line ``error:`` and exit code 2.
"""

from __future__ import annotations

import contextlib
import gc
import logging
import math
import os
import signal
import sys
from pathlib import Path
from typing import Annotated

import typer

from wfmon.app.hydra_cli import (
    HydraArgs,
    complete_override,
    completion_script,
    keep_equals_in_bash_words,
    overrides_help,
    run_hydra,
    show,
    split_hydra_args,
)
from wfmon.app.report import fail, reported, stdout_closed
from wfmon.errors import JobFailed, UserError
from wfmon.logs import hydra_overrides as hydra_log_overrides
from wfmon.logs import level_for
from wfmon.logs import setup as setup_logging

app = typer.Typer(
    add_completion=True,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="Image-based guidance of aircraft for wildfire surveillance: simulate, train, evaluate, export, plot "
    "and benchmark. Config overrides use Hydra's syntax, e.g. `wfmon simulate seed=3 profile=reference`, and "
    "Hydra's flags work after simulate, train and evaluate: `wfmon evaluate --cfg job controller=heuristic` "
    "prints the composed config and runs nothing. `wfmon COMMAND --help` lists every config group's options.",
)
keep_equals_in_bash_words()
log = logging.getLogger(__name__)
Quiet = Annotated[bool, typer.Option("--quiet", "-q", help="No progress bars; log warnings only.")]
Verbose = Annotated[bool, typer.Option("--verbose", "-v", help="Log debug records too.")]
OVERRIDES = {"ignore_unknown_options": True}  # Hydra's flags (--cfg job) reach the overrides as words
Overrides = Annotated[list[str] | None, typer.Argument(
    metavar="OVERRIDES", show_default=False, autocompletion=complete_override,
    help="Config overrides and Hydra flags (see below).")]


_RESUME = {"hint": ""}
"""What the running command keeps if interrupted, and how to go on (printed on Ctrl-C)."""


def _hydra_args(overrides: list[str] | None) -> HydraArgs:
    """Hydra's flags and the overrides of a command line; ``-sc install=bash`` prints its script and exits."""
    try:
        args = split_hydra_args(list(overrides or []))
        if args.completion:
            typer.echo(completion_script(args.overrides))
            raise typer.Exit(0)
    except UserError as exc:
        fail(str(exc))
    return args


@app.command(context_settings=OVERRIDES, epilog=overrides_help((
        "wfmon simulate controller=heuristic filter=pf seed=3 out_dir=outputs/demo",
        "wfmon simulate --cfg job controller=receding_horizon   (the composed config; nothing runs)"),
        keys="seed=N (the episode's fire, wind and start; 0), time_limit_s=S (flight time, 300), "
             "controller=, filter=, penalty=, camera.error_rate=R (0.1), render.gif=false.",
        output="out_dir=DIR (outputs/simulate/<date>_<time>/ under the folder you run in): episode.gif, "
               "trace.csv, config.yaml."))
def simulate(
    overrides: Overrides = None,
    quiet: Quiet = False,
    verbose: Verbose = False,
) -> None:
    """Run one episode of a controller; print the four metrics; write an animated GIF and a CSV trace."""
    from wfmon.app.simulate import simulate as run

    setup_logging(level_for(quiet, verbose))
    raw, cfg = _load(_hydra_args(overrides), workers=1)  # one episode, in this process
    _RESUME["hint"] = "nothing was kept; an episode is rerun from its seed"
    with reported(cfg.out_dir):
        result = run(raw, cfg, show_progress=not quiet)
    m = result.metrics
    typer.echo(
        f"{result.decisions} decisions, {m.sim_time_s:.1f} s of flight, {m.fire_steps} fire steps, "
        f"{result.burning_cells} cells burning at the end"
    )
    typer.echo(f"fire cells flown over  {m.fire_cells_flown_over}")
    typer.echo(f"fire cells observed    {m.fire_cells_observed}")
    typer.echo(f"belief map error       {m.belief_map_error:g} (time mean {m.belief_map_error_mean:.1f})")
    typer.echo(f"wind error             {m.wind_error:.3f} (time mean {m.wind_error_mean:.3f})")
    typer.echo(f"trace: {result.trace_csv}")
    if result.gif:
        typer.echo(f"animation: {result.gif}")


@app.command(context_settings=OVERRIDES, epilog=overrides_help((
        "wfmon train filter=pf penalty=low train=paper train.seed=1 train.name=dqn_pf_low_s1",
        "wfmon train --cfg job train=paper   (the composed config; nothing trains)",
        "wfmon train -m train.seed=0,1,2 filter=ekf,pf   (six runs, dqn_<filter>_off_s<seed>; "
        "hydra/launcher=submitit_slurm on a cluster)"),
        keys="train=smoke|short|paper|finetune|wfmon (the schedule; smoke: well under a minute), filter=, "
             "penalty=, train.seed=N, train.samples=N, train.name=NAME (dqn_<filter>_<penalty>).",
        output="checkpoints and curve in train.run_dir/<name>/ (outputs/train/), the policy "
               "train.policy_dir/<name>.pt (outputs/policies/), both under the folder you run in."))
def train(
    overrides: Overrides = None,
    multirun: Annotated[bool, typer.Option("--multirun", "-m", help="One training per combination of "
                                           "comma-separated overrides, on a Hydra launcher (joblib here; "
                                           "hydra/launcher=submitit_slurm on a cluster).")] = False,
    quiet: Quiet = False,
    verbose: Verbose = False,
) -> None:
    """Train a DQN controller; rerun the same command after a kill to resume from the last checkpoint."""
    from wfmon.app.train import train as run
    from wfmon.jobs.identity import run_name

    level = level_for(quiet, verbose)
    setup_logging(level)
    if multirun:
        _train_multirun(_hydra_args(overrides), level, quiet)
        return
    raw, cfg = _load(_hydra_args(overrides), workers=1)  # its episodes step in this process
    run_dir = Path(cfg.train.run_dir) / run_name(cfg)
    _RESUME["hint"] = f"the last checkpoint in {run_dir} is kept; rerun the same command to resume from it"

    def kept() -> str:  # only once there is a checkpoint to resume from (the last, or the one before it)
        from wfmon.learn.checkpoint import CHECKPOINT_FILES

        return _RESUME["hint"] if any((run_dir / name).exists() for name in CHECKPOINT_FILES) else ""

    with reported(cfg.train.run_dir, kept=kept):
        result, run_dir, policy = run(raw, cfg, show_progress=not quiet)
    if result.resumed_from:
        typer.echo(f"resumed at {result.resumed_from} samples")
    typer.echo(f"{result.samples} samples, {result.updates} updates, {result.episodes} episodes")
    if result.curve:
        last = [row["return_mean"] for row in result.curve[-20:]]
        typer.echo(f"mean return of the last {len(last)} episodes: {sum(last) / len(last):.1f}")
    typer.echo(f"curve: {run_dir / 'curve.csv'}, {run_dir / 'curve.png'}")
    typer.echo(f"policy: {policy} (fly it: wfmon simulate controller=dqn filter={cfg.filter.kind} "
               f"penalty={cfg.penalty.name} controller.policy={policy})")


def _train_multirun(hydra_args: HydraArgs, level: int, quiet: bool) -> None:
    """``wfmon train --multirun``: every job checked first (its config, a run name of its own, no policy it would
    replace), then one Hydra job per training, each resuming from its checkpoint if it has one."""
    from wfmon.app.train import train_task
    from wfmon.compose.config import register_schemas
    from wfmon.jobs.identity import multirun_name, override_keys, policy_file
    from wfmon.jobs.plan import validate_jobs
    from wfmon.runtime import usable_cores

    overrides = hydra_args.overrides + (["evaluate.quiet=true"] if quiet else []) + hydra_log_overrides(level)
    jobs, names, done = [], {}, []
    with reported("the config", "read"):
        for job, _, cfg in validate_jobs(overrides):  # composed, checked, plug-ins built
            name = multirun_name(cfg, override_keys(job))
            job_text = [o for o in job if not o.startswith(("hydra.", "hydra/"))]
            if name in names:
                fail(f"two jobs would train {name} ({' '.join(names[name])} and {' '.join(job_text)}): set "
                     f"train.name per job, or sweep train.seed")
            if policy_file(cfg, name).exists() and not cfg.train.overwrite:
                done.append(policy_file(cfg, name))  # a finished job of an earlier launch: its job skips it
            names[name] = job_text
            jobs.append((job, cfg, name))
    for policy in done:
        typer.echo(f"already trained, skipped: {policy} (train.overwrite=true trains it again)")
    if len(done) == len(jobs) and not hydra_args.shows:
        return
    if hydra_args.shows:
        _show_jobs(hydra_args.flags, [(job, name) for job, _, name in jobs], header_for_one=True)
        return
    register_schemas()
    run_dir = Path(jobs[0][1].train.run_dir)
    # Hydra's job folders (its .hydra configs, the job logs, submitit's files): one per launch, one per job.
    args = [*overrides, f"hydra.sweep.dir={run_dir / 'multirun'}/${{now:%Y-%m-%d_%H-%M-%S}}",
            "hydra.sweep.subdir=${hydra.job.num}"]
    if not any(a.startswith("hydra/launcher=") for a in args):
        args += ["hydra/launcher=joblib", f"hydra.launcher.n_jobs={min(len(jobs), usable_cores())}"]
    _RESUME["hint"] = f"each run's last checkpoint in {run_dir} is kept; rerun the same command to resume"
    with reported(run_dir, kept=_RESUME["hint"]):
        run_hydra(train_task, args, multirun=True)
    for _, cfg, name in jobs:
        typer.echo(f"policy: {policy_file(cfg, name)}")


@app.command(context_settings=OVERRIDES, epilog=overrides_help((
        "wfmon evaluate -m controller=random,heuristic penalty=off,high evaluate.dir=results/s",
        "wfmon evaluate -m --cfg job controller=random,heuristic   (each job's config; nothing runs)"),
        keys="seeds=N (how many, 20), first_seed=N (0: seeds first_seed .. first_seed+N-1, the same for every "
             "controller), time_limit_s=S (300), evaluate.n_jobs=N (processes, 2), controller=, filter=, "
             "penalty=.",
        output="evaluate.dir=DIR (outputs/evaluate/<its overrides>/ under the folder you run in; a sweep: its "
               "file's dir): episodes.csv, a row per seed; the same command again flies only what is missing."))
def evaluate(
    overrides: Overrides = None,
    multirun: Annotated[bool, typer.Option("--multirun", "-m", help="Sweep comma-separated overrides.")] = False,
    sweep: Annotated[Path | None,
                     typer.Option(help="A sweep file (sweeps/*.yaml): its blocks, one after another.")] = None,
    quiet: Quiet = False,
    verbose: Verbose = False,
) -> None:
    """Fly a configuration over seeds (default 20) and write its episodes CSV; resumes what a kill left."""
    from wfmon.compose.config import register_schemas
    from wfmon.jobs import plan
    from wfmon.jobs.evaluate import check_results_dir, count_rows, evaluate_task

    level = level_for(quiet, verbose)
    setup_logging(level)
    hydra_args = _hydra_args(overrides)
    overrides = hydra_args.overrides + (["evaluate.quiet=true"] if quiet else []) + hydra_log_overrides(level)
    with reported(sweep, "read"):
        spec = plan.load_sweep(sweep) if sweep is not None else None
    launches = plan.launches(overrides, spec)
    added = {*launches[0][:1], *hydra_log_overrides(level)} - set(hydra_args.overrides)  # not the user's
    with reported(sweep or "the config", "read"):
        plans, wanted = plan.plans(launches, sweep, multirun, count_wanted=not hydra_args.shows)
    if hydra_args.shows:
        _show_jobs(hydra_args.flags, [(job, " ".join(o for o in job if o not in added))
                                      for _, jobs, _ in plans for job, _, _ in jobs], header_for_one=False)
        return
    dirs = sorted({Path(cfg.evaluate.dir) for _, jobs, _ in plans for _, _, cfg in jobs})
    for folder in dirs:
        with reported(folder, "read"):
            check_results_dir(folder)
    register_schemas()
    _RESUME["hint"] = (f"every finished episode is kept in {' '.join(map(str, dirs))}; "
                       f"rerun the same command to fly only the missing ones")
    with reported(dirs[0], "read"):
        before = sum(count_rows(d) for d in dirs)
        pending = plan.pending(plans)
    many = sweep is not None or multirun
    with reported(dirs[0]), _flown_count(dirs[0]) as (flown_file, flown):
        for launch, jobs in pending:
            launch = [*launch, f"evaluate.flown_file='{flown_file}'"]
            with reported(jobs[0][2].evaluate.dir, kept=_RESUME["hint"]):
                run_hydra(evaluate_task, plan.with_launcher(launch, len(jobs), jobs[0][2].evaluate.n_jobs) if many
                          else launch, many)
        mine = flown()
    with reported(dirs[0], "read"):
        new = sum(count_rows(d) for d in dirs) - before
    others = f", {new - mine} by another process meanwhile" if new > mine else ""
    typer.echo(f"results: {', '.join(map(str, dirs))}: {mine} new{others}, {max(wanted - new, 0)} already there")


@contextlib.contextmanager
def _flown_count(folder: Path):
    """A file in the results ``folder`` (where every job of the command can write, on a cluster's other nodes too)
    for the command's jobs to add up the episodes they fly themselves in (``evaluate.flown_file``), and a function
    that reads the sum; gone with the command."""
    import tempfile

    from wfmon.jobs.evaluate import flown_by_command

    folder.mkdir(parents=True, exist_ok=True)
    fd, path = tempfile.mkstemp(dir=folder, prefix=".wfmon-flown-", suffix=".tmp")
    os.close(fd)
    try:
        yield path, lambda: flown_by_command(Path(path))
    finally:
        with contextlib.suppress(OSError):
            os.unlink(path)


def _show_jobs(flags: list[str], jobs: list[tuple[list[str], str]], header_for_one: bool) -> None:
    """Each job's config in turn, headed by its label (Hydra itself shows none under ``--multirun``)."""
    for i, (job, label) in enumerate(jobs):
        if len(jobs) > 1 or header_for_one:
            typer.echo(f"# job {i + 1} of {len(jobs)}: {label}")
        with reported("the config", "read"):
            show(HydraArgs(flags, job))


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


def _load(args: HydraArgs, workers: int | None = None):
    """The command's config (``workers``: the processes that fly its episodes, None: ``evaluate.n_jobs``); with
    ``--cfg`` or ``--info``, Hydra prints it instead and the command ends here."""
    from wfmon.compose.config import compose_config, load_config, to_params
    from wfmon.errors import ConfigError

    with reported("the config", "read"):
        if args.shows:  # the config as composed, even where it would not build (a plug-in not on the path)
            raw = compose_config(args.overrides)
            try:
                to_params(raw, workers)
            except ConfigError as exc:
                log.warning(f"{exc} (printed as composed; it would not run)")
            show(args)
            raise typer.Exit(0)
        loaded = load_config(args.overrides, workers=workers)
    return loaded


@app.command()
def bench(
    out: Annotated[Path, typer.Option("--out", "-o", help="CSV of the timings.")] = Path("results/bench.csv"),
    only: Annotated[list[str] | None, typer.Option("--only", help="Run only these benchmarks (repeatable).")] = None,
    scale: Annotated[float, typer.Option(help="Multiply every repeat count (> 0).")] = 1.0,
    all_: Annotated[bool, typer.Option("--all", help="Also the slow ones (network sizes, grid 400, sweeps: "
                                                     "many minutes).")] = False,
    compare: Annotated[Path | None, typer.Option("--compare", help="A bench CSV to compare against: prints "
                                                                    "new/old per benchmark (no run).")] = None,
) -> None:
    """Time the hot paths (medians of interleaved repeats, each beside a reference); print a table; write a CSV.

    Example: wfmon bench --only train_sample -o /tmp/new.csv && wfmon bench --compare results/bench.csv -o /tmp/new.csv
    """
    import pandas as pd

    from wfmon.bench.suite import BENCHMARKS, run_benchmarks
    from wfmon.files import check_writable, write_csv

    if compare is not None:
        _compare(compare, out)
        return
    if not (scale > 0 and math.isfinite(scale)):
        fail(f"--scale={scale} must be a finite number > 0")
    names = [b.name for b in BENCHMARKS]
    unknown = [n for n in (only or []) if n not in names]
    if unknown:
        fail(f"unknown benchmark {unknown[0]!r}; choose from {', '.join(names)}")
    with reported(out):
        check_writable(out)
    chosen = [b for b in BENCHMARKS if b.name in only] if only else [b for b in BENCHMARKS if all_ or not b.slow]
    typer.echo(f"{'benchmark':<24} {'median':>11} {'p10':>11} {'p90':>11} {'ratio':>7} {'target':>7}  n    load")
    rows = []
    for t in run_benchmarks(chosen, scale=scale):
        mark = {True: "ok", False: "OVER", None: "  "}[t.within_target]
        ratio = f"{t.ratio:7.2f}" if t.ratio is not None else f"{'-':>7}"
        target = (f"{t.target_ratio:7.2f}" if t.target_ratio is not None
                  else _fmt(t.target, t.unit).strip().rjust(7) if t.target is not None else f"{'-':>7}")
        typer.echo(f"{t.name:<24} {_fmt(t.median, t.unit)} {_fmt(t.p10, t.unit)} {_fmt(t.p90, t.unit)} {ratio} "
                   f"{target}  {t.repeats:<4} {t.load_1m:<5} {mark}  {t.description}"
                   + (f" / against: {t.reference}" if t.reference else "") + (f" / {t.note}" if t.note else ""))
        rows.append({"benchmark": t.name, "description": t.description, "median": round(t.median, 2),
                     "p10": round(t.p10, 2), "p90": round(t.p90, 2), "unit": t.unit, "repeats": t.repeats,
                     "reference": t.reference,
                     "reference_median": None if t.reference_median is None else round(t.reference_median, 2),
                     "ratio": None if t.ratio is None else round(t.ratio, 3), "target": t.target,
                     "target_ratio": None if t.target_ratio is None else round(t.target_ratio, 3),
                     "within_target": t.within_target, "load_1m": t.load_1m, "note": t.note})
        with reported(out):  # after every row: a long run killed late keeps what it measured
            write_csv(pd.DataFrame(rows), out)
    typer.echo(f"wrote {out}")


def _read_bench(path: Path):
    import pandas as pd

    with reported(path, "read"):
        try:
            frame = pd.read_csv(path)
        except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
            fail(f"cannot read {path}: {' '.join(str(exc).split())}")
    if "median" not in frame and "median_us" in frame:  # the format before ratios
        frame = frame.rename(columns={"median_us": "median"}).assign(unit="us")
    if not {"benchmark", "median"} <= set(frame.columns):
        fail(f"{path} is not a wfmon bench CSV (no benchmark and median columns)")
    return frame.set_index("benchmark")


def _compare(old_path: Path, new_path: Path) -> None:
    """Print new/old for every benchmark the two CSVs share."""
    old, new = _read_bench(old_path), _read_bench(new_path)
    shared = [name for name in new.index if name in old.index]
    if not shared:
        fail(f"{old_path} and {new_path} share no benchmark")
    typer.echo(f"{'benchmark':<24} {'old':>11} {'new':>11} {'new/old':>8}")
    for name in shared:
        unit = str(new.loc[name].get("unit", "us"))
        o, n = float(old.loc[name, "median"]), float(new.loc[name, "median"])
        typer.echo(f"{name:<24} {_fmt(o, unit)} {_fmt(n, unit)} {n / o:8.3f}")


def _fmt(value: float, unit: str = "us") -> str:
    if unit in ("x", "s"):  # ratios and start-up times are read to the hundredth
        return f"{value:8.2f} {unit:<2}"
    if unit != "us":
        return f"{value:8.1f} {unit:<2}"
    us = value
    if us >= 1e6:
        return f"{us / 1e6:9.2f} s"
    if us >= 1e3:
        return f"{us / 1e3:8.2f} ms"
    return f"{us:8.1f} us"


def _terminate(signum, frame) -> None:
    """SIGTERM (``kill``, a cluster's preemption or time limit): unwound as Ctrl-C is, saying what was kept."""
    _RESUME["terminated"] = True
    raise KeyboardInterrupt


def main() -> None:
    """Console-script entry point: one line and exit status 2 for a user error, 130 after Ctrl-C, 143 after
    SIGTERM (both saying what was kept and how to resume)."""
    from wfmon.jobs.workers import mark_parent
    from wfmon.runtime import tune_allocator

    signal.signal(signal.SIGTERM, _terminate)
    mark_parent()
    tune_allocator()  # no result changes; a third off a DQN update here (wfmon.runtime)
    setup_logging()
    try:
        # the name, not Click's guess from how Python was started (`python -m pytest` would make it the
        # completion variable's name and the usage line's)
        code = app(prog_name="wfmon", standalone_mode=False)
    except KeyboardInterrupt:  # Ctrl-C outside Typer's own handling
        _interrupted()
    except BrokenPipeError:  # the reader went away (`wfmon evaluate --info | head`)
        _pipe_closed()
    except JobFailed as exc:  # raised where no command's guard was
        typer.echo(f"error: {exc.message}", err=True)
        _exit(2)
    except Exception as exc:
        if not (hasattr(exc, "format_message") and hasattr(exc, "exit_code")):  # not a usage error: a bug
            raise
        if not exc.format_message().strip():  # no arguments: the help was shown
            _exit(exc.exit_code)
        ctx = getattr(exc, "ctx", None)
        where = f" (see `{ctx.command_path} --help`)" if ctx is not None else ""
        typer.echo(f"error: {' '.join(exc.format_message().split())}{where}", err=True)
        _exit(2)
    if code == 130:  # Typer turns Ctrl-C into a silent exit 130
        _interrupted()
    _exit(code if isinstance(code, int) else 0)


def _exit(code: int) -> None:
    """Exit with ``code``, without the interpreter's last garbage collection over every object the command
    made (``gc.freeze``): 0.6 s of a 5 s evaluation here, with nothing left to free but the process."""
    gc.freeze()
    try:
        sys.stdout.flush()
    except BrokenPipeError:
        _pipe_closed(code)
    if stdout_closed():  # the reader left while a write's error was dropped on the way (Hydra's logging, --info)
        _pipe_closed(code)
    sys.exit(code)


def _pipe_closed(code: int = 1) -> None:
    """End quietly once stdout's reader has closed it, with status ``code`` (1, as Click gives inside a command,
    unless the command had failed): what is left to print goes nowhere, instead of a traceback at the
    interpreter's last flush."""
    os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    sys.exit(code or 1)


def _interrupted() -> None:
    terminated = _RESUME.get("terminated", False)
    typer.echo(f"{'terminated' if terminated else 'interrupted'}: {_RESUME['hint'] or 'nothing was written'}",
               err=True)
    sys.exit(143 if terminated else 130)

