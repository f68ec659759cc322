"""What a font says about itself beyond its glyphs: vertical metrics, underline and
strikeout, weight and width, slope, PANOSE, monospace, names, copyright and licence
(``FontInfo``), read from a font file (``from_ttfont``), pooled over the training fonts nearest
to a code (``median``), or the canvas's own convention when nothing is known (``DEFAULT``).

A font file's values are checked as they are read, so that no writer meets a value it cannot
write: lengths outside what any font uses, a descender stored positive, a usWidthClass of
1029, a usWeightClass of 190 in a font whose style name says ExtraBold, an italic angle of
200° — each is clamped, taken from the style name (``style_from_names``) or dropped to the
default, and ``FontInfo.notes`` says which and why.

Lengths are in em (divided by the source's unitsPerEm), so they carry to any font size;
``model.outline.otf`` multiplies them by its own unitsPerEm and rounds (never truncates).
A ``FontInfo`` also names the styles a generated font takes from it (``style_names``).
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, fields, replace

import numpy as np
from fontTools.pens.boundsPen import BoundsPen

from model.data.licences import clean
from model.outline.charset import LETTERS

WEIGHT_NAMES = {100: "Thin", 200: "ExtraLight", 300: "Light", 400: "Regular", 500: "Medium",
                600: "SemiBold", 700: "Bold", 800: "ExtraBold", 900: "Black"}
WIDTH_NAMES = {1: "UltraCondensed", 2: "ExtraCondensed", 3: "Condensed", 4: "SemiCondensed", 5: "",
               6: "SemiExpanded", 7: "Expanded", 8: "ExtraExpanded", 9: "UltraExpanded"}
WIDTH_PERCENT = {1: 50.0, 2: 62.5, 3: 75.0, 4: 87.5, 5: 100.0, 6: 112.5, 7: 125.0, 8: 150.0, 9: 200.0}
# the words of style names, lower case and without spaces or hyphens → weight class / width class
_WEIGHT_WORDS = {"thin": 100, "hairline": 100, "extralight": 200, "ultralight": 200, "light": 300,
                 "book": 400, "regular": 400, "normal": 400, "roman": 400, "medium": 500, "semibold": 600,
                 "demibold": 600, "demi": 600, "bold": 700, "extrabold": 800, "ultrabold": 800, "heavy": 900,
                 "black": 900, "ultrablack": 900, "extrablack": 900, "fat": 900}
_WIDTH_WORDS = {"ultracondensed": 1, "extracondensed": 2, "condensed": 3, "cond": 3, "narrow": 3,
                "semicondensed": 4, "demicondensed": 4, "semiexpanded": 6, "demiexpanded": 6, "expanded": 7,
                "extended": 7, "wide": 7,
                "extraexpanded": 8, "ultraexpanded": 9}
_PREFIXES = ("extra", "ultra", "semi", "demi")
MAX_ID1 = 31  # Windows' limit on name ID 1 (fontbakery's name/family_and_style_max_length)
EM_LIMIT = 3.0  # no vertical metric of a usable font reaches this far (em) from the baseline
PANOSE_FIELDS = ("bFamilyType", "bSerifStyle", "bWeight", "bProportion", "bContrast", "bStrokeVariation",
                 "bArmStyle", "bLetterForm", "bMidline", "bXHeight")
PANOSE_MONOSPACED = 9  # bProportion's "monospaced" (Latin text families), written for monospace fonts
MONO_TOLERANCE = 0.005  # advances this close (a share of the widest) are one cell: a monospace design


@dataclass
class FontInfo:
    """Metrics and style of a font; lengths in em, descenders negative."""

    ascender: float = 0.9  # hhea (and typo, where the font sets USE_TYPO_METRICS)
    descender: float = -0.3
    line_gap: float = 0.0
    typo_ascender: float = 0.9
    typo_descender: float = -0.3
    typo_line_gap: float = 0.0
    win_ascent: float = 0.9
    win_descent: float = 0.3  # positive, as OS/2 stores it
    use_typo_metrics: bool = True
    x_height: float | None = None  # None: measured on the generated x
    cap_height: float | None = None  # None: measured on the generated H
    weight_class: int = 400
    width_class: int = 5
    italic_angle: float = 0.0  # degrees, negative leaning right (post.italicAngle)
    italic: bool = False
    oblique: bool = False
    fixed_pitch: bool = False
    fixed_advance: float | None = None  # em, the one advance of a monospace font
    panose: tuple = (0,) * 10
    underline_position: float | None = None  # em, post.underlinePosition (negative: below the baseline)
    underline_thickness: float | None = None
    strikeout_position: float | None = None  # em, OS/2 yStrikeoutPosition (the stroke's top)
    strikeout_size: float | None = None
    family: str = ""  # the family, without the weight, width and slope words of ``style``
    style: str = ""
    copyright: str = ""  # name ID 0, whole, escapes decoded
    license: str = ""  # name ID 13, whole, escapes decoded
    license_url: str = ""  # name ID 14
    source: str = "the canvas's default metrics"  # where these values came from, said for a person
    notes: list = field(default_factory=list)

    @property
    def bold(self) -> bool:
        """Bold in the RIBBI sense (fsSelection's and macStyle's bold bit): weight class 700."""
        return weight_name(self.weight_class) == "Bold"


DEFAULT = FontInfo()
# the numbers a style map stores for each training font (``to_row``), in this order; maps made
# before the underline and strikeout were stored hold the first ``BASE_ROW_FIELDS`` of them
ROW_FIELDS = ("ascender", "descender", "line_gap", "typo_ascender", "typo_descender", "typo_line_gap",
              "win_ascent", "win_descent", "use_typo_metrics", "x_height", "cap_height", "weight_class",
              "width_class", "italic_angle", "italic", "oblique", "fixed_pitch", "fixed_advance",
              "underline_position", "underline_thickness", "strikeout_position", "strikeout_size")
BASE_ROW_FIELDS = 18


def weight_name(weight_class: int) -> str:
    """The customary style word of a weight class (rounded to the nearest hundred)."""
    return WEIGHT_NAMES[int(min(900, max(100, round(weight_class / 100) * 100)))]


def width_name(width_class: int) -> str:
    """The style word of a usWidthClass ("" for the normal width 5)."""
    return WIDTH_NAMES[int(min(9, max(1, round(width_class))))]


def style_names(info: FontInfo) -> dict:
    """The name records a font with ``info``'s width, weight and slope takes, by the RIBBI
    rule as the OpenType spec and Google Fonts' static fonts have it: a width other than the
    normal one is part of the family ("DejaVu Sans DVF Condensed", ``family_width``); within
    it Regular, Italic, Bold and Bold Italic are styles of the family itself (IDs 1/2), any
    other weight joins its word to the family for ID 1 and the whole style is said in the
    typographic IDs 16/17 ("ExtraBold Italic"). Returns {"family_width", "family_suffix",
    "style", "typo_style", "ribbi"}."""
    w = weight_name(info.weight_class)
    wd = width_name(info.width_class)
    slope = "Italic" if info.italic or info.oblique else ""
    ribbi = w in ("Regular", "Bold")
    if ribbi:
        style = " ".join(x for x in ((w if w == "Bold" else ""), slope) if x) or "Regular"
        return {"family_width": wd, "family_suffix": "", "style": style, "typo_style": style, "ribbi": True}
    typo = f"{w} {slope}".strip()
    return {"family_width": wd, "family_suffix": w, "style": slope or "Regular", "typo_style": typo,
            "ribbi": False}


def id1_room(info: FontInfo) -> int:
    """How many characters of name ID 1's 31 the family may take beside the width and weight
    words a style of ``info`` joins to it ("Condensed", "SemiBold")."""
    st = style_names(info)
    words = " ".join(x for x in (st["family_width"], st["family_suffix"]) if x)
    return MAX_ID1 - (len(words) + 1 if words else 0)


def fit_family(family: str, info: FontInfo) -> str:
    """``family`` short enough that ID 1 (family, width and weight words) keeps to 31
    characters: words dropped from its end, the last one cut only where it alone is too long."""
    room = id1_room(info)
    words = family.split()
    while len(words) > 1 and len(" ".join(words)) > room:
        words.pop()
    return " ".join(words)[:max(1, room)].rstrip() or family[:max(1, room)]


def _style_words(text: str) -> list:
    """The words of a style or font name, lower case, with "Extra Bold", "Semi-Condensed" and
    "ExtraBold" alike read as one word."""
    words = [w for w in re.split(r"[\s_\-]+", (text or "").lower()) if w]
    out, i = [], 0
    while i < len(words):
        if words[i] in _PREFIXES and i + 1 < len(words):
            out.append(words[i] + words[i + 1])
            i += 2
        else:
            out.append(words[i])
            i += 1
    return out


def style_from_names(family: str, style: str) -> dict:
    """What a font's names say of its weight, width and slope: {"weight": class or None,
    "width": class or None, "italic": bool}. The style's words decide; the family's (an old font
    names "Foo Light" its family and "Regular" its style) where the style names no weight
    other than Regular."""
    found = {"weight": None, "width": None, "italic": False}
    for k, text in enumerate((style, family)):
        words = _style_words(text)
        if k == 1:  # a family's style words are its last ones ("Foo Light"; "Black Ops One" names no weight)
            tail = []
            while words and (words[-1] in _WEIGHT_WORDS or words[-1] in _WIDTH_WORDS or
                             words[-1] in ("italic", "oblique")):
                tail.insert(0, words.pop())
            words = tail
        weights = [_WEIGHT_WORDS[w] for w in words if w in _WEIGHT_WORDS]
        widths = [_WIDTH_WORDS[w] for w in words if w in _WIDTH_WORDS]
        if found["weight"] in (None, 400) and weights:
            named = [x for x in weights if x != 400] or weights
            if found["weight"] is None or named[-1] != 400:
                found["weight"] = named[-1]
        if found["width"] is None and widths:
            found["width"] = widths[-1]
        found["italic"] = found["italic"] or any(w in ("italic", "oblique", "slanted", "inclined") for w in words)
    return found


def strip_style_words(family: str, weight: int | None = None, width: int | None = None,
                      italic: bool | None = None) -> str:
    """A family name without the weight, width and slope words a generated font's style says
    again ("DejaVu Sans Condensed" of width 3 → "DejaVu Sans"): with ``weight``, ``width`` and
    ``italic`` given only the words that say those ("Black Ops One" of weight 400 keeps its
    "Black"); unchanged where nothing would be left."""
    words = (family or "").split()
    keys = _style_words(family)
    if len(keys) != len(words):  # "Extra Bold" read as one: match on the joined words
        pairs, i = [], 0
        for k in keys:
            n = 2 if i + 1 < len(words) and words[i].lower() in _PREFIXES else 1
            pairs.append((" ".join(words[i:i + n]), k))
            i += n
    else:
        pairs = list(zip(words, keys))

    def says(k):
        if k in _WEIGHT_WORDS and k not in ("book", "normal", "roman", "fat", "regular"):
            return weight is None or _WEIGHT_WORDS[k] == weight
        if k in _WIDTH_WORDS:
            return width is None or _WIDTH_WORDS[k] == width
        return k in ("italic", "oblique") and italic is not False

    kept = [w for w, k in pairs if not says(k)]
    return " ".join(kept) if kept else (family or "").strip()


def _em(v, upm):
    return None if v is None else float(v) / upm


def _measured_height(glyph_set, best, char, upm):
    """The top of a glyph's ink in em, for fonts whose OS/2 predates sxHeight/sCapHeight."""
    name = best.get(ord(char)) if best else None
    if not name or name not in glyph_set:
        return None
    b = BoundsPen(glyph_set)
    glyph_set[name].draw(b)
    return b.bounds[3] / upm if b.bounds else None


