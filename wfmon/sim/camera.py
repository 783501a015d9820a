"""Four fixed pinhole cameras per aircraft and their noisy images (paper Sec. II-C).

Frames. The world frame is x east, y north, z down toward the ground (the
paper's north-east-down frame with the horizontal axes relabelled so that the
heading psi is counter-clockwise from east). The body frame has x out of the
nose and z down, so that a camera with no rotation looks straight down. A
camera point maps to the world by Eq. (4) of the paper,

    p_w = R_z(psi) R_x(phi) R_y(theta_c) R_x(phi_c) p_c,

with camera z along the optical axis and the film's long side (36 mm, 30
pixels) along camera x. Positive bank (a left turn) lowers the left wing, so
the belly and the footprints swing to the right; positive theta_c tilts a
camera forward, positive phi_c to the right.

Each pixel observes the burn state of the nearest ground cell, a cell seen by
several pixels of one camera counts once, and each observed bit is flipped with
probability ``error_rate``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numba
import numpy as np

from wfmon.bounds import check_bounds

PAPER_ERROR_RATE = 0.10
"""The paper's observation error: each observed cell is wrong with this probability (the default)."""


@dataclass
class CameraParams:
    """Constants of the camera model (docs/model.md "Cameras")."""

    roll_deg: list[float] = field(default_factory=lambda: [-40.0, -13.0, 13.0, 40.0], metadata={"min": -90, "max": 90})
    tilt_deg: float = field(default=30.0, metadata={"min": -90, "max": 90})
    focal_mm: float = field(default=50.0, metadata={"gt": 0})
    film_width_mm: float = field(default=36.0, metadata={"gt": 0})
    film_height_mm: float = field(default=24.0, metadata={"gt": 0})
    pixels_x: int = field(default=30, metadata={"min": 1})
    pixels_y: int = field(default=20, metadata={"min": 1})
    range_m: float = field(default=300.0, metadata={"gt": 0})
    error_rate: float = field(default=PAPER_ERROR_RATE, metadata={"min": 0, "max": 1})

    def __post_init__(self) -> None:
        check_bounds(self)
        if not self.roll_deg:
            raise ValueError("roll_deg must list at least one camera")


def _rx(a: np.ndarray) -> np.ndarray:
    c, s, o, i = np.cos(a), np.sin(a), np.zeros_like(a), np.ones_like(a)
    return np.stack([i, o, o, o, c, -s, o, s, c], -1).reshape(*np.shape(a), 3, 3)


def _ry(a: np.ndarray) -> np.ndarray:
    c, s, o, i = np.cos(a), np.sin(a), np.zeros_like(a), np.ones_like(a)
    return np.stack([c, o, s, o, i, o, -s, o, c], -1).reshape(*np.shape(a), 3, 3)


def _rz(a: np.ndarray) -> np.ndarray:
    c, s, o, i = np.cos(a), np.sin(a), np.zeros_like(a), np.ones_like(a)
    return np.stack([c, -s, o, s, c, o, o, o, i], -1).reshape(*np.shape(a), 3, 3)


def mount_rotations(params: CameraParams) -> np.ndarray:
    """``(C, 3, 3)`` body-from-camera rotations ``R_y(theta_c) R_x(phi_c)``."""
    roll = np.deg2rad(np.asarray(params.roll_deg, dtype=float))
    return _ry(np.full_like(roll, np.deg2rad(params.tilt_deg))) @ _rx(roll)


def body_rotations(heading_rad: np.ndarray, bank_rad: np.ndarray) -> np.ndarray:
    """``(N, 3, 3)`` world-from-body rotations ``R_z(psi) R_x(phi)``."""
    return _rz(np.atleast_1d(np.asarray(heading_rad, float))) @ _rx(np.atleast_1d(np.asarray(bank_rad, float)))


def pixel_rays(params: CameraParams) -> np.ndarray:
    """``(C, P, 3)`` body-frame directions through the pixel centres of each camera."""
    u = (np.arange(params.pixels_x) + 0.5) / params.pixels_x * params.film_width_mm - params.film_width_mm / 2
    v = (np.arange(params.pixels_y) + 0.5) / params.pixels_y * params.film_height_mm - params.film_height_mm / 2
    uu, vv = np.meshgrid(u, v, indexing="ij")
    rays = np.stack([uu.ravel(), vv.ravel(), np.full(uu.size, params.focal_mm)], -1)
    return np.einsum("cij,pj->cpi", mount_rotations(params), rays)


