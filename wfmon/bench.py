"""Benchmarks behind ``wfmon bench``: the median of many timed repeats after a warm-up.

Each benchmark is a ``setup`` (untimed: restores the state) and a ``run``
(timed). Targets are the budgets of the issue tracker, on a 2-core machine.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np

from wfmon.environment import WildfireEnv
from wfmon.episode import policy_rng, random_policy, run_episode
from wfmon.fire import Fire, FireParams

FIRE_AGE_STEPS = 40
"""Benchmarked fires are this many steps past the start (100 s of flight): a grown fire front."""


@dataclass(frozen=True)
class Benchmark:
    name: str
    description: str
    target_us: float
    make: Callable[[], tuple[Callable[[], None], Callable[[], None]]]
    repeats: int = 500


@dataclass(frozen=True)
class Timing:
    name: str
    description: str
    median_us: float
    p10_us: float
    p90_us: float
    repeats: int
    target_us: float

    @property
    def within_target(self) -> bool:
        return self.median_us <= self.target_us


def _grown_fire(batch: int, seed: int = 0) -> Fire:
    rng = np.random.default_rng(seed)
    fire = Fire.sample(FireParams(), rng, batch=batch)
    for _ in range(FIRE_AGE_STEPS):
        fire.step(rng)
    return fire


def _fire_step(batch: int) -> tuple[Callable[[], None], Callable[[], None]]:
    fire = _grown_fire(batch)
    snapshot = fire.copy()
    rng = np.random.default_rng(1)
    return (lambda: fire.restore(snapshot)), (lambda: fire.step(rng))


def _camera() -> tuple[Callable[[], None], Callable[[], None]]:
    env = WildfireEnv()
    env.reset(0)
    for _ in range(100):
        env.step(np.array([1, 0]))
    return (lambda: None), env.observe


def _episode() -> tuple[Callable[[], None], Callable[[], None]]:
    env = WildfireEnv()
    seeds = iter(range(10**9))
    state: dict[str, int] = {}

    def setup() -> None:
        state["seed"] = next(seeds)

    def run() -> None:
        seed = state["seed"]
        run_episode(env, random_policy(policy_rng(seed)), seed)

    return setup, run


BENCHMARKS = [
    Benchmark("fire_step", "one fire step, 100 x 100", 40.0, lambda: _fire_step(1), 2000),
    Benchmark("fire_step_batch40", "one batched fire step, 40 x 100 x 100", 1200.0, lambda: _fire_step(40), 300),
    Benchmark("camera_observe", "camera observations, 2 aircraft, one decision", 300.0, _camera, 2000),
    Benchmark("episode_random", "one whole random episode (fire + 2 aircraft + cameras)", 30_000.0, _episode, 40),
]


def run_benchmarks(
    benchmarks: list[Benchmark] | None = None, scale: float = 1.0, warmup: int = 3
) -> Iterator[Timing]:
    """Time each benchmark; yields one :class:`Timing` per benchmark as it finishes.

    Args:
        benchmarks: which to run (default: all).
        scale: multiplies every benchmark's repeat count (at least 3 repeats).
        warmup: untimed runs first (numba compilation, caches).
    """
    for bench in benchmarks or BENCHMARKS:
        setup, run = bench.make()
        for _ in range(warmup):
            setup()
            run()
        repeats = max(3, round(bench.repeats * scale))
        times = np.empty(repeats)
        for i in range(repeats):
            setup()
            start = time.perf_counter()
            run()
            times[i] = time.perf_counter() - start
        us = times * 1e6
        yield Timing(bench.name, bench.description, float(np.median(us)), float(np.percentile(us, 10)),
                     float(np.percentile(us, 90)), repeats, bench.target_us)
