"""The controllers' reward (paper Sec. III; docs/model.md "Reward") and the belief bookkeeping it needs.

Per aircraft per decision,

    r = N_new - proximity_weight exp(-rho / proximity_scale_m) - lambda C_over,

where N_new counts the cells this aircraft's images saw that are newly believed
burning (not yet in the "ever believed burning" map), rho is the distance to
the nearest other aircraft, and C_over counts the cells ever believed burning
within 40 m of the aircraft. lambda is the flying-over penalty of the
``penalty`` config group.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numba
import numpy as np

from wfmon.bounds import check_bounds
from wfmon.errors import UserError
from wfmon.sim.camera import Observations
from wfmon.task.metrics import FLOWN_OVER_RADIUS_M, burning_within_each


@dataclass
class PenaltyParams:
    """The flying-over penalty: one level of the Pareto sweep."""

    name: str = "low"
    over_fire: float = field(default=0.0, metadata={"min": 0})

    def __post_init__(self) -> None:
        check_bounds(self)


@dataclass
class RewardParams:
    """The reward's fixed constants."""

    proximity_weight: float = field(default=1.5, metadata={"min": 0})
    proximity_scale_m: float = field(default=100.0, metadata={"gt": 0})
    over_radius_m: float = field(default=FLOWN_OVER_RADIUS_M, metadata={"gt": 0})

    def __post_init__(self) -> None:
        check_bounds(self)


@dataclass(frozen=True)
class RewardTerms:
    """What one decision's reward is made of, per aircraft (a reward plug-in's input).

    Attributes:
        new_cells: ``(N,)`` distinct cells this aircraft's images saw that are newly believed burning (not yet
            in the reward's "ever believed burning" map).
        nearest_m: ``(N,)`` distance to the nearest other aircraft, m (inf when alone).
        over_cells: ``(N,)`` cells ever believed burning within ``reward.over_radius_m`` (40 m) of the aircraft.
        pos_m: ``(N, 2)`` positions, m. time_s: flight time so far, s.
        ever: ``(H, W)`` bool, cells ever believed burning (after this decision).
        last_seen_s: ``(H, W)`` when each cell was last in an image, s (-inf: never).
    """

    new_cells: np.ndarray
    nearest_m: np.ndarray
    over_cells: np.ndarray
    pos_m: np.ndarray
    time_s: float
    ever: np.ndarray
    last_seen_s: np.ndarray


@runtime_checkable
class RewardFunction(Protocol):
    """A reward of one's own (``reward_model=...``): called at every decision after the first."""

    def __call__(self, terms: RewardTerms) -> np.ndarray:
        """``(N,)`` each aircraft's reward."""


def paper_reward(terms: RewardTerms, reward: RewardParams, penalty: PenaltyParams) -> np.ndarray:
    """The paper's reward: ``N_new - proximity_weight exp(-rho / proximity_scale_m) - lambda C_over``."""
    proximity = reward.proximity_weight * np.exp(-terms.nearest_m / reward.proximity_scale_m)
    return terms.new_cells - proximity - penalty.over_fire * terms.over_cells


def nearest_other_distance(pos_m: np.ndarray) -> np.ndarray:
    """``(N,)`` distance from each aircraft to the nearest other one (inf when alone)."""
    d = np.linalg.norm(pos_m[:, None] - pos_m[None], axis=-1)
    np.fill_diagonal(d, np.inf)
    return d.min(1)


@numba.njit(cache=True, nogil=True)
def _new_cells_seen(new, cells, offsets, stamp):  # pragma: no cover - compiled
    """``(N,)`` distinct newly believed cells among each aircraft's observed cells."""
    n_air = offsets.shape[0] - 1
    out = np.zeros(n_air)
    for a in range(n_air):
        for k in range(offsets[a], offsets[a + 1]):
            s = cells[k]
            if new[s] and stamp[s] != a + 1:
                stamp[s] = a + 1
                out[a] += 1
        for k in range(offsets[a], offsets[a + 1]):
            stamp[cells[k]] = 0
    return out


class BeliefTracker:
    """What the reward and the DQN's image need beyond the belief map itself.

    Attributes:
        ever: ``(H, W)`` cells ever believed burning.
        last_seen_s: ``(H, W)`` time each cell was last in an image (-inf: never).
    """

    def __init__(self, shape: tuple[int, int] | int, cell_m: float, reward: RewardParams, penalty: PenaltyParams,
                 reward_fn: RewardFunction | None = None):
        self.reward, self.penalty, self.cell_m, self.reward_fn = reward, penalty, cell_m, reward_fn
        shape = (shape, shape) if isinstance(shape, int) else tuple(shape)  # an int: a square grid
        self.ever = np.zeros(shape, dtype=bool)
        self.last_seen_s = np.full(shape, -np.inf)
        self._stamp = np.zeros(shape[0] * shape[1], dtype=np.int64)

    def reset(self, belief: np.ndarray | None, obs: Observations, time_s: float) -> None:
        """The first images: they fill the maps but earn nothing."""
        self.ever[:] = False if belief is None else belief
        self.last_seen_s.fill(-np.inf)
        self.last_seen_s.reshape(-1)[obs.cells] = time_s

    def step(self, belief: np.ndarray, obs: Observations, pos_m: np.ndarray, time_s: float) -> np.ndarray:
        """Rewards ``(N,)`` for the images just taken and the belief after them; updates the maps."""
        new = (belief & ~self.ever).reshape(-1)
        n_new = _new_cells_seen(new, obs.cells, obs.offsets, self._stamp)
        self.ever |= belief
        self.last_seen_s.reshape(-1)[obs.cells] = time_s
        over = burning_within_each(self.ever, np.ascontiguousarray(pos_m), self.reward.over_radius_m, self.cell_m)
        terms = RewardTerms(n_new, nearest_other_distance(pos_m), over, pos_m, time_s, self.ever, self.last_seen_s)
        if self.reward_fn is None:
            return paper_reward(terms, self.reward, self.penalty)
        out = np.asarray(self.reward_fn(terms), dtype=float)
        if out.shape != n_new.shape:
            raise UserError(f"reward_model returned shape {out.shape}, not one reward per aircraft {n_new.shape}")
        return out
