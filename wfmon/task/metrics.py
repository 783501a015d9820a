"""The paper's four metrics per episode (Sec. VII; docs/model.md "Metrics"), both aircraft together.

- ``fire_cells_flown_over``: at decision instants sampled every 0.5 s of
  simulated time, the truly burning cells whose centres lie within 40 m
  (horizontally) of each aircraft, summed over instants and aircraft.
- ``fire_cells_observed``: distinct cells seen by a camera while truly burning.
- ``belief_map_error``: Hamming distance between the thresholded belief and the
  true burning map at the end (``belief_map_error_mean``: its mean over the
  decision instants).
- ``wind_error``: norm of the estimated minus the true wind at the end (and
  its mean), from the particle filter (passive beside the EKF).

Alongside: the map error of the particle filter run passively beside the EKF
(the paper's "EKF + PF" curve), fire steps, flight time, cells burned, the true wind, the
episode's return (the reward summed over decisions, averaged over aircraft), and
``rewarded_false_cells``: cells the reward's map came to believe burning that never burned
(false alarms that were paid for).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numba
import numpy as np

from wfmon.sim.camera import Observations
from wfmon.sim.world import WildfireEnv

FLOWN_OVER_RADIUS_M = 40.0
SAMPLE_PERIOD_S = 0.5


@numba.njit(cache=True, nogil=True)
def _burning_within(burning, pos_m, radius_m, cell_m):  # pragma: no cover - compiled
    """Burning cells whose centres are within ``radius_m`` of each position, summed."""
    n_rows, n_cols = burning.shape
    reach = int(radius_m / cell_m) + 1
    total = 0
    for a in range(pos_m.shape[0]):
        x, y = pos_m[a, 0], pos_m[a, 1]
        col, row = int(np.floor(x / cell_m)), int(np.floor(y / cell_m))
        for r in range(max(row - reach, 0), min(row + reach, n_rows - 1) + 1):
            for c in range(max(col - reach, 0), min(col + reach, n_cols - 1) + 1):
                dx, dy = (c + 0.5) * cell_m - x, (r + 0.5) * cell_m - y
                if burning[r, c] and dx * dx + dy * dy <= radius_m * radius_m:
                    total += 1
    return total


@numba.njit(cache=True, nogil=True)
def burning_within_each(burning, pos_m, radius_m, cell_m):  # pragma: no cover - compiled
    """``(N,)`` burning cells within ``radius_m`` of each position."""
    out = np.zeros(pos_m.shape[0], dtype=np.int64)
    for a in range(pos_m.shape[0]):
        out[a] = _burning_within(burning, pos_m[a : a + 1], radius_m, cell_m)
    return out


@dataclass(frozen=True)
class EpisodeMetrics:
    """One episode's metrics: one row of the harness's CSV, its columns in this order (NaN: not measured)."""

    fire_cells_flown_over: int
    fire_cells_observed: int
    belief_map_error: float
    belief_map_error_mean: float
    wind_error: float
    wind_error_mean: float
    passive_map_error: float
    passive_map_error_mean: float
    fire_steps: int
    sim_time_s: float
    cells_burned_total: int
    wind_x: float
    wind_y: float
    return_mean: float
    rewarded_false_cells: float

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


class MetricsRecorder:
    """Accumulates the metrics over an episode; call :meth:`record` at every decision instant."""

    def __init__(self, env: WildfireEnv):
        self.env = env
        dt = env.aircraft_params.decision_dt_s
        self._sample_every = max(1, round(SAMPLE_PERIOD_S / dt))
        rows, cols = env.fire_params.shape
        self._observed = np.zeros(rows * cols, dtype=bool)
        self._flown_over = 0
        self._map_errors: list[int] = []
        self._passive_errors: list[int] = []
        self._wind_errors: list[float] = []

    def record(self, obs: Observations, belief: np.ndarray | None, wind: np.ndarray | None,
               passive: np.ndarray | None = None) -> None:
        """One decision instant: the images just taken, the beliefs and wind estimate after them.

        ``passive`` is the map of the particle filter run beside the EKF ("EKF + PF").
        """
        env = self.env
        burning = env.burning
        if env.decisions % self._sample_every == 0:
            self._flown_over += _burning_within(burning, env.aircraft.pos_m, FLOWN_OVER_RADIUS_M,
                                                env.fire_params.cell_m)
        self._observed[obs.cells[burning.reshape(-1)[obs.cells]]] = True
        if belief is not None:
            self._map_errors.append(int(np.count_nonzero(belief != burning)))
        if passive is not None:
            self._passive_errors.append(int(np.count_nonzero(passive != burning)))
        if wind is not None:
            self._wind_errors.append(float(np.linalg.norm(np.asarray(wind) - env.fire.wind[0])))

    def result(self, return_mean: float = float("nan"), rewarded: np.ndarray | None = None) -> EpisodeMetrics:
        """The episode's metrics; ``rewarded`` is the reward's map of cells ever believed burning."""
        env = self.env
        maps, winds = self._map_errors, self._wind_errors
        return EpisodeMetrics(
            fire_cells_flown_over=int(self._flown_over),
            fire_cells_observed=int(self._observed.sum()),
            belief_map_error=float(maps[-1]) if maps else float("nan"),
            belief_map_error_mean=float(np.mean(maps)) if maps else float("nan"),
            wind_error=winds[-1] if winds else float("nan"),
            wind_error_mean=float(np.mean(winds)) if winds else float("nan"),
            fire_steps=int(env.fire.steps),
            sim_time_s=float(env.time_s),
            cells_burned_total=int(env.fire.burned()[0].sum()),
            wind_x=float(env.fire.wind[0, 0]),
            wind_y=float(env.fire.wind[0, 1]),
            return_mean=return_mean,
            passive_map_error=float(self._passive_errors[-1]) if self._passive_errors else float("nan"),
            passive_map_error_mean=float(np.mean(self._passive_errors)) if self._passive_errors else float("nan"),
            rewarded_false_cells=float(np.count_nonzero(rewarded & ~env.fire.burned()[0])) if rewarded is not None
            else float("nan"),
        )
