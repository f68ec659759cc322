"""OpenType export: a real CFF font that re-opens and draws what it was given."""
import numpy as np
from fontTools.pens.transformPen import TransformPen
from fontTools.ttLib import TTFont

from model.outline.charset import FULL, glyph_name
from model.outline.fonts import open_font
from model.outline.glyph import CHARS, render
from model.report.outline_quality import fontforge_counts
from model.outline.otf import build_otf, glyph_name as otf_glyph_name


def test_exported_font_reopens_and_draws_every_letter(tmp_path, dejavu_sans):
    face = open_font(dejavu_sans)[0]
    outlines = {c: face.outline(c) for c in CHARS}
    advances = {c: face.advance(c) for c in CHARS}
    path = build_otf(str(tmp_path / "font.otf"), outlines, advances, family="Roundtrip Sans")
    font = TTFont(path)
    assert "CFF " in font and font["name"].getDebugName(1) == "Roundtrip Sans"
    cmap = font.getBestCmap()
    assert all(ord(c) in cmap for c in CHARS) and 32 in cmap
    assert font["hhea"].ascent > 0 > font["hhea"].descent and font["OS/2"].sxHeight > 0
    again = open_font(path)[0]
    for c in CHARS:
        assert abs(again.advance(c) - advances[c]) < 1.5e-3
    a = render([again.direct_svg_path(c) for c in CHARS], 128)
    b = render([face.direct_svg_path(c) for c in CHARS], 128)
    assert (a.sum((1, 2)) > 20).all(), "a letter renders empty"
    assert np.abs(a - b).mean((1, 2)).max() < 0.01  # only integer rounding of CFF coordinates differs


def test_unicode_family_name(tmp_path, dejavu_sans):
    face = open_font(dejavu_sans)[0]
    outlines = {c: face.outline(c) for c in "Aa"}
    path = build_otf(str(tmp_path / "u.otf"), outlines, {c: face.advance(c) for c in "Aa"}, family="Mix λ 0.5 Ça")
    font = TTFont(path)
    assert font["name"].getDebugName(1) == "Mix λ 0.5 Ça"
    assert font["CFF "].cff.topDictIndex[0].FullName.startswith("Mix")


def test_full_character_set_maps_code_points_to_agl_names(tmp_path, dejavu_sans):
    """Digits and marks go in after the letters, named by the AGL and mapped from their code
    points; "0" read back from the font draws what it was given."""
    face = open_font(dejavu_sans)[0]
    outlines = {c: face.outline(c) for c in FULL}
    advances = {c: face.advance(c) for c in FULL}
    path = build_otf(str(tmp_path / "full.otf"), outlines, advances, family="Full Set")
    font = TTFont(path)
    cmap = font.getBestCmap()
    for c in FULL:
        assert cmap[ord(c)] == glyph_name(c), c
    assert [cmap[cp] for cp in range(0x30, 0x3A)] == ["zero", "one", "two", "three", "four", "five", "six",
                                                        "seven", "eight", "nine"]
    assert cmap[ord('"')] == "quotedbl" and cmap[ord(".")] == "period" and cmap[ord("&")] == "ampersand"
    drawn = [".notdef", "space", "uni00A0"] + [glyph_name(c) for c in FULL]
    assert font.getGlyphOrder()[:len(drawn)] == drawn  # then the composites its glyphs build (Ș ď ı …)
    again = open_font(path)[0]
    a = render([again.direct_svg_path(c) for c in "0.&\""], 128)
    b = render([face.direct_svg_path(c) for c in "0.&\""], 128)
    assert (a.sum((1, 2)) > 5).all(), "a digit or mark renders empty"
    assert np.abs(a - b).mean((1, 2)).max() < 0.01
    for c in "0/":
        assert abs(again.advance(c) - advances[c]) < 1.5e-3


def test_glyphs_outside_the_set_are_named_and_ordered_after_it(tmp_path, dejavu_sans):
    face = open_font(dejavu_sans)[0]
    outlines = {"é": face.outline("e"), "A": face.outline("A"), "0": face.outline("0")}  # é: any outline
    path = build_otf(str(tmp_path / "x.otf"), outlines, {c: 0.6 for c in outlines})
    font = TTFont(path)
    assert font.getGlyphOrder() == [".notdef", "space", "uni00A0", "A", "zero", "eacute"]
    assert font.getBestCmap()[ord("é")] == "eacute"
    assert otf_glyph_name("\u4e00") == "uni4E00"


