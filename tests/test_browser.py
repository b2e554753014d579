"""The generated pages in a real browser: headless Chromium (Debian's ``chromium``).

Chromium is driven over the DevTools protocol on a pipe
(``tests/browser_harness.py``).  Each page is opened, its script errors
(uncaught exceptions, ``console.error``, failed loads) are collected, its
images checked, and a screenshot is taken and checked for a 3-D canvas that
is not blank (pixel variance of the plot region).  How fast the Christmas
Island view draws is measured by ``benchmarks/bench_view.py``, not here.
Screenshots are kept in pytest's temporary folder (and under
``$UAVPATH_SCREENSHOTS`` when set) to look at.

``.ci/run`` installs Chromium when it is missing; these tests skip, saying
why, only when no browser can be found.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from browser_harness import CHROMIUM, Chromium, plot_region_stats

import uavpath_env as ue
from uavpath_env.views import view3d

needs_browser = pytest.mark.skipif(
    CHROMIUM is None,
    reason="no Chromium found (Debian: apt-get install chromium; .ci/run "
    "installs it when it can; UAVPATH_CHROMIUM names another executable)",
)


def keep(png: bytes, tmp_path: Path, name: str) -> Path:
    p = tmp_path / name
    p.write_bytes(png)
    extra = os.environ.get("UAVPATH_SCREENSHOTS")
    if extra:
        Path(extra).mkdir(parents=True, exist_ok=True)
        (Path(extra) / name).write_bytes(png)
    return p


@pytest.fixture(scope="module")
def browser():
    if CHROMIUM is None:
        pytest.skip("no Chromium found")
    b = Chromium(CHROMIUM)
    try:
        b.send("Browser.getVersion", timeout=30.0)
    except Exception as exc:  # noqa: BLE001
        b.close()
        pytest.skip(f"Chromium ({CHROMIUM}) does not start: {exc}")
    yield b
    b.close()


def christmas_view(folder: Path, **kw: Any) -> tuple[Path, ue.Scenario, dict[str, np.ndarray]]:
    s = ue.Scenario.from_file(ue.data_path("scenarios", "christmas.yaml"))
    paths = {"initial": ue.initial_path(s, 7, np.random.default_rng(0))}
    page = folder / "view.html"
    view3d.view_html(s, paths, path=page, **kw)
    return page, s, paths


# --------------------------------------------------------------------------------- tests
@needs_browser
def test_harness_reports_script_errors(browser, tmp_path):
    """The checks can fail: an uncaught exception, a console error and a broken image
    on a tiny page are all reported."""
    page = tmp_path / "broken.html"
    page.write_text(
        "<html><body><img src='missing.png'><script>console.error('bad thing');"
        "window.uavpathViewReady = 1; throw new Error('boom');</script>"
        "</body></html>"
    )
    r = browser.open(page.as_uri())
    text = "\n".join(r.errors)
    assert "boom" in text and "bad thing" in text, r.errors
    assert r.broken_images and r.n_images == 1
    std, _ = plot_region_stats(r.png)
    assert std < 5.0  # a blank page reads as blank


@needs_browser
def test_christmas_view_renders(browser, tmp_path):
    """view.html for Christmas Island (879 x 1045): <= 8 MB, no script errors, a 3-D
    canvas that is not blank, and the page reports that it has drawn."""
    page, _s, _p = christmas_view(tmp_path)
    size = page.stat().st_size
    assert size <= 8 * 2**20, f"view.html is {size / 2**20:.2f} MiB"
    r = browser.open(page.as_uri())
    shot = keep(r.png, tmp_path, "christmas_view.png")
    assert r.errors == [], r.errors
    assert r.n_webgl >= 1, "no WebGL canvas on the page"
    assert r.ready_s is not None, "the page never reported that it had drawn"
    std, ink = plot_region_stats(r.png)
    assert std > 15.0 and ink > 0.2, (
        f"3-D canvas looks blank: std {std:.1f}, ink {ink:.2f} ({shot})"
    )


@needs_browser
def test_directory_mode_pages_render(browser, tmp_path):
    """Two pages sharing one plotly.min.js beside them (include_plotlyjs="directory")."""
    s = ue.Scenario.from_file(ue.data_path("scenarios", "benchmark.yaml"))
    rng = np.random.default_rng(1)
    for name in ("a", "b"):
        view3d.view_html(
            s,
            {"p": ue.initial_path(s, 5, rng)},
            path=tmp_path / f"{name}.html",
            include_plotlyjs="directory",
        )
    assert (tmp_path / view3d.PLOTLY_JS_NAME).is_file()
    assert (tmp_path / "a.html").stat().st_size < 200_000
    for name in ("a", "b"):
        r = browser.open((tmp_path / f"{name}.html").as_uri())
        keep(r.png, tmp_path, f"dir_{name}.png")
        assert r.errors == [], r.errors
        std, ink = plot_region_stats(r.png)
        assert std > 15.0 and ink > 0.2


def test_eval_report_and_its_views_render(browser, tmp_path):
    """An eval.py report in the browser: no script error, every image loads, its 3-D view draws."""
    from experiments.runs.evaluation import EvalConfig, evaluate

    out = tmp_path / "ev"
    bench = ue.data_path("scenarios", "benchmark.yaml")
    evaluate(
        EvalConfig(
            agents=["SR-IE", "GR-AM"],
            scenarios=str(bench),
            seeds=2,
            budget=150,
            n_jobs=1,
            out=str(out),
            progress=False,
        )
    )
    r = browser.open((out / "report.html").as_uri(), ready_js=None)
    keep(r.png, tmp_path, "report.png")
    assert r.errors == [], r.errors
    assert r.n_images >= 4 * 3 and r.broken_images == [], r.broken_images
    views = sorted((out / "plots").glob("view_*.html"))
    assert len(views) == 4
    v = browser.open(views[0].as_uri())
    keep(v.png, tmp_path, "report_view.png")
    assert v.errors == [], v.errors
    std, ink = plot_region_stats(v.png)
    assert std > 15.0 and ink > 0.2
