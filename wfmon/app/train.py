"""``wfmon train``: a DQN trained from a config, its snapshots validated, its policy file and curve written."""

from __future__ import annotations

import contextlib
import functools
import logging
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd
from omegaconf import DictConfig
from tqdm import tqdm

from wfmon.app.monitor import CURVE_COLUMNS, TrainingMonitor
from wfmon.compose.build import (
    code_version,
    make_episode,
    make_training_episodes,
    make_world,
    training_filters,
    with_error_rate,
)
from wfmon.compose.config import Config
from wfmon.compose.plugins import Plugin
from wfmon.control.dqn import DQNController, load_policy, save_policy
from wfmon.errors import UserError
from wfmon.files import atomic_write, check_creatable, write_csv
from wfmon.jobs.identity import fingerprint, multirun_name, override_keys, policy_file, run_name, training_config
from wfmon.learn import validation
from wfmon.learn.figures import plot_training_curve, plot_validation
from wfmon.learn.trainer import Trainer, TrainResult
from wfmon.runtime import configure

log = logging.getLogger(__name__)


def plugin_modules(cfg: Config) -> tuple[str, ...]:
    """The top-level packages of the plug-ins a training's episodes hold (its filter, fire model and reward):
    their classes may be in its checkpoint."""
    specs = [cfg.filter, cfg.fire_model, cfg.reward_model]
    return tuple(sorted({spec.target.partition(".")[0] for spec in specs if isinstance(spec, Plugin)}))


def train_task(raw: DictConfig) -> None:
    """The Hydra job of ``wfmon train --multirun``: one training, resumed from its checkpoint if it has one (as
    when SLURM requeues it). A user error ends the job as :class:`~wfmon.errors.JobFailed` (one line)."""
    from hydra.core.hydra_config import HydraConfig

    from wfmon.compose.config import to_params
    from wfmon.errors import JobFailed, UserError, os_error_message
    from wfmon.logs import failed_file

    failed_file()  # a failure another job of this process met is not this job's
    hc = HydraConfig.get()
    side_by_side = "joblib" in str(hc.launcher.get("_target_", ""))
    try:
        cfg = to_params(raw)
        name = multirun_name(cfg, override_keys(list(hc.overrides.task)))
        if name != run_name(cfg):  # the seed's suffix: a name of its own (else the fingerprint is `wfmon train`'s)
            raw.train.name = cfg.train.name = name
        if policy_file(cfg, name).exists() and not cfg.train.overwrite:
            log.info(f"{name}: already trained ({policy_file(cfg, name)}); skipped")
            return
        result, run_dir, policy = train(raw, cfg, show_progress=not side_by_side and not raw.evaluate.quiet)
    except UserError as exc:
        raise JobFailed(str(exc)) from None
    except OSError as exc:
        raise JobFailed(f"{os_error_message(exc, raw.train.run_dir)} (the run's last checkpoint is kept; rerun the "
                        f"same command to resume from it)") from None
    log.info(f"{name}: {result.samples} samples, {result.episodes} episodes; policy: {policy}")
    log_failure = failed_file()
    if log_failure:  # the job's log stopped (a full disk); the policy above was written
        raise JobFailed(f"{log_failure} (the run finished; its policy is {policy})")


@dataclass
class TrainingRun:
    """What a training run is before its trainer exists: its name, folders, training config (its fingerprint's),
    monitor and the meta its policy files carry."""

    raw: DictConfig
    cfg: Config
    name: str
    run_dir: Path
    policy_path: Path
    config_yaml: str
    monitor: TrainingMonitor
    meta: dict
    bar: Any = None  # the progress bar, made once the trainer knows where it resumes

    @classmethod
    def prepare(cls, raw: DictConfig, cfg: Config) -> TrainingRun:
        """Name the run and check that its budget trains and its policy may be written; nothing is written yet.

        Raises:
            UserError: the budget allows no update (the policy would be the untrained network).
        """
        problem, warning = cfg.train.budget_error(), cfg.train.budget_warning()
        if problem:
            raise UserError(problem)
        if warning:
            log.warning(warning)
        name = run_name(cfg)
        run_dir = Path(cfg.train.run_dir) / name
        policy_path = policy_file(cfg, name)
        check_creatable(policy_path.parent)  # the policy comes at the end: an unusable folder fails now
        if policy_path.exists() and not cfg.train.overwrite:
            raise FileExistsError(17, "a policy of this name exists; train.overwrite=true replaces it, "
                                      "train.name=NEW writes beside it", str(policy_path))
        monitor = TrainingMonitor(run_dir, cfg.train.log_every, cfg.train.tensorboard)
        config_yaml = training_config(raw)
        return cls(raw, cfg, name, run_dir, policy_path, config_yaml, monitor,
                   {"config": config_yaml, "version": code_version(), "name": name})

    def trainer(self, kind: type[Trainer] = Trainer) -> Trainer:
        """This run's trainer: a :class:`~wfmon.learn.trainer.Trainer`, or a subclass of one (the bench's old loop)."""
        cfg = self.cfg
        return kind(cfg.train, cfg.dqn, make_world(cfg), make_training_episodes(cfg), self.run_dir,
                    fingerprint(self.config_yaml), self.progress, self.meta, monitor=self.monitor,
                    trusted_modules=plugin_modules(cfg))

    def progress(self, n: int, status: dict) -> None:
        self.bar.update(n)
        self.bar.set_postfix(episodes=status["episodes"], eps=f"{status['eps']:.3f}", ret=f"{status['return']:.1f}",
                             loss=f"{status['loss']:.3f}", refresh=False)


