"""Particle filter over probabilistic fire models, estimating the wind (paper Sec. V).

Each of the P particles is a probabilistic fire: per cell a burn probability
``b(s)`` and a fuel distribution ``f^K(s)``, K = 0..fuel_max, and its own wind.
All particles live in one batched array, ``b`` of shape ``(P, H, W)`` and
``fuel`` of shape ``(P, H, W, K)`` (particle ``p`` in row ``_slot[p]``: resampling
remaps rows instead of copying the arrays), and are propagated side by side
on numba's threads (the result does not depend on their number) by Sec. V's
equations,

    f^0' = f^0 + f^1 b,      f^K' = f^K (1 - b) + f^(K+1) b,
    rho  = 1 - prod_s' (1 - P(s, s') b(s')),
    b'   = (1 - f^0') [(1 - b) rho + b],

with ``rho`` computed in the same order of factors as the true fire's Eq. 2
(:func:`wfmon.sim.fire.ignition_probability`), so bit for bit the same. Work follows the fire: a cell whose ``b``
falls below ``prune_below`` (1e-6) is set to exactly 0, so cells far from any
fire cost nothing (without pruning, ``b`` would creep two cells a step across
the whole grid at magnitudes like 1e-40).

After each fire step the winds take a Gaussian random walk. Each observation
updates the particle's ``b`` at that cell by Bayes' rule and adds
``log p(o | particle)`` to its log-likelihood; every ``resample_every`` fire
steps the particles are resampled (multinomial) in proportion to their
normalised likelihoods, provided those carry evidence: while the likelihoods
are all equal (nothing observed since the last resampling, as in the 30
pre-steps before the first image) a resampling would only draw copies at
random and throw hypotheses away, so it is skipped. Estimates are
likelihood-weighted means.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numba
import numpy as np

from wfmon.bounds import check_bounds
from wfmon.sim.camera import Observations
from wfmon.sim.fire import RADIUS, FireParams, Ignition, spread_kernel


@dataclass
class PFParams:
    """Constants of the particle filter (docs/model.md "Particle filter")."""

    particles: int = field(default=40, metadata={"min": 1})
    wind_init_max: float = field(default=1.0, metadata={"min": 0})
    wind_walk_var: float = field(default=0.001, metadata={"min": 0})
    wind_limit: float = field(default=1.0, metadata={"gt": 0})
    ignition: Ignition = Ignition.product
    kernel_norm: float = field(default=22.0, metadata={"gt": 0})
    obs_accuracy: float = field(default=0.8, metadata={"min": 0.5, "max": 1})
    cap_accuracy: bool = True  # at most the camera's 1 - error_rate (:meth:`for_camera`)
    likelihood_floor: float = field(default=2e-4, metadata={"gt": 0, "max": 1})
    resample_every: int = field(default=20, metadata={"min": 1})
    resample_min_seen: int = field(default=0, metadata={"min": 0})
    resample_without_evidence: bool = False  # true: resample on schedule even with all likelihoods equal (as before)
    threshold: float = field(default=0.5, metadata={"min": 0, "max": 1})
    prune_below: float = field(default=1e-6, metadata={"min": 0, "max": 0.01})

    def __post_init__(self) -> None:
        check_bounds(self)
        if 1.0 + 2.0 * self.wind_limit >= self.kernel_norm:
            raise ValueError(f"kernel_norm={self.kernel_norm} must exceed 1 + 2 wind_limit so that P(s, s') < 1")

    def for_camera(self, error_rate: float) -> PFParams:
        """These params for a camera that errs at ``error_rate``: with ``cap_accuracy`` the filter's model is
        never surer than the camera (accuracy at most ``1 - error_rate``, at least 0.5)."""
        if self.cap_accuracy and self.obs_accuracy > 1.0 - error_rate:
            return replace(self, obs_accuracy=max(0.5, 1.0 - error_rate))
        return self


@numba.njit(cache=True, parallel=True, nogil=True)
def _propagate(b, fuel, slot, kernel, additive, prune, box, scratch):  # pragma: no cover - compiled
    """One fire step of every particle, in place (Sec. V), the particles side by side on numba's threads.

    Particle ``p`` lives in row ``slot[p]`` of ``b``, ``fuel`` and ``box`` (``box`` bounds its cells with
    b > 0); ``kernel[p]`` is its spread kernel. ``scratch`` holds one padded grid per thread.
    """
    n_part = slot.shape[0]
    n_rows, n_cols = b.shape[1], b.shape[2]
    for p in numba.prange(n_part):
        s = slot[p]
        r0, r1, c0, c1 = box[s, 0], box[s, 1], box[s, 2], box[s, 3]
        if r1 < 0:
            continue
        _propagate_one(b[s], fuel[s], kernel[p], additive, prune, box[s], scratch[numba.get_thread_id()],
                       r0, r1, c0, c1, n_rows, n_cols)


@numba.njit(cache=True, nogil=True)
def _propagate_one(bp, fp, kp, additive, prune, box, acc, r0, r1, c0, c1, n_rows, n_cols):  # pragma: no cover
    """One particle: rho by Eq. 2 from the old b, then the fuel and b of every cell in reach."""
    top = fp.shape[2] - 1
    width = 2 * RADIUS + 1
    # rho, gathered: padded target (R, C) takes source (R - i, C - j) for i, j = 4 .. 0, so each target
    # multiplies its factors in the sources' row-major order, as the scatter from each source (Eq. 2 of the
    # true fire, scatter_probability) does. A source with b = 0 multiplies by exactly 1 (adds exactly 0): the
    # result is the scatter's bit for bit. The inner loops run over contiguous slices from index 0, which
    # numba vectorises (a negative index would need a wrap-around check per element).
    n = c1 - c0 + 1
    for row in range(r0, r1 + width):
        whole = acc[row, c0 : c1 + width]
        for t in range(whole.shape[0]):
            whole[t] = 0.0 if additive else 1.0
        for i in range(width - 1, -1, -1):
            r = row - i
            if r < r0 or r > r1:
                continue
            src = bp[r, c0 : c1 + 1]
            for j in range(width - 1, -1, -1):
                k = kp[i, j]
                out = acc[row, c0 + j : c0 + j + n]
                if additive:
                    for t in range(n):
                        out[t] += k * src[t]
                else:
                    for t in range(n):
                        out[t] *= 1.0 - k * src[t]
    nr0, nr1, nc0, nc1 = n_rows, -1, n_cols, -1
    for r in range(max(r0 - RADIUS, 0), min(r1 + RADIUS, n_rows - 1) + 1):
        for c in range(max(c0 - RADIUS, 0), min(c1 + RADIUS, n_cols - 1) + 1):
            v = bp[r, c]
            a = acc[r + RADIUS, c + RADIUS]
            rho = min(a, 1.0) if additive else 1.0 - a
            if v == 0.0 and rho <= 0.0:
                continue
            f = fp[r, c]
            if v > 0.0:  # burning cells lose fuel: the distribution shifts down by one with probability b
                f[0] += f[1] * v
                for k in range(1, top):
                    f[k] = f[k] * (1.0 - v) + f[k + 1] * v
                f[top] *= 1.0 - v
            nb = (1.0 - f[0]) * ((1.0 - v) * rho + v)
            if nb < prune:
                nb = 0.0
            bp[r, c] = nb
            if nb > 0.0:
                nr0, nr1 = min(nr0, r), max(nr1, r)
                nc0, nc1 = min(nc0, c), max(nc1, c)
    box[0], box[1], box[2], box[3] = nr0, nr1, nc0, nc1


@numba.njit(cache=True, nogil=True)
def _observe(b, slot, loglik, cells, bits, accuracy, floor):  # pragma: no cover - compiled
    """Bayes update of each particle's b (in row ``slot[p]``) at the observed cells, and its log-likelihood."""
    n_part = slot.shape[0]
    flat = b.reshape(b.shape[0], -1)
    for q in range(n_part):
        p = slot[q]
        total, product = 0.0, 1.0
        for k in range(cells.shape[0]):
            s = cells[k]
            v = flat[p, s]
            hit = accuracy * v if bits[k] else (1.0 - accuracy) * v  # p(o, burning)
            miss = (1.0 - accuracy) * (1.0 - v) if bits[k] else accuracy * (1.0 - v)  # p(o, not burning)
            lik = hit + miss
            if lik > 0.0:
                flat[p, s] = hit / lik
            # Sum the logs as logs of running products: one log per ~100 observations.
            product *= max(lik, floor)
            if product < 1e-250:
                total += np.log(product)
                product = 1.0
        loglik[q] += total + np.log(product)


