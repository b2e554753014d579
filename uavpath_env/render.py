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
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Literal

import numpy as np
from matplotlib import patheffects
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.cm import ScalarMappable
from matplotlib.collections import LineCollection
from matplotlib.colors import Colormap, LightSource, LinearSegmentedColormap, Normalize
from matplotlib.figure import Figure, SubFigure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch
from matplotlib.transforms import offset_copy

from .atomic import atomic_write
from .cost import CostDetail, CostModel
from .paths import curve

if TYPE_CHECKING:
    from .scenario import Scenario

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

#: Colour map of the terrain under the hillshade: muted map colours from green
#: lowlands over tan and brown to pale peaks, so the path colours stand out.
TERRAIN_CMAP: Colormap = LinearSegmentedColormap.from_list(
    "uavpath_terrain",
    ["#4f8a4b", "#9dbf78", "#dcd39a", "#b8925f", "#81603f", "#f0eeea"],
)
#: Clearance classes of a path sample: (label, colour).
CLEARANCE_CLASSES: tuple[tuple[str, str], ...] = (
    ("collision, d \u2264 0", "#e41a1c"),
    ("too low, d < d_min", "#ff9f1c"),
    ("in band", "#00e5ff"),
    ("too high, d > d_max", "#2b4bff"),
)
_THREAT_COLOUR = "#8e24aa"
#: The hard constraints of SPEC §4 (terms 1–4), as pictures and reports name them.
CONSTRAINT_NAMES: tuple[str, ...] = ("C1 collision", "C2 clearance", "C3 curvature", "C4 threats")
#: Legend label (before its count) of the marks on samples that violate C1–C4.
VIOLATION_LABEL = "violating sample (C1\u2013C4)"
_VIOLATION_COLOUR = "#e41a1c"
_VIOLATION_HALO: list[patheffects.AbstractPathEffect] = [
    patheffects.withStroke(linewidth=3.2, foreground="white")
]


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
    p = _as_control_points(control_points)
    return _violations_of(CostModel(scenario).evaluate_detailed(p))


def _violations_of(detail: CostDetail) -> Violations:
    per = np.asarray(detail.sample_terms, dtype=np.float64)[:, :4] > 0.0
    raw = np.asarray(detail.cost.raw, dtype=np.float64)[:4]
    failed = tuple(name for name, f in zip(CONSTRAINT_NAMES, raw) if f > 0.0)
    mask = np.asarray(per.any(axis=1))  # an array: per is 2-D
    return Violations(
        detail=detail, per_constraint=per, mask=mask, failed=failed, feasible=not failed
    )


