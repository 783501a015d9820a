"""Stochastic wildfire on a grid of cells (paper Sec. II-A, Eqs. 1-2).

Every array is batched, ``(B, H, W)``, so that one code path runs one fire, a
batch of environments and the particle filter's 40 fire models. Index
``[b, row, col]`` is ``[b, y, x]``: cell ``(r, c)`` covers
``[c * cell_m, (c + 1) * cell_m) x [r * cell_m, (r + 1) * cell_m)`` metres.

A step costs work in proportion to the fire, not the grid: it visits the
bounding box of the burning cells once, keeps each cell's Eq. 2 product over
its burning neighbours up to date as cells light and go out (instead of
recomputing it), and draws random numbers only for the cells that can ignite.
"""

from __future__ import annotations

import copy
import enum
import functools
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol, runtime_checkable

import numba
import numpy as np

from wfmon.bounds import check_bounds
from wfmon.errors import first_line
from wfmon.resolve import resolve

RADIUS = 2
"""The neighbourhood is the 5 x 5 box around a cell: |dx|, |dy| <= 2."""


class Ignition(enum.StrEnum):
    """How the spread probabilities of burning neighbours combine (Eq. 2)."""

    product = "product"  # paper: p = 1 - prod(1 - P B)
    additive = "additive"  # reference: p = min(1, sum P B)


