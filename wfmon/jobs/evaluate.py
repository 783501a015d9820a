"""The experiment harness: evaluate a configuration over seeds into its episodes CSV.

A *job* is one configuration (controller, filter, penalty, observation error,
...) flown over the seeds ``first_seed .. first_seed + seeds - 1``, the same
for every controller, so all meet the same fires and start poses. Each job
keeps one ``episodes.csv`` (a row per episode), stored as each episode ends by
:class:`wfmon.store.episodes.EpisodeStore` (append-only, locked, atomic); a rerun skips
the (config hash, seed) pairs it already holds, so a killed sweep resumes and
never duplicates a row, and two processes never fly one episode twice. The
job's swept keys (``fire.wind_max=0.2``) are columns of its rows. Episodes of a job run on
``evaluate.n_jobs`` processes (joblib's reusable loky executor), unless the job is one of a
multirun's, whose launcher already runs jobs side by side (one level of
parallelism, never both). Each worker goes through the job's seeds in order
and flies every one it can claim, so the claims that keep two processes off one
episode also share the seeds among a job's workers, and a worker never waits
to be handed its next episode. Rows are read sorted by seed (and a job sorts
its file once at its end), so the CSV is the same whatever the number of
workers (but for ``wall_time_s``).

Sweep files and the planning of a command's jobs: :mod:`wfmon.jobs.plan`.
"""

from __future__ import annotations

import logging
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from wfmon.compose.config import Config, to_params
from wfmon.errors import HarnessError, JobFailed, PolicyError, UserError, first_line
from wfmon.files import atomic_write, write_csv
from wfmon.jobs.identity import config_hash, evaluated_config, swept_columns
from wfmon.jobs.plan import SEARCHPATH, check_policy, skip_message
from wfmon.store.episodes import EPISODE_FILE, EpisodeStore, read_episodes

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Job:
    """What a worker needs to fly a job's episodes and store them."""

    cfg: Config
    job_dir: Path
    digest: str
    columns: dict
    parent_pid: int
    workers: int = 1  # processes flying episodes side by side with this one (they share the cores)


def episode_row(cfg: Config, seed: int, keep_trace: bool) -> tuple[dict, pd.DataFrame | None, dict | None]:
    """Fly one episode of a config; the CSV row, and for the trace seed its trace and final maps."""
    from wfmon.compose.build import make_controller_for, make_episode
    from wfmon.task.episode import Trace

    start = time.perf_counter()
    episode = make_episode(cfg)
    env, filters = episode.env, episode.filters
    trace = Trace() if keep_trace else None
    metrics = episode.run(make_controller_for(cfg), seed, trace.record if trace is not None else None)
    row = {
        "controller": cfg.controller.results_name, "filter": str(cfg.filter.kind), "penalty": cfg.penalty.name,
        "over_fire": cfg.penalty.over_fire, "error_rate": cfg.camera.error_rate, "profile": cfg.profile_name,
        "seed": seed, **metrics.as_dict(), "wall_time_s": round(time.perf_counter() - start, 3),
        "policy": cfg.controller.policy if cfg.controller.flies_network else "",
    }
    if trace is None:
        return row, None, None
    maps = {"burning": env.burning.copy(), "ever_burned": env.fire.burned()[0],
            "cell_m": np.float64(cfg.fire.cell_m)}  # the figures' metre axes
    for role in ("belief", "passive"):
        f = getattr(filters, role)
        if f is not None:
            maps[role] = f.belief()
    return row, trace.to_frame(), maps


def run_and_store(job: Job, seed: int, wait: bool = False) -> tuple[str, int]:
    """Fly one seed of a job unless it is stored or being flown elsewhere; store its row at once.

    Returns:
        ``("flown", seed)``, ``("stored", seed)`` (already there) or ``("busy", seed)`` (another process holds it).
    """
    from wfmon.compose.build import uses_torch
    from wfmon.jobs.workers import watch_parent
    from wfmon.runtime import configure_now_and_then

    watch_parent(job.parent_pid)
    # One thread each for two workers on two cores (wfmon.runtime), counted again every 2 s as other jobs come
    # and go; a DQN's forward pass of two states: one.
    configure_now_and_then(2.0, workers=job.workers, torch_threads=1 if uses_torch(job.cfg) else None,
                           threads=job.cfg.evaluate.threads)
    store = EpisodeStore(job.job_dir)
    with store.claim(job.digest, seed, wait=wait) as mine:
        if not mine:
            return "busy", seed
        if store.holds(job.digest, seed):
            return "stored", seed
        try:
            row, trace, maps = episode_row(job.cfg, seed, seed == job.cfg.evaluate.trace_seed)
        except SystemError as exc:  # Ctrl-C inside a C callback (numba's) arrives wrapped: a Ctrl-C still
            if _interrupted(exc):
                raise KeyboardInterrupt from None
            raise
        if trace is not None:
            write_csv(trace, job.job_dir / f"trace_seed{seed}.csv")
            with atomic_write(job.job_dir / f"maps_seed{seed}.npz", "wb") as handle:
                np.savez_compressed(handle, config_hash=np.array(job.digest), **maps)
        store.append([{**row, **job.columns, "config_hash": job.digest}])
    return "flown", seed


