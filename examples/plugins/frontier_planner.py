"""A frontier-greedy planner: a wfmon controller that lives outside the package.

Each aircraft flies to a cell of the believed fire front, the one that has gone unseen the longest for what it
costs to get there, and the aircraft spread out along the front instead of chasing one cell together. It reads
only what every wfmon controller is given (:class:`wfmon.task.decision.DecisionContext`: the poses, the belief
map and when each cell was last seen), never the true fire.

Use it (from the repository root)::

    PYTHONPATH=examples/plugins wfmon evaluate hydra.searchpath=[file://examples/plugins/conf] \
        controller=frontier

``conf/controller/frontier.yaml`` names this class as its ``_target_``; its other keys are the keyword
arguments below. wfmon also passes ``world`` and ``penalty``, which the constructor asks for by name.
"""

from __future__ import annotations

import numpy as np

from wfmon.sim.aircraft import BANK_DOWN, BANK_UP
from wfmon.task.decision import DecisionContext, World
from wfmon.task.reward import PenaltyParams


def fire_front(burning: np.ndarray) -> np.ndarray:
    """``(H, W)`` bool: believed-burning cells with a 4-neighbour that is not (or the grid's edge)."""
    padded = np.pad(burning, 1, constant_values=False)
    inner = padded[:-2, 1:-1] & padded[2:, 1:-1] & padded[1:-1, :-2] & padded[1:-1, 2:]
    return burning & ~inner


class FrontierPlanner:
    """Frontier-greedy coverage of the believed fire front.

    Every ``replan_s`` seconds, aircraft in turn pick the front cell of the highest score, ``min(time since
    seen, stale_cap_s) - travel_weight * distance / speed`` (seconds), among the cells at least ``separation_m``
    from the cells the aircraft before them picked. Between re-plans each keeps its cell, unless it gets within
    ``arrive_m`` of it. With the over-fire penalty on, an aircraft aims ``standoff_m`` outside its cell (away
    from the believed fire's centroid), so that it watches the front from the unburnt side. Steering is the
    heuristic's: a desired bank of ``gain`` times the heading error, within the bank limit.

    Args:
        world: the grid, the aircraft and the cameras (passed by wfmon).
        penalty: the over-fire penalty (passed by wfmon); the standoff applies only when it is on.
        stale_cap_s, travel_weight, separation_m, standoff_m, arrive_m, replan_s, gain: as above.
    """

    name = "frontier"

    def __init__(self, world: World, penalty: PenaltyParams | None = None, stale_cap_s: float = 60.0,
                 travel_weight: float = 1.0, separation_m: float = 250.0, standoff_m: float = 60.0,
                 arrive_m: float = 40.0, replan_s: float = 5.0, gain: float = 2.0):
        for key, value in (("stale_cap_s", stale_cap_s), ("separation_m", separation_m), ("replan_s", replan_s),
                           ("gain", gain), ("arrive_m", arrive_m)):
            if not value > 0:
                raise ValueError(f"{key}={value} must be > 0")
        if travel_weight < 0 or standoff_m < 0:
            raise ValueError("travel_weight and standoff_m must be >= 0")
        self.world = world
        self.stale_cap_s, self.travel_weight, self.separation_m = stale_cap_s, travel_weight, separation_m
        self.standoff_m = standoff_m if penalty is not None and penalty.over_fire > 0 else 0.0
        self.arrive_m, self.replan_s, self.gain = arrive_m, replan_s, gain
        rows, cols = np.indices(world.fire.shape)
        self._centres = np.stack([(cols + 0.5) * world.fire.cell_m, (rows + 0.5) * world.fire.cell_m], axis=-1)
        self.targets: np.ndarray | None = None
        self._planned_s = -np.inf

    def reset(self, seed: int) -> None:
        """A new episode: no targets yet (the planner is deterministic; ``seed`` is not needed)."""
        self.targets, self._planned_s = None, -np.inf

    def plan(self, ctx: DecisionContext) -> np.ndarray:
        """``(N, 2)`` the point each aircraft flies to."""
        burning = ctx.belief if ctx.belief is not None and ctx.belief.any() else ctx.ever
        n = len(ctx.pos_m)
        if not burning.any():
            return np.broadcast_to(self.world.fire.centre_m, (n, 2)).copy()
        front = fire_front(burning)
        cells = self._centres[front]  # (K, 2)
        stale = np.minimum(ctx.time_s - ctx.last_seen_s[front], self.stale_cap_s)  # never seen: -inf -> cap
        centroid = self._centres[burning].mean(axis=0)
        speed = self.world.aircraft.speed_m_s
        chosen: list[np.ndarray] = []
        out = np.empty((n, 2))
        for i in range(n):
            score = stale - self.travel_weight * np.linalg.norm(cells - ctx.pos_m[i], axis=1) / speed
            for taken in chosen:  # leave the part of the front another aircraft is headed for
                score = np.where(np.linalg.norm(cells - taken, axis=1) < self.separation_m, -np.inf, score)
            k = int(np.argmax(score)) if np.isfinite(score).any() else int(np.argmin(
                np.linalg.norm(cells - ctx.pos_m[i], axis=1)))
            chosen.append(cells[k])
            outward = cells[k] - centroid
            norm = np.linalg.norm(outward)
            out[i] = cells[k] + (self.standoff_m * outward / norm if norm > 1e-9 else 0.0)
        return out

    def act(self, ctx: DecisionContext) -> np.ndarray:
        """``(N,)`` 0 (bank -5 deg) or 1 (+5 deg) for each aircraft."""
        due = self.targets is None or ctx.time_s - self._planned_s >= self.replan_s - 1e-9
        if not due and np.any(np.linalg.norm(self.targets - ctx.pos_m, axis=1) < self.arrive_m):
            due = True
        if due:
            self.targets, self._planned_s = self.plan(ctx), ctx.time_s
        to = self.targets - ctx.pos_m
        error = np.angle(np.exp(1j * (np.arctan2(to[:, 1], to[:, 0]) - ctx.heading_rad)))
        limit = np.deg2rad(self.world.aircraft.bank_limit_deg)
        desired = np.clip(self.gain * error, -limit, limit)
        return np.where(desired > ctx.bank_rad, BANK_UP, BANK_DOWN)
