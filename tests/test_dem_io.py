"""Large DEMs in (issue 22): compressed tiled GeoTIFFs read exactly; codecs and sizes first."""

from __future__ import annotations

import numpy as np
import pytest
import tifffile

import uavpath_env as ue
from uavpath_env.model import terrain as terrain_mod

TAGS = [
    (33550, "d", 3, (30.0, 30.0, 0.0)),
    (33922, "d", 6, (0.0, 0.0, 0.0, 500000.0, 4100000.0, 0.0)),
    (34735, "H", 16, (1, 1, 0, 3, 1024, 0, 1, 1, 3072, 0, 1, 32633, 3076, 0, 1, 9001)),
]


def _heights(ny=300, nx=260, seed=0):
    return (np.random.default_rng(seed).random((ny, nx)) * 900.0).astype(np.float32)


@pytest.mark.parametrize(
    ("compression", "predictor"),
    [("zlib", None), ("zlib", 3), ("lzw", None), ("lzw", 3), ("zstd", None), ("packbits", None)],
)
@pytest.mark.parametrize("tile", [(256, 256), None])
def test_compressed_tiled_geotiff_reads_exactly(tmp_path, compression, predictor, tile):
    H = _heights()
    f = tmp_path / "t.tif"
    kw = {} if predictor is None else {"predictor": predictor}
    tifffile.imwrite(f, H, tile=tile, compression=compression, extratags=TAGS, **kw)
    t = ue.Terrain.load(f)
    assert t.shape == H.shape and t.cell_size == 30.0
    assert np.array_equal(t.heights, H.astype(np.float64))
    assert t.georef is not None and t.georef.crs == "EPSG:32633"


def test_a_missing_codec_is_a_valueerror_saying_what_to_install(tmp_path, monkeypatch):
    f = tmp_path / "t.tif"
    tifffile.imwrite(f, _heights(), tile=(256, 256), compression="lzw", extratags=TAGS)

    def no_codec(self, *a, **k):
        raise KeyError("<COMPRESSION.LZW: 5> requires the 'imagecodecs' package")

    monkeypatch.setattr(tifffile.TiffPage, "asarray", no_codec)
    with pytest.raises(ValueError, match=r"LZW.*uavpath\[dem\]"):
        ue.Terrain.load(f)


def test_size_is_checked_before_the_pixels_are_read(tmp_path, monkeypatch):
    f = tmp_path / "t.tif"
    tifffile.imwrite(f, _heights(64, 64), compression="zlib", extratags=TAGS)
    monkeypatch.setenv("UAVPATH_MAX_TERRAIN_CELLS", "1000")
    read = []
    real = tifffile.TiffPage.asarray
    monkeypatch.setattr(
        tifffile.TiffPage, "asarray", lambda self, *a, **k: read.append(1) or real(self, *a, **k)
    )
    with pytest.raises(ValueError, match=r"4,096 cells.*GiB of memory"):
        ue.Terrain.load(f)
    assert read == []  # refused from the header, nothing allocated


def test_memory_estimate():
    assert terrain_mod.memory_estimate(3601, 3601) == 3601 * 3601 * terrain_mod.BYTES_PER_NODE
    assert terrain_mod.memory_estimate(2, 3) == 6 * terrain_mod.BYTES_PER_NODE
