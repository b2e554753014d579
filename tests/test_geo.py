"""Georeferencing (issue 13): GeoTIFF keys, the CRS, world <-> CRS <-> WGS84.

The Christmas Island DEM: tie point 566710 E / 8842640 N at the corner of
pixel (0, 0), 5 m pixels, area-registered, north-down, a user-defined
ProjectedCSType (32767) whose keys say GDA94 + UTM zone 48 south, i.e.
EPSG:28348.  Expected WGS84 values come from pyproj on EPSG:28348 directly.
"""

from __future__ import annotations

import pickle
import sys

import numpy as np
import pytest
import tifffile

import uavpath_env as ue
from uavpath_env.model import geo, georef
from uavpath_env.model.georef import GeoRef

CHRISTMAS_TIF = ue.data_path("terrains", "christmas.tif")
TIE = (566710.0, 8842640.0)
# The DEM's extent in EPSG:28348, pixel edges included: 1045 x 879 pixels of 5 m
EXTENT = (TIE[0], TIE[1] - 879 * 5.0, TIE[0] + 1045 * 5.0, TIE[1])


@pytest.fixture(scope="module")
def christmas():
    return ue.Terrain.load(CHRISTMAS_TIF)


def _tif(
    path,
    keys,
    *,
    tie=(0, 0, 0, 500000.0, 6000000.0, 0),
    scale=(10.0, 10.0, 0.0),
    doubles=None,
    ascii_=None,
):
    """A 4 x 3 GeoTIFF with the given GeoKey entries ``[(key, loc, count, value)]``."""
    d = [1, 1, 0, len(keys)]
    for k in sorted(keys):
        d += list(k)
    tags = [
        (33550, "d", 3, tuple(scale), False),
        (33922, "d", 6, tuple(tie), False),
        (34735, "H", len(d), tuple(d), False),
    ]
    if doubles:
        tags.append((34736, "d", len(doubles), tuple(doubles), False))
    if ascii_:
        tags.append((34737, "s", 0, ascii_, False))
    tifffile.imwrite(path, np.arange(12, dtype=np.float32).reshape(3, 4), extratags=tags)
    return path


# --------------------------------------------------------------------------- Christmas Island
def test_christmas_crs_from_user_defined_keys(christmas):
    g = christmas.georef
    assert isinstance(g, GeoRef)
    assert g.crs == "EPSG:28348"
    assert "GDA94" in g.crs_name and "48" in g.crs_name
    assert "UTM zone 48 south" in g.note


def test_christmas_node_00_is_pixel_centre_north_down(christmas):
    g = christmas.georef
    # area-registered: node (0, 0) is half a pixel in from the tie point's corner
    assert g.origin_x == pytest.approx(566712.5, abs=1e-6)
    assert g.origin_y == pytest.approx(8842637.5, abs=1e-6)
    assert (g.pixel_x, g.pixel_y) == (5.0, -5.0)
    assert g.north_down
    en = geo.to_crs(christmas, [[0.0, 0.0]])
    np.testing.assert_allclose(en, [[566712.5, 8842637.5]], atol=1e-6)


def test_christmas_axis_rule_kept_and_y_flipped(christmas):
    """Row j stays at y = j * cell (file order); the CRS northing falls as j grows."""
    assert christmas.cell_size == 5.0 and christmas.shape == (879, 1045)
    en = geo.to_crs(christmas, [[5.0 * 10, 5.0 * 20]])  # node (i=10, j=20)
    np.testing.assert_allclose(en, [[566712.5 + 50.0, 8842637.5 - 100.0]], atol=1e-6)
    # the ground height at a node is the file's pixel there
    with tifffile.TiffFile(CHRISTMAS_TIF) as tif:
        px = tif.pages[0].asarray()
    assert christmas.height(50.0, 100.0) == pytest.approx(float(px[20, 10]))


def test_christmas_extent_corners_inside_dem_extent(christmas):
    corners = [
        [0, 0],
        [christmas.x_max, 0],
        [0, christmas.y_max],
        [christmas.x_max, christmas.y_max],
    ]
    en = geo.to_crs(christmas, corners)
    xmin, ymin, xmax, ymax = EXTENT
    assert ((en[:, 0] > xmin) & (en[:, 0] < xmax)).all()
    assert ((en[:, 1] > ymin) & (en[:, 1] < ymax)).all()
    np.testing.assert_allclose(en[3], [571932.5, 8838247.5], atol=1e-6)
    np.testing.assert_allclose(geo.crs_bounds(christmas), EXTENT, atol=1e-6)


