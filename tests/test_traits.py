"""Style traits measured from letter outlines (model.outline.traits): exact on a font of
rectangles built here, ordered right on real DejaVu fonts."""
from __future__ import annotations

import math

import numpy as np
import pytest
from fontTools.pens.t2CharStringPen import T2CharStringPen
from fontTools.pens.transformPen import TransformPen

from conftest import find_font, save_cff
from model.outline import traits as T
from model.outline.charset import LETTERS
from model.outline.fonts import open_font

UPM = 1000


def _rect(x0, y0, x1, y1, hole=False):
    """A rectangle's points in font units (y up), counter-clockwise (a hole: clockwise)."""
    pts = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
    return pts[::-1] if hole else pts


def _ring(x0, y0, x1, y1, side, bars):
    """A box of stems ``side`` wide whose counters lie between the horizontal ``bars`` (y0, y1) pairs."""
    return [_rect(x0, y0, x1, y1)] + [_rect(x0 + side, a, x1 - side, b, hole=True) for a, b in bars]


def rect_letters(stem=100, bar=40, cross=60, xh=500, cap=700, asc=750, wide=400, foot=None):
    """Letters of known measures (font units): l, I, H stems ``stem`` wide, o and e rings with
    horizontal strokes ``bar`` thick, H's crossbar ``cross`` thick, x-height letters ``wide`` wide
    and ``xh`` high; ``foot``: I and l get slabs that wide at their foot and top, i at its foot."""
    g = {}
    for c in "xzvwyu":
        g[c] = [_rect(50, 0, 50 + wide, xh)]
    for c in "EFKLTZ":
        g[c] = [_rect(50, 0, 50 + 300, cap)]
    g["l"] = [_rect(100, 0, 100 + stem, asc)]
    g["I"] = [_rect(100, 0, 100 + stem, cap)]
    g["i"] = [_rect(100, 0, 100 + stem, xh), _rect(100, xh + 100, 100 + stem, xh + 100 + stem)]
    if foot:
        c0 = 100 + stem / 2
        for c, top in (("l", asc), ("I", cap), ("i", xh)):
            body = [_rect(100, 0 + bar, 100 + stem, top - (bar if c != "i" else 0))]
            slabs = [_rect(c0 - foot / 2, 0, c0 + foot / 2, bar)]
            if c != "i":
                slabs.append(_rect(c0 - foot / 2, top - bar, c0 + foot / 2, top))
            g[c] = body + slabs + (g[c][1:] if c == "i" else [])
    right = 100 + 2 * stem + 300
    g["H"] = [_rect(100, 0, 100 + stem, cap), _rect(right - stem, 0, right, cap),
              _rect(100 + stem, 300, right - stem, 300 + cross)]
    g["o"] = _ring(50, 0, 50 + wide, xh, 90, [(bar, xh - bar)])
    mid = xh / 2
    g["e"] = _ring(50, 0, 50 + wide, xh, 90, [(bar, mid - bar / 2), (mid + bar / 2, xh - bar)])
    for c in "nhdbpqcgkas":
        g[c] = [_rect(50, 0, 50 + wide, xh)]
    return g


def build_rect_font(path: str, letters: dict, shear: float = 0.0) -> dict:
    """An OpenType/CFF font of ``letters`` (char → polygons, font units), sheared by ``shear``
    (x += shear × y) → its canvas outlines."""
    names = [".notdef"] + [f"g{ord(c)}" for c in letters]
    strings, metrics = {}, {}
    for name in names:
        pen = T2CharStringPen(600, None)
        if name != ".notdef":
            tp = TransformPen(pen, (1, 0, shear, 1, 0, 0))
            for poly in letters[chr(int(name[1:]))]:
                tp.moveTo(poly[0])
                for p in poly[1:]:
                    tp.lineTo(p)
                tp.closePath()
        strings[name] = pen.getCharString()
        metrics[name] = (600, 0)
    save_cff(path, UPM, names, {ord(c): f"g{ord(c)}" for c in letters}, strings, metrics, family="Rect Test")
    face = open_font(path)[0]
    return {c: face.outline(c) for c in letters}


def font_outlines(name: str) -> dict:
    face = open_font(find_font(name))[0]
    return {c: face.outline(c) for c in LETTERS}


@pytest.fixture(scope="module")
def dejavu():
    return {n: T.measure(font_outlines(f"{n}.ttf")) for n in
            ("DejaVuSans", "DejaVuSerif", "DejaVuSans-Bold", "DejaVuSans-Oblique", "DejaVuSansCondensed")}


def test_rectangles_measure_exactly(tmp_path):
    """Letters drawn with known widths come back in em (1/1000 em tolerance at 512²)."""
    o = build_rect_font(str(tmp_path / "rect.otf"), rect_letters())
    m = T.measure(o)
    assert m["x_height"] == pytest.approx(0.5, abs=1e-3)
    assert m["cap_height"] == pytest.approx(0.7, abs=1e-3)
    assert m["stem"] == pytest.approx(0.1, abs=1e-3)
    assert m["thickness"] == pytest.approx(0.04, abs=1e-3)  # o's top and bottom, e's bar (H's crossbar: 0.06)
    assert m["contrast"] == pytest.approx(2.5, abs=0.1)
    assert m["slant"] == pytest.approx(0.0, abs=0.05)
    assert m["serif"] == pytest.approx(0.0, abs=0.02)
    assert m["weight"] == pytest.approx(0.2, abs=3e-3)
    assert m["width"] == pytest.approx(0.8, abs=5e-3)  # 400 units wide on a 500-unit x-height
    assert 0.6 < m["darkness"] <= 1.0  # the rectangles fill their box, the rings most of it
    # each letter alone: H's crossbar and stems, l's stem
    assert T.thickness({"H": o["H"]}) == pytest.approx(0.06, abs=1e-3)
    assert T.stem({"l": o["l"]}) == pytest.approx(0.1, abs=1e-3)
    assert T.stem({"H": o["H"]}) == pytest.approx(0.1, abs=1e-3)
    assert T.darkness({"x": o["x"]}) == pytest.approx(1.0, abs=0.01)


