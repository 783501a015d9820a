"""The heuristic baseline (paper Sec. VI): fly to the nearest believed fire.

Each aircraft steers toward the nearest believed-burning cell; with the
over-fire penalty on, toward the point ``standoff_m`` short of it on the
aircraft's side, so that it circles the fire at a distance instead of crossing
it. Steering: a desired bank proportional to the heading error, limited to the
bank limit; the action moves the bank toward it. With nothing believed burning
it heads for the fire's start.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from wfmon.bounds import check_bounds
from wfmon.sim.aircraft import BANK_DOWN, BANK_UP
from wfmon.task.decision import DecisionContext, World
from wfmon.task.reward import PenaltyParams


@dataclass
class HeuristicParams:
    standoff_m: float = field(default=120.0, metadata={"min": 0})
    gain: float = field(default=2.0, metadata={"gt": 0})  # desired bank (rad) per rad of heading error

    def __post_init__(self) -> None:
        check_bounds(self)


class HeuristicController:
    name = "heuristic"

    def __init__(self, world: World, params: HeuristicParams | None = None, over_fire_penalty: float = 0.0):
        self.world = world
        self.params = params or HeuristicParams()
        self.standoff_m = self.params.standoff_m if over_fire_penalty > 0 else 0.0
        f = world.fire
        rows, cols = f.shape
        self._x, self._y = np.meshgrid((np.arange(cols) + 0.5) * f.cell_m, (np.arange(rows) + 0.5) * f.cell_m)

    @classmethod
    def from_config(cls, world: World, heuristic: HeuristicParams, penalty: PenaltyParams) -> HeuristicController:
        """``controller=heuristic``'s ``_target_``: its parameters, standing off only under an over-fire penalty."""
        return cls(world, heuristic, penalty.over_fire)

    def reset(self, seed: int) -> None:
        """Deterministic: nothing to reset."""

    def targets(self, ctx: DecisionContext) -> np.ndarray:
        """``(N, 2)`` the point each aircraft steers to."""
        fire = ctx.belief if ctx.belief is not None and ctx.belief.any() else ctx.ever
        if not fire.any():
            return np.broadcast_to(self.world.fire.centre_m, ctx.pos_m.shape).copy()
        xs, ys = self._x[fire], self._y[fire]
        out = np.empty_like(ctx.pos_m)
        for i, (x, y) in enumerate(ctx.pos_m):
            d2 = (xs - x) ** 2 + (ys - y) ** 2
            k = np.argmin(d2)
            nearest = np.array([xs[k], ys[k]])
            away = ctx.pos_m[i] - nearest
            dist = np.sqrt(d2[k])
            out[i] = nearest + (self.standoff_m * away / dist if dist > 1e-9 else 0.0)
        return out

    def act(self, ctx: DecisionContext) -> np.ndarray:
        to = self.targets(ctx) - ctx.pos_m
        error = np.angle(np.exp(1j * (np.arctan2(to[:, 1], to[:, 0]) - ctx.heading_rad)))
        limit = np.deg2rad(self.world.aircraft.bank_limit_deg)
        desired = np.clip(self.params.gain * error, -limit, limit)
        return np.where(desired > ctx.bank_rad, BANK_UP, BANK_DOWN)
