"""How much memory a config needs, checked before anything is allocated.

The big arrays are per grid cell and known from the config: the particle
filter's ``(P, H, W)`` burn probabilities and ``(P, H, W, fuel_max + 1)`` fuel
distributions (about 3.7 KB a cell with the default 40 particles; resampling
remaps rows and copies only the duplicated particles, one row at a time), the fire's and the EKFs' maps (tens of bytes a
cell). The episode also keeps a record per decision (the metrics' lists, the
trace of the kept trace seed, ``wfmon simulate``'s GIF frames), which a huge
``time_limit_s`` makes the largest term. Without this check ``fire.size=5000``
dies in numpy with a traceback, or worse, the machine swaps.

The constants below were measured with ``tracemalloc`` (numpy reports its
buffers to it) at grid sizes 100 to 400 and are rounded up; everything is
integer arithmetic, so an absurd ``fire.size`` yields an absurd number, not
an overflow.
"""

from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import TYPE_CHECKING

from wfmon.errors import ConfigError

if TYPE_CHECKING:  # wfmon.compose.config calls this module: a run-time import would be a cycle
    from wfmon.compose.config import Config

LIMIT_ENV = "WFMON_MEMORY_LIMIT_BYTES"
"""An environment variable that sets the memory available, in bytes (for tests and shared machines)."""

GIB = 2**30
PROCESS_BYTES = 448 * 2**20
"""A worker's fixed cost: Python, numpy, torch and Hydra imported (366 MiB resident), then numba's kernels
and pandas loaded by an episode (420 to 450 MiB resident beside the grid's arrays, at sizes 100 to 400)."""
FIRE_BYTES_PER_CELL = 48
"""Fuel and its initial copy (int8), the burning map, the Eq. 2 accumulator (float64) and counts (int16),
the candidates (int64) and their probabilities (float64), the cells going out in a step (2 x int64): 45 measured."""
EKF_BYTES_PER_CELL = 16
"""Mean and variance, float64."""
PF_BYTES_PER_CELL = 32
"""Beside the particles: the scatter buffers, the seen mask, and the weighted mean map and its threshold."""
EPISODE_BYTES_PER_CELL = 64
"""The reward's maps (ever believed, last seen, stamps), the metrics' observed mask, the belief maps of a
decision, the receding-horizon controller's stamps, and the trace seed's final maps."""
DECISION_BYTES = 1152
"""Per decision: the metrics' per-decision errors and the trace's row (1.1 KB measured with two aircraft)..."""
DECISION_BYTES_PER_AIRCRAFT = 128
"""... and per aircraft in it (its arrays, then its rows of the trace's DataFrame)."""
FRAME_BYTES = 4096
"""A GIF frame's objects and image lists, beside its three maps and the trail so far."""


@dataclass(frozen=True)
class MemoryEstimate:
    """One worker's needs, by what drives them, and the number of workers.

    Attributes:
        process: the interpreter and its libraries.
        grid: the per-cell arrays (fire, filters, episode maps).
        decisions: what grows with the number of decisions (``time_limit_s``).
        workers: processes flying episodes at once (``evaluate.n_jobs``).
    """

    process: int
    grid: int
    decisions: int
    workers: int

    @property
    def per_worker(self) -> int:
        return self.process + self.grid + self.decisions

    @property
    def total(self) -> int:
        return self.per_worker * self.workers


def particle_bytes_per_cell(particles: int, fuel_max: int) -> int:
    """One cell of a particle filter: ``b`` (float64) and the fuel distribution (float32), per particle.

    Resampling remaps rows (``ParticleFilter.resample``), so the fuel counts once; ``b`` counts twice: the
    weighted-mean map reads it in particle order, a temporary copy once particles were resampled.
    """
    return particles * (2 * 8 + 4 * (fuel_max + 1)) + PF_BYTES_PER_CELL


WIND_FIELD_BYTES_PER_CELL = 3 * 25 * 8
"""A wind field's per-cell kernels in the fire: the kernels while they are built, the factors and inverses."""


