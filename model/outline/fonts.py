"""Font files: TrueType, OpenType/CFF, collections and Type 1, read into canvas outlines.

``open_font(path)`` returns one ``FontFace`` per face (a collection has several). Every
problem with a file surfaces as ``GlyphError`` with a reason tag (``unreadable``,
``corrupt``, ``symbol-cmap``, ``missing-letters``, ``empty-glyph``); nothing else escapes.
The format is told by the file's first bytes, never by its extension.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field, replace

from fontTools.pens.basePen import NullPen
from fontTools.pens.svgPathPen import SVGPathPen
from fontTools.pens.transformPen import TransformPen
from fontTools.t1Lib import T1Font
from fontTools.ttLib import TTCollection, TTFont

from model.outline import fontinfo, type1
from model.outline.charset import DRAWN, glyph_name
from model.outline.files import MAX_FONT_BYTES, beginning, regular_file
from model.outline.fontinfo import FontInfo
from model.outline.glyph import CHARS, GlyphError, canonicalize, canvas_transform, outline_from_drawable

FONT_EXTENSIONS = (".ttf", ".otf", ".ttc", ".otc", ".pfb", ".pfa", ".t1", ".woff", ".woff2")

_WEIGHT_NAMES = {
    "thin": 100, "hairline": 100, "extralight": 200, "ultralight": 200, "light": 300,
    "book": 400, "regular": 400, "normal": 400, "roman": 400, "medium": 500,
    "demibold": 600, "semibold": 600, "demi": 600, "bold": 700, "extrabold": 800,
    "ultrabold": 800, "heavy": 900, "black": 900, "ultra": 900,
}


def sniff_format(path: str) -> str:
    """'sfnt', 'ttc' or 'type1' from the file's magic bytes; GlyphError otherwise (also for
    what is no regular file, or is larger than any font: ``model.outline.files``)."""
    regular_file(path, "font", MAX_FONT_BYTES)
    try:
        with open(path, "rb") as f:
            head = f.read(64)
    except OSError as e:
        raise GlyphError("unreadable", f"{path}: cannot read the file ({e.strerror})") from None
    if len(head) < 4:
        raise GlyphError("unreadable", f"{path}: not a font file (only {len(head)} bytes)")
    if head[:4] in (b"\x00\x01\x00\x00", b"OTTO", b"true", b"typ1", b"wOFF", b"wOF2"):
        return "sfnt"  # WOFF and WOFF2 wrap an sfnt; fontTools unpacks them (WOFF2 needs brotli)
    if head[:4] == b"ttcf":
        return "ttc"
    if head[:2] == b"\x80\x01" or head.startswith(b"%!PS-AdobeFont") or head.startswith(b"%!FontType1"):
        return "type1"
    raise GlyphError("unreadable", f"{path}: not a font file ({beginning(head)}; a font file begins with its "
                                   "format's signature)")


@dataclass
class FontFace:
    """One face of a font file; ``outline(char)`` gives the canonical canvas outline."""

    path: str
    index: int
    units_per_em: float
    metadata: dict = field(default_factory=dict)
    _glyph_set: object = None
    _names: dict = field(default_factory=dict)  # char -> glyph name
    _advances: dict = field(default_factory=dict)  # glyph name -> advance (font units)
    _font: object = None  # the fontTools TTFont of an sfnt face (None for Type 1)

    def info(self) -> FontInfo:
        """The face's metrics, weight, slope, monospace and licence (``model.outline.fontinfo``);
        a Type 1 face knows only its names, weight and slope (the canvas's metrics otherwise)."""
        names = {k: self.metadata.get(k) or "" for k in ("family", "style", "license")}
        if self._font is not None:
            try:
                return fontinfo.from_ttfont(self._font, None, names)
            except Exception as e:  # a damaged OS/2, hhea or post table
                raise GlyphError("corrupt", f"{os.path.basename(self.path)}: its metrics cannot be read ({e})") from None
        italic = bool(self.metadata.get("italic_angle")) or "italic" in names["style"].lower()
        return replace(fontinfo.DEFAULT, weight_class=int(self.metadata.get("weight_class") or 400), italic=italic,
                       italic_angle=float(self.metadata.get("italic_angle") or 0.0), notes=[],
                       source="the reference font's names (a Type 1 font: metrics from the canvas)", **names)

    def has(self, char: str) -> bool:
        return char in self._names

    def missing(self, chars: str = CHARS) -> list[str]:
        return [c for c in chars if c not in self._names]

    def advance(self, char: str) -> float:
        """Advance width in em."""
        return self._advances.get(self._names[char], self.units_per_em) / self.units_per_em

    def outline(self, char: str):
        if char not in self._names:
            raise GlyphError("missing-letters", f"{os.path.basename(self.path)}: no glyph for '{char}'")
        name = self._names[char]
        glyph = self._glyph_set[name]
        adv = self._advances.get(name, self.units_per_em)
        try:
            contours = outline_from_drawable(glyph.draw, self._glyph_set, self.units_per_em, adv)
        except GlyphError:
            raise
        except Exception as e:  # a broken charstring or glyf record
            raise GlyphError("corrupt", f"{os.path.basename(self.path)}: glyph '{char}' cannot be drawn ({e})") from None
        out = canonicalize(contours)
        if not out:
            raise GlyphError("empty-glyph", f"{os.path.basename(self.path)}: glyph '{char}' has no outline")
        return out

    def direct_svg_path(self, char: str) -> str:
        """The glyph's outline as SVG path data on the canvas, straight from the font through
        fontTools' own SVGPathPen (quadratics stay quadratic, no canonicalisation): the
        reference rendering that round-trip checks compare against."""
        name = self._names[char]
        pen = SVGPathPen(self._glyph_set)
        adv = self._advances.get(name, self.units_per_em)
        self._glyph_set[name].draw(TransformPen(pen, canvas_transform(self.units_per_em, adv)))
        return pen.getCommands()


def open_font(path: str) -> list[FontFace]:
    """All faces of a font file. Raises GlyphError naming the problem."""
    fmt = sniff_format(path)
    try:
        if fmt == "type1":
            return [_open_type1(path)]
        if fmt == "ttc":
            coll = TTCollection(path, lazy=True)
            return [_open_sfnt(path, i, f) for i, f in enumerate(coll.fonts)]
        return [_open_sfnt(path, 0, TTFont(path, lazy=True))]
    except GlyphError:
        raise
    except Exception as e:
        raise GlyphError("corrupt", f"{path}: damaged font file ({type(e).__name__}: {e})") from None


def usable_name(s) -> bool:
    """A name a person can read: printable, with at least two letters or digits (some
    fonts carry placeholders such as '.\x7f' in their name table)."""
    return bool(s) and s.isprintable() and sum(ch.isalnum() for ch in s) >= 2


def display_names(meta: dict) -> dict:
    """``meta`` with unusable family / style / full names replaced: from the other names
    where they are usable, else from the file name."""
    m = dict(meta)
    stem = os.path.splitext(os.path.basename(m.get("path") or ""))[0] or "font"
    ps = m.get("postscript_name") if usable_name(m.get("postscript_name")) else ""
    if not usable_name(m.get("family")):
        m["family"] = ps.split("-")[0] if ps else stem.split("-")[0]
    if not usable_name(m.get("style")):
        m["style"] = ""
    if not usable_name(m.get("full_name")):
        m["full_name"] = f"{m['family']} {m['style']}".strip() if m["style"] else (ps or stem).replace("-", " ")
    return m


def _name(font, *ids, check=usable_name):
    """The first name record among ``ids`` that passes ``check`` (Windows English first, then
    any other)."""
    table = font["name"] if "name" in font else None
    if table is None:
        return ""
    for i in ids:
        s = table.getDebugName(i)
        if check(s and s.strip()):
            return s.strip()
        for rec in table.names:
            if rec.nameID == i:
                try:
                    t = rec.toUnicode().strip()
                except (UnicodeDecodeError, ValueError):
                    continue
                if check(t):
                    return t
    return ""


def serif_hint(panose_family: int | None, panose_serif: int | None, name: str) -> str:
    """A coarse style class from PANOSE where present, else from the name."""
    low = name.lower()
    if panose_family == 3 or "script" in low:
        return "script"
    if panose_family == 4:
        return "decorative"
    if panose_family == 2 and panose_serif:
        if 11 <= panose_serif <= 13:
            return "sans"
        if 2 <= panose_serif <= 10:
            return "serif"
    if "sans" in low or "grotesk" in low or "gothic" in low:
        return "sans"
    if "serif" in low or "roman" in low:
        return "serif"
    if "mono" in low or "code" in low or "typewriter" in low:
        return "mono"
    return "unknown"


def _open_sfnt(path: str, index: int, font) -> FontFace:
    if "head" not in font:
        raise GlyphError("corrupt", f"{path}: no 'head' table")
    upm = float(font["head"].unitsPerEm)
    if not upm or upm < 16:
        raise GlyphError("corrupt", f"{path}: unitsPerEm is {upm}")
    if "glyf" not in font and "CFF " not in font and "CFF2" not in font:
        raise GlyphError("unreadable", f"{path}: no outlines (bitmap-only or colour font)")
    cmap = font["cmap"] if "cmap" in font else None
    best = font.getBestCmap() if cmap is not None else None
    os2 = font["OS/2"] if "OS/2" in font else None
    pan_family = getattr(getattr(os2, "panose", None), "bFamilyType", None)
    pan_serif = getattr(getattr(os2, "panose", None), "bSerifStyle", None)
    if not best:
        if cmap is not None and any(t.platformID == 3 and t.platEncID == 0 for t in cmap.tables):
            raise GlyphError("symbol-cmap", f"{path}: symbol font (only a symbol cmap)")
        raise GlyphError("missing-letters", f"{path}: no Unicode cmap")
    if pan_family == 5:
        raise GlyphError("symbol-cmap", f"{path}: symbol font (PANOSE family 'pictorial')")
    names = {c: best[ord(c)] for c in DRAWN if ord(c) in best}
    hmtx = font["hmtx"].metrics if "hmtx" in font else {}
    advances = {n: float(hmtx[n][0]) for n in names.values() if n in hmtx}
    family = _name(font, 16, 1)
    style = _name(font, 17, 2)
    full = _name(font, 4) or f"{family} {style}".strip()
    meta = display_names({
        "path": path,
        "face": index,
        "format": "cff" if ("CFF " in font or "CFF2" in font) else "truetype",
        "family": family,
        "style": style,
        "full_name": full,
        "postscript_name": _name(font, 6),
        "weight_class": int(getattr(os2, "usWeightClass", 400) or 400),
        "width_class": int(getattr(os2, "usWidthClass", 5) or 5),
        "italic_angle": float(font["post"].italicAngle) if "post" in font else 0.0,
        "panose_family": pan_family,
        "panose_serif": pan_serif,
        "serif_hint": serif_hint(pan_family, pan_serif, full),
        "license": _name(font, 13, check=bool)[:300],
        "units_per_em": upm,
    })
    if "fvar" in font:  # a variable font is read at its default instance
        meta["variable_axes"] = {a.axisTag: a.defaultValue for a in font["fvar"].axes}
    return FontFace(path, index, upm, meta, font.getGlyphSet(), names, advances, font)


def _open_type1(path: str) -> FontFace:
    type1.install()
    font = T1Font(path)
    font.parse()
    charstrings = font["CharStrings"]
    matrix = font["FontMatrix"]
    upm = 1.0 / float(matrix[0]) if matrix and matrix[0] else 1000.0
    info = font["FontInfo"] if "FontInfo" in font.font else {}
    names = {c: glyph_name(c) for c in DRAWN if glyph_name(c) in charstrings}
    advances = {}
    family = str(info.get("FamilyName", "") or font["FontName"])
    full = str(info.get("FullName", "") or font["FontName"])
    style = full[len(family):].strip() if full.startswith(family) else str(info.get("Weight", ""))
    weight = str(info.get("Weight", "") or style).lower().replace(" ", "").replace("-", "")
    weight_class = _WEIGHT_NAMES.get(weight, 400)
    for key, val in _WEIGHT_NAMES.items():
        if weight.endswith(key):
            weight_class = val
    meta = {
        "path": path,
        "face": 0,
        "format": "type1",
        "family": family,
        "style": style or "Regular",
        "full_name": full,
        "postscript_name": str(font["FontName"]),
        "weight_class": weight_class,
        "width_class": 5,
        "italic_angle": float(info.get("ItalicAngle", 0.0) or 0.0),
        "panose_family": None,
        "panose_serif": None,
        "serif_hint": serif_hint(None, None, full),
        "license": str(info.get("Notice", "") or info.get("Copyright", ""))[:300],
        "units_per_em": upm,
    }
    meta = display_names(meta)
    face = FontFace(path, 0, upm, meta, font.getGlyphSet(), names, advances)
    # Type 1 advances live in the charstrings (hsbw); they are known once drawn.
    for char, name in list(names.items()):
        cs = charstrings[name]
        try:
            cs.draw(NullPen())
        except Exception as e:
            if char in CHARS:
                raise GlyphError("corrupt", f"{path}: glyph '{name}' cannot be drawn ({e})") from None
            del names[char]  # a broken digit or mark counts as missing; the letters decide
            continue
        advances[name] = float(getattr(cs, "width", upm) or upm)
    return face
