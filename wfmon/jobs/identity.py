"""What identifies a job, in one place: one table gives every config key its role, and every list the rest of
wfmon uses is derived from it; from it, a job's config hash, a training's fingerprint, run names and the names of
the folders results go to (and read back from).

The roles of a top-level key (:data:`KEYS`; its sub-keys share it, but for ``train``'s, :data:`TRAIN_SUBKEYS`):

- ``EVALUATED``: part of an evaluation's config hash (:func:`config_hash`);
- ``TRAINED``: part of a training's fingerprint (:func:`training_config`), which a checkpoint
  must match to resume;
- neither: where and how a command runs (``RUN``).

Besides: keys added after results were stored, left out of both at their first value (:data:`LATER`, and
:data:`LATER_IN_TRAINING` for the fingerprint alone); the overrides that the fixed results columns already show
(:data:`FIXED_COLUMNS`) and those a figure may leave unlabelled (:data:`NEUTRAL_COLUMNS`). ``tests/test_config.py``
fails when a key of a schema has no role, and checks Hydra's ``exclude_keys`` (the folder names of a multirun's
jobs) against :func:`folder_name_excludes`.
"""

from __future__ import annotations

import functools
import hashlib
import re
from enum import Flag, auto
from pathlib import Path
from typing import TYPE_CHECKING, Any

from omegaconf import DictConfig, OmegaConf

from wfmon.control import flies_network
from wfmon.paths import find_input

if TYPE_CHECKING:
    from wfmon.compose.config import Config


class Role(Flag):
    RUN = 0
    EVALUATED = auto()
    TRAINED = auto()


BOTH = Role.EVALUATED | Role.TRAINED

KEYS: dict[str, Role] = {
    # what a run is, in the order a training's fingerprint first took them
    "fire": BOTH, "aircraft": BOTH, "camera": BOTH, "filter": BOTH, "ekf": BOTH, "reward_ekf": BOTH, "pf": BOTH,
    "penalty": BOTH, "reward": BOTH,
    "dqn": Role.TRAINED,  # a dqn job flies its policy file's network, hashed by the file's bytes
    "time_limit_s": BOTH, "profile_name": BOTH, "fire_model": BOTH, "reward_model": BOTH,
    "controller": Role.EVALUATED,  # a training learns its own controller
    "train": Role.TRAINED,  # but the sub-keys of TRAIN_SUBKEYS that are RUN
    # where and how a command runs
    "out_dir": Role.RUN, "render": Role.RUN, "evaluate": Role.RUN, "seeds": Role.RUN, "first_seed": Role.RUN,
    "seed": Role.RUN, "hydra": Role.RUN,
    "policy_suffix": Role.RUN,  # where the profile's policies are found: a dqn job's hash has the policy itself
}
"""Every top-level config key and its role."""

_T, _R = Role.TRAINED, Role.RUN
TRAIN_SUBKEYS: dict[str, Role] = {
    "name": _T, "envs": _T, "gamma": _T, "lr": _T, "batch_size": _T, "replay_size": _T, "learning_starts": _T,
    "train_every": _T, "target_sync": _T, "eps_start": _T, "eps_end": _T, "eps_decay_samples": _T,
    "init_policy": _T, "double_dqn": _T, "n_step": _T, "reward_scale": _T, "error_rate_range": _T, "seed": _T,
    # where files go (the default name's suffix names the run's folder), how often to save, the thread count, the
    # total length and the validation after the training: they may change on resume
    "run_dir": _R, "policy_dir": _R, "name_suffix": _R, "checkpoint_every": _R, "threads": _R, "device": _R,
    "samples": _R,
    "validate_every": _R, "validation_seeds": _R, "validation_first_seed": _R, "validation_error_rates": _R,
    "log_every": _R, "tensorboard": _R,
    "overwrite": _R,
}
"""Every ``train`` key and its role: TRAINED ones are in a training's fingerprint, RUN ones are not."""

