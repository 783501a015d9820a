"""Benchmarks behind ``wfmon bench``: medians of interleaved repeats, each beside a reference from the same run.

A benchmark times a ``run`` (after an untimed ``setup`` that restores its
state) and, where it has one, a reference measured in the same run, repeat for
repeat alternating with it, so that a machine that slows down slows both: the
``ratio`` column (median over reference median) is what compares across
machines, where the medians do not. The references:

- the fire step: :func:`numpy_fire_step`, a plain NumPy implementation of the
  same rule (kept here, and checked against the fire's Eq. 2 in the tests);
- the particle filter's propagation: one pass copying its own state (``b`` and
  the fuel distributions), the least any propagation must move;
- the DQN update: a bare forward and backward pass of the network at batch 32;
  the row's note also gives the floor its FLOPs imply at the GFLOP/s that a
  plain torch matmul reaches in the same run;
- training per sample: the trainer as it was (:mod:`wfmon.bench.baseline_trainer`),
  each in a fresh process of its own, one after the other; trainings side by
  side: two of today's against two of the old one's.

Trainings and the particle filter's peak memory run in child processes
(``python -m wfmon.bench.child JSON``), so that each starts clean and the memory
is its own. Every row records the 1-minute load average when it started.
"""

from __future__ import annotations

import atexit
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import torch

from wfmon.belief import EKFBelief, EKFParams, FilterChoice, FilterKind, ParticleFilter, PFParams, make_filters
from wfmon.control import ControllerKind, ControllerParams, World, make_controller
from wfmon.control.dqn import QNetwork
from wfmon.control.features import DQNParams
from wfmon.learn.episodes import make_training_episode
from wfmon.learn.params import TrainParams
from wfmon.learn.trainer import Trainer
from wfmon.runtime import release_slot, set_threads, usable_cores
from wfmon.sim.aircraft import AircraftParams
from wfmon.sim.camera import CameraParams, Observations
from wfmon.sim.fire import RADIUS, Fire, FireParams
from wfmon.sim.world import WildfireEnv
from wfmon.task.episode import run_episode
from wfmon.task.render import write_gif
from wfmon.task.reward import PenaltyParams, RewardParams

FIRE_AGE_STEPS = 40
"""Benchmarked fires are this many steps past the start (100 s of flight): a grown fire front."""

NETWORKS = {
    "default": DQNParams(),
    "mid_32": DQNParams(image_size=64, conv_filters=32, image_dense=256, head_dense=128),
    "mid_48": DQNParams(image_size=80, conv_filters=48, image_dense=384, head_dense=100),
    "reference": DQNParams(image_size=100, conv_filters=64, image_dense=500, head_dense=100),
}
"""The network sizes of the size table: today's, two between, and the authors' (3 x 100 x 100, 64 filters,
dense 500/100; the view stays 1 km, so the pixels shrink from 20 m to 10 m)."""


@dataclass(frozen=True)
class Timing:
    """One benchmark's result: its median (and spread) in ``unit``, and its reference's where it has one."""

    name: str
    description: str
    median: float
    p10: float
    p90: float
    repeats: int
    unit: str = "us"
    reference: str = ""
    reference_median: float | None = None
    target: float | None = None  # on the median (absolute) or, with target_ratio, unused
    target_ratio: float | None = None  # on median / reference_median
    load_1m: float = float("nan")
    note: str = ""

    @property
    def ratio(self) -> float | None:
        return None if not self.reference_median else self.median / self.reference_median

    @property
    def within_target(self) -> bool | None:
        if self.target_ratio is not None and self.ratio is not None:
            return self.ratio <= self.target_ratio
        return None if self.target is None else self.median <= self.target


@dataclass(frozen=True)
class Benchmark:
    name: str
    description: str
    measure: Callable[[float], Timing]  # scale -> result (name and description filled in by the runner)
    slow: bool = False  # only with --all or --only


Case = tuple[Callable[[], None], Callable[[], None]]  # (setup, run)


