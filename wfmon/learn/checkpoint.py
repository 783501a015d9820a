"""Training checkpoints: a run's whole state in one file, and a snapshot policy file beside it.

A checkpoint holds the networks, the optimiser, the replay buffer, the counters, the curve, both random
states and the episodes in flight (pickled, and read back through an unpickler that admits wfmon's classes
and NumPy's, nothing else); the rest loads with ``torch.load(..., weights_only=True)``. The state is copied
at one sample and written atomically, while training goes on if asked (a full checkpoint is about 1 GB).

Every member of a checkpoint carries its CRC-32 (it is a zip archive), checked before it is read
(:func:`wfmon.control.dqn.damaged_member`). A save first moves the current checkpoint to
``checkpoint.previous.pt`` and removes it only once the new one has been written and reads whole; a resume whose
checkpoint is missing or damaged falls back to the previous one with a warning (the damaged one is kept as
``checkpoint.damaged.pt``, never moved over the previous), and with none is one error.
Temporary files that a killed write left are removed when the next run opens the folder.
"""

from __future__ import annotations

import contextlib
import io
import logging
import os
import pickle
from collections import deque
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path

import torch

from wfmon.control.dqn import PolicyError, QNetwork, damaged_member, read_torch_file, save_policy, torch_save
from wfmon.control.features import DQNParams
from wfmon.files import atomic_write, sync_folder
from wfmon.task.episode import Episode

CHECKPOINT_FORMAT = "wfmon-dqn-checkpoint/1"
CHECKPOINT_FILES = ("checkpoint.pt", "checkpoint.previous.pt")
"""A run folder's checkpoints: the last, and the one before it (kept until the next reads whole)."""

log = logging.getLogger(__name__)


_EPISODE_GLOBALS = {
    ("collections", "deque"), ("numpy", "dtype"), ("numpy", "ndarray"),
    ("numpy._core.numeric", "_frombuffer"), ("numpy.core.numeric", "_frombuffer"),
    ("numpy._core.multiarray", "_reconstruct"), ("numpy.core.multiarray", "_reconstruct"),
    ("numpy.random._pickle", "__bit_generator_ctor"), ("numpy.random._pickle", "__generator_ctor"),
    ("numpy.random._pcg64", "PCG64"), ("numpy.random.bit_generator", "SeedSequence"),
    ("numpy.random.bit_generator", "__pyx_unpickle_SeedSequence"),
}
"""What a pickled training episode may name besides wfmon's own classes (arrays and random streams)."""


MOVED_MODULES = {
    "wfmon.aircraft": "wfmon.sim.aircraft", "wfmon.camera": "wfmon.sim.camera", "wfmon.fire": "wfmon.sim.fire",
    "wfmon.environment": "wfmon.sim.world", "wfmon.filters": "wfmon.belief", "wfmon.filters.ekf": "wfmon.belief.ekf",
    "wfmon.filters.particle": "wfmon.belief.particle", "wfmon.reward": "wfmon.task.reward",
    "wfmon.metrics": "wfmon.task.metrics", "wfmon.episode": "wfmon.task.episode",
    "wfmon.controllers.base": "wfmon.task.decision",
    "wfmon.app.build": "wfmon.compose.build", "wfmon.app.plugins": "wfmon.compose.plugins",
    "wfmon.app.config": "wfmon.compose.config", "wfmon.app.resources": "wfmon.compose.resources",
}
"""Where the classes a checkpoint pickles lived before the package was split into sub-packages
(2026-12-17) and before the composition layer left ``app`` (2026-12-21, a plug-in fire's factory): a checkpoint
written before a move resumes after it."""


class _EpisodeUnpickler(pickle.Unpickler):
    """Unpickles the episodes in flight of a checkpoint, and nothing else: wfmon's classes, NumPy arrays and
    generators, deques, and the classes of the ``trusted`` packages (the plug-ins' that the run's config names,
    whose code the run imports anyway). A checkpoint naming any other global (a function to call, another module) fails,
    as ``torch.load(..., weights_only=True)`` does for the rest of the checkpoint."""

    def __init__(self, file, trusted: tuple[str, ...] = ()):
        super().__init__(file)
        self.trusted = trusted

    def find_class(self, module: str, name: str):
        module = MOVED_MODULES.get(module, module)
        if (module, name) in _EPISODE_GLOBALS:
            return super().find_class(module, name)
        if any(module == top or module.startswith(f"{top}.") for top in ("wfmon", *self.trusted)):
            found = super().find_class(module, name)
            if isinstance(found, type):
                return found
        raise pickle.UnpicklingError(f"{module}.{name} is not part of a training episode")


def pack_in_flight(episodes: list[Episode], windows: list[deque]) -> torch.Tensor:
    """The episodes in flight and their n-step windows, pickled into a byte tensor (copied at this sample)."""
    return torch.frombuffer(bytearray(pickle.dumps((episodes, windows), protocol=5)), dtype=torch.uint8)


def unpack_in_flight(packed: torch.Tensor, trusted: tuple[str, ...] = ()) -> tuple[list[Episode], list[deque]]:
    """The episodes in flight of :func:`pack_in_flight` (``trusted``: modules whose classes may appear too)."""
    episodes, windows = _EpisodeUnpickler(io.BytesIO(packed.numpy().tobytes()), trusted).load()
    if not (isinstance(episodes, list) and isinstance(windows, list)
            and all(isinstance(e, Episode) for e in episodes)):
        raise ValueError("the episodes in flight are not a list of episodes")
    return episodes, windows