def footprint_masks(
    x_m: float,
    y_m: float,
    heading_rad: float,
    bank_rad: float,
    range_limited: bool = True,
    altitude_m: float = 200.0,
    *,
    params: CameraParams | None = None,
    size: int = 100,
    cell_m: float = 10.0,
) -> np.ndarray:
    """The cells each camera's view covers (the frustum: a cell centre that projects inside the film).

    Args:
        x_m, y_m: aircraft position in metres.
        heading_rad: heading, counter-clockwise from east.
        bank_rad: bank angle, positive in a left turn.
        range_limited: drop cells more than ``range_m`` (horizontal) from the aircraft.
        altitude_m: height above the ground.
        params: camera constants (default :class:`CameraParams`).
        size, cell_m: a square grid of ``size`` cells a side (the receding horizon's frame around an aircraft).

    Returns:
        ``(C, size, size)`` bool, indexed ``[camera, row, col]``.
    """
    params = params or CameraParams()
    centres = (np.arange(size) + 0.5) * cell_m
    gx, gy = np.meshgrid(centres - x_m, centres - y_m)
    ground = np.stack([gx, gy, np.full_like(gx, altitude_m)], -1)  # (H, W, 3), z down
    world_from_cam = body_rotations(heading_rad, bank_rad)[0] @ mount_rotations(params)
    p = np.einsum("cji,hwj->chwi", world_from_cam, ground)  # camera frame: R^T p
    z = p[..., 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        u = params.focal_mm * p[..., 0] / z
        v = params.focal_mm * p[..., 1] / z
    inside = (z > 0) & (np.abs(u) <= params.film_width_mm / 2) & (np.abs(v) <= params.film_height_mm / 2)
    if range_limited:
        inside &= np.hypot(gx, gy) <= params.range_m
    return inside


@numba.njit(cache=True, nogil=True)
def _observe(pos_m, heading_rad, bank_rad, rays, altitude_m, range_m, cell_m, burning, error_rate,
             rng):  # pragma: no cover
    n_air, n_cam, n_pix = pos_m.shape[0], rays.shape[0], rays.shape[1]
    n_rows, n_cols = burning.shape
    stamp = np.zeros(n_rows * n_cols, dtype=np.int32)
    cells = np.empty(n_air * n_cam * n_pix, dtype=np.int64)
    bits = np.empty(n_air * n_cam * n_pix, dtype=np.bool_)
    offsets = np.zeros(n_air + 1, dtype=np.int64)
    m = 0
    range2 = range_m * range_m
    for a in range(n_air):
        x0, y0 = pos_m[a, 0], pos_m[a, 1]
        # R_z(psi) R_x(phi), written out.
        cp, sp = np.cos(heading_rad[a]), np.sin(heading_rad[a])
        cb, sb = np.cos(bank_rad[a]), np.sin(bank_rad[a])
        r00, r01, r02 = cp, -sp * cb, sp * sb
        r10, r11, r12 = sp, cp * cb, -cp * sb
        r21, r22 = sb, cb
        for k in range(n_cam):
            tag = a * n_cam + k + 1
            for p in range(n_pix):
                rx, ry, rz = rays[k, p, 0], rays[k, p, 1], rays[k, p, 2]
                dz = r21 * ry + r22 * rz
                if dz <= 0.0:
                    continue  # at or above the horizon
                t = altitude_m / dz
                dx = t * (r00 * rx + r01 * ry + r02 * rz)
                dy = t * (r10 * rx + r11 * ry + r12 * rz)
                if dx * dx + dy * dy > range2:
                    continue
                col = int(np.floor((x0 + dx) / cell_m))
                row = int(np.floor((y0 + dy) / cell_m))
                if row < 0 or row >= n_rows or col < 0 or col >= n_cols:
                    continue
                cell = row * n_cols + col
                if stamp[cell] == tag:
                    continue
                stamp[cell] = tag
                cells[m] = cell
                truth = burning[row, col]
                bits[m] = (not truth) if (error_rate > 0.0 and rng.random() < error_rate) else truth
                m += 1
        offsets[a + 1] = m
    return cells[:m], bits[:m], offsets


@dataclass(frozen=True)
class Observations:
    """Noisy observations of one decision, all aircraft together.

    Attributes:
        cells: ``(M,)`` flat cell index ``row * W + col``; a cell may appear once per camera.
        bits: ``(M,)`` observed burn state (the truth, flipped with probability e).
        offsets: ``(N + 1,)``; aircraft i's observations are ``[offsets[i], offsets[i + 1])``.
    """

    cells: np.ndarray
    bits: np.ndarray
    offsets: np.ndarray

    def of(self, aircraft: int) -> tuple[np.ndarray, np.ndarray]:
        """``(cells, bits)`` of one aircraft."""
        lo, hi = self.offsets[aircraft], self.offsets[aircraft + 1]
        return self.cells[lo:hi], self.bits[lo:hi]


class CameraRig:
    """The cameras of every aircraft, with the pixel rays precomputed."""

    def __init__(self, params: CameraParams, altitude_m: float = 200.0, cell_m: float = 10.0):
        self.params = params
        self.altitude_m = altitude_m
        self.cell_m = cell_m
        self.rays = np.ascontiguousarray(pixel_rays(params))

    def observe(
        self, pos_m: np.ndarray, heading_rad: np.ndarray, bank_rad: np.ndarray, burning: np.ndarray,
        rng: np.random.Generator,
    ) -> Observations:
        """Images of N aircraft over one ``(H, W)`` burning map.

        Args:
            pos_m: ``(N, 2)`` positions; heading_rad, bank_rad: ``(N,)``.
            burning: ``(H, W)`` true burning map.
            rng: draws the flipped bits.
        """
        cells, bits, offsets = _observe(
            np.ascontiguousarray(pos_m, dtype=float),
            np.ascontiguousarray(heading_rad, dtype=float),
            np.ascontiguousarray(bank_rad, dtype=float),
            self.rays, self.altitude_m,
            self.params.range_m, self.cell_m, burning, self.params.error_rate, rng,
        )
        return Observations(cells, bits, offsets)
