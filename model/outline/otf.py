"""The installable fonts of a generated alphabet, through fontTools' FontBuilder: OpenType
with CFF outlines (``font.otf``), TrueType (``font.ttf``, quadratics by fontTools' cu2qu)
and WOFF2 of the TrueType (``font.woff2``); the UFO source beside them is
``model.outline.ufo``'s, from the same ``FontData``.

Glyphs arrive as canvas outlines (``model.glyph``): the canvas is centred on each glyph's
advance, so an outline plus its advance width fixes both side bearings. Units per em are
1000. Each outline is cleaned once in font units (``model.outline.hygiene``: overlaps removed
by skia-pathops, an on-curve point at every extremum, degenerate contours dropped) and its
coordinates rounded to integers (fontTools' RoundingPen);
outer contours run counter-clockwise in the CFF and the UFO (PostScript's way) and
clockwise in the TrueType (the canvas's own order). Any character may be given: glyphs go
in the order of the character set (``model.outline.charset.FULL``: the letters, the
digits, the marks), then any other in the order given; each is named by the Adobe Glyph
List (``A``, ``zero``, ``quotedbl``; ``uniXXXX`` where the list has no name) and mapped from
its code point. ``space`` and the no-break space ``uni00A0`` are always there.

Metrics and style come from a ``model.outline.fontinfo.FontInfo`` (the reference font's, the
nearest training fonts', or the canvas's): the line metrics (``fontinfo.line_metrics``: the
source's hhea ascender, descender and line gap, what macOS, Linux and the browsers lay its lines
out with; the gap split half above and half below, so the distance between baselines is the
source's and the gap 0) go into hhea and OS/2 typo alike with USE_TYPO_METRICS set, the win values are the
source's where they cover every glyph's ink (and stay within twice it); the underline (post)
and strikeout (OS/2) are the source's, or derived from the generated x-height and stems where
it has none; weight and width class, italic angle and caret slope, fsSelection and macStyle,
PANOSE, and for a monospace source one advance for every glyph, .notdef included
(isFixedPitch, PANOSE proportion "monospaced"). A STAT table names the static font's place on
the weight, width and italic axes (one value each; upright elidable and linked to the italic).
Names follow width, weight and slope by the RIBBI rule (``fontinfo.style_names``: IDs 1/2, and
16/17 for any other style) on Windows records only, the PostScript name ``Family-Style`` with one
hyphen, a unique ID and version string that name the generation, and the provenance (the
copyright lines of every font a glyph came from in ID 0, the licence the whole font is shipped
under in IDs 13/14, what made it and from which references in the description). Pair kerning is
computed from the outlines (``model.outline.kerning``) and compiled as a class-based ``kern``
feature (fontTools' feaLib); a monospace font is not kerned.
"""
from __future__ import annotations

import hashlib
import math
import re
import unicodedata
from dataclasses import dataclass, field, replace

from fontTools.agl import UV2AGL
from fontTools.feaLib.builder import addOpenTypeFeaturesFromString
from fontTools.fontBuilder import FontBuilder
from fontTools.otlLib.builder import buildStatTable
from fontTools.misc.roundTools import otRound
from fontTools.misc.transform import Transform
from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.cu2quPen import Cu2QuPen
from fontTools.pens.recordingPen import RecordingPen
from fontTools.pens.reverseContourPen import ReverseContourPen
from fontTools.pens.roundingPen import RoundingPen
from fontTools.pens.t2CharStringPen import T2CharStringPen
from fontTools.pens.transformPen import TransformPen
from fontTools.pens.ttGlyphPen import TTGlyphPen
from fontTools.ttLib import TTFont, newTable
from fontTools.ttLib.tables import ttProgram

from model.outline import charset, composites, fontinfo, hygiene, kerning, traits
from model.outline.fontinfo import FontInfo
from model.outline.glyph import CANVAS_EM, TOP_EM, draw_outline

UPM = 1000
VENDOR = "DVFS"
GENERATOR = "DeepVecFont studio"
NBSP = "uni00A0"
CU2QU_ERROR = 1.0  # font units: the quadratic outlines stay within one unit of the cubic ones


