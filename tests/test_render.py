"""Tests of uavpath_env.views.render: files written, arrays shaped, artists truthful."""

from __future__ import annotations

import struct

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

import uavpath_env as ue
from uavpath_env.views import render

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _png_size(path) -> tuple[int, int]:
    """(width, height) from a PNG's IHDR chunk."""
    head = path.read_bytes()[:24]
    assert head[:8] == PNG_MAGIC
    return struct.unpack(">II", head[16:24])


@pytest.fixture(scope="module")
def scenario() -> ue.Scenario:
    terrain = ue.Terrain.hills(64, n_hills=25, max_height=30.0, seed=3)
    src = (4.0, 6.0, float(terrain.height(4.0, 6.0)) + 12.0)
    dst = (58.0, 57.0, float(terrain.height(58.0, 57.0)) + 12.0)
    threats = [
        ue.Threat(centre=(31.0, 31.5, 45.0), radius=9.0),
        ue.Threat(centre=(15.0, 48.0, 0.0), radius=6.0, shape="cylinder"),
    ]
    return ue.Scenario(
        terrain=terrain,
        source=src,
        destination=dst,
        threats=threats,
        n_samples=40,
        weights=(0.30, 0.10, 0.30, 0.15, 0.10, 0.05),
        name="render-test",
    )


def _line(scenario: ue.Scenario, n: int, z) -> np.ndarray:
    """Control points evenly on the source-destination segment at heights z."""
    t = np.linspace(0.0, 1.0, n)[:, None]
    p = scenario.source + t * (scenario.destination - scenario.source)
    p[1:-1, 2] = np.broadcast_to(z, (n,))[1:-1]
    return p


@pytest.fixture(scope="module")
def high_path(scenario) -> np.ndarray:
    # straight through the sphere at 45 m: no collisions, some samples in the threat
    return _line(scenario, 6, 45.0)


@pytest.fixture(scope="module")
def underground_path(scenario) -> np.ndarray:
    # dives well below the ground in the middle
    z = np.array([0.0, 20.0, -40.0, -40.0, 20.0, 0.0])
    return _line(scenario, 6, z)


def _by_gid(ax, gid):
    found = [a for a in ax.get_children() if a.get_gid() == gid]
    assert len(found) == 1, f"expected one artist with gid {gid!r}, found {len(found)}"
    return found[0]


# --------------------------------------------------------------------------- files
def test_plot_scenario_writes_png(scenario, high_path, tmp_path):
    fig = render.plot_scenario(scenario, high_path)
    assert isinstance(fig, Figure)
    out = render.save_figure(fig, tmp_path / "plan.png")
    assert out == tmp_path / "plan.png"
    data = out.read_bytes()
    assert data[:8] == PNG_MAGIC
    assert len(data) > 20_000
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan.png"]


def test_plot_scenario_without_path_and_plain(scenario, high_path, tmp_path):
    bare = render.save_figure(render.plot_scenario(scenario), tmp_path / "bare.png")
    plain = render.save_figure(
        render.plot_scenario(scenario, high_path, color_by="none", title="plain"),
        tmp_path / "plain.png",
    )
    for p in (bare, plain):
        assert p.read_bytes()[:8] == PNG_MAGIC
        assert p.stat().st_size > 10_000


def test_plot_clearance_writes_png(scenario, high_path, tmp_path):
    out = render.save_figure(render.plot_clearance(scenario, high_path), tmp_path / "c.png")
    assert out.read_bytes()[:8] == PNG_MAGIC
    assert out.stat().st_size > 10_000


def test_scenario_overview_side_by_side(scenario, underground_path, tmp_path):
    out = render.scenario_overview(scenario, underground_path, tmp_path / "sub" / "ov.png")
    assert out.exists()
    width, height = _png_size(out)
    assert width > 1.5 * height
    assert out.stat().st_size > 40_000
    assert [p.name for p in out.parent.iterdir()] == ["ov.png"]


def test_draws_into_given_axes(scenario, high_path):
    fig = Figure(figsize=(12, 5))
    FigureCanvasAgg(fig)
    ax1, ax2 = fig.subplots(1, 2)
    assert render.plot_scenario(scenario, high_path, ax=ax1) is fig
    assert render.plot_clearance(scenario, high_path, ax=ax2) is fig
    fig.canvas.draw()


# --------------------------------------------------------------------------- arrays
@pytest.mark.parametrize("size", [(640, 480), (333, 217)])
def test_render_rgb_shape_dtype_not_blank(scenario, high_path, size):
    img = render.render_rgb(scenario, high_path, size=size)
    width, height = size
    assert img.shape == (height, width, 3)
    assert img.dtype == np.uint8
    assert img.std() > 20.0
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 200


def test_render_rgb_deterministic_and_path_visible(scenario, high_path):
    a = render.render_rgb(scenario, high_path)
    b = render.render_rgb(scenario, high_path)
    np.testing.assert_array_equal(a, b)
    bare = render.render_rgb(scenario, None)
    assert np.count_nonzero(np.any(a != bare, axis=2)) > 500