def _fixed_advance(font, best, upm):
    """The one advance of the letters when at least 20 of them are there and all share it."""
    hmtx = font["hmtx"].metrics if "hmtx" in font else {}
    names = [best[ord(c)] for c in LETTERS if best and ord(c) in best and best[ord(c)] in hmtx]
    adv = {hmtx[n][0] for n in names}
    return adv.pop() / upm if len(names) >= 20 and len(adv) == 1 else None


def name_text(font, *ids) -> str:
    """The first non-empty name record among ``ids``, whole (Windows English first), its
    PostScript-style escapes decoded."""
    table = font["name"] if "name" in font else None
    for i in ids if table is not None else ():
        try:
            s = table.getDebugName(i)
        except Exception:  # a record that decodes in no encoding
            s = None
        if s and s.strip():
            return clean(s)
    return ""


def _finite(v) -> float | None:
    try:
        v = float(v)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def _within(v, lo: float, hi: float):
    v = _finite(v)
    return v if v is not None and lo <= v <= hi else None


def _clamped(info: FontInfo) -> FontInfo:
    """``info`` with every value a writer takes inside what the formats (and any usable font)
    allow; each change said in ``info.notes``."""
    notes = info.notes

    def fix(name, value, why):
        notes.append(f"the reference font's {name} {why}")
        return value

    for a, d in (("ascender", "descender"), ("typo_ascender", "typo_descender")):
        asc, desc = _finite(getattr(info, a)), _finite(getattr(info, d))
        if desc is not None and desc > 0 and asc is not None and asc > 0:
            setattr(info, d, fix(d.replace("_", " "), -desc,
                                 f"({desc:.3f} em) is stored positive: read as {-desc:.3f}"))
            desc = -desc
        if asc is None or not 0 < asc <= EM_LIMIT or desc is None or not -EM_LIMIT <= desc <= 0:
            setattr(info, a, fix(a.replace("_", " "), DEFAULT.ascender, "and descender are out of range: the "
                                                                        "canvas's 0.9 / -0.3 em instead"))
            setattr(info, d, DEFAULT.descender)
    for g in ("line_gap", "typo_line_gap"):
        v = _finite(getattr(info, g))
        if v is None or not 0 <= v <= EM_LIMIT:
            setattr(info, g, fix(g.replace("_", " "), 0.0, f"({v}) is out of range: 0"))
    for w in ("win_ascent", "win_descent"):
        v = _finite(getattr(info, w))
        if v is None or not 0 <= abs(v) <= EM_LIMIT:
            setattr(info, w, fix(w.replace("_", " "), abs(getattr(DEFAULT, w)), "is out of range: the canvas's"))
        elif v < 0:
            setattr(info, w, -v)
    for h in ("x_height", "cap_height", "fixed_advance"):
        v = getattr(info, h)
        if v is not None and _within(v, 1e-3, EM_LIMIT) is None:
            setattr(info, h, fix(h.replace("_", " "), None, f"({v}) is out of range: measured instead"))
    if info.fixed_advance is None:
        info.fixed_pitch = False
    angle = _finite(info.italic_angle)
    if angle is None or abs(angle) > 60:
        info.italic_angle = fix("italic angle", 0.0, f"({info.italic_angle}°) is out of range: 0°")
    if info.underline_thickness is not None and _within(info.underline_thickness, 1e-3, 0.5) is None or \
            info.underline_position is not None and _within(info.underline_position, -1.0, 0.5) is None:
        info.underline_position = info.underline_thickness = fix(
            "underline", None, "position or thickness is out of range: derived from the glyphs instead")
    if info.strikeout_size is not None and _within(info.strikeout_size, 1e-3, 0.5) is None or \
            info.strikeout_position is not None and _within(info.strikeout_position, 1e-3, 1.5) is None:
        info.strikeout_position = info.strikeout_size = fix(
            "strikeout", None, "position or size is unset or out of range: derived from the x-height instead")
    info.panose = tuple(int(min(255, max(0, _finite(v) or 0))) for v in (list(info.panose) + [0] * 10)[:10])
    return info


