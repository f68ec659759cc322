"""Reference glyphs from SVG files: reading what a designer exports and placing it on the canvas.

This module owns the way into the project for glyphs drawn outside a font: one SVG file per
glyph, as Inkscape, Illustrator, Figma, a font editor or the project itself writes them.

Public API
- ``read_svg_glyphs(items, chars=None, max_bytes=DEFAULT_MAX_BYTES) -> SvgGlyphs``: the
  whole job. ``items`` is a list of ``(name, source)`` pairs (a bare path is accepted too);
  ``source`` is the file's bytes, or a ``str``/``os.PathLike`` path. ``chars`` (optional,
  same length, ``None`` entries allowed) says which letter each file is; otherwise the file
  name tells (``char_from_filename``). Returns ``SvgGlyphs(outlines, notes, advances)``, a
  named tuple: ``outlines`` maps char → canonical ``Outline`` on the canvas (ready for
  ``model.outline.glyph.encode``), ``notes`` is a list of one-line human-readable remarks saying
  what was done and what was ignored, ``advances`` maps char → the advance width assumed,
  in em.
- ``read_svg_outline(data, name="glyph.svg", max_bytes=DEFAULT_MAX_BYTES) -> SvgOutline``:
  one document (bytes or text) → its filled outline in the document's own user units (the
  root viewBox's coordinates, y down), with the notes and the coordinate frame.
- ``load_svg(source, name=None, max_bytes=DEFAULT_MAX_BYTES) -> SvgOutline``: the same
  from a path or bytes; a file is measured before it is read.
- ``char_from_filename(name) -> str | None``: ``A_.svg`` → "A" (UFO), ``a.svg`` → "a",
  ``uni0041.svg`` → "A", ``glyph-A.svg`` → "A", AGL names (``ampersand.svg`` → "&").
- ``typical_extent(char) -> (top_em, bottom_em, description)``: where the ink of a letter
  usually lies relative to the baseline; the basis of the placement.
- Helpers others may use: ``parse_transform(text) -> fontTools Transform`` (an SVG transform
  list) and ``outline_bounds(outline) -> (xmin, ymin, xmax, ymax) | None`` (exact bounds).

Every refusal or failure is a ``model.outline.glyph.GlyphError`` whose ``reason`` is one of
``too-large``, ``unreadable``, ``hostile-svg`` (entity declarations, external references,
absurd nesting), ``not-svg``, ``bad-svg`` (malformed XML, path data, numbers or
transforms), ``empty-glyph``, ``unknown-char``, ``duplicate-char``, ``bad-argument``.

Reading. XML is parsed by defusedxml: entity declarations (billion laughs) and external
entities are refused; a bare ``<!DOCTYPE svg ...>`` pointing at the W3C DTD (Illustrator
writes one) is allowed because expat never fetches it. Geometry enters through fontTools
pens: ``<path d>`` through ``fontTools.svgLib.path.parse_path`` (every command, arcs
included), basic shapes drawn as lines and cubics, each behind a ``TransformPen`` that
carries the element's full transform (viewBox, nested ``<svg>``, ``<use>``, group and
element transforms). What does not paint a fill is left out and said so: strokes, text,
images, ``fill="none"``, hidden elements, ``<defs>``/``<clipPath>``/``<mask>``/``<style>``
and other non-rendered content, foreign-namespace elements (Inkscape/Illustrator metadata).
Paint follows the painter's model in document order: dark fills add ink, white fills cut
it away (a counter drawn as a white shape), and a rectangle under everything that covers
the whole viewport is the background. When the result needs it (several shapes, evenodd
fill, white cut-outs), skia-pathops resolves the fills into one non-overlapping nonzero
outline, the project's canonical fill.

Placement. The SVG's coordinates are arbitrary, so the glyph is placed from its bounding
box and from what letter it is: ``typical_extent`` gives where that letter's ink usually
lies (cap height 0.70 em, x-height 0.50 em, ascenders 0.72 em, descenders 0.22 em below the
baseline, with overshoot for round letters); the box's height fixes the scale and its
bottom the baseline. The glyph is centred horizontally (the advance is unknown: the box
width plus typical side bearings is assumed and reported). Glyphs given together that share
one coordinate system (same viewBox and size) get one common transform, the median of the
per-glyph estimates, so their relative sizes and baselines survive. A document whose
viewBox is the project's own canvas (``0 0 1 1``) is kept exactly where it is drawn.
"""
from __future__ import annotations

import math
import os
import re
import statistics
from dataclasses import dataclass, field
from typing import NamedTuple, Sequence
from xml.etree.ElementTree import ParseError, TreeBuilder

from defusedxml.common import DefusedXmlException, EntitiesForbidden, ExternalReferenceForbidden
from defusedxml.ElementTree import DefusedXMLParser
from fontTools.misc.transform import Identity, Transform
from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.transformPen import TransformPen
from fontTools.svgLib.path import parse_path

from model.outline.glyph import CANVAS_EM, TOP_EM, GlyphError, OutlinePen, canonicalize, draw_outline, signed_area

DEFAULT_MAX_BYTES = 5_000_000
MAX_DEPTH = 256  # element nesting; far beyond any real export, well below Python's stack
MAX_ELEMENTS = 20_000  # elements visited after expanding <use>; guards against <use> bombs
MAX_USE_DEPTH = 16
MAX_COORDINATE = 1e12

SVG_NS = "http://www.w3.org/2000/svg"
XLINK_NS = "http://www.w3.org/1999/xlink"

# Typical vertical extents, in em above the baseline. The three heights are the usual
# typographic round figures; overshoots, descender depths and the odd letters (Q's tail,
# t, i, j) follow the medians measured over 41 regular text faces, where cap height was
# 0.69 em, x-height 0.48 em (0.49 at round tops), ascenders 0.72 em, descenders 0.21-0.22 em.
CAP_EM = 0.70
XHEIGHT_EM = 0.50
ASCENDER_EM = 0.72
DESCENDER_EM = -0.22
OVERSHOOT_EM = 0.01
SIDE_BEARING_EM = 0.045  # per side, for letters with upright sides
TIGHT_SIDE_BEARING_EM = 0.015  # diagonal and open letters sit closer to their advance

_TIGHT = set("AJKTVWXYZfjkrtvwxyz")
_EXTENTS: dict[str, tuple[float, float, str]] = {}


def _set(chars: str, top: float, bottom: float, what: str):
    for c in chars:
        _EXTENTS[c] = (top, bottom, what)