def train(raw: DictConfig, cfg: Config, show_progress: bool = True) -> tuple[TrainResult, Path, Path]:
    """Train a DQN; resumes from ``<run_dir>/<name>/checkpoint.pt`` if one exists.

    Returns:
        The result, the run folder (curve CSV and PNG, checkpoint) and the policy file.
    """
    run = TrainingRun.prepare(raw, cfg)
    return run_training(run, run.trainer(), show_progress)


def run_training(run: TrainingRun, trainer: Trainer, show_progress: bool = True) -> tuple[TrainResult, Path, Path]:
    """Train ``run`` with ``trainer`` (resumed from its checkpoint), choose its snapshot and write its policy; the
    run folder is held (one process trains a run at a time) from the first read to the policy."""
    with hold_run(run.run_dir):
        try:
            trainer.checkpointer.remove_stale_files()
            return _train(run, trainer, show_progress)
        finally:  # a checkpoint still being written beside the run is finished before the folder is let go
            with contextlib.suppress(Exception):
                trainer.checkpointer.close()


@contextlib.contextmanager
def hold_run(run_dir: Path):
    """Hold the run folder while this process trains the run: an exclusive, non-blocking ``flock`` on
    ``.run.lock`` inside it, which the kernel drops if the process dies, and which is removed when the run ends
    (nobody waits on it, so removing it while held is safe). A folder this made is removed again if the run
    fails before writing into it. Where the system or the file system has no ``flock`` (Windows; a cluster file
    system mounted without it), the run goes on unguarded, with a warning.

    Raises:
        UserError: another process holds it.
    """
    import errno

    existed = run_dir.exists()
    run_dir.mkdir(parents=True, exist_ok=True)
    lock_path = run_dir / ".run.lock"
    fd = None
    try:
        import fcntl

        fd = os.open(lock_path, os.O_RDWR | os.O_CREAT, 0o666)
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except ImportError:
        pass
    except OSError as exc:
        if fd is not None:
            os.close(fd)
            fd = None
        if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
            raise UserError(f"another process is training the run in {run_dir}; wait for it, or set train.name "
                            f"to train another run") from None
        log.warning(f"{run_dir}: cannot lock the run folder ({exc.strerror or exc}); training it unguarded: run "
                    f"one process per run")
    try:
        yield
    except BaseException:
        if not existed and not [p for p in run_dir.iterdir() if p != lock_path]:
            with contextlib.suppress(OSError):
                lock_path.unlink()
                run_dir.rmdir()
        raise
    finally:
        if fd is not None:
            with contextlib.suppress(OSError):
                lock_path.unlink()
            os.close(fd)


def _earlier_run(run_dir: Path) -> list[Path]:
    """The files an earlier run of this folder left that a new run from zero would mix with its own: its snapshots
    (they come only with checkpoints, so a run that has them but no checkpoint lost it)."""
    return sorted((run_dir / "snapshots").glob("*.pt"))


def _set_aside(run_dir: Path) -> Path:
    """Move an earlier run's files into ``run_dir/earlier-<UTC time>/`` (train.overwrite=true starting afresh)."""
    from datetime import datetime, timezone

    aside = run_dir / f"earlier-{datetime.now(timezone.utc).strftime('%Y%m%dT%H%M%SZ')}"
    aside.mkdir()
    for path in run_dir.iterdir():
        if path != aside and not path.name.startswith("earlier-"):
            os.replace(path, aside / path.name)
    return aside


