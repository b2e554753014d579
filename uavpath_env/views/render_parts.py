"""The drawing pieces behind :mod:`uavpath_env.views.render`.

:mod:`uavpath_env.views.render` holds the public pictures (:func:`plot_scenario`,
:func:`plot_clearance`, ...); this module holds what they are drawn from, so
that each picture reads as a short list of steps:

- the shared style (colour map, clearance classes, threat and violation
  colours, the labels that reports quote);
- figure plumbing: input validation, an Agg figure outside pyplot, the axes
  to draw into;
- the plan-view artists: hillshaded terrain, threat zones, the path and its
  control polygon, violation marks, endpoints and observer, legend and
  colour bar;
- the clearance-profile artists: feasible band and ground line, the
  clearance line, collision / threat / violation marks, the axis limits.

World axes follow SPEC §1: ``x`` east, ``y`` north, ``z`` up, all in metres.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Literal

import numpy as np
from matplotlib import patheffects
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.cm import ScalarMappable
from matplotlib.collections import LineCollection, PathCollection
from matplotlib.colors import Colormap, LightSource, LinearSegmentedColormap, Normalize
from matplotlib.figure import Figure, SubFigure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch
from matplotlib.transforms import offset_copy

from uavpath_env.model.paths import curve

if TYPE_CHECKING:
    from uavpath_env.model.scenario import Scenario
    from uavpath_env.views.render import Violations

__all__ = [
    "CLEARANCE_CLASSES",
    "CONSTRAINT_NAMES",
    "MAX_PIXELS",
    "TERRAIN_CMAP",
    "THREAT_COLOUR",
    "VIOLATION_COLOUR",
    "VIOLATION_HALO",
    "VIOLATION_LABEL",
    "add_colorbar",
    "add_legend",
    "as_control_points",
    "axes_and_figure",
    "clearance_class",
    "distance_along",
    "draw_band",
    "draw_clearance_line",
    "draw_endpoints",
    "draw_path",
    "draw_profile_marks",
    "draw_terrain",
    "draw_threats",
    "draw_violations",
    "frame_profile",
    "inside_threats",
    "new_figure",
    "root_figure",
    "show_observer",
]

# --------------------------------------------------------------------------- style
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
#: Colour of the threat zones (plan view) and of the threat rings (profile).
THREAT_COLOUR = "#8e24aa"
#: The hard constraints of SPEC §4 (terms 1–4), as pictures and reports name them.
CONSTRAINT_NAMES: tuple[str, ...] = ("C1 collision", "C2 clearance", "C3 curvature", "C4 threats")
#: Legend label (before its count) of the marks on samples that violate C1–C4.
VIOLATION_LABEL = "violating sample (C1\u2013C4)"
#: Colour of the violation crosses, with a white halo (:data:`VIOLATION_HALO`).
VIOLATION_COLOUR = "#e41a1c"
VIOLATION_HALO: list[patheffects.AbstractPathEffect] = [
    patheffects.withStroke(linewidth=3.2, foreground="white")
]


# --------------------------------------------------------------------------- figures
def as_control_points(control_points: object) -> np.ndarray:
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


def new_figure(figsize: tuple[float, float], dpi: float = 100.0) -> Figure:
    """A standalone figure with an Agg canvas and constrained layout."""
    fig = Figure(figsize=figsize, dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def root_figure(fig: Figure | SubFigure) -> Figure:
    """The top-level Figure of ``fig`` (``fig`` itself unless it is a SubFigure)."""
    return fig if isinstance(fig, Figure) else fig.figure


def axes_and_figure(
    ax: Axes | None, figsize: tuple[float, float]
) -> tuple[Axes, Figure | SubFigure]:
    """``ax`` and its figure (a SubFigure if it is drawn in one), or a new figure's axes."""
    if ax is None:
        fig = new_figure(figsize)
        return fig.add_subplot(), fig
    return ax, ax.figure


