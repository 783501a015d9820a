"""Belief map from N independent one-dimensional EKFs, one per cell (paper Sec. IV).

The fire is taken as static with process noise q, and each cell is observed
directly (its observation Jacobian is 1), so each observation of a cell is

    mu_bar = mu,  sigma_bar = sigma + q,  k = sigma_bar / (sigma_bar + r),
    mu = mu_bar + k (y - h(mu_bar)),  sigma = (1 - k) sigma_bar,

with the paper's ``h(mu_bar) = 1{mu_bar > 0.5}`` (``innovation: indicator``)
or the reference's ``h(mu_bar) = mu_bar`` (``innovation: mean``, with mu
clipped to [0, 1]). Cells that are not observed are not touched. Belief =
``mu > threshold``.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numba
import numpy as np

from wfmon.bounds import check_bounds
from wfmon.sim.camera import Observations
from wfmon.sim.fire import FireParams


class Innovation(enum.StrEnum):
    indicator = "indicator"  # paper: y - 1{mu_bar > 0.5}
    mean = "mean"  # reference: y - mu_bar


@dataclass
class EKFParams:
    """Constants of the per-cell EKF (docs/model.md "EKF belief")."""

    q: float = field(default=0.01, metadata={"min": 0})
    r: float = field(default=0.25, metadata={"gt": 0})
    sigma0: float = field(default=0.1, metadata={"gt": 0})
    mu0: float = field(default=0.0, metadata={"min": 0, "max": 1})
    mu0_start_block: float = field(default=0.0, metadata={"min": 0, "max": 1})
    innovation: Innovation = Innovation.indicator
    clip: bool = False
    threshold: float = field(default=0.5, metadata={"min": 0, "max": 1})

    def __post_init__(self) -> None:
        check_bounds(self)

    @classmethod
    def reference(cls) -> EKFParams:
        """The reference implementation's EKF (``conf/ekf/reference.yaml``): it converges under noise."""
        return cls(sigma0=0.01, mu0_start_block=1.0, innovation=Innovation.mean, clip=True, threshold=0.6)


@numba.njit(cache=True, nogil=True)
def _ekf_update(mu, sigma, cells, bits, q, r, indicator, threshold, clip):  # pragma: no cover - compiled
    """Sequential updates, one per observation; a cell seen twice is updated twice."""
    for k in range(cells.shape[0]):
        s = cells[k]
        m = mu[s]
        v = sigma[s] + q
        gain = v / (v + r)
        predicted = (1.0 if m > threshold else 0.0) if indicator else m
        m += gain * ((1.0 if bits[k] else 0.0) - predicted)
        if clip:
            m = min(max(m, 0.0), 1.0)
        mu[s] = m
        sigma[s] = v - gain * v


class EKFBelief:
    """Per-cell EKF belief map over a ``(H, W)`` grid."""

    name = "ekf"

    def __init__(self, params: EKFParams, fire: FireParams):
        self.params = params
        self.fire_params = fire
        self.mu = np.empty(fire.shape)
        self.sigma = np.empty_like(self.mu)
        self.reset()

    @classmethod
    def from_config(cls, ekf: EKFParams, fire: FireParams) -> EKFBelief:
        """``filter=ekf``'s ``_target_``."""
        return cls(ekf, fire)

    def reset(self, rng: np.random.Generator | None = None) -> None:
        """Prior: mu0 everywhere (mu0_start_block on the start block), variance sigma0."""
        p, f = self.params, self.fire_params
        self.mu.fill(p.mu0)
        self.mu[f.start_cells] = p.mu0_start_block
        self.sigma.fill(p.sigma0)

    def predict(self) -> None:
        """One fire step: the EKF has no fire model, the map is static."""

    def update(self, obs: Observations) -> None:
        """Fold in one decision's observations, aircraft after aircraft."""
        p = self.params
        _ekf_update(self.mu.reshape(-1), self.sigma.reshape(-1), obs.cells, obs.bits, p.q, p.r,
                    p.innovation == Innovation.indicator, p.threshold, p.clip)

    def burn_probability(self) -> np.ndarray:
        """The mean, clipped to [0, 1] for display."""
        return np.clip(self.mu, 0.0, 1.0)

    def belief(self) -> np.ndarray:
        """``(H, W)`` bool: mu > threshold."""
        return self.mu > self.params.threshold

    def wind_estimate(self) -> np.ndarray | None:
        """The EKF has no wind estimate."""
        return None
