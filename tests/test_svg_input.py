"""Reference glyphs from SVG files: reading, refusing, placing on the canvas."""
import math
import time

import numpy as np
import pytest
from fontTools.fontBuilder import FontBuilder
from fontTools.pens.areaPen import AreaPen
from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.svgPathPen import SVGPathPen
from fontTools.pens.transformPen import TransformPen
from fontTools.pens.ttGlyphPen import TTGlyphPen
from fontTools.ttLib import TTFont
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from model.outline.fonts import open_font
from model.outline.glyph import (CANVAS_EM, TOP_EM, GlyphError, OutlinePen, command_count, draw_outline, encode,
                         path_data, render, signed_area, svg_document)
from model.outline.svg import (CAP_EM, XHEIGHT_EM, char_from_filename, load_svg, outline_bounds, read_svg_glyphs,
                             read_svg_outline)
from model.synthesis.references import from_svg

NS = 'xmlns="http://www.w3.org/2000/svg"'
BASELINE = TOP_EM / CANVAS_EM  # canvas y of the baseline


def svg(body: str, attrs: str = 'viewBox="0 0 1000 1000"') -> bytes:
    return f'<svg {NS} {attrs}>{body}</svg>'.encode()


def area(outline) -> float:
    """Exact signed area (cubics integrated, not flattened)."""
    pen = AreaPen()
    draw_outline(outline, pen)
    return pen.value


def transformed(outline, matrix):
    pen = OutlinePen()
    draw_outline(outline, TransformPen(pen, matrix))
    return pen.outline()


def box_aligned(outline, height=0.8):
    """The outline scaled and moved so its box is centred with a fixed height: compares shapes
    while ignoring placement."""
    x0, y0, x1, y1 = outline_bounds(outline)
    k = height / (y1 - y0)
    return transformed(outline, (k, 0, 0, k, 0.5 - k * (x0 + x1) / 2, 0.5 - k * (y0 + y1) / 2))


def iou(a, b) -> float:
    a, b = a > 0.5, b > 0.5
    return (a & b).sum() / max((a | b).sum(), 1)


@pytest.fixture(scope="module")
def dejavu(dejavu_sans):
    return open_font(dejavu_sans)[0]


def font_editor_svg(outline, viewbox="-600 -900 1200 1200"):
    """A glyph as a font editor exports it: font units (1000/em), y up, flipped by a group
    transform, in a viewBox of its own."""
    # canvas → font units: x in em * 1000 around the canvas centre, y up from the baseline
    units = transformed(outline, (1200, 0, 0, -1200, -600, 900))
    return svg(f'<g transform="scale(1,-1)"><path d="{path_data(units)}"/></g>', f'viewBox="{viewbox}"')


# ---------------------------------------------------------------------------- round trips


def test_project_svg_reads_back_exactly(dejavu):
    original = dejavu.outline("A")
    got = read_svg_glyphs([("A_.svg", svg_document(path_data(original)).encode())])
    assert list(got.outlines) == ["A"]
    assert command_count(got.outlines["A"]) == command_count(original)
    im = render([path_data(original), path_data(got.outlines["A"])], 128)
    assert np.abs(im[0] - im[1]).mean() < 1e-3
    assert any("canvas" in n for n in got.notes)
    encode(got.outlines["A"])  # the result is a valid tensor source


@pytest.mark.parametrize("char", ["A", "g", "o", "h"])
def test_font_letter_in_foreign_coordinates_is_placed(dejavu, char):
    original = dejavu.outline(char)
    got = read_svg_glyphs([(f"{char}.svg" if char.islower() else f"{char}_.svg", font_editor_svg(original))])
    out = got.outlines[char]
    assert command_count(out) == command_count(original)
    im = render([path_data(box_aligned(original)), path_data(box_aligned(out))], 128)
    assert iou(im[0], im[1]) > 0.97
    # placement: the size comes from typical proportions (DejaVu's x-height is large, so its
    # lowercase comes out smaller), the baseline lands near the canvas baseline even for a
    # descender letter, and the letter is centred
    o0, o1 = outline_bounds(original), outline_bounds(out)
    k = (o1[3] - o1[1]) / (o0[3] - o0[1])
    assert 0.85 < k < 1.05
    baseline_after = o1[1] + (BASELINE - o0[1]) * k
    assert abs(baseline_after - BASELINE) * CANVAS_EM < 0.03
    assert abs((o1[0] + o1[2]) / 2 - 0.5) < 1e-6
    assert 0.3 < got.advances[char] < 1.0


def test_references_in_one_coordinate_system_keep_relative_sizes(dejavu):
    chars = "Hogd"
    items = [(f"{c}_.svg" if c.isupper() else f"{c}.svg", font_editor_svg(dejavu.outline(c))) for c in chars]
    got = read_svg_glyphs(items)
    assert any("common" in n for n in got.notes)
    # one transform for all: every outline is the original under the same scale and shift
    ks, shifts = [], []
    for c in chars:
        o0, o1 = outline_bounds(dejavu.outline(c)), outline_bounds(got.outlines[c])
        k = (o1[3] - o1[1]) / (o0[3] - o0[1])
        ks.append(k)
        shifts.append(o1[3] - o0[3] * k)
    assert max(ks) / min(ks) < 1.001
    assert max(shifts) - min(shifts) < 1e-4


