"""Which config keys tell one result from another, shared by the commands that write results and the code
that reads them back (light: no pandas, no Hydra).

A config hash covers what an evaluation reads, not :data:`RUN_KEYS` nor :data:`TRAIN_KEYS`; a job's override
is a results column of its own unless a fixed column already shows it (:data:`FIXED_KEYS`).
"""

from __future__ import annotations

RUN_KEYS = ("out_dir", "render", "evaluate", "seeds", "first_seed", "seed", "train", "hydra", "policy_suffix")
"""Top-level config keys left out of an evaluation's config hash: how or where a command runs, what only a
training reads (``train``), and where the profile's policies are found (``policy_suffix``: a dqn job's hash
has the policy's path and bytes)."""
TRAIN_KEYS = ("dqn",)
"""Top-level keys only a training reads (a dqn job flies its policy file's network, hashed by content)."""
FIXED_KEYS = frozenset({"controller", "controller.kind", "filter", "filter.kind", "penalty", "penalty.name",
                        "penalty.over_fire", "camera.error_rate", "profile", "profile_name", "controller.policy",
                        "controller.label"})
"""Overrides that the fixed columns already show (an override of one of these is not a column of its own)."""


def is_column_key(key: str) -> bool:
    """Whether an override of ``key`` (``fire.wind_max``, ``ekf@reward_ekf``) is a results column of its own: it
    changes what is evaluated, not how or where a command runs nor what only a training reads, and no fixed
    column shows it."""
    root = key.split("@")[0].split(".")[0]
    return root not in RUN_KEYS + TRAIN_KEYS and key not in FIXED_KEYS
