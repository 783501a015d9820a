"""The receding-horizon baseline (paper Sec. VI): plan T decisions, fly t of them, plan again.

The plan for one aircraft is a sequence of T bank actions (T = 20 decisions,
10 s; the first t = 5 are flown). The paper does not state the objective; two
are implemented, each with the same search:

``receding_horizon`` (coverage): the value of a plan, on the current belief
held fixed, is the sum over the cells its camera footprints first cover of
``min(1, (now - last seen) / 30 s)`` for cells within two cells of the
believed fire (zero elsewhere), so stale parts of the front pay more; less the
DQN's proximity penalty to the other aircraft's planned poses and ``lambda``
times the cells ever believed burning within 40 m of each pose.

``receding_horizon_reward`` (the DQN's reward): the same, but a cell's worth
is the DQN's observation reward expected under the belief's own forecast:
the probability that covering it at plan step k finds it newly believed
burning. A cell already in the ever-believed map is worth 0 (the reward pays
a cell once); one the controller's belief holds burning but the map does not
yet, 1; any other, the probability that the believed fire ignites it by then,
``1 - (1 - rho)^m``, with ``rho`` Eq. 2's ignition probability from the
believed-burning cells in calm air (the belief carries no wind) and ``m`` the
fire steps (2.5 s each) until step k. Its value is thus the DQN's reward,
summed over the horizon: expected new cells, less proximity, less ``lambda``
times the cells flown over.

Plans are optimised by coordinate descent with random restarts: each sweep
evaluates every single-action flip of the current plan as one batch of
trajectories (a numba kernel rolls out the kinematics and stamps each pose's
footprint), takes the best flip if it improves the plan, and stops when none
does. Aircraft are planned one after the other; the cells an earlier aircraft's
plan covers are worth nothing to the next.

Footprints come from :func:`wfmon.sim.camera.footprint_masks` once per bank angle:
the covered cells' offsets in the aircraft's frame, thinned to every
``template_stride``-th cell (each then stands for stride^2 cells), rotated and
shifted to each planned pose.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numba
import numpy as np

from wfmon.bounds import check_bounds
from wfmon.seeding import Stream, rng_for
from wfmon.sim.aircraft import arc
from wfmon.sim.camera import footprint_masks
from wfmon.sim.fire import Ignition, ignition_probability, spread_kernel
from wfmon.task.decision import DecisionContext, World
from wfmon.task.reward import PenaltyParams, RewardParams


@dataclass
class RecedingHorizonParams:
    horizon: int = field(default=20, metadata={"min": 1})
    execute: int = field(default=5, metadata={"min": 1})
    restarts: int = field(default=5, metadata={"min": 1})
    max_sweeps: int = field(default=50, metadata={"min": 1})
    stale_s: float = field(default=30.0, metadata={"gt": 0})  # a cell seen this long ago is worth a full cell
    front_cells: int = field(default=2, metadata={"min": 0})  # value cells within this many cells of the believed fire
    template_stride: int = field(default=2, metadata={"min": 1})

    def __post_init__(self) -> None:
        check_bounds(self)
        if self.execute > self.horizon:
            raise ValueError(f"execute={self.execute} is longer than horizon={self.horizon}")


@numba.njit(cache=True, nogil=True)
def _evaluate(plans, start, kin, templates, counts, bank_lo, weight, blocked, over, other, penalty, stamp,
              tag0):  # pragma: no cover
    """Values ``(C,)`` and poses ``(C, T, 3)`` of candidate plans ``(C, T)`` for one aircraft.

    ``weight`` is ``(K, H*W)``: a cell first covered at plan step k is worth ``weight[min(k, K - 1)]``.
    ``start`` = (x, y, heading, bank); ``kin`` = (substeps, dt, speed, g, bank_step, bank_limit, cell_m);
    ``penalty`` = (lambda, proximity weight, proximity scale). ``stamp`` marks the cells each
    candidate has counted, with tags from ``tag0 + 1``.
    """
    n_cand, horizon = plans.shape
    substeps, dt, speed, g = int(kin[0]), kin[1], kin[2], kin[3]
    step, limit, cell_m = kin[4], kin[5], kin[6]
    n_rows, n_cols = over.shape[0], over.shape[1]
    last_row = weight.shape[0] - 1
    values = np.zeros(n_cand)
    poses = np.empty((n_cand, horizon, 3))
    for c in range(n_cand):
        x, y, psi, bank = start[0], start[1], start[2], start[3]
        tag = tag0 + c + 1
        value = 0.0
        for k in range(horizon):
            new = bank + (step if plans[c, k] == 1 else -step)
            if abs(new) <= limit + 1e-9:
                bank = new
            x, y, psi = arc(x, y, psi, bank, substeps, dt, speed, g)
            poses[c, k, 0], poses[c, k, 1], poses[c, k, 2] = x, y, psi
            j = int(np.round((bank - bank_lo) / step))
            wk = weight[min(k, last_row)]
            cp, sp = np.cos(psi), np.sin(psi)
            for m in range(counts[j]):
                dx, dy = templates[j, m, 0], templates[j, m, 1]
                col = int(np.floor((x + dx * cp - dy * sp) / cell_m))
                row = int(np.floor((y + dx * sp + dy * cp) / cell_m))
                if row < 0 or row >= n_rows or col < 0 or col >= n_cols:
                    continue
                cell = row * n_cols + col
                if stamp[cell] == tag or blocked[cell]:
                    continue
                stamp[cell] = tag
                value += wk[cell]
            row, col = int(np.floor(y / cell_m)), int(np.floor(x / cell_m))
            if 0 <= row < n_rows and 0 <= col < n_cols:
                value -= penalty[0] * over[row, col]
            if other.shape[0] > 0:
                rho = np.sqrt((x - other[k, 0]) ** 2 + (y - other[k, 1]) ** 2)
                value -= penalty[1] * np.exp(-rho / penalty[2])
        values[c] = value
    return values, poses


def _dilate(mask: np.ndarray, radius: int) -> np.ndarray:
    out = mask.copy()
    padded = np.pad(mask, radius)
    rows, cols = mask.shape
    for i in range(2 * radius + 1):
        for j in range(2 * radius + 1):
            out |= padded[i : i + rows, j : j + cols]
    return out


def _within_radius_counts(mask: np.ndarray, radius_m: float, cell_m: float) -> np.ndarray:
    """For each cell, how many ``mask`` cells have centres within ``radius_m`` of its centre."""
    reach = int(radius_m // cell_m)
    padded = np.pad(mask.astype(np.int32), reach)
    rows, cols = mask.shape
    out = np.zeros(mask.shape, dtype=np.float64)
    for i in range(-reach, reach + 1):
        for j in range(-reach, reach + 1):
            if (i * i + j * j) * cell_m**2 <= radius_m**2:
                out += padded[reach + i : reach + i + rows, reach + j : reach + j + cols]
    return out


OBJECTIVES = ("coverage", "reward")


class RecedingHorizonController:
    name = "receding_horizon"

    def __init__(self, world: World, params: RecedingHorizonParams | None = None,
                 penalty: PenaltyParams | None = None, reward: RewardParams | None = None,
                 objective: str = "coverage"):
        if objective not in OBJECTIVES:
            raise ValueError(f"objective={objective!r} must be one of {OBJECTIVES}")
        self.objective = objective
        self.name = "receding_horizon" if objective == "coverage" else "receding_horizon_reward"
        self.world = world
        self.params = params or RecedingHorizonParams()
        self.penalty = penalty or PenaltyParams()
        self.reward = reward or RewardParams()
        a, f = world.aircraft, world.fire
        self._kin = np.array([a.substeps, a.integration_dt_s, a.speed_m_s, a.gravity_m_s2,
                              np.deg2rad(a.bank_step_deg), np.deg2rad(a.bank_limit_deg), f.cell_m])
        self._templates, self._counts, self._bank_lo = self._footprint_templates()
        self._stamp = np.zeros(f.shape[0] * f.shape[1], dtype=np.int64)
        self._tag = 0
        self._rng = np.random.default_rng(0)
        self.sweep_values: list[list[float]] = []

    @classmethod
    def from_config(cls, world: World, receding_horizon: RecedingHorizonParams, penalty: PenaltyParams,
                    reward: RewardParams) -> RecedingHorizonController:
        """``controller=receding_horizon``'s ``_target_``: the search on the cells its footprints cover."""
        return cls(world, receding_horizon, penalty, reward)

    @classmethod
    def on_reward(cls, world: World, receding_horizon: RecedingHorizonParams, penalty: PenaltyParams,
                  reward: RewardParams) -> RecedingHorizonController:
        """``controller=receding_horizon_reward``'s ``_target_``: the same search on the DQN's reward."""
        return cls(world, receding_horizon, penalty, reward, objective="reward")

    def _footprint_templates(self) -> tuple[np.ndarray, np.ndarray, float]:
        """Covered-cell offsets (m, heading-0 frame) for every reachable bank angle."""
        a, f, stride = self.world.aircraft, self.world.fire, self.params.template_stride
        n = int(round(a.bank_limit_deg / a.bank_step_deg))
        banks = np.deg2rad(np.arange(-n, n + 1) * a.bank_step_deg)
        side = max(f.shape)  # a square frame around the aircraft, whatever the grid's shape
        centre = side * f.cell_m / 2
        offsets = []
        for bank in banks:
            covered = footprint_masks(centre, centre, 0.0, bank, True, a.altitude_m, params=self.world.camera,
                                      size=side, cell_m=f.cell_m).any(0)
            rows, cols = np.nonzero(covered)
            keep = (rows % stride == 0) & (cols % stride == 0)
            xy = (np.stack([cols[keep], rows[keep]], 1) + 0.5) * f.cell_m - centre
            offsets.append(xy)
        counts = np.array([len(o) for o in offsets])
        templates = np.zeros((len(banks), max(counts.max(), 1), 2))
        for j, o in enumerate(offsets):
            templates[j, : len(o)] = o
        return templates, counts, float(banks[0])

    def reset(self, seed: int) -> None:
        self._rng = rng_for(seed, Stream.POLICY)
        self._plans: np.ndarray | None = None
        self._cursor = 0

    def act(self, ctx: DecisionContext) -> np.ndarray:
        if self._plans is None or self._cursor >= self.params.execute:
            self._plans = self.plan(ctx)
            self._cursor = 0
        actions = self._plans[:, self._cursor].astype(np.int64)
        self._cursor += 1
        return actions

    def _weights(self, ctx: DecisionContext) -> np.ndarray:
        """``(K, H*W)``: what first covering each cell at plan step k is worth (module docstring)."""
        p = self.params
        fire = ctx.belief if ctx.belief is not None else ctx.ever
        if self.objective == "reward":
            return self._reward_weights(ctx, fire) * p.template_stride**2
        near = _dilate(fire, p.front_cells)
        stale = np.clip((ctx.time_s - ctx.last_seen_s) / p.stale_s, 0.0, 1.0)
        return (near * stale * p.template_stride**2).reshape(1, -1)

    def _reward_weights(self, ctx: DecisionContext, believed: np.ndarray) -> np.ndarray:
        """``(T, H*W)`` the probability that covering a cell at step k finds it newly believed burning."""
        f, a = self.world.fire, self.world.aircraft
        kernel = spread_kernel(np.zeros((1, 2)), f.kernel_norm)
        rho = ignition_probability(believed[None].astype(np.float64), kernel, f.ignition == Ignition.additive)[0]
        fire_steps = (np.arange(1, self.params.horizon + 1) * a.decision_dt_s / f.step_s)[:, None, None]
        burning_by = np.maximum(1.0 - (1.0 - rho[None]) ** fire_steps, believed[None])
        return np.where(ctx.ever[None], 0.0, burning_by).reshape(self.params.horizon, -1)

    def plan(self, ctx: DecisionContext) -> np.ndarray:
        """``(N, horizon)`` actions: each aircraft in turn, by coordinate descent with restarts."""
        p, n = self.params, len(ctx.pos_m)
        weight = self._weights(ctx)
        over = _within_radius_counts(ctx.ever, self.reward.over_radius_m, self.world.fire.cell_m)
        blocked = np.zeros(weight.shape[1], dtype=bool)
        penalty = np.array([self.penalty.over_fire, self.reward.proximity_weight, self.reward.proximity_scale_m])
        # The others fly on at their current bank until planned.
        hold = np.tile(np.array([1, 0], dtype=np.int8), p.horizon // 2 + 1)[: p.horizon]
        planned_xy = [self._rollout(ctx, i, hold[None])[1][0, :, :2] for i in range(n)]
        plans = np.empty((n, p.horizon), dtype=np.int8)
        self.sweep_values = []
        for i in range(n):
            others = [planned_xy[j] for j in range(n) if j != i]
            other = min(others, key=lambda xy: np.linalg.norm(xy[0] - ctx.pos_m[i])) if others else np.zeros((0, 2))
            start = np.array([*ctx.pos_m[i], ctx.heading_rad[i], ctx.bank_rad[i]])
            best_plan, best_value = None, -np.inf
            for plan0 in self._starts(i):
                plan, value = self._descend(plan0, start, weight, blocked, over, other, penalty)
                if value > best_value:
                    best_plan, best_value = plan, value
            plans[i] = best_plan
            # The cells this plan covers are worth nothing to the next aircraft.
            self._score(best_plan[None], start, weight, blocked, over, other, penalty)
            blocked |= self._stamp == self._tag
            planned_xy[i] = self._rollout(ctx, i, best_plan[None])[1][0, :, :2]
        return plans

    def _starts(self, aircraft: int) -> list[np.ndarray]:
        p = self.params
        starts = []
        if self._plans is not None:  # warm start: the rest of the last plan
            rest = self._plans[aircraft, p.execute :]
            starts.append(np.concatenate([rest, self._rng.integers(0, 2, p.horizon - len(rest))]).astype(np.int8))
        while len(starts) < p.restarts:
            starts.append(self._rng.integers(0, 2, p.horizon).astype(np.int8))
        return starts

    def _descend(self, plan, start, weight, blocked, over, other, penalty) -> tuple[np.ndarray, float]:
        """Best-flip coordinate descent; records the plan's value after each sweep."""
        value = self._score(plan[None], start, weight, blocked, over, other, penalty)[0]
        history = [value]
        flips = np.repeat(plan[None], len(plan), 0)
        for _ in range(self.params.max_sweeps):
            flips[:] = plan
            idx = np.arange(len(plan))
            flips[idx, idx] ^= 1
            values = self._score(flips, start, weight, blocked, over, other, penalty)
            k = int(np.argmax(values))
            if values[k] <= value + 1e-9:
                break
            plan, value = flips[k].copy(), values[k]
            history.append(value)
        self.sweep_values.append(history)
        return plan, value

    def _run(self, plans, start, weight, blocked, over, other, penalty) -> tuple[np.ndarray, np.ndarray]:
        """The kernel on a batch of plans: values and poses; each call takes fresh stamp tags."""
        out = _evaluate(plans.astype(np.int8), start, self._kin, self._templates, self._counts, self._bank_lo,
                        weight, blocked, over, np.ascontiguousarray(other, dtype=float), penalty, self._stamp,
                        self._tag)
        self._tag += len(plans)
        return out

    def _score(self, plans, start, weight, blocked, over, other, penalty) -> np.ndarray:
        return self._run(plans, start, weight, blocked, over, other, penalty)[0]

    def _rollout(self, ctx: DecisionContext, i: int, plans: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Values (meaningless: nothing is worth covering) and poses of plans flown from aircraft i's pose."""
        start = np.array([*ctx.pos_m[i], ctx.heading_rad[i], ctx.bank_rad[i]])
        rows, cols = self.world.fire.shape
        return self._run(plans, start, np.zeros((1, rows * cols)), np.zeros(rows * cols, dtype=bool),
                         np.zeros((rows, cols)), np.zeros((0, 2)), np.zeros(3))
