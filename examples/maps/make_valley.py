"""Write the example fuel map: a 120 x 160 cell valley (1.2 km north by 1.6 km east at 10 m a cell).

Fuel is counted in fire steps of burning (2.5 s each): grass burns fast, forest long. The map has
- forest (fuel 18 to 20) on the valley's sides, grass (fuel 4 to 7) on its floor;
- a river (fuel 0: nothing burns) running north to south, west of the centre, with one 3-cell ford;
- a gravel road (fuel 0) running east to west across the north of the valley;
- a rocky outcrop (fuel 0) south-east of the centre.
The fire starts at the grid's centre, on the grass east of the river. ``valley_wind.npy`` is an up-valley wind
field (:func:`valley_wind`), for ``fire.wind_field``.

    python examples/maps/make_valley.py    # valley.npy, valley_wind.npy and, with rasterio, valley.tif

The GeoTIFF carries the same band with a 10 m grid in a UTM zone (EPSG:32610), north up; wfmon reads its first
band, row 0 at the south edge as wfmon's grid has it (the file itself stores rows from the north, as GeoTIFFs do).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

ROWS, COLS, CELL_M = 120, 160, 10.0
HERE = Path(__file__).resolve().parent


def valley(seed: int = 7) -> np.ndarray:
    """``(ROWS, COLS)`` int fuel, row 0 the south edge."""
    rng = np.random.default_rng(seed)
    rows, cols = np.indices((ROWS, COLS))
    floor = np.abs(rows - ROWS / 2) < ROWS * 0.3 + 6 * np.sin(cols / 17.0)  # the valley floor, wavy edges
    fuel = np.where(floor, rng.integers(4, 8, size=(ROWS, COLS)), rng.integers(18, 21, size=(ROWS, COLS)))
    river = np.abs(cols - (COLS * 0.38 + 5 * np.sin(rows / 11.0))) < 1.6
    ford = (rows >= 58) & (rows < 61)
    fuel[river & ~ford] = 0
    fuel[(rows >= 92) & (rows < 94)] = 0  # the road
    fuel[(rows - 40) ** 2 + (cols - 110) ** 2 < 8**2] = 0  # the outcrop
    return fuel


def valley_wind(x_m: np.ndarray, y_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """An up-valley wind: ``wx`` 0.5 along the valley's middle, falling off to 0 on its sides; no ``wy``.

    A function of position, as ``fire.wind_field=make_valley.valley_wind`` takes it (with this folder on
    PYTHONPATH): ``x_m``, ``y_m`` are the cell centres in metres, ``(H, W)`` each.
    """
    middle = ROWS * CELL_M / 2
    wx = 0.5 * np.exp(-(((y_m - middle) / (0.25 * ROWS * CELL_M)) ** 2))
    return wx, np.zeros_like(wx)


def main() -> None:
    fuel = valley()
    np.save(HERE / "valley.npy", fuel.astype(np.int8))
    rows, cols = np.indices((ROWS, COLS))
    wx, wy = valley_wind((cols + 0.5) * CELL_M, (rows + 0.5) * CELL_M)
    np.save(HERE / "valley_wind.npy", np.stack([wx, wy], -1))
    print(f"{HERE / 'valley_wind.npy'}: the up-valley wind, (rows, cols, 2)")
    print(f"{HERE / 'valley.npy'}: {fuel.shape[0]} x {fuel.shape[1]} cells, fuel {fuel.min()} to {fuel.max()}")
    try:
        import rasterio
        from rasterio.transform import from_origin
    except ImportError:
        print("rasterio is not installed: no GeoTIFF (pip install 'wfmon[maps]')")
        return
    transform = from_origin(500_000.0, 4_200_000.0 + ROWS * CELL_M, CELL_M, CELL_M)
    with rasterio.open(HERE / "valley.tif", "w", driver="GTiff", height=ROWS, width=COLS, count=1, dtype="int8",
                       crs="EPSG:32610", transform=transform, nodata=-1) as dst:
        dst.write(fuel[::-1].astype(np.int8), 1)  # GeoTIFF rows run from the north
    print(f"{HERE / 'valley.tif'}: the same band as a GeoTIFF")


if __name__ == "__main__":
    main()
