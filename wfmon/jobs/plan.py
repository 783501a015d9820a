"""What a command's jobs are before any runs: sweep files and their expansion into jobs, each job composed and
checked before the first starts, and which of them still have seeds to fly (:mod:`wfmon.jobs.evaluate` runs
them). Bad input raises :class:`~wfmon.errors.UserError`; the command line turns it into its one line.

A sweep file (``sweeps/*.yaml``) lists blocks of overrides, each a product::

    dir: results/quick              # where the jobs' folders go
    overrides: [seeds=2]            # for every job
    sweeps:
      - {controller: random}
      - {controller: heuristic, penalty: "off,high"}
"""

from __future__ import annotations

import itertools
import logging
import os
from dataclasses import dataclass
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from wfmon.compose.config import Config, ConfigError, compose_config, to_params
from wfmon.errors import HarnessError, PolicyError, UserError
from wfmon.jobs import identity
from wfmon.paths import COMMITTED_POLICIES, find_input, where_looked
from wfmon.store.episodes import EPISODE_FILE, EpisodeStore

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Sweep:
    """A sweep file read: its results folder, the overrides of every job, and its blocks."""

    path: Path
    dir: str
    overrides: list[str]
    blocks: list[dict[str, str]]


def load_sweep(path: str | os.PathLike) -> Sweep:
    """Parse a sweep file (its format: the module docstring)."""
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


SEARCHPATH = "hydra.searchpath="
"""The one Hydra override that changes what a job is: where config groups are looked up (plug-ins' configs)."""


def validate_jobs(overrides: list[str]) -> list[tuple[list[str], DictConfig, Config]]:
    """Compose and check every job of a (multi)run before anything starts; one-line errors. Each job comes as its
    overrides, its config (without the ``hydra`` node: the job's own, to its :func:`config_hash`), and that config
    typed."""
    from wfmon.compose.build import check_plugins

    jobs = []
    for job in expand(overrides):
        plain = [o for o in job if not o.startswith(("hydra.", "hydra/")) or o.startswith(SEARCHPATH)]
        raw = compose_config(plain)
        cfg = to_params(raw)
        check_plugins(cfg)
        jobs.append((job, raw, cfg))
    return jobs


def stored_seeds(folder: Path) -> dict[str, set[int]]:
    """The seeds stored under ``folder`` of each config hash, over every job's ``episodes.csv``."""
    held: dict[str, set[int]] = {}
    for f in sorted(Path(folder).rglob(EPISODE_FILE)):
        for digest, seeds in EpisodeStore(f.parent).held().items():
            held.setdefault(digest, set()).update(seeds)
    return held


def is_complete(raw: DictConfig, cfg: Config, held: dict[str, set[int]]) -> bool:
    """Whether ``held`` (:func:`stored_seeds`) has every seed of the job already: its launch has nothing to fly.

    The seeds count wherever under the results folder they are stored: a job whose config another folder holds
    (``fire=default`` given or not) is complete, as ``wfmon plot`` and ``export`` read it. A job that does run
    flies what its own folder lacks."""
    wanted = range(cfg.first_seed, cfg.first_seed + cfg.seeds)
    return set(wanted) <= held.get(identity.config_hash(raw), set())


def launches(overrides: list[str], spec: Sweep | None) -> list[list[str]]:
    """The Hydra launches of one ``wfmon evaluate``: a sweep file's blocks (``spec``), one after another, or the
    command's own overrides, in the results folder its overrides name unless it names one."""
    if spec is not None:
        base = [f"evaluate.dir={spec.dir}", "evaluate.skip_missing_policy=true", *spec.overrides]
        return [[*base, *(f"{k}={v}" for k, v in block.items()), *overrides] for block in spec.blocks]
    if not any(o.startswith("evaluate.dir=") for o in overrides):  # the same command, the same folder
        return [[f"evaluate.dir='{identity.default_dir(overrides)}'", *overrides]]  # quoted: it holds = and ,
    return [overrides]