def _named_classes(info: FontInfo, weight: int, width: int) -> tuple:
    """usWeightClass and usWidthClass as the font's style name has them where its OS/2 values
    disagree with the name (a weight class 190 in an ExtraBold, a width class 1029) or are out
    of range → (weight, width), the changes said in ``info.notes``."""
    named = style_from_names(info.family, info.style)
    w = _finite(weight)
    if w is not None and 1 <= w <= 9 and named["weight"] is None:  # an old 1–9 scale
        w *= 100
    if named["weight"] is not None and (w is None or round(w / 100) * 100 != named["weight"]):
        info.notes.append(f"the reference font's usWeightClass {weight} disagrees with its style name "
                          f"'{info.style or info.family}': {named['weight']} ({weight_name(named['weight'])}) instead")
        w = named["weight"]
    elif w is None or not 1 <= w <= 1000:
        info.notes.append(f"the reference font's usWeightClass {weight} is out of range 1–1000: 400 instead")
        w = 400
    wd = _finite(width)
    want = named["width"] if named["width"] is not None else None
    if want is not None and wd != want:
        info.notes.append(f"the reference font's usWidthClass {width} disagrees with its style name "
                          f"'{info.style or info.family}': {want} ({width_name(want)}) instead")
        wd = want
    elif wd is None or not 1 <= wd <= 9 or wd != int(wd):
        info.notes.append(f"the reference font's usWidthClass {width} is out of range 1–9: 5 (normal) instead")
        wd = 5
    return int(round(w)), int(wd)


