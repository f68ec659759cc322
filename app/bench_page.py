"""python -m app.bench_page [--loads 3] [--clicks 8] [--checkpoint PATH] [--style-map PATH] [--nearest PATH]
                          [--chromium /usr/bin/chromium] [--url URL]

The weight of the studio's page and how long it takes to load, on this machine: starts
``python -m app`` on 127.0.0.1 (a child process, as ``app.soak`` does; or measures a running
studio at --url), then

  bytes     GET /, /config and /gradio_api/info as plain bytes and as sent to a client that
            asks for gzip (the Content-Encoding it got back);
  Chromium  --loads loads of the page in Debian's Chromium (headless, a fresh profile each):
            seconds to the DOM, to the style map's points (the page in use) and the bytes
            the browser took over the network (the Performance API's transferSize);
  clicks    --clicks clicks on points of the map that stand apart, the pointer resting on each
            for DWELL_MS first: milliseconds from the press to the map marking that font (its
            ring drawn) and to the font list showing its name (the server's answer).

Prints the machine (cores, load average) beside the numbers: they mean little without it."""
from __future__ import annotations

import argparse
import contextlib
import gzip
import os
import shutil
import sys
import tempfile
import time
import urllib.request

from playwright.sync_api import sync_playwright

from model import DEFAULT_CHECKPOINT, DEFAULT_NEAREST, DEFAULT_STYLE_MAP

from .chromium import FLAGS, LONELY_POINTS
from .soak import Server

ROUTES = ("", "config", "gradio_api/info")
READY = "#style-map .scatterlayer .point"  # the map drawn: the page can be used
DWELL_MS = 300  # the pointer rests on a point this long before a click (Plotly's hover settles)


def fetch(url: str, gzip_ok: bool, timeout: float = 120.0) -> tuple[int, int, str]:
    """GET ``url`` → (bytes sent, bytes once decoded, the Content-Encoding)."""
    req = urllib.request.Request(url, headers={"Accept-Encoding": "gzip" if gzip_ok else "identity"})
    with urllib.request.urlopen(req, timeout=timeout) as r:
        body, enc = r.read(), r.headers.get("Content-Encoding", "") or ""
    return len(body), len(gzip.decompress(body) if enc == "gzip" else body), enc


def sizes(base: str) -> dict:
    """route → {"plain": bytes, "gzip": bytes sent when gzip is asked for, "encoding": …}."""
    out = {}
    for route in ROUTES:
        plain, _, _ = fetch(base + route, False)
        sent, decoded, enc = fetch(base + route, True)
        out["/" + route] = {"plain": plain, "gzip": sent, "decoded": decoded, "encoding": enc or "none"}
    return out


_TRANSFER = """() => {
  const nav = performance.getEntriesByType('navigation')[0];
  let total = nav ? nav.transferSize : 0;
  for (const r of performance.getEntriesByType('resource')) total += r.transferSize || 0;
  return total;
}"""


@contextlib.contextmanager
def _fresh_page(pw, chromium: str):
    """A page of Debian's Chromium, headless, in a profile of its own (removed after)."""
    profile = tempfile.mkdtemp(prefix="dvf-bench-")
    try:
        ctx = pw.chromium.launch_persistent_context(profile, executable_path=chromium, args=FLAGS,
                                                    headless=True, viewport={"width": 1400, "height": 1000})
        page = ctx.new_page()
        page.set_default_timeout(300_000)
        yield page
        ctx.close()
    finally:
        shutil.rmtree(profile, ignore_errors=True)


def browser_loads(url: str, chromium: str, loads: int) -> list:
    """``loads`` loads of the page, each in a fresh profile: {dom_s, ready_s, transferred}."""
    out = []
    with sync_playwright() as pw:
        for _ in range(loads):
            with _fresh_page(pw, chromium) as page:
                t0 = time.perf_counter()
                page.goto(url, wait_until="domcontentloaded")
                dom = time.perf_counter() - t0
                page.wait_for_selector(READY)
                ready = time.perf_counter() - t0
                out.append({"dom_s": dom, "ready_s": ready, "transferred": int(page.evaluate(_TRANSFER))})
    return out