def test_from_crs_inverts_to_crs(christmas):
    xy = np.random.default_rng(0).uniform(0, 4000, (20, 2))
    np.testing.assert_allclose(geo.from_crs(christmas, geo.to_crs(christmas, xy)), xy, atol=1e-7)


def test_cell_size_override_keeps_crs_of_nodes():
    t = ue.Terrain.load(CHRISTMAS_TIF, cell_size=1.0)
    assert t.cell_size == 1.0
    # node (10, 20) is at world (10, 20) now, and still at the same CRS point
    np.testing.assert_allclose(
        geo.to_crs(t, [[10.0, 20.0]]), [[566712.5 + 50.0, 8842637.5 - 100.0]], atol=1e-6
    )


def test_scenario_file_terrain_is_georeferenced():
    s = ue.Scenario.from_file(ue.data_path("scenarios", "christmas.yaml"))
    assert s.terrain.georef is not None and s.terrain.georef.crs == "EPSG:28348"


def test_christmas_wgs84(christmas):
    pyproj = pytest.importorskip("pyproj")
    corners = np.array(
        [
            [0, 0, 10.0],
            [christmas.x_max, 0, 20.0],
            [0, christmas.y_max, 30.0],
            [christmas.x_max, christmas.y_max, 40.0],
        ]
    )
    ll = geo.to_wgs84(christmas, corners)
    assert ll.shape == (4, 3)
    # Christmas Island: about 105.6 E, 10.5 S
    assert ((ll[:, 0] > 105.5) & (ll[:, 0] < 105.75)).all()
    assert ((ll[:, 1] > -10.6) & (ll[:, 1] < -10.4)).all()
    np.testing.assert_array_equal(ll[:, 2], corners[:, 2])  # altitude as it is
    tr = pyproj.Transformer.from_crs("EPSG:28348", "EPSG:4326", always_xy=True)
    en = geo.to_crs(christmas, corners)
    lon, lat = tr.transform(en[:, 0], en[:, 1])
    np.testing.assert_allclose(ll[:, 0], lon, atol=1e-12)
    np.testing.assert_allclose(ll[:, 1], lat, atol=1e-12)
    # node (0, 0) is the north-west corner: west of and north of node (nx-1, ny-1)
    assert ll[0, 0] < ll[3, 0] and ll[0, 1] > ll[3, 1]


def test_to_wgs84_without_pyproj_says_how(christmas, monkeypatch):
    monkeypatch.setitem(sys.modules, "pyproj", None)
    assert not geo.pyproj_available()
    with pytest.raises(ImportError, match=r"pip install 'uavpath\[geo\]'"):
        geo.to_wgs84(christmas, [[0.0, 0.0, 0.0]])


def test_local_frame_terrain_has_no_georef():
    t = ue.Terrain.hills(size=16, seed=0)
    assert t.georef is None
    with pytest.raises(ValueError, match="georeferenced"):
        geo.to_crs(t, [[0.0, 0.0]])
    with pytest.raises(ValueError, match="georeferenced"):
        geo.to_wgs84(t, [[0.0, 0.0, 0.0]])


def test_bad_points(christmas):
    with pytest.raises(ValueError, match="xy_world"):
        geo.to_crs(christmas, [[np.nan, 0.0]])
    with pytest.raises(ValueError, match="xyz_world"):
        geo.to_wgs84(christmas, [[0.0, 0.0]])


def test_terrain_with_georef_pickles(christmas):
    t2 = pickle.loads(pickle.dumps(christmas))
    assert t2.georef == christmas.georef and t2 == christmas


def test_terrain_georef_argument_checked():
    with pytest.raises(ValueError, match="georef"):
        ue.Terrain(np.zeros((3, 3)), georef="EPSG:4326")
    with pytest.raises(ValueError, match="pixel_x"):
        GeoRef("EPSG:4326", 0.0, 0.0, 0.0, 1.0)
    with pytest.raises(ValueError, match="origin_y"):
        GeoRef("EPSG:4326", 0.0, float("nan"), 1.0, 1.0)