def _interrupted(exc: BaseException | None) -> bool:
    """Whether ``exc`` was caused by a KeyboardInterrupt somewhere down its chain."""
    while exc is not None:
        if isinstance(exc, KeyboardInterrupt):
            return True
        exc = exc.__cause__ or exc.__context__
    return False


def run_seeds(job: Job, seeds: list[int], done: Callable[[], None] | None = None) -> dict[str, int]:
    """Fly, in order, each of ``seeds`` that is neither stored nor claimed by another process (a worker's loop);
    ``done`` is called after each episode flown or found stored. Returns how many were flown, stored, busy."""
    counts = {"flown": 0, "stored": 0, "busy": 0}
    for seed in seeds:
        status, _ = run_and_store(job, seed)
        counts[status] += 1
        if done is not None and status != "busy":
            done()
    return counts


def run_side_by_side(job: Job, seeds: list[int], workers: int, stored: Callable[[], int], bar,
                     poll_s: float = 0.5) -> list[dict[str, int]]:
    """:func:`run_seeds` on ``workers`` joblib processes at once, all over the same seeds; a thread moves the bar
    to ``stored()`` every ``poll_s``.

    A worker that finishes an episode claims the next free seed itself, so no worker waits for the parent to
    hand it one (joblib's per-episode tasks left each worker idle between episodes).
    """
    import threading

    from joblib import Parallel, delayed

    shown = [0]

    def follow() -> None:
        now = min(stored(), len(seeds))
        bar.update(now - shown[0])
        shown[0] = now

    stop = threading.Event()

    def watch() -> None:
        while not stop.wait(poll_s):
            follow()

    watcher = threading.Thread(target=watch, name="progress", daemon=True)
    watcher.start()
    try:
        return list(Parallel(n_jobs=workers, return_as="generator_unordered", batch_size=1)(
            delayed(run_seeds)(job, seeds) for _ in range(workers)))
    finally:
        stop.set()
        watcher.join()
        follow()