# Timed in the page itself (performance.now from the mouse's press), so Playwright's own round
# trips under load do not count: the first change of the map's selection with its ring shown,
# then the font list's input holding the name (checked every frame).
_WATCH = """() => {
  const gd = document.querySelector('#style-map .dvf-map-plot');
  const ring = document.querySelector('#style-map .dvf-map-ring');
  window.__dvfClick = null;
  document.addEventListener('mousedown', () => { window.__dvfClick = {down: performance.now()}; }, true);
  new MutationObserver(() => {
    const c = window.__dvfClick;
    if (c && c.marked == null && ring.style.display === 'block') c.marked = performance.now() - c.down;
  }).observe(gd, {attributes: true, attributeFilter: ['data-selected']});
}"""
_LISTED = """(name) => new Promise((done) => {
  const c = window.__dvfClick;
  const look = () => {
    if (document.querySelector('#selected-font input').value === name) {
      c.listed = performance.now() - c.down;
      done(c);
    } else requestAnimationFrame(look);
  };
  look();
})"""


def clicks(url: str, chromium: str, n: int) -> list:
    """``n`` clicks on lonely map points → [{marked, listed}] in ms from the mouse's press."""
    out = []
    with sync_playwright() as pw, _fresh_page(pw, chromium) as page:
        page.goto(url, wait_until="domcontentloaded")
        page.wait_for_selector(READY)
        page.evaluate(_WATCH)
        for p in page.evaluate(LONELY_POINTS, {"n": n, "gap": 6}):
            page.mouse.move(p["x"], p["y"])
            page.wait_for_timeout(DWELL_MS)  # a person's pointer rests on the point before the press
            page.mouse.click(p["x"], p["y"])
            got = page.evaluate(_LISTED, p["name"])
            if got.get("marked") is None or page.get_attribute("#style-map .dvf-map-plot",
                                                               "data-selected") != str(p["index"]):
                raise RuntimeError(f"the click on {p['name']} did not mark it on the map")
            out.append({"marked": got["marked"], "listed": got["listed"]})
    return out


def _median(values) -> float:
    v = sorted(values)
    return v[len(v) // 2]


def machine() -> str:
    model = ""
    try:
        with open("/proc/cpuinfo") as f:
            model = next((ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name")), "")
    except OSError:
        pass
    load = " ".join(f"{v:.2f}" for v in os.getloadavg())
    return f"{os.cpu_count()} cores ({model or 'unknown CPU'}), load average {load}"


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m app.bench_page")
    p.add_argument("--loads", type=int, default=3)
    p.add_argument("--checkpoint", default=DEFAULT_CHECKPOINT)
    p.add_argument("--style-map", default=DEFAULT_STYLE_MAP)
    p.add_argument("--nearest", default=DEFAULT_NEAREST)
    p.add_argument("--clicks", type=int, default=8)
    p.add_argument("--chromium", default="/usr/bin/chromium")
    p.add_argument("--url", default=None, help="measure a studio already running there instead of starting one")
    a = p.parse_args(argv)
    a.ttl = 3600.0  # what app.soak's Server passes as --session-ttl
    work, server = tempfile.mkdtemp(prefix="dvf-bench-page-"), None
    try:
        if a.url:
            url = a.url if a.url.endswith("/") else a.url + "/"
        else:
            server = Server(a, work)
            t0 = time.perf_counter()
            server.wait_up()
            print(f"server up in {time.perf_counter() - t0:.1f} s")
            url = server.url
        print(f"machine: {machine()}")
        for route, s in sizes(url).items():
            print(f"GET {route:<17} {s['plain']:>11,} bytes; asked for gzip: {s['gzip']:>10,} bytes sent "
                  f"(Content-Encoding: {s['encoding']})")
        loads = browser_loads(url, a.chromium, a.loads) if a.loads > 0 else []
        for i, r in enumerate(loads, 1):
            print(f"Chromium load {i}: DOM {r['dom_s']:.2f} s, map drawn {r['ready_s']:.2f} s, "
                  f"{r['transferred']:,} bytes over the network")
        if loads:
            print(f"map drawn, median of {len(loads)}: {_median(r['ready_s'] for r in loads):.2f} s")
        picked = clicks(url, a.chromium, a.clicks) if a.clicks > 0 else []
        if picked:
            print(f"map click → the font marked: median {_median(r['marked'] for r in picked):.0f} ms "
                  f"(max {max(r['marked'] for r in picked):.0f}); → the font list shows it: median "
                  f"{_median(r['listed'] for r in picked):.0f} ms (max {max(r['listed'] for r in picked):.0f}) "
                  f"over {len(picked)} clicks")
        print(f"machine after: {machine()}")
    finally:
        if server is not None:
            server.stop()
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
