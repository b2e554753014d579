"""An interactive 3-D view of a scenario and its paths: a self-contained plotly page.

:func:`figure` builds the plotly figure: the terrain surface (decimated to at
most ``max_cells`` grid nodes for big DEMs), each path's curve samples
coloured by clearance with the samples that violate a constraint (C1–C4)
marked by red crosses (plotly's ``"cross"``: its 3-D ``"x"`` is an emoji glyph
that many systems lack and draw as a box), its control points, the threats (spheres as closed
surfaces, cylinders as vertical walls from the lowest ground to above the
highest ground), and the source, destination and observer.  :func:`view_html`
writes it as one HTML page that opens offline: plotly.js inline
(``include_plotlyjs=True``, about 4.7 MB), or written once as
``plotly.min.js`` beside the pages (``include_plotlyjs="directory"``, for a
folder of several views).

Trace names (the tests and a report rely on them): ``"terrain"``,
``"threat k (sphere|cylinder)"``, ``"<path>: path"``, ``"<path>: violations"``
(always present, empty for a path that violates nothing),
``"<path>: control points"``, ``"source"``, ``"destination"``,
``"observer"``.  When the page has drawn, it sets
``window.uavpathViewReady`` to ``performance.now()`` (milliseconds since
the page started loading).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from uavpath_env.model.atomic import atomic_write_text
from uavpath_env.model.cost import CostDetail, CostModel
from uavpath_env.model.paths import as_control_points
from uavpath_env.model.scenario import Scenario
from uavpath_env.model.validation import check_int

__all__ = ["DEFAULT_MAX_CELLS", "PLOTLY_JS_NAME", "decimate", "figure", "view_html"]

#: Most terrain grid nodes drawn; bigger DEMs are subsampled evenly (edges kept).
DEFAULT_MAX_CELLS = 160_000

#: The file ``include_plotlyjs="directory"`` refers to, beside the page.
PLOTLY_JS_NAME = "plotly.min.js"

_CONSTRAINTS = ("C1 collision", "C2 clearance", "C3 curvature", "C4 threat")
_PATH_COLOURS = ("#1f3a93", "#8e44ad", "#d35400", "#16a085", "#2c3e50", "#c0392b")
#: Terrain colours: olive lowlands, tan, brown heights, pale peaks (no red, green or
#: blue that the clearance scale uses).
_TERRAIN_SCALE = [
    [0.0, "rgb(92,110,78)"],
    [0.3, "rgb(158,164,112)"],
    [0.6, "rgb(204,186,142)"],
    [0.85, "rgb(158,122,88)"],
    [1.0, "rgb(238,234,226)"],
]
_READY_JS = (
    "requestAnimationFrame(function(){requestAnimationFrame(function(){"
    "window.uavpathViewReady = performance.now();});});"
)


def _plotly() -> Any:
    try:
        import plotly.graph_objects as go
    except ImportError as exc:  # plotly is a core dependency; say so if it is gone
        raise ImportError("the 3-D view needs plotly: pip install plotly") from exc
    return go


def decimate(n: int, limit: int) -> np.ndarray:
    """At most ``limit`` evenly spread indices of ``range(n)``, first and last kept."""
    if n <= limit:
        return np.arange(n)
    return np.unique(np.round(np.linspace(0, n - 1, max(2, limit))).astype(np.int64))


def _grid_indices(ny: int, nx: int, max_cells: int) -> tuple[np.ndarray, np.ndarray]:
    if ny * nx <= max_cells:
        return np.arange(ny), np.arange(nx)
    f = np.sqrt(max_cells / (ny * nx))
    return decimate(ny, max(2, int(ny * f))), decimate(nx, max(2, int(nx * f)))


def _as_paths(paths: Mapping[str, ArrayLike] | ArrayLike | None) -> dict[str, np.ndarray]:
    if paths is None:
        return {}
    if isinstance(paths, Mapping):
        out = {}
        for k, v in paths.items():
            if not isinstance(k, str) or not k:
                raise ValueError(f"paths: names must be non-empty strings, got {k!r}")
            out[k] = as_control_points(v, f"paths[{k!r}]")
        return out
    return {"path": as_control_points(paths, "paths")}


def _clearance_scale(d_min: float, d_max: float) -> tuple[list[list[Any]], float]:
    """Red below the band, amber at its floor, green inside, blue above; ``(scale, cmax)``."""
    cmax = 1.5 * d_max
    a, b = d_min / cmax, d_max / cmax
    return (
        [
            [0.0, "rgb(215,25,28)"],
            [max(a - 1e-6, 0.0), "rgb(253,174,97)"],
            [a, "rgb(102,189,99)"],
            [b, "rgb(26,152,80)"],
            [min(b + 1e-6, 1.0), "rgb(116,169,207)"],
            [1.0, "rgb(5,112,176)"],
        ],
        cmax,
    )


def _sphere(
    c: tuple[float, float, float], r: float, nu: int = 24, nv: int = 14
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    u = np.linspace(0.0, 2.0 * np.pi, nu)
    v = np.linspace(0.0, np.pi, nv)
    return (
        c[0] + r * np.outer(np.sin(v), np.cos(u)),
        c[1] + r * np.outer(np.sin(v), np.sin(u)),
        c[2] + r * np.outer(np.cos(v), np.ones_like(u)),
    )


def _cylinder(
    c: tuple[float, float, float], r: float, z0: float, z1: float, nu: int = 40
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    u = np.linspace(0.0, 2.0 * np.pi, nu)
    zz = np.array([z0, z1])
    return (
        np.tile(c[0] + r * np.cos(u), (2, 1)),
        np.tile(c[1] + r * np.sin(u), (2, 1)),
        np.repeat(zz[:, None], nu, axis=1),
    )


def _hover(S: np.ndarray, clearance: np.ndarray, mask: np.ndarray) -> list[str]:
    out = []
    for i in range(S.shape[0]):
        bad = [_CONSTRAINTS[q] for q in range(4) if mask[i, q]]
        out.append(
            f"sample {i}<br>x {S[i, 0]:.1f}, y {S[i, 1]:.1f}, z {S[i, 2]:.1f} m"
            f"<br>clearance {clearance[i]:.1f} m"
            + (f"<br>violates {', '.join(bad)}" if bad else "")
        )
    return out


def _terrain_trace(go: Any, t: Any, jj: np.ndarray, ii: np.ndarray) -> Any:
    """The terrain surface, drawn at rows ``jj`` and columns ``ii`` of the grid."""
    z = np.round(t.heights[np.ix_(jj, ii)], 1).astype(np.float32)
    return go.Surface(
        name="terrain",
        x=(ii * t.cell_size).astype(np.float32),
        y=(jj * t.cell_size).astype(np.float32),
        z=z,
        colorscale=_TERRAIN_SCALE,
        showscale=False,
        showlegend=True,
        opacity=1.0,
        hovertemplate="x %{x:.0f}, y %{y:.0f} m<br>ground %{z:.1f} m<extra>terrain</extra>",
        lighting={"ambient": 0.55, "diffuse": 0.8, "roughness": 0.9, "specular": 0.05},
        contours={"z": {"show": False}},
    )


def _threat_traces(go: Any, s: Scenario, z_lo: float, z_hi: float) -> list[Any]:
    """One translucent red surface per threat (cylinders from ``z_lo`` to ``z_hi``)."""
    traces: list[Any] = []
    red = [[0.0, "rgb(220,40,40)"], [1.0, "rgb(220,40,40)"]]
    for k, th in enumerate(s.threats):
        if th.shape == "sphere":
            x, y, zz = _sphere(th.centre, th.radius)
        else:
            x, y, zz = _cylinder(th.centre, th.radius, z_lo, z_hi)
        traces.append(
            go.Surface(
                name=f"threat {k} ({th.shape})",
                x=x,
                y=y,
                z=zz,
                colorscale=red,
                showscale=False,
                surfacecolor=np.zeros_like(zz),
                opacity=0.35,
                showlegend=True,
                hovertemplate=(f"threat {k}: {th.shape}, radius {th.radius:g} m<extra></extra>"),
                contours={
                    "x": {"highlight": False},
                    "y": {"highlight": False},
                    "z": {"highlight": False},
                },
            )
        )
    return traces


def _path_traces(go: Any, name: str, d: CostDetail, n: int, scale: Any, cmax: float) -> list[Any]:
    """The ``n``-th path's curve (coloured by clearance), its violations and control points."""
    traces: list[Any] = []
    S = d.samples
    mask = np.asarray(d.sample_terms[:, :4] > 0.0)
    colour = _PATH_COLOURS[n % len(_PATH_COLOURS)]
    c = d.cost
    label = f"{'feasible' if c.feasible else 'infeasible'}, total {c.total:.4g}"
    traces.append(
        go.Scatter3d(
            name=f"{name}: path",
            x=S[:, 0],
            y=S[:, 1],
            z=S[:, 2],
            mode="lines+markers",
            line={"color": colour, "width": 5},
            marker={
                "size": 4,
                "color": d.clearance,
                "colorscale": scale,
                "cmin": 0.0,
                "cmax": cmax,
                "showscale": n == 0,
                "colorbar": {"title": {"text": "clearance (m)"}, "x": 1.0, "len": 0.6},
            },
            text=_hover(S, d.clearance, mask),
            hoverinfo="text",
            legendgroup=name,
            legendgrouptitle={"text": f"{name} ({label})"},
        )
    )
    bad = np.flatnonzero(mask.any(axis=1))
    traces.append(
        go.Scatter3d(
            name=f"{name}: violations",
            x=S[bad, 0],
            y=S[bad, 1],
            z=S[bad, 2],
            mode="markers",
            marker={"symbol": "cross", "size": 9, "color": "red"},
            text=[", ".join(_CONSTRAINTS[q] for q in range(4) if mask[i, q]) for i in bad],
            hovertemplate="sample %{customdata}: %{text}<extra></extra>",
            customdata=bad,
            legendgroup=name,
        )
    )
    P = d.control_points
    traces.append(
        go.Scatter3d(
            name=f"{name}: control points",
            x=P[:, 0],
            y=P[:, 1],
            z=P[:, 2],
            mode="lines+markers",
            line={"color": colour, "width": 2, "dash": "dash"},
            marker={"symbol": "diamond", "size": 4, "color": colour},
            legendgroup=name,
            hovertemplate=("control point<br>x %{x:.1f}, y %{y:.1f}, z %{z:.1f} m<extra></extra>"),
        )
    )
    return traces


