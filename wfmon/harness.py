"""The experiment harness: evaluate a configuration over seeds, sweeps of them, and the episodes CSVs.

A *job* is one configuration (controller, filter, penalty, observation error,
...) flown over the seeds ``first_seed .. first_seed + seeds - 1``, the same
for every controller, so all meet the same fires and start poses. Each job
keeps one ``episodes.csv`` (a row per episode), rewritten atomically after each
episode; a rerun skips the (config hash, seed) pairs it already holds, so a
killed sweep resumes and never duplicates a row. Episodes of a job run on
``evaluate.n_jobs`` processes with joblib, unless the job is one of a
multirun's, whose launcher already runs jobs side by side (one level of
parallelism, never both). Rows are sorted by seed, so the CSV is the same
whatever the number of workers (but for ``wall_time_s``).

A sweep file (``sweeps/*.yaml``) lists blocks of overrides, each a product::

    dir: results/quick              # where the jobs' folders go
    overrides: [seeds=2]            # for every job
    sweeps:
      - {controller: random}
      - {controller: heuristic, penalty: "off,high"}
"""

from __future__ import annotations

import hashlib
import itertools
import os
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import DictConfig, OmegaConf

from wfmon.config import Config, ConfigError, compose_config, to_params
from wfmon.files import atomic_write, write_csv

EPISODE_FILE = "episodes.csv"
CONFIG_COLUMNS = ["controller", "filter", "penalty", "over_fire", "error_rate", "profile"]
METRIC_COLUMNS = ["fire_cells_flown_over", "fire_cells_observed", "belief_map_error", "belief_map_error_mean",
                  "wind_error", "wind_error_mean", "passive_map_error", "passive_map_error_mean", "fire_steps",
                  "sim_time_s", "cells_burned_total", "wind_x", "wind_y", "return_mean", "rewarded_false_cells"]
COLUMNS = [*CONFIG_COLUMNS, "seed", *METRIC_COLUMNS, "wall_time_s", "config_hash", "policy"]
REQUIRED_COLUMNS = ["controller", "filter", "penalty", "error_rate", "seed", "fire_cells_flown_over",
                    "fire_cells_observed", "belief_map_error", "belief_map_error_mean", "wind_error",
                    "wind_error_mean", "fire_steps", "sim_time_s", "cells_burned_total", "wind_x", "wind_y",
                    "wall_time_s", "config_hash"]
RUN_KEYS = ("out_dir", "render", "evaluate", "seeds", "first_seed", "seed", "train", "hydra")
"""Config keys that say how or where to run, not what is evaluated: left out of the config hash."""
TRAIN_KEYS = ("dqn",)
"""Config keys only training reads (a dqn job flies its policy file's network, hashed by content): left out too."""


class HarnessError(ValueError):
    """Bad harness input (sweep file, results folder, CSV); the message is one line naming the file."""


def config_hash(raw: DictConfig) -> str:
    """A short hash of what a job evaluates (not how or where it runs)."""
    resolved = OmegaConf.to_container(raw, resolve=True)
    what = {k: v for k, v in resolved.items() if k not in RUN_KEYS + TRAIN_KEYS}
    policy = Path(str(resolved.get("controller", {}).get("policy", "")))
    if resolved.get("controller", {}).get("kind") == "dqn" and policy.is_file():
        what["policy_sha256"] = hashlib.sha256(policy.read_bytes()).hexdigest()  # a retrained policy is new
    return hashlib.sha256(OmegaConf.to_yaml(OmegaConf.create(what)).encode()).hexdigest()[:12]


def episode_row(cfg: Config, seed: int, keep_trace: bool) -> tuple[dict, pd.DataFrame | None, dict | None]:
    """Fly one episode of a config; the CSV row, and for the trace seed its trace and final maps."""
    from wfmon.episode import Trace, run_episode
    from wfmon.experiment import make_controller_for, make_env, make_filters_for

    if str(cfg.controller.kind) == "dqn":
        import torch

        torch.set_num_threads(1)  # two states per forward pass: more threads only contend with the other workers
    start = time.perf_counter()
    env, filters = make_env(cfg), make_filters_for(cfg)
    trace = Trace() if keep_trace else None
    metrics = run_episode(env, make_controller_for(cfg), seed, filters, cfg.reward, cfg.penalty,
                          trace.record if trace is not None else None)
    row = {
        "controller": str(cfg.controller.kind), "filter": str(cfg.filter.kind), "penalty": cfg.penalty.name,
        "over_fire": cfg.penalty.over_fire, "error_rate": cfg.camera.error_rate, "profile": cfg.profile_name,
        "seed": seed, **metrics.as_dict(), "wall_time_s": round(time.perf_counter() - start, 3),
        "policy": cfg.controller.policy if str(cfg.controller.kind) == "dqn" else "",
    }
    if trace is None:
        return row, None, None
    maps = {"burning": env.burning.copy(), "ever_burned": env.fire.burned()[0]}
    for role in ("belief", "passive"):
        f = getattr(filters, role)
        if f is not None:
            maps[role] = f.belief()
    return row, trace.to_frame(), maps