def test_half_height_o_beside_H_becomes_x_height_against_cap_height():
    h = '<path d="M100 100 H200 V450 H500 V100 H600 V800 H500 V550 H200 V800 H100 Z"/>'
    # an o exactly half as tall as the H, on the same baseline (y = 800)
    o = '<path d="M350 450 A175 175 0 1 0 350.01 450 Z M350 500 A125 125 0 1 1 349.99 500 Z" fill-rule="evenodd"/>'
    shared = [("H_.svg", svg(h)), ("o.svg", svg(o))]
    got = read_svg_glyphs(shared)
    hh = outline_bounds(got.outlines["H"])
    ob = outline_bounds(got.outlines["o"])
    assert (ob[3] - ob[1]) / (hh[3] - hh[1]) == pytest.approx(0.5, abs=0.01)
    assert ob[3] == pytest.approx(hh[3], abs=1e-6)  # same baseline
    # the common scale lies between the per-letter estimates (H alone: 0.70 em tall; o alone:
    # 0.52 em, which would make the H 1.04 em)
    cap = (hh[3] - hh[1]) * CANVAS_EM
    assert CAP_EM < cap < 1.04
    # in separate coordinate systems each letter is sized by its own kind
    apart = read_svg_glyphs([("H_.svg", svg(h)), ("o.svg", svg(o, 'viewBox="0 0 900 1000"'))])
    hh = outline_bounds(apart.outlines["H"])
    ob = outline_bounds(apart.outlines["o"])
    assert (hh[3] - hh[1]) * CANVAS_EM == pytest.approx(CAP_EM, abs=1e-6)
    assert (ob[3] - ob[1]) * CANVAS_EM == pytest.approx(XHEIGHT_EM + 0.02, abs=1e-3)
    assert hh[3] == pytest.approx(BASELINE, abs=1e-9)


# ------------------------------------------------------------------------------ geometry


def test_shapes_under_nested_transforms_in_an_odd_viewbox():
    doc = svg(
        '<g transform="translate(100 200)">'
        '  <g transform="scale(2)">'
        '    <rect x="0" y="0" width="100" height="400"/>'  # → x 100..300, y 200..1000
        '    <circle cx="300" cy="100" r="50"/>'  # → centre (700, 400), r 100
        '  </g>'
        # a 200 × 100 triangle sheared (area kept) and moved by a matrix → (900..1100, 800..900)
        '  <polygon points="0,0 200,0 0,100" transform="matrix(1 0 0 1 800 600) skewX(30)"/>'
        '</g>',
        'width="10cm" height="15cm" viewBox="-500 -300 2000 3000"')
    raw = read_svg_outline(doc, "H_.svg")
    assert len(raw.outline) == 3
    x0, y0, x1, y1 = raw.bounds
    assert (x0, y0, x1, y1) == pytest.approx((100, 200, 1100, 1000), abs=1e-6)
    areas = sorted(abs(area([c])) for c in raw.outline)
    assert areas == pytest.approx(sorted([200 * 800, math.pi * 100**2, 200 * 100 / 2]), rel=0.01)

    got = read_svg_glyphs([("H_.svg", doc)])
    out = got.outlines["H"]
    b = outline_bounds(out)
    s = (b[3] - b[1]) / (y1 - y0)  # canvas units per SVG unit
    assert (b[3] - b[1]) * CANVAS_EM == pytest.approx(CAP_EM)
    assert b[3] == pytest.approx(BASELINE)
    assert (b[0] + b[2]) / 2 == pytest.approx(0.5)
    assert (b[2] - b[0]) == pytest.approx((x1 - x0) * s)
    assert abs(area(out)) == pytest.approx(sum(areas) * s * s, rel=1e-3)
    assert got.advances["H"] == pytest.approx((b[2] - b[0]) * CANVAS_EM + 0.09, abs=1e-3)
    placed = [n for n in got.notes if "placed" in n]
    assert placed and placed[0].startswith("H_.svg: 'H' placed by bounding box; baseline at the bottom; "
                                           "scale from cap height 0.70 em")


def test_stretched_and_nested_viewports():
    stretched = read_svg_outline(svg('<rect x="10" y="10" width="10" height="10"/>',
                                     'viewBox="0 0 100 100" width="200" height="100" preserveAspectRatio="none"'))
    x0, y0, x1, y1 = stretched.bounds
    assert (x1 - x0) / (y1 - y0) == pytest.approx(2.0)
    # a nested <svg> maps its own viewBox (0..1) onto its 300 × 300 box at (100, 50)
    nested = read_svg_outline(svg('<svg x="100" y="50" width="300" height="300" viewBox="0 0 1 1">'
                                  '<rect width="1" height="0.5"/></svg>'))
    assert nested.bounds == pytest.approx((100, 50, 400, 200))


