"""A belief filter of one's own: each cell is what the cameras last said of it.

The simplest filter there is, and a baseline for the EKF and the particle filter: no fire model, no noise model.
A cell is believed burning if the most recent image of it said so (a cell imaged several times in one decision
takes the majority); a cell never seen is believed burning only in the fire's start block. Burning cells are
kept burning until an image says otherwise, so the map lags the fire: that lag is what the model-based filters
are for.

Use it (from the repository root)::

    PYTHONPATH=examples/plugins wfmon evaluate hydra.searchpath=[file://examples/plugins/conf] \
        filter=last_seen controller=heuristic
"""

from __future__ import annotations

import numpy as np

from wfmon.sim.camera import Observations
from wfmon.sim.fire import FireParams


class LastSeenFilter:
    """Belief = the last image of each cell (:class:`wfmon.belief.BeliefFilter`).

    Args:
        fire: the grid (passed by wfmon).
        prior: probability that a never-seen cell outside the start block burns.
    """

    name = "last_seen"

    def __init__(self, fire: FireParams, prior: float = 0.0):
        if not 0.0 <= prior <= 1.0:
            raise ValueError(f"prior={prior} must be in [0, 1]")
        self.fire, self.prior = fire, prior
        self.p = np.zeros(fire.shape)

    def reset(self, rng: np.random.Generator) -> None:
        """The prior: the start block burns, every other cell with probability ``prior``."""
        self.p = np.full(self.fire.shape, self.prior)
        self.p[self.fire.start_cells] = 1.0

    def predict(self) -> None:
        """No fire model: the map stays as it was until the next image."""

    def update(self, obs: Observations) -> None:
        """Each imaged cell takes the share of its images that saw fire (1 or 0 for a single image)."""
        if len(obs.cells) == 0:
            return
        cells = obs.cells.astype(np.int64)
        seen = np.bincount(cells, minlength=self.p.size)
        fire = np.bincount(cells, weights=obs.bits.astype(float), minlength=self.p.size)
        flat = self.p.reshape(-1)
        hit = seen > 0
        flat[hit] = fire[hit] / seen[hit]

    def burn_probability(self) -> np.ndarray:
        """``(H, W)`` the share of the last images of each cell that saw fire."""
        return self.p

    def belief(self) -> np.ndarray:
        """``(H, W)`` bool: more than half of the last images saw fire."""
        return self.p > 0.5

    def wind_estimate(self) -> np.ndarray | None:
        """No wind estimate (the wind error is then measured only by a particle filter beside it)."""
        return None