def canvas_to_font(advance_em: float):
    """Affine from canvas units (y down) to font units (y up) for a glyph of this advance."""
    s = CANVAS_EM * UPM
    return (s, 0.0, 0.0, -s, (advance_em / 2 - CANVAS_EM / 2) * UPM, TOP_EM * UPM)


def _up(units: float) -> int:
    """Font units rounded up (a float's last bits aside)."""
    return math.ceil(units - 1e-6)


def _ps_part(text: str) -> str:
    """One half of a PostScript name: printable ASCII letters and digits only (accents folded)."""
    return re.sub(r"[^A-Za-z0-9]", "", _latin(text))


def ps_name(family: str, style: str) -> str:
    """``Family-Style`` with one hyphen, spaces and anything PostScript forbids dropped, at
    most 63 characters (the family is shortened first)."""
    fam, st = _ps_part(family) or "Generated", _ps_part(style) or "Regular"
    return f"{fam[:max(1, 62 - len(st))]}-{st}"[:63]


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


@dataclass
class FontData:
    """Everything the font formats are written from: glyphs in font units (rounded, the
    canvas's contour order), metrics, names and kerning."""

    family: str  # the family name as given (e.g. "DejaVu Sans DVF")
    info: FontInfo
    order: list  # characters, in glyph order
    glyphs: dict  # glyph name → RecordingPen (font units, integer, TrueType contour order)
    advances: dict  # glyph name → advance (units)
    lsb: dict  # glyph name → left side bearing (units)
    kerning: dict  # (char, char) → units
    version: str
    unique: str  # a hash of the glyphs, advances and names: one per distinct generation
    names: dict  # the name records (FontBuilder's keys)
    provenance: dict = field(default_factory=dict)
    line: tuple = (0, 0, 0)  # ascender, descender, line gap in units
    win: tuple = (0, 0)
    x_height: int = 0
    cap_height: int = 0
    underline: tuple = (-100, 50)  # post underlinePosition, underlineThickness (units)
    strikeout: tuple = (250, 50)  # OS/2 yStrikeoutPosition, yStrikeoutSize (units)
    caret: tuple = (1, 0)  # hhea caretSlopeRise, caretSlopeRun
    stem: int = 0  # the vertical stem's width in units, measured from the glyphs (0: unknown)
    components: dict = field(default_factory=dict)  # glyph name → [(component, dx, dy)]: the composites
    extras: list = field(default_factory=list)  # unencoded glyph names (.case marks …), after ``order``
    anchors: dict = field(default_factory=dict)  # glyph name → {anchor: (x, y)} (the UFO's anchors)
    features: str = ""  # ccmp, mark and mkmk (``composites.feature_text``)
    drawn: list = field(default_factory=list)  # the characters of ``order`` given as outlines (the rest composed)

    def name_of(self, char: str) -> str:
        return glyph_name(char)


def _record(outline, advance_em: float, squeeze: float = 1.0) -> RecordingPen:
    """The outline in font units, cleaned (``model.outline.hygiene``: overlaps removed, extrema
    on-curve, degenerate contours dropped) and rounded; ``squeeze`` condenses it about the
    canvas's centre."""
    tf = Transform(*canvas_to_font(advance_em)).translate(0.5, 0).scale(squeeze, 1).translate(-0.5, 0)
    exact = RecordingPen()
    draw_outline(outline, TransformPen(exact, tf))
    return hygiene.clean_rounded(exact, otRound)


def _bounds(rec: RecordingPen):
    b = BoundsPen(None)
    rec.replay(b)
    return b.bounds


