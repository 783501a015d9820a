"""The episode loop: the world, the filters, a controller, the reward and the metrics."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from wfmon.belief import FilterSet
from wfmon.seeding import Stream, rng_for
from wfmon.sim.camera import Observations
from wfmon.sim.world import WildfireEnv
from wfmon.task.decision import Controller, DecisionContext
from wfmon.task.metrics import EpisodeMetrics, MetricsRecorder
from wfmon.task.reward import BeliefTracker, PenaltyParams, RewardFunction, RewardParams


class Episode:
    """One episode in progress: steps the world, folds the images into the filters, scores each decision.

    The pieces are plain objects, so the evaluation loop (:func:`run_episode`)
    and the training loop (several episodes side by side) share this one class.
    """

    def __init__(self, env: WildfireEnv, filters: FilterSet | None = None,
                 reward: RewardParams | None = None, penalty: PenaltyParams | None = None,
                 reward_fn: RewardFunction | None = None):
        self.env = env
        self.filters = filters or FilterSet()
        f = env.fire_params
        self.tracker = BeliefTracker(f.shape, f.cell_m, reward or RewardParams(), penalty or PenaltyParams(),
                                     reward_fn)
        self.metrics: MetricsRecorder | None = None
        self.returns = np.zeros(env.n_aircraft)
        self.last_rewards = np.zeros(env.n_aircraft)
        self.obs: Observations | None = None
        self.belief: np.ndarray | None = None  # the belief map of this decision
        self.belief_ever: np.ndarray | None = None  # cells ever in the belief map this episode
        self._reward_belief: np.ndarray | None = None  # the map the reward counts

    def reset(self, seed: int) -> Observations:
        env = self.env
        obs = env.reset(seed)
        for f in self.filters.all():
            f.reset(rng_for(seed, Stream.FILTER))
        self.metrics = MetricsRecorder(env)
        self.returns[:] = 0.0
        self.last_rewards[:] = 0.0
        self.belief_ever = None
        self._fold(obs)
        self.tracker.reset(self._reward_belief, obs, env.time_s)
        self._record(obs)
        return obs

    def context(self) -> DecisionContext:
        """What a controller may see now."""
        a = self.env.aircraft
        return DecisionContext(a.pos_m, a.heading_rad, a.bank_rad, self.env.time_s, self.belief,
                               self.tracker.ever, self.tracker.last_seen_s, self.belief_ever)

    def step(self, actions: np.ndarray) -> bool:
        """Fly one decision; returns whether the episode has ended. Rewards land in ``last_rewards``."""
        env = self.env
        obs, done = env.step(actions)
        for f in self.filters.all():
            for _ in range(env.fire_steps_last):
                f.predict()
        self._fold(obs)
        if self._reward_belief is not None:
            self.last_rewards = self.tracker.step(self._reward_belief, obs, env.aircraft.pos_m, env.time_s)
        self.returns += self.last_rewards
        self._record(obs)
        return done

    def run(self, controller: Controller, seed: int,
            on_decision: Callable[[Episode, np.ndarray | None], None] | None = None) -> EpisodeMetrics:
        """Reset to ``seed`` and fly ``controller`` to the end; the metrics (``on_decision``: as
        :func:`run_episode` calls it)."""
        self.reset(seed)
        controller.reset(seed)
        done = self.env.done
        while not done:
            actions = controller.act(self.context())
            if on_decision:
                on_decision(self, actions)
            done = self.step(actions)
        if on_decision:
            on_decision(self, None)
        return self.result()

    def result(self) -> EpisodeMetrics:
        rewarded = self.tracker.ever if self.filters.reward is not None else None
        return self.metrics.result(float(self.returns.mean()), rewarded)

    def _fold(self, obs: Observations) -> None:
        """Fold the images into every filter; take each map once for this decision."""
        self.obs = obs
        for f in self.filters.all():
            f.update(obs)
        fs = self.filters
        self.belief = fs.belief.belief() if fs.belief is not None else None
        if self.belief is not None:
            if self.belief_ever is None:
                self.belief_ever = self.belief.copy()
            else:
                self.belief_ever |= self.belief
        self._reward_belief = self.belief if fs.reward is fs.belief else (
            fs.reward.belief() if fs.reward is not None else None)

    def _record(self, obs: Observations) -> None:
        wind = next((w for f in self.filters.all() if (w := f.wind_estimate()) is not None), None)
        passive = self.filters.passive
        self.metrics.record(obs, self.belief, wind, passive.belief() if passive is not None else None)


def run_episode(
    env: WildfireEnv,
    controller: Controller,
    seed: int,
    filters: FilterSet | None = None,
    reward: RewardParams | None = None,
    penalty: PenaltyParams | None = None,
    on_decision: Callable[[Episode, np.ndarray | None], None] | None = None,
    reward_fn: RewardFunction | None = None,
) -> EpisodeMetrics:
    """Run one episode to its end and measure it.

    At every decision instant (the first included) the images are taken, every
    filter folds them in (after one ``predict`` per fire step since the last
    instant), the reward and the metrics are recorded, then ``on_decision`` is
    called with the episode and the actions about to be flown (None at the end).

    Args:
        env: the world.
        controller: chooses the actions.
        seed: the episode's seed (fire, start poses, image noise, filter, controller).
        filters: belief, passive and reward filters (none: no belief map).
        reward, penalty: the reward's constants and the over-fire penalty.
        on_decision: a hook for traces and animations.
        reward_fn: a reward of one's own instead of the paper's (:class:`~wfmon.task.reward.RewardFunction`).
    """
    return Episode(env, filters, reward, penalty, reward_fn).run(controller, seed, on_decision)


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
    rewards: list[np.ndarray] = field(default_factory=list)
    seen: list[np.ndarray] = field(default_factory=list)
    seen_burning: list[np.ndarray] = field(default_factory=list)

    def record(self, episode: Episode, actions: np.ndarray | None) -> None:
        env, obs = episode.env, episode.obs
        a = env.aircraft
        self.time_s.append(env.time_s)
        self.fire_step.append(env.fire.steps)
        self.burning_cells.append(int(env.burning.sum()))
        self.pos_m.append(a.pos_m.copy())
        self.heading_rad.append(a.heading_rad.copy())
        self.bank_rad.append(a.bank_rad.copy())
        self.actions.append(np.full(env.n_aircraft, -1) if actions is None else np.asarray(actions).copy())
        self.rewards.append(episode.last_rewards.copy())
        truth = env.burning.reshape(-1)
        cells = [np.unique(obs.of(i)[0]) for i in range(env.n_aircraft)]
        self.seen.append(np.array([len(c) for c in cells]))
        self.seen_burning.append(np.array([int(truth[c].sum()) for c in cells]))

    def to_frame(self):
        """Long format, one row per decision per aircraft (pandas DataFrame)."""
        import pandas as pd

        n_dec, n_air = len(self.time_s), len(self.pos_m[0])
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
            "action": np.array(self.actions).ravel(),
            "reward": np.array(self.rewards).ravel(),
            "cells_seen": np.array(self.seen).ravel(),
            "fire_cells_seen": np.array(self.seen_burning).ravel(),
        })
