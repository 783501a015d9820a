"""The simulated world: a wildfire, N aircraft and their cameras (paper Sec. II).

A plain class with keyword defaults and no configs, files or printing, in the
manner of PettingZoo's ``*_base.py`` modules; the CLI and the harness wrap it.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from wfmon.seeding import Stream, rng_for
from wfmon.sim.aircraft import AircraftParams, AircraftState, apply_actions, fly
from wfmon.sim.camera import CameraParams, CameraRig, Observations
from wfmon.sim.fire import Fire, FireModel, FireParams


class WildfireEnv:
    """Wildfire surveillance by N fixed-wing aircraft with cameras.

    ## Description
    A stochastic wildfire spreads on a ``size x width`` grid of 10 m cells (Eqs.
    1-2), starting from a burning 5 x 5 block at the centre and 30 pre-steps.
    N aircraft fly at constant speed and altitude and photograph the ground with
    four pinhole cameras each. The fire steps every ``fire.step_s`` (2.5 s) of
    simulated time; the aircraft decide every ``aircraft.decision_dt_s`` (0.5 s).

    ## Action Space
    One action per aircraft per decision, ``0`` (bank -5 deg) or ``1`` (+5 deg),
    held for the decision period; an action that would pass the 50 deg limit
    leaves the bank unchanged.

    ## Observation Space
    :class:`~wfmon.sim.camera.Observations`: per aircraft, the cells its cameras saw
    and the observed (noisy) bit of each. The poses are attributes of the env.

    ## Rewards
    None here: the reward belongs to the controllers' training loop.

    ## Episode End
    ``terminated`` when the fire is over: any burning cell is within
    ``fire.edge_margin`` (6) cells of the grid edge, or no cell burns (the fire
    burnt out; nothing is left to watch). ``truncated`` when ``time_limit_s``
    (300 s) of flight have passed first. The fire's end is checked at ``reset``
    and after each fire step, the time limit after each decision.

    Randomness: ``reset(seed)`` derives independent streams for the fire, the
    start poses and the image noise, so the fire and the start poses of a seed
    are the same whatever the aircraft do.
    """

    def __init__(
        self,
        fire: FireParams | None = None,
        aircraft: AircraftParams | None = None,
        camera: CameraParams | None = None,
        time_limit_s: float = 300.0,
        fire_model: Callable[[FireParams, np.random.Generator], FireModel] | None = None,
    ):
        self.fire_params = fire or FireParams()
        self.aircraft_params = aircraft or AircraftParams()
        self.camera_params = camera or CameraParams()
        if time_limit_s <= 0:
            raise ValueError(f"time_limit_s={time_limit_s} must be > 0")
        self.time_limit_s = time_limit_s
        self.cameras = CameraRig(self.camera_params, self.aircraft_params.altitude_m, self.fire_params.cell_m)
        dt = self.aircraft_params.integration_dt_s
        ratio = self.fire_params.step_s / dt
        if abs(ratio - round(ratio)) > 1e-9:
            raise ValueError(f"fire step_s={self.fire_params.step_s} is not a whole number of integration_dt_s={dt}")
        self._fire_every = round(ratio)
        self._limit_ticks = int(np.floor(time_limit_s / dt + 1e-9))
        self.fire_model = fire_model  # called (params, rng) at each reset; None: Fire.sample
        self.fire: FireModel | None = None
        self.aircraft: AircraftState | None = None

    @property
    def n_aircraft(self) -> int:
        return self.aircraft_params.count

    @property
    def time_s(self) -> float:
        """Simulated time since the aircraft started."""
        return self._ticks * self.aircraft_params.integration_dt_s

    def reset(self, seed: int = 0) -> Observations:
        """Start a new episode; returns the first images."""
        self._fire_rng = rng_for(seed, Stream.FIRE)
        self._noise_rng = rng_for(seed, Stream.NOISE)
        self.fire = (self.fire_model or Fire.sample)(self.fire_params, self._fire_rng)
        self.aircraft = AircraftState.sample(self.aircraft_params, self.fire_params.centre_m,
                                             rng_for(seed, Stream.POSES))
        self._ticks = 0
        self.decisions = 0
        self.fire_steps_last = 0
        self.terminated = self._fire_over()
        self.truncated = False  # the time limit passed
        self.done = self.terminated
        return self.observe()

    def _fire_over(self) -> bool:
        """Whether the fire has reached the edge or burnt out (no cell burns)."""
        return bool(self.fire.near_edge()[0]) or not self.burning.any()

    @property
    def burning(self) -> np.ndarray:
        """``(H, W)`` true burning map."""
        return self.fire.burning[0]

    def observe(self) -> Observations:
        """Images of every aircraft at the current poses (draws new noise)."""
        a = self.aircraft
        return self.cameras.observe(a.pos_m, a.heading_rad, a.bank_rad, self.burning, self._noise_rng)

    def step(self, actions: np.ndarray) -> tuple[Observations, bool]:
        """Bank, fly one decision period, advance the fire, take images.

        Args:
            actions: ``(N,)`` of 0 (bank -5 deg) or 1 (+5 deg).

        Returns:
            The images at the new poses, and whether the episode has ended.
        """
        if self.done:
            raise RuntimeError("step() after the episode ended; call reset()")
        a = self.aircraft
        a.bank_rad = apply_actions(a.bank_rad, actions, self.aircraft_params)
        self.aircraft = fly(a, self.aircraft_params)
        before = self._ticks
        self._ticks += self.aircraft_params.substeps
        self.decisions += 1
        fire_steps = self._ticks // self._fire_every - before // self._fire_every
        self.fire_steps_last = fire_steps
        for _ in range(fire_steps):
            self.fire.step(self._fire_rng)
        if fire_steps:  # the fire changes only when it steps
            self.terminated = self._fire_over()
        self.truncated = not self.terminated and self._ticks >= self._limit_ticks
        self.done = self.terminated or self.truncated
        return self.observe(), self.done
