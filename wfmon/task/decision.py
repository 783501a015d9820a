"""What every controller shares: the decision context and the ``Controller`` protocol."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from wfmon.sim.aircraft import AircraftParams
from wfmon.sim.camera import CameraParams
from wfmon.sim.fire import FireParams


@dataclass(frozen=True)
class World:
    """The constants a controller may know: the grid, the aircraft and the cameras."""

    fire: FireParams
    aircraft: AircraftParams
    camera: CameraParams


@dataclass(frozen=True)
class DecisionContext:
    """What the controllers see at a decision instant (never the true fire).

    Attributes:
        pos_m: ``(N, 2)``; heading_rad, bank_rad: ``(N,)``.
        time_s: flight time so far.
        belief: ``(H, W)`` bool, the controller's belief map (None without a filter).
        ever: ``(H, W)`` cells ever believed burning in the reward's map (the cells the penalty counts).
        last_seen_s: ``(H, W)`` time each cell was last in an image (-inf: never).
        belief_ever: ``(H, W)`` cells ever believed burning in the controller's own map (None without one).
    """

    pos_m: np.ndarray
    heading_rad: np.ndarray
    bank_rad: np.ndarray
    time_s: float
    belief: np.ndarray | None
    ever: np.ndarray
    last_seen_s: np.ndarray
    belief_ever: np.ndarray | None = None


@runtime_checkable
class Controller(Protocol):
    """Chooses one bank action (0: -5 deg, 1: +5 deg) per aircraft at each decision.

    What a ``controller`` plug-in's object must have (its methods are what :func:`wfmon.compose.plugins.build`
    checks); results name a controller by its config (``ControllerParams.results_name``, a plug-in's ``name``)."""

    def reset(self, seed: int) -> None:
        """Start an episode; ``seed`` is the episode's seed (the controller's own stream is derived from it)."""

    def act(self, ctx: DecisionContext) -> np.ndarray:
        """``(N,)`` actions."""