def check_results_dir(folder: Path) -> None:
    """Before a run flies anything: ``folder`` can hold results and every episodes CSV already in it reads (a
    last line a crash cut off is first set aside, :meth:`wfmon.store.episodes.EpisodeStore.repair`).

    Raises:
        HarnessError: ``folder`` is a file, lies below a file, cannot be written, or holds a bad episodes CSV.
    """
    if folder.exists() and not folder.is_dir():
        raise HarnessError(f"evaluate.dir={folder} is a file, not a folder")
    existing = next((p for p in [folder, *folder.parents] if p.exists()), Path("."))
    if not existing.is_dir():
        raise HarnessError(f"evaluate.dir={folder}: {existing} is a file, not a folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise HarnessError(f"evaluate.dir={folder}: cannot write {existing}: permission denied")
    if folder.is_dir():
        try:
            paths = sorted(folder.rglob(EPISODE_FILE))
        except OSError as exc:
            raise HarnessError(f"cannot read {folder}: {exc.strerror or first_line(exc)}") from exc
        for path in paths:
            EpisodeStore(path.parent).repair()  # a last line a crash cut off is set aside before any check
            read_episodes(path)


def count_rows(folder: Path) -> int:
    """The episodes stored under ``folder`` (every job's ``episodes.csv``, each counted from the store's index)."""
    return sum(EpisodeStore(f.parent).count() for f in sorted(Path(folder).rglob(EPISODE_FILE)))


class LineProgress:
    """A job's progress as whole lines, for jobs running side by side: where it starts, then each quarter."""

    STEPS = 4

    def __init__(self, label: str, total: int, initial: int, show: bool):
        self.label, self.total, self.done, self.show = label, total, initial, show
        self._next = 1
        if show:
            log.info(f"{label}: {total - initial} of {total} episodes to fly")

    def update(self, n: int) -> None:
        """One line when the count passes a quarter (one, however many quarters an update passes); none at the
        end, which the job's own last line reports."""
        self.done += n
        if self.show and self.done < self.total and self.done * self.STEPS >= self._next * self.total:
            log.info(f"{self.label}: {self.done} of {self.total} episodes")
            self._next = self.done * self.STEPS // self.total + 1

    def close(self) -> None:  # the job's last line (its episodes, its file) says it ended
        pass


def evaluate_job(raw: DictConfig, cfg: Config, job_dir: Path, n_jobs: int, label: str = "evaluate",
                 show_progress: bool = True, overrides: list[str] | None = None,
                 choices: dict | None = None, side_by_side: int = 1) -> int | None:
    """Fly every seed of one config that ``job_dir/episodes.csv`` does not hold yet (see :mod:`wfmon.store.episodes`).

    Args:
        raw, cfg: the job's config, raw and typed.
        job_dir: the job's folder.
        n_jobs: processes for the episodes.
        side_by_side: jobs of a multirun running at once beside this one (the joblib launcher's); with
            ``n_jobs`` it sets each worker's threads (``wfmon.runtime``).
        label: the progress bar's name.
        overrides, choices: the job's Hydra overrides and group choices (its swept keys become columns).

    Returns:
        How many episodes of the job's config the folder holds, or None when a dqn job is skipped for want of
        its policy.
    """
    if not check_policy(cfg):
        log.warning(skip_message(label, cfg))
        return None
    store, digest = EpisodeStore(job_dir), config_hash(raw)
    have = _register(store, digest, raw, overrides or [], choices or {})  # a line being appended is read once whole
    job = Job(cfg, job_dir, digest, swept_columns(raw, overrides or [], choices), os.getpid(),
              max(n_jobs, side_by_side))
    wanted = range(cfg.first_seed, cfg.first_seed + cfg.seeds)
    seeds = [s for s in wanted if s not in have]
    log.debug(f"{label}: config hash {digest}, {len(seeds)} of seeds {wanted.start}-{wanted.stop - 1} to fly, "
              f"{n_jobs} worker(s), into {store.path}")
    bar = _progress(label, cfg.seeds, cfg.seeds - len(seeds), side_by_side, show_progress)
    log.debug(f"{label}: the first episode starts at {time.time():.3f} (epoch s)")  # wfmon bench reads this
    try:
        counts = _run_missing(job, store, seeds, min(n_jobs, max(len(seeds), 1)), len(have), bar)
    finally:  # closed before an error is printed, so that its line is not glued to the bar's
        bar.close()
    if counts["flown"]:
        store.settle()  # the rows in their canonical order, once a job (appended in the order they finished)
    report_flown(cfg.evaluate.flown_file, counts["flown"])
    n = store.count(digest)
    log.info(f"{label}: {n} episodes of config {digest} in {store.path} ({counts['flown']} flown now, "
             f"{cfg.seeds - counts['flown']} already there or flown by another process)")
    return n


def report_flown(path: str, flown: int) -> None:
    """Add a job's own episodes to its command's count in ``path`` (``evaluate.flown_file``: the jobs of a sweep
    run in other processes; nothing where no command asks), so that the command tells its rows from another's."""
    if not path or not flown:
        return
    try:  # a count, not a result: a file that cannot be written costs the command's summary line, not the job
        fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o600)
        try:
            os.write(fd, f"{flown}\n".encode())  # one short write: whole, whatever the jobs beside it write
        finally:
            os.close(fd)
    except OSError as exc:
        log.warning(f"cannot count this job's episodes in {path}: {exc.strerror or exc}")


def flown_by_command(path: Path) -> int:
    """The episodes the jobs of one command flew themselves (:func:`report_flown`)."""
    try:
        return sum(int(line) for line in path.read_text().split() if line.strip().isdigit())
    except OSError:
        return 0


def _register(store: EpisodeStore, digest: str, raw: DictConfig, overrides: list, choices: dict) -> set[int]:
    """Record the job's config beside its rows (once per config) and give the seeds the store holds of it."""
    from wfmon.compose.build import code_version

    have = store.seeds(digest)
    store.register(digest, {"version": code_version(), "overrides": [str(o) for o in overrides],
                            "choices": dict(choices), "config": evaluated_config(raw, enum_to_str=True)})
    store.ensure_file()
    return have


