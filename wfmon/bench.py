"""Benchmarks behind ``wfmon bench``: the median of many timed repeats after a warm-up.

Each benchmark is a ``setup`` (untimed: restores the state) and a ``run``
(timed). Targets are the budgets of the issue tracker, on a 2-core machine
(None where the tracker sets none).
"""

from __future__ import annotations

import shutil
import tempfile
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from wfmon.aircraft import AircraftParams
from wfmon.camera import CameraParams
from wfmon.controllers import ControllerKind, ControllerParams, World, make_controller
from wfmon.controllers.dqn import DQNParams, QNetwork
from wfmon.reward import PenaltyParams, RewardParams
from wfmon.training import Trainer, TrainParams, make_training_episode

from wfmon.camera import Observations
from wfmon.environment import WildfireEnv
from wfmon.episode import run_episode
from wfmon.filters import EKFBelief, EKFParams, FilterChoice, FilterKind, ParticleFilter, PFParams, make_filters
from wfmon.fire import Fire, FireParams

FIRE_AGE_STEPS = 40
"""Benchmarked fires are this many steps past the start (100 s of flight): a grown fire front."""


@dataclass(frozen=True)
class Benchmark:
    name: str
    description: str
    target_us: float | None
    make: Callable[[], tuple[Callable[[], None], Callable[[], None]]]
    repeats: int = 500
    warmup: int = 3
    per: int = 1  # the timed run does this many units; the table shows time per unit
    slow: bool = False  # only with --all or --only


@dataclass(frozen=True)
class Timing:
    name: str
    description: str
    median_us: float
    p10_us: float
    p90_us: float
    repeats: int
    target_us: float | None

    @property
    def within_target(self) -> bool | None:
        return None if self.target_us is None else self.median_us <= self.target_us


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
    env, _ = _first_images()
    return (lambda: None), env.observe


def _episode(kind: FilterKind = FilterKind.none, controller_kind: str = "random"
             ) -> tuple[Callable[[], None], Callable[[], None]]:
    env = WildfireEnv()
    filters = make_filters(FilterChoice(kind, passive_pf=False), EKFParams(), PFParams(), env.fire_params, ekf_reward=False)
    world = World(env.fire_params, env.aircraft_params, env.camera_params)
    controller = make_controller(ControllerParams(kind=ControllerKind(controller_kind)), world, PenaltyParams(),
                                 RewardParams())
    seeds = iter(range(10**9))
    state: dict[str, int] = {}

    def setup() -> None:
        state["seed"] = next(seeds)

    def run() -> None:
        seed = state["seed"]
        run_episode(env, controller, seed, filters)

    return setup, run


def _first_images() -> tuple[WildfireEnv, Observations]:
    """The images of a decision in level flight near the fire (the first of seed 0: 2273 observations)."""
    env = WildfireEnv()
    obs = env.reset(0)
    return env, obs


def _ekf_update() -> tuple[Callable[[], None], Callable[[], None]]:
    env, obs = _first_images()
    ekf = EKFBelief(EKFParams(), env.fire_params)
    return ekf.reset, lambda: ekf.update(obs)


TRAIN_BENCH_SAMPLES = 1600
EVAL_SEEDS = 20


def _dqn_act() -> tuple[Callable[[], None], Callable[[], None]]:
    torch.set_num_threads(2)
    q = QNetwork(DQNParams())
    images = torch.zeros((16, 3, 50, 50), dtype=torch.uint8)
    scalars = torch.zeros((16, 5))

    def run() -> None:
        with torch.no_grad():
            q(images, scalars)

    return (lambda: None), run


def _trainer(samples: int, learning_starts: int, kind: FilterKind = FilterKind.ekf) -> Trainer:
    """A trainer with the default config's filters (the belief filter and the reward's EKF)."""
    world = World(FireParams(), AircraftParams(), CameraParams())
    params = TrainParams(samples=samples, learning_starts=learning_starts, checkpoint_every=10**9)
    factory = make_training_episode(world, lambda: make_filters(FilterChoice(kind, False), EKFParams(), PFParams(),
                                                                world.fire, EKFParams.reference()),
                                    RewardParams(), PenaltyParams(), 300.0)
    return Trainer(params, DQNParams(), world, factory, Path(tempfile.mkdtemp(prefix="wfmon-bench-")), "bench")


def _dqn_update() -> tuple[Callable[[], None], Callable[[], None]]:
    trainer = _trainer(400, 10**9)
    torch.set_num_threads(2)
    trainer.run()  # fills the replay buffer with random-action samples
    return (lambda: None), trainer._update


def _train(kind: FilterKind = FilterKind.ekf) -> tuple[Callable[[], None], Callable[[], None]]:
    state: dict[str, Trainer] = {}

    def setup() -> None:
        state["trainer"] = _trainer(TRAIN_BENCH_SAMPLES, 0, kind)

    def run() -> None:
        state["trainer"].run()
        shutil.rmtree(state["trainer"].run_dir, ignore_errors=True)

    return setup, run


def _grown_particles() -> ParticleFilter:
    pf = ParticleFilter(PFParams(resample_every=10**9), FireParams())
    pf.reset(np.random.default_rng(0))
    for _ in range(FIRE_AGE_STEPS):
        pf.predict()
    return pf


def _pf_predict() -> tuple[Callable[[], None], Callable[[], None]]:
    pf = _grown_particles()
    saved = pf.b.copy(), pf.fuel.copy(), pf.wind.copy(), pf._box.copy()

    def setup() -> None:
        np.copyto(pf.b, saved[0])
        np.copyto(pf.fuel, saved[1])
        np.copyto(pf.wind, saved[2])
        np.copyto(pf._box, saved[3])

    return setup, pf.predict