def test_stem_widths_and_slabs_of_known_size(tmp_path):
    thin = T.measure(build_rect_font(str(tmp_path / "thin.otf"), rect_letters(stem=60, wide=300)))
    bold = T.measure(build_rect_font(str(tmp_path / "bold.otf"), rect_letters(stem=160)))
    assert thin["stem"] == pytest.approx(0.06, abs=1e-3) and bold["stem"] == pytest.approx(0.16, abs=1e-3)
    assert thin["weight"] == pytest.approx(0.12, abs=3e-3) and bold["weight"] == pytest.approx(0.32, abs=3e-3)
    assert thin["width"] == pytest.approx(0.6, abs=5e-3)
    # slabs 1.5 stems wide: half a serif (SERIF_FULL = 2 stems is a whole one); 3 stems: a whole one
    half = T.serif(build_rect_font(str(tmp_path / "half.otf"), rect_letters(foot=150)))
    full = T.serif(build_rect_font(str(tmp_path / "full.otf"), rect_letters(foot=300)))
    assert half == pytest.approx(0.5, abs=0.03) and full == pytest.approx(1.0, abs=1e-6)


def test_a_sheared_font_has_its_shear_as_slant(tmp_path):
    shear = math.tan(math.radians(12))
    o = build_rect_font(str(tmp_path / "slant.otf"), rect_letters(), shear=shear)
    m = T.measure(o)
    assert m["slant"] == pytest.approx(12.0, abs=0.1)
    # a shear keeps horizontal runs: the stem and the width do not change
    assert m["stem"] == pytest.approx(0.1, abs=1.5e-3) and m["width"] == pytest.approx(0.8, abs=6e-3)
    back = T.measure(build_rect_font(str(tmp_path / "back.otf"), rect_letters(), shear=-shear))
    assert back["slant"] == pytest.approx(-12.0, abs=0.1)


def test_missing_letters_give_nan_not_errors(tmp_path):
    o = build_rect_font(str(tmp_path / "rect.otf"), rect_letters())
    empty = T.measure({})
    assert set(empty) == set(T.TRAITS) and all(math.isnan(v) for v in empty.values())
    only_o = T.measure({"o": o["o"], "x": [], "H": []})  # empty outlines count as missing
    assert only_o["thickness"] == pytest.approx(0.04, abs=1e-3)
    assert math.isnan(only_o["stem"]) and math.isnan(only_o["x_height"]) and math.isnan(only_o["width"])
    assert math.isnan(only_o["contrast"]) and math.isnan(only_o["slant"]) and math.isnan(only_o["serif"])
    # without x z v w y u the x-height, and all that needs it, cannot be said
    no_x = {c: v for c, v in o.items() if c not in T.X_LETTERS}
    m = T.measure(no_x)
    assert math.isnan(m["x_height"]) and math.isnan(m["weight"]) and math.isnan(m["width"])
    assert m["stem"] == pytest.approx(0.1, abs=1e-3)
    errs = T.errors(m, T.measure(o))
    assert math.isnan(errs["x_height"]) and errs["stem"] == pytest.approx(0, abs=1e-9)


def test_dejavu_metrics_in_em(dejavu):
    """DejaVu Sans: x-height 1120 and cap height 1493 of 2048 units, I's stem 202."""
    s = dejavu["DejaVuSans"]
    assert s["x_height"] == pytest.approx(1120 / 2048, abs=2e-3)
    assert s["cap_height"] == pytest.approx(1493 / 2048, abs=2e-3)
    assert s["stem"] == pytest.approx(202 / 2048, abs=3e-3)
    assert 0.05 < s["thickness"] < s["stem"]
    assert s["slant"] == pytest.approx(0, abs=0.1)


def test_dejavu_serif_sans_bold_oblique_condensed(dejavu):
    sans, serif, bold = dejavu["DejaVuSans"], dejavu["DejaVuSerif"], dejavu["DejaVuSans-Bold"]
    oblique, condensed = dejavu["DejaVuSans-Oblique"], dejavu["DejaVuSansCondensed"]
    assert serif["serif"] > 0.8 and sans["serif"] < 0.05  # serif presence
    assert serif["contrast"] > sans["contrast"] + 0.3  # a serif's hairlines
    assert bold["stem"] > 1.7 * sans["stem"] and bold["weight"] > 1.7 * sans["weight"]
    assert bold["darkness"] > sans["darkness"] + 0.1
    assert 10.5 <= oblique["slant"] <= 12.0 and abs(sans["slant"]) < 0.1  # DejaVu Sans Oblique: 11°
    assert oblique["stem"] == pytest.approx(sans["stem"], abs=2e-3)
    assert oblique["width"] == pytest.approx(sans["width"], rel=0.02)  # a shear is not a wider font
    assert condensed["width"] < 0.93 * sans["width"]
    assert condensed["x_height"] == pytest.approx(sans["x_height"], abs=1e-3)
    assert np.isfinite(list(sans.values())).all()
