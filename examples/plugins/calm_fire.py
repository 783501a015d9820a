"""A fire model of one's own: wfmon's fire with the wind turned down, and fuel that varies smoothly.

A fire model plug-in is a callable ``(params, rng) -> fire`` that the world calls at each episode's start; the
object it returns has what :class:`wfmon.sim.fire.FireModel` lists. This one draws wfmon's fire with the wind
scaled by ``wind_scale`` and the fuel of each cell scaled by a smooth random field, so that fuel comes in
patches (as it does in real vegetation) rather than cell by cell.

Use it (from the repository root)::

    PYTHONPATH=examples/plugins wfmon evaluate hydra.searchpath=[file://examples/plugins/conf] \
        fire_model=calm controller=heuristic
"""

from __future__ import annotations

import numpy as np

from wfmon.sim.fire import Fire, FireParams


def patchy_fuel(params: FireParams, rng: np.random.Generator, patch_cells: int) -> np.ndarray:
    """``(1, H, W)`` int8 fuel in ``[1, fuel_max]``: a uniform draw blurred over ``patch_cells`` cells."""
    rows, cols = params.shape
    noise = rng.uniform(params.fuel_min, params.fuel_max, size=(rows, cols))
    kernel = np.ones(patch_cells) / patch_cells
    smooth = np.apply_along_axis(lambda r: np.convolve(r, kernel, mode="same"), 1, noise)
    smooth = np.apply_along_axis(lambda c: np.convolve(c, kernel, mode="same"), 0, smooth)
    return np.clip(np.rint(smooth), 1, params.fuel_max).astype(np.int8)[None]


def calm_fire(params: FireParams, rng: np.random.Generator, wind_scale: float = 0.25,
              patch_cells: int = 9) -> Fire:
    """wfmon's fire, its wind drawn as usual then scaled by ``wind_scale``, on patchy fuel."""
    if not 0.0 <= wind_scale <= 1.0:
        raise ValueError(f"wind_scale={wind_scale} must be in [0, 1]")
    if patch_cells < 1:
        raise ValueError(f"patch_cells={patch_cells} must be >= 1")
    wind = rng.uniform(-params.wind_max, params.wind_max, size=2) * wind_scale
    fire = Fire.sample(params, rng, wind=wind, fuel=patchy_fuel(params, rng, patch_cells))
    return fire