def grid_bytes_per_cell(cfg: Config) -> int:
    """Per cell: the fire and the filters that :func:`wfmon.compose.build.make_filters_for` builds for ``cfg`` (a
    filter plug-in's own arrays are not known)."""
    total = FIRE_BYTES_PER_CELL + EPISODE_BYTES_PER_CELL
    if cfg.fire.wind_field:  # a 5 x 5 kernel per cell, its factors and their inverses (float64)
        total += WIND_FIELD_BYTES_PER_CELL
    if cfg.filter.runs_particles:  # the belief, or beside the EKF, or alone with no belief filter
        total += particle_bytes_per_cell(cfg.pf.particles, cfg.fire.fuel_max)
    return total + EKF_BYTES_PER_CELL * cfg.filter.ekf_count(cfg.ekf, cfg.reward_ekf)


def decision_count(cfg: Config) -> int:
    """Decisions of an episode that runs to the time limit, the first included (exact, for any finite float)."""
    return math.ceil(Fraction(cfg.time_limit_s) / Fraction(cfg.aircraft.decision_dt_s)) + 1


def frame_bytes(cfg: Config, decisions: int) -> int:
    """``wfmon simulate``'s GIF frames: three maps each, and the trail of every aircraft so far."""
    if not cfg.render.gif:
        return 0
    every = max(1, round(Fraction(cfg.render.frame_every_s) / Fraction(cfg.aircraft.decision_dt_s)))
    frames = decisions // every + 1
    cells = cfg.fire.shape[0] * cfg.fire.shape[1]
    trail = 16 * cfg.aircraft.count * every * frames * (frames + 1) // 2  # frame k holds k * every positions
    return frames * (3 * cells + FRAME_BYTES) + trail


def estimate(cfg: Config) -> MemoryEstimate:
    """What one worker of ``cfg`` needs, by part (see :class:`MemoryEstimate`)."""
    decisions = decision_count(cfg)
    per_decision = DECISION_BYTES + DECISION_BYTES_PER_AIRCRAFT * cfg.aircraft.count
    # The trace is counted whatever evaluate.trace_seed says: wfmon simulate always keeps one.
    return MemoryEstimate(
        process=PROCESS_BYTES,
        grid=grid_bytes_per_cell(cfg) * cfg.fire.shape[0] * cfg.fire.shape[1],
        decisions=decisions * per_decision + frame_bytes(cfg, decisions),
        workers=cfg.evaluate.n_jobs,
    )


def estimate_memory_bytes(cfg: Config) -> int:
    """Bytes that ``cfg``'s episodes need at once: one worker's peak times ``evaluate.n_jobs``.

    A worker holds the libraries, the fire, the filters the config runs (the EKF,
    the particle filter of ``pf.particles``, the passive one of ``filter.passive_pf``,
    the reward's EKF) and the per-decision records of an episode that runs to
    ``time_limit_s`` (the trace seed's trace and the GIF frames included).

    Args:
        cfg: the typed config.

    Returns:
        The estimate in bytes, an exact integer however large the config.
    """
    return estimate(cfg).total


def _meminfo_available(path: Path = Path("/proc/meminfo")) -> int | None:
    """``MemAvailable`` in bytes, or None where there is no such file or line."""
    try:
        for line in path.read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024  # the kernel writes kB (KiB)
    except (OSError, ValueError, IndexError):
        return None
    return None


def _cgroup_available(root: Path = Path("/sys/fs/cgroup")) -> int | None:
    """What a cgroup v2 memory limit leaves (containers, Slurm jobs), or None without one.

    The cgroup's usage counts its page cache; the inactive part of it is given
    back under pressure, so it counts as available (as in ``MemAvailable``).
    """
    try:
        limit = (root / "memory.max").read_text().strip()
        if limit == "max":
            return None
        used = int((root / "memory.current").read_text().strip())
    except (OSError, ValueError):
        return None
    try:
        stat = dict(line.split() for line in (root / "memory.stat").read_text().splitlines())
        used -= int(stat.get("inactive_file", 0))
    except (OSError, ValueError):
        pass  # no breakdown: count all usage as used
    return max(int(limit) - used, 0)