class Checkpointer:
    """Writes a run's checkpoint and its snapshot policies into ``run_dir``, and reads the checkpoint back.

    ``fingerprint`` names the config the run was started under: a checkpoint of another config is refused.
    """

    def __init__(self, run_dir: Path, fingerprint: str, dqn: DQNParams, meta: dict | None = None):
        self.run_dir, self.fingerprint, self.dqn = Path(run_dir), fingerprint, dqn
        self.meta = meta or {}  # what every snapshot's policy file says of the run (config, version, name)
        self._writer: ThreadPoolExecutor | None = None
        self._saving: Future | None = None
        self.loaded_from: Path | None = None  # the checkpoint file the run resumed from
        # Whether checkpoint.pt is known to read whole (read or written by this process): only then does a save move
        # it over the previous one, so that a damaged file never replaces the last good one.
        self._current_good = False

    @property
    def path(self) -> Path:
        return self.run_dir / CHECKPOINT_FILES[0]

    @property
    def previous_path(self) -> Path:
        """The checkpoint before the last, kept while the next one is written and checked."""
        return self.run_dir / CHECKPOINT_FILES[1]

    def remove_stale_files(self) -> list[Path]:
        """Remove the temporary files a killed write left in the run folder (a checkpoint's can be a gigabyte);
        call it only while holding the run (:meth:`wfmon.learn.trainer.Trainer.hold`). Returns what it removed."""
        stale = [*self.run_dir.glob(".checkpoint*.tmp"), *self.run_dir.glob("snapshots/.*.tmp")]
        for path in stale:
            with contextlib.suppress(FileNotFoundError):
                path.unlink()
        if stale:
            log.warning(f"{self.run_dir}: removed {len(stale)} temporary file(s) a killed write left "
                        f"({', '.join(p.name for p in stale[:3])}{', ...' if len(stale) > 3 else ''})")
        return stale

    def snapshot_path(self, samples: int) -> Path:
        return self.run_dir / "snapshots" / f"{samples}.pt"

    def save(self, state: dict, policy: QNetwork, counters: dict, wait: bool = True) -> None:
        """Write ``state`` (copied by the caller at this sample) as the checkpoint, and ``policy`` as the snapshot
        of ``counters["samples"]``. Training returns swing (epsilon, the penalty): each checkpoint's network is
        kept as a policy file, so that a snapshot can be chosen on validation seeds rather than the last.

        With ``wait=False`` the files are written by a thread while training goes on; the next save, and
        :meth:`close`, wait for that write and raise what it raised.
        """
        self.wait()
        blob = {"format": CHECKPOINT_FORMAT, "fingerprint": self.fingerprint, **state}
        snapshot = self.snapshot_path(counters["samples"])
        meta = {**self.meta, **counters}

        def write() -> None:
            if self._current_good and self.path.exists():  # kept until the new checkpoint reads whole
                os.replace(self.path, self.previous_path)
            with atomic_write(self.path, "wb") as handle:
                torch_save(blob, handle)
            damage = damaged_member(self.path)
            if damage:
                raise PolicyError(f"checkpoint {self.path} was written damaged ({damage}); the one before is kept "
                                  f"as {self.previous_path}")
            self._current_good = True
            save_policy(snapshot, policy, self.dqn, meta)
            with contextlib.suppress(FileNotFoundError):
                self.previous_path.unlink()
            sync_folder(self.run_dir)

        if wait:
            write()
            return
        if self._writer is None:
            self._writer = ThreadPoolExecutor(1, thread_name_prefix="wfmon-checkpoint")
        self._saving = self._writer.submit(write)

    def wait(self) -> None:
        """Wait for a checkpoint being written beside the training; raise what its write raised."""
        saving, self._saving = self._saving, None
        if saving is not None:
            saving.result()

    def close(self) -> None:
        self.wait()
        if self._writer is not None:
            self._writer.shutdown()
            self._writer = None

    def load(self, device: torch.device | str = "cpu") -> dict | None:
        """The run's checkpoint (None: there is none yet); where it is missing or damaged, the previous one, with a
        warning (a save that a crash or a full disk cut short). :attr:`loaded_from` says which file was read.

        Raises:
            PolicyError: no checkpoint reads whole, one is not a checkpoint, or it was written under another config.
        """
        candidates = [p for p in (self.path, self.previous_path) if p.exists()]
        if not candidates:
            return None
        problems = [] if self.path.exists() else [f"checkpoint {self.path} is missing (a save cut short)"]
        for path in candidates:
            try:
                blob = read_torch_file(path, CHECKPOINT_FORMAT, "checkpoint", "training checkpoint", device)
            except PolicyError as exc:
                if "is not a wfmon" in str(exc):
                    raise
                problems.append(str(exc))
                continue
            if blob.get("fingerprint") != self.fingerprint:
                raise PolicyError(f"checkpoint {path} was written under another config; "
                                  f"delete it or set train.name to start a new run")
            if problems:
                if self.path.exists():  # kept for a look, out of the way of the next save's rotation
                    os.replace(self.path, self.run_dir / "checkpoint.damaged.pt")
                log.warning(f"{'; '.join(problems)}: resuming from the previous checkpoint, {path}, at "
                            f"{blob.get('samples')} samples")
            self.loaded_from = path
            self._current_good = path == self.path
            return blob
        raise PolicyError(f"{'; '.join(problems)}; no earlier checkpoint reads whole: move {self.run_dir} aside "
                          f"(or set train.name) to train this run afresh")