@dataclass
class FireParams:
    """Constants of the fire model (docs/model.md "Wildfire").

    The grid is ``size`` rows (north) by ``width`` columns (east; 0: ``size``, a square). ``fuel_map`` names a
    file of the initial fuel of every cell (:func:`load_fuel_map`: a NumPy ``.npy`` array, or a GeoTIFF with
    the ``maps`` extra), in fire steps of burning, 0 for a cell with nothing to burn; its shape must be the
    grid's. Without one, each cell's fuel is drawn from ``[fuel_min, fuel_max]``. ``wind_field`` adds a known
    wind ``(wx, wy)`` at each cell to each fire's drawn wind (:func:`load_wind_field`: a ``.npy`` array of
    ``(H, W, 2)`` or a function of position), in the units of Eq. 1's wind: a cell's spread kernel is
    ``max(0, 1 + sgn(dx) wx + sgn(dy) wy) / (|d|^2 kernel_norm)`` with that cell's wind.
    """

    size: int = field(default=100, metadata={"min": 2 * RADIUS + 1})
    cell_m: float = field(default=10.0, metadata={"gt": 0})
    fuel_min: int = field(default=15, metadata={"min": 1, "max": 127})
    fuel_max: int = field(default=20, metadata={"min": 1, "max": 127})
    burn_rate: int = field(default=1, metadata={"min": 1})
    ignition: Ignition = Ignition.product
    kernel_norm: float = field(default=22.0, metadata={"gt": 0})
    wind_max: float = field(default=0.8, metadata={"min": 0})
    start_block: int = field(default=5, metadata={"min": 1})
    pre_steps: int = field(default=30, metadata={"min": 0})
    step_s: float = field(default=2.5, metadata={"gt": 0})
    edge_margin: int = field(default=6, metadata={"min": 0})
    width: int = field(default=0, metadata={"min": 0})
    fuel_map: str = ""
    wind_field: str = ""

    def __post_init__(self) -> None:
        check_bounds(self)
        if 0 < self.width < 2 * RADIUS + 1:
            raise ValueError(f"width={self.width} must be 0 (square) or >= {2 * RADIUS + 1}")
        if self.fuel_min > self.fuel_max:
            raise ValueError(f"fuel_min={self.fuel_min} is above fuel_max={self.fuel_max}")
        if 1.0 + 2.0 * self.wind_max >= self.kernel_norm:
            raise ValueError(f"kernel_norm={self.kernel_norm} must exceed 1 + 2 wind_max so that P(s, s') < 1")
        if self.wind_field:
            strongest = float(np.abs(self.wind()).max())
            if 1.0 + 2.0 * (self.wind_max + strongest) >= self.kernel_norm:
                raise ValueError(f"wind_field={self.wind_field} reaches {strongest:.3g}: with wind_max={self.wind_max} "
                                 f"the wind passes (kernel_norm - 1) / 2 = {(self.kernel_norm - 1) / 2:.3g}, and "
                                 f"P(s, s') would reach 1")
        if self.start_block > min(self.shape):
            raise ValueError(f"start_block={self.start_block} is larger than the grid ({self.shape[0]} x "
                             f"{self.shape[1]} cells)")
        if self.fuel_map:
            fuel = load_fuel_map(self.fuel_map, self.fuel_max)
            if fuel.shape != self.shape:
                raise ValueError(f"fuel_map={self.fuel_map} is {fuel.shape[0]} x {fuel.shape[1]} cells but the grid "
                                 f"is {self.shape[0]} x {self.shape[1]}: set fire.size={fuel.shape[0]} "
                                 f"fire.width={fuel.shape[1]}")

    @property
    def shape(self) -> tuple[int, int]:
        """``(rows, cols)`` of the grid: rows run north (y), columns east (x)."""
        return self.size, self.width or self.size

    def _centred(self, cells: int) -> tuple[int, int]:
        lo = cells // 2 - self.start_block // 2
        return lo, lo + self.start_block

    @property
    def start_span(self) -> tuple[int, int]:
        """The first and one-past-last row of the start block, ``start_block`` cells square at the grid's centre
        (:attr:`start_cols`: its columns): the fire, and the filters' priors, light the same cells."""
        return self._centred(self.shape[0])

    @property
    def start_cols(self) -> tuple[int, int]:
        """The first and one-past-last column of the start block."""
        return self._centred(self.shape[1])

    @property
    def start_cells(self) -> tuple[slice, slice]:
        """The start block as ``(rows, cols)`` slices of a ``(H, W)`` map."""
        return slice(*self.start_span), slice(*self.start_cols)

    @property
    def centre_m(self) -> np.ndarray:
        """The centre of the start block, ``(x, y)`` in metres: the middle of cell (rows/2, cols/2)."""
        rows, cols = self.shape
        return np.array([(cols // 2 + 0.5) * self.cell_m, (rows // 2 + 0.5) * self.cell_m])

    @property
    def extent_m(self) -> tuple[float, float]:
        """``(x, y)`` extent of the grid in metres."""
        rows, cols = self.shape
        return cols * self.cell_m, rows * self.cell_m

    def wind(self) -> np.ndarray | None:
        """``(H, W, 2)`` the ``wind_field`` added to each fire's drawn wind at every cell, or None."""
        return load_wind_field(self.wind_field, self.shape, self.cell_m) if self.wind_field else None

    def initial_fuel(self) -> np.ndarray | None:
        """``(H, W)`` int8 fuel of the ``fuel_map``, or None to draw it."""
        return load_fuel_map(self.fuel_map, self.fuel_max) if self.fuel_map else None


@functools.lru_cache(maxsize=8)
def _read_fuel_map(path: str, mtime_ns: int, fuel_max: int) -> np.ndarray:
    file = Path(path)
    suffix = file.suffix.lower()
    if suffix == ".npy":
        data = _load_npy(path, "fuel_map")
    elif suffix in (".tif", ".tiff"):
        try:
            import rasterio
        except ImportError:
            raise ValueError(f"fuel_map={path}: a GeoTIFF needs rasterio (pip install 'wfmon[maps]'), or save "
                             f"the band as .npy") from None
        try:
            with rasterio.open(file) as src:
                data = src.read(1, masked=True).filled(0)  # nodata: nothing to burn
                if src.transform.e < 0:  # north up: the file's first row is the north edge, wfmon's the south
                    data = data[::-1]
        except Exception as exc:  # rasterio raises its own RasterioIOError and others
            raise ValueError(f"fuel_map={path}: cannot read it as a GeoTIFF ({first_line(exc)})") from None
    else:
        raise ValueError(f"fuel_map={path}: use a .npy array or a .tif GeoTIFF")
    if data.ndim != 2:
        raise ValueError(f"fuel_map={path} has shape {data.shape}: it must be 2-D, (rows, cols)")
    if not np.issubdtype(data.dtype, np.number) or np.issubdtype(data.dtype, np.complexfloating):
        raise ValueError(f"fuel_map={path} holds {data.dtype}, not numbers")
    values = data.astype(float)
    if not np.isfinite(values).all():
        bad = np.argwhere(~np.isfinite(values))[0]
        raise ValueError(f"fuel_map={path} has NaN or infinite fuel (first at row {bad[0]}, col {bad[1]})")
    if values.min() < 0 or values.max() > fuel_max:
        raise ValueError(f"fuel_map={path} has fuel from {values.min():g} to {values.max():g}: it must be in "
                         f"[0, fire.fuel_max={fuel_max}] (fire steps of burning)")
    if (values != np.round(values)).any():
        raise ValueError(f"fuel_map={path} has fractional fuel: it counts whole fire steps of burning")
    fuel = values.astype(np.int8)
    fuel.flags.writeable = False
    return fuel


@functools.lru_cache(maxsize=8)
def _wind_field(spec: str, mtime_ns: int, shape: tuple[int, int], cell_m: float) -> np.ndarray:
    if spec.endswith(".npy"):
        data = _load_npy(spec, "wind_field")
    else:  # a function of position: module.function(x_m, y_m) -> (wx, wy)
        try:
            function = resolve(spec)
        except LookupError as exc:
            raise ValueError(f"wind_field={spec}: neither a .npy file nor an importable function "
                             f"({exc.args[0]})") from None
        rows, cols = np.indices(shape)
        try:
            wx, wy = function((cols + 0.5) * cell_m, (rows + 0.5) * cell_m)
            data = np.stack(np.broadcast_arrays(np.asarray(wx, dtype=float), np.asarray(wy, dtype=float)), -1)
        except Exception as exc:
            raise ValueError(f"wind_field={spec}: calling it on the cell centres failed: {type(exc).__name__}: "
                             f"{first_line(exc)}") from None
    if data.shape != (*shape, 2):
        raise ValueError(f"wind_field={spec} has shape {data.shape}; the grid needs ({shape[0]}, {shape[1]}, 2): "
                         f"(wx, wy) at each cell")
    values = np.asarray(data, dtype=float)
    if not np.isfinite(values).all():
        bad = np.argwhere(~np.isfinite(values).all(-1))[0]
        raise ValueError(f"wind_field={spec} has NaN or infinite wind (first at row {bad[0]}, col {bad[1]})")
    values.flags.writeable = False
    return values


def load_wind_field(spec: str, shape: tuple[int, int], cell_m: float) -> np.ndarray:
    """``(H, W, 2)`` wind ``(wx, wy)`` at every cell: a ``.npy`` array, or ``module.function`` called on the
    cell centres' ``(x_m, y_m)`` arrays (each ``(H, W)``, metres) returning ``(wx, wy)``. Read once.

    Raises:
        ValueError: ``wind_field=SPEC`` and what is wrong (missing, not importable, wrong shape, NaN).
    """
    if spec.endswith(".npy"):
        return _read_once(_wind_field, "wind_field", spec, tuple(shape), float(cell_m))
    return _wind_field(spec, 0, tuple(shape), float(cell_m))


def load_fuel_map(path: str, fuel_max: int = 127) -> np.ndarray:
    """``(H, W)`` int8 initial fuel from a ``.npy`` array or a GeoTIFF's first band (nodata: 0), read once.

    Raises:
        ValueError: ``fuel_map=PATH`` and what is wrong: missing, unreadable, not 2-D, NaN, outside
            ``[0, fuel_max]`` or fractional.
    """
    return _read_once(_read_fuel_map, "fuel_map", path, fuel_max)


def _read_once(reader, key: str, path: str, *args):
    """``reader(path, mtime, *args)``, an lru-cached reader: a file read once until it changes on disk."""
    file = Path(path)
    if not file.is_file():
        raise ValueError(f"{key}={path}: no such file")
    return reader(str(file), file.stat().st_mtime_ns, *args)


def _load_npy(path: str, key: str) -> np.ndarray:
    try:
        return np.load(path, allow_pickle=False)
    except (OSError, ValueError) as exc:
        raise ValueError(f"{key}={path}: not a NumPy .npy array ({first_line(exc)})") from None


def spread_kernel(wind: np.ndarray, norm: float = 22.0) -> np.ndarray:
    """P(s, s') of every offset d = s - s' in the 5 x 5 box, for each wind.

    ``P = max(0, 1 + sgn(d_x) w_x + sgn(d_y) w_y) / (|d|^2 norm)``, zero at d = 0.

    Args:
        wind: ``(B, 2)`` non-dimensional wind (w_x east, w_y north).
        norm: the constant 22 of the paper (25 in the reference's particle filter).

    Returns:
        ``(B, 5, 5)`` float64, indexed ``[b, d_y + 2, d_x + 2]``.
    """
    d = np.arange(-RADIUS, RADIUS + 1)
    dy, dx = np.meshgrid(d, d, indexing="ij")
    dist2 = (dx**2 + dy**2).astype(float)
    dist2[RADIUS, RADIUS] = np.inf
    wind = np.asarray(wind, dtype=float).reshape(-1, 2)
    bias = 1.0 + np.sign(dx) * wind[:, 0, None, None] + np.sign(dy) * wind[:, 1, None, None]
    return np.maximum(bias, 0.0) / (dist2 * norm)


@numba.njit(inline="always")
def _scatter_cell(acc, factor, r, c, additive):  # pragma: no cover - compiled
    """Combine source cell (r, c)'s 5 x 5 Eq. 2 factors into its targets.

    ``factor[i, j]`` is ``1 - P(s, s') b(s')`` (product form) or ``P(s, s') b(s')``
    (additive form) for the target ``s = s' + (i - 2, j - 2)``. ``acc`` is padded
    by RADIUS on every side, so that target is ``acc[r + i, c + j]``, with no
    bounds checks.
    """
    for i in range(2 * RADIUS + 1):
        for j in range(2 * RADIUS + 1):
            if additive:
                acc[r + i, c + j] += factor[i, j]
            else:
                acc[r + i, c + j] *= factor[i, j]


@numba.njit(inline="always")
def scatter_probability(acc, kernel, r, c, value, additive, factor):  # pragma: no cover - compiled
    """A source cell burning with probability ``value``: factors ``1 - P value`` (or ``P value``) into ``acc``.

    ``factor`` is a 5 x 5 work array.
    """
    for i in range(2 * RADIUS + 1):
        for j in range(2 * RADIUS + 1):
            factor[i, j] = kernel[i, j] * value if additive else 1.0 - kernel[i, j] * value
    _scatter_cell(acc, factor, r, c, additive)


@numba.njit(cache=True, nogil=True)
def _scatter_all(source, kernel, additive, acc):  # pragma: no cover - compiled
    factor = np.empty((2 * RADIUS + 1, 2 * RADIUS + 1))
    for b in range(source.shape[0]):
        acc_b, kernel_b = acc[b], kernel[b]
        for r in range(source.shape[1]):
            for c in range(source.shape[2]):
                if source[b, r, c] != 0:
                    scatter_probability(acc_b, kernel_b, r, c, source[b, r, c], additive, factor)


def ignition_probability(source: np.ndarray, kernel: np.ndarray, additive: bool = False) -> np.ndarray:
    """Probability that each cell is ignited by its neighbours (Eq. 2, without the fuel condition).

    The ignition kernel of the true fire (``source`` = B, 0 or 1) and the
    particle filter (``source`` = burn probability b): both go through
    ``_scatter_cell``. Cells whose source is zero cost nothing.

    Args:
        source: ``(B, H, W)`` burning indicator or burn probability.
        kernel: ``(B, 5, 5)`` spread probabilities from :func:`spread_kernel`.
        additive: the reference's ``min(1, sum P B)`` instead of ``1 - prod(1 - P B)``.

    Returns:
        ``(B, H, W)`` float64 in [0, 1].
    """
    n_batch, n_rows, n_cols = source.shape
    acc = np.full((n_batch, n_rows + 2 * RADIUS, n_cols + 2 * RADIUS), 0.0 if additive else 1.0)
    _scatter_all(source, kernel, additive, acc)
    inner = acc[:, RADIUS:-RADIUS, RADIUS:-RADIUS]
    return np.minimum(inner, 1.0) if additive else 1.0 - inner


@numba.njit(inline="always")
def _enter(acc, count, factor, r, c, additive):  # pragma: no cover - compiled
    """A cell starts burning: its Eq. 2 factors join its targets' accumulators."""
    _scatter_cell(acc, factor, r, c, additive)
    for i in range(2 * RADIUS + 1):
        for j in range(2 * RADIUS + 1):
            count[r + i, c + j] += 1


@numba.njit(inline="always")
def _leave(acc, count, inverse, r, c, additive):  # pragma: no cover - compiled
    """A cell goes out: its factors leave; a target left with no burning cell in reach is reset exactly."""
    for i in range(2 * RADIUS + 1):
        for j in range(2 * RADIUS + 1):
            count[r + i, c + j] -= 1
            if count[r + i, c + j] == 0:
                acc[r + i, c + j] = 0.0 if additive else 1.0
            elif additive:
                acc[r + i, c + j] += inverse[i, j]
            else:
                acc[r + i, c + j] *= inverse[i, j]


@numba.njit(cache=True, nogil=True)
def _light(burning, factors, cell_kernel, additive, acc, count, box):  # pragma: no cover - compiled
    """Fill the accumulators and bounding boxes from a burning map (``factors[b, cell_kernel[r, c]]``: cell
    (r, c)'s 5 x 5 factors in fire b)."""
    n_batch, n_rows, n_cols = burning.shape
    for b in range(n_batch):
        acc[b] = 0.0 if additive else 1.0
        count[b] = 0
        r0, r1, c0, c1 = n_rows, -1, n_cols, -1
        for r in range(n_rows):
            for c in range(n_cols):
                if burning[b, r, c]:
                    _enter(acc[b], count[b], factors[b, cell_kernel[r, c]], r, c, additive)
                    r0, r1 = min(r0, r), max(r1, r)
                    c0, c1 = min(c0, c), max(c1, c)
        box[b, 0], box[b, 1], box[b, 2], box[b, 3] = r0, r1, c0, c1


@numba.njit(cache=True, nogil=True)
def _spread_and_burn(burning, fuel, inverse, cell_kernel, additive, burn_rate, acc, count, box, cand, prob,
                     counts):  # pragma: no cover
    """The cells that may ignite with their Eq. 2 probabilities; then Eq. 1 in place.

    ``acc[b]`` holds, for every cell (padded by RADIUS), the product of
    ``1 - P(s, s')`` over the burning cells s' in reach (the sum of P in the
    additive form), and ``count[b]`` how many there are: both are kept up to
    date as cells light and go out, so a step costs work in proportion to the
    changes, not to the fire. Only the bounding box ``box[b]`` of the burning
    cells, grown by the kernel radius, is visited. Writes the flat indices of
    the candidates into ``cand``, their probabilities into ``prob`` and the
    number per fire into ``counts``; returns the total.
    """
    n_batch, n_rows, n_cols = burning.shape
    out_r = np.empty(n_rows * n_cols, dtype=np.int64)
    out_c = np.empty(n_rows * n_cols, dtype=np.int64)
    n = 0
    for b in range(n_batch):
        start = n
        r0, r1, c0, c1 = box[b, 0], box[b, 1], box[b, 2], box[b, 3]
        counts[b] = 0
        if r1 < 0:
            continue
        fire, left, near, reach = burning[b], fuel[b], acc[b], count[b]
        nr0, nr1, nc0, nc1 = n_rows, -1, n_cols, -1
        n_out = 0
        for r in range(max(r0 - RADIUS, 0), min(r1 + RADIUS, n_rows - 1) + 1):
            for c in range(max(c0 - RADIUS, 0), min(c1 + RADIUS, n_cols - 1) + 1):
                if fire[r, c]:
                    # Eq. 1: a burning cell loses fuel and goes out at zero.
                    f = max(left[r, c] - burn_rate, 0)
                    left[r, c] = f
                    if f > 0:
                        nr0, nr1 = min(nr0, r), max(nr1, r)
                        nc0, nc1 = min(nc0, c), max(nc1, c)
                    else:
                        fire[r, c] = False
                        out_r[n_out], out_c[n_out] = r, c
                        n_out += 1
                elif left[r, c] > 0 and reach[r + RADIUS, c + RADIUS] > 0:
                    # Eq. 2 from the old burning map (the accumulators change only below).
                    a = near[r + RADIUS, c + RADIUS]
                    p = min(a, 1.0) if additive else 1.0 - a
                    if p > 0.0:
                        cand[n] = (b * n_rows + r) * n_cols + c
                        prob[n] = p
                        n += 1
        for k in range(n_out):
            _leave(near, reach, inverse[b, cell_kernel[out_r[k], out_c[k]]], out_r[k], out_c[k], additive)
        box[b, 0], box[b, 1], box[b, 2], box[b, 3] = nr0, nr1, nc0, nc1
        counts[b] = n - start
    return n


@numba.njit(cache=True, nogil=True)
def _ignite(burning, factors, cell_kernel, additive, acc, count, box, cand, prob,
            uniform):  # pragma: no cover - compiled
    """Light the candidates whose uniform draw falls below their probability."""
    _, n_rows, n_cols = burning.shape
    ignited = 0
    for k in range(uniform.shape[0]):
        if uniform[k] < prob[k]:
            b, rc = divmod(cand[k], n_rows * n_cols)
            r, c = divmod(rc, n_cols)
            burning[b, r, c] = True
            _enter(acc[b], count[b], factors[b, cell_kernel[r, c]], r, c, additive)
            box[b, 0], box[b, 1] = min(box[b, 0], r), max(box[b, 1], r)
            box[b, 2], box[b, 3] = min(box[b, 2], c), max(box[b, 3], c)
            ignited += 1
    return ignited


@runtime_checkable
class FireModel(Protocol):
    """What the world reads of its fire: wfmon's :class:`Fire`, or a plug-in's (``fire_model=...``).

    The world builds one at each episode's start by calling the model's factory as ``factory(params, rng)``
    (``params``: :class:`FireParams`; ``rng``: the episode's fire stream, the only randomness it may use, so
    that a seed gives the same fire whatever the aircraft do). Arrays are batched as wfmon's own, with a batch
    of one: ``[0, row, col]`` is cell ``(row, col)``, row ``y // cell_m``, column ``x // cell_m``.

    Attributes:
        burning: ``(1, H, W)`` bool, the cells burning now (what the cameras see).
        fuel: ``(1, H, W)`` fuel left, in fire steps of burning (drawn in the GIF).
        wind: ``(1, 2)`` the wind ``(wx, wy)`` the particle filter's estimate is scored against (zeros if none).
        steps: fire steps taken since the episode started.
    """

    burning: np.ndarray
    fuel: np.ndarray
    wind: np.ndarray
    steps: int

    def step(self, rng: np.random.Generator) -> int:
        """Advance one fire step (``params.step_s`` seconds of simulated time); returns the cells newly lit."""

    def burned(self) -> np.ndarray:
        """``(1, H, W)`` bool: the cells that have burned at some time (burning now or burnt out)."""

    def near_edge(self) -> np.ndarray:
        """``(1,)`` bool: whether fire burns within ``params.edge_margin`` cells of the grid's edge (the episode
        then ends)."""


class Fire:
    """A batch of stochastic wildfires (paper Sec. II-A).

    Attributes:
        params: the model constants.
        wind: ``(B, 2)`` wind of each fire.
        fuel: ``(B, H, W)`` int8 fuel left (``initial_fuel``: at construction).
        burning: ``(B, H, W)`` bool burning map.
        steps: fire steps taken since the start block was lit.

    ``burning`` and ``fuel`` are the state; change ``burning`` only through
    :meth:`step` (or build a new ``Fire``), since the step keeps per-cell
    accumulators of Eq. 2 in step with it. Lowering ``fuel`` is allowed.
    """

    def __init__(self, params: FireParams, wind: np.ndarray, fuel: np.ndarray, burning: np.ndarray):
        self.params = params
        self.wind = np.asarray(wind, dtype=float).reshape(-1, 2)
        self.fuel = np.ascontiguousarray(fuel, dtype=np.int8)
        self.burning = np.ascontiguousarray(burning, dtype=bool)
        self.initial_fuel = self.fuel.copy()
        if self.fuel.ndim != 3 or self.fuel.shape != self.burning.shape or len(self.wind) != len(self.fuel):
            raise ValueError("fuel and burning must be (B, H, W) and wind (B, 2)")
        self.kernel = spread_kernel(self.wind, params.kernel_norm)
        self._additive = params.ignition == Ignition.additive
        # Each burning cell's Eq. 2 factors, and what undoes them when it goes out: one 5 x 5 kernel per fire
        # (cell_kernel all 0), or with a wind field one per fire and cell (cell_kernel[r, c] = r * W + c).
        n_batch, n_rows, n_cols = self.fuel.shape
        field = params.wind()
        if field is None:
            cells = self.kernel[:, None]
            self._cell_kernel = np.zeros((n_rows, n_cols), dtype=np.int64)
        else:
            winds = self.wind[:, None, :] + field.reshape(1, -1, 2)
            cells = spread_kernel(winds.reshape(-1, 2), params.kernel_norm).reshape(n_batch, -1, 5, 5)
            self._cell_kernel = np.arange(n_rows * n_cols, dtype=np.int64).reshape(n_rows, n_cols)
        self._factors = cells if self._additive else 1.0 - cells
        if cells.max() >= 1.0:
            raise ValueError("the wind is too strong for the kernel: P(s, s') must stay below 1")
        self._inverse = -cells if self._additive else 1.0 / self._factors
        self.steps = 0
        padded = (n_batch, n_rows + 2 * RADIUS, n_cols + 2 * RADIUS)
        self._acc = np.empty(padded)
        self._count = np.empty(padded, dtype=np.int16)
        self._box = np.empty((n_batch, 4), dtype=np.int64)
        _light(self.burning, self._factors, self._cell_kernel, self._additive, self._acc, self._count, self._box)
        self._cand = np.empty(self.fuel.size, dtype=np.int64)
        self._prob = np.empty(self.fuel.size)
        self._counts = np.zeros(n_batch, dtype=np.int64)

    @classmethod
    def sample(cls, params: FireParams, rng: np.random.Generator, batch: int = 1,
               wind: np.ndarray | None = None, fuel: np.ndarray | None = None) -> Fire:
        """Draw wind and fuel, light the start block and run the pre-steps (docs/model.md "Wildfire").

        Args:
            params: the model constants.
            rng: the only source of randomness.
            batch: number of fires B.
            wind: ``(B, 2)`` or ``(2,)`` to fix the wind instead of drawing it.
            fuel: ``(B, H, W)`` or ``(H, W)`` initial fuel (fire steps of burning; 0: nothing to burn) instead of
                ``params.fuel_map``'s or a draw from ``[fuel_min, fuel_max]``.
        """
        drawn = rng.uniform(-params.wind_max, params.wind_max, size=(batch, 2))
        wind = drawn if wind is None else np.broadcast_to(np.asarray(wind, dtype=float), (batch, 2))
        shape = (batch, *params.shape)
        fuel = params.initial_fuel() if fuel is None else fuel
        if fuel is None:
            fuel = rng.integers(params.fuel_min, params.fuel_max + 1, size=shape, dtype=np.int8)
        else:
            fuel = np.array(np.broadcast_to(np.asarray(fuel, dtype=np.int8), shape))
        burning = np.zeros(shape, dtype=bool)
        rows, cols = params.start_cells
        burning[:, rows, cols] = fuel[:, rows, cols] > 0
        fire = cls(params, wind, fuel, burning)
        for _ in range(params.pre_steps):
            fire.step(rng)
        fire.steps = 0
        return fire

    def step(self, rng: np.random.Generator | Sequence[np.random.Generator]) -> int:
        """Advance every fire by one step (2.5 s); returns the number of new ignitions.

        Args:
            rng: one generator for the whole batch, or one per fire, so that a
                fire's course does not depend on the others in its batch.
        """
        self.steps += 1
        n = _spread_and_burn(
            self.burning, self.fuel, self._inverse, self._cell_kernel, self._additive, self.params.burn_rate,
            self._acc, self._count, self._box, self._cand, self._prob, self._counts,
        )
        # float32 uniforms: half the cost, and a resolution (2^-24) far below any P.
        if isinstance(rng, np.random.Generator):
            uniform = rng.random(n, dtype=np.float32)
        else:
            uniform = np.concatenate([g.random(k, dtype=np.float32) for g, k in zip(rng, self._counts, strict=True)])
        return _ignite(self.burning, self._factors, self._cell_kernel, self._additive, self._acc, self._count,
                       self._box, self._cand, self._prob, uniform)

    _STATE = ("wind", "fuel", "initial_fuel", "burning", "kernel", "_factors", "_inverse", "_acc", "_count", "_box")
    _WORK = ("_cand", "_prob", "_counts")

    def copy(self) -> Fire:
        """An independent copy (the state and the bookkeeping that speeds up the step)."""
        other = copy.copy(self)
        for name in self._STATE + self._WORK:
            setattr(other, name, getattr(self, name).copy())
        return other

    def restore(self, snapshot: Fire) -> None:
        """Overwrite this fire's state with a :meth:`copy` of the same shape, in place."""
        for name in self._STATE:
            np.copyto(getattr(self, name), getattr(snapshot, name))
        self.steps = snapshot.steps

    def burned(self) -> np.ndarray:
        """``(B, H, W)`` cells that have burned at some time (burning now, or fuel spent)."""
        return self.burning | (self.fuel < self.initial_fuel)

    def near_edge(self) -> np.ndarray:
        """``(B,)`` whether any cell within ``edge_margin`` cells of the grid edge burns."""
        m = self.params.edge_margin
        if m == 0:
            return np.zeros(len(self.burning), dtype=bool)
        b = self.burning
        return (
            b[:, :m].any(axis=(1, 2))
            | b[:, -m:].any(axis=(1, 2))
            | b[:, :, :m].any(axis=(1, 2))
            | b[:, :, -m:].any(axis=(1, 2))
        )