def read_episodes(path: Path) -> pd.DataFrame:
    """One episodes CSV, checked for the harness's columns."""
    try:
        frame = pd.read_csv(path)
    except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise HarnessError(f"cannot read {path}: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}") from exc
    missing = [c for c in REQUIRED_COLUMNS if c not in frame.columns]
    if missing:
        raise HarnessError(f"{path} lacks the columns {', '.join(missing)}")
    return frame


def evaluate_job(raw: DictConfig, cfg: Config, job_dir: Path, n_jobs: int, label: str = "evaluate",
                 show_progress: bool = True) -> pd.DataFrame | None:
    """Fly every seed of one config that ``job_dir/episodes.csv`` does not hold yet.

    Returns:
        The job's rows, or None when a dqn job is skipped for want of its policy.
    """
    from joblib import Parallel, delayed
    from tqdm import tqdm

    if str(cfg.controller.kind) == "dqn" and not Path(cfg.controller.policy).is_file():
        message = (f"no policy {cfg.controller.policy}; train it with "
                   f"`wfmon train filter={cfg.filter.kind} penalty={cfg.penalty.name}`")
        if cfg.evaluate.skip_missing_policy:
            print(f"skipping {label}: {message}", flush=True)
            return None
        from wfmon.controllers.dqn import PolicyError

        raise PolicyError(message)
    job_dir.mkdir(parents=True, exist_ok=True)
    path = job_dir / EPISODE_FILE
    digest = config_hash(raw)
    rows = read_episodes(path) if path.exists() else pd.DataFrame(columns=COLUMNS)
    rows = rows[rows.config_hash.astype(str) == digest] if len(rows) else rows
    have = set(rows.seed.astype(int)) if len(rows) else set()
    seeds = [s for s in range(cfg.first_seed, cfg.first_seed + cfg.seeds) if s not in have]
    records = rows.to_dict("records")
    bar = tqdm(total=cfg.seeds, initial=cfg.seeds - len(seeds), desc=label, unit="episode", disable=not show_progress)
    keep = cfg.evaluate.trace_seed
    tasks = (delayed(episode_row)(cfg, s, s == keep) for s in seeds)
    results = Parallel(n_jobs=min(n_jobs, max(len(seeds), 1)), return_as="generator_unordered", batch_size=1)(tasks)
    for row, trace, maps in results:
        records.append({**row, "config_hash": digest})
        if trace is not None:
            write_csv(trace, job_dir / f"trace_seed{row['seed']}.csv")
            with atomic_write(job_dir / f"maps_seed{row['seed']}.npz", "wb") as handle:
                np.savez_compressed(handle, **maps)
        _write_rows(records, path)
        bar.update(1)
    bar.close()
    if not seeds and not path.exists():
        _write_rows(records, path)
    return pd.read_csv(path)


def _write_rows(records: list[dict], path: Path) -> None:
    frame = pd.DataFrame(records).reindex(columns=COLUMNS).sort_values("seed", kind="stable")
    write_csv(frame, path)


