"""OpenType export: a real CFF font that re-opens and draws what it was given."""
import numpy as np
from fontTools.pens.transformPen import TransformPen
from fontTools.ttLib import TTFont

from model.outline.fonts import open_font
from model.outline.glyph import CHARS, render
from model.outline.otf import build_otf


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
