"""A headless Chromium driven over the DevTools protocol on a pipe, for the page checks.

Chromium is started with ``--remote-debugging-pipe`` (NUL-separated JSON on
file descriptors 3 and 4), so no websocket client or browser driver is
needed.  :meth:`Chromium.open` loads a page and returns a :class:`PageResult`:
its script errors (uncaught exceptions, ``console.error``, failed loads), its
images, the wall seconds until it has drawn, and a screenshot.  Used by
``tests/test_browser.py`` (what a page shows) and
``benchmarks/bench_view.py`` (how fast it draws).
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

__all__ = ["CHROMIUM", "WINDOW", "Chromium", "PageResult", "find_chromium", "plot_region_stats"]

WINDOW = (1200, 900)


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
