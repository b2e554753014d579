"""Pictures of scenarios and paths (matplotlib, Agg, no pyplot).

Every function here builds its own :class:`matplotlib.figure.Figure` with an
Agg canvas (or draws into an ``ax`` the caller passes), so nothing touches
pyplot's global state or the user's chosen backend.

World axes follow SPEC §1: ``x`` east, ``y`` north, ``z`` up, all in metres
(world units); plan views are drawn with the origin at the lower left.

Functions
---------
plot_scenario
    Hillshaded terrain in plan view with threats, endpoints, observer and
    (optionally) a path and its control polygon.
plot_clearance
    Height above ground along a path against the feasible band.
violations
    Which cost samples of a path violate which hard constraint (C1–C4), for
    the red crosses both pictures draw and for their titles.
scenario_overview
    Both pictures side by side in one PNG.
render_rgb
    The plan view as an ``(H, W, 3) uint8`` array, for Gymnasium's
    ``render_mode="rgb_array"``.
save_figure
    Atomic PNG write.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Literal

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure, SubFigure

from uavpath_env.model.atomic import atomic_write
from uavpath_env.model.cost import CostDetail, CostModel
from uavpath_env.views.render_parts import CLEARANCE_CLASSES as CLEARANCE_CLASSES
from uavpath_env.views.render_parts import (
    CONSTRAINT_NAMES,
    VIOLATION_LABEL,
    add_colorbar,
    add_legend,
    as_control_points,
    axes_and_figure,
    distance_along,
    draw_band,
    draw_clearance_line,
    draw_endpoints,
    draw_path,
    draw_profile_marks,
    draw_terrain,
    draw_threats,
    draw_violations,
    frame_profile,
    inside_threats,
    new_figure,
)
from uavpath_env.views.render_parts import MAX_PIXELS as MAX_PIXELS
from uavpath_env.views.render_parts import TERRAIN_CMAP as TERRAIN_CMAP

if TYPE_CHECKING:
    from uavpath_env.model.scenario import Scenario

__all__ = [
    "CONSTRAINT_NAMES",
    "VIOLATION_LABEL",
    "Violations",
    "plot_scenario",
    "plot_clearance",
    "render_rgb",
    "save_figure",
    "scenario_overview",
    "violations",
]

# The style constants (TERRAIN_CMAP, CLEARANCE_CLASSES, CONSTRAINT_NAMES, VIOLATION_LABEL,
# MAX_PIXELS) and the drawing pieces live in render_parts; they are imported here so the
# names stay where they were.


@dataclass(frozen=True)
class Violations:
    """Where a path breaks the hard constraints C1–C4 (SPEC §4).

    Attributes
    ----------
    detail : CostDetail
        :meth:`CostModel.evaluate_detailed` of the path.
    per_constraint : (m, 4) bool ndarray
        ``detail.sample_terms[:, :4] > 0``: sample ``i`` violates C1 collision,
        C2 clearance (3 x 3 neighbourhood or ``d_max``), C3 curvature or C4
        threats.
    mask : (m,) bool ndarray
        ``per_constraint.any(axis=1)``: the samples the pictures mark.
    failed : tuple of str
        The :data:`CONSTRAINT_NAMES` whose raw term ``f1..f4`` is positive.
    feasible : bool
        ``f1 = f2 = f3 = f4 = 0`` (no name in ``failed``).
    """

    detail: CostDetail
    per_constraint: np.ndarray
    mask: np.ndarray
    failed: tuple[str, ...]
    feasible: bool

    @property
    def samples(self) -> np.ndarray:
        """(m, 3) cost samples of the path, metres."""
        return self.detail.samples

    @property
    def summary(self) -> str:
        """``"feasible"`` or ``"infeasible: C2 clearance, C4 threats"``."""
        return "feasible" if self.feasible else "infeasible: " + ", ".join(self.failed)


def violations(scenario: Scenario, control_points: object) -> Violations:
    """The samples of a path that violate C1–C4, and which constraints fail.

    Parameters
    ----------
    scenario : Scenario
    control_points : (n, 3) array_like of float
        Path control points in metres, ``n >= 2``.

    Returns
    -------
    Violations

    Raises
    ------
    ValueError
        If ``control_points`` is not a finite ``(n, 3)`` array with ``n >= 2``.
    """
    p = as_control_points(control_points)
    return _violations_of(CostModel(scenario).evaluate_detailed(p))


def _violations_of(detail: CostDetail) -> Violations:
    per = np.asarray(detail.sample_terms, dtype=np.float64)[:, :4] > 0.0
    raw = np.asarray(detail.cost.raw, dtype=np.float64)[:4]
    failed = tuple(name for name, f in zip(CONSTRAINT_NAMES, raw) if f > 0.0)
    mask = np.asarray(per.any(axis=1))  # an array: per is 2-D
    return Violations(
        detail=detail, per_constraint=per, mask=mask, failed=failed, feasible=not failed
    )


# --------------------------------------------------------------------------- public API
def plot_scenario(
    scenario: Scenario,
    control_points: np.ndarray | None = None,
    *,
    ax: Axes | None = None,
    title: str | None = None,
    color_by: Literal["clearance", "none"] = "clearance",
    legend: bool | Literal["below", "right"] = True,
    colorbar: bool = True,
    mark_violations: bool = True,
) -> Figure | SubFigure:
    """Plan view of a scenario, optionally with a path.

    Draws the hillshaded terrain (``x`` east, ``y`` north, extent in metres,
    origin at the lower left), the threat zones (sphere: dashed circle of its
    radius around the centre, i.e. its footprint; cylinder: filled translucent
    disc), the source (green triangle), the destination (red star), the
    line-of-sight observer (drawn when it differs from the source or when
    ``weights[5] > 0``), and, when ``control_points`` is given, the B-spline
    curve sampled at ``4 * scenario.n_samples`` points together with its
    control polygon.  With ``mark_violations`` the cost's constraint samples
    (SPEC §4: the ``M`` points where C1, C2, C4 are tested, which contain the
    ``n_samples`` model samples where C3 is) that violate a hard constraint
    (C1–C4, see :func:`violations`) get red crosses (gid ``"violations"``,
    legend ``"violating sample (C1–C4): k of M"``).

    Parameters
    ----------
    scenario : Scenario
        The planning problem.
    control_points : (n, 3) array_like of float, optional
        Path control points in metres, ``n >= 2``.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into; a new figure (Agg canvas, 7 x 6 in) is made when
        omitted.
    title : str, optional
        Axes title; defaults to the scenario's name.
    color_by : {"clearance", "none"}
        ``"clearance"`` colours each piece of the curve by its vertical
        clearance ``d = z - h(x, y)``: collision (``d <= 0``), too low,
        within ``[d_min, d_max]``, too high.  ``"none"`` draws it plain.
    legend : bool or {"below", "right"}
        Whether and where to add the legend: ``True`` or ``"below"`` puts it
        under the map (colour bar on the right); ``"right"`` puts it right of
        the map (colour bar under it), which suits landscape pictures.
    colorbar : bool
        Whether to add the terrain-height colour bar (metres).
    mark_violations : bool
        Whether to mark the path's violating cost samples (one cost
        evaluation); ignored without ``control_points``.

    Returns
    -------
    matplotlib.figure.Figure or matplotlib.figure.SubFigure
        The figure holding ``ax`` (a SubFigure when ``ax`` is drawn in one).

    Raises
    ------
    ValueError
        If ``control_points`` is not a finite ``(n, 3)`` array with ``n >= 2``,
        or ``color_by`` or ``legend`` is unknown.
    """
    p = None if control_points is None else as_control_points(control_points)
    if color_by not in ("clearance", "none"):
        raise ValueError(f"color_by must be 'clearance' or 'none', got {color_by!r}")
    if legend is True:
        legend = "below"
    if legend not in (False, "below", "right"):
        raise ValueError(f"legend must be a bool, 'below' or 'right', got {legend!r}")
    ax, fig = axes_and_figure(ax, (7.0, 6.0))
    mappable = draw_terrain(ax, scenario)
    handles = draw_threats(ax, scenario)
    if p is not None:
        marks = [draw_violations(ax, violations(scenario, p))] if mark_violations else []
        handles = draw_path(ax, scenario, p, color_by) + marks + handles
    handles = draw_endpoints(ax, scenario) + handles
    ax.set_title(scenario.name if title is None else title)
    if colorbar:
        add_colorbar(fig, ax, mappable, legend)
    add_legend(fig, ax, handles, legend)
    return fig


def plot_clearance(
    scenario: Scenario,
    control_points: np.ndarray,
    *,
    ax: Axes | None = None,
    title: str | None = None,
) -> Figure | SubFigure:
    """Height above ground along a path.

    Plots the clearance ``d_i = z_i - h(x_i, y_i)`` (metres) of the
    cost's ``M`` constraint samples (SPEC §4) against the distance along
    the sampled curve (metres, cumulative chord length), over the shaded
    feasible band ``[d_min, d_max]`` and the ground line ``d = 0``.  Samples
    with ``d <= 0`` (collisions, term f1) are marked with pale red discs, samples
    inside a threat zone (term f4) with purple rings, and every sample that
    violates a hard constraint C1–C4 (:func:`violations`: collision, the
    3 x 3 clearance test or ``d_max``, curvature, threat) with a red cross.
    The default title carries the total cost, feasible or infeasible, and
    which constraints fail.

    Parameters
    ----------
    scenario : Scenario
        The planning problem.
    control_points : (n, 3) array_like of float
        Path control points in metres, ``n >= 2``.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into; a new figure (8 x 4 in) is made when omitted.
    title : str, optional
        Axes title; defaults to one with the cost.

    Returns
    -------
    matplotlib.figure.Figure or matplotlib.figure.SubFigure
        The figure holding ``ax`` (a SubFigure when ``ax`` is drawn in one).

    Raises
    ------
    ValueError
        If ``control_points`` is not a finite ``(n, 3)`` array with ``n >= 2``.

    Notes
    -----
    The artists carry gids for tests and tooling: ``"clearance"`` (the line),
    ``"collisions"``, ``"in_threat"`` and ``"violations"`` (the scatter
    marks), ``"band"``.
    """
    p = as_control_points(control_points)
    viol = violations(scenario, p)
    detail = viol.detail
    samples = np.asarray(detail.samples, dtype=np.float64)
    d = np.asarray(detail.clearance, dtype=np.float64)
    s = distance_along(samples)
    d_min, d_max = float(scenario.d_min), float(scenario.d_max)

    ax, fig = axes_and_figure(ax, (8.0, 4.0))
    draw_band(ax, d_min, d_max)
    draw_clearance_line(ax, s, d)
    draw_profile_marks(ax, s, d, inside_threats(samples, scenario.threats), viol.mask)
    frame_profile(ax, s, d, d_max)
    if title is None:
        title = (
            f"{scenario.name}: clearance at m = {d.size} samples \u2014 total cost "
            f"{float(detail.cost.total):.4f}\n{viol.summary}"
        )
    ax.set_title(title, fontsize="medium")
    ax.legend(loc="best", fontsize="small", framealpha=0.9)
    return fig


def save_figure(fig: Figure, path: str | os.PathLike, *, dpi: float | None = None) -> Path:
    """Write a figure to ``path`` atomically.

    The picture is first written to a temporary file in the same directory
    and then moved over ``path`` with :func:`os.replace`, so a reader never
    sees a half-written file and a failed write leaves no debris.  Missing
    parent directories are created.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : str or os.PathLike
        Target file; the format follows its suffix (PNG when there is none).
    dpi : float, optional
        Resolution; the figure's own when omitted.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    fmt = Path(path).suffix[1:].lower() or "png"
    return atomic_write(
        path, lambda fh: fig.savefig(fh, format=fmt, dpi=dpi if dpi is not None else "figure")
    )