def gather(folder: str | os.PathLike) -> pd.DataFrame:
    """Every episodes CSV under ``folder``, concatenated, each (configuration, seed) once.

    Raises:
        HarnessError: the folder is missing or unreadable, holds no episodes, or a CSV lacks columns.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise HarnessError(f"no results folder {folder}")
    try:
        paths = sorted(folder.rglob(EPISODE_FILE))
    except OSError as exc:
        raise HarnessError(f"cannot read {folder}: {exc.strerror}") from exc
    frames = [read_episodes(p) for p in paths]
    frames = [f for f in frames if len(f)]
    if not frames:
        raise HarnessError(f"no episodes under {folder} (no non-empty {EPISODE_FILE})")
    episodes = pd.concat(frames, ignore_index=True)
    # the same configuration and seed flown in two sweeps (Fig. 3's DQN rows are Fig. 6's 10 % rows) count once
    return episodes.drop_duplicates(["config_hash", "seed"], ignore_index=True)


def t_critical(n: np.ndarray) -> np.ndarray:
    """Two-sided 95 % Student-t quantile for n samples (n - 1 degrees of freedom)."""
    from scipy.stats import t

    n = np.asarray(n, dtype=float)
    out = np.full(n.shape, np.nan)
    ok = n > 1
    out[ok] = t.ppf(0.975, n[ok] - 1)
    return out


def summarise(episodes: pd.DataFrame) -> pd.DataFrame:
    """Mean, standard deviation and 95 % confidence half-width of each metric, per configuration (and policy file)."""
    keys = [c for c in [*CONFIG_COLUMNS, "policy", "config_hash"] if c in episodes.columns]
    metrics = [c for c in METRIC_COLUMNS if c in episodes.columns]
    grouped = episodes.groupby(keys, dropna=False, sort=True)
    out = grouped.size().rename("n").reset_index()
    for m in metrics:
        stats = grouped[m].agg(["mean", "std", "count"]).reset_index(drop=True)
        out[f"{m}_mean"] = stats["mean"].to_numpy()
        out[f"{m}_std"] = stats["std"].to_numpy()
        out[f"{m}_ci95"] = t_critical(stats["count"].to_numpy()) * stats["std"].to_numpy() / np.sqrt(
            stats["count"].to_numpy())
    return out


def export(folder: str | os.PathLike, out: str | os.PathLike) -> tuple[Path, Path, int]:
    """Write every episode under ``folder`` to ``out`` and the per-configuration summary beside it."""
    episodes = gather(folder)
    out = Path(out)
    summary_path = out.with_name(f"{out.stem}_summary{out.suffix or '.csv'}")
    write_csv(episodes, out)
    write_csv(summarise(episodes), summary_path)
    return out, summary_path, len(episodes)


# -- sweeps -------------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Sweep:
    path: Path
    dir: str
    overrides: list[str]
    blocks: list[dict[str, str]]


def load_sweep(path: str | os.PathLike) -> Sweep:
    """Parse a sweep file (see the module docstring)."""
    path = Path(path)
    try:
        data = OmegaConf.to_container(OmegaConf.load(path), resolve=False)
    except FileNotFoundError as exc:
        raise HarnessError(f"no sweep file {path}") from exc
    except Exception as exc:  # yaml and omegaconf raise many types
        raise HarnessError(f"cannot parse sweep file {path}: {str(exc).splitlines()[0]}") from exc
    if not isinstance(data, dict) or not isinstance(data.get("sweeps"), list) or not data["sweeps"]:
        raise HarnessError(f"sweep file {path} needs a non-empty list `sweeps`")
    unknown = set(data) - {"dir", "overrides", "sweeps", "description"}
    if unknown:
        raise HarnessError(f"sweep file {path}: unknown key {sorted(unknown)[0]!r}")
    blocks = []
    for i, block in enumerate(data["sweeps"]):
        if not isinstance(block, dict) or not block:
            raise HarnessError(f"sweep file {path}: sweeps[{i}] must map keys to values")
        blocks.append({str(k): ",".join(map(str, v)) if isinstance(v, list) else str(v) for k, v in block.items()})
    overrides = data.get("overrides") or []
    if not isinstance(overrides, list):
        raise HarnessError(f"sweep file {path}: overrides must be a list of key=value")
    return Sweep(path, str(data.get("dir") or f"outputs/sweeps/{path.stem}"), [str(o) for o in overrides], blocks)


def expand(overrides: list[str]) -> list[list[str]]:
    """The jobs of a multirun: the product of its comma-separated sweep overrides."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    try:
        parsed = OverridesParser.create().parse_overrides(overrides)
    except Exception as exc:
        raise ConfigError(str(exc).splitlines()[0]) from exc
    axes = []
    for o in parsed:
        key = o.get_key_element()
        values = list(o.sweep_string_iterator()) if o.is_sweep_override() else [o.get_value_element_as_str()]
        axes.append([f"{key}={v}" for v in values])
    return [list(combo) for combo in itertools.product(*axes)]


def validate_jobs(overrides: list[str]) -> list[tuple[list[str], Config]]:
    """Compose and check every job of a (multi)run before anything starts; one-line errors."""
    jobs = []
    for job in expand(overrides):
        plain = [o for o in job if not o.startswith(("hydra.", "hydra/"))]
        jobs.append((job, to_params(compose_config(plain))))
    return jobs




def evaluate_task(raw: DictConfig) -> None:
    """The Hydra job of ``wfmon evaluate``: one config, its seeds, into the job's output folder."""
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    hc = HydraConfig.get()
    cfg = to_params(raw)
    # One level of parallelism: under the joblib launcher the jobs run side by side, so episodes do not.
    side_by_side = hc.mode == RunMode.MULTIRUN and "joblib" in str(hc.launcher.get("_target_", ""))
    label = hc.job.override_dirname or "evaluate"
    evaluate_job(raw, cfg, Path(hc.runtime.output_dir), 1 if side_by_side else cfg.evaluate.n_jobs, label,
                 show_progress=not cfg.evaluate.quiet)