def _fixed(outlines: dict, advances: dict, info: FontInfo):
    """For a monospace source: (squeeze per char, advances) with every glyph on the one
    advance and any ink wider than 96 % of it condensed to fit (W and M stay in their cell);
    otherwise no squeeze and the advances as given."""
    if not info.fixed_pitch or not info.fixed_advance:
        return {c: 1.0 for c in outlines}, advances
    adv = info.fixed_advance
    squeeze = {}
    for c, o in outlines.items():
        b = BoundsPen(None)
        draw_outline(o, b)
        width = (b.bounds[2] - b.bounds[0]) * CANVAS_EM if b.bounds else 0.0
        squeeze[c] = min(1.0, 0.96 * adv / width) if width else 1.0
    return squeeze, {c: adv for c in outlines}


def _space(advances: dict, info: FontInfo) -> int:
    if info.fixed_pitch and info.fixed_advance:
        return otRound(info.fixed_advance * UPM)
    if "i" in advances:
        return otRound(max(0.2, min(0.4, advances["i"] * 0.9)) * UPM)
    return otRound(0.25 * UPM)


def _name_records(family: str, info: FontInfo, version: str, unique: str, provenance: dict) -> dict:
    st = fontinfo.style_names(info)
    # Windows cuts ID 1 at 31 characters: the family gives way (in every record alike, so that the
    # full name still begins with ID 1)
    family = fontinfo.fit_family(family, info)
    family = f"{family} {st['family_width']}".strip()  # "… Condensed" is a family of its own
    fam1 = f"{family} {st['family_suffix']}".strip()
    full = f"{family} {st['typo_style']}"
    ps = ps_name(family, st["typo_style"])
    names = {"familyName": fam1, "styleName": st["style"], "fullName": full, "psName": ps,
             "uniqueFontIdentifier": f"{version};{VENDOR};{ps};{unique}", "version": f"Version {version}; {unique}",
             "copyright": provenance.get("copyright") or f"Glyphs generated by {GENERATOR}",
             "manufacturer": GENERATOR, "description": provenance.get("description", ""),
             "licenseDescription": provenance.get("license", ""), "licenseInfoURL": provenance.get("license_url", "")}
    if not st["ribbi"]:
        names.update({"typographicFamily": family, "typographicSubfamily": st["typo_style"]})
    return {k: v for k, v in names.items() if v}


def _unique(family: str, order: list, glyphs: dict, advances: dict) -> str:
    h = hashlib.sha1(family.encode())
    for c in order:
        n = glyph_name(c)
        h.update(f"{n}:{advances[n]}:{glyphs[n].value}".encode())
    return h.hexdigest()[:10]


def _profile(rec: RecordingPen):
    pen = kerning.ProfilePen(scale=1 / UPM)
    rec.replay(pen)
    return pen.profiles()


def _overlap(glyphs: dict, comp: composites.Composition, parts: list) -> bool:
    """Whether a composite's components' boxes overlap (a cedilla tucked into its base)."""
    boxes = []
    for name, dx, dy in parts:
        b = _bounds(glyphs[name] if name in glyphs else comp.glyphs[name])
        if b:
            boxes.append((b[0] + dx, b[1] + dy, b[2] + dx, b[3] + dy))
    return any(a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]
               for i, a in enumerate(boxes) for b in boxes[i + 1:])


def _compose(glyphs: dict, adv: dict, lsb: dict, profiles: dict, order: list, stem: int,
             compose: bool, fixed: bool) -> composites.Composition:
    """Add the composites of GF Latin Core that the drawn glyphs build (``model.outline.composites``):
    their decomposed outlines cleaned once more (a cedilla's overlap merged), advances and bearings."""
    if not compose:
        return composites.Composition()
    comp = composites.plan(glyphs, adv, order, UPM, stem, fixed)
    for n, rec in comp.glyphs.items():
        parts = comp.components.get(n, [])
        glyphs[n] = hygiene.clean_rounded(rec, otRound) if len(parts) > 1 and _overlap(glyphs, comp, parts) else rec
        adv[n] = comp.advances[n]
        b = _bounds(glyphs[n])
        lsb[n] = math.floor(b[0]) if b else 0
    for c in comp.bases:
        profiles[c] = _profile(glyphs[glyph_name(c)])
    return comp


