"""The generated pages in a real browser: headless Chromium (Debian's ``chromium``).

Chromium is driven over the DevTools protocol on a pipe
(``--remote-debugging-pipe``: NUL-separated JSON on file descriptors 3 and
4), so no websocket client or browser driver is needed.  Each page is opened,
its script errors (uncaught exceptions, ``console.error``, failed loads) are
collected, its images checked, the time until it has drawn is measured, and a
screenshot is taken and checked for a 3-D canvas that is not blank (pixel
variance of the plot region).  Screenshots are kept in pytest's temporary
folder (and under ``$UAVPATH_SCREENSHOTS`` when set) to look at.

``.ci/run`` installs Chromium when it is missing; these tests skip, saying
why, only when no browser can be found.
"""

from __future__ import annotations

import base64
import io
import json
import os
import select
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import uavpath_env as ue
from uavpath_env.views import view3d

WINDOW = (1200, 900)
#: Render-time target for the Christmas Island view (issue 13), seconds.
RENDER_TARGET_S = 10.0


def find_chromium() -> str | None:
    """The Chromium (or Chrome) executable, or None."""
    env = os.environ.get("UAVPATH_CHROMIUM")
    if env and Path(env).is_file():
        return env
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        p = shutil.which(name)
        if p:
            return p
    return "/usr/bin/chromium" if Path("/usr/bin/chromium").is_file() else None


CHROMIUM = find_chromium()
needs_browser = pytest.mark.skipif(
    CHROMIUM is None,
    reason="no Chromium found (Debian: apt-get install chromium; .ci/run "
    "installs it when it can; UAVPATH_CHROMIUM names another executable)",
)


@dataclass
class PageResult:
    """What opening one page gave."""

    url: str
    errors: list[str] = field(default_factory=list)
    png: bytes = b""
    ready_s: float | None = None  # wall seconds from navigation to "drawn"
    page_ready_ms: float | None = None  # the page's own performance.now() at "drawn"
    broken_images: list[str] = field(default_factory=list)
    n_images: int = 0
    n_webgl: int = 0


