"""All the font files of a generated alphabet, written side by side from one layout
(``otf.font_data``): ``font.otf`` (CFF), ``font.ttf`` (TrueType), ``font.woff2`` (for the
web) and ``font.ufo`` (the editable source). ``FILES`` names them as the output folder
holds them.

Beside them, ``svg-em/`` holds each glyph as a font editor imports an SVG (``write_em_svgs``):
in font units, y down, ``viewBox="0 0 ADVANCE 1000"`` — the viewBox height is the em and
its width the advance — with the baseline ``EM_ASCENT`` (800) units below the top. FontForge
maps an imported SVG's height onto its em and its top onto the ascent (800 in a new
1000-unit font), so the glyphs land at their size, on the baseline (tested).
"""
from __future__ import annotations

import os

from fontTools.pens.svgPathPen import SVGPathPen
from fontTools.pens.transformPen import TransformPen

from model.outline import otf
from model.outline.charset import svg_filename
from model.outline.fontinfo import FontInfo
from model.outline.glyph import canonicalize, outline_from_drawable
from model.outline.ufo import build_ufo

FILES = {"otf": "font.otf", "ttf": "font.ttf", "woff2": "font.woff2", "ufo": "font.ufo"}
EM_SVG_DIR = "svg-em"
EM_ASCENT = 800  # the baseline's depth below the top of an em-box SVG, in units of 1000 per em


def write_fonts(folder: str, outlines: dict, advances: dict, family: str, info: FontInfo | None = None,
                provenance: dict | None = None) -> otf.FontData:
    """Write the four formats of ``FILES`` into ``folder``; returns the layout they share."""
    data = otf.font_data(outlines, advances, family, info, provenance=provenance)
    otf.write_otf(os.path.join(folder, FILES["otf"]), data)
    ttf = otf.write_ttf(os.path.join(folder, FILES["ttf"]), data)
    otf.write_woff2(os.path.join(folder, FILES["woff2"]), ttf)
    build_ufo(os.path.join(folder, FILES["ufo"]), data, otf.space_advance(data))
    write_em_svgs(os.path.join(folder, EM_SVG_DIR), data)
    return data


def composed(data: otf.FontData) -> tuple:
    """(char → canvas outline, char → advance in em) of the glyphs the layout composed rather
    than took as drawn: the accented letters, the combining marks, ı ȷ made from i j — what a
    preview sets beside the drawn glyphs to show the font as it is."""
    outlines, advances = {}, {}
    drawn = set(data.drawn)
    for c in data.order:
        if c in drawn:
            continue
        n = otf.glyph_name(c)
        outlines[c] = canonicalize(outline_from_drawable(data.glyphs[n].replay, None, otf.UPM, data.advances[n]))
        advances[c] = data.advances[n] / otf.UPM
    return outlines, advances


def write_em_svgs(folder: str, data: otf.FontData) -> list:
    """One em-box SVG per glyph of ``data`` (the module docstring) → the files written."""
    os.makedirs(folder, exist_ok=True)
    written = []
    for c in data.order:
        n = otf.glyph_name(c)
        pen = SVGPathPen(None)
        data.glyphs[n].replay(TransformPen(pen, (1, 0, 0, -1, 0, EM_ASCENT)))
        adv = data.advances[n]
        path = os.path.join(folder, svg_filename(c))
        with open(path, "w") as f:
            f.write(f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {adv} {otf.UPM}" width="{adv}" '
                    f'height="{otf.UPM}"><path d="{pen.getCommands()}" fill="black"/></svg>\n')
        written.append(path)
    return written
