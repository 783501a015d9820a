"""The commands that fly: ``simulate``, ``train`` and ``evaluate`` (one run, or Hydra's multirun and sweep files),
thin over :mod:`wfmon.app.simulate`, :mod:`wfmon.app.train`, :mod:`wfmon.jobs.plan` and :mod:`wfmon.jobs.evaluate`."""

from __future__ import annotations

import contextlib
import logging
import os
from pathlib import Path
from typing import Annotated

import typer

from wfmon.app.hydra_cli import HydraArgs, overrides_help, run_hydra, show
from wfmon.app.user_errors import fail, reported
from wfmon.cli.base import OVERRIDES, RESUME, Overrides, Quiet, Verbose, app, hydra_args_of
from wfmon.logs import hydra_overrides as hydra_log_overrides
from wfmon.logs import level_for
from wfmon.logs import setup as setup_logging

log = logging.getLogger(__name__)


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
    raw, cfg = load(hydra_args_of(overrides), workers=1)  # one episode, in this process
    RESUME["hint"] = "nothing was kept; an episode is rerun from its seed"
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
        train_multirun(hydra_args_of(overrides), level, quiet)
        return
    raw, cfg = load(hydra_args_of(overrides), workers=1)  # its episodes step in this process
    run_dir = Path(cfg.train.run_dir) / run_name(cfg)
    RESUME["hint"] = f"the last checkpoint in {run_dir} is kept; rerun the same command to resume from it"

    def kept() -> str:  # only once there is a checkpoint to resume from (the last, or the one before it)
        from wfmon.learn.checkpoint import CHECKPOINT_FILES

        return RESUME["hint"] if any((run_dir / name).exists() for name in CHECKPOINT_FILES) else ""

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


def train_multirun(hydra_args: HydraArgs, level: int, quiet: bool) -> None:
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
        show_jobs(hydra_args.flags, [(job, name) for job, _, name in jobs], header_for_one=True)
        return
    register_schemas()
    run_dir = Path(jobs[0][1].train.run_dir)
    # Hydra's job folders (its .hydra configs, the job logs, submitit's files): one per launch, one per job.
    args = [*overrides, f"hydra.sweep.dir={run_dir / 'multirun'}/${{now:%Y-%m-%d_%H-%M-%S}}",
            "hydra.sweep.subdir=${hydra.job.num}"]
    if not any(a.startswith("hydra/launcher=") for a in args):
        args += ["hydra/launcher=joblib", f"hydra.launcher.n_jobs={min(len(jobs), usable_cores())}"]
    RESUME["hint"] = f"each run's last checkpoint in {run_dir} is kept; rerun the same command to resume"
    with reported(run_dir, kept=RESUME["hint"]):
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
    hydra_args = hydra_args_of(overrides)
    overrides = hydra_args.overrides + (["evaluate.quiet=true"] if quiet else []) + hydra_log_overrides(level)
    with reported(sweep, "read"):
        spec = plan.load_sweep(sweep) if sweep is not None else None
    launches = plan.launches(overrides, spec)
    added = {*launches[0][:1], *hydra_log_overrides(level)} - set(hydra_args.overrides)  # not the user's
    with reported(sweep or "the config", "read"):
        plans, wanted = plan.plans(launches, sweep, multirun, count_wanted=not hydra_args.shows)
    if hydra_args.shows:
        show_jobs(hydra_args.flags, [(job, " ".join(o for o in job if o not in added))
                                      for _, jobs, _ in plans for job, _, _ in jobs], header_for_one=False)
        return
    dirs = sorted({Path(cfg.evaluate.dir) for _, jobs, _ in plans for _, _, cfg in jobs})
    for folder in dirs:
        with reported(folder, "read"):
            check_results_dir(folder)
    register_schemas()
    RESUME["hint"] = (f"every finished episode is kept in {' '.join(map(str, dirs))}; "
                       f"rerun the same command to fly only the missing ones")
    with reported(dirs[0], "read"):
        before = sum(count_rows(d) for d in dirs)
        pending = plan.pending(plans)
    many = sweep is not None or multirun
    with reported(dirs[0]), flown_count(dirs[0]) as (flown_file, flown):
        for launch, jobs in pending:
            launch = [*launch, f"evaluate.flown_file='{flown_file}'"]
            with reported(jobs[0][2].evaluate.dir, kept=RESUME["hint"]):
                run_hydra(evaluate_task, plan.with_launcher(launch, len(jobs), jobs[0][2].evaluate.n_jobs) if many
                          else launch, many)
        mine = flown()
    with reported(dirs[0], "read"):
        new = sum(count_rows(d) for d in dirs) - before
    others = f", {new - mine} by another process meanwhile" if new > mine else ""
    typer.echo(f"results: {', '.join(map(str, dirs))}: {mine} new{others}, {max(wanted - new, 0)} already there")


@contextlib.contextmanager
def flown_count(folder: Path):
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


def show_jobs(flags: list[str], jobs: list[tuple[list[str], str]], header_for_one: bool) -> None:
    """Each job's config in turn, headed by its label (Hydra itself shows none under ``--multirun``)."""
    for i, (job, label) in enumerate(jobs):
        if len(jobs) > 1 or header_for_one:
            typer.echo(f"# job {i + 1} of {len(jobs)}: {label}")
        with reported("the config", "read"):
            show(HydraArgs(flags, job))


def load(args: HydraArgs, workers: int | None = None):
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