def _train(run: TrainingRun, trainer: Trainer, show_progress: bool = True) -> tuple[TrainResult, Path, Path]:
    cfg, name, run_dir, monitor = run.cfg, run.name, run.run_dir, run.monitor
    if trainer.load_checkpoint():  # first: a bad init policy or checkpoint fails before anything is written
        log.info(f"resumed {name} from {trainer.checkpointer.loaded_from} at {trainer.samples} samples")
    elif _earlier_run(run_dir):
        if not cfg.train.overwrite:
            raise UserError(f"{run_dir} holds an earlier run's snapshots ({len(_earlier_run(run_dir))}) but no "
                            f"checkpoint to resume from; train.overwrite=true sets them aside and trains afresh, "
                            f"train.name=NEW trains beside them")
        log.warning(f"{run_dir}: no checkpoint to resume from; the earlier run's files are set aside in "
                    f"{_set_aside(run_dir)} and this run starts from zero")
    with atomic_write(run_dir / "config.yaml") as handle:
        handle.write(run.config_yaml)
    monitor.start(trainer.curve, trainer.samples)
    log.info(f"training {name}: {run_dir / 'curve.csv'} grows every {cfg.train.log_every} episodes"
             + (f"; TensorBoard: tensorboard --logdir {run_dir / 'tensorboard'}" if cfg.train.tensorboard else ""))
    run.bar = tqdm(total=cfg.train.samples, initial=trainer.samples, desc=f"train {name}", unit="sample",
                   disable=not show_progress, smoothing=0.05, mininterval=0.5)
    try:  # the monitor's last curve rows and TensorBoard events are written whatever ends the run
        try:
            result = trainer.run() if trainer.samples < cfg.train.samples else None
        finally:
            run.bar.close()
        plot_curve(trainer.curve, run_dir)
        network, meta = choose_policy(run, trainer, show_progress)
    finally:
        monitor.close()
    policy = save_policy(run.policy_path, network, cfg.dqn, meta)
    if result is None:  # the run had already reached its samples: nothing trained now
        result = TrainResult(trainer.samples, trainer.updates, trainer.episodes, trainer.curve, trainer.resumed_from)
    for extra in validation.COMPANIONS:
        src = run_dir / extra
        if src.exists():
            with atomic_write(Path(cfg.train.policy_dir) / f"{name}.{extra}", "wb") as handle:
                handle.write(src.read_bytes())
    return result, run_dir, policy


def choose_policy(run: TrainingRun, trainer: Trainer, show_progress: bool) -> tuple:
    """The network to save and its meta: the last one, or the snapshot the validation seeds choose."""
    cfg = run.cfg
    meta = {**run.meta, "samples": trainer.samples, "updates": trainer.updates, "episodes": trainer.episodes}
    if not cfg.train.validate_every:
        return trainer.policy_network, meta
    selection = validate_snapshots(cfg, trainer, run.run_dir, show_progress)
    for samples, mean in zip(selection.table["samples"], selection.table["return_mean"], strict=True):
        run.monitor.validation(int(samples), float(mean))
    network, _, meta = load_policy(selection.path)
    meta = {**meta, "chosen": {"rule": validation.RULE, "samples": selection.samples, "of": trainer.samples,
                               "seeds": [cfg.train.validation_first_seed, cfg.train.validation_seeds],
                               "error_rates": validation_error_rates(cfg)}}
    log.info(f"{run.name}: the snapshot at {selection.samples} samples is the policy ({validation.RULE})")
    return network, meta


def validation_error_rates(cfg: Config) -> list[float]:
    """The image error rates the validation seeds fly at: ``train.validation_error_rates``, or the camera's."""
    return [float(e) for e in cfg.train.validation_error_rates] or [cfg.camera.error_rate]


def validate_snapshots(cfg: Config, trainer: Trainer, run_dir: Path, show_progress: bool = True
                       ) -> validation.Selection:
    """Fly the run's snapshots on the validation seeds and choose one (:mod:`wfmon.learn.validation`).

    ``<run_dir>/validation.csv`` gets the per-seed rows (resumed if there), ``validation_table.csv`` the
    per-snapshot means and ``validation.png`` their figure.
    """
    configure(slot=True, torch_threads=1)  # as an evaluation job: the cores shared, one torch thread per forward

    p = cfg.train
    on_disk = sorted(int(f.stem) for f in (run_dir / "snapshots").glob("*.pt") if f.stem.isdigit())
    wanted = validation.schedule(trainer.samples, p.validate_every)
    # Each scheduled point's snapshot is the first written at or after it (a checkpoint falls on the first
    # vector step past its sample count).
    snapshots = {}
    for point in wanted:
        later = [s for s in on_disk if s >= point]
        snap = later[0] if later else point
        snapshots[snap] = trainer.snapshot_path(snap)
    world = make_world(cfg)
    choice = training_filters(cfg)

    @functools.lru_cache(maxsize=1)  # the seeds of one snapshot come one after another
    def load(path: Path) -> DQNController:
        return DQNController.load(path, world)

    def episode(path: Path, seed: int, error_rate: float) -> dict:
        c = with_error_rate(cfg, error_rate)
        return make_episode(c, choice).run(load(path), seed).as_dict()

    seeds = range(p.validation_first_seed, p.validation_first_seed + p.validation_seeds)
    rates = validation_error_rates(cfg)
    with tqdm(total=len(snapshots) * len(seeds) * len(rates), desc=f"validate {run_dir.name}", unit="episode",
              disable=not show_progress) as bar:
        selection = validation.select_snapshot(snapshots, episode, seeds, rates, run_dir / "validation.csv",
                                               bar.update, camera_rate=cfg.camera.error_rate)
    table = selection.table.assign(chosen=lambda t: t["samples"] == selection.samples)
    write_csv(table, run_dir / "validation_table.csv")
    plot_validation(table, run_dir / "validation.png", title=f"{run_dir.name}: {validation.RULE}",
                    rows=selection.rows)
    return selection


def plot_curve(curve: list[dict], run_dir: Path) -> Path | None:
    """``curve.png`` (return and loss against samples) from the curve the monitor writes as ``curve.csv``."""
    if not curve:
        return None
    return plot_training_curve(pd.DataFrame(curve, columns=CURVE_COLUMNS), run_dir / "curve.png")