def test_rounded_rect_ellipse_and_every_path_command():
    rounded = read_svg_outline(svg('<rect x="10" y="20" width="300" height="200" rx="40" ry="20"/>'))
    assert abs(area(rounded.outline)) == pytest.approx(300 * 200 - (4 - math.pi) * 40 * 20, rel=2e-3)
    ellipse = read_svg_outline(svg('<ellipse cx="200" cy="200" rx="150" ry="50"/>'))
    assert abs(area(ellipse.outline)) == pytest.approx(math.pi * 150 * 50, rel=2e-3)
    # the same square and circle in relative, shorthand and arc commands
    square = read_svg_outline(svg('<path d="m100 100 h200 v200 h-200 z"/>'))
    assert square.bounds == pytest.approx((100, 100, 300, 300))
    arcs = read_svg_outline(svg('<path d="M200 100 a100 100 0 1 1 0 200 A100 100 0 1 1 200 100 Z"/>'))
    assert abs(area(arcs.outline)) == pytest.approx(math.pi * 100**2, rel=2e-3)
    assert arcs.bounds == pytest.approx((100, 100, 300, 300), abs=1e-6)
    smooth = read_svg_outline(svg('<path d="M0 0 Q50 -50 100 0 T200 0 S250 100 200 100 c-50 0 -100 50 -200 0 Z"/>'))
    assert smooth.bounds[0] == pytest.approx(0) and smooth.bounds[2] >= 200
    lines = read_svg_outline(svg('<polyline points="0 0 100 0 100 100"/>'))  # filled, so closed
    assert abs(area(lines.outline)) == pytest.approx(5000)


def test_use_draws_defs_once_and_defs_alone_draw_nothing():
    defs = ('<defs><path id="bar" d="M0 0 H100 V500 H0 Z"/>'
            '<clipPath id="c"><rect width="1000" height="1000"/></clipPath></defs>')
    got = read_svg_outline(svg(defs + '<use href="#bar" x="300"/><use xlink:href="#bar" x="600" '
                               'xmlns:xlink="http://www.w3.org/1999/xlink" transform="translate(0 100)"/>'))
    assert len(got.outline) == 2
    assert got.bounds == pytest.approx((300, 0, 700, 600))
    with pytest.raises(GlyphError) as e:
        read_svg_outline(svg(defs))
    assert e.value.reason == "empty-glyph"


def test_inkscape_export_reads_only_the_visible_fill():
    doc = b"""<?xml version="1.0" encoding="UTF-8" standalone="no"?>
<svg xmlns:dc="http://purl.org/dc/elements/1.1/" xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"
   xmlns:svg="http://www.w3.org/2000/svg" xmlns="http://www.w3.org/2000/svg"
   xmlns:sodipodi="http://sodipodi.sourceforge.net/DTD/sodipodi-0.dtd"
   xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape"
   width="210mm" height="297mm" viewBox="0 0 210 297" version="1.1" id="svg8"
   inkscape:version="1.0" sodipodi:docname="a.svg">
  <defs id="defs2"><style>.ink{fill:#231f20}.ghost{fill:none;stroke:#000}</style></defs>
  <sodipodi:namedview id="base" pagecolor="#ffffff" inkscape:zoom="0.35" showgrid="false"/>
  <metadata id="metadata5"><rdf:RDF><dc:format>image/svg+xml</dc:format></rdf:RDF></metadata>
  <g inkscape:label="Sketch" inkscape:groupmode="layer" id="layer2" style="display:none">
    <rect x="0" y="0" width="210" height="297" style="fill:#ff0000"/>
  </g>
  <g inkscape:label="Layer 1" inkscape:groupmode="layer" id="layer1" transform="translate(-10,20)">
    <rect class="ghost" x="20" y="20" width="150" height="150"/>
    <path class="ink" d="M 50,50 H 150 V 200 H 50 Z" sodipodi:nodetypes="ccccc"/>
    <text x="10" y="10">a</text>
  </g>
</svg>"""
    raw = read_svg_outline(doc, "a.svg")
    assert raw.bounds == pytest.approx((40, 70, 140, 220))
    text = " ".join(raw.notes)
    assert "stroked-only" in text and "hidden" in text and "text" in text


def test_illustrator_doctype_and_css_classes_are_accepted():
    doc = b"""<?xml version="1.0" encoding="utf-8"?>
<!-- Generator: Adobe Illustrator 24.0.0, SVG Export Plug-In . SVG Version: 6.00 Build 0)  -->
<!DOCTYPE svg PUBLIC "-//W3C//DTD SVG 1.1//EN" "http://www.w3.org/Graphics/SVG/1.1/DTD/svg11.dtd">
<svg version="1.1" id="Layer_1" xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink"
   x="0px" y="0px" viewBox="0 0 500 500" style="enable-background:new 0 0 500 500;" xml:space="preserve">
<style type="text/css">
	.st0{fill:#1A1A1A;}
	.st1{fill:#FFFFFF;}
</style>
<rect x="0" y="0" width="500" height="500" fill="#f0e0d0"/>
<circle class="st0" cx="250" cy="250" r="200"/>
<circle class="st1" cx="250" cy="250" r="100"/>
</svg>"""
    raw = read_svg_outline(doc, "o.svg")
    # background ignored, white counter cut out of the black disc
    assert raw.bounds == pytest.approx((50, 50, 450, 450), abs=1e-3)
    assert abs(area(raw.outline)) == pytest.approx(math.pi * (200**2 - 100**2), rel=3e-3)
    assert any("background" in n for n in raw.notes)
    assert any("white" in n for n in raw.notes)