# --------------------------------------------------------------------------- GeoKeys
def test_parse_geokeys_christmas():
    with tifffile.TiffFile(CHRISTMAS_TIF) as tif:
        tags = {t.name: t.value for t in tif.pages[0].tags.values()}
    keys = georef.parse_geokeys(
        tags["GeoKeyDirectoryTag"], tags["GeoDoubleParamsTag"], tags["GeoAsciiParamsTag"]
    )
    assert keys[1024] == 1 and keys[1025] == 1  # projected, RasterPixelIsArea
    assert keys[3072] == 32767 and keys[3074] == 16148 and keys[2050] == 6283
    assert keys[1026] == "GDA94 / MGA zone 48"
    assert keys[2057] == 6378137.0 and keys[2059] == 298.257222101


@pytest.mark.parametrize(
    "keys,expected",
    [
        ({1024: 1, 3072: 32755}, "EPSG:32755"),
        ({1024: 2, 2048: 4326}, "EPSG:4326"),
        ({1024: 1, 3072: 32767, 2048: 32767, 2050: 6326, 3074: 16033}, "EPSG:32633"),
        ({1024: 1, 3072: 32767, 2048: 32767, 2050: 6326, 3074: 16133}, "EPSG:32733"),
        ({1024: 1, 3072: 32767, 2048: 4283, 3074: 16150}, "EPSG:28350"),
        ({1024: 1, 3072: 32767, 2048: 32767, 2050: 6258, 3074: 16032}, "EPSG:25832"),
        # the Christmas Island keys written as explicit transverse-Mercator parameters
        (
            {
                1024: 1,
                3072: 32767,
                2050: 6283,
                3074: 32767,
                3075: 1,
                3076: 9001,
                3080: 105.0,
                3081: 0.0,
                3082: 500000.0,
                3083: 10000000.0,
                3092: 0.9996,
            },
            "EPSG:28348",
        ),
    ],
)
def test_crs_from_geokeys_epsg(keys, expected):
    assert georef.crs_from_geokeys(keys)[0] == expected


def test_crs_from_geokeys_proj_strings():
    # UTM on an unknown datum with its ellipsoid given: a PROJ string
    crs, _n, note = georef.crs_from_geokeys(
        {1024: 1, 3072: 32767, 2048: 32767, 2050: 32767, 2057: 6378388.0, 2059: 297.0, 3074: 16131}
    )
    assert crs.startswith("+proj=utm +zone=31 +south +a=6378388.0 +rf=297.0") and "PROJ" in note
    # GDA94 UTM zone 47 south has no EPSG code: a PROJ string on GRS80
    crs, _n, _ = georef.crs_from_geokeys({1024: 1, 3072: 32767, 2050: 6283, 3074: 16147})
    assert crs.startswith("+proj=utm +zone=47 +south +ellps=GRS80")
    # a transverse Mercator that is no UTM zone
    crs, _n, _ = georef.crs_from_geokeys(
        {
            1024: 1,
            3072: 32767,
            2050: 6283,
            3075: 1,
            3080: 151.0,
            3081: -28.0,
            3082: 200000.0,
            3083: 0.0,
            3092: 1.0,
        }
    )
    assert crs.startswith("+proj=tmerc +lat_0=-28.0 +lon_0=151.0 +k=1.0")
    pyproj = pytest.importorskip("pyproj")
    pyproj.CRS.from_user_input(crs)  # a string pyproj understands


def test_crs_from_geokeys_unknown_gives_none_with_note():
    crs, _n, note = georef.crs_from_geokeys({1024: 1, 3072: 32767, 3075: 7})
    assert crs is None and "not recognised" in note
    crs, _n, note = georef.crs_from_geokeys({})
    assert crs is None and "GTModelTypeGeoKey" in note


def test_geotiff_area_and_point_registration(tmp_path):
    base = [(1024, 0, 1, 1), (3072, 0, 1, 32633)]
    t_area = ue.Terrain.load(_tif(tmp_path / "a.tif", base + [(1025, 0, 1, 1)]))
    t_point = ue.Terrain.load(_tif(tmp_path / "p.tif", base + [(1025, 0, 1, 2)]))
    t_default = ue.Terrain.load(_tif(tmp_path / "d.tif", base))
    assert t_area.georef.crs == t_point.georef.crs == "EPSG:32633"
    assert (t_area.georef.origin_x, t_area.georef.origin_y) == (500005.0, 5999995.0)
    assert (t_point.georef.origin_x, t_point.georef.origin_y) == (500000.0, 6000000.0)
    assert t_default.georef == t_area.georef  # RasterPixelIsArea is the default
    assert t_area.cell_size == 10.0 and t_area.georef.pixel_y == -10.0