def test_outer_contours_run_counter_clockwise_as_cff_wants(tmp_path, dejavu_sans):
    """PostScript outlines: the outer contour of every glyph counter-clockwise (positive area
    in font units, y up), counters the other way — the canvas's TrueType-like order reversed."""
    from fontTools.pens.areaPen import AreaPen
    from fontTools.pens.recordingPen import DecomposingRecordingPen

    face = open_font(dejavu_sans)[0]
    path = build_otf(str(tmp_path / "font.otf"), {c: face.outline(c) for c in CHARS},
                     {c: face.advance(c) for c in CHARS})
    glyphs = TTFont(path).getGlyphSet()
    for c in CHARS:
        pen = AreaPen(glyphs)
        glyphs[glyph_name(c)].draw(pen)
        assert pen.value > 0, f"{c}: the outline runs clockwise"
        rec = DecomposingRecordingPen(glyphs)
        glyphs[glyph_name(c)].draw(rec)
        areas, cur = [], AreaPen()
        for op, args in rec.value:
            getattr(cur, op)(*args)
            if op == "closePath":
                areas.append(cur.value)
                cur = AreaPen()
        assert max(areas, key=abs) > 0, f"{c}: its largest contour runs clockwise"




def test_fontforge_validate_finds_no_wrong_direction(tmp_path, dejavu_sans):
    """FontForge (Debian's, scripted) judges a font written by build_otf: no glyph runs the
    wrong way and none is open."""
    import json
    import subprocess

    face = open_font(dejavu_sans)[0]
    path = build_otf(str(tmp_path / "font.otf"), {c: face.outline(c) for c in CHARS},
                     {c: face.advance(c) for c in CHARS})
    counts = fontforge_counts(path)  # FontForge's validate, scripted (model.report.outline_quality)
    assert counts is not None, "FontForge did not run"
    assert counts["wrong_direction"] == 0 and counts["open"] == 0, counts


def test_extrema_are_on_curve_points_with_flat_handles():
    """A quarter-to-quarter arc whose top lies inside one cubic comes out split there: an
    on-curve point at the extremum with horizontal handles, and the same curve."""
    from fontTools.pens.recordingPen import RecordingPen
    from fontTools.misc.bezierTools import calcCubicBounds

    from model.outline.hygiene import ExtremaPen

    rec = RecordingPen()
    pen = ExtremaPen(rec)
    pen.moveTo((0, 0))
    pen.curveTo((0, 150), (200, 150), (200, 0))
    pen.closePath()
    curves = [args for op, args in rec.value if op == "curveTo"]
    assert len(curves) == 2
    top = curves[0][2]
    assert abs(top[1] - calcCubicBounds((0, 0), (0, 150), (200, 150), (200, 0))[3]) < 1e-9
    assert abs(curves[0][1][1] - top[1]) < 1e-9 and abs(curves[1][0][1] - top[1]) < 1e-9  # flat tangent


def test_clean_merges_overlaps_and_drops_slivers():
    from fontTools.pens.areaPen import AreaPen
    from fontTools.pens.recordingPen import RecordingPen

    from model.outline.hygiene import clean_rounded

    rec = RecordingPen()
    for x0, y0, x1, y1 in ((0, 0, 100, 100), (50, 50, 150, 150), (300, 0, 301, 1)):  # two overlap; a sliver
        rec.moveTo((x0, y0)); rec.lineTo((x0, y1)); rec.lineTo((x1, y1)); rec.lineTo((x1, y0)); rec.closePath()
    out = clean_rounded(rec, round)
    assert sum(op == "moveTo" for op, _ in out.value) == 1
    area = AreaPen()
    out.replay(area)
    assert abs(area.value + (2 * 100 * 100 - 50 * 50)) < 1e-6  # the union, clockwise (TrueType's order)