def test_evenodd_o_keeps_its_hole():
    # two circles drawn in the same direction: only evenodd leaves the counter empty
    d = ("M500 100 A400 400 0 1 1 499.9 100 Z M500 300 A200 200 0 1 1 499.9 300 Z")
    for attrs in ('fill-rule="evenodd"', 'style="fill-rule:evenodd"'):
        raw = read_svg_outline(svg(f'<path d="{d}" {attrs}/>'))
        assert signed_area(raw.outline[0]) * signed_area(raw.outline[1]) < 0  # now opposite directions
        got = read_svg_glyphs([("O_.svg", svg(f'<path d="{d}" {attrs}/>'))])
        assert any("evenodd" in n for n in got.notes)
        img = render([path_data(got.outlines["O"])], 64)[0]
        b = outline_bounds(got.outlines["O"])
        cx, cy = int((b[0] + b[2]) / 2 * 64), int((b[1] + b[3]) / 2 * 64)
        ring_x = int((b[0] + (b[2] - b[0]) * 0.125) * 64)  # halfway through the ring's thickness
        assert img[cy, cx] < 0.05, "the counter of the O is filled"
        assert img[cy, ring_x] > 0.95, "the ring of the O is empty"
    nonzero = read_svg_glyphs([("O_.svg", svg(f'<path d="{d}"/>'))])
    img = render([path_data(nonzero.outlines["O"])], 64)[0]
    b = outline_bounds(nonzero.outlines["O"])
    assert img[int((b[1] + b[3]) / 2 * 64), int((b[0] + b[2]) / 2 * 64)] > 0.95  # nonzero fills the centre


# ------------------------------------------------------------------------------ refusals


def reason_of(data, name="x.svg", **kw):
    with pytest.raises(GlyphError) as e:
        read_svg_outline(data, name, **kw)
    assert "\n" not in str(e.value) and name in str(e.value)
    return e.value.reason


def test_billion_laughs_is_refused_fast():
    ents = '<!ENTITY lol "lol">' + "".join(
        f'<!ENTITY lol{i} "{"&lol%s;" % (i - 1 if i > 1 else "") * 10}">' for i in range(1, 10))
    doc = f'<?xml version="1.0"?><!DOCTYPE svg [{ents}]><svg {NS}><text>&lol9;</text></svg>'
    t = time.perf_counter()
    assert reason_of(doc.encode()) == "hostile-svg"
    assert time.perf_counter() - t < 0.5


def test_external_entities_are_refused():
    xxe = (f'<?xml version="1.0"?><!DOCTYPE svg [<!ENTITY xxe SYSTEM "file:///etc/passwd">]>'
           f'<svg {NS}><text>&xxe;</text></svg>')
    with pytest.raises(GlyphError) as e:
        read_svg_outline(xxe.encode(), "x.svg")
    assert e.value.reason == "hostile-svg" and "/etc/passwd" in str(e.value)
    param = (f'<?xml version="1.0"?><!DOCTYPE svg [<!ENTITY % p SYSTEM "http://evil.example/x.dtd"> %p;]>'
             f'<svg {NS}/>')
    assert reason_of(param.encode()) == "hostile-svg"
    outside_dtd = f'<!DOCTYPE svg SYSTEM "file:///etc/passwd"><svg {NS}/>'
    assert reason_of(outside_dtd.encode()) == "hostile-svg"


def test_files_over_the_limit_are_refused_before_reading(tmp_path):
    big = tmp_path / "A_.svg"
    with open(big, "wb") as f:
        f.write(b"<svg " + NS.encode() + b">")
        f.truncate(50_000_000)  # sparse: 50 MB on paper, nothing written
    t = time.perf_counter()
    with pytest.raises(GlyphError) as e:
        read_svg_glyphs([big])
    assert e.value.reason == "too-large" and "50.0 MB" in str(e.value)
    with pytest.raises(GlyphError) as e:
        load_svg(big, max_bytes=100_000_000)  # within a raised limit it is read, and found not to be SVG
    assert e.value.reason == "bad-svg"
    assert reason_of(b" " * 50_000_000) == "too-large"
    assert time.perf_counter() - t < 3.0
    small = svg('<rect width="10" height="10"/>')
    assert reason_of(small, max_bytes=len(small) - 1) == "too-large"