def _pf_update() -> tuple[Callable[[], None], Callable[[], None]]:
    _, obs = _first_images()
    pf = _grown_particles()
    saved = pf.b.copy()
    return (lambda: np.copyto(pf.b, saved)), (lambda: pf.update(obs))


BENCHMARKS = [
    Benchmark("fire_step", "one fire step, 100 x 100", 40.0, lambda: _fire_step(1), 2000),
    Benchmark("fire_step_batch40", "one batched fire step, 40 x 100 x 100", 1200.0, lambda: _fire_step(40), 300),
    Benchmark("camera_observe", "camera observations, 2 aircraft, one decision", 300.0, _camera, 2000),
    Benchmark("episode_random", "one whole random episode (fire + 2 aircraft + cameras)", 30_000.0, _episode, 40),
    Benchmark("ekf_update", "EKF update for 2 aircraft's observations of one decision", None, _ekf_update, 2000),
    Benchmark("pf_predict", "PF propagation, 40 particles, one fire step", 10_000.0, _pf_predict, 100),
    Benchmark("pf_update", "PF observation update, 40 particles, one decision", None, _pf_update, 500),
    Benchmark("episode_random_ekf", "one whole random episode with the EKF", 50_000.0,
              lambda: _episode(FilterKind.ekf), 20),
    Benchmark("episode_random_pf", "one whole random episode with the PF", 1_000_000.0,
              lambda: _episode(FilterKind.pf), 10),
    Benchmark("episode_receding_horizon", "one whole receding-horizon episode with the EKF", 15_000_000.0,
              lambda: _episode(FilterKind.ekf, "receding_horizon"), 3, warmup=1),
    Benchmark("dqn_act", "DQN forward pass for 16 states (8 envs x 2 aircraft), per state", None, _dqn_act, 200,
              per=16),
    Benchmark("dqn_update", "DQN batch-32 gradient step (Huber loss, target network)", None, _dqn_update, 100),
    Benchmark("train_sample", f"training, per sample (learning throughout, {TRAIN_BENCH_SAMPLES} samples a run; "
              "target: 1 M samples in 60 min)", 3_600.0, _train, 3, warmup=0, per=TRAIN_BENCH_SAMPLES),
    Benchmark("train_sample_pf", "the same with the PF as belief (plus the reward's EKF), per sample", None,
              lambda: _train(FilterKind.pf), 1, warmup=0, per=TRAIN_BENCH_SAMPLES, slow=True),
    Benchmark("evaluate_1_worker", f"wfmon evaluate, {EVAL_SEEDS} random episodes with EKF + PF, 1 worker, "
              "per episode", None, lambda: _evaluate(1), 3, warmup=1, per=EVAL_SEEDS, slow=True),
    Benchmark("evaluate_2_workers", "the same on 2 workers (target: 1.7x faster), per episode", None,
              lambda: _evaluate(2), 3, warmup=1, per=EVAL_SEEDS, slow=True),
    Benchmark("sweep_quick", "wfmon evaluate --sweep sweeps/quick.yaml, whole sweep, fresh folder", 180e6,
              lambda: _sweep("quick"), 3, warmup=0, slow=True),
    Benchmark("sweep_fig3", "wfmon evaluate --sweep sweeps/fig3.yaml, whole sweep (DQN on the committed policies)",
              900e6, lambda: _sweep("fig3"), 1, warmup=0, slow=True),
]


def _evaluate(n_jobs: int) -> tuple[Callable[[], None], Callable[[], None]]:
    from wfmon.config import load_config
    from wfmon.harness import evaluate_job

    state: dict[str, Path] = {}

    def setup() -> None:
        state["dir"] = Path(tempfile.mkdtemp(prefix="wfmon-bench-"))

    def run() -> None:
        raw, cfg = load_config([f"seeds={EVAL_SEEDS}", "filter.passive_pf=true", f"evaluate.dir={state['dir']}"])
        evaluate_job(raw, cfg, state["dir"], n_jobs, show_progress=False)
        shutil.rmtree(state["dir"], ignore_errors=True)

    return setup, run


def _sweep(name: str, *overrides: str) -> tuple[Callable[[], None], Callable[[], None]]:
    import subprocess
    import sys

    sweep = Path(__file__).resolve().parents[1] / "sweeps" / f"{name}.yaml"
    state: dict[str, Path] = {}

    def setup() -> None:
        state["dir"] = Path(tempfile.mkdtemp(prefix="wfmon-bench-"))

    def run() -> None:
        subprocess.run([sys.executable, "-m", "wfmon.cli", "evaluate", "-q", "--sweep", str(sweep),
                        f"evaluate.dir={state['dir']}", *overrides], check=True, capture_output=True)
        shutil.rmtree(state["dir"], ignore_errors=True)

    return setup, run


def run_benchmarks(
    benchmarks: list[Benchmark] | None = None, scale: float = 1.0, warmup: int | None = None
) -> Iterator[Timing]:
    """Time each benchmark; yields one :class:`Timing` per benchmark as it finishes.

    Args:
        benchmarks: which to run (default: all).
        scale: multiplies every benchmark's repeat count (at least 3 repeats).
        warmup: at most this many untimed runs first (default: each benchmark's own).
    """
    for bench in benchmarks or BENCHMARKS:
        setup, run = bench.make()
        for _ in range(bench.warmup if warmup is None else min(warmup, bench.warmup)):
            setup()
            run()
        repeats = max(3, round(bench.repeats * scale))
        times = np.empty(repeats)
        for i in range(repeats):
            setup()
            start = time.perf_counter()
            run()
            times[i] = time.perf_counter() - start
        us = times * 1e6 / bench.per
        yield Timing(bench.name, bench.description, float(np.median(us)), float(np.percentile(us, 10)),
                     float(np.percentile(us, 90)), repeats, bench.target_us)