def test_geotiff_tie_point_not_at_pixel_00(tmp_path):
    t = ue.Terrain.load(
        _tif(
            tmp_path / "t.tif",
            [(1024, 0, 1, 1), (3072, 0, 1, 32633)],
            tie=(2, 1, 0, 500000.0, 6000000.0, 0),
        )
    )
    assert (t.georef.origin_x, t.georef.origin_y) == (500000.0 - 15.0, 6000000.0 + 5.0)


def test_geotiff_without_geokeys_or_tiepoint(tmp_path):
    p = tmp_path / "plain.tif"
    tifffile.imwrite(p, np.zeros((3, 4), dtype=np.float32))
    assert ue.Terrain.load(p).georef is None
    # a tie point without GeoKeys: the grid is placed, the CRS unknown
    p2 = tmp_path / "nokeys.tif"
    tifffile.imwrite(
        p2,
        np.zeros((3, 4), dtype=np.float32),
        extratags=[
            (33550, "d", 3, (2.0, 2.0, 0.0), False),
            (33922, "d", 6, (0, 0, 0, 10.0, 20.0, 0), False),
        ],
    )
    g = ue.Terrain.load(p2).georef
    assert g.crs is None and "CRS unknown" in g.note and (g.origin_x, g.origin_y) == (11.0, 19.0)
    with pytest.raises(ValueError, match="CRS"):
        geo.to_wgs84(ue.Terrain.load(p2), [[0.0, 0.0, 0.0]])


def test_geotiff_user_defined_with_ascii_and_doubles(tmp_path):
    """A file written like the Christmas Island one (keys in the double and ASCII tags)."""
    keys = [
        (1024, 0, 1, 1),
        (1025, 0, 1, 1),
        (1026, 34737, 20, 0),
        (2048, 0, 1, 32767),
        (2050, 0, 1, 6283),
        (2057, 34736, 1, 1),
        (2059, 34736, 1, 0),
        (3072, 0, 1, 32767),
        (3074, 0, 1, 16149),
        (3076, 0, 1, 9001),
    ]
    p = _tif(
        tmp_path / "u.tif", keys, doubles=[298.257222101, 6378137.0], ascii_="GDA94 / MGA zone 49|"
    )
    g = ue.Terrain.load(p).georef
    assert g.crs == "EPSG:28349" and g.crs_name == "GDA94 / MGA zone 49"


# --------------------------------------------------------------------------- .npz
def test_npz_origin_and_crs(tmp_path):
    p = tmp_path / "t.npz"
    np.savez(p, heights=np.zeros((3, 4)), cell_size=2.0, origin=[1000.0, 2000.0], crs="EPSG:32633")
    t = ue.Terrain.load(p)
    assert t.georef.crs == "EPSG:32633"
    assert (t.georef.pixel_x, t.georef.pixel_y) == (2.0, 2.0)  # rows run north
    np.testing.assert_allclose(geo.to_crs(t, [[4.0, 2.0]]), [[1004.0, 2002.0]])
    p2 = tmp_path / "t2.npz"
    np.savez(
        p2, heights=np.zeros((3, 4)), cell_size=2.0, origin=[1000.0, 2000.0], pixel_size=[2.0, -2.0]
    )
    t2 = ue.Terrain.load(p2)
    assert t2.georef.crs is None and "no crs" in t2.georef.note
    np.testing.assert_allclose(geo.to_crs(t2, [[4.0, 2.0]]), [[1004.0, 1998.0]])


def test_npz_bad_origin_names_field(tmp_path):
    p = tmp_path / "bad.npz"
    np.savez(p, heights=np.zeros((3, 4)), origin=[1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="origin"):
        ue.Terrain.load(p)
    p2 = tmp_path / "bad2.npz"
    np.savez(p2, heights=np.zeros((3, 4)), origin=[1.0, 2.0], pixel_size=[0.0, 1.0])
    with pytest.raises(ValueError, match="pixel_size"):
        ue.Terrain.load(p2)