def from_ttfont(font, best_cmap: dict | None = None, names: dict | None = None) -> FontInfo:
    """A font file's own metrics, style, copyright and licence (fontTools ``TTFont``), every
    value checked (``_clamped``, ``_named_classes``); ``names``: its family and style as
    already read (the copyright and licence are read whole from the name table here)."""
    upm = float(font["head"].unitsPerEm)
    if not 16 <= upm <= 16384:
        raise ValueError(f"unitsPerEm {upm:g} is out of range 16–16384")
    best = best_cmap if best_cmap is not None else font.getBestCmap()
    os2 = font["OS/2"] if "OS/2" in font else None
    hhea = font["hhea"] if "hhea" in font else None
    post = font["post"] if "post" in font else None
    names = names or {}
    info = replace(DEFAULT, family=names.get("family", "") or name_text(font, 16, 1),
                   style=names.get("style", "") or name_text(font, 17, 2),
                   copyright=name_text(font, 0), license=name_text(font, 13) or names.get("license", ""),
                   license_url=name_text(font, 14) or names.get("license_url", ""),
                   source="the reference font's own metrics", notes=[])
    if hhea is not None:
        info.ascender, info.descender, info.line_gap = (_em(hhea.ascent, upm), _em(hhea.descent, upm),
                                                        _em(hhea.lineGap, upm))
    weight, width = 400, 5
    if os2 is not None:
        info.typo_ascender, info.typo_descender = _em(os2.sTypoAscender, upm), _em(os2.sTypoDescender, upm)
        info.typo_line_gap = _em(os2.sTypoLineGap, upm)
        info.win_ascent, info.win_descent = _em(os2.usWinAscent, upm), _em(os2.usWinDescent, upm)
        info.use_typo_metrics = bool(os2.fsSelection & (1 << 7))
        weight, width = os2.usWeightClass, os2.usWidthClass
        info.italic, info.oblique = bool(os2.fsSelection & 1), bool(os2.fsSelection & (1 << 9))
        info.panose = tuple(int(getattr(os2.panose, k, 0)) for k in PANOSE_FIELDS)
        if getattr(os2, "version", 0) >= 2:
            info.x_height = _em(os2.sxHeight, upm) or None
            info.cap_height = _em(os2.sCapHeight, upm) or None
        if getattr(os2, "yStrikeoutSize", 0) > 0:
            info.strikeout_position = _em(os2.yStrikeoutPosition, upm)
            info.strikeout_size = _em(os2.yStrikeoutSize, upm)
    else:
        info.typo_ascender, info.typo_descender, info.typo_line_gap = info.ascender, info.descender, info.line_gap
        info.win_ascent, info.win_descent = info.ascender, -info.descender
    if hhea is None:
        info.ascender, info.descender, info.line_gap = info.typo_ascender, info.typo_descender, info.typo_line_gap
    info.weight_class, info.width_class = _named_classes(info, weight, width)
    glyph_set = font.getGlyphSet()
    _clamped(info)  # before measuring: an x-height out of range is measured instead
    info.x_height = info.x_height or _measured_height(glyph_set, best, "x", upm)
    info.cap_height = info.cap_height or _measured_height(glyph_set, best, "H", upm)
    if post is not None:
        info.italic_angle = _finite(post.italicAngle) or 0.0
        if getattr(post, "underlineThickness", 0) > 0:
            info.underline_position = _em(post.underlinePosition, upm)
            info.underline_thickness = _em(post.underlineThickness, upm)
    info.fixed_advance = _fixed_advance(font, best, upm)  # the letters' widths decide, not the flags
    info.fixed_pitch = info.fixed_advance is not None
    _clamped(info)
    if info.italic_angle and not (info.italic or info.oblique):
        info.italic = True
    if not (info.italic or info.oblique) and style_from_names("", info.style)["italic"]:
        info.italic = True
    info.family = strip_style_words(info.family, info.weight_class, info.width_class, info.italic or info.oblique)
    return info