_set("ABDEFHIKLMNPRTVWXYZ", CAP_EM, 0.0, f"cap height {CAP_EM:.2f} em")
_set("CGOS", CAP_EM + OVERSHOOT_EM, -OVERSHOOT_EM, f"cap height {CAP_EM:.2f} em (round, with overshoot)")
_set("U", CAP_EM, -OVERSHOOT_EM, f"cap height {CAP_EM:.2f} em")
_set("J", CAP_EM, -2 * OVERSHOOT_EM, f"cap height {CAP_EM:.2f} em")
_set("Q", CAP_EM + OVERSHOOT_EM, -0.15, f"cap height {CAP_EM:.2f} em down to a tail 0.15 em below the baseline")
_set("vwxz", XHEIGHT_EM, 0.0, f"x-height {XHEIGHT_EM:.2f} em")
_set("mnr", XHEIGHT_EM + OVERSHOOT_EM, 0.0, f"x-height {XHEIGHT_EM:.2f} em (arched, with overshoot)")
_set("aceosu", XHEIGHT_EM + OVERSHOOT_EM, -OVERSHOOT_EM, f"x-height {XHEIGHT_EM:.2f} em (round, with overshoot)")
_set("fhkl", ASCENDER_EM, 0.0, f"ascender {ASCENDER_EM:.2f} em")
_set("bd", ASCENDER_EM, -OVERSHOOT_EM, f"ascender {ASCENDER_EM:.2f} em")
_set("i", 0.71, 0.0, "dot top 0.71 em")
_set("t", 0.64, -OVERSHOOT_EM, "stem top 0.64 em")
_set("pq", XHEIGHT_EM + OVERSHOOT_EM, -0.21, f"x-height {XHEIGHT_EM:.2f} em down to a descender 0.21 em")
_DESCENDS = f"x-height {XHEIGHT_EM:.2f} em down to a descender {-DESCENDER_EM:.2f} em"
_set("g", XHEIGHT_EM + OVERSHOOT_EM, DESCENDER_EM, _DESCENDS)
_set("y", XHEIGHT_EM, DESCENDER_EM, _DESCENDS)
_set("j", 0.71, DESCENDER_EM, f"dot top 0.71 em down to a descender {-DESCENDER_EM:.2f} em")
_set("0123456789", CAP_EM, 0.0, f"figure height {CAP_EM:.2f} em")


def typical_extent(char: str | None) -> tuple[float, float, str]:
    """(top, bottom, description): where the ink of ``char`` usually lies, in em above the
    baseline. Characters outside the table are assumed to stand on the baseline at cap
    height, which is right for most symbols a designer would draw as a reference."""
    if char in _EXTENTS:
        return _EXTENTS[char]
    return CAP_EM, 0.0, f"cap height {CAP_EM:.2f} em (assumed: '{char}' is not in the table)"


def side_bearing(char: str | None) -> float:
    return TIGHT_SIDE_BEARING_EM if char in _TIGHT else SIDE_BEARING_EM


# ------------------------------------------------------------------------------ names

_UFO_UPPER = re.compile(r"([A-Z])_")
_HEX_NAME = re.compile(r"(?:uni|u|U\+|u\+)([0-9A-Fa-f]{4,6})")


def _single_char(token: str) -> str | None:
    if not token:
        return None
    if len(token) == 1 and token.isprintable() and not token.isspace():
        return token
    if len(token) == 2 and token[1] == "_" and token[0].isupper():
        return token[0]
    m = _HEX_NAME.fullmatch(token)
    if m:
        code = int(m.group(1), 16)
        if 0x20 <= code <= 0x10FFFF and not 0xD800 <= code <= 0xDFFF:
            return chr(code)
    return None


def char_from_filename(name: str | os.PathLike) -> str | None:
    """The character a glyph file is named after, or None when the name does not say.

    UFO file names (``A_.svg`` for "A", since "A.svg" and "a.svg" collide on
    case-insensitive file systems), bare letters, ``uniXXXX``/``uXXXXX``, AGL glyph names
    (``ampersand``, ``A.ss01``) and a letter after a prefix (``glyph-A``, ``MyFont_a``)."""
    from fontTools.agl import toUnicode

    stem = os.path.basename(os.fspath(name))
    if stem.lower().endswith(".svg"):
        stem = stem[:-4]
    stem = stem.strip()
    direct = _single_char(stem)
    if direct:
        return direct
    glyph_name = _UFO_UPPER.sub(r"\1", stem)
    try:
        uni = toUnicode(glyph_name)
    except Exception:  # toUnicode is lenient, but a stray name must never escape as an error
        uni = ""
    if len(uni) == 1 and uni.isprintable():
        return uni
    if len(uni) > 1:
        return None  # a ligature or sequence: a real glyph name, just not one character
    tokens = [t for t in re.split(r"[-\s.]+", stem) if t]
    for token in reversed(tokens):
        c = _single_char(token)
        if c:
            return c
    # underscores as separators only after the UFO reading failed ("glyph_A", "Font_Bold_a")
    tokens = [t for t in re.split(r"[-\s._]+", stem) if t]
    if len(tokens) > 1:
        for token in reversed(tokens):
            if len(token) == 1 and token.isalpha():
                return token
    return None


# ------------------------------------------------------------------------------ XML


_W3C_DTD = re.compile(r"https?://www\.w3\.org/", re.I)


class _SvgXmlParser(DefusedXMLParser):
    """defusedxml with entities and external entities refused, and a DOCTYPE allowed only
    when it is an SVG one that names nothing but the W3C's DTD (never fetched by expat)."""

    def __init__(self, name: str):
        super().__init__(target=TreeBuilder(), forbid_dtd=True, forbid_entities=True, forbid_external=True)
        self._name = name

    def defused_start_doctype_decl(self, name, sysid, pubid, has_internal_subset):
        local = (name or "").rsplit(":", 1)[-1].lower()
        if local != "svg":
            raise GlyphError("not-svg", f"{self._name}: not an SVG file (it is a '{name}' document)")
        if sysid and not _W3C_DTD.match(sysid):
            raise GlyphError("hostile-svg", f"{self._name}: refused: the DOCTYPE refers to an outside file ({sysid})")


