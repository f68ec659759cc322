"""python -m app.screenshot [--checkpoint …] [--style-map …] [--font FILE] [--chars Hag] [--out docs/screenshot.png]

The README's picture of the studio at work: launches the app, opens it in Debian's
Chromium (headless, Playwright), uploads a few letters of a test-split font as SVG files,
generates the alphabet and photographs the page."""
from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
import time

from playwright.sync_api import sync_playwright

from model import DEFAULT_CHECKPOINT, DEFAULT_STYLE_MAP, EXAMPLES_DIR, ROOT
from model.outline.fonts import open_font
from model.outline.glyph import path_data, svg_document, svg_filename

from .__main__ import launch
from .chromium import FLAGS, free_port


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m app.screenshot")
    p.add_argument("--checkpoint", default=DEFAULT_CHECKPOINT)
    p.add_argument("--style-map", default=DEFAULT_STYLE_MAP)
    p.add_argument("--font", default=os.path.join(EXAMPLES_DIR, "Accanthis-ADF-Std-Italic.otf"))
    p.add_argument("--chars", default="Hag")
    p.add_argument("--refine", action="store_true", help="refine before the picture (slower)")
    p.add_argument("--text", default="Hamburgefonstiv\nThe quick brown fox jumps over the lazy dog")
    p.add_argument("--chromium", default="/usr/bin/chromium")
    p.add_argument("--width", type=int, default=1440)
    p.add_argument("--out", default=os.path.join(ROOT, "docs", "screenshot.png"))
    a = p.parse_args(argv)
    work = tempfile.mkdtemp(prefix="dvf-shot-")
    face = open_font(a.font)[0]
    files = []
    for c in a.chars:
        path = os.path.join(work, svg_filename(c))
        with open(path, "w") as f:
            f.write(svg_document(path_data(face.outline(c))))
        files.append(path)
    demo, url = launch(a.checkpoint, a.style_map, port=free_port(), block=False)
    try:
        with sync_playwright() as pw:
            ctx = pw.chromium.launch_persistent_context(os.path.join(work, "profile"), executable_path=a.chromium,
                                                        args=FLAGS, headless=True,
                                                        viewport={"width": a.width, "height": 1000})
            page = ctx.new_page()
            page.set_default_timeout(600_000)
            page.goto(url)
            page.wait_for_selector("#style-map .scatterlayer .point")
            page.get_by_text("Generation settings").click()
            if not a.refine:
                page.locator("#refine input").uncheck()
            page.get_by_text("Generation settings").click()
            page.set_input_files("#svg-files input[type=file]", files)
            page.wait_for_selector("#svg-files td.filename")
            page.click("#svg-go")
            page.wait_for_selector("#download", state="visible")
            page.fill("#tester-text textarea", a.text)
            time.sleep(2)  # the type tester's and the map's redraws
            os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
            page.screenshot(path=a.out, full_page=True)
            ctx.close()
    finally:
        demo.close()
        shutil.rmtree(work, ignore_errors=True)
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