def test_fontforge_finds_no_overlap_no_missing_extremum_in_a_messy_font(tmp_path, dejavu_sans):
    """Glyphs drawn as two overlapping letters (an O over an I) with curves that pass their
    extrema: FontForge's validate finds none self-intersecting and none missing extrema."""
    import json
    import subprocess

    from fontTools.misc.transform import Transform

    from model.outline.glyph import OutlinePen, draw_outline

    face = open_font(dejavu_sans)[0]
    outlines = {c: face.outline(c) for c in "OQSgae"}
    outlines["B"] = face.outline("O") + face.outline("I")  # overlapping contours
    turned = OutlinePen()  # an O turned 12° about the canvas centre: its extrema fall inside its curves
    draw_outline(face.outline("O"), TransformPen(turned, Transform().translate(0.5, 0.5).rotate(0.21).translate(-0.5, -0.5)))
    outlines["D"] = turned.outline()
    path = build_otf(str(tmp_path / "messy.otf"), outlines, {c: face.advance(c) for c in "OQSgae"} | {"B": 0.8, "D": 0.8})
    counts = fontforge_counts(path)  # FontForge's validate, scripted (model.report.outline_quality)
    assert counts is not None, "FontForge did not run"
    assert counts["self_intersecting"] == 0 and counts["missing_extrema"] == 0 and counts["wrong_direction"] == 0


def _square_with(extra: list, contour: list) -> list:
    """A canvas outline: ``contour`` (its points, lines, or ('c', c1, c2, p) curves) plus the
    contours of ``extra``."""
    from model.outline.glyph import CURVE, LINE

    def closed(pts):
        segs = [(CURVE, q[1], q[2], q[3]) if q[0] == "c" else (LINE, None, None, q) for q in pts[1:]]
        return (pts[0], segs + [(LINE, None, None, pts[0])])

    return [closed(contour)] + [closed(c) for c in extra]


def test_needles_pinches_and_spikes_of_a_trace_leave_no_self_intersection(tmp_path):
    """What traces leave behind once pathops has merged and rounding has snapped them: a
    needle out of a stroke and back (two lines), a needle touching the glyph at one point (a
    pinch after the merge: Manrope's J), a short curve that turns straight back (JetBrains
    Mono's ?), contours that touch at one point. FontForge's validate finds no glyph
    self-intersecting, and the ink is the square's (and the touching triangle's)."""
    square = [(0.3, 0.3), (0.7, 0.3), (0.7, 0.7), (0.3, 0.7)]
    outlines = {
        "N": _square_with([], [(0.3, 0.3), (0.7, 0.3), (0.7, 0.5), (0.95, 0.501), (0.7, 0.502), (0.7, 0.7),
                               (0.3, 0.7)]),
        "P": _square_with([[(0.7, 0.7), (0.9, 0.95), (0.905, 0.95)]], square),
        "S": _square_with([], [(0.3, 0.3), (0.722, 0.3), ("c", (0.714, 0.3), (0.70, 0.301), (0.70, 0.306)),
                               (0.7, 0.7), (0.3, 0.7)]),
        "O": _square_with([], square),
        # a triangle meeting the square at a corner, and a spur meeting it at another (Abhaya
        # Libre's T and l as generated): separate contours that touch at one point
        "T": _square_with([[(0.7, 0.7), (0.9, 0.7), (0.9, 0.9)], [(0.3, 0.3), (0.28, 0.27), (0.26, 0.3)]], square),
    }
    path = build_otf(str(tmp_path / "spiky.otf"), outlines, {c: 1.0 for c in outlines})
    counts = fontforge_counts(path)
    assert counts is not None, "FontForge did not run"
    assert counts["self_intersecting"] == 0, counts
    font = TTFont(path)
    gs = font.getGlyphSet()
    from fontTools.pens.areaPen import AreaPen

    def area(name):
        pen = AreaPen()
        gs[name].draw(pen)
        return abs(pen.value)

    for c in "NPS":
        assert abs(area(c) - area("O")) < 0.02 * area("O"), (c, area(c), area("O"))
    # the triangle stays (moved off the corner by a hair), the spur goes
    assert abs(area("T") - 1.125 * area("O")) < 0.02 * area("O"), (area("T"), area("O"))