class Chromium:
    """A headless Chromium driven over ``--remote-debugging-pipe``."""

    def __init__(self, exe: str, window: tuple[int, int] = WINDOW) -> None:
        self._tmp = tempfile.TemporaryDirectory(prefix="uavpath-chromium-")
        cmd_r, self._cmd_w = os.pipe()  # we write commands, Chromium reads fd 3
        self._out_r, out_w = os.pipe()  # Chromium writes fd 4, we read
        args = [
            exe,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--no-default-browser-check",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--disable-extensions",
            "--mute-audio",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--allow-file-access-from-files",
            f"--window-size={window[0]},{window[1]}",
            f"--user-data-dir={self._tmp.name}",
            "--remote-debugging-pipe",
            "about:blank",
        ]

        def child() -> None:  # put the two pipe ends at fds 3 and 4
            a, b = os.dup(cmd_r), os.dup(out_w)
            os.dup2(a, 3)
            os.dup2(b, 4)

        self.proc = subprocess.Popen(
            args,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            pass_fds=(3, 4),
            preexec_fn=child,
        )  # noqa: PLW1509 - no threads here
        os.close(cmd_r)
        os.close(out_w)
        self._buf = b""
        self._id = 0
        self.events: list[dict[str, Any]] = []
        self.window = window

    # --------------------------------------------------------------- protocol
    def _read(self, timeout: float) -> dict[str, Any] | None:
        end = time.monotonic() + timeout
        while b"\0" not in self._buf:
            left = end - time.monotonic()
            if left <= 0:
                return None
            r, _, _ = select.select([self._out_r], [], [], left)
            if not r:
                return None
            chunk = os.read(self._out_r, 1 << 20)
            if not chunk:
                raise RuntimeError("Chromium closed the DevTools pipe: " + self._stderr_tail())
            self._buf += chunk
        msg, self._buf = self._buf.split(b"\0", 1)
        return json.loads(msg)

    def send(
        self,
        method: str,
        params: dict[str, Any] | None = None,
        session: str | None = None,
        timeout: float = 30.0,
    ) -> dict[str, Any]:
        self._id += 1
        mid = self._id
        m: dict[str, Any] = {"id": mid, "method": method, "params": params or {}}
        if session:
            m["sessionId"] = session
        os.write(self._cmd_w, json.dumps(m).encode() + b"\0")
        end = time.monotonic() + timeout
        while True:
            msg = self._read(max(0.0, end - time.monotonic()))
            if msg is None:
                raise TimeoutError(f"no answer to {method} in {timeout} s")
            if msg.get("id") == mid:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})
            self.events.append(msg)

    def pump(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while (left := end - time.monotonic()) > 0:
            msg = self._read(left)
            if msg is None:
                return
            self.events.append(msg)

    def _stderr_tail(self) -> str:
        try:
            self.proc.kill()
            return self.proc.stderr.read().decode(errors="replace")[-2000:]
        except Exception:  # noqa: BLE001
            return ""

    # ----------------------------------------------------------------- pages
    def open(
        self,
        url: str,
        *,
        ready_js: str | None = "window.uavpathViewReady || 0",
        timeout: float = 60.0,
        settle: float = 0.3,
    ) -> PageResult:
        """Load ``url`` in a new tab; wait until ``ready_js`` is truthy (or the load
        event where None); collect errors; screenshot."""
        tid = self.send("Target.createTarget", {"url": "about:blank"})["targetId"]
        sid = self.send("Target.attachToTarget", {"targetId": tid, "flatten": True})["sessionId"]
        for m in ("Runtime.enable", "Log.enable", "Page.enable"):
            self.send(m, session=sid)
        self.send(
            "Emulation.setDeviceMetricsOverride",
            {
                "width": self.window[0],
                "height": self.window[1],
                "deviceScaleFactor": 1,
                "mobile": False,
            },
            session=sid,
        )
        self.events.clear()
        res = PageResult(url=url)
        t0 = time.monotonic()
        nav = self.send("Page.navigate", {"url": url}, session=sid)
        if nav.get("errorText"):
            res.errors.append(f"navigation: {nav['errorText']}")
        end = t0 + timeout
        loaded = False
        while time.monotonic() < end:
            self.pump(0.1)
            loaded = loaded or any(e.get("method") == "Page.loadEventFired" for e in self.events)
            if not loaded:
                continue
            if ready_js is None:
                break
            v = self.send(
                "Runtime.evaluate", {"expression": ready_js, "returnByValue": True}, session=sid
            )["result"].get("value")
            if v:
                res.ready_s = time.monotonic() - t0
                res.page_ready_ms = float(v) if isinstance(v, (int, float)) else None
                break
        else:
            res.errors.append(f"page not drawn within {timeout} s")
        if ready_js is None:
            res.ready_s = time.monotonic() - t0
        self.pump(settle)
        info = self.send(
            "Runtime.evaluate",
            {
                "returnByValue": True,
                "expression": """(() => {
            const imgs = Array.from(document.images);
            const bad = imgs.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.src);
            let gl = 0;
            for (const c of document.querySelectorAll('canvas')) {
              try { if (c.getContext('webgl') || c.getContext('experimental-webgl')
                        || c.getContext('webgl2')) gl++; } catch (e) {}
            }
            return {n: imgs.length, bad: bad, gl: gl};
        })()""",
            },
            session=sid,
        )["result"]["value"]
        res.n_images, res.broken_images, res.n_webgl = info["n"], info["bad"], info["gl"]
        shot = self.send("Page.captureScreenshot", {"format": "png"}, session=sid)
        res.png = base64.b64decode(shot["data"])
        for e in self.events:
            m, p = e.get("method"), e.get("params", {})
            if m == "Runtime.exceptionThrown":
                d = p.get("exceptionDetails", {})
                res.errors.append(
                    "uncaught: " + str(d.get("exception", {}).get("description") or d.get("text"))
                )
            elif m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                res.errors.append(
                    "console.error: "
                    + " ".join(
                        str(a.get("value", a.get("description", ""))) for a in p.get("args", [])
                    )
                )
            elif m == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
                res.errors.append("log: " + p["entry"].get("text", ""))
        self.send("Target.closeTarget", {"targetId": tid})
        return res

    def close(self) -> None:
        try:
            self.send("Browser.close", timeout=5.0)
        except Exception:  # noqa: BLE001 - it may already be gone
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        for fd in (self._cmd_w, self._out_r):
            try:
                os.close(fd)
            except OSError:
                pass
        if self.proc.stderr:
            self.proc.stderr.close()
        self._tmp.cleanup()


def plot_region_stats(
    png: bytes, box: tuple[int, int, int, int] | None = None
) -> tuple[float, float]:
    """``(standard deviation of grey levels, share of non-white pixels)`` in ``box``
    (default: the screenshot without its top 80 px of title and a 10 % border)."""
    from PIL import Image

    im = Image.open(io.BytesIO(png)).convert("L")
    w, h = im.size
    if box is None:
        box = (int(0.1 * w), 80, int(0.9 * w), int(0.95 * h))
    a = np.asarray(im.crop(box), dtype=np.float64)
    return float(a.std()), float((a < 245).mean())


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
    canvas that is not blank, drawn within the 10 s target (best of two loads, as
    this 2-core machine is often busy)."""
    page, _s, _p = christmas_view(tmp_path)
    size = page.stat().st_size
    assert size <= 8 * 2**20, f"view.html is {size / 2**20:.2f} MiB"
    r = browser.open(page.as_uri())
    shot = keep(r.png, tmp_path, "christmas_view.png")
    assert r.errors == [], r.errors
    assert r.n_webgl >= 1, "no WebGL canvas on the page"
    std, ink = plot_region_stats(r.png)
    assert std > 15.0 and ink > 0.2, (
        f"3-D canvas looks blank: std {std:.1f}, ink {ink:.2f} ({shot})"
    )
    times = [r.ready_s]
    if r.ready_s is None or r.ready_s > RENDER_TARGET_S:
        again = browser.open(page.as_uri())
        assert again.errors == [], again.errors
        times.append(again.ready_s)
    best = min(t for t in times if t is not None)
    print(
        f"\nview.html {size / 1e6:.2f} MB, drawn in "
        f"{', '.join(f'{t:.2f}' for t in times if t is not None)} s, screenshot {shot}"
    )
    assert best <= RENDER_TARGET_S, f"drawn in {times} s, over the {RENDER_TARGET_S} s target"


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