@pytest.mark.parametrize("data,reason", [
    (b"This is a note about the letter A, not a drawing.\n", "not-svg"),
    (b"", "not-svg"),
    (b'<?xml version="1.0"?><note><to>A</to></note>', "not-svg"),
    (b'<!DOCTYPE html><html><body><svg></svg></body></html>', "not-svg"),
    (b"\x1f\x8b\x08\x00compressed", "not-svg"),
    (b'<svg xmlns="http://www.w3.org/2000/svg"><path d="M0 0 L10 10"></svg>', "bad-svg"),
    (svg('<path d="M0 0 L10 oops Z"/>'), "bad-svg"),
    (svg('<path d="L10 10 Z"/>'), "bad-svg"),
    (svg('<rect width="10" height="10" transform="spin(3)"/>'), "bad-svg"),
    (svg('<rect width="ten" height="10"/>'), "bad-svg"),
    (svg('<rect width="10" height="10"/>', 'viewBox="0 0 0 10"'), "bad-svg"),
    (svg('<line x1="0" y1="0" x2="500" y2="500" stroke="black" stroke-width="40"/>'), "empty-glyph"),
    (svg('<path d="M0 0 L500 0 L900 0 Z"/>'), "empty-glyph"),
    (svg('<circle cx="50" cy="50" r="40" fill="white"/>'), "empty-glyph"),
    (svg('<g id="a"><use href="#a"/></g>'), "bad-svg"),
    (svg("<g>" * 300 + '<rect width="10" height="10"/>' + "</g>" * 300), "hostile-svg"),
])
def test_bad_documents_raise_glyph_errors(data, reason):
    assert reason_of(data) == reason


def test_stroked_line_says_why_it_is_empty():
    with pytest.raises(GlyphError) as e:
        read_svg_glyphs([("l.svg", svg('<line x1="0" y1="0" x2="0" y2="500" stroke="black"/>'
                                       '<path d="M0 0 H10 V10 Z" fill="none" stroke="black"/>'))])
    assert e.value.reason == "empty-glyph" and "stroked" in str(e.value)


def test_use_bomb_is_refused():
    levels = ['<path id="l0" d="M0 0 H1 V1 Z"/>']
    for i in range(1, 12):
        levels.append(f'<g id="l{i}">' + f'<use href="#l{i - 1}"/>' * 8 + "</g>")
    doc = svg("<defs>" + "".join(levels) + '</defs><use href="#l11"/>')
    t = time.perf_counter()
    assert reason_of(doc) == "too-large"
    assert time.perf_counter() - t < 5.0


def test_unknown_and_duplicate_letters(tmp_path):
    rect = svg('<rect width="10" height="10"/>')
    with pytest.raises(GlyphError) as e:
        read_svg_glyphs([("drawing.svg", rect)])
    assert e.value.reason == "unknown-char"
    assert list(read_svg_glyphs([("drawing.svg", rect)], chars=["I"]).outlines) == ["I"]
    with pytest.raises(GlyphError) as e:
        read_svg_glyphs([("a.svg", rect), ("glyph-a.svg", rect)])
    assert e.value.reason == "duplicate-char"
    with pytest.raises(GlyphError) as e:
        read_svg_glyphs([("missing.svg", str(tmp_path / "missing.svg"))], chars=["m"])
    assert e.value.reason == "unreadable"


_SEED_DOC = svg('<g transform="rotate(10 50 50)"><rect x="1" y="2" width="30" height="40" rx="3"/>'
                '<path d="M10 10 q20 -5 30 10 t10 20 a5 8 10 0 1 -40 0z" fill-rule="evenodd"/></g>')


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_mangled_documents_only_ever_raise_glyph_errors(data):
    doc = bytearray(_SEED_DOC)
    for _ in range(data.draw(st.integers(1, 4))):
        i = data.draw(st.integers(0, len(doc) - 1))
        doc[i:i + data.draw(st.integers(0, 3))] = data.draw(st.binary(max_size=3))
    try:
        read_svg_outline(bytes(doc), "m.svg")
    except GlyphError:
        pass


# --------------------------------------------------------------------------------- names


@pytest.mark.parametrize("name,char", [
    ("A_.svg", "A"), ("a.svg", "a"), ("A.svg", "A"), ("/tmp/refs/Q_.svg", "Q"), ("uni0041.svg", "A"),
    ("u0067.svg", "g"), ("glyph-A.svg", "A"), ("MyFont-Bold_g.svg", "g"), ("ampersand.svg", "&"),
    ("A.ss01.svg", "A"), ("b.SVG", "b"), ("drawing.svg", None), ("f_i.svg", None), ("", None),
])
def test_char_from_filename(name, char):
    assert char_from_filename(name) == char


# ------------------------------------------------------- em boxes and sets in shared units