# --------------------------------------------------------------------------- artists
def test_clearance_marks_every_collision(scenario, underground_path):
    detail = ue.CostModel(scenario).evaluate_detailed(underground_path)
    n_hit = int(np.count_nonzero(detail.clearance <= 0))
    assert 0 < n_hit < detail.cost.constraint_samples == len(detail.clearance)
    fig = render.plot_clearance(scenario, underground_path)
    ax = fig.axes[0]
    offsets = np.asarray(_by_gid(ax, "collisions").get_offsets())
    assert offsets.shape == (n_hit, 2)
    assert np.all(offsets[:, 1] <= 0)
    np.testing.assert_allclose(
        np.sort(offsets[:, 1]), np.sort(detail.clearance[detail.clearance <= 0])
    )
    line = _by_gid(ax, "clearance")
    np.testing.assert_allclose(line.get_ydata(), detail.clearance)
    xs = np.asarray(line.get_xdata())
    assert xs[0] == 0 and np.all(np.diff(xs) >= 0)


def test_clearance_band_and_threat_marks(scenario, high_path):
    detail = ue.CostModel(scenario).evaluate_detailed(high_path)
    assert np.all(detail.clearance > 0)
    fig = render.plot_clearance(scenario, high_path)
    ax = fig.axes[0]
    assert len(_by_gid(ax, "collisions").get_offsets()) == 0
    centre = np.asarray(scenario.threats[0].centre)
    inside = (
        np.linalg.norm(np.asarray(detail.samples) - centre, axis=1) < scenario.threats[0].radius
    )
    assert inside.any()
    assert len(_by_gid(ax, "in_threat").get_offsets()) == int(inside.sum())
    band = _by_gid(ax, "band")
    ys = np.asarray(band.get_transform().transform(band.get_path().vertices))[:, 1]
    lo, hi = ax.transData.inverted().transform([[0, ys.min()], [0, ys.max()]])[:, 1]
    assert lo == pytest.approx(scenario.d_min)
    assert hi == pytest.approx(scenario.d_max)


def test_plan_view_shows_observer_and_legend(scenario, high_path):
    ax = render.plot_scenario(scenario, high_path).axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    for want in (
        "source",
        "destination",
        "observer (line of sight)",
        "no-fly zone (cylinder)",
        "threat (sphere, footprint)",
    ):
        assert want in labels
    assert any(label.startswith("control points") for label in labels)
    assert ax.get_xlim()[0] <= 0 and ax.get_xlim()[1] >= scenario.terrain.x_max
    assert ax.get_ylim()[0] <= 0 and ax.get_ylim()[1] >= scenario.terrain.y_max
    poly = _by_gid(ax, "control_polygon")
    np.testing.assert_allclose(poly.get_xdata(), high_path[:, 0])


def test_underground_path_coloured_as_collision(scenario, underground_path):
    ax = render.plot_scenario(scenario, underground_path).axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("collision" in label for label in labels)


def _expected_violations(scenario, points):
    """Violating samples straight from the cost model: sample_terms[:, :4] > 0."""
    detail = ue.CostModel(scenario).evaluate_detailed(points)
    return detail, np.asarray(detail.sample_terms)[:, :4] > 0


def test_violation_marks_are_exactly_the_violating_samples(scenario, high_path):
    detail, per = _expected_violations(scenario, high_path)
    mask = per.any(axis=1)
    assert per[:, 3].any(), "the path is built to cross the sphere threat"
    assert 0 < mask.sum() < mask.size
    v = render.violations(scenario, high_path)
    np.testing.assert_array_equal(v.mask, mask)
    np.testing.assert_array_equal(v.per_constraint, per)
    assert not v.feasible and "C4 threats" in v.failed
    assert v.failed == tuple(
        name for name, f in zip(render.CONSTRAINT_NAMES, detail.cost.raw[:4]) if f > 0
    )
    assert v.summary == "infeasible: " + ", ".join(v.failed)

    # plan view: crosses at the (x, y) of exactly those cost samples
    ax = render.plot_scenario(scenario, high_path).axes[0]
    marks = _by_gid(ax, "violations")
    np.testing.assert_allclose(
        np.asarray(marks.get_offsets()), np.asarray(detail.samples)[mask, :2]
    )
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert f"{render.VIOLATION_LABEL}: {int(mask.sum())} of {mask.size}" in labels
    assert render.VIOLATION_LABEL == "violating sample (C1\u2013C4)"

    # clearance profile: crosses at (distance along the path, clearance) of the same samples
    ax = render.plot_clearance(scenario, high_path).axes[0]
    line = _by_gid(ax, "clearance")
    marks = _by_gid(ax, "violations")
    want = np.column_stack([np.asarray(line.get_xdata())[mask], detail.clearance[mask]])
    np.testing.assert_allclose(np.asarray(marks.get_offsets()), want)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any(label.startswith(render.VIOLATION_LABEL) for label in labels)
    title = ax.get_title()
    assert "infeasible" in title and "C4 threats" in title


