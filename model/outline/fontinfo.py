"""What a font says about itself beyond its glyphs: vertical metrics, weight and width,
slope, PANOSE, monospace, names and licence (``FontInfo``), read from a font file
(``from_ttfont``), pooled over the training fonts nearest to a code (``median``), or the
canvas's own convention when nothing is known (``DEFAULT``).

Lengths are in em (divided by the source's unitsPerEm), so they carry to any font size;
``model.outline.otf`` multiplies them by its own unitsPerEm and rounds (never truncates).
A ``FontInfo`` also names the styles a generated font takes from it (``style_names``).
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields, replace

import numpy as np
from fontTools.pens.boundsPen import BoundsPen

from model.outline.charset import LETTERS

WEIGHT_NAMES = {100: "Thin", 200: "ExtraLight", 300: "Light", 400: "Regular", 500: "Medium",
                600: "SemiBold", 700: "Bold", 800: "ExtraBold", 900: "Black"}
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
    family: str = ""
    style: str = ""
    license: str = ""
    license_url: str = ""
    source: str = "the canvas's default metrics"  # where these values came from, said for a person
    notes: list = field(default_factory=list)

    @property
    def bold(self) -> bool:
        """Bold in the RIBBI sense (fsSelection's and macStyle's bold bit): weight class 700."""
        return weight_name(self.weight_class) == "Bold"


DEFAULT = FontInfo()
# the numbers a style map stores for each training font (``to_row``), in this order
ROW_FIELDS = ("ascender", "descender", "line_gap", "typo_ascender", "typo_descender", "typo_line_gap",
              "win_ascent", "win_descent", "use_typo_metrics", "x_height", "cap_height", "weight_class",
              "width_class", "italic_angle", "italic", "oblique", "fixed_pitch", "fixed_advance")


def weight_name(weight_class: int) -> str:
    """The customary style word of a weight class (rounded to the nearest hundred)."""
    return WEIGHT_NAMES[int(min(900, max(100, round(weight_class / 100) * 100)))]


def style_names(info: FontInfo) -> dict:
    """The name records a font with ``info``'s weight and slope takes, by the RIBBI rule:
    Regular, Italic, Bold and Bold Italic are styles of the family itself (IDs 1/2); any
    other weight joins its name to the family for ID 1 and is said in full in the
    typographic IDs 16/17. Returns {"family_suffix", "style", "typo_style", "ribbi"}."""
    w = weight_name(info.weight_class)
    slope = "Italic" if info.italic or info.oblique else ""
    ribbi = w in ("Regular", "Bold")
    if ribbi:
        style = " ".join(x for x in ((w if w == "Bold" else ""), slope) if x) or "Regular"
        return {"family_suffix": "", "style": style, "typo_style": style, "ribbi": True}
    typo = f"{w} {slope}".strip()
    return {"family_suffix": w, "style": slope or "Regular", "typo_style": typo, "ribbi": False}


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


def from_ttfont(font, best_cmap: dict | None = None, names: dict | None = None) -> FontInfo:
    """A font file's own metrics and style (fontTools ``TTFont``); ``names``: its family,
    style and licence as already read."""
    upm = float(font["head"].unitsPerEm)
    best = best_cmap if best_cmap is not None else font.getBestCmap()
    os2 = font["OS/2"] if "OS/2" in font else None
    hhea = font["hhea"] if "hhea" in font else None
    post = font["post"] if "post" in font else None
    names = names or {}
    info = replace(DEFAULT, family=names.get("family", ""), style=names.get("style", ""),
                   license=names.get("license", ""), license_url=names.get("license_url", ""),
                   source="the reference font's own metrics", notes=[])
    if hhea is not None:
        info.ascender, info.descender, info.line_gap = (_em(hhea.ascent, upm), _em(hhea.descent, upm),
                                                        _em(hhea.lineGap, upm))
    if os2 is not None:
        info.typo_ascender, info.typo_descender = _em(os2.sTypoAscender, upm), _em(os2.sTypoDescender, upm)
        info.typo_line_gap = _em(os2.sTypoLineGap, upm)
        info.win_ascent, info.win_descent = _em(os2.usWinAscent, upm), _em(os2.usWinDescent, upm)
        info.use_typo_metrics = bool(os2.fsSelection & (1 << 7))
        info.weight_class = int(os2.usWeightClass or 400)
        info.width_class = int(os2.usWidthClass or 5)
        info.italic, info.oblique = bool(os2.fsSelection & 1), bool(os2.fsSelection & (1 << 9))
        info.panose = tuple(int(getattr(os2.panose, k, 0)) for k in PANOSE_FIELDS)
        if getattr(os2, "version", 0) >= 2:
            info.x_height = _em(os2.sxHeight, upm) or None
            info.cap_height = _em(os2.sCapHeight, upm) or None
    else:
        info.typo_ascender, info.typo_descender, info.typo_line_gap = info.ascender, info.descender, info.line_gap
        info.win_ascent, info.win_descent = info.ascender, -info.descender
    if hhea is None:
        info.ascender, info.descender, info.line_gap = info.typo_ascender, info.typo_descender, info.typo_line_gap
    glyph_set = font.getGlyphSet()
    info.x_height = info.x_height or _measured_height(glyph_set, best, "x", upm)
    info.cap_height = info.cap_height or _measured_height(glyph_set, best, "H", upm)
    if post is not None:
        info.italic_angle = float(post.italicAngle)
    info.fixed_advance = _fixed_advance(font, best, upm)  # the letters' widths decide, not the flags
    info.fixed_pitch = info.fixed_advance is not None
    if info.italic_angle and not (info.italic or info.oblique):
        info.italic = True
    return info


def to_row(info: FontInfo) -> np.ndarray:
    """The numbers of ``ROW_FIELDS`` (NaN for unknown), for a style map's table."""
    return np.asarray([np.nan if getattr(info, k) is None else float(getattr(info, k)) for k in ROW_FIELDS],
                      np.float32)


def median(rows: np.ndarray, source: str) -> FontInfo:
    """One ``FontInfo`` pooled from the rows of several fonts (``to_row``): the median of each
    length and class, flags by majority; a monospace result only when most are."""
    rows = np.asarray(rows, np.float64).reshape(-1, len(ROW_FIELDS))
    vals = {}
    for i, k in enumerate(ROW_FIELDS):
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
    return info