def _parse_xml(data: bytes | str, name: str):
    head = data[:64].encode("utf-8", "replace") if isinstance(data, str) else bytes(data[:64])
    if head[:2] == b"\x1f\x8b":
        raise GlyphError("not-svg", f"{name}: a compressed SVG (.svgz) is not read; save it as plain SVG")
    utf16 = head[:2] in (b"\xff\xfe", b"\xfe\xff")
    stripped = head.lstrip(b"\xef\xbb\xbf").lstrip()
    if not stripped:
        raise GlyphError("not-svg", f"{name}: the file is empty")
    if not utf16 and not stripped.startswith(b"<"):
        raise GlyphError("not-svg", f"{name}: not an SVG file (it starts with {stripped[:16]!r})")
    parser = _SvgXmlParser(name)
    try:
        parser.feed(data)
        return parser.close()
    except GlyphError:
        raise
    except ExternalReferenceForbidden as e:
        raise GlyphError("hostile-svg", f"{name}: refused: it refers to an external entity ({e.sysid})") from None
    except EntitiesForbidden as e:
        if e.sysid:
            raise GlyphError("hostile-svg", f"{name}: refused: it declares an external entity '{e.name}' "
                             f"({e.sysid})") from None
        raise GlyphError("hostile-svg", f"{name}: refused: it declares XML entities ('{e.name}'), the way "
                         "entity-expansion attacks such as 'billion laughs' work; export a plain SVG") from None
    except DefusedXmlException as e:
        raise GlyphError("hostile-svg", f"{name}: refused: {e}") from None
    except ParseError as e:
        raise GlyphError("bad-svg", f"{name}: not well-formed XML ({e})") from None
    except (ValueError, UnicodeError, LookupError) as e:  # an unknown or broken encoding
        raise GlyphError("bad-svg", f"{name}: the XML cannot be decoded ({e})") from None


def _split_tag(tag) -> tuple[str | None, str]:
    if not isinstance(tag, str):
        return None, ""  # comments and processing instructions
    if tag.startswith("{"):
        ns, local = tag[1:].split("}", 1)
        return ns, local
    return "", tag


# ------------------------------------------------------------------ numbers and styles

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_NUMBER_RE = re.compile(_NUMBER)
_LENGTH_RE = re.compile(rf"\s*({_NUMBER})\s*(px|pt|pc|mm|cm|in|em|ex|%)?\s*", re.I)
_UNITS = {None: 1.0, "px": 1.0, "pt": 96 / 72, "pc": 16.0, "mm": 96 / 25.4, "cm": 96 / 2.54,
          "in": 96.0, "em": 16.0, "ex": 8.0}


def _numbers(text: str, what: str, name: str) -> list[float]:
    rest = _NUMBER_RE.sub(" ", text)
    if rest.replace(",", " ").strip():
        raise GlyphError("bad-svg", f"{name}: cannot read the numbers of {what} ({text[:60]!r})")
    values = [float(v) for v in _NUMBER_RE.findall(text)]
    if not all(math.isfinite(v) for v in values):
        raise GlyphError("bad-svg", f"{name}: {what} holds a number that is not finite")
    return values


def _length(value: str | None, ref: float, default: float | None, what: str, name: str) -> float | None:
    """An SVG length in user units; percentages of ``ref`` (the viewport side)."""
    if value is None or value.strip() in ("", "auto"):
        return default
    m = _LENGTH_RE.fullmatch(value)
    if not m:
        raise GlyphError("bad-svg", f"{name}: cannot read the length {what}={value!r}")
    v = float(m.group(1))
    unit = m.group(2).lower() if m.group(2) else None
    if not math.isfinite(v):
        raise GlyphError("bad-svg", f"{name}: {what}={value!r} is not a finite length")
    return v * ref / 100.0 if unit == "%" else v * _UNITS[unit]


_TRANSFORM_RE = re.compile(r"\s*(matrix|translate|scale|rotate|skewX|skewY)\s*\(([^)]*)\)\s*,?", re.I)
_TRANSFORM_ARGS = {"matrix": (6,), "translate": (1, 2), "scale": (1, 2), "rotate": (1, 3),
                   "skewx": (1,), "skewy": (1,)}


def parse_transform(text: str, name: str = "glyph.svg") -> Transform:
    """An SVG transform list → one fontTools Transform (the list applies right to left, as
    in SVG: ``translate(...) scale(...)`` scales first)."""
    t = Identity
    pos = 0
    text = text or ""
    while pos < len(text):
        m = _TRANSFORM_RE.match(text, pos)
        if not m:
            if text[pos:].strip(" \t\r\n,"):
                raise GlyphError("bad-svg", f"{name}: cannot read the transform {text[:80]!r}")
            break
        pos = m.end()
        op = m.group(1).lower()
        args = _numbers(m.group(2), f"transform {m.group(1)}()", name)
        if len(args) not in _TRANSFORM_ARGS[op]:
            raise GlyphError("bad-svg", f"{name}: {m.group(1)}() takes {' or '.join(map(str, _TRANSFORM_ARGS[op]))} "
                             f"numbers, not {len(args)}")
        if op == "matrix":
            step = Transform(*args)
        elif op == "translate":
            step = Identity.translate(args[0], args[1] if len(args) > 1 else 0.0)
        elif op == "scale":
            step = Identity.scale(args[0], args[1] if len(args) > 1 else args[0])
        elif op == "rotate":
            a = math.radians(args[0])
            step = Identity.rotate(a)
            if len(args) == 3:
                cx, cy = args[1], args[2]
                step = Identity.translate(cx, cy).transform(step).transform(Identity.translate(-cx, -cy))
        elif op == "skewx":
            step = Transform(1, 0, math.tan(math.radians(args[0])), 1, 0, 0)
        else:
            step = Transform(1, math.tan(math.radians(args[0])), 0, 1, 0, 0)
        t = t.transform(step)
    return t


def _viewbox(el, name: str) -> tuple[float, float, float, float] | None:
    raw = el.get("viewBox")
    if raw is None or not raw.strip():
        return None
    vb = _numbers(raw, "viewBox", name)
    if len(vb) != 4:
        raise GlyphError("bad-svg", f"{name}: the viewBox needs 4 numbers, not {raw!r}")
    if vb[2] <= 0 or vb[3] <= 0:
        raise GlyphError("bad-svg", f"{name}: the viewBox {raw!r} has no area")
    return tuple(vb)