def line_metrics(info: FontInfo) -> tuple:
    """(ascender, descender, line gap) in em that a generated font writes alike into hhea and
    OS/2 typo (fontbakery holds them equal): the source's hhea values — what macOS, Linux and
    the browsers lay its lines out with — unless it has none usable, then its typo values."""
    if info.ascender and info.ascender > 0 and info.descender is not None and info.descender <= 0:
        return info.ascender, info.descender, info.line_gap or 0.0
    return info.typo_ascender, info.typo_descender, info.typo_line_gap or 0.0


def to_row(info: FontInfo) -> np.ndarray:
    """The numbers of ``ROW_FIELDS`` (NaN for unknown), for a style map's table."""
    return np.asarray([np.nan if getattr(info, k) is None else float(getattr(info, k)) for k in ROW_FIELDS],
                      np.float32)


def median(rows: np.ndarray, source: str) -> FontInfo:
    """One ``FontInfo`` pooled from the rows of several fonts (``to_row``): the median of each
    length and class, flags by majority; a monospace result only when most are."""
    rows = np.asarray(rows, np.float64)
    rows = rows.reshape(-1, rows.shape[-1] if rows.ndim > 1 else len(ROW_FIELDS))
    vals = {}
    for i, k in enumerate(ROW_FIELDS[:rows.shape[1]]):
        col = rows[:, i][~np.isnan(rows[:, i])]
        vals[k] = float(np.median(col)) if len(col) else None
    info = replace(DEFAULT, source=source, notes=[])
    flags = {f.name for f in fields(FontInfo) if f.type in ("bool", bool)}
    for k, v in vals.items():
        if v is None:
            continue
        if k in flags:
            setattr(info, k, v >= 0.5)
        elif k in ("weight_class", "width_class"):
            setattr(info, k, int(round(v)))
        else:
            setattr(info, k, v)
    if not info.fixed_pitch:
        info.fixed_advance = None
    info.weight_class = int(min(1000, max(1, info.weight_class)))
    info.width_class = int(min(9, max(1, info.width_class)))
    return info
