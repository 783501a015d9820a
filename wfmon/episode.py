"""The episode loop: an environment, a policy, and what to record each decision."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from wfmon.camera import Observations
from wfmon.environment import WildfireEnv
from wfmon.filters import BeliefFilter
from wfmon.metrics import EpisodeMetrics, MetricsRecorder
from wfmon.seeding import Stream, rng_for

Policy = Callable[[WildfireEnv, Observations], np.ndarray]
"""Maps the env (poses) and the last images to one action per aircraft."""


def random_policy(rng: np.random.Generator) -> Policy:
    """Each decision, each aircraft banks -5 or +5 deg with equal probability."""

    def act(env: WildfireEnv, obs: Observations) -> np.ndarray:
        return rng.integers(0, 2, size=env.n_aircraft)

    return act


@dataclass
class Trace:
    """Per-decision record of an episode, one entry per decision instant."""

    time_s: list[float] = field(default_factory=list)
    fire_step: list[int] = field(default_factory=list)
    burning_cells: list[int] = field(default_factory=list)
    pos_m: list[np.ndarray] = field(default_factory=list)
    heading_rad: list[np.ndarray] = field(default_factory=list)
    bank_rad: list[np.ndarray] = field(default_factory=list)
    actions: list[np.ndarray] = field(default_factory=list)
    seen: list[np.ndarray] = field(default_factory=list)
    seen_burning: list[np.ndarray] = field(default_factory=list)

    def record(self, env: WildfireEnv, obs: Observations) -> None:
        a = env.aircraft
        self.time_s.append(env.time_s)
        self.fire_step.append(env.fire.steps)
        self.burning_cells.append(int(env.burning.sum()))
        self.pos_m.append(a.pos_m.copy())
        self.heading_rad.append(a.heading_rad.copy())
        self.bank_rad.append(a.bank_rad.copy())
        truth = env.burning.reshape(-1)
        counts = [obs.of(i)[0] for i in range(env.n_aircraft)]
        self.seen.append(np.array([len(np.unique(c)) for c in counts]))
        self.seen_burning.append(np.array([int(truth[np.unique(c)].sum()) for c in counts]))

    def to_frame(self):
        """Long format, one row per decision per aircraft (pandas DataFrame)."""
        import pandas as pd

        n_dec, n_air = len(self.time_s), len(self.pos_m[0])
        actions = np.full((n_dec, n_air), -1)
        if self.actions:
            actions[: len(self.actions)] = np.array(self.actions)
        pos = np.array(self.pos_m)
        rep = lambda x: np.repeat(np.asarray(x), n_air)  # noqa: E731
        return pd.DataFrame({
            "decision": rep(np.arange(n_dec)),
            "time_s": rep(self.time_s),
            "fire_step": rep(self.fire_step),
            "burning_cells": rep(self.burning_cells),
            "aircraft": np.tile(np.arange(n_air), n_dec),
            "x_m": pos[:, :, 0].ravel(),
            "y_m": pos[:, :, 1].ravel(),
            "heading_deg": np.rad2deg(np.array(self.heading_rad)).ravel(),
            "bank_deg": np.rad2deg(np.array(self.bank_rad)).ravel(),
            "action": actions.ravel(),
            "cells_seen": np.array(self.seen).ravel(),
            "fire_cells_seen": np.array(self.seen_burning).ravel(),
        })


def run_episode(
    env: WildfireEnv,
    policy: Policy,
    seed: int,
    belief: BeliefFilter | None = None,
    passive: BeliefFilter | None = None,
    on_decision: Callable[[WildfireEnv, Observations], None] | None = None,
) -> EpisodeMetrics:
    """Run one episode to its end and measure it.

    At every decision instant (the first included) the images are taken, every
    filter folds them in (after one ``predict`` per fire step since the last
    instant), the metrics are recorded, then ``on_decision`` is called.

    Args:
        env: the world.
        policy: chooses the actions.
        seed: the episode's seed (fire, start poses, image noise, filter).
        belief: the filter whose map is the belief (the map error is its).
        passive: a filter run beside it on the same images (the "EKF + PF"
            particle filter), for its wind estimate.
        on_decision: called at every decision instant, after the filters.
    """
    filters = [f for f in (belief, passive) if f is not None]
    obs = env.reset(seed)
    for f in filters:
        f.reset(rng_for(seed, Stream.FILTER))
    metrics = MetricsRecorder(env)

    def after_images(obs: Observations) -> None:
        for f in filters:
            f.update(obs)
        wind = next((w for f in filters if (w := f.wind_estimate()) is not None), None)
        metrics.record(obs, belief.belief() if belief is not None else None, wind)
        if on_decision:
            on_decision(env, obs)

    after_images(obs)
    done = env.done
    while not done:
        obs, done = env.step(policy(env, obs))
        for f in filters:
            for _ in range(env.fire_steps_last):
                f.predict()
        after_images(obs)
    return metrics.result()


def policy_rng(seed: int) -> np.random.Generator:
    """The controller's own random stream for a seed, independent of the env's."""
    return rng_for(seed, Stream.POLICY)