def timed(make: Callable[[], Case], repeats: int, warmup: int = 3, per: int = 1,
          reference: tuple[str, Callable[[], Case]] | None = None, target: float | None = None,
          target_ratio: float | None = None, note: Callable[[float, float | None], str] | None = None
          ) -> Callable[[float], Timing]:
    """A benchmark that times ``make()``'s run, alternating repeat for repeat with ``reference``'s."""

    def measure(scale: float) -> Timing:
        cases = [make()] + ([reference[1]()] if reference else [])
        for setup, run in cases:
            for _ in range(warmup):
                setup()
                run()
        n = max(3, round(repeats * scale))
        times = np.empty((len(cases), n))
        for i in range(n):
            for k, (setup, run) in enumerate(cases):
                setup()
                start = time.perf_counter()
                run()
                times[k, i] = time.perf_counter() - start
        us = times * 1e6 / per
        ref = float(np.median(us[1])) if reference else None
        med = float(np.median(us[0]))
        return Timing("", "", med, float(np.percentile(us[0], 10)), float(np.percentile(us[0], 90)), n,
                      reference=reference[0] if reference else "", reference_median=ref, target=target,
                      target_ratio=target_ratio, note=note(med, ref) if note else "")

    return measure


# -- references ------------------------------------------------------------------------------------------------
def numpy_ignition_probability(burning: np.ndarray, kernel: np.ndarray) -> np.ndarray:
    """Eq. 2 in plain NumPy, ``1 - prod_s' (1 - P(s, s') B(s'))`` over the 5 x 5 box: ``(B, H, W)``."""
    n_batch, n_rows, n_cols = burning.shape
    src = np.pad(burning.astype(np.float64), ((0, 0), (RADIUS, RADIUS), (RADIUS, RADIUS)))
    keep = np.ones(burning.shape)
    width = 2 * RADIUS + 1
    for i in range(width):  # target = source + (i - 2, j - 2)
        for j in range(width):
            shifted = src[:, width - 1 - i : width - 1 - i + n_rows, width - 1 - j : width - 1 - j + n_cols]
            keep *= 1.0 - kernel[:, i, j, None, None] * shifted
    return 1.0 - keep


def numpy_fire_step(fire: Fire, rng: np.random.Generator) -> None:
    """The fire's step (Eqs. 1 and 2) in plain NumPy over the whole grid, in place; a speed reference only."""
    burning, fuel = fire.burning, fire.fuel
    ignite = numpy_ignition_probability(burning, fire.kernel)
    np.subtract(fuel, fire.params.burn_rate, out=fuel, where=burning)
    np.maximum(fuel, 0, out=fuel)
    lit = ~burning & (fuel > 0) & (rng.random(burning.shape, dtype=np.float32) < ignite)
    burning &= fuel > 0
    burning |= lit


def _grown_fire(batch: int, seed: int = 0) -> Fire:
    rng = np.random.default_rng(seed)
    fire = Fire.sample(FireParams(), rng, batch=batch)
    for _ in range(FIRE_AGE_STEPS):
        fire.step(rng)
    return fire


def _fire_step(batch: int) -> Case:
    fire = _grown_fire(batch)
    snapshot = fire.copy()
    rng = np.random.default_rng(1)
    return (lambda: fire.restore(snapshot)), (lambda: fire.step(rng))


def _camera() -> Case:
    env, _ = _first_images()
    return (lambda: None), env.observe


def _episode(kind: FilterKind = FilterKind.none, controller_kind: str = "random"
             ) -> Case:
    env = WildfireEnv()
    filters = make_filters(FilterChoice(kind, passive_pf=False), EKFParams(), PFParams(), env.fire_params,
                           ekf_reward=False,
                           error_rate=env.camera_params.error_rate)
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


def _gif_frames() -> tuple[list, dict]:
    """The animation frames of ``wfmon simulate controller=heuristic filter=pf`` (four panels, 121 frames)."""
    from wfmon.app.simulate import simulate
    from wfmon.compose.config import load_config

    kept: dict = {}

    def keep(frames, path, **kw):
        kept.update(frames=frames, kw={k: v for k, v in kw.items() if k != "progress"})

    with tempfile.TemporaryDirectory() as tmp:
        raw, cfg = load_config(["controller=heuristic", "filter=pf", f"out_dir={tmp}"])
        simulate(raw, cfg, show_progress=False, gif_writer=keep)
    return kept["frames"], kept["kw"]


