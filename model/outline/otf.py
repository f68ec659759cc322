"""OpenType (CFF) export of a generated alphabet, through fontTools' FontBuilder and
T2CharStringPen.

Glyphs arrive as canvas outlines (``model.glyph``): the canvas is centred on each glyph's
advance, so an outline plus its advance width fixes both side bearings. Units per em are
1000; the ascender/descender follow the canvas (0.9 em above, 0.3 em below the baseline)
widened to the actual ink so that nothing is clipped on screen. Any character may be
given: glyphs go in the order of the character set (``model.outline.charset.FULL``: the
letters, the digits, the marks), then any other in the order given; each is named by the
Adobe Glyph List (``A``, ``zero``, ``quotedbl``; ``uniXXXX`` where the list has no name)
and mapped from its Unicode code point.
"""
from __future__ import annotations

import re
import unicodedata

from fontTools.agl import UV2AGL
from fontTools.fontBuilder import FontBuilder
from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.reverseContourPen import ReverseContourPen
from fontTools.pens.t2CharStringPen import T2CharStringPen
from fontTools.pens.transformPen import TransformPen

from model.outline import charset
from model.outline.glyph import CANVAS_EM, TOP_EM, draw_outline

UPM = 1000


def canvas_to_font(advance_em: float):
    """Affine from canvas units (y down) to font units (y up) for a glyph of this advance."""
    s = CANVAS_EM * UPM
    return (s, 0.0, 0.0, -s, (advance_em / 2 - CANVAS_EM / 2) * UPM, TOP_EM * UPM)


def _ps_name(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9-]", "", _latin(name).replace(" ", "-"))[:60] or "Generated"


def _latin(text: str) -> str:
    """CFF's own strings are Latin-1: fold accents, drop what cannot be said there (the name
    table keeps the full Unicode name)."""
    folded = unicodedata.normalize("NFKD", text)
    return "".join(ch for ch in folded if ord(ch) < 256 and not unicodedata.combining(ch)) or "Generated"


def glyph_name(char: str) -> str:
    """The glyph's name: the character set's (``charset.glyph_name``: letters are their own
    names, ``zero``, ``period`` …), the AGL's for any other character, else ``uniXXXX``."""
    if char in charset.FULL:
        return charset.glyph_name(char)
    return UV2AGL.get(ord(char), f"uni{ord(char):04X}")


def glyph_order(chars) -> list:
    """Characters in the font's order: those of the character set in its order, then the rest."""
    chars = list(dict.fromkeys(chars))
    return [c for c in charset.FULL if c in chars] + [c for c in chars if c not in charset.FULL]


def build_otf(path: str, outlines: dict, advances: dict, family: str = "DeepVecFont Generated",
              style: str = "Regular", version: str = "1.000") -> str:
    """Write an installable OpenType/CFF font with the given glyphs plus space.

    outlines: char → canvas outline; advances: char → advance width in em."""
    chars = [c for c in glyph_order(outlines) if c != " "]
    order = [".notdef", "space"] + [glyph_name(c) for c in chars]
    charstrings, metrics = {}, {}
    notdef = T2CharStringPen(int(0.5 * UPM), None)
    # .notdef as the customary empty box
    for rect in ((50, 0, 450, 700), (100, 50, 400, 650)):
        x0, y0, x1, y1 = rect
        pts = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)] if rect[0] == 50 else [(x0, y0), (x0, y1), (x1, y1), (x1, y0)]
        notdef.moveTo(pts[0])
        for p in pts[1:]:
            notdef.lineTo(p)
        notdef.closePath()
    charstrings[".notdef"] = notdef.getCharString()
    metrics[".notdef"] = (int(0.5 * UPM), 50)
    space_adv = int(round(0.25 * UPM))
    if "i" in chars:
        space_adv = int(round(max(0.2, min(0.4, advances["i"] * 0.9)) * UPM))
    charstrings["space"] = T2CharStringPen(space_adv, None).getCharString()
    metrics["space"] = (space_adv, 0)
    ymin_all, ymax_all = 0, 0
    for c in chars:
        adv = max(1, int(round(advances[c] * UPM)))
        pen = T2CharStringPen(adv, None)
        bounds = BoundsPen(None)
        tf = canvas_to_font(adv / UPM)
        # the canvas's outer contours run clockwise (TrueType's way); CFF wants them counter-clockwise
        draw_outline(outlines[c], TransformPen(ReverseContourPen(pen), tf))
        draw_outline(outlines[c], TransformPen(bounds, tf))
        charstrings[glyph_name(c)] = pen.getCharString()
        lsb = int(round(bounds.bounds[0])) if bounds.bounds else 0
        if bounds.bounds:
            ymin_all = min(ymin_all, bounds.bounds[1])
            ymax_all = max(ymax_all, bounds.bounds[3])
        metrics[glyph_name(c)] = (adv, lsb)
    ascent = int(max(TOP_EM * UPM * 0.9, ymax_all))
    descent = int(min(-(CANVAS_EM - TOP_EM) * UPM * 0.8, ymin_all))
    ps = _ps_name(f"{family}-{style}")
    fb = FontBuilder(UPM, isTTF=False)
    fb.setupGlyphOrder(order)
    fb.setupCharacterMap({32: "space", **{ord(c): glyph_name(c) for c in chars}})
    fb.setupCFF(ps, {"FullName": _latin(f"{family} {style}"), "FamilyName": _latin(family), "Weight": _latin(style)},
                charstrings, {})
    fb.setupHorizontalMetrics(metrics)
    fb.setupHorizontalHeader(ascent=ascent, descent=descent, lineGap=0)
    fb.setupNameTable({"familyName": family, "styleName": style, "uniqueFontIdentifier": f"{ps};{version}",
                       "fullName": f"{family} {style}", "psName": ps, "version": f"Version {version}",
                       "copyright": "Generated by DeepVecFont studio"})
    x_height = _height(outlines, advances, "x") or int(0.5 * UPM)
    cap_height = _height(outlines, advances, "H") or int(0.7 * UPM)
    fb.setupOS2(sTypoAscender=ascent, sTypoDescender=descent, sTypoLineGap=0, usWinAscent=ascent,
                usWinDescent=-descent, sxHeight=x_height, sCapHeight=cap_height,
                achVendID="DVFS", fsType=0, usWeightClass=400)
    fb.setupPost()
    fb.save(path)
    return path


def _height(outlines, advances, char):
    if char not in outlines:
        return None
    b = BoundsPen(None)
    draw_outline(outlines[char], TransformPen(b, canvas_to_font(advances[char])))
    return int(round(b.bounds[3])) if b.bounds else None