def units_font(path, source, upm=1000, ascent=750, descent=250, chars="ABHabgo") -> str:
    """A TrueType font of DejaVu's letters redrawn on another em with other vertical metrics."""
    src = TTFont(source)
    gs, cmap, k = src.getGlyphSet(), src.getBestCmap(), upm / src["head"].unitsPerEm
    order, glyphs, metrics, out_cmap = [".notdef"], {".notdef": TTGlyphPen(None).glyph()}, {".notdef": (upm // 2, 0)}, {}
    for c in chars:
        name = "u_" + c if c.isupper() else c
        pen = TTGlyphPen(None)
        gs[cmap[ord(c)]].draw(TransformPen(pen, (k, 0, 0, k, 0, 0)))
        order.append(name)
        glyphs[name] = pen.glyph()
        metrics[name] = (round(src["hmtx"][cmap[ord(c)]][0] * k), 0)
        out_cmap[ord(c)] = name
    fb = FontBuilder(upm, isTTF=True)
    fb.setupGlyphOrder(order)
    fb.setupCharacterMap(out_cmap)
    fb.setupGlyf(glyphs)
    fb.setupHorizontalMetrics(metrics)
    fb.setupHorizontalHeader(ascent=ascent, descent=-descent)
    fb.setupNameTable({"familyName": "Units Test", "styleName": "Regular"})
    fb.setupOS2(sTypoAscender=ascent, sTypoDescender=-descent, usWinAscent=ascent, usWinDescent=descent)
    fb.setupPost()
    fb.save(str(path))
    return str(path)


class Exporter:
    """A font's glyphs in font units, written the ways editors and drawing tools write them."""

    def __init__(self, path):
        self.font = TTFont(path)
        self.gs, self.cmap = self.font.getGlyphSet(), self.font.getBestCmap()
        self.upm = self.font["head"].unitsPerEm
        self.ascent, self.descent = self.font["hhea"].ascent, -self.font["hhea"].descent

    def path(self, char, matrix=(1, 0, 0, -1, 0, 0)):
        pen, bounds = SVGPathPen(self.gs), BoundsPen(self.gs)
        self.gs[self.cmap[ord(char)]].draw(TransformPen(pen, matrix))
        self.gs[self.cmap[ord(char)]].draw(TransformPen(bounds, matrix))
        return pen.getCommands(), bounds.bounds

    def advance(self, char):
        return self.font["hmtx"][self.cmap[ord(char)]][0]

    def em_box(self, char):  # y down, baseline at y = 0
        d, _ = self.path(char)
        return svg(f'<path d="{d}"/>', f'viewBox="0 {-self.ascent} {self.advance(char)} {self.upm}"')

    def fontforge(self, char):  # y up under a flip at the ascender, as FontForge's _ExportSVG writes
        d, b = self.path(char, (1, 0, 0, 1, 0, 0))
        vb = f"{math.floor(min(0, b[0]))} {math.floor(min(b[1], -self.descent))} {self.advance(char)} {self.upm}"
        return svg(f'<g transform="matrix(1 0 0 -1 0 {self.ascent})"><path fill="currentColor" d="{d}"/></g>',
                   f'version="1.1" viewBox="{vb}"')

    def em_page(self, char):  # the em as a page, y = 0 on the ascender line (FontForge's import convention)
        d, _ = self.path(char, (1, 0, 0, -1, 0, self.ascent))
        return svg(f'<path d="{d}"/>', f'width="{self.advance(char)}" height="{self.upm}" '
                                       f'viewBox="0 0 {self.advance(char)} {self.upm}"')

    def drawing(self, char, rebased=False, margin=0.05):  # the glyph's box plus a margin, in font units
        d, b = self.path(char)
        m = margin * self.upm
        x, y, w, h = b[0] - m, b[1] - m, b[2] - b[0] + 2 * m, b[3] - b[1] + 2 * m
        if rebased:
            return svg(f'<g transform="translate({-x} {-y})"><path d="{d}"/></g>',
                       f'width="{w}" height="{h}" viewBox="0 0 {w} {h}"')
        return svg(f'<path d="{d}"/>', f'width="{w}" height="{h}" viewBox="{x} {y} {w} {h}"')


def fname(c):
    return f"{c}_.svg" if c.isupper() else f"{c}.svg"


def l1_against_font(face, got, chars, size=256):
    im = render([path_data(face.outline(c)) for c in chars] + [path_data(got.outlines[c]) for c in chars], size)
    return [float(np.abs(im[i] - im[len(chars) + i]).mean()) for i in range(len(chars))]


@pytest.fixture(scope="module")
def upm1000(tmp_path_factory, dejavu_sans):
    return units_font(tmp_path_factory.mktemp("units") / "Units-Regular.ttf", dejavu_sans)


@pytest.mark.parametrize("which", ["dejavu", "upm1000"])
@pytest.mark.parametrize("style", ["em_box", "fontforge"])
def test_em_box_exports_are_placed_exactly(which, style, dejavu_sans, upm1000):
    path = dejavu_sans if which == "dejavu" else upm1000
    face, ex = open_font(path)[0], Exporter(path)
    chars = "Agab"
    assert len({ex.advance(c) for c in chars}) >= 3  # several widths, one coordinate system
    got = read_svg_glyphs([(fname(c), getattr(ex, style)(c)) for c in chars])
    assert max(l1_against_font(face, got, chars)) < 1e-3
    for c in chars:
        assert got.advances[c] == pytest.approx(face.advance(c), abs=1e-3)
    text = " ".join(got.notes)
    assert "em-box exports" in text and f"1 em = {ex.upm} units" in text
    assert ("y up under a flip" in text) == (style == "fontforge")
    assert ("baseline at y = 0" in text) == (style == "em_box")


def test_one_em_box_export_alone_is_placed_exactly(upm1000):
    face, ex = open_font(upm1000)[0], Exporter(upm1000)
    got = read_svg_glyphs([("g.svg", ex.fontforge("g"))])
    assert l1_against_font(face, got, "g")[0] < 1e-3
    assert got.advances["g"] == pytest.approx(face.advance("g"), abs=1e-3)


def test_em_box_advances_reach_the_references(dejavu_sans):
    face, ex = open_font(dejavu_sans)[0], Exporter(dejavu_sans)
    refs = from_svg([(fname(c), ex.fontforge(c)) for c in "ABab"], None, 50)
    for c in "ABab":
        assert refs.advances[c] == pytest.approx(face.advance(c), abs=1e-3)


def test_em_page_reads_the_em_and_fits_one_baseline(upm1000):
    face, ex = open_font(upm1000)[0], Exporter(upm1000)
    chars = "ABab"
    got = read_svg_glyphs([(fname(c), ex.em_page(c)) for c in chars])
    assert "one baseline fitted for the set" in " ".join(got.notes)
    for c in chars:  # the em is read: every letter exactly the font's size, with its advance
        o0, o1 = outline_bounds(face.outline(c)), outline_bounds(got.outlines[c])
        assert (o1[3] - o1[1]) == pytest.approx(o0[3] - o0[1], rel=1e-6)
        assert got.advances[c] == pytest.approx(face.advance(c), abs=1e-3)
    assert max(l1_against_font(face, got, chars)) < 0.01  # the baseline alone is fitted


@pytest.mark.parametrize("which", ["dejavu", "upm1000"])
def test_drawing_tool_set_keeps_relative_sizes_and_a_shared_baseline(which, dejavu_sans, upm1000):
    path = dejavu_sans if which == "dejavu" else upm1000
    face, ex = open_font(path)[0], Exporter(path)
    chars = "ABabg"
    got = read_svg_glyphs([(fname(c), ex.drawing(c)) for c in chars])
    assert any("same coordinate system" in n and "one common placement" in n for n in got.notes)
    font = {c: outline_bounds(face.outline(c)) for c in chars}
    placed = {c: outline_bounds(got.outlines[c]) for c in chars}
    height = {c: (b[3] - b[1]) for c, b in placed.items()}
    ratio_font = (font["A"][3] - font["A"][1]) / (font["a"][3] - font["a"][1])
    assert height["A"] / height["a"] == pytest.approx(ratio_font, rel=0.02)
    k = height["A"] / (font["A"][3] - font["A"][1])  # one scale for all
    for c in chars:
        assert height[c] / (font[c][3] - font[c][1]) == pytest.approx(k, rel=1e-6)
        # one baseline: every bottom where the font has it relative to A's, under that scale
        assert placed[c][3] - placed["A"][3] == pytest.approx(k * (font[c][3] - font["A"][3]), abs=1e-6)
    # drawn in font units (the fitted em lands near the font's unitsPerEm): the scale is the font's
    assert k == pytest.approx(1.0, abs=1e-6)
    assert any("a usual unitsPerEm" in n for n in got.notes)
    assert placed["A"][3] == pytest.approx(BASELINE, abs=0.01 / CANVAS_EM)  # A stands on the fitted baseline


def test_artboard_set_keeps_relative_sizes_but_not_a_baseline(dejavu_sans):
    face, ex = open_font(dejavu_sans)[0], Exporter(dejavu_sans)
    chars = "ABab"
    got = read_svg_glyphs([(fname(c), ex.drawing(c, rebased=True)) for c in chars])
    assert any("do not agree on a baseline" in n for n in got.notes)
    font = {c: outline_bounds(face.outline(c)) for c in chars}
    placed = {c: outline_bounds(got.outlines[c]) for c in chars}
    ks = [(placed[c][3] - placed[c][1]) / (font[c][3] - font[c][1]) for c in chars]
    assert max(ks) / min(ks) == pytest.approx(1.0, abs=1e-6)
    for c in chars:  # each on its own baseline: where its letter usually stands
        assert abs(placed[c][3] - font[c][3]) * CANVAS_EM < 0.02


def test_unrelated_units_fall_back_to_one_by_one_with_a_note(dejavu_sans):
    ex = Exporter(dejavu_sans)
    d_a, b_a = ex.path("A")
    d_o, b_o = ex.path("o")
    # A in millimetres (0.1 mm per unit), o in pixels (one per unit): the scales are unrelated
    a = svg(f'<path d="{d_a}"/>', f'width="{(b_a[2] - b_a[0]) / 10}mm" height="{(b_a[3] - b_a[1]) / 10}mm" '
                                  f'viewBox="{b_a[0]} {b_a[1]} {b_a[2] - b_a[0]} {b_a[3] - b_a[1]}"')
    o = svg(f'<path d="{d_o}"/>', f'width="{b_o[2] - b_o[0]}" height="{b_o[3] - b_o[1]}" '
                                  f'viewBox="{b_o[0]} {b_o[1]} {b_o[2] - b_o[0]} {b_o[3] - b_o[1]}"')
    got = read_svg_glyphs([("A_.svg", a), ("o.svg", o)])
    assert any("unrelated units" in n for n in got.notes)
    ha = outline_bounds(got.outlines["A"])
    ho = outline_bounds(got.outlines["o"])
    assert (ha[3] - ha[1]) * CANVAS_EM == pytest.approx(CAP_EM, abs=1e-6)
    assert (ho[3] - ho[1]) * CANVAS_EM == pytest.approx(XHEIGHT_EM + 0.02, abs=1e-6)
    # the same two files in the same units are one set
    o_mm = o.replace(f'width="{b_o[2] - b_o[0]}" height="{b_o[3] - b_o[1]}"'.encode(),
                     f'width="{(b_o[2] - b_o[0]) / 10}mm" height="{(b_o[3] - b_o[1]) / 10}mm"'.encode())
    together = read_svg_glyphs([("A_.svg", a), ("o.svg", o_mm)])
    assert not any("unrelated units" in n for n in together.notes)
    assert any("same coordinate system" in n for n in together.notes)


def _em_to_canvas_matrix(scale, up_em):
    """The placement correction derived in em (x about the advance's middle, y above the
    baseline) and taken back to the canvas: canvas → em, × scale, + up, → canvas."""
    from fontTools.misc.transform import Transform

    to_em = Transform(CANVAS_EM, 0, 0, -CANVAS_EM, -0.5 * CANVAS_EM, BASELINE * CANVAS_EM)
    in_em = Transform(scale, 0, 0, scale, 0, up_em)
    return to_em.inverse().transform(in_em).transform(to_em)


@pytest.mark.parametrize("scale,up", [(1.25, -0.04), (0.8, 0.06)])
def test_a_hand_correction_scales_about_the_baseline_and_moves_the_set(upm1000, scale, up):
    face, ex = open_font(upm1000)[0], Exporter(upm1000)
    chars = "Agb"
    items = [(fname(c), ex.em_box(c)) for c in chars]
    plain, got = read_svg_glyphs(items), read_svg_glyphs(items, scale=scale, shift_em=up)
    m = _em_to_canvas_matrix(scale, up)
    for c in chars:
        pen = OutlinePen()
        draw_outline(face.outline(c), TransformPen(pen, m))
        want, have = render([path_data(pen.outline())], 256)[0], render([path_data(got.outlines[c])], 256)[0]
        assert np.abs(want - have).mean() < 1e-3, c
        assert got.advances[c] == pytest.approx(plain.advances[c] * scale, abs=1e-3)
    assert got.notes[-1] == (f"placement corrected by hand: every glyph scaled ×{scale:g} and moved "
                             f"{'up' if up > 0 else 'down'} {abs(up):g} em")
    assert read_svg_glyphs(items, scale=1.0, shift_em=0.0) == plain  # no correction, nothing changed


@pytest.mark.parametrize("scale,up,what", [(0.3, 0, "scale"), (2.5, 0, "scale"), (float("nan"), 0, "scale"),
                                           (1, 0.5, "shift"), (1, "x", "shift")])
def test_a_hand_correction_out_of_range_is_refused(scale, up, what):
    with pytest.raises(GlyphError) as e:
        read_svg_glyphs([("A_.svg", svg('<path d="M100 100H900V900H100Z"/>'))], scale=scale, shift_em=up)
    assert e.value.reason == "options" and what in str(e.value)


def test_the_placement_preview_stands_the_glyphs_on_its_baseline(upm1000):
    """The preview a person corrects the placement by: the H drawn at its place, its foot on
    the baseline guide; moved up 0.1 em, the ink goes up by as many pixels."""
    import io

    import cairosvg
    from PIL import Image

    from model.report.preview import PLACEMENT_GUIDES, placement_svg

    ex = Exporter(upm1000)
    size = 240
    rows = {}
    for up in (0.0, 0.1):
        got = read_svg_glyphs([("H_.svg", ex.em_box("H")), ("o.svg", ex.em_box("o"))], shift_em=up)
        doc = placement_svg(got.outlines, got.advances, "Ho", size=size)
        assert [g for g in PLACEMENT_GUIDES if f'data-guide="{g[0]}"' in doc] == list(PLACEMENT_GUIDES)
        assert doc.count('class="reference"') == 2 and doc.count('class="advance"') == 2
        im = np.asarray(Image.open(io.BytesIO(cairosvg.svg2png(bytestring=doc.encode()))).convert("L"))
        assert im.shape[0] == size
        ink = np.nonzero((im < 60).any(axis=1))[0]
        rows[up] = (ink.min(), ink.max())
    font_h = open_font(upm1000)[0].outline("H")
    top, bottom = outline_bounds(font_h)[1], outline_bounds(font_h)[3]
    assert rows[0.0][1] == pytest.approx(BASELINE * size, abs=1.5)  # foot on the baseline
    assert rows[0.0][0] == pytest.approx(top * size, abs=1.5) and bottom == pytest.approx(BASELINE, abs=1e-3)
    assert rows[0.0][1] - rows[0.1][1] == pytest.approx(0.1 / CANVAS_EM * size, abs=1.5)