def pillow_writer_gif(frames: list, path: Path, extent_m: float, fuel_max: int, fps: int, dpi: int) -> None:
    """The GIF as it was drawn before blitting: matplotlib's PillowWriter, a full figure redraw (constrained
    layout included) per frame; a speed reference only."""
    from matplotlib.animation import PillowWriter

    from wfmon.task.render import _Animation

    animation = _Animation.draw(frames[0], extent_m, fuel_max)
    writer = PillowWriter(fps=fps)
    with writer.saving(animation.fig, str(path), dpi):
        for frame in frames:
            animation.update(frame)
            writer.grab_frame()


def _gif(write: Callable) -> Case:
    frames, kw = _gif_frames()
    out = Path(tempfile.mkdtemp()) / "episode.gif"
    return (lambda: None), (lambda: write(frames, out, **kw))


def _first_images() -> tuple[WildfireEnv, Observations]:
    """The images of a decision in level flight near the fire (the first of seed 0: 2273 observations)."""
    env = WildfireEnv()
    obs = env.reset(0)
    return env, obs


def _ekf_update() -> Case:
    env, obs = _first_images()
    ekf = EKFBelief(EKFParams(), env.fire_params)
    return ekf.reset, lambda: ekf.update(obs)


def _dqn_act() -> Case:
    set_threads(usable_cores())
    q = QNetwork(DQNParams())
    images = torch.zeros((16, 3, 50, 50), dtype=torch.uint8)
    scalars = torch.zeros((16, 5))

    def run() -> None:
        with torch.inference_mode():
            q(images, scalars)

    return (lambda: None), run


def _trainer(samples: int, learning_starts: int, kind: FilterKind = FilterKind.ekf, dqn: DQNParams | None = None,
             cls: type[Trainer] = Trainer, threads: int = 0) -> Trainer:
    """A trainer with the default config's filters (the belief filter and the reward's EKF)."""
    world = World(FireParams(), AircraftParams(), CameraParams())
    params = TrainParams(samples=samples, learning_starts=learning_starts, checkpoint_every=10**9, threads=threads)
    factory = make_training_episode(world, lambda: make_filters(FilterChoice(kind, False), EKFParams(), PFParams(),
                                                                world.fire, EKFParams.reference(),
                                                                error_rate=world.camera.error_rate),
                                    RewardParams(), PenaltyParams(), 300.0)
    return cls(params, dqn or DQNParams(), world, factory, Path(tempfile.mkdtemp(prefix="wfmon-bench-")), "bench")


def _grown_particles() -> ParticleFilter:
    pf = ParticleFilter(PFParams(resample_every=10**9), FireParams())
    pf.reset(np.random.default_rng(0))
    for _ in range(FIRE_AGE_STEPS):
        pf.predict()
    return pf


def _pf_predict() -> Case:
    pf = _grown_particles()
    saved = pf.b.copy(), pf.fuel.copy(), pf.wind.copy(), pf._box.copy(), pf._slot.copy()

    def setup() -> None:
        for now, then in zip((pf.b, pf.fuel, pf.wind, pf._box, pf._slot), saved):
            np.copyto(now, then)

    return setup, pf.predict


def _pf_update() -> Case:
    _, obs = _first_images()
    pf = _grown_particles()
    saved = pf.b.copy()
    return (lambda: np.copyto(pf.b, saved)), (lambda: pf.update(obs))


def _evaluate(n_jobs: int, threads: int = 0) -> Case:
    from wfmon.compose.config import load_config
    from wfmon.jobs.evaluate import evaluate_job

    state: dict[str, Path] = {}

    def setup() -> None:
        state["dir"] = Path(tempfile.mkdtemp(prefix="wfmon-bench-"))

    def run() -> None:
        raw, cfg = load_config(["seeds=20", "filter.passive_pf=true", f"evaluate.dir={state['dir']}",
                                f"evaluate.threads={threads}"])
        evaluate_job(raw, cfg, state["dir"], n_jobs, show_progress=False)
        shutil.rmtree(state["dir"], ignore_errors=True)

    return setup, run


def _sweep(name: str, *overrides: str) -> Case:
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


