"""Animations of an episode: the true fire and the fuel map with the aircraft and their footprints.

Drawn like the paper's Figs. 1-2 and the authors' published animations. The
episode loop records :class:`Frame` objects; :func:`write_gif` draws them.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.animation import PillowWriter  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402
from matplotlib.markers import MarkerStyle  # noqa: E402
from matplotlib.path import Path as MplPath  # noqa: E402
from matplotlib.transforms import Affine2D  # noqa: E402

AIRCRAFT_COLOURS = ["#00bfff", "#ff00ff", "#7fff00", "#ffd700"]
FIRE_CMAP = ListedColormap(["#2e7d32", "#ff6f00", "#3e2723"])  # fuel left, burning, burnt out
_PLANE = MplPath(
    [(1.0, 0.0), (0.2, 0.15), (0.1, 0.9), (-0.15, 0.9), (-0.1, 0.15), (-0.7, 0.1), (-0.85, 0.4),
     (-1.0, 0.4), (-0.9, 0.0), (-1.0, -0.4), (-0.85, -0.4), (-0.7, -0.1), (-0.1, -0.15), (-0.15, -0.9),
     (0.1, -0.9), (0.2, -0.15), (1.0, 0.0)],
    closed=True,
)


@dataclass(frozen=True)
class Frame:
    """What one animation frame shows.

    Attributes:
        time_s: simulated time since the aircraft started.
        burning: ``(H, W)`` bool; fuel: ``(H, W)`` int fuel left.
        pos_m: ``(N, 2)``; heading_rad: ``(N,)``.
        seen: for each aircraft, the flat indices of the cells its cameras saw.
        trail_m: ``(N, T, 2)`` the positions flown so far.
    """

    time_s: float
    burning: np.ndarray
    fuel: np.ndarray
    pos_m: np.ndarray
    heading_rad: np.ndarray
    seen: Sequence[np.ndarray]
    trail_m: np.ndarray


def fire_state_image(burning: np.ndarray, fuel: np.ndarray) -> np.ndarray:
    """0 = has fuel, 1 = burning, 2 = burnt out, for :data:`FIRE_CMAP`."""
    return np.where(burning, 1, np.where(fuel > 0, 0, 2))


def _plane_marker(heading_rad: float) -> MarkerStyle:
    return MarkerStyle(_PLANE, transform=Affine2D().rotate(heading_rad))


def _footprint_overlay(seen: Sequence[np.ndarray], shape: tuple[int, int]) -> np.ndarray:
    rgba = np.zeros((*shape, 4))
    for i, cells in enumerate(seen):
        colour = matplotlib.colors.to_rgba(AIRCRAFT_COLOURS[i % len(AIRCRAFT_COLOURS)], 0.35)
        rgba.reshape(-1, 4)[cells] = colour
    return rgba


def write_gif(
    frames: Sequence[Frame],
    path: str | os.PathLike,
    extent_m: float,
    fuel_max: int = 20,
    fps: int = 8,
    dpi: int = 80,
    progress: Callable[[], None] | None = None,
) -> Path:
    """Draw the frames into an animated GIF, written atomically.

    Args:
        frames: the recorded frames, in time order.
        path: the GIF to write.
        extent_m: the grid's side in metres.
        fuel_max: top of the fuel colour scale.
        fps, dpi: animation speed and resolution.
        progress: called after each frame.
    """
    path = Path(path)
    first = frames[0]
    extent = (0, extent_m, 0, extent_m)
    fig, (ax_fire, ax_fuel) = plt.subplots(1, 2, figsize=(10, 5.2), constrained_layout=True)
    fire_img = ax_fire.imshow(fire_state_image(first.burning, first.fuel), cmap=FIRE_CMAP, vmin=0, vmax=2,
                              origin="lower", extent=extent, interpolation="nearest")
    fuel_img = ax_fuel.imshow(first.fuel, cmap="YlGn", vmin=0, vmax=fuel_max, origin="lower", extent=extent,
                              interpolation="nearest")
    fig.colorbar(fuel_img, ax=ax_fuel, shrink=0.8, label="fuel left (steps)")
    overlays, trails, planes = [], [], []
    for ax, title in ((ax_fire, "Fire (orange: burning, brown: burnt)"), (ax_fuel, "Fuel map")):
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("East (m)")
        ax.set_ylabel("North (m)")
        overlays.append(ax.imshow(_footprint_overlay(first.seen, first.burning.shape), origin="lower",
                                  extent=extent, interpolation="nearest"))
        for i in range(len(first.pos_m)):
            colour = AIRCRAFT_COLOURS[i % len(AIRCRAFT_COLOURS)]
            (trail,) = ax.plot([], [], color=colour, lw=1.0, alpha=0.8)
            trails.append((i, trail))
            planes.append((i, ax.scatter([0], [0], s=320, color=colour, edgecolors="white", linewidths=0.6, zorder=5)))
        ax.set_xlim(0, extent_m)
        ax.set_ylim(0, extent_m)
    suptitle = fig.suptitle("")
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    writer = PillowWriter(fps=fps)
    try:
        with writer.saving(fig, str(tmp), dpi):
            for frame in frames:
                fire_img.set_data(fire_state_image(frame.burning, frame.fuel))
                fuel_img.set_data(frame.fuel)
                overlay = _footprint_overlay(frame.seen, frame.burning.shape)
                for image in overlays:
                    image.set_data(overlay)
                for i, trail in trails:
                    trail.set_data(frame.trail_m[i, :, 0], frame.trail_m[i, :, 1])
                for i, plane in planes:
                    plane.set_offsets(frame.pos_m[i : i + 1])
                    plane.set_paths([_plane_marker(frame.heading_rad[i]).get_path().transformed(
                        _plane_marker(frame.heading_rad[i]).get_transform())])
                suptitle.set_text(f"t = {frame.time_s:6.1f} s    burning cells: {int(frame.burning.sum())}")
                writer.grab_frame()
                if progress:
                    progress()
        os.replace(tmp, path)
    finally:
        plt.close(fig)
        tmp.unlink(missing_ok=True)
    return path
