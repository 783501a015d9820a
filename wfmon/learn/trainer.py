"""Deep Q-learning of the bank controller (paper Sec. III; docs/model.md "DQN controller").

Both aircraft share one network and one replay buffer. ``envs`` episodes run side by side and step as one
batch (:mod:`wfmon.learn.episodes`). Epsilon falls linearly; the first ``learning_starts`` samples are random
(with ``init_policy``, fine-tuning a trained policy, they are epsilon-greedy on it) and no update happens
before them; one gradient step (Huber loss on the one-step target of a target network) per ``train_every``
samples; the target network is synced every ``target_sync`` updates (:mod:`wfmon.learn.learner`, which also
says how the actor and the learner share the cores without changing a result). An episode that ends at the
time limit is truncated (its last target bootstraps); one that ends with the fire at the edge, or burnt
out, terminates.

Checkpoints (:mod:`wfmon.learn.checkpoint`) are copied every ``checkpoint_every`` samples and written while
training goes on; running the same command again resumes from the last one. The episodes in flight are
saved with it and fly on, so a run stopped and resumed gives, bit for bit, the curve and policy of one never
stopped (only ``wall_s`` differs: the training's wall time, continued from the last curve row on resume).
Each checkpoint also leaves its Q-network as a policy file, ``snapshots/<samples>.pt``.
"""

from __future__ import annotations

import copy
import math
import pickle
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np
import torch

from wfmon.control.dqn import PolicyError, QNetwork
from wfmon.control.features import N_SCALARS, DQNParams
from wfmon.errors import first_line
from wfmon.learn.checkpoint import Checkpointer, pack_in_flight, unpack_in_flight
from wfmon.learn.episodes import EpisodeBatch
from wfmon.learn.learner import Learner
from wfmon.learn.params import TrainParams
from wfmon.learn.replay import ReplayBuffer
from wfmon.runtime import configure, set_threads, share_threads
from wfmon.task.decision import World
from wfmon.task.episode import Episode

THREAD_CHECK_S = 2.0
"""With ``train.threads=0`` the trainer recounts the wfmon processes beside it this often, in seconds
(``wfmon.runtime``; a few lock files). Two trainings started together both count one at first: the first
gives a thread back at its next count. The thread count never changes a result (``learner.SPLITS``)."""


@dataclass
class TrainResult:
    samples: int
    updates: int
    episodes: int
    curve: list[dict]
    resumed_from: int  # the samples of the checkpoint it resumed from (0: started afresh)


class Monitor(Protocol):
    """What watches a training as it goes (:class:`wfmon.app.monitor.TrainingMonitor`: curve file, TensorBoard)."""

    def episode(self, row: dict) -> None:
        """A finished episode's curve row, just appended to the trainer's ``curve``."""

    def checkpoint(self, samples: int) -> None:
        """A checkpoint was taken at ``samples``."""