def _endpoint_traces(go: Any, s: Scenario) -> list[Any]:
    """Markers for the source, the destination and the line-of-sight observer."""
    traces: list[Any] = []
    for name, p, sym, col in (
        ("source", s.source, "circle", "#27ae60"),
        ("destination", s.destination, "square", "#f39c12"),
        ("observer", s.observer_point, "diamond-open", "#7f8c8d"),
    ):
        traces.append(
            go.Scatter3d(
                name=name,
                x=[p[0]],
                y=[p[1]],
                z=[p[2]],
                mode="markers",
                marker={
                    "symbol": sym,
                    "size": 8,
                    "color": col,
                    "line": {"color": "black", "width": 1},
                },
                hovertemplate=(
                    f"{name}<br>x %{{x:.1f}}, y %{{y:.1f}}, z %{{z:.1f}} m<extra></extra>"
                ),
            )
        )
    return traces


def figure(
    scenario: Scenario,
    paths: Mapping[str, ArrayLike] | ArrayLike | None = None,
    *,
    max_cells: int = DEFAULT_MAX_CELLS,
    title: str | None = None,
    details: Mapping[str, CostDetail] | None = None,
) -> Any:
    """The plotly figure of ``scenario`` and ``paths``; its traces are in the module docstring.

    ``paths`` is one ``(n, 3)`` array or a mapping ``{name: (n, 3)}``.

    ``details`` may give a path's :class:`CostDetail` (else it is evaluated
    with ``CostModel(scenario)``).  ``ValueError`` naming the field for bad
    input.
    """
    go = _plotly()
    if not isinstance(scenario, Scenario):
        raise ValueError(f"scenario must be a uavpath_env.Scenario, got {type(scenario).__name__}")
    check_int(max_cells, "max_cells", low=4)
    s = scenario
    t = s.terrain
    named = _as_paths(paths)
    dets: dict[str, CostDetail] = {}
    if named:
        model = CostModel(s)
        dets = {
            k: (details[k] if details is not None and k in details else model.evaluate_detailed(P))
            for k, P in named.items()
        }
    traces: list[Any] = []

    jj, ii = _grid_indices(t.ny, t.nx, int(max_cells))
    traces.append(_terrain_trace(go, t, jj, ii))

    z_hi = t.max_height + s.d_max
    for P in named.values():
        z_hi = max(z_hi, float(P[:, 2].max()))
    for d in dets.values():
        z_hi = max(z_hi, float(d.samples[:, 2].max()))
    z_hi = max(z_hi, float(s.source[2]), float(s.destination[2])) + 0.05 * s.d_max
    z_lo = t.min_height
    traces.extend(_threat_traces(go, s, z_lo, z_hi))

    scale, cmax = _clearance_scale(s.d_min, s.d_max)
    for n, (name, d) in enumerate(dets.items()):
        traces.extend(_path_traces(go, name, d, n, scale, cmax))

    traces.extend(_endpoint_traces(go, s))

    xy = max(t.x_max, t.y_max)
    zr = float(np.clip((z_hi - z_lo) / xy, 0.3, 1.0))
    if title is None:
        parts = [
            f"{k}: {'feasible' if d.cost.feasible else 'infeasible'}, total "
            f"{d.cost.total:.4g}, length {d.cost.raw[4]:.0f} m"
            for k, d in dets.items()
        ]
        title = f"{s.name}" + (" | " + "; ".join(parts) if parts else "")
    note = ""
    if t.ny * t.nx > jj.size * ii.size:
        note = f"terrain drawn at {jj.size} x {ii.size} of {t.ny} x {t.nx} nodes"
    fig = go.Figure(data=traces)
    fig.update_layout(
        title={"text": title + (f"<br><sup>{note}</sup>" if note else ""), "x": 0.01},
        margin={"l": 0, "r": 0, "t": 60, "b": 0},
        paper_bgcolor="white",
        legend={
            "x": 0.0,
            "y": 0.95,
            "bgcolor": "rgba(255,255,255,0.7)",
            "groupclick": "toggleitem",
        },
        scene={
            "xaxis": {"title": {"text": "x (m)"}, "range": [0, t.x_max]},
            "yaxis": {"title": {"text": "y (m)"}, "range": [0, t.y_max]},
            "zaxis": {"title": {"text": "z (m)"}, "range": [z_lo, z_hi]},
            "aspectmode": "manual",
            "aspectratio": {"x": t.x_max / xy, "y": t.y_max / xy, "z": zr},
            "camera": {"eye": {"x": -1.2, "y": -1.5, "z": 1.1}},
        },
    )
    return fig


