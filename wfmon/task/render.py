"""Animations of an episode: the true fire and the fuel map with the aircraft and their footprints.

Drawn like the paper's Figs. 1-2 and the authors' published animations. The
episode loop records :class:`Frame` objects; :func:`write_gif` draws them.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from matplotlib.markers import MarkerStyle
from matplotlib.path import Path as MplPath
from matplotlib.transforms import Affine2D

LAYOUT_PASSES = 2
"""Passes of constrained layout before the GIF's layout is frozen. Measured on the four-panel figure: the second
pass moves the panels by 2e-4 of the figure (a third of a pixel), the third by 1e-8."""
# Okabe and Ito's colour-blind-safe palette throughout; the fire's three states also differ in lightness.
AIRCRAFT_COLOURS = ["#56B4E9", "#CC79A7", "#F0E442", "#FFFFFF",  # sky blue, reddish purple, yellow, white,
                    "#000000", "#EE3377", "#0072B2", "#BBBBBB"]  # black, magenta, blue, light grey: 8 aircraft
FIRE_STATES = ("unburnt (fuel left)", "burning", "burnt out")
FIRE_CMAP = ListedColormap(["#009E73", "#E69F00", "#3e2723"])  # bluish green, orange, dark brown
NO_FUEL_STATE = "nothing to burn (fuel 0 from the start)"
TERRAIN_CMAP = ListedColormap([*FIRE_CMAP.colors, "#BBBBBB"])  # FIRE_CMAP and light grey: a fuel map's bare cells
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
        belief: ``(H, W)`` bool belief map, if a filter makes one.
        belief_name: the filter's name for the panel title.
        particle_wind: ``(P, 2)`` particle winds and ``particle_weight`` ``(P,)``
            their normalised weights, if a particle filter runs.
        true_wind, wind_estimate: ``(2,)``.
        no_fuel: ``(H, W)`` bool, the cells without fuel from the start (the first frame's is drawn throughout).
    """

    time_s: float
    burning: np.ndarray
    fuel: np.ndarray
    pos_m: np.ndarray
    heading_rad: np.ndarray
    seen: Sequence[np.ndarray]
    trail_m: np.ndarray
    belief: np.ndarray | None = None
    belief_name: str = ""
    particle_wind: np.ndarray | None = None
    particle_weight: np.ndarray | None = None
    true_wind: np.ndarray | None = None
    wind_estimate: np.ndarray | None = None
    no_fuel: np.ndarray | None = None


def bare_cells(fire) -> np.ndarray | None:
    """``(H, W)`` the cells of a fire with no fuel from the start, or None for a fire that does not say
    (a plug-in's without ``initial_fuel``)."""
    initial = getattr(fire, "initial_fuel", None)
    return None if initial is None else np.asarray(initial)[0] == 0


def fire_state_image(burning: np.ndarray, fuel: np.ndarray, no_fuel: np.ndarray | None = None) -> np.ndarray:
    """0 = has fuel, 1 = burning, 2 = burnt out, for :data:`FIRE_CMAP`; with ``no_fuel`` (the cells that had
    none from the start, a fuel map's water, roads and rock), 3 for those, for :data:`TERRAIN_CMAP`."""
    state = np.where(burning, 1, np.where(fuel > 0, 0, 2))
    return state if no_fuel is None else np.where(no_fuel, 3, state)


BELIEF_STATES = ("neither", "believed and burning", "missed (burning, not believed)", "false (believed, not burning)")
BELIEF_CMAP = ListedColormap(["#009E73", "#E69F00", "#000000", "#0072B2"])  # green, orange, black, blue


def _belief_image(belief: np.ndarray, burning: np.ndarray) -> np.ndarray:
    """0 = neither, 1 = believed and burning, 2 = burning but not believed, 3 = believed but not burning."""
    return np.where(belief, np.where(burning, 1, 3), np.where(burning, 2, 0))


def _wind_panel(ax, frame: Frame) -> dict:
    """The paper's Fig. 8: particle winds (size by weight) against the true wind."""
    ax.set_title("Wind: particles (size: weight)", fontsize=9)
    ax.set_xlim(-1.05, 1.05)
    ax.set_ylim(-1.05, 1.05)
    ax.set_aspect("equal")
    ax.axhline(0, color="0.85", lw=0.8)
    ax.axvline(0, color="0.85", lw=0.8)
    ax.set_xlabel("$w_x$ (east)")
    ax.set_ylabel("$w_y$ (north)")
    particles = ax.scatter(frame.particle_wind[:, 0], frame.particle_wind[:, 1], s=_weight_sizes(frame),
                           color="#0072B2", alpha=0.6, label="particles")
    (truth,) = ax.plot(*frame.true_wind, marker="*", ms=16, color="#D55E00", ls="", label="true wind")
    (estimate,) = ax.plot(*frame.wind_estimate, marker="X", ms=11, color="black", ls="", label="estimate")
    ax.legend(loc="lower left", fontsize=7, framealpha=0.8)
    error = ax.text(0.98, 0.98, "", transform=ax.transAxes, ha="right", va="top", fontsize=8)
    return {"particles": particles, "truth": truth, "estimate": estimate, "error": error}


