"""Terrain: a validated heightmap with bilinear height queries and generators.

World axes (SPEC §1): ``x`` east, ``y`` north, ``z`` up.  ``heights[j, i]`` is
the ground height in metres at ``x = i * cell_size``, ``y = j * cell_size``.
"""

from __future__ import annotations

import logging
import os
import zipfile
from pathlib import Path
from typing import Any, cast

import numpy as np
import tifffile
from numpy.typing import ArrayLike
from scipy.ndimage import maximum_filter

from uavpath_env.model._kernels import bilinear
from uavpath_env.model.georef import (
    REPROJECT_HINT,
    GeoRef,
    georef_from_geotiff,
    georef_from_npz,
    geotiff_grid_problem,
)
from uavpath_env.model.validation import (
    MAX_HILLS,
    check_number,
    check_positive_int,
    check_seed,
    is_int,
)

SeedLike = int | np.random.Generator | None

__all__ = [
    "BYTES_PER_NODE",
    "MAX_HEIGHT",
    "MAX_TERRAIN_CELLS",
    "Terrain",
    "as_generator",
    "max_terrain_cells",
    "memory_estimate",
]

#: Highest relief (metres) a generator may scale a terrain to (Everest is 8,849 m).
MAX_HEIGHT = 100_000.0
#: Most grid nodes a terrain may have (and a generator may work on), by default.
#: ``$UAVPATH_MAX_TERRAIN_CELLS`` (a positive integer) raises or lowers it.
MAX_TERRAIN_CELLS = 10**8


def max_terrain_cells() -> int:
    """The terrain cell limit: ``$UAVPATH_MAX_TERRAIN_CELLS`` or :data:`MAX_TERRAIN_CELLS`."""
    raw = os.environ.get("UAVPATH_MAX_TERRAIN_CELLS", "").strip()
    if not raw:
        return MAX_TERRAIN_CELLS
    try:
        value = int(raw.replace("_", ""))
    except ValueError:
        value = 0
    if value <= 0:
        raise ValueError(f"UAVPATH_MAX_TERRAIN_CELLS must be a positive integer, got {raw!r}")
    return value


#: Bytes a terrain needs per grid node while it is planned on: the heights, the
#: line-of-sight raster, the slope bounds (float64 each), the file's own copy
#: while it is read (float32 or float64) and the clearance test's scratch.
BYTES_PER_NODE = 40


def memory_estimate(ny: int, nx: int) -> int:
    """Bytes a ``ny`` x ``nx`` terrain needs while it is planned on (:data:`BYTES_PER_NODE`)."""
    return int(ny) * int(nx) * BYTES_PER_NODE


def _check_cells(ny: int, nx: int, field: str, what: str = "") -> None:
    """``ValueError`` naming ``field`` if ``ny * nx`` exceeds the cell limit (before allocating)."""
    limit = max_terrain_cells()
    if int(ny) * int(nx) > limit:
        raise ValueError(
            f"{field}: {int(ny)} x {int(nx)} = {int(ny) * int(nx):,} cells{what} "
            f"exceed the terrain limit of {limit:,} cells (about "
            f"{memory_estimate(int(ny), int(nx)) / 2**30:,.1f} GiB of memory to plan on, "
            f"against {memory_estimate(limit, 1) / 2**30:,.1f} GiB at the limit; set "
            "UAVPATH_MAX_TERRAIN_CELLS to raise it)"
        )


def as_generator(seed: SeedLike, field: str = "seed") -> np.random.Generator:
    """Return ``seed`` as a :class:`numpy.random.Generator`.

    An ``int`` (or ``None``) is turned into ``numpy.random.default_rng(seed)``;
    a generator is returned as it is.
    """
    if isinstance(seed, np.random.Generator):
        return seed
    return np.random.default_rng(
        check_seed(
            seed,
            field,
            allow_none=True,
            expected="None, a non-negative integer or a numpy.random.Generator",
        )
    )


def _grid_shape(size: int | tuple[int, int], field: str = "size") -> tuple[int, int]:
    if is_int(size):
        shape = (int(size), int(size))
    else:
        try:
            dims = tuple(int(s) for s in size)  # type: ignore[union-attr]
        except (TypeError, ValueError, OverflowError) as exc:
            raise ValueError(f"{field} must be an int or a (ny, nx) pair, got {size!r}") from exc
        if len(dims) != 2:
            raise ValueError(f"{field} must be an int or a (ny, nx) pair, got {size!r}")
        shape = (dims[0], dims[1])
    if min(shape) < 2:
        raise ValueError(f"{field} must be >= 2 in each dimension, got {size!r}")
    _check_cells(shape[0], shape[1], field)
    return shape