def _viewbox_transform(vb, width: float, height: float, par: str | None) -> Transform:
    """The viewBox → viewport mapping of SVG's preserveAspectRatio."""
    x, y, w, h = vb
    sx, sy = width / w, height / h
    words = (par or "xMidYMid meet").split()
    align = words[0] if words else "xMidYMid"
    if align == "defer" and len(words) > 1:
        words = words[1:]
        align = words[0]
    if align == "none":
        return Transform(sx, 0, 0, sy, -x * sx, -y * sy)
    s = max(sx, sy) if "slice" in words[1:] else min(sx, sy)
    fx = {"xMin": 0.0, "xMid": 0.5, "xMax": 1.0}.get(align[:4], 0.5)
    fy = {"YMin": 0.0, "YMid": 0.5, "YMax": 1.0}.get(align[4:], 0.5)
    return Transform(s, 0, 0, s, -x * s + fx * (width - w * s), -y * s + fy * (height - h * s))


_CSS_RULE = re.compile(r"([^{}]+)\{([^{}]*)\}")
_SIMPLE_SELECTOR = re.compile(r"(\*|[A-Za-z][\w-]*)?((?:[.#][\w-]+)*)")
_PROPERTIES = {"fill", "fill-rule", "fill-opacity", "opacity", "stroke", "display", "visibility", "color"}
_INHERITED = ("fill", "fill-rule", "fill-opacity", "stroke", "visibility", "color")


def _declarations(text: str) -> dict[str, str]:
    out = {}
    for part in text.split(";"):
        if ":" in part:
            key, value = part.split(":", 1)
            key = key.strip().lower()
            if key in _PROPERTIES:
                out[key] = value.replace("!important", "").strip()
    return out


@dataclass
class _CssRule:
    specificity: tuple[int, int, int]
    order: int
    tag: str | None
    classes: frozenset
    ident: str | None
    declarations: dict


def _parse_css(text: str, start: int) -> tuple[list[_CssRule], bool]:
    """Rules with simple selectors (``tag``, ``.class``, ``#id`` and their compounds), the
    kind design tools write; the flag says whether anything else was left out."""
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    rules, skipped = [], False
    for i, m in enumerate(_CSS_RULE.finditer(text)):
        decls = _declarations(m.group(2))
        for sel in m.group(1).split(","):
            sel = sel.strip()
            if sel.startswith("@") or not sel:
                skipped = True
                continue
            sm = _SIMPLE_SELECTOR.fullmatch(sel)
            if not sm or not (sm.group(1) or sm.group(2)):
                skipped = True
                continue
            tag = sm.group(1) if sm.group(1) not in (None, "*") else None
            parts = re.findall(r"([.#])([\w-]+)", sm.group(2))
            classes = frozenset(v for k, v in parts if k == ".")
            ids = [v for k, v in parts if k == "#"]
            rules.append(_CssRule((len(ids), len(classes), 1 if tag else 0), start + i, tag, classes,
                                  ids[0] if ids else None, decls))
    return rules, skipped


_HEX_COLOR = re.compile(r"#([0-9a-f]{3,4}|[0-9a-f]{6}|[0-9a-f]{8})")
_RGB_COLOR = re.compile(r"rgba?\(([^)]*)\)")


def _paint_kind(value: str | None, color: str | None) -> str:
    """'none', 'ink' or 'paper' for a fill value: what the fill does to a black-on-white
    glyph. Only (near) white is paper; every other colour, gradient or pattern is ink."""
    v = (value or "black").strip().lower()
    if v in ("none", "transparent"):
        return "none"
    if v == "currentcolor":
        return _paint_kind(color or "black", None)
    if v.startswith("url("):
        return "ink"
    rgb, alpha = None, 1.0
    m = _HEX_COLOR.fullmatch(v)
    if m:
        h = m.group(1)
        if len(h) in (3, 4):
            h = "".join(ch * 2 for ch in h)
        rgb = [int(h[i:i + 2], 16) for i in (0, 2, 4)]
        if len(h) == 8:
            alpha = int(h[6:8], 16) / 255
    m = _RGB_COLOR.fullmatch(v)
    if m:
        parts = [p.strip() for p in re.split(r"[,\s/]+", m.group(1).strip()) if p.strip()]
        try:
            vals = [float(p[:-1]) * 2.55 if p.endswith("%") else float(p) for p in parts[:3]]
            rgb = vals if len(vals) == 3 else None
            if len(parts) > 3:
                alpha = float(parts[3][:-1]) / 100 if parts[3].endswith("%") else float(parts[3])
        except ValueError:
            rgb = None
    if v == "white":
        rgb = [255, 255, 255]
    if alpha <= 0:
        return "none"
    if rgb is not None and min(rgb) >= 240:
        return "paper"
    return "ink"


def _opacity(value: str | None) -> float:
    if value is None:
        return 1.0
    try:
        v = value.strip()
        return float(v[:-1]) / 100 if v.endswith("%") else float(v)
    except ValueError:
        return 1.0


# ------------------------------------------------------------------------- geometry

_KAPPA = 0.5522847498307936  # cubic control distance for a quarter circle of radius 1


def _draw_ellipse(pen, cx, cy, rx, ry):
    k = _KAPPA
    pen.moveTo((cx + rx, cy))
    pen.curveTo((cx + rx, cy + k * ry), (cx + k * rx, cy + ry), (cx, cy + ry))
    pen.curveTo((cx - k * rx, cy + ry), (cx - rx, cy + k * ry), (cx - rx, cy))
    pen.curveTo((cx - rx, cy - k * ry), (cx - k * rx, cy - ry), (cx, cy - ry))
    pen.curveTo((cx + k * rx, cy - ry), (cx + rx, cy - k * ry), (cx + rx, cy))
    pen.closePath()


def _draw_rect(pen, x, y, w, h, rx, ry):
    if rx <= 0 or ry <= 0:
        pen.moveTo((x, y))
        pen.lineTo((x + w, y))
        pen.lineTo((x + w, y + h))
        pen.lineTo((x, y + h))
        pen.closePath()
        return
    k = _KAPPA
    pen.moveTo((x + rx, y))
    pen.lineTo((x + w - rx, y))
    pen.curveTo((x + w - rx + k * rx, y), (x + w, y + ry - k * ry), (x + w, y + ry))
    pen.lineTo((x + w, y + h - ry))
    pen.curveTo((x + w, y + h - ry + k * ry), (x + w - rx + k * rx, y + h), (x + w - rx, y + h))
    pen.lineTo((x + rx, y + h))
    pen.curveTo((x + rx - k * rx, y + h), (x, y + h - ry + k * ry), (x, y + h - ry))
    pen.lineTo((x, y + ry))
    pen.curveTo((x, y + ry - k * ry), (x + rx - k * rx, y), (x + rx, y))
    pen.closePath()


