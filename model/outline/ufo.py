"""The UFO source of a generated font (ufoLib2), from the same ``otf.FontData`` as the
binary fonts: every glyph with its advance and code point, contours counter-clockwise
(PostScript's way, as UFO editors expect), the font info (names, vertical metrics and line
gap, underline, strikeout, x-height, cap height, weight and width class, italic angle and caret,
fsSelection, PANOSE, monospace, .notdef in the one cell) and the
kerning as UFO 3 groups (``public.kern1.*`` / ``public.kern2.*``) and class pairs, the accented
letters as composites (components and the anchors that placed them; the ``ccmp``, ``mark`` and
``mkmk`` features in features.fea), so an editor (FontForge, Glyphs, FontLab, RoboFont) opens the
font ready to edit.
"""
from __future__ import annotations

import os
import shutil

import ufoLib2
from fontTools.pens.reverseContourPen import ReverseContourPen

from model.outline import fontinfo, kerning
from model.outline.otf import NBSP, UPM, FontData, glyph_name, notdef, notdef_advance, weight_class, width_class


def _info(ufo, data: FontData) -> None:
    i, info, names = ufo.info, data.info, data.names
    i.familyName = data.names.get("typographicFamily", names["familyName"])
    i.styleName = names.get("typographicSubfamily", names["styleName"])
    i.styleMapFamilyName, i.styleMapStyleName = names["familyName"], names["styleName"].lower()
    i.unitsPerEm = UPM
    i.ascender, i.descender = data.line[0], data.line[1]
    i.xHeight, i.capHeight = data.x_height, data.cap_height
    i.italicAngle = round(info.italic_angle, 2) or None
    i.versionMajor, i.versionMinor = (int(x) for x in data.version.split("."))
    i.copyright = names.get("copyright")
    i.openTypeNameLicense, i.openTypeNameLicenseURL = names.get("licenseDescription"), names.get("licenseInfoURL")
    i.openTypeNameDescription = names.get("description")
    i.openTypeNameManufacturer = names.get("manufacturer")
    i.openTypeNameUniqueID = names["uniqueFontIdentifier"]
    i.openTypeNameVersion = names["version"]
    i.postscriptFontName = names["psName"]
    i.openTypeHheaAscender, i.openTypeHheaDescender, i.openTypeHheaLineGap = data.line
    i.openTypeOS2TypoAscender, i.openTypeOS2TypoDescender, i.openTypeOS2TypoLineGap = data.line
    i.openTypeOS2WinAscent, i.openTypeOS2WinDescent = data.win
    i.openTypeOS2WeightClass, i.openTypeOS2WidthClass = weight_class(info), width_class(info)
    i.postscriptUnderlinePosition, i.postscriptUnderlineThickness = data.underline
    i.openTypeOS2StrikeoutPosition, i.openTypeOS2StrikeoutSize = data.strikeout
    i.openTypeNamePreferredFamilyName = names.get("typographicFamily")
    i.openTypeNamePreferredSubfamilyName = names.get("typographicSubfamily")
    i.openTypeHheaCaretSlopeRise, i.openTypeHheaCaretSlopeRun = data.caret
    i.openTypeOS2Selection = [7]  # USE_TYPO_METRICS (the style bits follow styleMapStyleName)
    i.openTypeOS2VendorID = "DVFS"
    i.openTypeOS2Type = []
    panose = list(info.panose)
    if info.fixed_pitch:
        panose[0], panose[3] = panose[0] or 2, fontinfo.PANOSE_MONOSPACED
    i.openTypeOS2Panose = panose
    i.postscriptIsFixedPitch = bool(info.fixed_pitch)


def build_ufo(path: str, data: FontData, space: int) -> str:
    """Write ``data`` as a UFO 3 folder at ``path`` (an earlier one there is replaced)."""
    ufo = ufoLib2.Font()
    _info(ufo, data)
    g = ufo.newGlyph(".notdef")
    g.width = notdef_advance(data, space)  # a monospace font's cell, as in the binary fonts
    notdef(ReverseContourPen(g.getPen()), data, space)
    for name, code in (("space", 0x20), (NBSP, 0xA0)):
        g = ufo.newGlyph(name)
        g.width, g.unicodes = space, [code]
    for c in list(data.order) + data.extras:
        n = c if c in data.extras else glyph_name(c)
        g = ufo.newGlyph(n)
        g.width, g.unicodes = data.advances[n], ([] if c in data.extras else [ord(c)])
        if n in data.components:  # a composite keeps its components
            for base, dx, dy in data.components[n]:
                g.getPen().addComponent(base, (1, 0, 0, 1, dx, dy))
        else:
            data.glyphs[n].replay(ReverseContourPen(g.getPen()))
        for anchor, (x, y) in data.anchors.get(n, {}).items():
            g.appendAnchor({"name": anchor, "x": x, "y": y})
    ufo.glyphOrder = [".notdef", "space", NBSP] + [glyph_name(c) for c in data.order] + data.extras
    if data.features:  # ccmp, mark and mkmk as the binary fonts have them (kerning: groups and pairs)
        ufo.features.text = kerning.LANGUAGES + data.features
    lefts, rights, values = kerning.class_pairs(data.kerning) if data.kerning else ([], [], {})
    for prefix, classes in (("public.kern1.L", lefts), ("public.kern2.R", rights)):
        for k, cl in enumerate(classes):
            ufo.groups[f"{prefix}{k}"] = [glyph_name(c) for c in cl]
    for (a, b), v in values.items():
        ufo.kerning[(f"public.kern1.L{a}", f"public.kern2.R{b}")] = v
    if os.path.lexists(path):
        shutil.rmtree(path)
    ufo.save(path)
    return path