def _scale(z: np.ndarray, max_height: float) -> np.ndarray:
    lo, hi = float(z.min()), float(z.max())
    if hi - lo <= 0.0:
        return np.zeros_like(z)
    return (z - lo) / (hi - lo) * max_height


class Terrain:
    """A heightmap over a regular grid.

    Parameters
    ----------
    heights : (ny, nx) array_like of float
        Ground heights in metres; finite, ``nx, ny >= 2``.  Negative values
        (below sea level) are allowed.
    cell_size : float, default 1.0
        Grid spacing in metres (> 0).
    origin : dict, optional
        How the terrain was made (generator name and parameters, or a file);
        scenario files use it to write the terrain back.
    georef : GeoRef, optional
        Where the grid lies in a coordinate reference system (read from a
        GeoTIFF's tie point, pixel scale and GeoKeys, or an ``.npz``'s
        ``origin`` and ``crs``); ``None`` for a terrain in a local frame.
        See :mod:`uavpath_env.model.geo`.

    Raises
    ------
    ValueError
        If ``heights`` is not a finite 2-D array with at least 2 x 2 nodes, has
        more nodes than :func:`max_terrain_cells` allows, or ``cell_size`` is
        not a positive finite number.
    """

    __slots__ = ("heights", "cell_size", "origin", "georef", "_cache")

    def __init__(
        self,
        heights: ArrayLike,
        cell_size: float = 1.0,
        *,
        origin: dict[str, Any] | None = None,
        georef: GeoRef | None = None,
    ) -> None:
        shape = np.shape(heights) if isinstance(heights, np.ndarray) else None
        if shape is not None and len(shape) == 2:
            _check_cells(shape[0], shape[1], "heights")  # before the copy
        try:
            h = np.array(heights, dtype=np.float64, order="C", copy=True)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"heights must be a numeric 2-D array: {exc}") from exc
        if h.ndim != 2:
            raise ValueError(f"heights must be a 2-D array (ny, nx), got {h.ndim}-D")
        if h.shape[0] < 2 or h.shape[1] < 2:
            raise ValueError(f"heights must be at least 2 x 2, got shape {h.shape}")
        _check_cells(h.shape[0], h.shape[1], "heights")
        if not np.isfinite(h).all():
            raise ValueError("heights must be finite (found NaN or inf)")
        try:
            cs = float(cell_size)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"cell_size must be a positive number, got {cell_size!r}") from exc
        if not np.isfinite(cs) or cs <= 0.0:
            raise ValueError(f"cell_size must be a positive finite number, got {cell_size!r}")
        if georef is not None and not isinstance(georef, GeoRef):
            raise ValueError(f"georef must be a uavpath_env.GeoRef or None, got {georef!r}")
        h.setflags(write=False)
        self.heights: np.ndarray = h
        self.cell_size: float = cs
        self.origin: dict[str, Any] | None = dict(origin) if origin is not None else None
        self.georef: GeoRef | None = georef
        self._cache: dict[str, Any] = {}

    # ------------------------------------------------------------------ shape
    @property
    def ny(self) -> int:
        """Number of grid rows (north-south)."""
        return int(self.heights.shape[0])

    @property
    def nx(self) -> int:
        """Number of grid columns (east-west)."""
        return int(self.heights.shape[1])

    @property
    def shape(self) -> tuple[int, int]:
        """``(ny, nx)``."""
        return (self.ny, self.nx)

    @property
    def x_max(self) -> float:
        """Eastern edge of the extent, metres: ``(nx - 1) * cell_size``."""
        return (self.nx - 1) * self.cell_size

    @property
    def y_max(self) -> float:
        """Northern edge of the extent, metres: ``(ny - 1) * cell_size``."""
        return (self.ny - 1) * self.cell_size

    @property
    def min_height(self) -> float:
        """Lowest ground height, metres (computed once; the heights are read-only)."""
        if "min" not in self._cache:
            self._cache["min"] = float(self.heights.min())
        return self._cache["min"]

    @property
    def max_height(self) -> float:
        """Highest ground height, metres (computed once; the heights are read-only)."""
        if "max" not in self._cache:
            self._cache["max"] = float(self.heights.max())
        return self._cache["max"]

    def __repr__(self) -> str:
        return (
            f"Terrain(shape={self.shape}, cell_size={self.cell_size}, "
            f"heights=[{self.min_height:.3g}, {self.max_height:.3g}])"
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Terrain):
            return NotImplemented
        return (
            self.cell_size == other.cell_size
            and self.shape == other.shape
            and bool(np.array_equal(self.heights, other.heights))
        )

    __hash__ = None  # type: ignore[assignment]

    # ---------------------------------------------------------------- queries
    def height(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """Bilinear ground height at world points, clamped to the extent.

        Parameters
        ----------
        x, y : array_like of float
            World coordinates in metres; broadcast together.

        Returns
        -------
        ndarray of float64
            Heights in metres, with the broadcast shape of ``x`` and ``y``.
        """
        xb, yb = np.broadcast_arrays(
            np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
        )
        out = np.empty(xb.shape, dtype=np.float64)
        bilinear(
            self.heights,
            self.cell_size,
            np.ascontiguousarray(xb).ravel(),
            np.ascontiguousarray(yb).ravel(),
            out.reshape(-1),
        )
        return out

    def contains(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """Whether world points lie inside the extent (borders included)."""
        x = np.asarray(x, dtype=np.float64)
        y = np.asarray(y, dtype=np.float64)
        return (x >= 0.0) & (x <= self.x_max) & (y >= 0.0) & (y <= self.y_max)

    def slope_bounds(self, reach: int = 2) -> np.ndarray:
        """The largest gradient bound of the cells within ``reach`` cells of each cell.

        A cell with corner heights ``h00, h10, h01, h11`` is bounded by
        ``sqrt(max(|h10-h00|, |h11-h01|)^2 + max(|h01-h00|, |h11-h10|)^2) /
        cell_size`` (SPEC §4, the flown check's ``G``); the raster holds, for
        each cell, the largest bound over the ``(2 reach + 1)^2`` cells around
        it (clipped at the border).  Shape ``(ny - 1, nx - 1)``, metres per
        metre; read-only, cached per ``reach``.
        """
        key = f"slope_bounds_{int(reach)}"
        if key not in self._cache:
            H = self.heights
            gx = np.maximum(np.abs(H[:-1, 1:] - H[:-1, :-1]), np.abs(H[1:, 1:] - H[1:, :-1]))
            gy = np.maximum(np.abs(H[1:, :-1] - H[:-1, :-1]), np.abs(H[1:, 1:] - H[:-1, 1:]))
            g = np.sqrt(gx * gx + gy * gy) / self.cell_size
            out = maximum_filter(g, size=2 * int(reach) + 1, mode="nearest")
            out = np.ascontiguousarray(out, dtype=np.float64)
            out.setflags(write=False)
            self._cache[key] = out
        return self._cache[key]

    def ruggedness(self) -> float:
        """A dimensionless ruggedness statistic (not the diamond–square ``roughness`` parameter).

        The mean absolute discrete Laplacian divided by the mean absolute
        gradient, both in per-cell units: scaling the heights leaves it
        unchanged, smooth rolling terrain (hills) gives small values (about
        0.1–0.3) and fractal terrain (diamond–square) large ones (about 1 and
        more).  0 for a plane.
        """
        if "ruggedness" not in self._cache:
            h = self.heights
            gy, gx = np.gradient(h)
            grad = float(np.mean(np.hypot(gx, gy)))
            if h.shape[0] < 3 or h.shape[1] < 3 or grad == 0.0:
                self._cache["ruggedness"] = 0.0
            else:
                lap = h[1:-1, :-2] + h[1:-1, 2:] + h[:-2, 1:-1] + h[2:, 1:-1] - 4.0 * h[1:-1, 1:-1]
                self._cache["ruggedness"] = float(np.mean(np.abs(lap)) / grad)
        return self._cache["ruggedness"]

    # ------------------------------------------------------------- generators
    @classmethod
    def diamond_square(
        cls,
        size: int | tuple[int, int] = 128,
        roughness: float = 0.5,
        max_height: float = 50.0,
        seed: SeedLike = 0,
        cell_size: float = 1.0,
    ) -> Terrain:
        """Diamond–square (midpoint displacement) terrain, paper §4.1.

        The square grid of side ``2**k + 1`` just large enough is generated
        and its south-west corner of the requested size kept; that grid's
        cells count against :func:`max_terrain_cells` (``ValueError`` naming
        ``size`` before anything is allocated).

        Parameters
        ----------
        size : int or (ny, nx)
            Number of grid nodes, >= 2 each way.
        roughness : float in (0, 1]
            Factor by which the random displacement shrinks at each halving of
            the step: 0.5 gives classic fractal relief, values near 1 very
            rough terrain, small values smooth terrain.
        max_height : float
            Heights are scaled to ``[0, max_height]`` metres (> 0).
        seed : int or numpy.random.Generator
        cell_size : float
            Metres per cell.
        """
        ny, nx = _grid_shape(size)
        r = check_number(
            roughness, "roughness", low=0.0, strict=True, expected="a number in (0, 1]"
        )
        if r > 1.0:
            raise ValueError(f"roughness must be a number in (0, 1], got {roughness!r}")
        mh = _check_max_height(max_height)
        rng = as_generator(seed)
        n = 1
        while n + 1 < max(nx, ny):
            n *= 2
        side = n + 1
        _check_cells(side, side, "size", f" (the {side} x {side} working grid for {ny} x {nx})")
        z = np.zeros((side, side))
        z[0, 0], z[0, n], z[n, 0], z[n, n] = rng.uniform(-1.0, 1.0, 4)
        step, amp = n, 1.0
        while step > 1:
            half = step // 2
            # diamond step: centres of squares
            c = (
                z[0:n:step, 0:n:step]
                + z[0:n:step, step::step]
                + z[step::step, 0:n:step]
                + z[step::step, step::step]
            ) / 4.0
            z[half::step, half::step] = c + amp * rng.uniform(-1.0, 1.0, c.shape)
            # square step: edge midpoints (average of the 2-4 neighbours on the grid)
            for j0 in (0, half):
                i0 = half if j0 == 0 else 0
                jj, ii = np.meshgrid(
                    np.arange(j0, side, step), np.arange(i0, side, step), indexing="ij"
                )
                acc = np.zeros(jj.shape)
                cnt = np.zeros(jj.shape)
                for dj, di in ((-half, 0), (half, 0), (0, -half), (0, half)):
                    a, b = jj + dj, ii + di
                    ok = (a >= 0) & (a < side) & (b >= 0) & (b < side)
                    acc[ok] += z[a[ok], b[ok]]
                    cnt[ok] += 1
                z[jj, ii] = acc / cnt + amp * rng.uniform(-1.0, 1.0, jj.shape)
            step = half
            amp *= r
        heights = _scale(z[:ny, :nx], mh)
        origin = {
            "generator": "diamond_square",
            "size": [ny, nx],
            "roughness": r,
            "max_height": mh,
            "seed": _seed_value(seed),
        }
        return cls(heights, cell_size, origin=origin)

    @classmethod
    def hills(
        cls,
        size: int | tuple[int, int] = 128,
        n_hills: int = 40,
        max_height: float = 50.0,
        seed: SeedLike = 0,
        radius_range: tuple[float, float] | None = None,
        cell_size: float = 1.0,
    ) -> Terrain:
        """Hill-algorithm terrain, paper §4.1, Eq. 13.

        Starting flat, ``n_hills`` times a random centre ``(cx, cy)`` on the
        grid and a random radius ``r`` are drawn and ``r**2 - ((x-cx)**2 +
        (y-cy)**2)``, clipped at 0, is added (grid units).  Heights are then
        scaled to ``[0, max_height]``.

        Parameters
        ----------
        size : int or (ny, nx)
        n_hills : int, >= 1
        max_height : float, > 0
        seed : int or numpy.random.Generator
        radius_range : (float, float), optional
            Radii in grid cells; default ``(side / 16, side / 4)`` with
            ``side = max(nx, ny)`` (at least 1 cell).
        cell_size : float
        """
        ny, nx = _grid_shape(size)
        check_positive_int(n_hills, "n_hills", high=MAX_HILLS)
        mh = _check_max_height(max_height)
        side = max(nx, ny)
        if radius_range is None:
            r_lo, r_hi = max(1.0, side / 16.0), max(1.0, side / 4.0)
        else:
            try:
                r_lo, r_hi = (float(v) for v in radius_range)
            except (TypeError, ValueError) as exc:
                raise ValueError(
                    f"radius_range must be a (min, max) pair, got {radius_range!r}"
                ) from exc
            if not (0.0 < r_lo <= r_hi and np.isfinite(r_hi)):
                raise ValueError(f"radius_range must satisfy 0 < min <= max, got {radius_range!r}")
        rng = as_generator(seed)
        jj, ii = np.mgrid[0:ny, 0:nx].astype(np.float64)
        z = np.zeros((ny, nx))
        for _ in range(int(n_hills)):
            cx, cy = rng.uniform(0.0, nx - 1), rng.uniform(0.0, ny - 1)
            r = rng.uniform(r_lo, r_hi)
            z += np.maximum(0.0, r * r - ((ii - cx) ** 2 + (jj - cy) ** 2))
        heights = _scale(z, mh)
        origin = {
            "generator": "hills",
            "size": [ny, nx],
            "n_hills": int(n_hills),
            "max_height": mh,
            "seed": _seed_value(seed),
        }
        if radius_range is not None:
            origin["radius_range"] = [r_lo, r_hi]
        return cls(heights, cell_size, origin=origin)

    # ------------------------------------------------------------------ files
    @classmethod
    def load(cls, path: str | os.PathLike[str], cell_size: float | None = None) -> Terrain:
        """Read a terrain from ``.npy``, ``.npz`` or GeoTIFF (``.tif``/``.tiff``).

        ``.npz`` files hold an array named ``heights`` or ``elevation`` and
        optionally a scalar ``cell_size``, and for georeferencing ``origin``
        (CRS ``x, y`` of node (0, 0)), ``crs`` (a string) and ``pixel_size``
        (2 signed CRS steps per column and row; default ``cell_size``, rows
        running north).  For GeoTIFF the pixel size is read from the
        ``ModelPixelScaleTag`` when present, and the tie point, pixel scale
        and GeoKeys give :attr:`georef` (area-registered pixels: node (0, 0)
        is the centre of pixel (0, 0)).  An explicit ``cell_size`` argument
        overrides the file's; the default is 1.  Rows stay in file order
        either way (row ``j`` at ``y = j * cell_size``).

        Raises
        ------
        ValueError
            If the file is missing or unreadable, has an unknown suffix, or
            holds invalid heights (or more cells than :func:`max_terrain_cells`;
            checked from the file's header before the data are read).
        """
        p = Path(path)
        if not p.is_file():
            raise ValueError(f"terrain file not found: {p}")
        suffix = p.suffix.lower()
        file_cell: float | None = None
        georef: GeoRef | None = None
        try:
            if suffix == ".npy":
                heights = np.load(p, mmap_mode="r", allow_pickle=False)
                if heights.ndim == 2:
                    _check_cells(heights.shape[0], heights.shape[1], f"terrain file {p}")
                heights = np.array(heights)
            elif suffix == ".npz":
                with np.load(p, allow_pickle=False) as data:
                    key = (
                        "heights"
                        if "heights" in data.files
                        else ("elevation" if "elevation" in data.files else None)
                    )
                    if key is None:
                        raise ValueError(
                            f"terrain file {p} has no array named 'heights' "
                            f"or 'elevation' (found {data.files})"
                        )
                    shape = _npz_shape(p, key)
                    if shape is not None and len(shape) == 2:
                        _check_cells(shape[0], shape[1], f"terrain file {p}")
                    heights = data[key]
                    if "cell_size" in data.files:
                        file_cell = float(data["cell_size"])
                    if "origin" in data.files:
                        georef = georef_from_npz(
                            data["origin"],
                            data["crs"] if "crs" in data.files else None,
                            file_cell if file_cell is not None else 1.0,
                            data["pixel_size"] if "pixel_size" in data.files else None,
                        )
            elif suffix in (".tif", ".tiff"):
                heights, file_cell, georef = _read_geotiff(p)
            else:
                raise ValueError(
                    f"terrain file {p}: unknown suffix {suffix!r} "
                    "(expected .npy, .npz, .tif or .tiff)"
                )
        except ValueError as exc:
            if str(p) in str(exc):
                raise
            raise ValueError(f"terrain file {p} is unreadable: {exc}") from exc
        except Exception as exc:  # noqa: BLE001 - any reader failure is bad input
            raise ValueError(f"terrain file {p} is unreadable: {exc}") from exc
        cs = cell_size if cell_size is not None else (file_cell if file_cell is not None else 1.0)
        origin: dict[str, str | float] = {"file": str(p.resolve())}
        if cell_size is not None:
            origin["cell_size"] = float(cell_size)
        return cls(heights, cs, origin=origin, georef=georef)


def _npz_shape(path: Path, key: str) -> tuple[int, ...] | None:
    """The shape of array ``key`` in an ``.npz`` file, read from its header only."""
    try:
        with zipfile.ZipFile(path) as zf, zf.open(f"{key}.npy") as fh:
            version = np.lib.format.read_magic(fh)
            if version == (1, 0):
                shape = np.lib.format.read_array_header_1_0(fh)[0]
            else:
                shape = np.lib.format.read_array_header_2_0(fh)[0]
    except Exception:  # noqa: BLE001 - unknown layout: the full read decides
        return None
    return tuple(int(s) for s in shape)


def _seed_value(seed: SeedLike) -> int | None:
    return None if seed is None or isinstance(seed, np.random.Generator) else int(seed)


def _check_max_height(max_height: float) -> float:
    try:
        mh = float(max_height)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"max_height must be a positive number, got {max_height!r}") from exc
    if not np.isfinite(mh) or mh <= 0.0 or mh > MAX_HEIGHT:
        raise ValueError(
            f"max_height must be a positive number of metres <= {MAX_HEIGHT:,.0f}, "
            f"got {max_height!r}"
        )
    return mh


_GEOTIFF_TAGS = (
    "ModelPixelScaleTag",
    "GDAL_NODATA",
    "ModelTiepointTag",
    "ModelTransformationTag",
    "GeoKeyDirectoryTag",
    "GeoDoubleParamsTag",
    "GeoAsciiParamsTag",
)


def _read_geotiff(path: Path) -> tuple[np.ndarray, float | None, GeoRef | None]:

    log = logging.getLogger("tifffile")
    level = log.level
    log.setLevel(logging.ERROR)  # GDAL_NODATA of -3.4e38 is reported as "not castable"
    try:
        with tifffile.TiffFile(path) as tif:
            # the first page of a file is always a TiffPage, never a TiffFrame
            page = cast("tifffile.TiffPage", tif.pages[0])
            shape = tuple(page.shape)
            if len(shape) >= 2:
                _check_cells(shape[0], shape[1], f"terrain file {path}")
            tags = {t.name: t.value for t in page.tags.values() if t.name in _GEOTIFF_TAGS}
            problem = geotiff_grid_problem(tags)
            if problem is not None:
                # SPEC §1: a square grid in metres; never take degrees (or feet) as metres
                raise ValueError(f"terrain file {path}: {problem}; {REPROJECT_HINT}")
            try:
                data = page.asarray()
            except (KeyError, ImportError) as exc:  # a codec tifffile has not got
                raise ValueError(
                    f"terrain file {path} is compressed with "
                    f"{getattr(page.compression, 'name', page.compression)}, "
                    f"which needs a codec tifffile lacks ({exc}); "
                    "pip install 'uavpath[dem]' (imagecodecs)"
                ) from exc
    finally:
        log.setLevel(level)
    heights = np.asarray(data, dtype=np.float64)
    if heights.ndim == 3 and heights.shape[-1] == 1:
        heights = heights[..., 0]
    nodata = tags.get("GDAL_NODATA")
    if nodata is not None:
        try:
            nd = float(str(nodata).strip().strip("\x00"))
        except ValueError:
            nd = float("nan")
        if np.isfinite(nd):
            # GDAL writes float32 no-data values; compare in float32.
            heights = np.where(heights.astype(np.float32) == np.float32(nd), np.nan, heights)
    # Rows are kept in file order (row j at y = j * cell_size), as the peer
    # benchmark indexes them, so its pixel coordinates carry over unchanged.
    cell = None
    scale = tags.get("ModelPixelScaleTag")
    if scale is not None:
        sx, sy = float(scale[0]), float(scale[1])
        if sx > 0 and np.isclose(sx, sy, rtol=1e-6):
            cell = sx
    else:
        trans = tags.get("ModelTransformationTag")
        if trans is not None and len(trans) >= 8 and float(trans[0]) != 0.0:
            cell = abs(float(trans[0]))  # square and unrotated: checked above
    try:
        georef = georef_from_geotiff(tags)
    except ValueError:
        georef = None  # malformed GeoKeys: the heights are still usable, in a local frame
    return heights, cell, georef
