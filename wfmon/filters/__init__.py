"""Belief filters: they turn each decision's noisy images into a wildfire belief map.

Every filter has the same small interface (:class:`BeliefFilter`), so the
episode loop, the metrics and the controllers treat them alike.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from wfmon.camera import Observations
from wfmon.filters.ekf import EKFBelief, EKFParams
from wfmon.filters.particle import ParticleFilter, PFParams
from wfmon.fire import FireParams


class BeliefFilter(Protocol):
    name: str

    def reset(self, rng: np.random.Generator) -> None:
        """Start a new episode (the prior)."""

    def predict(self) -> None:
        """Advance the belief by one fire step."""

    def update(self, obs: Observations) -> None:
        """Fold in one decision's observations."""

    def burn_probability(self) -> np.ndarray:
        """``(H, W)`` probability that each cell burns."""

    def belief(self) -> np.ndarray:
        """``(H, W)`` bool thresholded belief map."""

    def wind_estimate(self) -> np.ndarray | None:
        """``(2,)`` estimated wind, or None for a filter without one."""


class FilterKind(str, enum.Enum):
    none = "none"
    ekf = "ekf"
    pf = "pf"


@dataclass
class FilterChoice:
    """Which filter makes the belief map, and whether a particle filter runs passively beside the EKF."""

    kind: FilterKind = FilterKind.ekf
    passive_pf: bool = True


def make_filters(
    choice: FilterChoice, ekf: EKFParams, pf: PFParams, fire: FireParams
) -> tuple[BeliefFilter | None, BeliefFilter | None]:
    """The belief filter and the passive one (the "EKF + PF" particle filter), either may be None."""
    if choice.kind == FilterKind.pf:
        return ParticleFilter(pf, fire), None
    if choice.kind == FilterKind.ekf:
        return EKFBelief(ekf, fire), ParticleFilter(pf, fire) if choice.passive_pf else None
    return None, ParticleFilter(pf, fire) if choice.passive_pf else None


__all__ = ["BeliefFilter", "EKFBelief", "EKFParams", "FilterChoice", "FilterKind", "ParticleFilter", "PFParams",
           "make_filters"]