def _sysconf_available() -> int | None:
    """Free physical pages times the page size, where the platform has them."""
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, OSError, ValueError):
        return None


def available_memory_bytes() -> int | None:
    """Memory this process may still use: ``$WFMON_MEMORY_LIMIT_BYTES`` if set, else what the OS reports.

    The OS's figure is ``MemAvailable`` (free memory plus what the page cache can
    give back), else free physical pages, capped by a cgroup limit. None: unknown.

    Raises:
        ValueError: ``WFMON_MEMORY_LIMIT_BYTES`` is not a whole number of bytes.
    """
    override = os.environ.get(LIMIT_ENV, "").strip()
    if override:
        try:
            return int(override)
        except ValueError:
            raise ValueError(f"{LIMIT_ENV}={override!r} must be a whole number of bytes") from None
    found = [m for m in (_meminfo_available() or _sysconf_available(), _cgroup_available()) if m is not None]
    return min(found) if found else None


def _gib(n: int) -> str:
    """``n`` bytes in GiB, one decimal (``1.2e+09`` past a million), by integer division: a float could overflow."""
    whole = str(n // GIB)
    if len(whole) > 6:  # an absurd config: the magnitude is what matters
        return f"{whole[0]}.{whole[1]}e+{len(whole) - 1:02d} GiB"
    tenths = (n * 10 + GIB // 2) // GIB
    return f"{tenths // 10}.{tenths % 10} GiB"


def _drivers(cfg: Config, est: MemoryEstimate) -> str:
    """The keys behind the larger parts of a worker's estimate, as ``key=value`` (the workers if neither)."""
    keys = []
    if est.grid * 4 >= est.per_worker:
        keys.append(f"fire.size={cfg.fire.size}" + (f", fire.width={cfg.fire.width}" if cfg.fire.width else ""))
        if cfg.filter.runs_particles:
            keys.append(f"pf.particles={cfg.pf.particles}")
    if est.decisions * 4 >= est.per_worker:  # decisions times what each holds: its aircraft, the GIF's frames
        keys.append(f"time_limit_s={cfg.time_limit_s}")
        if DECISION_BYTES_PER_AIRCRAFT * cfg.aircraft.count >= DECISION_BYTES:
            keys.append(f"aircraft.count={cfg.aircraft.count}")
        if frame_bytes(cfg, decision_count(cfg)) * 2 >= est.decisions:
            keys.append("render.gif=true")
    return ", ".join(keys) or f"evaluate.n_jobs={est.workers}"


def check_memory(cfg: Config, workers: int | None = None) -> None:
    """Refuse a config whose episodes would need more memory than the machine has.

    Raises:
        ConfigError: one line naming the keys that drive the estimate, with the
            estimate and the limit, as ``fire.size=5000, pf.particles=40: needs
            about 170.5 GiB per worker x 2 workers (evaluate.n_jobs) = 341.0 GiB,
            more than the 21.0 GiB available``.
    """

    try:
        limit = available_memory_bytes()
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    est = estimate(cfg)
    if workers is not None:
        est = dataclasses.replace(est, workers=workers)
    if limit is None or est.total <= limit:
        return
    source = f" (${LIMIT_ENV})" if os.environ.get(LIMIT_ENV, "").strip() else ""
    need = (f"needs about {_gib(est.per_worker)}" if est.workers == 1 and workers is not None else
            f"needs about {_gib(est.per_worker)} per worker x {est.workers} workers (evaluate.n_jobs) = "
            f"{_gib(est.total)}")
    raise ConfigError(f"{_drivers(cfg, est)}: {need}, more than the {_gib(limit)} available{source}")
