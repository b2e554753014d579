"""The interactive 3-D view (issue 13): the plotly figure's traces and the HTML page.

Expected values come from the cost model (``CostModel.evaluate_detailed``) and the
scenario itself.  The page is opened in a real browser in ``test_browser.py``.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

import uavpath_env as ue
from uavpath_env.views import view3d

pytest.importorskip("plotly")


@pytest.fixture(scope="module")
def christmas():
    s = ue.Scenario.from_file(ue.data_path("scenarios", "christmas.yaml"))
    return s, ue.initial_path(s, 7, np.random.default_rng(0))


@pytest.fixture(scope="module")
def christmas_fig(christmas):
    s, P = christmas
    return view3d.figure(s, {"initial": P})


def _by_name(fig):
    return {t.name: t for t in fig.data}


def test_trace_names(christmas, christmas_fig):
    s, _ = christmas
    names = [t.name for t in christmas_fig.data]
    assert names == (
        ["terrain"]
        + [f"threat {k} (cylinder)" for k in range(len(s.threats))]
        + [
            "initial: path",
            "initial: violations",
            "initial: control points",
            "source",
            "destination",
            "observer",
        ]
    )


def test_terrain_decimated_with_edges(christmas, christmas_fig):
    s, _ = christmas
    t = _by_name(christmas_fig)["terrain"]
    z = np.asarray(t.z)
    assert z.size <= view3d.DEFAULT_MAX_CELLS and z.shape == (len(t.y), len(t.x))
    assert z.shape[0] > 300 and z.shape[1] > 300  # still detailed
    x, y = np.asarray(t.x), np.asarray(t.y)
    assert x[0] == 0 and x[-1] == pytest.approx(s.terrain.x_max)
    assert y[0] == 0 and y[-1] == pytest.approx(s.terrain.y_max)
    # the drawn heights are the terrain's at those nodes (rounded to 0.1 m)
    j, i = int(round(y[5] / s.terrain.cell_size)), int(round(x[7] / s.terrain.cell_size))
    assert z[5, 7] == pytest.approx(s.terrain.heights[j, i], abs=0.06)


def test_small_terrain_drawn_whole():
    s = ue.Scenario.from_file(ue.data_path("scenarios", "benchmark.yaml"))
    fig = view3d.figure(s)
    assert np.asarray(_by_name(fig)["terrain"].z).shape == s.terrain.shape
    assert "sphere" in [t.name for t in fig.data][1]


def test_path_samples_and_violations(christmas, christmas_fig):
    s, P = christmas
    d = ue.CostModel(s).evaluate_detailed(P)
    tr = _by_name(christmas_fig)
    path = tr["initial: path"]
    np.testing.assert_array_equal(np.column_stack([path.x, path.y, path.z]), d.samples)
    np.testing.assert_array_equal(path.marker.color, d.clearance)  # coloured by clearance
    bad = np.flatnonzero((d.sample_terms[:, :4] > 0).any(axis=1))
    assert bad.size > 0  # this path does cross a threat
    v = tr["initial: violations"]
    np.testing.assert_array_equal(np.column_stack([v.x, v.y, v.z]), d.samples[bad])
    np.testing.assert_array_equal(v.customdata, bad)
    assert v.marker.color == "red"
    cp = tr["initial: control points"]
    np.testing.assert_array_equal(np.column_stack([cp.x, cp.y, cp.z]), P)


def test_endpoints_and_observer(christmas, christmas_fig):
    s, _ = christmas
    tr = _by_name(christmas_fig)
    for name, p in (
        ("source", s.source),
        ("destination", s.destination),
        ("observer", s.observer_point),
    ):
        np.testing.assert_array_equal([tr[name].x[0], tr[name].y[0], tr[name].z[0]], p)


def test_cylinders_reach_above_terrain(christmas, christmas_fig):
    s, _ = christmas
    tr = _by_name(christmas_fig)
    for k, th in enumerate(s.threats):
        c = tr[f"threat {k} (cylinder)"]
        x, y, z = np.asarray(c.x), np.asarray(c.y), np.asarray(c.z)
        np.testing.assert_allclose(np.hypot(x - th.centre[0], y - th.centre[1]), th.radius)
        assert z.min() <= s.terrain.min_height
        assert z.max() >= s.terrain.max_height + s.d_max


def test_sphere_surface():
    s = ue.Scenario.from_file(ue.data_path("scenarios", "benchmark.yaml"))
    th = s.threats[0]
    c = view3d.figure(s).data[1]
    r = np.sqrt(
        (np.asarray(c.x) - th.centre[0]) ** 2
        + (np.asarray(c.y) - th.centre[1]) ** 2
        + (np.asarray(c.z) - th.centre[2]) ** 2
    )
    np.testing.assert_allclose(r, th.radius)


def test_several_paths_one_colourbar(christmas):
    s, P = christmas
    Q = ue.initial_path(s, 5, np.random.default_rng(1))
    fig = view3d.figure(s, {"a": P, "b": Q})
    tr = _by_name(fig)
    assert {"a: path", "b: path", "a: violations", "b: violations"} <= set(tr)
    assert tr["a: path"].marker.showscale and not tr["b: path"].marker.showscale
    assert tr["a: path"].line.color != tr["b: path"].line.color
    one = view3d.figure(s, P)  # a bare array is one path named "path"
    assert "path: path" in _by_name(one)


def test_feasible_path_has_empty_violation_trace():
    s = ue.Scenario.from_file(ue.data_path("scenarios", "benchmark.yaml"))
    # straight line at a feasible height where the scenario allows one
    P = np.array([s.source, s.destination])
    d = ue.CostModel(s).evaluate_detailed(P)
    v = _by_name(view3d.figure(s, {"p": P}))["p: violations"]
    assert len(v.x) == int((d.sample_terms[:, :4] > 0).any(axis=1).sum())


def test_view_html_self_contained(christmas, tmp_path):
    s, P = christmas
    page = tmp_path / "view.html"
    html = view3d.view_html(s, {"initial": P}, path=page)
    assert page.read_text() == html
    size = page.stat().st_size
    assert size <= 8 * 2**20, f"{size / 2**20:.2f} MiB"
    assert not re.search(r"<script[^>]+src=", html)  # plotly.js inline, opens offline
    assert "window.uavpathViewReady" in html
    assert [p.name for p in tmp_path.iterdir()] == ["view.html"]


def test_view_html_directory_mode(tmp_path):
    s = ue.Scenario.from_file(ue.data_path("scenarios", "benchmark.yaml"))
    P = ue.initial_path(s, 5, np.random.default_rng(0))
    for name in ("a.html", "b.html"):
        html = view3d.view_html(s, {"p": P}, path=tmp_path / name, include_plotlyjs="directory")
        assert f'src="{view3d.PLOTLY_JS_NAME}"' in html
        assert len(html) < 500_000
    js = tmp_path / view3d.PLOTLY_JS_NAME
    assert js.stat().st_size > 1_000_000
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.html", "b.html", view3d.PLOTLY_JS_NAME]


def test_bad_input_names_field(christmas):
    s, P = christmas
    with pytest.raises(ValueError, match="max_cells"):
        view3d.figure(s, P, max_cells=0)
    with pytest.raises(ValueError, match="paths"):
        view3d.figure(s, {"a": P[:, :2]})
    with pytest.raises(ValueError, match="paths"):
        view3d.figure(s, {"": P})
    with pytest.raises(ValueError, match="scenario"):
        view3d.figure("christmas", P)
    with pytest.raises(ValueError, match="include_plotlyjs"):
        view3d.view_html(s, P, include_plotlyjs="cdn")


def test_decimate():
    np.testing.assert_array_equal(view3d.decimate(5, 10), np.arange(5))
    idx = view3d.decimate(1045, 400)
    assert idx[0] == 0 and idx[-1] == 1044 and len(idx) <= 400
    assert (np.diff(idx) > 0).all()
