"""Belief filters: they turn each decision's noisy images into a wildfire belief map.

Every filter has the same small interface (:class:`BeliefFilter`), so the
episode loop, the metrics and the controllers treat them alike.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from wfmon.belief.ekf import EKFBelief, EKFParams
from wfmon.belief.particle import ParticleFilter, PFParams
from wfmon.resolve import call_offering, resolve
from wfmon.sim.camera import Observations
from wfmon.sim.fire import FireParams


@runtime_checkable
class BeliefFilter(Protocol):
    """What every belief filter has, wfmon's and a ``filter`` plug-in's."""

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


class FilterKind(enum.StrEnum):
    none = "none"
    ekf = "ekf"
    pf = "pf"


TARGETS: dict[FilterKind, str | None] = {
    FilterKind.none: None,  # no belief map
    FilterKind.ekf: "wfmon.belief.ekf.EKFBelief.from_config",
    FilterKind.pf: "wfmon.belief.particle.ParticleFilter.from_config",
}
"""Each built-in kind's ``_target_`` (offered ``ekf``, ``pf``, ``fire``, ``error_rate``, ``aircraft`` and ``camera``
by name), as ``wfmon.control.TARGETS`` gives a controller's."""


@dataclass
class FilterChoice:
    """Which filter makes the belief map, and whether a particle filter runs passively beside the EKF."""

    kind: FilterKind = FilterKind.ekf
    passive_pf: bool = True

    key = "filter"  # what wfmon.compose.plugins.build reads of a piece (its Buildable protocol)

    @property
    def target(self) -> str | None:
        """The dotted path that builds the belief filter (None: no belief map)."""
        return TARGETS[self.kind]

    @property
    def kwargs(self) -> dict:
        return {}

    @property
    def offers(self) -> dict:
        return {}

    @property
    def origin(self) -> str:
        return f"filter={self.kind}"

    @property
    def runs_particles(self) -> bool:
        """Whether a particle filter runs, as the belief or beside it."""
        return self.kind == FilterKind.pf or self.passive_pf

    def ekf_count(self, ekf: EKFParams, reward_ekf: EKFParams) -> int:
        """How many EKFs an episode runs (:func:`filters_around`): the belief's, and the reward's unless it is
        the same."""
        is_ekf = self.kind == FilterKind.ekf
        shared = reward_counts_belief(is_ekf, self.kind == FilterKind.none, ekf == reward_ekf)
        return int(is_ekf) + (not shared)


@dataclass
class FilterSet:
    """The filters of one episode.

    Attributes:
        belief: makes the belief map the controller sees and the map error is taken of.
        passive: a particle filter beside the EKF ("EKF + PF"), for its wind estimate.
        reward: the EKF whose map the reward counts (an EKF runs for it in both modes, as in the
            reference; it is the belief EKF itself when both have the same parameters).
    """

    belief: BeliefFilter | None = None
    passive: BeliefFilter | None = None
    reward: BeliefFilter | None = None

    def all(self) -> list[BeliefFilter]:
        """Each filter once."""
        out: list[BeliefFilter] = []
        for f in (self.belief, self.passive, self.reward):
            if f is not None and all(f is not g for g in out):
                out.append(f)
        return out

    def particles(self) -> ParticleFilter | None:
        """The particle filter, whichever role it has."""
        return next((f for f in self.all() if isinstance(f, ParticleFilter)), None)


def reward_counts_belief(is_ekf: bool, is_none: bool, same_params: bool, ekf_reward: bool = True) -> bool:
    """Whether the reward counts the belief's own map, so that no EKF runs for the reward alone: an EKF belief
    with the reward's parameters, no belief filter, or another filter when ``ekf_reward`` is off."""
    return same_params if is_ekf else is_none or not ekf_reward


def filters_around(belief: BeliefFilter | None, passive_pf: bool, pf: PFParams, fire: FireParams,
                   reward_ekf: EKFParams, ekf_reward: bool = True, *, error_rate: float) -> FilterSet:
    """The filters of an episode whose belief map ``belief`` makes (None: none).

    Args:
        passive_pf: run a particle filter beside it for its wind estimate (unless it is one).
        pf, fire: the particle filter's parameters and the grid's; the particle filter's model takes the camera's
            ``error_rate`` into account (:meth:`PFParams.for_camera`).
        reward_ekf: the parameters of the EKF whose map the reward counts: the belief EKF itself when it has them.
        ekf_reward: with a belief filter other than an EKF, run an EKF for the reward (the reference's choice);
            without, the reward counts the belief's map.
    """
    passive = (ParticleFilter(pf.for_camera(error_rate), fire)
               if passive_pf and not isinstance(belief, ParticleFilter) else None)
    is_ekf = isinstance(belief, EKFBelief)
    shared = reward_counts_belief(is_ekf, belief is None, is_ekf and belief.params == reward_ekf, ekf_reward)
    return FilterSet(belief, passive, belief if shared else EKFBelief(reward_ekf, fire))


def make_filters(choice: FilterChoice, ekf: EKFParams, pf: PFParams, fire: FireParams,
                 reward_ekf: EKFParams | None = None, ekf_reward: bool = True, *, error_rate: float) -> FilterSet:
    """The built-in filters ``choice`` names, built from their targets as ``wfmon.compose.build.make_filters_for``
    builds a config's, for code that has no config (benchmarks, tests)."""
    offered = {"ekf": ekf, "pf": pf, "fire": fire, "error_rate": error_rate}
    belief = None if choice.target is None else call_offering(resolve(choice.target), {}, offered)
    return filters_around(belief, choice.passive_pf, pf, fire, reward_ekf or ekf, ekf_reward, error_rate=error_rate)


__all__ = ["BeliefFilter", "EKFBelief", "EKFParams", "FilterChoice", "FilterKind", "FilterSet", "ParticleFilter",
           "PFParams", "TARGETS", "filters_around", "make_filters"]
