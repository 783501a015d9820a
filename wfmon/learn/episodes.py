"""The training episodes in flight: ``envs`` episodes side by side, stepped as one batch.

Each forward pass of the actor thus sees every aircraft of every episode. A slot whose episode ends starts
the next training seed at once, so the batch keeps its size. With ``train.error_rate_range`` each training
episode's cameras err at a rate drawn from it by the episode's seed (the slot's episode is built afresh for
it), so that one policy learns across the noise levels it will fly at.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterator

import numpy as np

from wfmon.belief import FilterSet
from wfmon.control.features import DQNParams, encode_states
from wfmon.seeding import Stream, rng_for
from wfmon.sim.world import WildfireEnv
from wfmon.task.decision import World
from wfmon.task.episode import Episode

TRAIN_SEED_OFFSET = 1_000_000
"""Training episodes use seeds from here on, apart from the evaluation seeds 0, 1, 2, ..."""


class EpisodeBatch:
    """The slots' episodes, their aircraft's encoded states, and the next training seed.

    ``windows`` holds, per slot, the last steps an n-step return still waits for (the trainer's to fill).
    """

    def __init__(self, make_episode: Callable[..., Episode], envs: int, world: World, dqn: DQNParams, seed: int,
                 error_rate_range: tuple[float, float] | list[float] = ()):
        self.make_episode, self.envs, self.world, self.dqn = make_episode, envs, world, dqn
        self.error_rate_range = tuple(error_rate_range)  # (): every episode at the camera's error rate
        self.next_seed = TRAIN_SEED_OFFSET + seed * 100_000
        self.slots: list[Episode] = []  # the episodes in flight (saved with, and read from, checkpoints)
        self.windows: list[deque] = []
        self.states: list[tuple[np.ndarray, np.ndarray]] = []

    def _encode(self, episode: Episode) -> tuple[np.ndarray, np.ndarray]:
        return encode_states(episode.context(), self.world, self.dqn)

    def _start(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Start slot ``k``'s next episode on the next training seed (at that seed's error rate, if drawn)."""
        seed = self.next_seed
        if self.error_rate_range:
            self.slots[k] = self.make_episode(error_rate_for(seed, self.error_rate_range))
        self.slots[k].reset(seed)
        self.next_seed += 1
        return self._encode(self.slots[k])

    def begin(self) -> None:
        """Fly on the episodes a checkpoint left, or start ``envs`` new ones."""
        if len(self.slots) == self.envs:
            self.states = [self._encode(e) for e in self.slots]
            return
        self.slots = [None if self.error_rate_range else self.make_episode() for _ in range(self.envs)]
        self.windows = [deque() for _ in range(self.envs)]
        self.states = [self._start(k) for k in range(self.envs)]

    @property
    def n_aircraft(self) -> int:
        return self.slots[0].env.n_aircraft

    def observe(self) -> tuple[np.ndarray, np.ndarray]:
        """Every aircraft's state, slot after slot: images ``(envs * N, 3, S, S)`` and scalars ``(envs * N, 5)``."""
        return np.concatenate([s[0] for s in self.states]), np.concatenate([s[1] for s in self.states])

    def step(self, actions: np.ndarray) -> Iterator[tuple[int, slice, Episode, bool]]:
        """Step each slot's episode by its aircraft's ``actions``, in slot order, and yield ``(slot, its rows
        of the batch, episode, done)``. A slot whose episode is done starts the next one when the caller asks
        for the next slot, so the caller reads the finished episode (its return, its last state) first."""
        n = self.n_aircraft
        for k, episode in enumerate(self.slots):
            rows = slice(k * n, (k + 1) * n)
            done = episode.step(actions[rows])
            self.states[k] = self._encode(episode)
            yield k, rows, episode, done
            if done:
                self.states[k] = self._start(k)


def error_rate_for(seed: int, error_rate_range: tuple[float, float]) -> float:
    """A training episode's image error rate: uniform in ``[low, high]``, drawn from its own seed's stream (the
    same episode seed gives the same rate, whatever the slot, and a resumed run draws the same)."""
    low, high = error_rate_range
    return float(low + (high - low) * rng_for(seed, Stream.TRAINING_ERROR_RATE).random())


def make_training_episode(world: World, make_filters: Callable[[], FilterSet], reward, penalty,
                          time_limit_s: float, fire_model: Callable | None = None,
                          make_reward: Callable | None = None) -> Callable[[], Episode]:
    """A factory of fresh episodes (each with its own env and filters; ``fire_model``: the world's, as
    :class:`~wfmon.sim.world.WildfireEnv` takes it; ``make_reward``: builds each episode's reward of one's own)."""

    def build() -> Episode:
        env = WildfireEnv(world.fire, world.aircraft, world.camera, time_limit_s=time_limit_s, fire_model=fire_model)
        return Episode(env, make_filters(), reward, penalty, make_reward and make_reward())

    return build
