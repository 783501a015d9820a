"""``wfmon simulate``: one episode of the configured controller, its trace, its GIF and its config."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from omegaconf import DictConfig, OmegaConf
from tqdm import tqdm

from wfmon.compose.build import make_controller_for, make_episode
from wfmon.compose.config import Config
from wfmon.files import atomic_write, write_csv
from wfmon.jobs.plan import check_policy
from wfmon.task.episode import Episode, Trace
from wfmon.task.metrics import EpisodeMetrics
from wfmon.task.render import Frame, bare_cells, write_gif


@dataclass(frozen=True)
class SimulateResult:
    out_dir: Path
    trace_csv: Path
    gif: Path | None
    decisions: int
    burning_cells: int
    metrics: EpisodeMetrics


def simulate(raw: DictConfig, cfg: Config, show_progress: bool = True, gif_writer=write_gif) -> SimulateResult:
    """One episode of the configured controller; writes ``trace.csv``, ``episode.gif`` and ``config.yaml``.

    ``gif_writer`` draws the frames (:func:`wfmon.task.render.write_gif`; ``wfmon bench`` passes one that keeps
    them)."""
    check_policy(cfg)  # first: a missing or bad policy file fails before anything is written
    controller = make_controller_for(cfg)
    out_dir = Path(cfg.out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    with atomic_write(out_dir / "config.yaml") as handle:
        handle.write(OmegaConf.to_yaml(raw, resolve=True))
    episode = make_episode(cfg)
    env, filters = episode.env, episode.filters
    particles = filters.particles()
    trace = Trace()
    frames: list[Frame] = []
    frame_every = max(1, round(cfg.render.frame_every_s / cfg.aircraft.decision_dt_s))
    total = math.ceil(cfg.time_limit_s / cfg.aircraft.decision_dt_s) + 1
    bar = tqdm(total=total, desc=f"simulate {cfg.controller.results_name}", unit="decision", disable=not show_progress,
               leave=False)

    def on_decision(episode: Episode, actions: np.ndarray | None) -> None:
        trace.record(episode, actions)
        if cfg.render.gif and (env.decisions % frame_every == 0 or actions is None):
            belief = filters.belief
            frames.append(Frame(
                time_s=env.time_s,
                burning=env.burning.copy(),
                fuel=env.fire.fuel[0].copy(),
                pos_m=env.aircraft.pos_m.copy(),
                heading_rad=env.aircraft.heading_rad.copy(),
                seen=[episode.obs.of(i)[0].copy() for i in range(env.n_aircraft)],
                trail_m=np.array(trace.pos_m).transpose(1, 0, 2),
                belief=belief.belief() if belief is not None else None,
                belief_name=str(cfg.filter.kind) if belief is not None else "",
                particle_wind=particles.wind.copy() if particles is not None else None,
                particle_weight=particles.weights() if particles is not None else None,
                true_wind=env.fire.wind[0].copy(),
                wind_estimate=particles.wind_estimate() if particles is not None else None,
                no_fuel=bare_cells(env.fire) if not frames else None,  # the terrain: once
            ))
        bar.update(1)

    metrics = episode.run(controller, cfg.seed, on_decision)
    bar.close()
    trace_csv = write_csv(trace.to_frame(), out_dir / "trace.csv")
    gif = None
    if cfg.render.gif:
        with tqdm(total=len(frames), desc="render", unit="frame", disable=not show_progress, leave=False) as rbar:
            gif = gif_writer(frames, out_dir / "episode.gif", extent_m=cfg.fire.extent_m,
                            fuel_max=cfg.fire.fuel_max, fps=cfg.render.fps, dpi=cfg.render.dpi,
                            progress=lambda: rbar.update(1))
    return SimulateResult(out_dir, trace_csv, gif, env.decisions, int(env.burning.sum()), metrics)
