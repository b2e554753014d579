"""Derive the shipped real-terrain elevation models from their upstream files.

Run from the repository root: ``.venv/bin/python tools/make_real_terrains.py``
(pyproj needed, the ``geo`` extra).  The output is deterministic, and
``tests/test_real_terrain.py`` derives it again and compares bit for bit.

Inputs, ``uavpath_env/data/terrains/upstream/`` (each file exactly as its
package ships it; where each came from and its licence:
``uavpath_env/data/terrains/<name>.LICENSE.txt``):

- ``olinda_dem_utm25s.tif``: Olinda, Pernambuco, Brazil; 111 x 111 cells of
  89.994 m, UTM zone 25 south, from the R package ``stars`` (Debian
  ``r-cran-stars``, ``tif/``).  Used as it is: ``../terrains/upstream/``.
- ``luxembourg_elev.tif``: Luxembourg, 95 x 90 cells of 30 arc seconds
  (WGS84 degrees), no data outside the country, from the R package
  ``terra`` (Debian ``r-cran-terra``, ``ex/elev.tif``).  Reprojected here to
  UTM zone 32 north (EPSG:32632) at :data:`LUX_SPACING` metres, bilinear in
  degrees; the largest rectangle of nodes whose four source cells all hold
  data is kept (no height is invented).  Written as ``luxembourg_utm32n.tif``.
- ``maunga_whau_volcano.json``: R's ``volcano`` matrix (87 x 61, 10 m),
  Maunga Whau (Mt Eden), Auckland, as the npm package ``vega-datasets``
  ships it (``data/volcano.json``: ``width`` 87, ``height`` 61, ``values``
  row-major over ``width``).  Written as ``maunga_whau.tif``, a local frame
  (no georeference: the digitised map's grid has none), 10 m cells,
  ``heights[j, i] = values[j * 87 + i]``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import tifffile

ROOT = Path(__file__).resolve().parent.parent / "uavpath_env" / "data" / "terrains"
UPSTREAM = ROOT / "upstream"
#: Node spacing of the reprojected Luxembourg model, metres: about the
#: geometric mean of the source's 598 m (east) and 927 m (north) cells.
LUX_SPACING = 750.0
#: Spacing of R's volcano grid, metres (R's documentation: "approximately 10 m").
VOLCANO_SPACING = 10.0
_NODATA = -32768


def _utm_tags(spacing: float, x0: float, y0: float, epsg: int) -> list[tuple]:
    """GeoTIFF tags: pixel scale, tie point (corner of pixel (0, 0)), projected EPSG, metres."""
    return [
        (33550, "d", 3, (spacing, spacing, 0.0)),
        (33922, "d", 6, (0.0, 0.0, 0.0, x0, y0, 0.0)),
        (34735, "H", 16, (1, 1, 0, 3, 1024, 0, 1, 1, 3072, 0, 1, epsg, 3076, 0, 1, 9001)),
    ]


def _largest_valid_rectangle(valid: np.ndarray) -> tuple[int, int, int, int]:
    """``(r0, r1, c0, c1)``, half-open, of the largest all-True rectangle (histogram method)."""
    ny, nx = valid.shape
    heights = np.zeros(nx, dtype=np.int64)
    best = (0, 0, 0, 0, 0)
    for r in range(ny):
        heights = np.where(valid[r], heights + 1, 0)
        stack: list[int] = []
        for c in range(nx + 1):
            h = heights[c] if c < nx else 0
            while stack and heights[stack[-1]] >= h:
                top = stack.pop()
                left = stack[-1] + 1 if stack else 0
                area = int(heights[top]) * (c - left)
                if area > best[0]:
                    best = (area, r - int(heights[top]) + 1, r + 1, left, c)
            stack.append(c)
    return best[1], best[2], best[3], best[4]


def luxembourg(src: Path = UPSTREAM / "luxembourg_elev.tif") -> tuple[np.ndarray, list[tuple]]:
    """The Luxembourg model on a UTM 32N grid: ``(heights (ny, nx) float32, tags)``."""
    from pyproj import Transformer  # the geo extra; this tool only

    with tifffile.TiffFile(src) as tf:
        page = tf.pages[0]
        z = page.asarray().astype(np.float64)
        sx, sy, _ = page.tags["ModelPixelScaleTag"].value
        tie = page.tags["ModelTiepointTag"].value
    lon0, lat0 = float(tie[3]), float(tie[4])  # corner of pixel (0, 0)
    z[z == _NODATA] = np.nan
    to_utm = Transformer.from_crs("EPSG:4326", "EPSG:32632", always_xy=True)
    to_geo = Transformer.from_crs("EPSG:32632", "EPSG:4326", always_xy=True)
    lon_c = lon0 + sx * (np.arange(z.shape[1]) + 0.5)
    lat_c = lat0 - sy * (np.arange(z.shape[0]) + 0.5)
    glon, glat = np.meshgrid(lon_c, lat_c)
    ex, ny_ = to_utm.transform(glon[np.isfinite(z)], glat[np.isfinite(z)])
    s = LUX_SPACING
    x_min, x_max = np.floor(ex.min() / s) * s, np.ceil(ex.max() / s) * s
    y_min, y_max = np.floor(ny_.min() / s) * s, np.ceil(ny_.max() / s) * s
    xs = np.arange(x_min, x_max + s / 2, s)
    ys = np.arange(y_max, y_min - s / 2, -s)  # rows run north to south, as in the file
    gx, gy = np.meshgrid(xs, ys)
    lon, lat = to_geo.transform(gx, gy)
    # bilinear in the source's pixel-centre index space; NaN if any corner lacks data
    fc = (lon - lon0) / sx - 0.5
    fr = (lat0 - lat) / sy - 0.5
    c0 = np.floor(fc).astype(np.int64)
    r0 = np.floor(fr).astype(np.int64)
    inside = (c0 >= 0) & (r0 >= 0) & (c0 + 1 < z.shape[1]) & (r0 + 1 < z.shape[0])
    c0c = np.clip(c0, 0, z.shape[1] - 2)
    r0c = np.clip(r0, 0, z.shape[0] - 2)
    tx, ty = fc - c0c, fr - r0c
    out = (
        z[r0c, c0c] * (1 - tx) * (1 - ty)
        + z[r0c, c0c + 1] * tx * (1 - ty)
        + z[r0c + 1, c0c] * (1 - tx) * ty
        + z[r0c + 1, c0c + 1] * tx * ty
    )
    out[~inside] = np.nan
    a, b, c, d = _largest_valid_rectangle(np.isfinite(out))
    heights = out[a:b, c:d].astype(np.float32)
    # tie point: the corner of the kept pixel (0, 0) (node = pixel centre)
    x0 = float(xs[c] - s / 2)
    y0 = float(ys[a] + s / 2)
    return heights, _utm_tags(s, x0, y0, 32632)


def maunga_whau(src: Path = UPSTREAM / "maunga_whau_volcano.json") -> np.ndarray:
    """R's volcano grid as ``(61, 87)`` float32 heights (metres)."""
    data = json.loads(src.read_text(encoding="utf-8"))
    w, h = int(data["width"]), int(data["height"])
    return np.asarray(data["values"], dtype=np.float32).reshape(h, w)


def write(path: Path, heights: np.ndarray, tags: list[tuple] | None, spacing: float) -> None:
    """A GeoTIFF (uncompressed, float32); without tags, only the pixel scale."""
    extratags = tags if tags is not None else [(33550, "d", 3, (spacing, spacing, 0.0))]
    tifffile.imwrite(path, heights, extratags=extratags, metadata=None, software=None)


def main() -> None:
    h, tags = luxembourg()
    write(ROOT / "luxembourg_utm32n.tif", h, tags, LUX_SPACING)
    print(
        f"luxembourg_utm32n.tif: {h.shape[1]} x {h.shape[0]} nodes of {LUX_SPACING:g} m, "
        f"{h.min():.0f}-{h.max():.0f} m"
    )
    v = maunga_whau()
    write(ROOT / "maunga_whau.tif", v, None, VOLCANO_SPACING)
    print(
        f"maunga_whau.tif: {v.shape[1]} x {v.shape[0]} nodes of {VOLCANO_SPACING:g} m, "
        f"{v.min():.0f}-{v.max():.0f} m"
    )


if __name__ == "__main__":
    main()