def _numpy_fire(batch: int) -> Case:
    fire = _grown_fire(batch)
    snapshot = (fire.burning.copy(), fire.fuel.copy())
    rng = np.random.default_rng(1)

    def setup() -> None:
        np.copyto(fire.burning, snapshot[0])
        np.copyto(fire.fuel, snapshot[1])

    return setup, (lambda: numpy_fire_step(fire, rng))


def _pf_state_copy() -> Case:
    pf = _grown_particles()
    dst = pf.b.copy(), pf.fuel.copy()

    def run() -> None:
        np.copyto(dst[0], pf.b)
        np.copyto(dst[1], pf.fuel)

    return (lambda: None), run


def network_flops(params: DQNParams, batch: int = 32) -> float:
    """FLOPs of one update: the Q-network's forward and backward (twice the forward) and the target's forward."""
    side, channels, forward = params.image_size, 3, 0.0
    for _ in range(params.conv_layers):
        forward += 2 * side * side * params.conv_filters * channels * 9
        side, channels = side // 2, params.conv_filters
    dense = [(channels * side * side, params.image_dense), (5, params.scalar_dense),
             (params.scalar_dense, params.scalar_dense),
             (params.image_dense + params.scalar_dense, params.head_dense), (params.head_dense, params.head_dense),
             (params.head_dense, 2)]
    forward += sum(2 * a * b for a, b in dense)
    return 4 * forward * batch


def matmul_gflops(n: int = 1024, repeats: int = 20) -> float:
    """GFLOP/s of a plain float32 ``n x n`` torch matmul on every usable core."""
    set_threads(usable_cores())
    a, b = torch.randn(n, n), torch.randn(n, n)
    for _ in range(3):
        a @ b
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        a @ b
        times.append(time.perf_counter() - start)
    return 2 * n**3 / float(np.median(times)) / 1e9


def _update_case(params: DQNParams) -> Case:
    from wfmon.runtime import configure

    trainer = _trainer(400, 10**9, dqn=params)
    trainer.run()  # fills the replay buffer with random-action samples
    release_slot()  # the run took a compute slot: held, it would halve the threads of the trainings timed next
    workers = configure()

    def setup() -> None:  # the reference runs on torch's own threads
        trainer._set_workers(workers)

    return setup, lambda: trainer.learner.update(trainer.replay.sample(trainer.rng, 32), 1)


def _forward_backward(params: DQNParams) -> Case:
    set_threads(usable_cores())
    q = QNetwork(params)
    images = torch.randint(0, 256, (32, 3, params.image_size, params.image_size), dtype=torch.uint8)
    scalars = torch.rand(32, 5)

    def run() -> None:
        q.zero_grad()
        q(images, scalars).sum().backward()

    return (lambda: None), run


def _update_note(params: DQNParams) -> Callable[[float, float | None], str]:
    def note(median_us: float, _ref: float | None) -> str:
        rate = matmul_gflops()
        flops = network_flops(params)
        floor_us = flops / (rate * 1e9) * 1e6
        return (f"{flops / 1e9:.2f} GFLOP an update; a plain matmul reaches {rate:.0f} GFLOP/s here, a floor "
                f"of {floor_us / 1e3:.1f} ms: the update is {median_us / floor_us:.1f}x above it")

    return note


def _update_bench(name: str) -> Callable[[float], Timing]:
    params = NETWORKS[name]
    return timed(lambda: _update_case(params), 60 if name == "default" else 10, warmup=2,
                 reference=("bare forward+backward, batch 32", lambda: _forward_backward(params)),
                 note=_update_note(params))


