"""What identifies a run: one table gives every config key its role, and every list the rest of wfmon uses is
derived from it (light: no pandas, no Hydra; the lowest layer, so that the store's readers use it too).

The roles of a top-level key (:data:`KEYS`; its sub-keys share it, but for ``train``'s, :data:`TRAIN_SUBKEYS`):

- ``EVALUATED``: part of an evaluation's config hash (:func:`wfmon.app.evaluate.config_hash`);
- ``TRAINED``: part of a training's fingerprint (:func:`wfmon.app.train.training_config`), which a checkpoint
  must match to resume;
- neither: where and how a command runs (``RUN``).

Besides: keys added after results were stored, left out of both at their first value (:data:`LATER`, and
:data:`LATER_IN_TRAINING` for the fingerprint alone); the overrides that the fixed results columns already show
(:data:`FIXED_COLUMNS`) and those a figure may leave unlabelled (:data:`NEUTRAL_COLUMNS`). ``tests/test_config.py``
fails when a key of a schema has no role, and checks Hydra's ``exclude_keys`` (the folder names of a multirun's
jobs) against :func:`folder_name_excludes`.
"""

from __future__ import annotations

from enum import Flag, auto
from typing import Any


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