def _weight_sizes(frame: Frame) -> np.ndarray:
    w = frame.particle_weight
    return 10 + 400 * w / max(w.max(), 1e-12)


def _update_wind(artists: dict, frame: Frame) -> None:
    artists["particles"].set_offsets(frame.particle_wind)
    artists["particles"].set_sizes(_weight_sizes(frame))
    artists["truth"].set_data([frame.true_wind[0]], [frame.true_wind[1]])
    artists["estimate"].set_data([frame.wind_estimate[0]], [frame.wind_estimate[1]])
    artists["error"].set_text(f"error {np.linalg.norm(frame.wind_estimate - frame.true_wind):.3f}")


def _plane_marker(heading_rad: float) -> MarkerStyle:
    return MarkerStyle(_PLANE, transform=Affine2D().rotate(heading_rad))


def _footprint_overlay(seen: Sequence[np.ndarray], shape: tuple[int, int]) -> np.ndarray:
    rgba = np.zeros((*shape, 4))
    for i, cells in enumerate(seen):
        colour = matplotlib.colors.to_rgba(AIRCRAFT_COLOURS[i % len(AIRCRAFT_COLOURS)], 0.35)
        rgba.reshape(-1, 4)[cells] = colour
    return rgba


def _extent(extent_m: float | tuple[float, float]) -> tuple[float, float, float, float]:
    """``(0, x, 0, y)`` of a grid ``extent_m`` metres on a side, or ``(x, y)`` metres."""
    x, y = (extent_m, extent_m) if np.isscalar(extent_m) else extent_m
    return 0.0, float(x), 0.0, float(y)


def _map_panel(ax, title: str, first: Frame, extent_m: float | tuple[float, float]) -> tuple:
    """A map panel's title, axes, the cameras' footprint overlay and each aircraft's trail and marker."""
    ax.set_title(title, fontsize=9)
    ax.set_xlabel("East (m)")
    ax.set_ylabel("North (m)")
    overlay = ax.imshow(_footprint_overlay(first.seen, first.burning.shape), origin="lower",
                        extent=_extent(extent_m), interpolation="nearest")
    trails, planes = [], []
    for i in range(len(first.pos_m)):
        colour = AIRCRAFT_COLOURS[i % len(AIRCRAFT_COLOURS)]
        (trail,) = ax.plot([], [], color=colour, lw=1.0, alpha=0.8)
        trails.append((i, trail))
        planes.append((i, ax.scatter([0], [0], s=320, color=colour, edgecolors="white", linewidths=0.6, zorder=5)))
    ax.set_xlim(0, _extent(extent_m)[1])
    ax.set_ylim(0, _extent(extent_m)[3])
    return overlay, trails, planes


