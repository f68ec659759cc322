"""The shipped studio (checkpoint, style map of the 4,403 training fonts, style directions) in
Debian's Chromium, headless, through Playwright: the named style sliders drag and type into a
live preview that changes the way they say, and a λ typed into the number box is the λ the
preview and the refined font use."""
from __future__ import annotations

import base64
import io
import json
import re

import numpy as np
import pytest
from conftest import chromium_page, drag_slider, served, wait_for

from model import DEFAULT_CHECKPOINT, DEFAULT_NEAREST, DEFAULT_STYLE_MAP
SLIDERS = ("weight", "width", "slant", "contrast", "x-height", "serif")

pytestmark = pytest.mark.slow  # the shipped model and map, and a browser


@pytest.fixture(scope="module")
def page():
    with served(DEFAULT_CHECKPOINT, DEFAULT_STYLE_MAP, nearest=DEFAULT_NEAREST) as (_, url), chromium_page(url) as pg:
        yield pg


def _wait(predicate, timeout=90.0, what="condition"):
    return wait_for(predicate, timeout, what)


def _moved(page) -> dict | None:
    el = page.locator("#style-preview .dvf-style")
    return json.loads(el.get_attribute("data-moved")) if el.count() else None


def _ink(page) -> float:
    """The mean ink of the preview's synthesized images (coverage, ink = 1)."""
    from PIL import Image

    uris = re.findall(r'href="data:image/png;base64,([^"]+)"', page.inner_html("#style-preview"))
    assert uris
    return float(np.mean([1 - np.asarray(Image.open(io.BytesIO(base64.b64decode(u))).convert("L"), np.float32) / 255
                          for u in uris]))


def _type(page, elem: str, value: float):
    box = page.locator(f"#{elem} input[type=number]")
    box.scroll_into_view_if_needed()
    box.fill(str(value))
    box.press("Enter")


def test_dragging_the_weight_slider_makes_the_preview_bolder(page):
    page.get_by_role("tab", name="Style sliders").click()
    drag_slider(page, "style-weight", (0.6, 0.7, 0.8, 0.9))
    asked = float(page.input_value("#style-weight input[type=number]"))
    assert asked > 1.0  # the slider followed the mouse
    _wait(lambda: (_moved(page) or {}).get("weight", 0) > 0.5, what="the preview of the bolder font")
    bold = _ink(page)
    page.locator("#style-reset").click()
    _wait(lambda: _moved(page) == {}, what="the preview of the font as it is")
    assert float(page.input_value("#style-weight input[type=number]")) == 0.0
    assert bold > _ink(page) * 1.15


@pytest.mark.parametrize("name", SLIDERS)
def test_each_named_slider_moves_the_preview(page, name):
    page.get_by_role("tab", name="Style sliders").click()
    page.locator("#style-reset").click()
    _wait(lambda: _moved(page) in ({}, None), what="the sliders at rest")
    before = page.inner_html("#style-preview")
    value = -1.5 if name in ("width",) else 1.5  # a direction the first font has room to go
    _type(page, f"style-{name}", value)
    _wait(lambda: name in (_moved(page) or {}), what=f"the {name} preview")
    head = page.inner_text("#style-preview .dvf-live-head")
    if abs(_moved(page)[name]) > 0.3:
        assert page.inner_html("#style-preview") != before
    else:  # the font's letters give out at once that way: the preview says where and why it stopped
        assert f"{name} {value:+.1f} (stopped at" in head and "beyond" in head, head


def test_a_typed_lambda_is_the_lambda_used(page):
    page.get_by_role("tab", name="Interpolation").click()
    live = page.locator("#live-preview .dvf-live")
    _wait(lambda: live.count() > 0, what="the first live preview")
    box = page.locator("#refine input")
    if not box.is_visible():
        page.get_by_text("Generation settings").click()
    box.uncheck()
    _type(page, "lambda", 0.1)
    _wait(lambda: live.get_attribute("data-t") == "0.100", what="the preview at the typed λ")
    page.locator("#interp-go").click()
    _wait(lambda: "λ=0.10" in page.inner_text("#font-info"), timeout=180, what="the font at the typed λ")
    assert "λ=0.50" not in page.inner_text("#font-info")


_TRACES = """() => document.querySelector('#style-map .dvf-map-plot').data
  .map(t => ({name: t.name, color: t.marker.color, n: t.x.length}))"""


def _luminance(hex_colour: str) -> float:
    r, g, b = (int(hex_colour[i:i + 2], 16) for i in (1, 3, 5))
    return 0.2126 * r + 0.7152 * g + 0.0722 * b


def test_the_map_colours_categories_and_an_ordered_weight_scale(page):
    traces = _wait(lambda: page.evaluate(_TRACES), what="the map's traces")
    names = [t["name"] for t in traces]
    assert {"serif", "sans-serif", "display", "handwriting", "monospace"} <= set(names)
    assert "unknown" not in names  # every training font has a category
    page.locator("#colour-by").get_by_text("weight", exact=True).click()
    _wait(lambda: any(t["name"] == "regular" for t in page.evaluate(_TRACES)), what="the weight colours")
    order = ["thin / extra light", "light", "regular", "medium", "semibold", "bold", "heavy / black"]
    colours = {t["name"]: t["color"] for t in page.evaluate(_TRACES)}
    shades = [_luminance(colours[w]) for w in order if w in colours]
    assert len(shades) >= 6 and all(a > b for a, b in zip(shades, shades[1:]))  # thin light, black dark