TRAIN_RUN_SUBKEYS = tuple(k for k, role in TRAIN_SUBKEYS.items() if role == Role.RUN)

LATER: dict[tuple[str, ...], Any] = {("fire_model",): None, ("reward_model",): None, ("fire", "width"): 0,
                                     ("fire", "fuel_map"): "", ("fire", "wind_field"): ""}
"""Keys added after results were stored, left out of a job's config hash and a training's fingerprint at these
values, so that those results keep their hash and those runs resume."""

LATER_IN_TRAINING: dict[tuple[str, ...], Any] = {
    ("train", "double_dqn"): False, ("train", "n_step"): 1, ("train", "reward_scale"): 1.0,
    ("train", "error_rate_range"): [],
    ("pf", "resample_without_evidence"): False, ("dqn", "others"): "nearest"}
"""Keys added after runs had been started: left out of a run's fingerprint at these values (the stabilisers off;
the particle filter's resampling waiting for evidence; the nearest other aircraft in the scalars only), so that
such runs resume."""

FIXED_COLUMNS = frozenset({"controller", "controller.kind", "filter", "filter.kind", "penalty", "penalty.name",
                           "penalty.over_fire", "camera.error_rate", "profile", "profile_name", "controller.policy",
                           "controller.label"})
"""Overrides that the fixed columns already show (an override of one of these is not a column of its own)."""

NEUTRAL_COLUMNS = frozenset({"filter.passive_pf", "controller.policy", "controller.label"})
"""Swept keys that leave the simulated setting the paper's (which maps are kept, which policy file flies): a
figure does not split its series by them."""

OURS = ("dqn_wfmon",)
"""Results ``controller`` names of wfmon's own procedures (``train=wfmon``), not the paper's: the extended Fig. 3
and Fig. 6 draw them with legend entries of their own (the headline Fig. 3 shows the paper's series alone), and
``claims.md`` gives them verdicts of their own."""

NOT_IN_FOLDER_NAMES = ("seeds", "first_seed", "evaluate", "hydra")
"""Keys whose overrides do not name a job's folder: how many seeds and where and how it runs (the same command
with more seeds, or more workers, resumes in the same folder)."""


def not_evaluated() -> tuple[str, ...]:
    """Top-level keys left out of an evaluation's config hash."""
    return tuple(k for k, role in KEYS.items() if not role & Role.EVALUATED)


def training_keys() -> tuple[str, ...]:
    """Top-level keys of a training's fingerprint besides ``train``, in their historic order."""
    return tuple(k for k, role in KEYS.items() if role & Role.TRAINED and k != "train")


def is_column_key(key: str) -> bool:
    """Whether an override of ``key`` (``fire.wind_max``, ``ekf@reward_ekf``) is a results column of its own: it
    changes what is evaluated, and no fixed column shows it."""
    root = key.split("@")[0].split(".")[0]
    return bool(KEYS.get(root, Role.EVALUATED) & Role.EVALUATED) and key not in FIXED_COLUMNS


def only_trained(override: str) -> bool:
    """Whether an override (``dqn.conv_filters=8``, ``train=wfmon``, ``+train.lr=1``) sets a key that shapes a
    training alone: an evaluation flies each policy file's own network, so there it would change nothing."""
    key = override.lstrip("+~").split("=")[0].split("@")[0]
    root, _, sub = key.split("/")[0].partition(".")
    if root == "train" and sub:  # where a training writes (train.run_dir) is no training setting
        return TRAIN_SUBKEYS.get(sub.split(".")[0], Role.TRAINED) == Role.TRAINED
    return KEYS.get(root) == Role.TRAINED


def in_folder_name(override: str) -> bool:
    """Whether an override (``fire.wind_max=0.2``, ``hydra/launcher=joblib``) names a job's folder."""
    root = override.split("=")[0].split("/")[0].split(".")[0]
    return root not in NOT_IN_FOLDER_NAMES