@dataclass
class _Animation:
    """The GIF's figure, drawn once from the first frame, and the artists each later frame updates."""

    fig: Figure
    fire: Any
    fuel: Any
    belief: Any | None
    wind: dict | None
    overlays: list = field(default_factory=list)
    trails: list = field(default_factory=list)
    planes: list = field(default_factory=list)
    title: Any = None
    _static_axes: list = field(default_factory=list)  # the colour bar's
    no_fuel: Any = None  # a fuel map's bare cells, drawn grey in every frame

    @classmethod
    def draw(cls, first: Frame, extent_m: float | tuple[float, float], fuel_max: int) -> _Animation:
        extent = _extent(extent_m)
        has_belief, has_wind = first.belief is not None, first.particle_wind is not None
        n_panels = 2 + has_belief + has_wind
        fig = Figure(figsize=(4.6 * n_panels + 0.6, 5.0), constrained_layout=True)
        axes = fig.subplots(1, n_panels)
        ax_fire, ax_fuel = axes[0], axes[1]
        bare = first.no_fuel if first.no_fuel is not None and first.no_fuel.any() else None
        fire = ax_fire.imshow(fire_state_image(first.burning, first.fuel, bare), cmap=TERRAIN_CMAP, vmin=0, vmax=3,
                              origin="lower", extent=extent, interpolation="nearest")
        fuel = ax_fuel.imshow(first.fuel, cmap="YlGn", vmin=0, vmax=fuel_max, origin="lower", extent=extent,
                              interpolation="nearest")
        colorbar = fig.colorbar(fuel, ax=ax_fuel, shrink=0.7, label="fuel left (steps)")
        fire_title = "True fire (orange: burning, brown: burnt out" + (", grey: nothing to burn)" if bare is not None
                                                                     else ")")
        map_axes = [(ax_fire, fire_title), (ax_fuel, "Fuel map")]
        belief = None
        if has_belief:
            belief = axes[2].imshow(_belief_image(first.belief, first.burning), cmap=BELIEF_CMAP, vmin=0, vmax=3,
                                    origin="lower", extent=extent, interpolation="nearest")
            map_axes.append((axes[2], f"{first.belief_name.upper()} belief (black: missed, blue: false)"))
        animation = cls(fig, fire, fuel, belief, None, _static_axes=[colorbar.ax], no_fuel=bare)
        for ax, title in map_axes:
            overlay, trails, planes = _map_panel(ax, title, first, extent_m)
            animation.overlays.append(overlay)
            animation.trails += trails
            animation.planes += planes
        if has_wind:
            animation.wind = _wind_panel(axes[-1], first)
        animation.title = fig.suptitle("")
        return animation

    def update(self, frame: Frame) -> None:
        self.fire.set_data(fire_state_image(frame.burning, frame.fuel, self.no_fuel))
        self.fuel.set_data(frame.fuel)
        if self.belief is not None:
            self.belief.set_data(_belief_image(frame.belief, frame.burning))
        if self.wind is not None:
            _update_wind(self.wind, frame)
        overlay = _footprint_overlay(frame.seen, frame.burning.shape)
        for image in self.overlays:
            image.set_data(overlay)
        for i, trail in self.trails:
            trail.set_data(frame.trail_m[i, :, 0], frame.trail_m[i, :, 1])
        for i, plane in self.planes:
            plane.set_offsets(frame.pos_m[i : i + 1])
            marker = _plane_marker(frame.heading_rad[i])
            plane.set_paths([marker.get_path().transformed(marker.get_transform())])
        text = f"t = {frame.time_s:6.1f} s    burning cells: {int(frame.burning.sum())}"
        if frame.belief is not None:
            text += f"    belief map error: {int(np.count_nonzero(frame.belief != frame.burning))}"
        self.title.set_text(text)

    def frames_rgba(self, frames: Sequence[Frame], dpi: int,
                    progress: Callable[[], None] | None = None) -> Iterator[np.ndarray]:
        """Each frame as an ``(H, W, 4)`` uint8 array, drawn by blitting.

        The layout is computed once (constrained layout on every draw dominated the drawing), then frozen.
        What never moves (each panel's background, axis ticks and labels, titles, the colour bar) is drawn once
        and kept; per frame it is restored and the rest of each panel drawn over it in its z-order (the images,
        footprints, trails, aircraft, particles, the panel's frame and legend), then the figure's title: the
        picture of a full redraw, for a fraction of the drawing.
        """
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        fig = self.fig
        fig.set_dpi(dpi)
        canvas = FigureCanvasAgg(fig)
        self.update(frames[0])
        for _ in range(LAYOUT_PASSES):  # constrained layout settles over passes, as a redraw per frame did
            fig.draw_without_rendering()
        fig.set_layout_engine("none")
        moving = self._moving()
        for artist in moving:
            artist.set_animated(True)
        canvas.draw()
        background = canvas.copy_from_bbox(fig.bbox)
        for frame in frames:
            self.update(frame)
            canvas.restore_region(background)
            for artist in moving:
                fig.draw_artist(artist)
            yield np.array(canvas.buffer_rgba())
            if progress:
                progress()

    def _moving(self) -> list:
        """What each frame redraws, panel by panel in z-order: all but the panel's background patch, its axes
        (ticks, labels) and its titles; then the figure's title. The colour bar's panel stays as drawn."""
        out = []
        for ax in self.fig.axes:
            if ax in self._static_axes:
                continue
            keep = {ax.patch, ax.xaxis, ax.yaxis, ax.title, ax._left_title, ax._right_title}
            out += sorted((a for a in ax.get_children() if a not in keep and a.get_visible()),
                          key=lambda a: a.get_zorder())
        return [*out, self.title]


def _gif_frame(rgba: np.ndarray):
    """A frame as matplotlib's PillowWriter keeps it (an opaque one as RGB, which quantises better), in the
    palette mode Pillow's GIF writer would give it (``convert("P", palette=ADAPTIVE)``, what it does itself)."""
    from PIL import Image

    if rgba[..., 3].min() < 255:
        return Image.fromarray(rgba, "RGBA")
    return Image.fromarray(np.ascontiguousarray(rgba[..., :3]), "RGB").convert("P", palette=Image.Palette.ADAPTIVE)


def write_gif(
    frames: Sequence[Frame],
    path: str | os.PathLike,
    extent_m: float | tuple[float, float],
    fuel_max: int = 20,
    fps: int = 8,
    dpi: int = 80,
    progress: Callable[[], None] | None = None,
) -> Path:
    """Draw the frames into an animated GIF, written atomically.

    Args:
        frames: the recorded frames, in time order.
        path: the GIF to write.
        extent_m: the grid's side in metres, or its ``(x, y)`` extent.
        fuel_max: top of the fuel colour scale.
        fps, dpi: animation speed and resolution.
        progress: called after each frame.
    """

    path = Path(path)
    animation = _Animation.draw(frames[0], extent_m, fuel_max)
    # Each frame's colours are quantised in a thread while the next frame is drawn (the C code lets go of the
    # GIL for part of it), exactly as the GIF writer would quantise it.
    with ThreadPoolExecutor(max_workers=1) as pool:
        pending = [pool.submit(_gif_frame, rgba) for rgba in animation.frames_rgba(frames, dpi, progress)]
        images = [job.result() for job in pending]
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    try:
        images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path