def render_rgb(
    scenario: Scenario,
    control_points: np.ndarray | None,
    *,
    size: tuple[int, int] = (640, 480),
    dpi: float = 100.0,
    legend: bool | Literal["below", "right"] | None = None,
) -> np.ndarray:
    """Render the plan view to an RGB array.

    Parameters
    ----------
    scenario : Scenario
    control_points : (n, 3) array_like of float or None
        Path control points in metres, or ``None`` for the bare scenario.
    size : (int, int)
        ``(width, height)`` in pixels.
    dpi : float
        Resolution used for fonts and line widths.
    legend : bool or {"below", "right"}, optional
        As in :func:`plot_scenario`.  By default the legend goes right of the
        map in landscape pictures, below it otherwise, and pictures smaller
        than 300 pixels either way get neither legend nor colour bar.

    Returns
    -------
    (height, width, 3) uint8 ndarray
        Suitable for Gymnasium's ``render_mode="rgb_array"``.

    Raises
    ------
    ValueError
        For a bad ``size`` or bad ``control_points``.
    """
    width, height = (int(v) for v in size)
    if width < 16 or height < 16:
        raise ValueError(f"size must be (width, height) of at least 16 pixels, got {size!r}")
    # +0.5 px so that the renderer's int() truncation lands on the exact size
    fig = new_figure(((width + 0.5) / dpi, (height + 0.5) / dpi), dpi=dpi)
    small = min(width, height) < 300
    if legend is None:
        legend = False if small else ("right" if width >= 1.2 * height else "below")
    ax = fig.add_subplot()
    plot_scenario(scenario, control_points, ax=ax, legend=legend, colorbar=not small)
    canvas = fig.canvas
    assert isinstance(canvas, FigureCanvasAgg)  # new_figure attached one
    canvas.draw()
    rgba = np.asarray(canvas.buffer_rgba())
    return np.ascontiguousarray(rgba[:height, :width, :3], dtype=np.uint8)


def scenario_overview(
    scenario: Scenario,
    control_points: np.ndarray,
    path: str | os.PathLike,
    *,
    dpi: float = 110.0,
) -> Path:
    """Plan view and clearance profile side by side, saved as one picture.

    Parameters
    ----------
    scenario : Scenario
    control_points : (n, 3) array_like of float
        Path control points in metres, ``n >= 2``.
    path : str or os.PathLike
        Output file (PNG), written atomically with :func:`save_figure`.
    dpi : float
        Output resolution.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    p = as_control_points(control_points)
    fig = new_figure((15.0, 6.5), dpi=dpi)
    ax_plan, ax_prof = fig.subplots(1, 2, width_ratios=(1.0, 1.15))
    plot_scenario(scenario, p, ax=ax_plan)
    plot_clearance(scenario, p, ax=ax_prof)
    # constrained layout settles the legend under an equal-aspect map over
    # successive draws; one extra draw keeps it inside the picture
    fig.canvas.draw()
    return save_figure(fig, path)