def folder_name_excludes(evaluate_keys: list[str]) -> list[str]:
    """Hydra's ``exclude_keys`` for a multirun's folder names: the seeds, every ``evaluate`` key, the launcher's."""
    return ["seeds", "first_seed", *(f"evaluate.{k}" for k in evaluate_keys), "hydra.launcher.n_jobs"]


def drop_later_keys(config: dict, later: dict[tuple[str, ...], Any] = LATER) -> dict:
    """``config`` (a plain dict, changed in place) without the ``later`` keys at their first values."""
    for path, value in later.items():
        *parents, last = path
        node = config
        for part in parents:
            node = node.get(part, {}) if isinstance(node, dict) else {}
        if isinstance(node, dict) and last in node and node[last] == value:
            del node[last]
    return config


# -- a job's hash, its training's fingerprint, run and folder names ---------------------------------------
def config_hash(raw: DictConfig) -> str:
    """A short hash of what a job evaluates (not how or where it runs)."""
    what = evaluated_config(raw)
    policy = find_input(str(what.get("controller", {}).get("policy", "")))
    if flies_network(what.get("controller", {}).get("kind")) and policy is not None:
        what["policy_sha256"] = hashlib.sha256(policy.read_bytes()).hexdigest()  # a retrained policy is new
    # The files a config reads, by their bytes: a regenerated map or a retrained model is new.
    files = [("fire", key) for key in ("fuel_map", "wind_field")]
    if "_target_" in what.get("controller", {}):  # a plug-in's (an SB3 model)
        files += [("controller", key) for key in sorted(what["controller"])]
    for group, key in files:
        value = what.get(group, {}).get(key, "")
        if isinstance(value, str) and value and Path(value).is_file():
            what[f"{group}_{key}_sha256"] = hashlib.sha256(Path(value).read_bytes()).hexdigest()
    return hashlib.sha256(OmegaConf.to_yaml(OmegaConf.create(what)).encode()).hexdigest()[:12]


def evaluated_config(raw: DictConfig, enum_to_str: bool = False) -> dict:
    """The resolved config without the keys that say how or where to run (``enum_to_str``: plain values only)."""
    resolved = OmegaConf.to_container(raw, resolve=True, enum_to_str=enum_to_str)
    return drop_later_keys({k: v for k, v in resolved.items() if k not in not_evaluated()})


def swept_columns(raw: DictConfig, overrides: list[str], choices: dict | None = None) -> dict:
    """The job's overrides of what it evaluates, as ``{column: value}`` (``fire.wind_max: 0.2``).

    A dotted key takes its resolved value; a config group (``fire=default``, ``ekf@reward_ekf=default``) the
    option chosen. Keys that only say how or where to run, and those the fixed columns show, are left out.
    """
    from hydra.core.override_parser.overrides_parser import OverridesParser

    out = {}
    for o in OverridesParser.create().parse_overrides([str(x) for x in overrides]):
        key = override_key(o)
        if not is_column_key(key) or o.is_delete():
            continue
        if choices is not None and key in choices:
            out[key] = choices[key]
            continue
        value = OmegaConf.select(raw, key, default=None)
        if isinstance(value, DictConfig) or value is None:  # a group given without its choices
            out[key] = o.get_value_element_as_str()
        else:
            out[key] = OmegaConf.to_container(value, resolve=True) if OmegaConf.is_config(value) else value
    return {k: as_column(v) for k, v in out.items()}


DEFAULT_ROOT = "outputs/evaluate"


def default_dir(overrides: list[str]) -> str:
    """Where an evaluation given no ``evaluate.dir`` writes: ``outputs/evaluate/<its overrides>``.

    The same command twice lands in the same folder, and so resumes; so does one asking for more seeds (the
    seeds, where and how it runs are not in the name). The overrides are sorted and joined with ``,``; a name
    that needed characters replaced, or is long, ends with a hash of the overrides so that two never meet.
    """
    keep = sorted(str(o) for o in overrides if in_folder_name(str(o)))
    raw = ",".join(keep) or "default"
    safe = "".join(c if c.isalnum() or c in "=,._+-" else "_" for c in raw)
    if safe != raw or len(safe) > 100:
        safe = f"{safe[:80]}-{hashlib.sha256(raw.encode()).hexdigest()[:8]}"
    return f"{DEFAULT_ROOT}/{safe}"