def outline_bounds(outline) -> tuple[float, float, float, float] | None:
    """Exact (xmin, ymin, xmax, ymax) of an outline (curve extrema, not control points)."""
    pen = BoundsPen(None)
    draw_outline(outline, pen)
    return pen.bounds


def _transform_outline(outline, transform):
    pen = OutlinePen()
    draw_outline(outline, TransformPen(pen, transform))
    return pen.outline()


# -------------------------------------------------------------------------- reading


@dataclass
class SvgOutline:
    """One SVG document's filled outline, before placement.

    ``outline`` is in the root's user units (viewBox coordinates, y down), filled nonzero,
    not yet canonical. ``frame`` identifies the coordinate system (viewBox, width, height,
    preserveAspectRatio as written): documents with equal frames were drawn on the same
    page. ``on_canvas`` is true for the project's own canvas (viewBox 0 0 1 1)."""

    name: str
    outline: list
    frame: tuple
    on_canvas: bool
    notes: list[str] = field(default_factory=list)

    @property
    def bounds(self):
        return outline_bounds(self.outline)


@dataclass
class _Layer:
    contours: list
    evenodd: bool
    paper: bool
    background: bool = False


class _Reader:
    """Walks one parsed document and collects its painted fills as layers."""

    def __init__(self, root, name: str):
        self.root = root
        self.name = name
        self.layers: list[_Layer] = []
        self.counts: dict[str, int] = {}
        self.ids = {}
        self.rules: list[_CssRule] = []
        self.visits = 0
        self.viewport = None  # (x, y, w, h) of the root in user units, for background detection
        css_skipped = False
        for el in root.iter():
            ns, local = _split_tag(el.tag)
            if ns not in (SVG_NS, ""):
                continue
            ident = el.get("id")
            if ident is not None and ident not in self.ids:
                self.ids[ident] = el
            if local == "style" and (el.get("type") or "text/css").lower() == "text/css":
                rules, skipped = _parse_css("".join(el.itertext()), len(self.rules))
                self.rules.extend(rules)
                css_skipped |= skipped
        if css_skipped:
            self._count("css")

    def _count(self, what: str, n: int = 1):
        self.counts[what] = self.counts.get(what, 0) + n

    def _specified(self, el, local: str) -> dict:
        """Presentation attributes < matching CSS rules < the style attribute."""
        props = {k: v.strip() for k, v in el.attrib.items() if k in _PROPERTIES}
        if self.rules:
            classes = set((el.get("class") or "").split())
            ident = el.get("id")
            hits = [r for r in self.rules
                    if (r.tag is None or r.tag == local) and r.classes <= classes
                    and (r.ident is None or r.ident == ident)]
            for r in sorted(hits, key=lambda r: (r.specificity, r.order)):
                props.update(r.declarations)
        if el.get("style"):
            props.update(_declarations(el.get("style")))
        return props

    def read(self) -> None:
        name = self.name
        vb = _viewbox(self.root, name)
        ctm = Identity
        width, height = self.root.get("width"), self.root.get("height")
        if vb is not None:
            ref_w, ref_h = vb[2], vb[3]
            self.viewport = vb
            par = (self.root.get("preserveAspectRatio") or "").split()
            w = _length(width, 100.0, None, "width", name) if width and "%" not in width else None
            h = _length(height, 100.0, None, "height", name) if height and "%" not in height else None
            if par and par[0] == "none" and w and h and w > 0 and h > 0:
                # a stretched viewBox: keep x in viewBox units and stretch y as it is shown
                r = (h / vb[3]) / (w / vb[2])
                ctm = Identity.scale(1, r)
                self.viewport = (vb[0], vb[1] * r, vb[2], vb[3] * r)
        else:
            w = _length(width, 100.0, None, "width", name) if width and "%" not in width else None
            h = _length(height, 100.0, None, "height", name) if height and "%" not in height else None
            ref_w, ref_h = (w or 100.0), (h or 100.0)
            if w and h:
                self.viewport = (0.0, 0.0, w, h)
        self.ref = (ref_w, ref_h)
        style = {"fill": "black", "fill-rule": "nonzero", "fill-opacity": "1", "stroke": "none",
                 "visibility": "visible", "color": "black"}
        self._children(self.root, ctm, self._inherit(style, self._specified(self.root, "svg")), 1, ())

    def _inherit(self, parent: dict, specified: dict) -> dict:
        out = dict(parent)
        for k in _INHERITED:
            v = specified.get(k)
            if v is not None and v != "inherit":
                out[k] = v
        return out

    def _children(self, el, ctm, style, depth, uses):
        for child in el:
            self._element(child, ctm, style, depth + 1, uses)

    def _element(self, el, ctm, parent_style, depth, uses):
        name = self.name
        ns, local = _split_tag(el.tag)
        if ns is None:
            return
        if ns not in (SVG_NS, ""):
            self._count("foreign")
            return
        self.visits += 1
        if self.visits > MAX_ELEMENTS:
            raise GlyphError("too-large", f"{name}: more than {MAX_ELEMENTS} elements (after expanding <use>); "
                             "not a single glyph")
        if depth > MAX_DEPTH:
            raise GlyphError("hostile-svg", f"{name}: refused: elements nested more than {MAX_DEPTH} levels deep")
        if local in ("defs", "clipPath", "mask", "pattern", "marker", "symbol", "style", "script", "title",
                     "desc", "metadata", "linearGradient", "radialGradient", "filter", "font", "font-face",
                     "cursor", "view"):
            return  # not rendered where it stands
        specified = self._specified(el, local)
        if specified.get("display", "").lower() == "none" or _opacity(specified.get("opacity")) <= 0:
            self._count("hidden")
            return
        style = self._inherit(parent_style, specified)
        if el.get("clip-path") or el.get("mask") or "clip-path" in (el.get("style") or ""):
            self._count("clip")
        if el.get("transform"):
            ctm = ctm.transform(parse_transform(el.get("transform"), name))
        if local in ("g", "a"):
            self._children(el, ctm, style, depth, uses)
        elif local == "switch":
            # a renderer draws the first child it supports; tools put a foreign fallback first
            for child in el:
                cns, clocal = _split_tag(child.tag)
                if cns in (SVG_NS, "") and clocal != "foreignObject" and child.get("requiredExtensions") is None:
                    self._element(child, ctm, style, depth + 1, uses)
                    break
        elif local == "svg":
            self._nested_svg(el, ctm, style, depth, uses)
        elif local == "use":
            self._use(el, ctm, style, depth, uses)
        elif local in ("text", "tspan", "textPath", "flowRoot"):
            self._count("text")
        elif local == "image":
            self._count("image")
        elif local == "foreignObject":
            self._count("foreign-object")
        elif local in ("path", "rect", "circle", "ellipse", "polygon", "polyline", "line"):
            self._shape(el, local, ctm, style)

    def _nested_svg(self, el, ctm, style, depth, uses):
        name = self.name
        ref_w, ref_h = self.ref
        x = _length(el.get("x"), ref_w, 0.0, "x", name)
        y = _length(el.get("y"), ref_h, 0.0, "y", name)
        w = _length(el.get("width"), ref_w, ref_w, "width", name)
        h = _length(el.get("height"), ref_h, ref_h, "height", name)
        if w <= 0 or h <= 0:
            return
        t = ctm.translate(x, y)
        vb = _viewbox(el, name)
        if vb is not None:
            t = t.transform(_viewbox_transform(vb, w, h, el.get("preserveAspectRatio")))
        self._children(el, t, style, depth, uses)

    def _use(self, el, ctm, style, depth, uses):
        name = self.name
        href = el.get("href") or el.get(f"{{{XLINK_NS}}}href") or ""
        if not href.startswith("#"):
            self._count("use-external")
            return
        target = self.ids.get(href[1:])
        if target is None:
            self._count("use-missing")
            return
        if href in uses:
            raise GlyphError("bad-svg", f"{name}: <use> refers to itself through {href}")
        if len(uses) >= MAX_USE_DEPTH:
            raise GlyphError("hostile-svg", f"{name}: refused: <use> elements nested more than {MAX_USE_DEPTH} deep")
        ref_w, ref_h = self.ref
        t = ctm.translate(_length(el.get("x"), ref_w, 0.0, "x", name), _length(el.get("y"), ref_h, 0.0, "y", name))
        uses = uses + (href,)
        _, tlocal = _split_tag(target.tag)
        if tlocal == "symbol":
            vb = _viewbox(target, name)
            w = _length(el.get("width"), ref_w, None, "width", name)
            h = _length(el.get("height"), ref_h, None, "height", name)
            if vb is not None and w and h:
                t = t.transform(_viewbox_transform(vb, w, h, target.get("preserveAspectRatio")))
            specified = self._specified(target, "symbol")
            if target.get("transform"):
                t = t.transform(parse_transform(target.get("transform"), name))
            self._children(target, t, self._inherit(style, specified), depth + 1, uses)
        else:
            self._element(target, t, style, depth + 1, uses)

    def _shape(self, el, local, ctm, style):
        name = self.name
        stroked = _paint_kind(style.get("stroke"), style.get("color")) != "none"
        paint = "none" if local == "line" else _paint_kind(style.get("fill"), style.get("color"))
        if paint != "none" and _opacity(style.get("fill-opacity")) <= 0:
            paint = "none"
        if style.get("visibility", "visible") in ("hidden", "collapse"):
            self._count("hidden")
            return
        if paint == "none":
            self._count("stroked-only" if stroked or local == "line" else "unfilled")
            return
        if stroked:
            self._count("stroke-ignored")
        pen = OutlinePen()
        tpen = TransformPen(pen, ctm)
        ref_w, ref_h = self.ref
        ref_d = math.hypot(ref_w, ref_h) / math.sqrt(2)
        try:
            if local == "path":
                d = el.get("d") or ""
                if d.strip():
                    parse_path(d, tpen)
            elif local == "rect":
                w = _length(el.get("width"), ref_w, 0.0, "width", name)
                h = _length(el.get("height"), ref_h, 0.0, "height", name)
                if w > 0 and h > 0:
                    rx = _length(el.get("rx"), ref_w, None, "rx", name)
                    ry = _length(el.get("ry"), ref_h, None, "ry", name)
                    rx = ry if rx is None else rx
                    ry = rx if ry is None else ry
                    rx = min(max(rx or 0.0, 0.0), w / 2)
                    ry = min(max(ry or 0.0, 0.0), h / 2)
                    _draw_rect(tpen, _length(el.get("x"), ref_w, 0.0, "x", name),
                               _length(el.get("y"), ref_h, 0.0, "y", name), w, h, rx, ry)
            elif local == "circle":
                r = _length(el.get("r"), ref_d, 0.0, "r", name)
                if r > 0:
                    _draw_ellipse(tpen, _length(el.get("cx"), ref_w, 0.0, "cx", name),
                                  _length(el.get("cy"), ref_h, 0.0, "cy", name), r, r)
            elif local == "ellipse":
                rx = _length(el.get("rx"), ref_w, None, "rx", name)
                ry = _length(el.get("ry"), ref_h, None, "ry", name)
                rx = ry if rx is None else rx
                ry = rx if ry is None else ry
                if rx and ry and rx > 0 and ry > 0:
                    _draw_ellipse(tpen, _length(el.get("cx"), ref_w, 0.0, "cx", name),
                                  _length(el.get("cy"), ref_h, 0.0, "cy", name), rx, ry)
            else:  # polygon, polyline: a filled polyline is closed for filling, as renderers do
                pts = _numbers(el.get("points") or "", f"<{local}> points", name)
                pts = pts[: len(pts) // 2 * 2]
                if len(pts) >= 6:
                    tpen.moveTo((pts[0], pts[1]))
                    for i in range(2, len(pts), 2):
                        tpen.lineTo((pts[i], pts[i + 1]))
                    tpen.closePath()
        except GlyphError:
            raise
        except (ValueError, IndexError, ZeroDivisionError, OverflowError) as e:
            what = "path data" if local == "path" else "shape"
            raise GlyphError("bad-svg", f"{name}: cannot read the <{local}> {what} ({e})") from None
        contours = pen.outline()
        if not contours:
            return
        b = outline_bounds(contours)
        if not all(math.isfinite(v) and abs(v) < MAX_COORDINATE for v in b):
            # beyond this, boolean operations in float32 and placement lose the shape
            raise GlyphError("bad-svg", f"{name}: a <{local}> has coordinates beyond ±{MAX_COORDINATE:g} "
                             "after its transforms")
        layer = _Layer(contours, style.get("fill-rule", "nonzero").strip() == "evenodd", paint == "paper")
        if not self.layers and local == "rect" and self.viewport is not None and not layer.paper:
            layer.background = self._covers_viewport(contours)
        self.layers.append(layer)

    def _covers_viewport(self, contours) -> bool:
        b = outline_bounds(contours)
        x, y, w, h = self.viewport
        tol_x, tol_y = 0.005 * w, 0.005 * h
        return (b is not None and b[0] <= x + tol_x and b[1] <= y + tol_y
                and b[2] >= x + w - tol_x and b[3] >= y + h - tol_y)


def _combine(layers: list[_Layer], name: str) -> tuple[list, list[str]]:
    """Painted layers → one nonzero outline; notes say what had to be resolved."""
    notes = []
    if len(layers) > 1 and layers[0].background:
        notes.append("a rectangle under everything that covers the whole page is taken as the background and ignored")
        layers = layers[1:]
    while layers and layers[0].paper:
        layers = layers[1:]  # white on nothing changes nothing
    if not layers:
        return [], notes
    if len(layers) == 1 and not layers[0].evenodd:
        return layers[0].contours, notes
    import pathops

    def to_path(layer):
        p = pathops.Path()
        draw_outline(layer.contours, p.getPen())
        p.fillType = pathops.FillType.EVEN_ODD if layer.evenodd else pathops.FillType.WINDING
        return p

    try:
        acc = to_path(layers[0])
        acc.simplify(fix_winding=True, keep_starting_points=True)
        for layer in layers[1:]:
            op = pathops.PathOp.DIFFERENCE if layer.paper else pathops.PathOp.UNION
            acc = pathops.op(acc, to_path(layer), op, fix_winding=True, keep_starting_points=True)
    except pathops.PathOpsError as e:
        raise GlyphError("bad-svg", f"{name}: the shapes cannot be merged into one outline ({e})") from None
    pen = OutlinePen()
    acc.draw(pen)
    if any(layer.evenodd for layer in layers):
        notes.append("evenodd fill converted to the project's nonzero fill (holes kept)")
    n_paper = sum(layer.paper for layer in layers)
    if n_paper:
        notes.append(f"{n_paper} white shape{'s' if n_paper > 1 else ''} taken as paper, cut out of the ink below")
    if len(layers) - n_paper > 1:
        notes.append(f"{len(layers) - n_paper} filled shapes merged into one outline")
    return pen.outline(), notes


_COUNT_NOTES = {
    "stroked-only": "stroked-only shape{s} ignored (no fill; only filled outlines are read)",
    "unfilled": "shape{s} with fill=\"none\" ignored",
    "stroke-ignored": "stroke{s} of filled shapes ignored (only fills are read)",
    "text": "text element{s} not read (convert text to outlines/paths before exporting)",
    "image": "embedded image{s} not read (trace bitmaps to paths)",
    "foreign-object": "foreignObject element{s} not read",
    "hidden": "hidden element{s} skipped",
    "clip": "clip path{s}/mask{s} not applied (the unclipped shapes are read)",
    "use-external": "<use> of another file not followed",
    "use-missing": "<use> of a missing id ignored",
    "css": "CSS rules with complex selectors not applied",
}

_EMPTY_WHY = {
    "stroked-only": "its shapes are only stroked, turn strokes into outlines (Stroke to Path)",
    "unfilled": 'its shapes have fill="none"',
    "text": "text is not read, convert it to paths",
    "image": "embedded images are not read",
    "hidden": "hidden elements are skipped",
}


def read_svg_outline(data: bytes | str, name: str = "glyph.svg", max_bytes: int = DEFAULT_MAX_BYTES) -> SvgOutline:
    """One SVG document → its filled outline in its own user units (see ``SvgOutline``).

    Raises GlyphError: ``too-large``, ``hostile-svg``, ``not-svg``, ``bad-svg``,
    ``empty-glyph``."""
    if not isinstance(data, (bytes, bytearray, memoryview, str)):
        raise GlyphError("bad-argument", f"{name}: expected the SVG's bytes or text, got {type(data).__name__}")
    if isinstance(data, memoryview):
        data = data.tobytes()
    if len(data) > max_bytes:
        raise GlyphError("too-large", f"{name}: {len(data) / 1e6:.1f} MB, more than the {max_bytes / 1e6:g} MB "
                         "limit for one glyph SVG")
    root = _parse_xml(data, name)
    ns, local = _split_tag(root.tag)
    if local != "svg" or ns not in (SVG_NS, ""):
        raise GlyphError("not-svg", f"{name}: XML, but not SVG (the root element is <{local}>)")
    reader = _Reader(root, name)
    reader.read()
    outline, notes = _combine(reader.layers, name)
    counts = dict(reader.counts)
    counts.pop("foreign", None)  # editor metadata (sodipodi:namedview, i:pgf): nothing to tell
    for key, text in _COUNT_NOTES.items():
        n = counts.get(key)
        if n:
            notes.append(text if key == "css" else f"{n} {text.format(s='s' if n > 1 else '')}")
    notes = [f"{name}: {n}" for n in notes]
    area = sum(abs(signed_area(c)) for c in outline)
    b = outline_bounds(outline) if outline else None
    if not outline or b is None or b[2] - b[0] <= 0 or b[3] - b[1] <= 0 or area <= 1e-9 * max(
            (b[2] - b[0]) * (b[3] - b[1]), 1e-300):
        why = [text for key, text in _EMPTY_WHY.items() if counts.get(key)]
        if any(layer.paper for layer in reader.layers):
            why.append("white shapes count as paper, not ink")
        detail = f": {'; '.join(why)}" if why else ""
        raise GlyphError("empty-glyph", f"{name}: no filled outline to read{detail}")
    vb = _viewbox(root, name)
    frame = (vb, (root.get("width") or "").strip(), (root.get("height") or "").strip(),
             (root.get("preserveAspectRatio") or "").strip())
    on_canvas = vb == (0.0, 0.0, 1.0, 1.0) and not frame[3].startswith("none")
    return SvgOutline(name, outline, frame, on_canvas, notes)


def load_svg(source, name: str | None = None, max_bytes: int = DEFAULT_MAX_BYTES) -> SvgOutline:
    """``read_svg_outline`` for bytes or a path; a file is measured before it is read, so
    an oversized one costs nothing."""
    if isinstance(source, (str, os.PathLike)):
        path = os.fspath(source)
        name = name or os.path.basename(path)
        try:
            size = os.stat(path).st_size
            if size > max_bytes:
                raise GlyphError("too-large", f"{name}: {size / 1e6:.1f} MB, more than the {max_bytes / 1e6:g} MB "
                                 "limit for one glyph SVG")
            with open(path, "rb") as f:
                data = f.read(max_bytes + 1)  # the file may have grown since stat
        except GlyphError:
            raise
        except OSError as e:
            raise GlyphError("unreadable", f"{name}: cannot read the file ({e.strerror or e})") from None
        return read_svg_outline(data, name, max_bytes)
    return read_svg_outline(source, name or "glyph.svg", max_bytes)


# ------------------------------------------------------------------------ placement


class SvgGlyphs(NamedTuple):
    outlines: dict  # char -> canonical Outline on the canvas
    notes: list  # one-line remarks for a person
    advances: dict  # char -> assumed advance width, em


@dataclass
class _Estimate:
    scale: float  # SVG units per em
    baseline: float  # SVG y of the baseline (y down)
    what: str


def _estimate(bounds, char) -> _Estimate:
    top, bottom, what = typical_extent(char)
    scale = (bounds[3] - bounds[1]) / (top - bottom)
    baseline = bounds[3] + bottom * scale
    if bottom == 0:
        where = "baseline at the bottom"
    elif bottom > -0.05:
        where = f"baseline {-bottom:.2f} em above the bottom (overshoot)"
    else:
        where = f"baseline {-bottom:.2f} em above the bottom (descender)"
    return _Estimate(scale, baseline, f"{where}; scale from {what}")


def _place(svg: SvgOutline, char, scale: float, baseline: float):
    """Canvas outline and advance (em): the glyph's box is centred, which is where a font's
    glyph sits when its side bearings are equal."""
    b = svg.bounds
    k = 1.0 / (scale * CANVAS_EM)
    cx = (b[0] + b[2]) / 2
    t = Transform(k, 0, 0, k, 0.5 - cx * k, TOP_EM / CANVAS_EM - baseline * k)
    advance = (b[2] - b[0]) / scale + 2 * side_bearing(char)
    return canonicalize(_transform_outline(svg.outline, t)), advance


def _describe_frame(frame) -> str:
    vb, w, h, _ = frame
    parts = []
    if vb is not None:
        parts.append("viewBox " + " ".join(f"{v:g}" for v in vb))
    if w or h:
        parts.append(f"size {w or '?'} x {h or '?'}")
    return ", ".join(parts) or "no viewBox or size"


def _canvas_overflow(outline) -> str | None:
    b = outline_bounds(outline)
    if b is None:
        return None
    over = max(-b[0], -b[1], b[2] - 1.0, b[3] - 1.0)
    if over > 1e-3:
        return f"extends {over * CANVAS_EM:.2f} em past the canvas edge (it will be cut off in images)"
    return None


def read_svg_glyphs(items: Sequence, chars: Sequence[str | None] | None = None,
                    max_bytes: int = DEFAULT_MAX_BYTES) -> SvgGlyphs:
    """Reference glyphs from SVG files → canonical canvas outlines, notes and advances.

    ``items``: ``(name, source)`` pairs or bare paths; ``source`` is bytes (the file) or a
    path. ``chars``: the letter of each item (``None`` entries: from the file name)."""
    items = list(items)
    if chars is not None and len(chars) != len(items):
        raise GlyphError("bad-argument", f"{len(items)} SVG files but {len(chars)} characters given")
    svgs: list[SvgOutline] = []
    letters: list[str] = []
    for i, item in enumerate(items):
        if isinstance(item, (str, os.PathLike)):
            name, source = os.path.basename(os.fspath(item)), item
        else:
            try:
                name, source = item
            except (TypeError, ValueError):
                raise GlyphError("bad-argument", f"item {i}: expected (name, bytes or path), got "
                                 f"{type(item).__name__}") from None
            name = os.path.basename(os.fspath(name))
        char = chars[i] if chars is not None else None
        if char is None:
            char = char_from_filename(name)
            if char is None:
                raise GlyphError("unknown-char", f"{name}: the file name does not say which letter it is; name it "
                                 "like A_.svg (capital A), a.svg or uni0041.svg, or say the letter")
        elif not isinstance(char, str) or len(char) != 1:
            raise GlyphError("bad-argument", f"{name}: the character must be one letter, not {char!r}")
        if char in letters:
            other = svgs[letters.index(char)].name
            raise GlyphError("duplicate-char", f"{other} and {name} are both '{char}'; give one file per letter")
        svgs.append(load_svg(source, name, max_bytes))
        letters.append(char)

    notes: list[str] = []
    placement: dict[int, tuple[float, float, str]] = {}
    groups: dict[tuple, list[int]] = {}
    for i, svg in enumerate(svgs):
        notes.extend(svg.notes)
        if not svg.on_canvas:
            groups.setdefault(svg.frame, []).append(i)
    estimates = {i: _estimate(svgs[i].bounds, letters[i]) for i in range(len(svgs)) if not svgs[i].on_canvas}
    for frame, members in groups.items():
        if len(members) > 1:
            scales = [estimates[i].scale for i in members]
            names = ", ".join(svgs[i].name for i in members)
            if max(scales) / min(scales) > 2.0:
                # a factor two between letters means they were not drawn at one size
                notes.append(f"{names}: same coordinate system ({_describe_frame(frame)}) but sizes disagree by "
                             f"{max(scales) / min(scales):.1f}x; placed one by one")
            else:
                scale = statistics.median(scales)
                baseline = statistics.median(estimates[i].baseline for i in members)
                notes.append(f"{names}: same coordinate system ({_describe_frame(frame)}); one common "
                             f"placement, the median of the per-letter estimates: 1 em = {scale:.4g} units, "
                             f"baseline at y = {baseline:.4g}")
                for i in members:
                    placement[i] = (scale, baseline, "placed with the common transform (relative sizes and "
                                    "baselines kept)")
                continue
        for i in members:
            e = estimates[i]
            placement[i] = (e.scale, e.baseline, f"placed by bounding box; {e.what}")

    outlines, advances = {}, {}
    for i, svg in enumerate(svgs):
        char = letters[i]
        if svg.on_canvas:
            outline = canonicalize(svg.outline)
            b = svg.bounds
            advance = (b[2] - b[0]) * CANVAS_EM + 2 * side_bearing(char)
            how = "already on the project's canvas (viewBox 0 0 1 1); kept as drawn"
        else:
            scale, baseline, how = placement[i]
            outline, advance = _place(svg, char, scale, baseline)
        note = f"{svg.name}: '{char}' {how}; advance assumed {advance:.2f} em"
        overflow = _canvas_overflow(outline)
        if overflow:
            note += f"; {overflow}"
        notes.append(note)
        outlines[char] = outline
        advances[char] = round(advance, 4)
    return SvgGlyphs(outlines, notes, advances)