# --------------------------------------------------------------------------- plan view
def clearance_class(d: np.ndarray, d_min: float, d_max: float) -> np.ndarray:
    """Index into :data:`CLEARANCE_CLASSES` for each clearance ``d`` (metres)."""
    cls = np.full(d.shape, 2, dtype=np.int64)
    cls[d > d_max] = 3
    cls[d < d_min] = 1
    cls[d <= 0.0] = 0
    return cls


def inside_threats(samples: np.ndarray, threats: Sequence) -> np.ndarray:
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


def show_observer(scenario: Scenario) -> bool:
    """Whether the plan view draws the observer: line of sight weighted, or not at the source."""
    weights = np.asarray(scenario.weights, dtype=np.float64)
    if weights.shape[0] > 5 and weights[5] > 0:
        return True
    if scenario.observer is None:
        return False
    return not np.allclose(scenario.observer_point, scenario.source)


#: Most terrain nodes a plan view draws along either side (bigger DEMs are decimated).
MAX_PIXELS = 500


def draw_terrain(ax: Axes, scenario: Scenario) -> ScalarMappable:
    """The hillshaded terrain, axes limits and labels; the colour bar's mappable (metres)."""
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


def draw_threats(ax: Axes, scenario: Scenario) -> list:
    """The threat zones (sphere: dashed footprint, cylinder: disc); one legend handle a kind."""
    handles: list = []
    seen: set[str] = set()
    for t in scenario.threats:
        cx, cy = float(t.centre[0]), float(t.centre[1])
        if t.shape == "cylinder":
            patch = Circle(
                (cx, cy),
                float(t.radius),
                facecolor=THREAT_COLOUR,
                edgecolor=THREAT_COLOUR,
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
                edgecolor=THREAT_COLOUR,
                linestyle="--",
                linewidth=1.8,
                zorder=2,
            )
            ax.plot(cx, cy, marker="x", color=THREAT_COLOUR, markersize=6, zorder=2)
            label = "threat (sphere, footprint)"
        ax.add_patch(patch)
        if label not in seen:
            seen.add(label)
            if t.shape == "cylinder":
                handles.append(
                    Patch(
                        facecolor=THREAT_COLOUR,
                        edgecolor=THREAT_COLOUR,
                        alpha=0.35,
                        label=label,
                    )
                )
            else:
                handles.append(
                    Patch(fill=False, edgecolor=THREAT_COLOUR, linestyle="--", label=label)
                )
    return handles


def draw_path(ax: Axes, scenario: Scenario, p: np.ndarray, color_by: str) -> list:
    """The B-spline (coloured by clearance class, or plain) and its control polygon; handles."""
    handles: list = []
    m = max(2, int(scenario.n_samples) * 4)
    c = np.asarray(curve(p, m), dtype=np.float64)
    xy = c[:, :2]
    segments = np.stack([xy[:-1], xy[1:]], axis=1)  # (m-1, 2, 2)
    outline = [patheffects.Stroke(linewidth=4.5, foreground="black"), patheffects.Normal()]
    if color_by == "clearance":
        d = c[:, 2] - np.asarray(scenario.terrain.height(c[:, 0], c[:, 1]), dtype=np.float64)
        cls = clearance_class(d, float(scenario.d_min), float(scenario.d_max))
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


def draw_violations(ax: Axes, v: Violations) -> PathCollection:
    """Red crosses on the violating cost samples (plan view); returns the artist."""
    xy = np.asarray(v.samples, dtype=np.float64)[v.mask, :2].reshape(-1, 2)
    marks = ax.scatter(
        xy[:, 0],
        xy[:, 1],
        s=34,
        marker="x",
        color=VIOLATION_COLOUR,
        linewidths=1.6,
        zorder=6,
        label=f"{VIOLATION_LABEL}: {int(v.mask.sum())} of {v.mask.size}",
    )
    marks.set_path_effects(VIOLATION_HALO)
    marks.set_gid("violations")
    return marks