class Trainer:
    """One training run: ``make_episode`` builds an :class:`Episode` (world, filters, reward) per slot, or per
    training episode when ``train.error_rate_range`` draws each one's error rate (called with it)."""

    def __init__(self, params: TrainParams, dqn: DQNParams, world: World,
                 make_episode: Callable[..., Episode], run_dir: Path, fingerprint: str,
                 progress: Callable[[int, dict], None] | None = None, meta: dict | None = None,
                 monitor: Monitor | None = None, trusted_modules: tuple[str, ...] = ()):
        self.params, self.dqn, self.world = params, dqn, world
        self.trusted_modules = trusted_modules  # the plug-ins' modules: their classes may be in the checkpoint
        self.progress, self.monitor = progress, monitor
        torch.manual_seed(params.seed)
        self.rng = np.random.default_rng(params.seed)  # the exploration's and the replay sampling's
        self.learner = Learner(params, dqn)
        self.checkpointer = Checkpointer(run_dir, fingerprint, dqn, meta)
        self.replay = ReplayBuffer(params.replay_size, (dqn.channels, dqn.image_size, dqn.image_size), N_SCALARS,
                                   discounts=params.n_step > 1)
        self.batch = EpisodeBatch(make_episode, params.envs, world, dqn, params.seed, params.error_rate_range)
        self.samples = self.updates = self.episodes = 0
        self.curve: list[dict] = []
        self.losses: list[float] = []
        self.resumed_from = 0
        self._wall0 = time.perf_counter()

    # -- what the commands read ------------------------------------------------------------------------------
    @property
    def policy_network(self) -> QNetwork:
        return self.learner.policy_network

    @property
    def checkpoint_path(self) -> Path:
        return self.checkpointer.path

    def snapshot_path(self, samples: int) -> Path:
        return self.checkpointer.snapshot_path(samples)

    @property
    def workers(self) -> int:
        return self.learner.workers

    def epsilon(self) -> float:
        """Random actions until ``learning_starts``, unless the network starts from a trained policy."""
        if not self.params.init_policy and self.samples < self.params.learning_starts:
            return 1.0
        return self.params.epsilon(self.samples)

    # -- the loop --------------------------------------------------------------------------------------------
    def run(self) -> TrainResult:
        p = self.params
        self._set_workers(self._configure())
        next_share = time.monotonic() + THREAD_CHECK_S
        next_checkpoint = (self.samples // p.checkpoint_every + 1) * p.checkpoint_every
        self.batch.begin()
        while self.samples < p.samples:
            images, scalars = self.batch.observe()
            actions = self._act(images, scalars)
            for k, rows, episode, done in self.batch.step(actions):
                terminal = np.full(len(actions[rows]), episode.env.terminated)
                self._store(k, (images[rows], scalars[rows], actions[rows], episode.last_rewards), terminal, done)
                if done:
                    self._log_episode(episode)
            before = self.samples
            self.samples += len(actions)
            if self.samples >= p.learning_starts and self.replay.size >= p.batch_size:
                self._learn_due(self.samples // p.train_every - before // p.train_every)
            if self.progress:
                self.progress(self.samples - before, self._status())
            if p.threads == 0 and time.monotonic() >= next_share:  # another training may have started or ended
                self._set_workers(set_threads(share_threads()))
                next_share = time.monotonic() + THREAD_CHECK_S
            if self.samples >= next_checkpoint and self.samples < p.samples:
                self.save_checkpoint(wait=False)
                next_checkpoint += p.checkpoint_every
        self.save_checkpoint()
        self.checkpointer.close()
        self._set_workers(0)
        return TrainResult(self.samples, self.updates, self.episodes, self.curve, self.resumed_from)

    def _configure(self) -> int:
        """Tune this process for training, take a compute slot; the thread count to use."""
        return configure(self.params.threads, slot=True)

    def _set_workers(self, n: int) -> None:
        self._record_loss(self.learner.set_workers(n))

    def _act(self, images: np.ndarray, scalars: np.ndarray) -> np.ndarray:
        return self.learner.act(images, scalars, self.epsilon(), self.rng)

    def _learn_due(self, n: int) -> None:
        """Run the ``n`` updates now due, the actor one update behind the learner (:mod:`wfmon.learn.learner`)."""
        for _ in range(n):
            self._record_loss(self.learner.finish())
            self.learner.sync_actor()
            batch = self.replay.sample(self.rng, self.params.batch_size, self.learner.device)
            self.updates += 1
            self.learner.submit(batch, self.updates)

    def _record_loss(self, loss: float | None) -> None:
        if loss is not None:
            self.losses.append(loss)

    def _store(self, k: int, step: tuple, terminal: np.ndarray, done: bool) -> None:
        """Slot ``k``'s transition: into the replay buffer, or (n-step returns) into its window first."""
        next_state = self.batch.states[k]  # the state after this step (the episode's last, if it is done)
        if self.params.n_step == 1:
            self.replay.add(*step, *next_state, terminal)
        else:
            images, scalars, actions, rewards = step
            self._add_n_step(k, (images, scalars, actions, np.array(rewards)), next_state, terminal, done)

    def _add_n_step(self, k: int, step: tuple, next_state: tuple, terminal: np.ndarray, done: bool) -> None:
        """Store slot ``k``'s transitions whose n steps are complete: each first state and action, the
        discounted sum of its next n rewards, the state n steps later and the discount gamma^n to bootstrap
        with. At the episode's end the last n - 1 are stored with fewer steps (gamma^k, k < n), bootstrapping
        from the last state unless the episode terminated."""
        p, window = self.params, self.batch.windows[k]
        window.append(step)
        while len(window) == p.n_step or (done and window):
            images, scalars, actions, _ = window[0]
            ret = sum(p.gamma ** i * np.asarray(w[3], dtype=np.float64) for i, w in enumerate(window))
            self.replay.add(images, scalars, actions, ret.astype(np.float32), *next_state, terminal,
                            np.float32(p.gamma ** len(window)))
            window.popleft()

    def _log_episode(self, episode: Episode) -> None:
        self.episodes += 1
        recent = self.losses[-200:]
        self.curve.append({
            "episode": self.episodes, "samples": self.samples, "updates": self.updates,
            "epsilon": round(self.epsilon(), 4),
            "return_mean": float(episode.returns.mean()), "decisions": episode.env.decisions,
            "loss": float(np.mean(recent)) if recent else math.nan,
            "wall_s": round(time.perf_counter() - self._wall0, 2),
        })
        if self.monitor:
            self.monitor.episode(self.curve[-1])

    def _status(self) -> dict:
        recent = [row["return_mean"] for row in self.curve[-20:]]
        return {"episodes": self.episodes,
                "eps": self.epsilon(),
                "return": float(np.mean(recent)) if recent else math.nan,
                "loss": float(np.mean(self.losses[-200:])) if self.losses else math.nan}

    # -- checkpoints -----------------------------------------------------------------------------------------
    def save_checkpoint(self, wait: bool = True) -> None:
        """Write the checkpoint and its snapshot policy file (``wait=False``: beside the training)."""
        self._record_loss(self.learner.finish())
        self.checkpointer.wait()
        state = {
            **self.learner.state(),
            "replay": self.replay.state(), "samples": self.samples, "updates": self.updates,
            "episodes": self.episodes, "next_seed": self.batch.next_seed, "curve": list(self.curve),
            "losses": self.losses[-1000:], "rng": copy.deepcopy(self.rng.bit_generator.state),
            "torch_rng": torch.get_rng_state(),
        }
        if self.batch.slots:
            state["in_flight"] = pack_in_flight(self.batch.slots, self.batch.windows)
        counters = {"samples": self.samples, "updates": self.updates, "episodes": self.episodes}
        self.checkpointer.save(state, copy.deepcopy(self.policy_network), counters, wait=wait)
        if self.monitor:
            self.monitor.checkpoint(self.samples)

    def wait_for_checkpoint(self) -> None:
        self.checkpointer.wait()

    def load_checkpoint(self) -> bool:
        """Resume from the run's checkpoint if there is one; returns whether it did."""
        path = self.checkpointer.path
        blob = self.checkpointer.load(self.learner.device)
        if blob is None:
            return False
        try:
            self.learner.load(blob)
            self.replay.load(blob["replay"])
            self.samples, self.updates, self.episodes = blob["samples"], blob["updates"], blob["episodes"]
            self.batch.next_seed, self.curve, self.losses = blob["next_seed"], list(blob["curve"]), list(blob["losses"])
            self.rng.bit_generator.state = blob["rng"]
            torch.set_rng_state(blob["torch_rng"].cpu())
            if "in_flight" in blob:  # older checkpoints have none: their episodes in flight start afresh
                self.batch.slots, self.batch.windows = unpack_in_flight(blob["in_flight"], self.trusted_modules)
        except PolicyError:
            raise
        except (RuntimeError, ValueError, KeyError, TypeError, IndexError, EOFError,
                pickle.UnpicklingError, AttributeError, ImportError) as exc:  # an incomplete or foreign blob
            raise PolicyError(f"checkpoint {self.checkpointer.loaded_from or path} does not match this run: "
                              f"{type(exc).__name__}: "
                              f"{first_line(exc)}") from exc
        if self.curve:  # the curve's wall time goes on from where the stopped run left it
            self._wall0 = time.perf_counter() - self.curve[-1]["wall_s"]
        self.resumed_from = self.samples
        return True