def font_data(outlines: dict, advances: dict, family: str = "DeepVecFont Generated", info: FontInfo | None = None,
              version: str = "1.000", provenance: dict | None = None, kern: bool = True,
              compose: bool = True) -> FontData:
    """Lay out a font: outlines (char → canvas outline), advances (char → em), ``info``; with
    ``compose``, the accented letters of GF Latin Core its glyphs build, as composites."""
    info = info or replace(fontinfo.DEFAULT, notes=[])
    outlines = {c: o for c, o in outlines.items() if c != " "}
    squeeze, advances = _fixed(outlines, advances, info)
    order = glyph_order(outlines)
    glyphs, adv, lsb, profiles = {}, {}, {}, {}
    ymin, ymax = 0, 0
    for c in order:
        n = glyph_name(c)
        adv[n] = max(1, otRound(advances[c] * UPM))
        glyphs[n] = _record(outlines[c], adv[n] / UPM, squeeze[c])
        b = _bounds(glyphs[n])
        lsb[n] = math.floor(b[0]) if b else 0
        profiles[c] = _profile(glyphs[n])
    measured = traits.stem(outlines, 256)
    stem = otRound(measured * UPM) if math.isfinite(measured) and measured > 0 else 0
    comp = _compose(glyphs, adv, lsb, profiles, order, stem, compose, bool(info.fixed_pitch))
    drawn, order = list(order), order + comp.chars
    for n in glyphs:
        b = _bounds(glyphs[n])
        if b:
            ymin, ymax = min(ymin, math.floor(b[1])), max(ymax, math.ceil(b[3]))
    # a monospace design is not kerned: its cells are its spacing (kerning DejaVu Sans Mono's
    # pairs put them 3.5× further from the designer's gaps; docs/measurements.md)
    kern = kern and not info.fixed_pitch
    drawn = {c: p for c, p in profiles.items() if c not in comp.bases}
    em_adv = {c: adv[glyph_name(c)] / UPM for c in profiles}
    pairs = kerning.compute(drawn, em_adv, UPM) if kern else {}
    pairs = kerning.inherit(pairs, comp.bases, profiles, em_adv, UPM) if kern else {}
    asc, desc, gap = fontinfo.line_metrics(info)
    # the source's line gap goes half above and half below (where CSS puts it anyway): the distance
    # between baselines stays the source's, hhea's and typo's gap 0 (fontbakery, Google Fonts)
    line = (otRound((asc + gap / 2) * UPM), otRound((desc - gap / 2) * UPM), 0)
    # win: the source's clipping box, never less (rounded up: fonts of one family made from its
    # members agree where their own glyphs stay inside it), but covering every glyph's ink and at
    # most twice it (fontbakery's bound); USE_TYPO_METRICS leaves the line height to the typo values
    win = (max(ymax, min(_up(info.win_ascent * UPM), 2 * ymax)),
           max(-ymin, min(_up(info.win_descent * UPM), -2 * ymin)))
    unique = _unique(family, order, glyphs, adv)
    prov = provenance or {}
    names = _name_records(family, info, version, unique, prov)
    data = FontData(family, info, order, glyphs, adv, lsb, pairs, version, unique, names, prov, line, win)
    data.components, data.extras, data.anchors, data.drawn = comp.components, comp.extras, comp.anchors, drawn
    data.features = composites.feature_text(comp)
    data.x_height = _height(data, "x", info.x_height)
    data.cap_height = _height(data, "H", info.cap_height)
    data.underline, data.strikeout = _decorations(data)
    data.stem = stem
    run = otRound(UPM * math.tan(math.radians(-info.italic_angle)))
    data.caret = (UPM if run else 1, run)
    return data


def _stem(data: FontData) -> int:
    """The generated l's (else I's) ink width in units: a stem, for lines drawn beside the glyphs."""
    for c in "lI":
        b = _bounds(data.glyphs[glyph_name(c)]) if glyph_name(c) in data.glyphs else None
        if b:
            return max(1, int(b[2] - b[0]))
    return 80