# --------------------------------------------------------------------------- helpers
def _as_control_points(control_points: object) -> np.ndarray:
    """Validate and convert control points.

    Parameters
    ----------
    control_points : (n, 3) array_like of float
        World coordinates in metres, ``n >= 2``.

    Returns
    -------
    (n, 3) float64 ndarray

    Raises
    ------
    ValueError
        If the array is not a finite ``(n, 3)`` array with ``n >= 2``.
    """
    try:
        p = np.asarray(control_points, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"control_points must be a numeric (n, 3) array: {exc}") from None
    if p.ndim != 2 or p.shape[1] != 3 or p.shape[0] < 2:
        raise ValueError(f"control_points must be an (n, 3) array with n >= 2, got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError("control_points must be finite (found NaN or inf)")
    return np.ascontiguousarray(p)


def _new_figure(figsize: tuple[float, float], dpi: float = 100.0) -> Figure:
    """A standalone figure with an Agg canvas and constrained layout."""
    fig = Figure(figsize=figsize, dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _root(fig: Figure | SubFigure) -> Figure:
    """The top-level Figure of ``fig`` (``fig`` itself unless it is a SubFigure)."""
    return fig if isinstance(fig, Figure) else fig.figure


def _axes_and_figure(
    ax: Axes | None, figsize: tuple[float, float]
) -> tuple[Axes, Figure | SubFigure]:
    """``ax`` and its figure (a SubFigure if it is drawn in one), or a new figure's axes."""
    if ax is None:
        fig = _new_figure(figsize)
        return fig.add_subplot(), fig
    return ax, ax.figure


def _clearance_class(d: np.ndarray, d_min: float, d_max: float) -> np.ndarray:
    """Index into :data:`CLEARANCE_CLASSES` for each clearance ``d`` (metres)."""
    cls = np.full(d.shape, 2, dtype=np.int64)
    cls[d > d_max] = 3
    cls[d < d_min] = 1
    cls[d <= 0.0] = 0
    return cls


def _inside_threats(samples: np.ndarray, threats: Sequence) -> np.ndarray:
    """Boolean mask ``(m,)``: sample strictly inside at least one threat zone.

    A sphere uses the 3-D distance to its centre, a cylinder the horizontal
    distance to its axis (SPEC §4 f4).
    """
    inside = np.zeros(samples.shape[0], dtype=bool)
    for t in threats:
        c = np.asarray(t.centre, dtype=np.float64)
        if t.shape == "cylinder":
            dist = np.hypot(samples[:, 0] - c[0], samples[:, 1] - c[1])
        else:
            dist = np.linalg.norm(samples - c, axis=1)
        inside |= dist < t.radius
    return inside


def _show_observer(scenario: Scenario) -> bool:
    weights = np.asarray(scenario.weights, dtype=np.float64)
    if weights.shape[0] > 5 and weights[5] > 0:
        return True
    if scenario.observer is None:
        return False
    return not np.allclose(scenario.observer_point, scenario.source)


#: Most terrain nodes a plan view draws along either side (bigger DEMs are decimated).
MAX_PIXELS = 500


def _draw_terrain(ax: Axes, scenario: Scenario) -> ScalarMappable:
    terrain = scenario.terrain
    h = np.asarray(terrain.heights, dtype=np.float64)
    vmin, vmax = float(h.min()), float(h.max())
    # a big DEM is drawn every k-th node (a picture has fewer pixels than it has nodes)
    k = max(1, -(-max(h.shape) // MAX_PIXELS))
    h = h[::k, ::k]
    if vmax - vmin < 1e-9:  # flat ground: give the colour map a non-empty range
        vmin, vmax = vmin - 1.0, vmax + 1.0
    norm = Normalize(vmin=vmin, vmax=vmax)
    cell = float(terrain.cell_size)
    # heights[j, i] sits at y = j * cell: row 0 is the *south* edge, so the rows
    # run northwards and LightSource's implicit "row 0 is the top" is undone by
    # passing a negative dy.  Light from the north-west, as on a map.
    ls = LightSource(azdeg=315.0, altdeg=45.0)
    rgb = ls.shade(
        h,
        cmap=TERRAIN_CMAP,
        norm=norm,
        blend_mode="soft",
        vert_exag=1.0,
        dx=cell * k,
        dy=-cell * k,
    )
    extent = (0.0, float(terrain.x_max), 0.0, float(terrain.y_max))
    half = 0.5 * cell  # node-centred pixels
    top_x = (h.shape[1] - 1) * k * cell  # the last node drawn
    top_y = (h.shape[0] - 1) * k * cell
    ax.imshow(
        rgb,
        origin="lower",
        extent=(-0.5 * k * cell, top_x + 0.5 * k * cell, -0.5 * k * cell, top_y + 0.5 * k * cell),
        interpolation="nearest",
        zorder=0,
    )
    ax.set_xlim(extent[0] - half, extent[1] + half)
    ax.set_ylim(extent[2] - half, extent[3] + half)
    ax.set_aspect("equal")
    ax.set_xlabel("x, east (m)")
    ax.set_ylabel("y, north (m)")
    return ScalarMappable(norm=norm, cmap=TERRAIN_CMAP)


def _draw_threats(ax: Axes, scenario: Scenario) -> list:
    handles: list = []
    seen: set[str] = set()
    for t in scenario.threats:
        cx, cy = float(t.centre[0]), float(t.centre[1])
        if t.shape == "cylinder":
            patch = Circle(
                (cx, cy),
                float(t.radius),
                facecolor=_THREAT_COLOUR,
                edgecolor=_THREAT_COLOUR,
                alpha=0.35,
                linewidth=1.5,
                zorder=2,
            )
            label = "no-fly zone (cylinder)"
        else:
            patch = Circle(
                (cx, cy),
                float(t.radius),
                fill=False,
                edgecolor=_THREAT_COLOUR,
                linestyle="--",
                linewidth=1.8,
                zorder=2,
            )
            ax.plot(cx, cy, marker="x", color=_THREAT_COLOUR, markersize=6, zorder=2)
            label = "threat (sphere, footprint)"
        ax.add_patch(patch)
        if label not in seen:
            seen.add(label)
            if t.shape == "cylinder":
                handles.append(
                    Patch(
                        facecolor=_THREAT_COLOUR,
                        edgecolor=_THREAT_COLOUR,
                        alpha=0.35,
                        label=label,
                    )
                )
            else:
                handles.append(
                    Patch(fill=False, edgecolor=_THREAT_COLOUR, linestyle="--", label=label)
                )
    return handles


def _draw_path(ax: Axes, scenario: Scenario, p: np.ndarray, color_by: str) -> list:
    handles: list = []
    m = max(2, int(scenario.n_samples) * 4)
    c = np.asarray(curve(p, m), dtype=np.float64)
    xy = c[:, :2]
    segments = np.stack([xy[:-1], xy[1:]], axis=1)  # (m-1, 2, 2)
    outline = [patheffects.Stroke(linewidth=4.5, foreground="black"), patheffects.Normal()]
    if color_by == "clearance":
        d = c[:, 2] - np.asarray(scenario.terrain.height(c[:, 0], c[:, 1]), dtype=np.float64)
        cls = _clearance_class(d, float(scenario.d_min), float(scenario.d_max))
        seg_cls = np.minimum(cls[:-1], cls[1:])  # the worse end of each piece
        colours = [CLEARANCE_CLASSES[k][1] for k in seg_cls]
        lc = LineCollection(
            segments,  # type: ignore[arg-type]  # an (N, 2, 2) array is a sequence of lines
            colors=colours,
            linewidths=2.5,
            zorder=4,
            capstyle="round",
        )
        lc.set_path_effects(outline)
        lc.set_gid("path")
        ax.add_collection(lc)
        for k in np.unique(seg_cls):
            label, colour = CLEARANCE_CLASSES[int(k)]
            handles.append(Line2D([], [], color=colour, linewidth=2.5, label=f"path: {label}"))
    elif color_by == "none":
        (line,) = ax.plot(
            xy[:, 0],
            xy[:, 1],
            color="white",
            linewidth=2.5,
            zorder=4,
            label="path (B-spline)",
            path_effects=outline,
            gid="path",
        )
        handles.append(line)
    else:
        raise ValueError(f"color_by must be 'clearance' or 'none', got {color_by!r}")
    (poly,) = ax.plot(
        p[:, 0],
        p[:, 1],
        linestyle="--",
        linewidth=0.8,
        color="0.15",
        marker="o",
        markersize=4.5,
        markerfacecolor="white",
        markeredgecolor="black",
        zorder=5,
        label=f"control points (n = {p.shape[0]})",
        gid="control_polygon",
    )
    handles.append(poly)
    return handles


def _draw_violations(ax: Axes, v: Violations):
    """Red crosses on the violating cost samples (plan view); returns the artist."""
    xy = np.asarray(v.samples, dtype=np.float64)[v.mask, :2].reshape(-1, 2)
    marks = ax.scatter(
        xy[:, 0],
        xy[:, 1],
        s=34,
        marker="x",
        color=_VIOLATION_COLOUR,
        linewidths=1.6,
        zorder=6,
        label=f"{VIOLATION_LABEL}: {int(v.mask.sum())} of {v.mask.size}",
    )
    marks.set_path_effects(_VIOLATION_HALO)
    marks.set_gid("violations")
    return marks


def _draw_endpoints(ax: Axes, scenario: Scenario) -> list:
    s = np.asarray(scenario.source, dtype=np.float64)
    t = np.asarray(scenario.destination, dtype=np.float64)
    handles = []
    if _show_observer(scenario):
        o = np.asarray(scenario.observer_point, dtype=np.float64)
        # an "eye": a ring (pupil dot below) that stays visible around the source
        (obs,) = ax.plot(
            o[0],
            o[1],
            linestyle="none",
            marker="o",
            markersize=15,
            markerfacecolor="none",
            markeredgecolor="#111111",
            markeredgewidth=1.8,
            zorder=6,
            label="observer (line of sight)",
            gid="observer",
        )
        ax.plot(o[0], o[1], linestyle="none", marker="o", markersize=4, color="#111111", zorder=6)
        handles.append(obs)
    (src,) = ax.plot(
        s[0],
        s[1],
        linestyle="none",
        marker="^",
        markersize=11,
        markerfacecolor="#2ca02c",
        markeredgecolor="black",
        zorder=7,
        label="source",
    )
    (dst,) = ax.plot(
        t[0],
        t[1],
        linestyle="none",
        marker="*",
        markersize=16,
        markerfacecolor="#d62728",
        markeredgecolor="black",
        zorder=7,
        label="destination",
    )
    return [src, dst, *handles]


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
    control polygon.  With ``mark_violations`` the ``scenario.n_samples``
    cost samples that violate a hard constraint (C1–C4, see
    :func:`violations`) get red crosses (gid ``"violations"``, legend
    ``"violating sample (C1–C4): k of m"``).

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
    p = None if control_points is None else _as_control_points(control_points)
    if color_by not in ("clearance", "none"):
        raise ValueError(f"color_by must be 'clearance' or 'none', got {color_by!r}")
    if legend is True:
        legend = "below"
    if legend not in (False, "below", "right"):
        raise ValueError(f"legend must be a bool, 'below' or 'right', got {legend!r}")
    ax, fig = _axes_and_figure(ax, (7.0, 6.0))
    mappable = _draw_terrain(ax, scenario)
    handles = _draw_threats(ax, scenario)
    if p is not None:
        marks = [_draw_violations(ax, violations(scenario, p))] if mark_violations else []
        handles = _draw_path(ax, scenario, p, color_by) + marks + handles
    handles = _draw_endpoints(ax, scenario) + handles
    ax.set_title(scenario.name if title is None else title)
    if colorbar:
        if legend == "right":
            fig.colorbar(
                mappable,
                ax=ax,
                label="terrain height (m)",
                location="bottom",
                shrink=0.8,
                pad=0.02,
                aspect=30,
            )
        else:
            fig.colorbar(mappable, ax=ax, label="terrain height (m)", shrink=0.85, pad=0.02)
    if legend == "below":
        ax.legend(
            handles=handles,
            loc="upper center",
            # a fixed distance (points) below the axes, clear of the x label
            bbox_to_anchor=(0.5, 0.0),
            bbox_transform=offset_copy(ax.transAxes, fig=_root(fig), y=-36.0, units="points"),
            ncol=2,
            fontsize="small",
            framealpha=0.9,
        )
    elif legend == "right":
        ax.legend(
            handles=handles,
            loc="upper left",
            bbox_to_anchor=(1.03, 1.0),
            borderaxespad=0.0,
            fontsize="x-small",
            framealpha=0.9,
        )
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
    ``scenario.n_samples`` cost samples (SPEC §3) against the distance along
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
    p = _as_control_points(control_points)
    viol = violations(scenario, p)
    detail = viol.detail
    samples = np.asarray(detail.samples, dtype=np.float64)
    d = np.asarray(detail.clearance, dtype=np.float64)
    step = np.linalg.norm(np.diff(samples, axis=0), axis=1)
    s = np.concatenate(([0.0], np.cumsum(step)))
    d_min, d_max = float(scenario.d_min), float(scenario.d_max)

    ax, fig = _axes_and_figure(ax, (8.0, 4.0))
    band = ax.axhspan(
        d_min,
        d_max,
        color="#2ca02c",
        alpha=0.18,
        zorder=0,
        label=f"feasible band [{d_min:g}, {d_max:g}] m",
    )
    band.set_gid("band")
    ax.axhline(0.0, color="#5a3e1b", linewidth=1.5, zorder=1, label="ground (d = 0)")
    (line,) = ax.plot(
        s,
        d,
        color="#1f77b4",
        linewidth=1.8,
        marker=".",
        markersize=4,
        zorder=2,
        label="clearance z \u2212 h",
    )
    line.set_gid("clearance")

    hit = d <= 0.0
    coll = ax.scatter(
        s[hit],
        d[hit],
        s=90,
        facecolors="#fcbba1",
        edgecolors="#d62728",
        linewidths=1.0,
        zorder=4,
        label=f"collision, d \u2264 0 ({int(hit.sum())})",
    )
    coll.set_gid("collisions")
    inside = _inside_threats(samples, scenario.threats)
    thr = ax.scatter(
        s[inside],
        d[inside],
        s=90,
        marker="o",
        facecolors="none",
        edgecolors=_THREAT_COLOUR,
        linewidths=1.4,
        zorder=3,
        label=f"inside threat ({int(inside.sum())})",
    )
    thr.set_gid("in_threat")
    bad = viol.mask
    marks = ax.scatter(
        s[bad],
        d[bad],
        s=52,
        marker="x",
        color=_VIOLATION_COLOUR,
        linewidths=1.8,
        zorder=5,
        label=f"{VIOLATION_LABEL}: {int(bad.sum())} of {bad.size}",
    )
    marks.set_path_effects(_VIOLATION_HALO)
    marks.set_gid("violations")

    lo = min(0.0, float(d.min())) if d.size else 0.0
    hi = max(d_max, float(d.max())) if d.size else d_max
    pad = 0.08 * (hi - lo if hi > lo else 1.0)
    ax.set_ylim(lo - pad, hi + pad)
    ax.set_xlim(0.0, float(s[-1]) if s[-1] > 0 else 1.0)
    ax.set_xlabel("distance along path (m)")
    ax.set_ylabel("height above ground (m)")
    ax.grid(True, alpha=0.3)
    cost = detail.cost
    if title is None:
        title = (
            f"{scenario.name}: clearance at m = {d.size} samples \u2014 total cost "
            f"{float(cost.total):.4f}\n{viol.summary}"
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
    fig = _new_figure(((width + 0.5) / dpi, (height + 0.5) / dpi), dpi=dpi)
    small = min(width, height) < 300
    if legend is None:
        legend = False if small else ("right" if width >= 1.2 * height else "below")
    ax = fig.add_subplot()
    plot_scenario(scenario, control_points, ax=ax, legend=legend, colorbar=not small)
    canvas = fig.canvas
    assert isinstance(canvas, FigureCanvasAgg)  # _new_figure attached one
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
    p = _as_control_points(control_points)
    fig = _new_figure((15.0, 6.5), dpi=dpi)
    ax_plan, ax_prof = fig.subplots(1, 2, width_ratios=(1.0, 1.15))
    plot_scenario(scenario, p, ax=ax_plan)
    plot_clearance(scenario, p, ax=ax_prof)
    # constrained layout settles the legend under an equal-aspect map over
    # successive draws; one extra draw keeps it inside the picture
    fig.canvas.draw()
    return save_figure(fig, path)