def view_html(
    scenario: Scenario,
    paths: Mapping[str, ArrayLike] | ArrayLike | None = None,
    *,
    path: str | os.PathLike[str] | None = None,
    max_cells: int = DEFAULT_MAX_CELLS,
    include_plotlyjs: bool | str = True,
    title: str | None = None,
    details: Mapping[str, CostDetail] | None = None,
) -> str:
    """The 3-D view as a self-contained HTML page; written to ``path`` (atomically) if given.

    ``include_plotlyjs=True`` puts plotly.js in the page; ``"directory"``
    refers to ``plotly.min.js`` beside it, which is written there (once) when
    ``path`` is given.  Returns the HTML text.
    """
    if include_plotlyjs not in (True, "directory"):
        raise ValueError(
            f"include_plotlyjs must be True or 'directory', got "
            f"{include_plotlyjs!r} (the page must open offline)"
        )
    fig = figure(scenario, paths, max_cells=max_cells, title=title, details=details)
    html = fig.to_html(
        include_plotlyjs=include_plotlyjs,
        full_html=True,
        default_width="100%",
        default_height="100vh",
        post_script=_READY_JS,
        config={"displaylogo": False, "responsive": True},
    )
    html = html.replace("<body>", '<body style="margin:0;overflow:hidden">', 1)
    if path is not None:
        p = Path(path)
        if include_plotlyjs == "directory":
            _write_plotly_js(p.parent)
        atomic_write_text(p, html)
    return html


def _write_plotly_js(folder: Path) -> Path:
    from plotly.offline import get_plotlyjs

    target = folder / PLOTLY_JS_NAME
    js = get_plotlyjs()
    if not target.is_file() or target.stat().st_size != len(js.encode("utf-8")):
        atomic_write_text(target, js)
    return target