def _decorations(data: FontData) -> tuple:
    """((underline position, thickness), (strikeout position, size)) in units: the source's,
    else a line as thick as half a stem (at least 1/40 em), the underline its thickness below
    the baseline, the strikeout centred on half the x-height."""
    info = data.info
    thick = max(UPM // 40, min(UPM // 8, _stem(data) // 2))
    if info.underline_thickness:
        under = (otRound(info.underline_position * UPM), max(1, otRound(info.underline_thickness * UPM)))
    else:
        under = (-thick - thick // 2, thick)
    if info.strikeout_size:
        strike = (otRound(info.strikeout_position * UPM), max(1, otRound(info.strikeout_size * UPM)))
    else:
        strike = (otRound(data.x_height / 2 + thick / 2), thick)
    return under, strike


def _height(data: FontData, char: str, known: float | None) -> int:
    """The generated glyph's ink top (what the font draws), else the source's value, else the canvas's."""
    n = glyph_name(char)
    b = _bounds(data.glyphs[n]) if n in data.glyphs else None
    if b:
        return math.ceil(b[3])
    return otRound((known or {"x": 0.5, "H": 0.7}[char]) * UPM)


def notdef_shape(data: FontData, space: int) -> tuple:
    """.notdef as designers draw it, a box in the font's weight: (advance, outer box, inner box)
    in units — the cap height tall on the baseline, 0.6 of it wide (at least four stems), its
    sides the font's stem thick (``FontData.stem``; at least 3 % of the height, at most a quarter
    of the width), a stem's margin either side; a monospace font's box fills its one cell within
    the margins."""
    h = data.cap_height if data.cap_height > 0 else 700
    stem = data.stem if data.stem > 0 else otRound(0.08 * h)
    margin = max(stem, otRound(0.05 * UPM))
    if data.info.fixed_pitch:
        advance = space
        margin = min(margin, max(1, advance // 6))
        width = max(2, advance - 2 * margin)
    else:
        width = max(otRound(0.6 * h), 4 * stem)  # a heavy stroke keeps a counter
        advance = width + 2 * margin
    t = max(1, min(max(stem, otRound(0.03 * h)), width // 4))
    outer = (margin, 0, margin + width, h)
    return advance, outer, (outer[0] + t, t, outer[2] - t, h - t)


def notdef(pen, data: FontData, space: int) -> None:
    """Draw .notdef (``notdef_shape``), the outer contour counter-clockwise (PostScript's way)."""
    _, outer, inner = notdef_shape(data, space)
    for box, cw in ((outer, False), (inner, True)):
        x0, y0, x1, y1 = box
        pts = [(x0, y0), (x0, y1), (x1, y1), (x1, y0)] if cw else [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
        pen.moveTo(pts[0])
        for p in pts[1:]:
            pen.lineTo(p)
        pen.closePath()


def notdef_advance(data: FontData, space: int) -> int:
    """.notdef's advance (``notdef_shape``: its box and margins; a monospace font's one cell)."""
    return notdef_shape(data, space)[0]


def _setup_tables(fb: FontBuilder, data: FontData, space: int) -> None:
    info = data.info
    order = [".notdef", "space", NBSP] + [glyph_name(c) for c in data.order] + data.extras
    blank, box, _ = notdef_shape(data, space)  # a monospace font's .notdef takes the one advance too
    metrics = {".notdef": (blank, box[0]), "space": (space, 0), NBSP: (space, 0)}
    metrics.update({n: (data.advances[n], data.lsb[n]) for n in data.advances})
    fb.setupHorizontalMetrics(metrics)
    fb.setupHorizontalHeader(ascent=data.line[0], descent=data.line[1], lineGap=data.line[2],
                             caretSlopeRise=data.caret[0], caretSlopeRun=data.caret[1])
    fb.setupNameTable(data.names, mac=False)
    italic = info.italic or info.oblique
    fs = (1 if italic else 0) | (1 << 5 if info.bold else 0) | (1 << 7) | (1 << 9 if info.oblique else 0)
    if not italic and not info.bold:
        fs |= 1 << 6
    fb.setupOS2(version=4, sTypoAscender=data.line[0], sTypoDescender=data.line[1], sTypoLineGap=data.line[2],
                usWinAscent=data.win[0], usWinDescent=data.win[1], sxHeight=data.x_height,
                sCapHeight=data.cap_height, achVendID=VENDOR, fsType=0, usWeightClass=weight_class(info),
                usWidthClass=width_class(info), fsSelection=fs, usDefaultChar=0, usBreakChar=32,
                usMaxContext=2 if data.kerning else 0, yStrikeoutPosition=data.strikeout[0],
                yStrikeoutSize=data.strikeout[1])
    panose = list(info.panose)
    if info.fixed_pitch:
        panose[0] = panose[0] or 2
        panose[3] = fontinfo.PANOSE_MONOSPACED
    elif panose[3] == fontinfo.PANOSE_MONOSPACED:
        panose[3] = 0
    for k, v in zip(fontinfo.PANOSE_FIELDS, panose):
        setattr(fb.font["OS/2"].panose, k, v)
    fb.setupPost(italicAngle=round(info.italic_angle, 2), isFixedPitch=int(info.fixed_pitch),
                 underlinePosition=data.underline[0], underlineThickness=data.underline[1])
    fb.font["head"].macStyle = (1 if info.bold else 0) | (2 if italic else 0)
    fb.font["head"].fontRevision = float(data.version)
    assert fb.font.getGlyphOrder() == order


def weight_class(info: FontInfo) -> int:
    """usWeightClass within the OpenType range 1–1000."""
    return int(min(1000, max(1, round(info.weight_class))))


def width_class(info: FontInfo) -> int:
    """usWidthClass within the OpenType range 1–9."""
    return int(min(9, max(1, round(info.width_class))))


def stat_axes(info: FontInfo) -> list:
    """The STAT axes of a static font (``buildStatTable``'s form): weight, width, italic, one
    value each; the regular weight, normal width and upright elidable, the upright linked to
    the italic (value 1), as fontbakery's STAT checks and the OpenType spec ask."""
    w, wd = weight_class(info), width_class(info)
    italic = bool(info.italic or info.oblique)
    wname = fontinfo.weight_name(w)
    axes = [{"tag": "wght", "name": "Weight",
             "values": [{"value": w, "name": wname, "flags": 0x2 if w == 400 else 0}]},
            {"tag": "wdth", "name": "Width",
             "values": [{"value": fontinfo.WIDTH_PERCENT[wd], "name": fontinfo.width_name(wd) or "Normal",
                         "flags": 0x2 if wd == 5 else 0}]}]
    ital = {"value": 1.0, "name": "Italic", "flags": 0} if italic else \
        {"value": 0.0, "name": "Roman", "flags": 0x2, "linkedValue": 1.0}
    axes.append({"tag": "ital", "name": "Italic", "values": [ital]})
    return axes


def _finish(fb: FontBuilder, data: FontData) -> None:
    """The tables that need the whole font: kerning, Unicode and code-page ranges."""
    feature = kerning.feature_text(data.kerning, glyph_name)
    if data.features:
        feature = (feature or kerning.LANGUAGES) + data.features
    if feature:
        addOpenTypeFeaturesFromString(fb.font, feature)
    os2 = fb.font["OS/2"]
    os2.recalcUnicodeRanges(fb.font)
    os2.recalcCodePageRanges(fb.font)
    os2.recalcAvgCharWidth(fb.font)
    buildStatTable(fb.font, stat_axes(data.info), elidedFallbackName=2, macNames=False)


def _builder(data: FontData, ttf: bool) -> FontBuilder:
    fb = FontBuilder(UPM, isTTF=ttf)
    fb.setupGlyphOrder([".notdef", "space", NBSP] + [glyph_name(c) for c in data.order] + data.extras)
    fb.setupCharacterMap({32: "space", 0xA0: NBSP, **{ord(c): glyph_name(c) for c in data.order}})
    return fb


def space_advance(data: FontData) -> int:
    """The word space's advance (units): the one advance of a monospace font, else 0.9 × i's
    kept within 0.2–0.4 em, else 0.25 em."""
    return _space({c: data.advances[glyph_name(c)] / UPM for c in data.order}, data.info)


def write_otf(path: str, data: FontData) -> str:
    space = space_advance(data)
    fb = _builder(data, ttf=False)
    charstrings = {}
    pen = T2CharStringPen(notdef_advance(data, space), None)
    notdef(pen, data, space)
    charstrings[".notdef"] = pen.getCharString()
    charstrings["space"] = charstrings[NBSP] = T2CharStringPen(space, None).getCharString()
    for n, rec in data.glyphs.items():
        pen = T2CharStringPen(data.advances[n], None)
        rec.replay(ReverseContourPen(pen))  # CFF wants outer contours counter-clockwise
        charstrings[n] = pen.getCharString()
    top = {"FullName": _latin(data.names["fullName"]), "FamilyName": _latin(data.names["familyName"]),
           "Weight": fontinfo.weight_name(data.info.weight_class), "version": data.version,
           "isFixedPitch": int(data.info.fixed_pitch), "ItalicAngle": round(data.info.italic_angle, 2)}
    fb.setupCFF(data.names["psName"], top, charstrings, {})
    _setup_tables(fb, data, space)
    _finish(fb, data)
    fb.save(path)
    return path


def write_ttf(path: str, data: FontData) -> str:
    space = space_advance(data)
    fb = _builder(data, ttf=True)
    glyphs = {}
    pen = TTGlyphPen(None)
    notdef(ReverseContourPen(pen), data, space)
    glyphs[".notdef"] = pen.glyph()
    glyphs["space"] = TTGlyphPen(None).glyph()
    glyphs[NBSP] = TTGlyphPen(None).glyph()
    for n, rec in data.glyphs.items():
        pen = TTGlyphPen(glyphs)
        if n in data.components:  # a composite: its components moved, as they are
            for base, dx, dy in data.components[n]:
                pen.addComponent(base, (1, 0, 0, 1, dx, dy))
        else:
            rec.replay(Cu2QuPen(pen, CU2QU_ERROR, reverse_direction=False))  # the canvas's order is TrueType's
        glyphs[n] = pen.glyph()
    fb.setupGlyf(glyphs)
    fb.setupMaxp()
    _unhinted(fb.font)
    _setup_tables(fb, data, space)
    _finish(fb, data)
    fb.save(path)
    return path


def _unhinted(font) -> None:
    """An unhinted TrueType's customary tables: 'prep' switching on smart dropout control
    (push 511, SCANCTRL; push 4, SCANTYPE) and 'gasp' asking for smoothing at every size."""
    prep = newTable("prep")
    prep.program = ttProgram.Program()
    prep.program.fromAssembly(["PUSHW[ ]", "511", "SCANCTRL[ ]", "PUSHB[ ]", "4", "SCANTYPE[ ]"])
    font["prep"] = prep
    gasp = newTable("gasp")
    gasp.version = 1
    gasp.gaspRange = {0xFFFF: 0x000F}
    font["gasp"] = gasp


def write_woff2(path: str, ttf_path: str) -> str:
    font = TTFont(ttf_path)
    font.flavor = "woff2"
    font.save(path)
    return path


def build_otf(path: str, outlines: dict, advances: dict, family: str = "DeepVecFont Generated",
              style: str = "Regular", version: str = "1.000", info: FontInfo | None = None,
              provenance: dict | None = None) -> str:
    """Write an installable OpenType/CFF font with the given glyphs plus space and no-break
    space. outlines: char → canvas outline; advances: char → advance width in em; ``style``
    is the weight-and-slope name when no ``info`` is given ("Bold", "Italic", …)."""
    if info is None:
        info = replace(fontinfo.DEFAULT, notes=[], weight_class=700 if "Bold" in style else 400,
                       italic="Italic" in style)
    return write_otf(path, font_data(outlines, advances, family, info, version, provenance))
