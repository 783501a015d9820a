"""The training run's constants (``train.*``), checked when a config is loaded; no torch until a GPU is named."""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from wfmon.bounds import check_bounds

PLAIN_NAME = re.compile(r"[A-Za-z0-9_.-]+")


def check_plain_name(name: str) -> None:
    """Raise ``ValueError`` unless ``name`` is empty or a plain file name.

    The run folder is ``<run_dir>/<name>`` and the policy ``<policy_dir>/<name>.pt``,
    so a separator or ``..`` would write outside them, and a leading dot would hide
    the files; a fixed character set also keeps the name portable and the message one line.

    Raises:
        ValueError: naming the field, as ``name='../x' must be a plain name ...``.
    """
    if name == "":  # the default: dqn_<filter>_<penalty>
        return
    if not PLAIN_NAME.fullmatch(name) or name.startswith(".") or ".." in name:
        # repr: a name with a newline or a space still reads as one line and shows its edges.
        raise ValueError(f"name={name!r} must be a plain name of letters, digits, '_', '-' and '.' "
                         "(no leading '.', no '..', no path separator)")


@dataclass
class TrainParams:
    """The reference's training constants (docs/model.md "DQN controller")."""

    name: str = ""  # run and policy name; empty: dqn_<filter>_<penalty><name_suffix>
    name_suffix: str = ""  # the default name's ending (train=wfmon: _wfmon, the file controller=dqn_wfmon flies)
    samples: int = field(default=1_000_000, metadata={"min": 1})
    envs: int = field(default=8, metadata={"min": 1})
    gamma: float = field(default=0.99, metadata={"min": 0, "max": 1})
    lr: float = field(default=0.002, metadata={"gt": 0})
    batch_size: int = field(default=32, metadata={"min": 1})
    replay_size: int = field(default=70_000, metadata={"min": 1})
    learning_starts: int = field(default=35_000, metadata={"min": 0})
    train_every: int = field(default=10, metadata={"min": 1})
    target_sync: int = field(default=1_000, metadata={"min": 1})
    eps_start: float = field(default=1.0, metadata={"min": 0, "max": 1})
    eps_end: float = field(default=0.1, metadata={"min": 0, "max": 1})
    eps_decay_samples: int = field(default=500_000, metadata={"min": 1})
    init_policy: str = ""  # a policy file the Q-network starts from (fine-tuning); then no random-action phase
    checkpoint_every: int = field(default=50_000, metadata={"min": 1})
    log_every: int = field(default=10, metadata={"min": 1})  # episodes between rewrites of curve.csv
    tensorboard: bool = False  # TensorBoard scalars into <run_dir>/<name>/tensorboard (wfmon.app.monitor)
    overwrite: bool = False  # replace an existing policy file of the same name
    double_dqn: bool = False  # stabilisers, all off in train=paper (docs/training.md "Stabilisers")
    n_step: int = field(default=1, metadata={"min": 1, "max": 100})
    reward_scale: float = field(default=1.0, metadata={"gt": 0})
    # [low, high]: each training episode's image error rate drawn uniformly in it; []: the camera's
    error_rate_range: list[float] = field(default_factory=list)
    # 0: the last network is the policy (wfmon.learn.validation)
    validate_every: int = field(default=0, metadata={"min": 0})
    validation_seeds: int = field(default=20, metadata={"min": 1})
    validation_first_seed: int = field(default=100, metadata={"min": 100})  # the sweeps' test seeds are 0-99
    validation_error_rates: list[float] = field(default_factory=list)  # each flies the seeds; []: the camera's
    seed: int = field(default=0, metadata={"min": 0})
    threads: int = field(default=0, metadata={"min": 0})  # 0: share the cores with what runs beside (wfmon.runtime)
    device: str = "cpu"  # where the networks live: cpu, cuda or cuda:N
    run_dir: str = "outputs/train"
    policy_dir: str = "outputs/policies"  # the committed policies are results/policies (wfmon.paths)

    def __post_init__(self) -> None:
        check_bounds(self)
        check_plain_name(self.name)
        if self.name_suffix:
            check_plain_name(self.name_suffix)
        check_device(self.device)
        check_error_rates("error_rate_range", self.error_rate_range, pair=True)
        check_error_rates("validation_error_rates", self.validation_error_rates, pair=False)
        if self.validate_every and self.validate_every % self.checkpoint_every:
            raise ValueError(f"train.validate_every={self.validate_every} must be a multiple of "
                             f"train.checkpoint_every={self.checkpoint_every} (the checkpoints leave the snapshots)")

    def epsilon(self, samples: int) -> float:
        frac = min(samples / self.eps_decay_samples, 1.0)
        return self.eps_start + frac * (self.eps_end - self.eps_start)

    def budget_error(self) -> str:
        """Why a run of this budget would leave its network as it started ("" when it updates it): no update before
        ``learning_starts`` samples, and one per ``train_every`` from there once the replay holds a batch."""
        if self.replay_size < self.batch_size:
            return (f"train.replay_size={self.replay_size} is below train.batch_size={self.batch_size}: "
                    "no batch is ever drawn, so the network would never be updated")
        first = max(self.learning_starts, self.batch_size)
        if self.samples < first + self.train_every:
            return (f"train.samples={self.samples} allows no update: the first comes after "
                    f"train.learning_starts={self.learning_starts} samples (then one per train.train_every="
                    f"{self.train_every}); raise train.samples or lower train.learning_starts "
                    "(train=smoke trains in seconds)")
        return ""

    def budget_warning(self) -> str:
        """What a run of this budget leaves undone that a user would expect done ("" when nothing): exploration
        still above ``eps_end`` at the last sample."""
        if self.samples >= self.eps_decay_samples or self.eps_start <= self.eps_end:
            return ""
        return (f"train.samples={self.samples} ends before train.eps_decay_samples={self.eps_decay_samples}: "
                f"epsilon is still {self.epsilon(self.samples):.2f} at the last sample, not "
                f"train.eps_end={self.eps_end}")


def check_error_rates(key: str, rates: list[float], pair: bool) -> None:
    """Raise ``ValueError`` naming ``key`` unless each rate is in [0, 1] (and ``pair``: none or ``[low, high]``)."""
    rates = list(rates)
    if pair and rates and (len(rates) != 2 or rates[0] > rates[1]):
        raise ValueError(f"{key}={rates} must be [] or [low, high] with low <= high")
    bad = [r for r in rates if not (isinstance(r, int | float) and 0.0 <= r <= 1.0)]
    if bad:
        raise ValueError(f"{key}={rates} must hold error rates in [0, 1], as camera.error_rate (got {bad[0]})")


def check_device(device: str) -> None:
    """Raise ``ValueError`` unless ``device`` is ``cpu``, or ``cuda``/``cuda:N`` with that GPU present."""
    if device == "cpu":
        return
    import torch  # only for a GPU: loading a config stays free of torch

    if not re.fullmatch(r"cuda(:\d+)?", device):
        raise ValueError(f"device={device!r} must be cpu, cuda or cuda:N")
    if not torch.cuda.is_available():
        raise ValueError(f"device={device} but no CUDA GPU is available here (torch {torch.__version__})")
    index = int(device.partition(":")[2] or 0)
    if index >= torch.cuda.device_count():
        raise ValueError(f"device={device} but only {torch.cuda.device_count()} CUDA GPU(s) are present")