def plans(launches: list[list[str]], sweep: Path | None, multirun: bool, count_wanted: bool) -> tuple[list, int]:
    """Each launch with its jobs, composed and checked (everything a job would fail on, before the first starts
    and before anything is written), whether each job can run (a dqn job without its policy file, which a sweep
    skips, cannot), and the episodes they ask for (``count_wanted``; a job that cannot run asks for none)."""
    plans, wanted = [], 0
    trained = [o for launch in launches for o in launch if identity.only_trained(o)]
    if trained:
        raise UserError(f"{trained[0]}: an evaluation flies each policy file's own network and training settings; "
             f"this key shapes `wfmon train` only")
    for i, launch in enumerate(launches):
        try:
            jobs = validate_jobs(launch)
            if len(jobs) > 1 and sweep is None and not multirun:
                raise UserError("comma-separated overrides sweep several configs: add --multirun")
            # --cfg shows a dqn job's config whether or not its policy exists
            ready = [check_policy(cfg) if count_wanted else True for _, _, cfg in jobs]
        except UserError as exc:
            raise UserError(f"{f'sweep file {sweep}, sweeps[{i}]: ' if sweep is not None else ''}{exc}") from None
        wanted += sum(cfg.seeds for (_, _, cfg), ok in zip(jobs, ready, strict=True) if ok)
        plans.append((launch, jobs, ready))
    return plans, wanted


def pending(plans: list) -> list:
    """The launches with a seed left to fly. A launch whose every job is complete (or, in a sweep, waits for its
    policy) does not start: Hydra would rewrite each job's ``.hydra/`` files for nothing."""
    held: dict[str, dict[str, set[int]]] = {}  # per results folder: its stored seeds, read once

    def complete(raw, cfg) -> bool:
        if cfg.evaluate.dir not in held:
            held[cfg.evaluate.dir] = stored_seeds(Path(cfg.evaluate.dir))
        return is_complete(raw, cfg, held[cfg.evaluate.dir])

    pending = []
    for launch, jobs, ready in plans:
        if not all(complete(raw, cfg) for (_, raw, cfg), ok in zip(jobs, ready, strict=True) if ok):
            pending.append((launch, jobs))
            continue
        for (job, _, cfg), ok in zip(jobs, ready, strict=True):
            if not ok:  # the warning the job would give, under the job's folder name
                label = ",".join(sorted(o for o in job if identity.in_folder_name(o))) or "evaluate"
                log.warning(skip_message(label, cfg))
    return pending


def with_launcher(args: list[str], jobs: int, n_jobs: int) -> list[str]:
    """A sweep's launch: on the joblib launcher (``evaluate.n_jobs`` processes) when it has several jobs or the
    user tuned the launcher, unless the user chose a launcher of their own."""
    tuned = any(a.startswith("hydra.launcher.") for a in args)
    if (jobs == 1 and not tuned) or any(a.startswith("hydra/launcher=") for a in args):
        return args
    return [*args, "hydra/launcher=joblib",
            *([] if any(a.startswith("hydra.launcher.n_jobs=") for a in args) else [f"hydra.launcher.n_jobs={n_jobs}"])]


def training_hint(cfg: Config) -> str:
    """How the missing policy of a dqn job is made: for the default policy, the command that writes that file
    (where it is looked for first); for a labelled controller (``dqn_4ac``, ``dqn_wfmon``) the page of its own
    procedure; for a policy named by hand, nothing ("")."""
    if cfg.controller.label:
        return (f"controller=dqn_{cfg.controller.label}'s policies are trained and promoted as docs/training.md "
                f"says")
    default = Path(COMMITTED_POLICIES) / f"dqn_{cfg.filter.kind}_{cfg.penalty.name}{cfg.policy_suffix}.pt"
    if Path(cfg.controller.policy) != default:
        return ""
    profile = f" profile={cfg.profile_name}" if cfg.policy_suffix else ""
    return (f"train it with `wfmon train filter={cfg.filter.kind} penalty={cfg.penalty.name}{profile} "
            f"train.policy_dir={COMMITTED_POLICIES}`")


def missing_policy(cfg: Config) -> str:
    """The policy a dqn job lacks, where it was looked for, and how it is made (where that is known)."""
    hint = training_hint(cfg)
    return f"{cfg.controller.policy} ({where_looked(cfg.controller.policy)}{'; ' + hint if hint else ''})"


def skip_message(label: str, cfg: Config) -> str:
    """The warning for a dqn job a sweep skips for want of its policy."""
    return f"skipping {label}: no policy {missing_policy(cfg)}"


def check_policy(cfg: Config) -> bool:
    """Whether a job can run: a dqn job needs its policy file (skipped in sweeps, else an error).

    Raises:
        PolicyError: the policy file is missing (outside sweeps), unreadable, or not a policy.
    """
    if not cfg.controller.flies_network:
        return True
    from wfmon.control.dqn import load_policy
    if find_input(cfg.controller.policy) is None:
        if cfg.evaluate.skip_missing_policy:
            return False
        raise PolicyError(f"policy file not found: {missing_policy(cfg)}")
    load_policy(cfg.controller.policy)
    return True