# a generated c (test font 187 of corpus75, session 11) in font units as the export hands it to
# the hygiene (to 0.01 unit): a needle out and back beside a 5-unit sliver of a contour; rounded
# once, they leave a 3-4 unit zigzag, 153° by its handles and 172° by its chords
_ZIGZAG_C = [
    ('moveTo', ((166.16, 531.46),)), ('curveTo', ((168.33, 530.43), (170.4, 529.43), (172.38, 528.47))),
    ('lineTo', ((141.56, 514.36),)), ('curveTo', ((150.16, 517.56), (160.36, 521.9), (172.74, 528.29))),
    ('curveTo', ((204.38, 512.79), (212.37, 504.69), (212.37, 474.37))),
    ('curveTo', ((212.37, 469.6), (213.73, 465.66), (214.8, 462.55))),
    ('curveTo', ((216.52, 457.55), (217.5, 454.71), (210.89, 454.06))), ('lineTo', ((132.19, 446.35),)),
    ('curveTo', ((104.97, 419.26), (105.85, 360.17), (107.09, 276.27))),
    ('curveTo', ((107.37, 257.38), (107.66, 237.23), (107.66, 215.91))),
    ('curveTo', ((107.66, 194.7), (104.73, 177.96), (102.12, 163.05))),
    ('curveTo', ((96.94, 133.47), (93.03, 111.09), (115.75, 75.34))),
    ('curveTo', ((132.54, 72.11), (150.76, 72.02), (167.43, 71.93))),
    ('curveTo', ((192.26, 71.8), (213.67, 71.68), (221.9, 61.28))), ('lineTo', ((223.75, 46.11),)),
    ('curveTo', ((225.98, 27.85), (218.44, 6.14), (211.69, 1.05))),
    ('curveTo', ((180.41, -22.57), (101.61, -4.52), (73.96, 16.5))),
    ('curveTo', ((34.67, 46.37), (15.11, 137.84), (15.11, 220.37))),
    ('curveTo', ((15.11, 300.67), (47.11, 366.16), (56.43, 418.25))), ('lineTo', ((59.7, 436.51),)),
    ('curveTo', ((63.47, 457.57), (71.03, 481.29), (101.69, 499.96))),
    ('curveTo', ((109.82, 504.91), (119.09, 506.72), (133.34, 511.47))), ('lineTo', ((166.16, 531.46),)),
    ('closePath', ()), ('moveTo', ((177.72, 530.91),)),
    ('curveTo', ((176.02, 530.0), (174.36, 529.13), (172.74, 528.29))), ('lineTo', ((172.38, 528.47),)),
    ('lineTo', ((177.72, 530.91),)), ('closePath', ()),
]


def _cff_font(path: str, glyphs: dict) -> str:
    """A CFF font of RecordingPen glyphs (font units, in the TrueType order the export holds
    them in: reversed into the charstrings as ``model.outline.otf`` does) under the letters of
    ``glyphs``."""
    from fontTools.pens.reverseContourPen import ReverseContourPen
    from fontTools.pens.t2CharStringPen import T2CharStringPen

    from conftest import save_cff

    names = [".notdef"] + [f"g{i}" for i in range(len(glyphs))]
    charstrings, metrics = {".notdef": T2CharStringPen(500, None).getCharString()}, {".notdef": (500, 0)}
    for name, rec in zip(names[1:], glyphs.values()):
        pen = T2CharStringPen(300, None)
        rec.replay(ReverseContourPen(pen))
        charstrings[name], metrics[name] = pen.getCharString(), (300, 0)
    return save_cff(path, 1000, names, {ord(c): n for c, n in zip(glyphs, names[1:])}, charstrings, metrics, "Zig")


def _ink_area(rec) -> float:
    """|area| of a RecordingPen glyph (fontTools' AreaPen)."""
    from fontTools.pens.areaPen import AreaPen

    pen = AreaPen()
    rec.replay(pen)
    return abs(pen.value)


def test_a_zigzag_rounding_left_is_cleaned_until_fontforge_finds_no_crossing(tmp_path):
    """A generated c that rounding turned into a 3-unit zigzag FontForge reads as self-intersecting
    (skia-pathops finds nothing to resolve in it): the hygiene knows it by its chords
    (``SPIKE_CHORD``), cleans and rounds again, and FontForge then finds nothing; the ink stays."""
    from fontTools.misc.roundTools import otRound
    from fontTools.pens.recordingPen import RecordingPen

    from model.outline.hygiene import _spiky, clean_rounded

    exact = RecordingPen()
    exact.value = list(_ZIGZAG_C)
    clean = clean_rounded(exact, otRound)
    assert not _spiky(clean)
    counts = fontforge_counts(_cff_font(str(tmp_path / "c.otf"), {"c": clean}))
    assert counts is not None, "FontForge did not run"
    assert counts["self_intersecting"] == 0 and counts["wrong_direction"] == 0, counts
    assert abs(_ink_area(clean) - _ink_area(exact)) < 0.01 * _ink_area(exact)