def draw_endpoints(ax: Axes, scenario: Scenario) -> list:
    """Source, destination and (see :func:`show_observer`) the observer; their handles."""
    s = np.asarray(scenario.source, dtype=np.float64)
    t = np.asarray(scenario.destination, dtype=np.float64)
    handles = []
    if show_observer(scenario):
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


def add_colorbar(
    fig: Figure | SubFigure, ax: Axes, mappable: ScalarMappable, legend: object
) -> None:
    """The terrain-height colour bar: under the map for ``legend="right"``, else right of it."""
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


def add_legend(
    fig: Figure | SubFigure, ax: Axes, handles: list, legend: Literal[False, "below", "right"]
) -> None:
    """The plan view's legend below the map, right of it, or none (``legend=False``)."""
    if legend == "below":
        ax.legend(
            handles=handles,
            loc="upper center",
            # a fixed distance (points) below the axes, clear of the x label
            bbox_to_anchor=(0.5, 0.0),
            bbox_transform=offset_copy(ax.transAxes, fig=root_figure(fig), y=-36.0, units="points"),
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


# --------------------------------------------------------------------------- clearance profile
def distance_along(samples: np.ndarray) -> np.ndarray:
    """Cumulative chord length (metres) at each of the ``(m, 3)`` samples, 0 at the first."""
    step = np.linalg.norm(np.diff(samples, axis=0), axis=1)
    return np.concatenate(([0.0], np.cumsum(step)))


def draw_band(ax: Axes, d_min: float, d_max: float) -> None:
    """The feasible band ``[d_min, d_max]`` (gid ``"band"``) and the ground line ``d = 0``."""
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


def draw_clearance_line(ax: Axes, s: np.ndarray, d: np.ndarray) -> None:
    """The clearance ``d`` against the distance ``s`` along the path (gid ``"clearance"``)."""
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


def draw_profile_marks(
    ax: Axes, s: np.ndarray, d: np.ndarray, inside: np.ndarray, bad: np.ndarray
) -> None:
    """Collision discs, threat rings and violation crosses on the clearance profile.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    s, d : (m,) float ndarray
        Distance along the path and clearance of each sample, metres.
    inside : (m,) bool ndarray
        Samples inside a threat zone (:func:`inside_threats`).
    bad : (m,) bool ndarray
        Samples that violate C1–C4 (``Violations.mask``).
    """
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
    thr = ax.scatter(
        s[inside],
        d[inside],
        s=90,
        marker="o",
        facecolors="none",
        edgecolors=THREAT_COLOUR,
        linewidths=1.4,
        zorder=3,
        label=f"inside threat ({int(inside.sum())})",
    )
    thr.set_gid("in_threat")
    marks = ax.scatter(
        s[bad],
        d[bad],
        s=52,
        marker="x",
        color=VIOLATION_COLOUR,
        linewidths=1.8,
        zorder=5,
        label=f"{VIOLATION_LABEL}: {int(bad.sum())} of {bad.size}",
    )
    marks.set_path_effects(VIOLATION_HALO)
    marks.set_gid("violations")


def frame_profile(ax: Axes, s: np.ndarray, d: np.ndarray, d_max: float) -> None:
    """Axis limits (ground, band and every sample in view), labels and grid of the profile."""
    lo = min(0.0, float(d.min())) if d.size else 0.0
    hi = max(d_max, float(d.max())) if d.size else d_max
    pad = 0.08 * (hi - lo if hi > lo else 1.0)
    ax.set_ylim(lo - pad, hi + pad)
    ax.set_xlim(0.0, float(s[-1]) if s[-1] > 0 else 1.0)
    ax.set_xlabel("distance along path (m)")
    ax.set_ylabel("height above ground (m)")
    ax.grid(True, alpha=0.3)
