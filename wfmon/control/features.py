"""What the DQN sees (paper Sec. III), without torch: its input's parameters and the state encoding.

State of each aircraft: five scalars (distance to the nearest other aircraft,
its bearing and heading relative to ours, our bank, its bank; normalised) and
the belief map relative to the aircraft: a ``view_m`` square centred on it,
rotated to its heading, in three channels (believed burning, time since last
seen, ever believed burning: in the reward's map or the controller's own, by
``ever_source``), max-pooled from the 10 m grid to
``view_m / image_size`` per pixel; outside the grid every channel is 0. With
``others="channel"`` a fourth channel marks every aircraft within the view
(a disk of ``AIRCRAFT_MARK_M`` about each; its own always at the centre), so
that with more than two aircraft each sees all the others near it, not only the
nearest one the scalars describe.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numba
import numpy as np

from wfmon.bounds import check_bounds
from wfmon.task.decision import DecisionContext, World

N_SCALARS = 3 + 2


N_CHANNELS = 3
"""The belief channels; ``others="channel"`` adds one (:attr:`DQNParams.channels`)."""


EVER_SOURCES = ("reward", "belief")
OTHERS = ("nearest", "channel")
AIRCRAFT_MARK_M = 20.0


@dataclass
class DQNParams:
    """The network and its input.

    The reference feeds a 3 x 100 x 100 image to 64-filter convolutions and a
    500-unit dense layer: 35 GFLOP an update at batch 32. The default keeps the
    same 1 km view at 20 m per pixel (3 x 50 x 50) with 16 filters and 128 units:
    0.76 GFLOP. Measured in one ``wfmon bench --all`` run (docs/benchmarks.md):
    1.43 s against 28.7 ms an update, 135 ms against 13.8 ms a training sample.

    ``ever_source`` picks the map of the third channel: ``reward``, the reward
    EKF's (the cells the penalty counts; the reference's choice), or ``belief``,
    the controller's own filter's. The two differ when the filters do: at 35 %
    observation error the reward EKF's map fills with speckle that never burned.

    ``others`` picks how an aircraft sees the other aircraft: ``nearest``, the
    nearest one in the five scalars (the paper's, for two aircraft); ``channel``,
    the same scalars and every aircraft in the view as a fourth image channel.
    """

    image_size: int = field(default=50, metadata={"min": 8})
    view_m: float = field(default=1000.0, metadata={"gt": 0})
    stale_scale_s: float = field(default=60.0, metadata={"gt": 0})
    conv_filters: int = field(default=16, metadata={"min": 1})
    conv_layers: int = field(default=3, metadata={"min": 1, "max": 5})
    image_dense: int = field(default=128, metadata={"min": 1})
    scalar_dense: int = field(default=64, metadata={"min": 1})
    head_dense: int = field(default=128, metadata={"min": 1})
    ever_source: str = "reward"
    others: str = "nearest"

    def __post_init__(self) -> None:
        check_bounds(self)
        if self.ever_source not in EVER_SOURCES:
            raise ValueError(f"ever_source={self.ever_source} must be one of {', '.join(EVER_SOURCES)}")
        if self.others not in OTHERS:
            raise ValueError(f"others={self.others} must be one of {', '.join(OTHERS)}")
        if self.image_size // 2**self.conv_layers < 1:
            raise ValueError(f"image_size={self.image_size} is too small for conv_layers={self.conv_layers}")

    @property
    def channels(self) -> int:
        """The image channels: the three belief channels, and the aircraft channel with ``others="channel"``."""
        return N_CHANNELS + (self.others == "channel")

    def same_network(self, other: DQNParams) -> bool:
        """Whether ``other``'s network is this one's: the same in every field but which map feeds a channel."""
        return replace(other, ever_source=self.ever_source) == self


@numba.njit(cache=True, nogil=True)
def _relative_images(maps, pos_m, heading_rad, cell_m, view_m, out):  # pragma: no cover - compiled
    """out[a, ch, u, v]: max over the 2 x 2 10 m samples of each pixel; u forward, v to the left."""
    n_air, n_ch, size = out.shape[0], out.shape[1], out.shape[2]
    n_rows, n_cols = maps.shape[1], maps.shape[2]
    step = view_m / (2 * size)
    best = np.zeros(n_ch)
    for a in range(n_air):
        x0, y0 = pos_m[a, 0], pos_m[a, 1]
        c, s = np.cos(heading_rad[a]), np.sin(heading_rad[a])
        for u in range(size):
            for v in range(size):
                best[:] = 0.0
                for du in range(2):
                    fwd = (2 * u + du + 0.5) * step - view_m / 2
                    for dv in range(2):
                        left = (2 * v + dv + 0.5) * step - view_m / 2
                        col = int(np.floor((x0 + fwd * c - left * s) / cell_m))
                        row = int(np.floor((y0 + fwd * s + left * c) / cell_m))
                        if row < 0 or row >= n_rows or col < 0 or col >= n_cols:
                            continue
                        for ch in range(n_ch):
                            best[ch] = max(best[ch], maps[ch, row, col])
                for ch in range(n_ch):
                    out[a, ch, u, v] = np.uint8(round(255.0 * min(best[ch], 1.0)))


def relative_pose_scalars(ctx: DecisionContext, bank_limit_rad: float, range_m: float = 1000.0) -> np.ndarray:
    """``(N, 5)`` float32: rho, theta_r, psi_r to the nearest other aircraft, own bank, its bank (normalised)."""
    pos, psi, bank = ctx.pos_m, ctx.heading_rad, ctx.bank_rad
    n = len(pos)
    out = np.zeros((n, N_SCALARS), dtype=np.float32)
    out[:, 3] = bank / bank_limit_rad
    if n == 1:
        out[:, 0] = 1.0
        return out
    d = pos[None] - pos[:, None]  # d[i, j] = pos_j - pos_i
    dist = np.linalg.norm(d, axis=-1)
    np.fill_diagonal(dist, np.inf)
    j = dist.argmin(1)
    i = np.arange(n)
    wrap = lambda a: np.angle(np.exp(1j * a))  # noqa: E731
    out[:, 0] = np.minimum(dist[i, j] / range_m, 1.0)
    out[:, 1] = wrap(np.arctan2(d[i, j, 1], d[i, j, 0]) - psi) / np.pi
    out[:, 2] = wrap(psi[j] - psi) / np.pi
    out[:, 4] = bank[j] / bank_limit_rad
    return out


def aircraft_map(pos_m: np.ndarray, shape: tuple[int, int], cell_m: float) -> np.ndarray:
    """1 in the cells within :data:`AIRCRAFT_MARK_M` of any aircraft, 0 elsewhere (rows are y, columns x)."""
    out = np.zeros(shape, dtype=np.float32)
    reach = int(np.ceil(AIRCRAFT_MARK_M / cell_m))
    offsets = np.arange(-reach, reach + 1)
    for x, y in pos_m:
        col, row = int(np.floor(x / cell_m)), int(np.floor(y / cell_m))
        rows, cols = np.meshgrid(row + offsets, col + offsets, indexing="ij")
        near = ((cols + 0.5) * cell_m - x) ** 2 + ((rows + 0.5) * cell_m - y) ** 2 <= AIRCRAFT_MARK_M ** 2
        inside = near & (rows >= 0) & (rows < shape[0]) & (cols >= 0) & (cols < shape[1])
        out[rows[inside], cols[inside]] = 1.0
    return out


def encode_states(ctx: DecisionContext, world: World, params: DQNParams) -> tuple[np.ndarray, np.ndarray]:
    """Each aircraft's state: images ``(N, C, S, S)`` uint8 (``C``: :attr:`DQNParams.channels`) and scalars
    ``(N, 5)`` float32."""
    belief = ctx.belief if ctx.belief is not None else ctx.ever
    ever = ctx.belief_ever if params.ever_source == "belief" and ctx.belief_ever is not None else ctx.ever
    stale = np.clip((ctx.time_s - ctx.last_seen_s) / params.stale_scale_s, 0.0, 1.0)
    layers = [belief, stale, ever]
    if params.others == "channel":
        layers.append(aircraft_map(ctx.pos_m, belief.shape, world.fire.cell_m))
    maps = np.stack(layers).astype(np.float32)
    images = np.empty((len(ctx.pos_m), params.channels, params.image_size, params.image_size), dtype=np.uint8)
    _relative_images(maps, np.ascontiguousarray(ctx.pos_m), np.ascontiguousarray(ctx.heading_rad),
                     world.fire.cell_m, params.view_m, images)
    scalars = relative_pose_scalars(ctx, np.deg2rad(world.aircraft.bank_limit_deg))
    return images, scalars