def test_a_thinned_arm_touching_its_own_contour_is_moved_off_and_kept(tmp_path):
    """A generated T (test font Rokkitt 200) whose left arm refinement thinned to a 5-unit
    sliver: rounded, its corner lands on the contour's own top line, which FontForge reads as
    self-intersecting and skia-pathops leaves. The hygiene moves that corner off the line
    (``hygiene._unstick``); FontForge then finds nothing, and the arm is still there."""
    from fontTools.misc.roundTools import otRound
    from fontTools.pens.recordingPen import RecordingPen

    from model.outline.hygiene import _touching, clean_rounded

    t = RecordingPen()
    pts = [(40, 578), (174, 573), (223, 578), (232, 2), (272, 1), (273, 552), (457, 553), (457, 578)]
    t.moveTo(pts[0])
    for p in pts[1:]:
        t.lineTo(p)
    t.closePath()
    assert _touching(t)
    before = fontforge_counts(_cff_font(str(tmp_path / "t0.otf"), {"T": t}))
    assert before is not None, "FontForge did not run"
    assert before["self_intersecting"] == 1, before  # the test can fail
    clean = clean_rounded(t, otRound)
    assert not _touching(clean)
    after = fontforge_counts(_cff_font(str(tmp_path / "t.otf"), {"T": clean}))
    assert after["self_intersecting"] == 0 and after["wrong_direction"] == 0, after
    assert min(p[0] for _, a in clean.value for p in a) == 40  # the arm reaches as far as it did
    assert abs(_ink_area(clean) - _ink_area(t)) < 0.01 * _ink_area(t)


def _notdef_boxes(path):
    """The .notdef's contours' bounds (units) and its advance, read back from the font."""
    from fontTools.pens.boundsPen import BoundsPen
    from fontTools.pens.recordingPen import RecordingPen

    font = TTFont(path)
    gs = font.getGlyphSet()
    rec = RecordingPen()
    gs[".notdef"].draw(rec)
    contours, cur = [], []
    for op, args in rec.value:
        if op == "moveTo":
            cur = [args[0]]
        elif op == "lineTo":
            cur.append(args[0])
        elif op in ("closePath", "endPath") and cur:
            contours.append((min(p[0] for p in cur), min(p[1] for p in cur), max(p[0] for p in cur),
                             max(p[1] for p in cur)))
    bp = BoundsPen(gs)
    gs["H"].draw(bp)
    return contours, font["hmtx"][".notdef"], bp.bounds


def test_notdef_is_a_box_in_the_font_s_weight(tmp_path):
    """Issue 29, item 5: .notdef as designers draw it — the cap height tall, its sides the
    font's stem thick — so DejaVu Sans Bold's box is heavier than DejaVu Sans's."""
    thickness = {}
    for name in ("DejaVuSans", "DejaVuSans-Bold"):
        face = open_font(f"/usr/share/fonts/truetype/dejavu/{name}.ttf")[0]
        outlines = {c: face.outline(c) for c in CHARS}
        path = build_otf(str(tmp_path / f"{name}.otf"), outlines, {c: face.advance(c) for c in CHARS},
                         family=f"Box {name.replace('-', ' ')}")
        (outer, inner), (advance, lsb), h_bounds = _notdef_boxes(path)
        assert outer[1] == 0 and abs(outer[3] - h_bounds[3]) <= 2  # on the baseline, the H's height
        assert lsb == outer[0] and advance == outer[2] + outer[0]  # a margin either side
        sides = {outer[3] - inner[3], inner[1] - outer[1], inner[0] - outer[0], outer[2] - inner[2]}
        assert len(sides) == 1  # one stroke all round
        thickness[name] = sides.pop()
    assert 80 <= thickness["DejaVuSans"] <= 110  # DejaVu Sans' stems: ~ 0.09 em
    assert thickness["DejaVuSans-Bold"] > 1.5 * thickness["DejaVuSans"]