# -- child processes: trainings and peak memory -----------------------------------------------------------------
def _child(job: dict, start_at: float | None = None) -> subprocess.Popen:
    job = {**job, "start_at": start_at}
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    return subprocess.Popen([sys.executable, "-m", "wfmon.bench.child", json.dumps(job)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)


def _collect(proc: subprocess.Popen) -> dict:
    out, err = proc.communicate()
    if proc.returncode != 0:
        last = err.strip().splitlines()[-1] if err.strip() else proc.returncode
        raise RuntimeError(f"benchmark child failed: {last}")
    return json.loads(out.strip().splitlines()[-1])


def _side_by_side(jobs: list[dict]) -> list[dict]:
    """Run the jobs at once (each waits after its setup until a common start time)."""
    start_at = time.time() + 25.0
    procs = [_child(job, start_at) for job in jobs]
    return [_collect(p) for p in procs]


def _train_job(baseline: bool, kind: str = "ekf", samples: int = 1600, threads: int = 0,
               network: str = "default") -> dict:
    return {"job": "train", "baseline": baseline, "filter": kind, "samples": samples, "threads": threads,
            "network": network}


def _train_bench(kind: str = "ekf", samples: int = 1600, repeats: int = 5) -> Callable[[float], Timing]:
    """Today's trainer against the old one, each in its own fresh process, alternating (pairs)."""

    def measure(scale: float) -> Timing:
        n = max(1, round(repeats * scale))
        new, old, threads = [], [], []
        for _ in range(n):
            run = _collect(_child(_train_job(False, kind, samples)))
            new.append(run["per_sample_us"])
            threads.append(run["threads"])
            old.append(_collect(_child(_train_job(True, kind, samples)))["per_sample_us"])
        med, ref = float(np.median(new)), float(np.median(old))
        pairs = np.array(new) / np.array(old)
        return Timing("", "", med, float(np.percentile(new, 10)), float(np.percentile(new, 90)), n,
                      reference="the old trainer", reference_median=ref, target_ratio=1 / 3,
                      note=f"{med * 1e6 / 6e7:.1f} min per million samples (the old trainer: {ref * 1e6 / 6e7:.1f}); "
                           f"new/old per pair: {', '.join(f'{r:.2f}' for r in pairs)}; threads taken: {threads}")

    return measure


def _beside_bench(samples: int = 1600) -> Callable[[float], Timing]:
    """Two trainings side by side: two of today's (each takes one thread) against two of the old (two each)."""

    def measure(scale: float) -> Timing:
        runs = _side_by_side([_train_job(False, samples=samples)] * 2)
        new, threads = [r["per_sample_us"] for r in runs], [r["threads"] for r in runs]
        old = [r["per_sample_us"] for r in _side_by_side([_train_job(True, samples=samples, threads=2)] * 2)]
        med, ref = float(np.median(new)), float(np.median(old))
        return Timing("", "", med, min(new), max(new), 2, reference="two old trainers side by side",
                      reference_median=ref, note=f"threads each took at its end: {threads}")

    return measure


def _checkpoint_bench(repeats: int = 3) -> Callable[[float], Timing]:
    """How long a training waits per checkpoint with a full replay buffer: written beside it against in line."""

    def measure(scale: float) -> Timing:
        trainer = _trainer(1, 0)
        replay = trainer.replay
        fill = np.random.default_rng(0)
        for name in ("images", "next_images"):
            getattr(replay, name)[:] = fill.integers(0, 256, getattr(replay, name).shape, dtype=np.uint8)
        replay.size = replay.capacity
        n = max(2, round(repeats * scale))
        beside, inline = [], []
        try:
            for _ in range(n):
                for wait, times in ((False, beside), (True, inline)):
                    start = time.perf_counter()
                    trainer.save_checkpoint(wait=wait)
                    times.append((time.perf_counter() - start) * 1e6)
                    trainer.wait_for_checkpoint()
            size_mb = trainer.checkpoint_path.stat().st_size / 1e6
        finally:
            trainer.wait_for_checkpoint()
            shutil.rmtree(trainer.checkpointer.run_dir, ignore_errors=True)
        med, ref = float(np.median(beside)), float(np.median(inline))
        return Timing("", "", med, min(beside), max(beside), n, reference="the checkpoint written in line",
                      reference_median=ref, note=f"a {size_mb:.0f} MB checkpoint every 50,000 samples")

    return measure


def _size_bench(name: str) -> Callable[[float], Timing]:
    def measure(scale: float) -> Timing:
        r = _collect(_child(_train_job(False, samples=800, network=name)))
        per = r["per_sample_us"]
        return Timing("", "", per, per, per, 1, note=f"{per * 1e6 / 6e7:.1f} min per million samples; "
                                                     f"{r['threads']} threads")

    return measure


# -- the harness around the episodes: the store, the start-up, the command's overhead --------------------------
HARNESS = ["controller=heuristic", "filter.passive_pf=false", "evaluate.n_jobs=1"]
"""The fastest configuration (heuristic, the EKF only), one worker: where the harness's share is largest."""


def _scratch(prefix: str) -> Path:
    folder = Path(tempfile.mkdtemp(prefix=prefix))
    atexit.register(shutil.rmtree, folder, True)
    return folder


def _store_row(seed: int) -> dict:
    from wfmon.store.episodes import COLUMNS

    row = {c: 0.123456789 * (i + 1) for i, c in enumerate(COLUMNS)}
    row.update(controller="heuristic", filter="ekf", penalty="off", over_fire=0.0, error_rate=0.1, profile="default",
               seed=seed, fire_cells_flown_over=2808, fire_cells_observed=1743, fire_steps=40, cells_burned_total=2500,
               config_hash="0123456789ab", policy="")
    return row


def _store_case(rows: int) -> Case:
    """Append one row to a folder holding ``rows`` of one config, the store's index warm (as in a job)."""
    import pandas as pd

    from wfmon.files import write_csv
    from wfmon.store.episodes import EPISODE_FILE, EpisodeStore, order_columns

    folder = _scratch("wfmon-bench-store-")
    frame = pd.DataFrame([_store_row(s) for s in range(rows)])
    write_csv(frame.reindex(columns=order_columns(frame.columns)), folder / EPISODE_FILE)
    store = EpisodeStore(folder)
    store.seeds("0123456789ab")  # a job reads its folder's seeds once before its first episode
    state = {"seed": rows}

    def run() -> None:
        store.append([_store_row(state["seed"])])
        state["seed"] += 1

    return (lambda: None), run


def _wfmon() -> list[str]:
    """The installed ``wfmon`` command where there is one (else ``python -m wfmon.cli``)."""
    script = Path(sys.executable).with_name("wfmon")
    return [str(script)] if script.exists() else [sys.executable, "-m", "wfmon.cli"]


def _spread(values: list[float], **timing) -> Timing:
    """A row from whole-run measurements: their median, p10 and p90."""
    return Timing("", "", float(np.median(values)), float(np.percentile(values, 10)),
                  float(np.percentile(values, 90)), len(values), **timing)


def _evaluate_command(folder: Path, seeds: int, first_seed: int = 0, *extra: str) -> dict:
    """A real ``wfmon evaluate`` of :data:`HARNESS` in a fresh process: its start-up (to the first episode's start,
    which ``-v`` logs), and the rest against its episodes' own times (``wall_time_s`` of the rows it flew)."""
    import pandas as pd

    args = [f"seeds={seeds}", f"first_seed={first_seed}", *extra]
    started = time.time()
    done = subprocess.run([*_wfmon(), "evaluate", "-v", "evaluate.quiet=true", *HARNESS, f"evaluate.dir={folder}",
                           *args], capture_output=True, text=True)
    ended = time.time()
    if done.returncode != 0:
        raise RuntimeError(f"wfmon evaluate {' '.join(args)} failed: {done.stderr.strip().splitlines()[-1:]}")
    marks = [line for line in done.stdout.splitlines() if "the first episode starts at " in line]
    if not marks:
        raise RuntimeError(f"wfmon evaluate {' '.join(args)} flew no episode")
    first_at = float(marks[0].split("the first episode starts at ")[1].split()[0])
    rows = pd.read_csv(folder / "episodes.csv")
    episodes = float(rows.wall_time_s[rows.seed.between(first_seed, first_seed + seeds - 1)].sum())
    return {"startup_s": first_at - started, "rest_s": ended - first_at, "episodes_s": episodes}


def _overhead_bench(existing: int, seeds: int = 50) -> Callable[[float], Timing]:
    """From the first episode's start to the command's end, over the sum of its episodes' own times."""

    def measure(scale: float) -> Timing:
        import pandas as pd

        ratios = []
        for _ in range(max(1, round(2 * scale))):
            folder = _scratch("wfmon-bench-overhead-")
            if existing:  # a folder already holding ``existing`` rows of this config: fly 50, copy them out
                _evaluate_command(folder, seeds, 10 * existing)
                rows = pd.read_csv(folder / "episodes.csv")
                many = pd.concat([rows] * (existing // len(rows)), ignore_index=True)
                many["seed"] = range(10 * existing, 10 * existing + len(many))
                many.to_csv(folder / "episodes.csv", index=False)
            run = _evaluate_command(folder, seeds)
            ratios.append(run["rest_s"] / run["episodes_s"])
        return Timing("", "", float(np.median(ratios)), float(np.min(ratios)), float(np.max(ratios)), len(ratios),
                      unit="x", target=1.05,
                      note=f"{seeds} episodes, {run['episodes_s']:.1f} s of their own; after the first episode "
                           f"started {run['rest_s']:.1f} s; start-up {run['startup_s']:.2f} s")

    return measure


def _startup_bench(repeats: int = 5) -> Callable[[float], Timing]:
    """A non-DQN ``wfmon evaluate``: from starting the process to its first episode's start (compose, checks)."""

    def measure(scale: float) -> Timing:
        times = [_evaluate_command(_scratch("wfmon-bench-startup-"), 1, 0, "time_limit_s=5")["startup_s"]
                 for _ in range(max(3, round(repeats * scale)))]
        return _spread(times, unit="s", target=2.0)

    return measure


def _help_bench(repeats: int = 5) -> Callable[[float], Timing]:
    """``wfmon --help`` in a fresh process, start to end (the installed command where there is one)."""
    command = _wfmon()

    def measure(scale: float) -> Timing:
        times = []
        for _ in range(max(3, round(repeats * scale))):
            start = time.perf_counter()
            subprocess.run([*command, "--help"], check=True, capture_output=True)
            times.append(time.perf_counter() - start)
        return _spread(times, unit="s", target=0.5)

    return measure


def _rss_bench(size: int, target_mb: float) -> Callable[[float], Timing]:
    def measure(scale: float) -> Timing:
        r = _collect(_child({"job": "pf_episode", "size": size}))
        return Timing("", "", r["peak_mb"], r["peak_mb"], r["peak_mb"], 1, unit="MB", target=target_mb,
                      note=f"the process at start: {r['start_mb']:.0f} MB, with the episode's modules and "
                           f"arrays: {r['imported_mb']:.0f} MB; the PF's state: {r['state_mb']:.0f} MB")

    return measure


BENCHMARKS = [
    Benchmark("fire_step", "one fire step, 100 x 100", timed(lambda: _fire_step(1), 2000,
              reference=("plain NumPy fire step", lambda: _numpy_fire(1)))),
    Benchmark("fire_step_batch40", "one batched fire step, 40 x 100 x 100", timed(lambda: _fire_step(40), 300,
              reference=("plain NumPy fire step", lambda: _numpy_fire(40)))),
    Benchmark("camera_observe", "camera observations, 2 aircraft, one decision", timed(_camera, 2000)),
    Benchmark("ekf_update", "EKF update for 2 aircraft's observations of one decision", timed(_ekf_update, 2000)),
    Benchmark("pf_predict", "PF propagation, 40 particles, one fire step", timed(_pf_predict, 100,
              reference=("one pass copying the PF's state", _pf_state_copy), target_ratio=1.5)),
    Benchmark("pf_update", "PF observation update, 40 particles, one decision", timed(_pf_update, 500)),
    Benchmark("gif_frame", "wfmon simulate's GIF: one frame of four panels drawn and encoded (121 frames a run)",
              timed(lambda: _gif(write_gif), 3, warmup=0, per=121,
                    reference=("matplotlib's PillowWriter, a full redraw per frame",
                               lambda: _gif(pillow_writer_gif)), target_ratio=0.2), slow=True),
    Benchmark("episode_random", "one whole random episode (fire + 2 aircraft + cameras)", timed(_episode, 40)),
    Benchmark("episode_random_ekf", "one whole random episode with the EKF",
              timed(lambda: _episode(FilterKind.ekf), 20)),
    Benchmark("episode_random_pf", "one whole random episode with the PF", timed(lambda: _episode(FilterKind.pf), 10)),
    Benchmark("episode_receding_horizon", "one whole receding-horizon episode with the EKF",
              timed(lambda: _episode(FilterKind.ekf, "receding_horizon"), 3, warmup=1)),
    Benchmark("dqn_act", "DQN forward pass for 16 states (8 envs x 2 aircraft), per state",
              timed(_dqn_act, 200, per=16)),
    Benchmark("dqn_update", "DQN batch-32 gradient step (Huber loss, target network)", _update_bench("default")),
    Benchmark("train_sample", "training, per sample (learning throughout, 1600 samples a run, EKF)", _train_bench()),
    Benchmark("train_beside", "training per sample, two trainings side by side", _beside_bench()),
    Benchmark("checkpoint_stall", "time a training waits per checkpoint (replay buffer full, 70,000 samples)",
              _checkpoint_bench()),
    Benchmark("pf_episode_rss_100", "peak memory of a process flying one PF episode, grid 100",
              _rss_bench(100, 250.0)),
    Benchmark("pf_episode_rss_400", "peak memory of a process flying one PF episode, grid 400",
              _rss_bench(400, 800.0), slow=True),
    Benchmark("train_sample_pf", "the same with the PF as belief (plus the reward's EKF), per sample",
              _train_bench("pf", 800, 1), slow=True),
    *[Benchmark(f"dqn_update_{name}", f"DQN update, network {name} ({p.image_size} px, {p.conv_filters} filters, "
                f"dense {p.image_dense}/{p.head_dense})", _update_bench(name), slow=True)
      for name, p in NETWORKS.items() if name != "default"],
    *[Benchmark(f"train_sample_{name}", f"training per sample, network {name}", _size_bench(name), slow=True)
      for name in NETWORKS],
    Benchmark("evaluate_1_worker", "wfmon evaluate, 20 random episodes with EKF + PF, 1 worker, per episode",
              timed(lambda: _evaluate(1), 3, warmup=1, per=20), slow=True),
    Benchmark("evaluate_2_workers", "the same on 2 workers (one thread each), per episode, beside 1 worker of one "
              "thread (target: 1.9x faster)", timed(lambda: _evaluate(2), 3, warmup=1, per=20, reference=(
                  "1 worker, 1 thread", lambda: _evaluate(1, threads=1)), target_ratio=1 / 1.9), slow=True),
    Benchmark("store_append_100", "store one episode's row into a folder of 100 rows", timed(lambda: _store_case(100),
              300, target=5000.0)),
    Benchmark("store_append_10000", "the same into a folder of 10,000 rows", timed(
              lambda: _store_case(10_000), 300, reference=("100 rows", lambda: _store_case(100)), target=5000.0)),
    Benchmark("store_append_100000", "the same into a folder of 100,000 rows", timed(
              lambda: _store_case(100_000), 300, reference=("100 rows", lambda: _store_case(100)), target=5000.0),
              slow=True),
    Benchmark("help_startup", "wfmon --help, a fresh process, start to end", _help_bench()),
    Benchmark("evaluate_startup", "wfmon evaluate (heuristic, EKF only): process start to its first episode",
              _startup_bench(), slow=True),
    Benchmark("harness_overhead", "wfmon evaluate, 50 heuristic EKF-only episodes, 1 worker, into an empty folder: "
              "first episode's start to the command's end over the episodes' own times", _overhead_bench(0),
              slow=True),
    Benchmark("harness_overhead_10k", "the same, 50 more into a folder of 10,000 rows of that config",
              _overhead_bench(10_000), slow=True),
    Benchmark("sweep_quick", "wfmon evaluate --sweep sweeps/quick.yaml, whole sweep, fresh folder",
              timed(lambda: _sweep("quick"), 3, warmup=0), slow=True),
]


def run_benchmarks(benchmarks: list[Benchmark] | None = None, scale: float = 1.0) -> Iterator[Timing]:
    """Run each benchmark; yields one :class:`Timing` per benchmark as it finishes.

    Args:
        benchmarks: which to run (default: all).
        scale: multiplies every benchmark's repeat count (at least 3 repeats of a timed one).
    """
    for bench in benchmarks or BENCHMARKS:
        load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
        timing = bench.measure(scale)
        release_slot()  # a row that trained or flew episodes here took one: the next rows' children must not see it
        yield replace(timing, name=bench.name, description=bench.description, load_1m=round(load, 2))