class ParticleFilter:
    """P probabilistic fire models with their winds, weighted by their likelihoods."""

    name = "pf"

    @classmethod
    def from_config(cls, pf: PFParams, fire: FireParams, error_rate: float) -> ParticleFilter:
        """``filter=pf``'s ``_target_``: its observation model fitted to the camera's error rate
        (:meth:`PFParams.for_camera`)."""
        return cls(pf.for_camera(error_rate), fire)

    def __init__(self, params: PFParams, fire: FireParams):
        self.params = params
        self.fire_params = fire
        n, (rows, cols) = params.particles, fire.shape
        self.b = np.zeros((n, rows, cols))
        self.fuel = np.zeros((n, rows, cols, fire.fuel_max + 1), dtype=np.float32)
        self.wind = np.zeros((n, 2))
        self.loglik = np.zeros(n)
        self._box = np.zeros((n, 4), dtype=np.int64)
        self._slot = np.arange(n)  # particle p lives in row _slot[p] of b, fuel and _box
        self._scratch = np.empty((numba.config.NUMBA_NUM_THREADS, rows + 2 * RADIUS, cols + 2 * RADIUS))
        self._seen = np.zeros(rows * cols, dtype=bool)
        self._rng = np.random.default_rng(0)
        self.steps = 0

    def reset(self, rng: np.random.Generator, wind: np.ndarray | None = None) -> None:
        """Winds ~ U(-wind_init_max, wind_init_max)^2, uniform fuel prior, the start block, the pre-steps.

        Args:
            rng: the filter's random stream (initial winds, wind walk, resampling).
            wind: ``(2,)`` or ``(P, 2)`` to start the particles from known winds instead.
        """
        p, f = self.params, self.fire_params
        self._rng = rng
        drawn = rng.uniform(-p.wind_init_max, p.wind_init_max, size=self.wind.shape)
        self.wind[:] = drawn if wind is None else wind
        self.fuel.fill(0.0)
        known = f.initial_fuel()  # a fuel map is known terrain: each cell's fuel, for certain
        if known is None:
            self.fuel[..., f.fuel_min : f.fuel_max + 1] = 1.0 / (f.fuel_max - f.fuel_min + 1)
        else:
            rows, cols = np.indices(known.shape)
            self.fuel[:, rows, cols, known] = 1.0
        self.b.fill(0.0)
        rows, cols = f.start_cells
        self.b[:, rows, cols] = 1.0 if known is None else (known[rows, cols] > 0)
        self._box[:] = (rows.start, rows.stop - 1, cols.start, cols.stop - 1)
        self._slot[:] = np.arange(len(self._slot))
        self.loglik.fill(0.0)
        self._seen.fill(False)
        self.steps = 0
        for _ in range(f.pre_steps):
            self.predict()
        self.steps = 0

    def predict(self) -> None:
        """One fire step: propagate every particle, walk the winds, resample when due."""
        p = self.params
        kernel = spread_kernel(self.wind, p.kernel_norm)
        _propagate(self.b, self.fuel, self._slot, kernel, p.ignition == Ignition.additive, p.prune_below, self._box,
                   self._scratch)
        self.wind += self._rng.normal(0.0, np.sqrt(p.wind_walk_var), size=self.wind.shape)
        np.clip(self.wind, -p.wind_limit, p.wind_limit, out=self.wind)
        self.steps += 1
        evidence = p.resample_without_evidence or self.loglik.max() > self.loglik.min()
        if self.steps % p.resample_every == 0 and evidence and self._seen.sum() >= p.resample_min_seen:
            self.resample()

    def update(self, obs: Observations) -> None:
        """Fold in one decision's observations."""
        _observe(self.b, self._slot, self.loglik, obs.cells, obs.bits, self.params.obs_accuracy,
                 self.params.likelihood_floor)
        self._seen[obs.cells] = True

    def weights(self) -> np.ndarray:
        """``(P,)`` normalised likelihoods."""
        w = np.exp(self.loglik - self.loglik.max())
        return w / w.sum()

    def resample(self) -> None:
        """Multinomial resampling in proportion to the weights; the likelihoods start again equal.

        Particle ``j`` becomes old particle ``idx[j]`` by remapping rows, not by copying the arrays: a row
        that several new particles share is copied once for each but the first, into the rows no particle
        kept, so the filter never holds its state twice.
        """
        idx = self._rng.choice(len(self.loglik), size=len(self.loglik), p=self.weights())
        slot = self._slot[idx]
        free = sorted(set(range(len(slot))) - set(slot.tolist()), reverse=True)
        used = np.zeros(len(slot), dtype=bool)
        for j, row in enumerate(slot):
            if used[row]:
                new = free.pop()
                self.b[new], self.fuel[new], self._box[new] = self.b[row], self.fuel[row], self._box[row]
                slot[j] = new
            used[slot[j]] = True
        self._slot = slot
        self.wind = self.wind[idx]
        self.loglik.fill(0.0)

    def particle_burn_probabilities(self) -> np.ndarray:
        """``(P, H, W)`` each particle's b, in particle order (a view before the first resampling)."""
        if np.array_equal(self._slot, np.arange(len(self._slot))):
            return self.b
        return self.b[self._slot]

    def burn_probability(self) -> np.ndarray:
        """``(H, W)`` likelihood-weighted mean of the particles' b."""
        return np.clip(np.tensordot(self.weights(), self.particle_burn_probabilities(), axes=1), 0.0, 1.0)

    def belief(self) -> np.ndarray:
        """``(H, W)`` bool: weighted mean b > threshold."""
        return self.burn_probability() > self.params.threshold

    def wind_estimate(self) -> np.ndarray:
        """``(2,)`` likelihood-weighted mean wind."""
        return self.weights() @ self.wind