def test_violation_marks_cover_collision_and_clearance(scenario, underground_path):
    detail, per = _expected_violations(scenario, underground_path)
    assert per[:, 0].any() and per[:, 1].any()  # under the ground, and too low beside it
    # every collision sample is a violating one, and more than those are marked
    assert np.all(per[:, 0] == (detail.clearance <= 0))
    ax = render.plot_clearance(scenario, underground_path).axes[0]
    offsets = np.asarray(_by_gid(ax, "violations").get_offsets())
    assert len(offsets) == int(per.any(axis=1).sum()) > int(per[:, 0].sum())
    np.testing.assert_allclose(offsets[:, 1], detail.clearance[per.any(axis=1)])
    assert "C1 collision" in ax.get_title() and "C2 clearance" in ax.get_title()


def test_feasible_path_has_no_marks():
    flat = ue.Terrain(np.zeros((41, 41)), cell_size=1.0)
    s = ue.Scenario(
        terrain=flat,
        source=(2.0, 2.0, 20.0),
        destination=(38.0, 38.0, 20.0),
        threats=[ue.Threat(centre=(5.0, 35.0, 0.0), radius=3.0, shape="cylinder")],
        d_min=5.0,
        d_max=40.0,
        n_samples=30,
        name="flat",
    )
    p = np.column_stack([np.linspace(2.0, 38.0, 5), np.linspace(2.0, 38.0, 5), np.full(5, 20.0)])
    _, per = _expected_violations(s, p)
    assert not per.any()
    v = render.violations(s, p)
    assert v.feasible and v.failed == () and v.summary == "feasible"
    plan = render.plot_scenario(s, p).axes[0]
    assert len(_by_gid(plan, "violations").get_offsets()) == 0
    labels = [t.get_text() for t in plan.get_legend().get_texts()]
    M = ue.CostModel(s).evaluate(p).constraint_samples
    assert M > 30  # the constraint samples, a cell apart along the curve
    assert f"{render.VIOLATION_LABEL}: 0 of {M}" in labels
    prof = render.plot_clearance(s, p).axes[0]
    assert len(_by_gid(prof, "violations").get_offsets()) == 0
    assert prof.get_title().endswith("\nfeasible")
    # without a path, or when asked not to, nothing is marked
    assert not [
        a for a in render.plot_scenario(s).axes[0].get_children() if a.get_gid() == "violations"
    ]
    off = render.plot_scenario(s, p, mark_violations=False).axes[0]
    assert not [a for a in off.get_children() if a.get_gid() == "violations"]


# --------------------------------------------------------------------------- atomic writes
def test_save_overwrites_atomically(scenario, tmp_path):
    target = tmp_path / "x.png"
    target.write_bytes(b"old")
    render.save_figure(render.plot_scenario(scenario), target)
    assert target.read_bytes()[:8] == PNG_MAGIC
    assert [p.name for p in tmp_path.iterdir()] == ["x.png"]


def test_failed_save_leaves_old_file_and_no_temp(scenario, tmp_path, monkeypatch):
    target = tmp_path / "x.png"
    target.write_bytes(b"old")
    fig = render.plot_scenario(scenario)

    def boom(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(fig, "savefig", boom)
    with pytest.raises(RuntimeError, match="disk full"):
        render.save_figure(fig, target)
    assert target.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["x.png"]


# --------------------------------------------------------------------------- validation
BAD_POINTS = {
    "1-D": np.zeros(3),
    "one point": np.zeros((1, 3)),
    "two columns": np.zeros((4, 2)),
    "NaN": np.array([[1.0, 1.0, 1.0], [np.nan, 2.0, 2.0]]),
    "inf": np.array([[1.0, 1.0, 1.0], [2.0, np.inf, 2.0]]),
    "text": [["a", "b", "c"], ["d", "e", "f"]],
}


@pytest.mark.parametrize("bad", list(BAD_POINTS.values()), ids=list(BAD_POINTS))
@pytest.mark.parametrize(
    "call",
    [
        lambda s, p, tmp: render.plot_scenario(s, p),
        lambda s, p, tmp: render.plot_clearance(s, p),
        lambda s, p, tmp: render.render_rgb(s, p),
        lambda s, p, tmp: render.scenario_overview(s, p, tmp / "o.png"),
    ],
    ids=["plot_scenario", "plot_clearance", "render_rgb", "scenario_overview"],
)
def test_invalid_control_points_raise(scenario, tmp_path, call, bad):
    with pytest.raises(ValueError, match="control_points"):
        call(scenario, bad, tmp_path)
    assert not any(tmp_path.iterdir())


def test_invalid_options_raise(scenario, high_path):
    with pytest.raises(ValueError, match="color_by"):
        render.plot_scenario(scenario, high_path, color_by="rainbow")
    with pytest.raises(ValueError, match="size"):
        render.render_rgb(scenario, high_path, size=(0, 10))
