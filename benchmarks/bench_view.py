"""How fast the Christmas Island 3-D view draws in a real headless Chromium.

Builds ``view.html`` for Christmas Island (879 x 1045 cells, the initial path,
``uavpath_env.views.view3d.view_html``), opens it ``--loads`` times in one
headless Chromium (``tests/browser_harness.py``, Debian's ``chromium``) and
prints the page size and the wall seconds from navigation until the page
reports that it has drawn, for each load, with the best and the median.  As
a baseline measured in the same run it also opens a small page (the
benchmark scenario's view) the same number of times, and prints the ratio of
the medians.  Target (issue 13): the best load within 10 s, page <= 8 MiB.

Run: ``.venv/bin/python benchmarks/bench_view.py --loads 5``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from browser_harness import CHROMIUM, Chromium  # noqa: E402

import uavpath_env as ue  # noqa: E402
from uavpath_env.views import view3d  # noqa: E402

#: Render-time target for the Christmas Island view (issue 13), seconds.
RENDER_TARGET_S = 10.0
#: Size target for its page, bytes.
SIZE_TARGET = 8 * 2**20


def build_view(scenario: str, folder: Path) -> Path:
    """``view.html`` of a shipped scenario with its 7-point initial path."""
    s = ue.Scenario.from_file(ue.data_path("scenarios", f"{scenario}.yaml"))
    paths = {"initial": ue.initial_path(s, 7, np.random.default_rng(0))}
    page = folder / f"{scenario}-view.html"
    view3d.view_html(s, paths, path=page)
    return page


def load_times(browser: Chromium, page: Path, loads: int) -> list[float]:
    """Wall seconds to "drawn" of ``loads`` loads of ``page``; raises on a script error."""
    out = []
    for _ in range(loads):
        r = browser.open(page.as_uri())
        if r.errors:
            raise RuntimeError(f"{page.name}: script errors {r.errors}")
        if r.ready_s is None:
            raise RuntimeError(f"{page.name}: the page never reported that it had drawn")
        out.append(r.ready_s)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--loads", type=int, default=5, help="loads of each page (default 5)")
    args = ap.parse_args(argv)
    if args.loads < 1:
        print("--loads must be at least 1", file=sys.stderr)
        return 2
    if CHROMIUM is None:
        print("no Chromium found (Debian: apt-get install chromium)", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as tmp:
        big = build_view("christmas", Path(tmp))
        small = build_view("benchmark", Path(tmp))
        browser = Chromium(CHROMIUM)
        try:
            t_small = load_times(browser, small, args.loads)
            t_big = load_times(browser, big, args.loads)
        finally:
            browser.close()
        size = big.stat().st_size
    med_b, med_s = statistics.median(t_big), statistics.median(t_small)
    print(f"Chromium: {CHROMIUM}; {args.loads} loads of each page")
    print(f"benchmark view (baseline): {', '.join(f'{t:.2f}' for t in t_small)} s")
    print(f"christmas view ({size / 2**20:.2f} MiB): {', '.join(f'{t:.2f}' for t in t_big)} s")
    print(
        f"christmas: best {min(t_big):.2f} s, median {med_b:.2f} s "
        f"({med_b / med_s:.1f}x the baseline's median {med_s:.2f} s)"
    )
    ok = min(t_big) <= RENDER_TARGET_S and size <= SIZE_TARGET
    print(
        f"target: best <= {RENDER_TARGET_S:.0f} s and <= {SIZE_TARGET / 2**20:.0f} MiB: "
        f"{'met' if ok else 'NOT met'}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
