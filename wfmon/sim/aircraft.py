"""Fixed-wing aircraft kinematics, batched over aircraft (paper Sec. II-B).

``x' = v cos(psi)``, ``y' = v sin(psi)``, ``psi' = g tan(phi) / v``, integrated
with explicit Euler steps. Heading psi is counter-clockwise from east; positive
bank phi is a left turn.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numba
import numpy as np

from wfmon.bounds import check_bounds

BANK_DOWN, BANK_UP = 0, 1
"""The two actions: change the bank by -bank_step_deg or +bank_step_deg."""


@dataclass
class AircraftParams:
    """Constants of the aircraft model (docs/model.md "Aircraft")."""

    count: int = field(default=2, metadata={"min": 1})
    speed_m_s: float = field(default=20.0, metadata={"gt": 0})
    gravity_m_s2: float = field(default=9.81, metadata={"gt": 0})
    altitude_m: float = field(default=200.0, metadata={"gt": 0})
    bank_step_deg: float = field(default=5.0, metadata={"gt": 0})
    bank_limit_deg: float = field(default=50.0, metadata={"min": 0, "max": 89})
    integration_dt_s: float = field(default=0.1, metadata={"gt": 0})
    decision_dt_s: float = field(default=0.5, metadata={"gt": 0})
    start_distance_min_m: float = field(default=150.0, metadata={"min": 0})
    start_distance_max_m: float = field(default=300.0, metadata={"min": 0})

    def __post_init__(self) -> None:
        check_bounds(self)
        if self.start_distance_min_m > self.start_distance_max_m:
            raise ValueError("start_distance_min_m is above start_distance_max_m")
        substeps = self.decision_dt_s / self.integration_dt_s
        if abs(substeps - round(substeps)) > 1e-9 or round(substeps) < 1:
            raise ValueError(
                f"decision_dt_s={self.decision_dt_s} is not a whole number of "
                f"integration_dt_s={self.integration_dt_s}"
            )

    @property
    def substeps(self) -> int:
        """Euler steps per decision."""
        return round(self.decision_dt_s / self.integration_dt_s)

    def turn_rate_rad_s(self, bank_rad: np.ndarray) -> np.ndarray:
        """``psi' = g tan(phi) / v``."""
        return self.gravity_m_s2 * np.tan(bank_rad) / self.speed_m_s


@dataclass
class AircraftState:
    """Poses of N aircraft: ``pos_m`` (N, 2), ``heading_rad`` (N,), ``bank_rad`` (N,)."""

    pos_m: np.ndarray
    heading_rad: np.ndarray
    bank_rad: np.ndarray

    @classmethod
    def sample(cls, params: AircraftParams, centre_m: np.ndarray, rng: np.random.Generator) -> AircraftState:
        """Start poses: U(min, max) metres from the fire centre at a uniform bearing, uniform heading, level."""
        n = params.count
        distance = rng.uniform(params.start_distance_min_m, params.start_distance_max_m, n)
        bearing = rng.uniform(-np.pi, np.pi, n)
        heading = rng.uniform(-np.pi, np.pi, n)
        pos = np.asarray(centre_m, dtype=float) + distance[:, None] * np.stack([np.cos(bearing), np.sin(bearing)], 1)
        return cls(pos, heading, np.zeros(n))

    def copy(self) -> AircraftState:
        return AircraftState(self.pos_m.copy(), self.heading_rad.copy(), self.bank_rad.copy())


def apply_actions(bank_rad: np.ndarray, actions: np.ndarray, params: AircraftParams) -> np.ndarray:
    """New bank angles: +-bank_step; an action that would pass the limit leaves the bank unchanged."""
    step = np.deg2rad(params.bank_step_deg)
    new = bank_rad + np.where(np.asarray(actions) == BANK_UP, step, -step)
    limit = np.deg2rad(params.bank_limit_deg) + 1e-9
    return np.where(np.abs(new) <= limit, new, bank_rad)


@numba.njit(cache=True, nogil=True)
def arc(x, y, psi, bank, steps, dt_s, speed_m_s, gravity_m_s2):  # pragma: no cover - compiled
    """One aircraft's pose after ``steps`` explicit Euler steps of ``dt_s`` at constant ``bank``: the
    kinematics kernel of the simulation and of the receding horizon's rollouts (heading not wrapped)."""
    omega = gravity_m_s2 * np.tan(bank) / speed_m_s
    for _ in range(steps):
        x += speed_m_s * dt_s * np.cos(psi)
        y += speed_m_s * dt_s * np.sin(psi)
        psi += omega * dt_s
    return x, y, psi


@numba.njit(cache=True, nogil=True)
def _euler(pos_m, heading_rad, bank_rad, steps, dt_s, speed_m_s, gravity_m_s2):  # pragma: no cover - compiled
    pos, heading = pos_m.copy(), heading_rad.copy()
    for a in range(heading.shape[0]):
        x, y, psi = arc(pos[a, 0], pos[a, 1], heading[a], bank_rad[a], steps, dt_s, speed_m_s, gravity_m_s2)
        pos[a, 0], pos[a, 1] = x, y
        heading[a] = (psi + np.pi) % (2 * np.pi) - np.pi
    return pos, heading


def fly(state: AircraftState, params: AircraftParams, substeps: int | None = None) -> AircraftState:
    """Integrate the kinematics over one decision period at constant bank (explicit Euler).

    Args:
        state: poses at the start of the period.
        params: aircraft constants.
        substeps: Euler steps of ``integration_dt_s`` to take (default: one decision period).

    Returns:
        The poses at the end of the period (heading wrapped to [-pi, pi)); ``state`` is not modified.
    """
    n = params.substeps if substeps is None else substeps
    pos, heading = _euler(np.asarray(state.pos_m, dtype=float), np.asarray(state.heading_rad, dtype=float),
                          np.asarray(state.bank_rad, dtype=float), n, params.integration_dt_s,
                          params.speed_m_s, params.gravity_m_s2)
    return AircraftState(pos, heading, state.bank_rad.copy())