def run_name(cfg: Config) -> str:
    """The training run's name: ``train.name``, or ``dqn_<filter>_<penalty><train.name_suffix><policy_suffix>``
    (the file a dqn job of the same profile flies: ``controller=dqn`` without a suffix, ``controller=dqn_wfmon``
    with ``train=wfmon``'s ``_wfmon``)."""
    return cfg.train.name or f"dqn_{cfg.filter.kind}_{cfg.penalty.name}{cfg.train.name_suffix}{cfg.policy_suffix}"


def policy_file(cfg: Config, name: str) -> Path:
    """Where a training run of this name writes its policy."""
    return Path(cfg.train.policy_dir) / f"{name}.pt"


def multirun_name(cfg: Config, swept: set[str]) -> str:
    """A job's run name in ``wfmon train --multirun``: :func:`run_name`, with ``_s<seed>`` when ``train.seed`` is set
    on the command line and no ``train.name`` is given (so that ``train.seed=0,1,2`` trains three runs, not one
    three times)."""
    if cfg.train.name or "train.seed" not in swept:
        return run_name(cfg)
    return f"{run_name(cfg)}_s{cfg.train.seed}"


def override_keys(overrides: list[str]) -> set[str]:
    """The keys a job's overrides set (``train.seed=1`` -> ``train.seed``)."""
    return {str(o).lstrip("+~").partition("=")[0] for o in overrides}


def fingerprint(config_yaml: str) -> str:
    """A short hash of the config a run was started under."""
    return hashlib.sha256(config_yaml.encode()).hexdigest()[:16]


def training_config(raw: DictConfig) -> str:
    """The parts of the config that shape a training run (not where files go), as YAML: its fingerprint's."""
    keep = {k: OmegaConf.to_container(raw[k], resolve=True) if OmegaConf.is_config(raw[k]) else raw[k]
            for k in training_keys()}
    train = OmegaConf.to_container(raw.train, resolve=True)
    # Where files go, how often to save, the thread count, the total length and the validation after the
    # training may change on resume.
    keep["train"] = {k: v for k, v in train.items() if k not in TRAIN_RUN_SUBKEYS}
    drop_later_keys(keep, {**LATER_IN_TRAINING, **LATER})
    return OmegaConf.to_yaml(OmegaConf.create(keep), resolve=True)


def override_key(override) -> str:
    """A parsed Hydra override's key, without its ``+``/``~`` prefix."""
    return override.get_key_element().lstrip("+~")


def as_column(value):
    """An override's value as a results column holds it (lists and dicts as their text)."""
    return str(value) if isinstance(value, (list, dict)) else value


@functools.lru_cache(maxsize=None)
def folder_overrides(folder: Path) -> dict:
    """A sweep job folder's overrides, read back from its name (Hydra's ``override_dirname``: ``k=v,k=v``).

    Values are typed as Hydra types them (``True``, ``0.1``, ``off`` a string); ``{}`` for a folder whose name is
    not such a list (a single run's ``evaluate.dir``). Cached: ``gather`` asks once per folder and key; callers
    must not change the dict.
    """
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.errors import HydraException

    if "=" not in folder.name:
        return {}
    parser = OverridesParser.create()
    # a value with a slash (``controller.policy=results/policies/x.pt``) made the name a path of folders: join
    # the name with its parents until it reads as overrides
    for depth in range(1, min(len(folder.parts), 8) + 1):
        items = re.split(r",(?=[\w.@+~/-]+=)", "/".join(folder.parts[-depth:]))
        if "=" not in items[0]:
            continue
        try:
            parsed = parser.parse_overrides(items)
        except HydraException:
            return {}
        return {override_key(o): as_column(o.value()) for o in parsed}
    return {}
