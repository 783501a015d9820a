"""The trainer as it was before it was made faster, kept callable so that ``wfmon bench`` measures against it.

:class:`BaselineTrainer` is :class:`~wfmon.learn.trainer.Trainer` with the old
pieces put back: the network's ReLU before each pooling, acting under
``no_grad`` with the learner's own weights, each update run where it falls due
on the whole batch on torch's own threads (``train.threads``, 2 by default),
a replay buffer written in full before the first sample, and checkpoints
written while the training waits. Its
process should also leave glibc's allocator as it is
(:func:`wfmon.runtime.tune_allocator` not called): ``wfmon bench`` runs it in a
fresh process of its own for that.

``python -m wfmon.bench.baseline_trainer [key=value ...]`` runs a whole training with
it, from the same config and overrides as ``wfmon train`` (resuming from its
checkpoint likewise), so that a full-length run can be set beside the new
trainer's on the same seed. Give it its own ``train.name`` or ``train.run_dir``:
the two trainers' checkpoints are not interchangeable.
"""

from __future__ import annotations

import sys

import numpy as np
import torch
from torch import nn

from wfmon.control.dqn import QNetwork
from wfmon.learn.replay import ReplayBuffer
from wfmon.learn.trainer import Trainer


def relu_then_pool(network: QNetwork) -> QNetwork:
    """Put each ReLU back before its pooling, and out of place (the same function and parameters, more work)."""
    for module in network.modules():
        if isinstance(module, nn.ReLU):
            module.inplace = False
    mods = list(network.image)
    for i, module in enumerate(mods[:-1]):
        if isinstance(module, nn.MaxPool2d) and isinstance(mods[i + 1], nn.ReLU):
            mods[i], mods[i + 1] = mods[i + 1], mods[i]
    network.image = nn.Sequential(*mods)
    return network


class BaselineTrainer(Trainer):
    """The old loop: see the module docstring."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        relu_then_pool(self.learner.q)
        relu_then_pool(self.learner.target)
        old = self.replay
        self.replay = ReplayBuffer(old.capacity, old.images.shape[1:], old.scalars.shape[1])
        self.replay.next_images[:] = 0  # zeros_like wrote every page
        self.replay.next_scalars[:] = 0

    def save_checkpoint(self, wait: bool = True) -> None:
        super().save_checkpoint(wait=True)  # the old loop waited for its disk

    def _configure(self) -> int:
        from wfmon.runtime import take_slot

        take_slot()  # so that a new trainer beside it shares the cores; its own count stays the old one
        return self.params.threads or 2

    def _set_workers(self, n: int) -> None:
        self.learner.workers = self.params.threads or 2
        torch.set_num_threads(self.learner.workers)

    def _learn_due(self, n: int) -> None:
        for _ in range(n):
            self._record_loss(self._update())

    def _act(self, images: np.ndarray, scalars: np.ndarray) -> np.ndarray:
        eps = self.epsilon()
        with torch.no_grad():
            greedy = self.learner.q(torch.from_numpy(images), torch.from_numpy(scalars)).argmax(1).numpy()
        explore = self.rng.random(len(greedy)) < eps
        return np.where(explore, self.rng.integers(0, 2, len(greedy)), greedy)

    def _update(self) -> float:
        p, learner = self.params, self.learner
        batch = self.replay.sample(self.rng, p.batch_size)
        q = learner.q(batch["images"], batch["scalars"]).gather(1, batch["actions"][:, None]).squeeze(1)
        with torch.no_grad():
            best = learner.target(batch["next_images"], batch["next_scalars"]).max(1).values
            target = batch["rewards"] + p.gamma * best * (~batch["terminal"]).float()
        loss = nn.functional.smooth_l1_loss(q, target)
        learner.optimizer.zero_grad()
        loss.backward()
        learner.optimizer.step()
        self.updates += 1
        if self.updates % p.target_sync == 0:
            learner.target.load_state_dict(learner.q.state_dict())
        return loss.detach().item()


def main(overrides: list[str]) -> None:
    """Train with the old loop, as ``wfmon train`` would with the same overrides (glibc's allocator untouched)."""
    from wfmon.app.train import TrainingRun, run_training
    from wfmon.app.user_errors import check_overrides, reported
    from wfmon.compose.config import load_config

    with reported("the config", "read"):
        raw, cfg = load_config(check_overrides(overrides))
    with reported(cfg.train.run_dir):
        run = TrainingRun.prepare(raw, cfg)
        result, run_dir, policy = run_training(run, run.trainer(BaselineTrainer))
    print(f"{result.samples} samples, {result.updates} updates, {result.episodes} episodes")
    print(f"curve: {run_dir / 'curve.csv'}; policy: {policy}")


if __name__ == "__main__":
    import typer

    try:
        main(sys.argv[1:])
    except typer.Exit as exc:  # fail(): its line is printed
        sys.exit(exc.exit_code)