def _progress(label: str, total: int, done: int, side_by_side: int, show: bool):
    """A job's progress bar; one line per update when jobs of a multirun run at once (their bars would redraw
    over each other on one line)."""
    from tqdm import tqdm

    if side_by_side > 1:
        return LineProgress(label, total, done, show)
    return tqdm(total=total, initial=done, desc=label, unit="episode", disable=not show)


def _run_missing(job: Job, store: EpisodeStore, seeds: list[int], workers: int, had: int, bar) -> dict[str, int]:
    """Fly ``seeds`` on ``workers`` processes, then any seed another process claimed and did not store (waiting
    for it, and flying the seed if it died). Counts each seed as ``flown``, ``stored`` (by another) or ``busy``."""
    counts = {"flown": 0, "stored": 0, "busy": 0}
    if workers == 1:
        counts = run_seeds(job, seeds, lambda: bar.update(1))
    else:  # each worker flies, in order, every seed it can claim; the claims share the seeds out (module docstring)
        for part in run_side_by_side(job, seeds, workers, lambda: store.count(job.digest) - had, bar):
            counts = {k: counts[k] + part[k] for k in counts}
    stored = store.seeds(job.digest)
    for seed in [s for s in seeds if s not in stored]:
        status, _ = run_and_store(job, seed, wait=True)
        counts[status] += 1
        bar.update(1)
    return counts


# -- sweeps -------------------------------------------------------------------------------------------------------


def _launcher_jobs(hc) -> int:
    """How many jobs the joblib launcher runs at once (its ``n_jobs``; -1 or unset: every core)."""
    from wfmon.runtime import usable_cores

    n = int(hc.launcher.get("n_jobs", -1) or -1)
    return n if n > 0 else usable_cores()


def evaluate_task(raw: DictConfig) -> None:
    """The Hydra job of ``wfmon evaluate``: one config, its seeds, into the job's output folder.

    A user error ends the job as :class:`~wfmon.errors.JobFailed` (one line, exit status 2 from the CLI)
    instead of a traceback from Hydra.
    """
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    from wfmon.jobs.workers import watch_cli
    from wfmon.logs import failed_file

    watch_cli()
    failed_file()  # a failure another job of this process met is not this job's
    hc = HydraConfig.get()
    out = Path(hc.runtime.output_dir)
    try:
        cfg = to_params(raw)
        # One level of parallelism: under the joblib launcher the jobs run side by side, so episodes do not.
        side_by_side = hc.mode == RunMode.MULTIRUN and "joblib" in str(hc.launcher.get("_target_", ""))
        label = hc.job.override_dirname or "evaluate"
        choices = {k: v for k, v in hc.runtime.choices.items() if not str(k).startswith("hydra")}
        searchpath = [o for o in hc.overrides.hydra if o.startswith(SEARCHPATH)]  # verify recomposes with it
        evaluate_job(raw, cfg, out, 1 if side_by_side else cfg.evaluate.n_jobs, label,
                     side_by_side=_launcher_jobs(hc) if side_by_side else 1,
                     show_progress=not cfg.evaluate.quiet, overrides=[*searchpath, *hc.overrides.task],
                     choices=choices)
    except (UserError, PolicyError) as exc:  # a config, results folder, policy file or plug-in
        raise JobFailed(str(exc)) from None
    except OSError as exc:  # a full disk, a folder made read-only: what was kept, and how to go on
        from wfmon.errors import os_error_message

        raise JobFailed(f"{os_error_message(exc, out)} ({kept(out)})") from None
    log_failure = failed_file()
    if log_failure:  # the log file stopped (a full disk) but every episode went on and was stored
        raise JobFailed(f"{log_failure} ({kept(out)})")


def kept(job_dir: Path) -> str:
    """What a job that failed to write left, in words: its stored episodes and how to go on."""
    try:
        n = EpisodeStore(job_dir).count() if (job_dir / EPISODE_FILE).exists() else 0
    except (OSError, UserError):
        return f"the episodes stored in {job_dir / EPISODE_FILE} are kept; rerun the same command to go on"
    return (f"{n} episode{'s' * (n != 1)} stored in {job_dir / EPISODE_FILE}, none lost; free space and rerun the "
            f"same command to fly only the missing ones")
