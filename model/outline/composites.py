"""Accented letters as composites: a base letter and a mark, placed by anchors computed from
the base's outline, as a font designer builds them.

Every character of GF Latin Core that Unicode decomposes (é = e + U+0301) is written as a
composite glyph of two components — its base and a combining mark — moved into place, never
drawn again. A mark's combining glyph (``acutecomb``, ``uni0302`` …) is the font's own spacing
accent (´ ˆ …; the comma below is the comma) moved, zero-width and sitting
over the preceding glyph's place (a monospace font's in its own cell), so that text typed decomposed (e + U+0301) takes the same
mark, placed by the GPOS ``mark`` feature; ``mkmk`` stacks a second top mark over the first.

**Anchors** are measured on the outlines, in font units:

- *top* of a base: x the middle of its ink in the band ``BAND_EM`` below its top, y its ink
  top plus the font's accent gap — the gap the font's own spacing accents keep above the
  x-height (their drawn height is where the design puts them over a lowercase letter; the
  median over the accents, within ``GAP_EM``); over capitals the gap is ``CASE_GAP`` of it and
  the mark is its flatter ``.case`` form (``CASE_FLATTEN`` of its height, drawn as a glyph of
  its own), as designers draw capital accents;
- *bottom* (the comma below of Ș ț Ķ ļ ņ ŗ Ģ): the middle of the base's bottom band, the
  comma's top ``BELOW_GAP`` of the accent gap under the ink;
- *cedilla* and *ogonek* (Ç ş / Ą ę į ų): the cedilla under the middle of the bottom band, the
  ogonek's joint under the bottom band's last stroke (its right edge less half a stem), both
  tucked ``TUCK_STEMS`` of a stem into the base's bottom stroke (at most ``TUCK_MAX`` of their own height);
- a mark's own anchor (``_top`` …) is the middle of its ink at the side that faces the base (a
  mark below: of its head, the top ``HEAD_SHARE`` of its height, at most ``BAND_EM``).

**As fonts do it**: í ì î ï ī take the dotless ı (drawn, or made from i by dropping the
contours above the x-height) and ``ccmp`` swaps i for ı before a top mark; the cedilla of
Ģ Ķ Ļ Ņ Ŗ and their lowercase is drawn as a comma below, ģ's as a turned comma above (‘, or
the comma turned); the caron of ď ľ ť Ľ is an apostrophe beside the stem (’, else the comma or
the straight quote), the advance widened to hold it (a monospace font's cell is not widened: the
base moves into its side bearing, and where the apostrophe still does not fit, the caron goes above).

A composite's advance is its base's (ď ľ ť Ľ: widened to hold the apostrophe and a gap, but
for a monospace font's one cell). Only composites whose base and mark the font has are made; ``plan`` says which.
"""
from __future__ import annotations

import math
import unicodedata
from dataclasses import dataclass, field

import numpy as np
from fontTools.misc.transform import Transform
from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.recordingPen import RecordingPen
from fontTools.pens.transformPen import TransformPen

from model.outline import charset, kerning

BAND_EM = 0.12  # depth of the band at a base's top (bottom) whose ink middle holds the mark
GAP_EM = (0.03, 0.15)  # the accent gap above the x-height: the spacing accents' median, kept within
DEFAULT_GAP_EM = 0.08  # … or this where the font draws no top accent
CASE_GAP = 0.75  # a capital's accent gap, of the lowercase's
CASE_FLATTEN = 0.8  # a capital's top mark, of the mark's height
BELOW_GAP = 0.6  # the comma below's gap under the base, of the accent gap
TUCK_STEMS = 0.5  # how far a cedilla's and an ogonek's top reach into the base's bottom stroke
TUCK_MAX = 0.5  # … but at most this share of the mark's own height
HEAD_SHARE = 0.3  # a mark below hangs from the middle of its top part: this share of its height (at most BAND_EM)
APOSTROPHE_GAP_STEMS = 0.3  # ď ľ ť Ľ: the apostrophe's gap right of the stem, in stems
MONO_GAP = 0.5  # … that gap in a monospace font, whose cell has no room to spare
MONO_OVERHANG_EM = 0.08  # … how far the apostrophe may hang over a monospace cell (DejaVu Sans Mono's ď: 0.04 em)
RAISE_EM, RAISE_STEPS = 0.01, 30  # … raised by this, up to so many times, until it clears the base's ink
TOP_MARKS = "\u0300\u0301\u0302\u0303\u0304\u0306\u0307\u0308\u030a\u030b\u030c"
COMMA_BELOW, CEDILLA, OGONEK, CARON = "\u0326", "\u0327", "\u0328", "\u030c"
ATTACH = {**{m: "top" for m in TOP_MARKS}, COMMA_BELOW: "bottom", CEDILLA: "cedilla", OGONEK: "ogonek"}
COMMA_CEDILLA = "GKLNRgklnr"  # Latvian and Romanian bases: their cedilla is a comma below
APOSTROPHE_CARON = "dltL"  # their caron is an apostrophe beside the stem
DOTLESS = {"i": "\u0131", "j": "\u0237"}
TURNED_COMMA = "commaturnedabovecomb"
APOSTROPHE = "caroncomb.alt"


def name(char: str) -> str:
    """A character's glyph name (the Adobe Glyph List's; letters their own)."""
    return charset.glyph_name(char)


@dataclass
class Composition:
    """What ``plan`` adds to a font (font units; glyph names as the font names them)."""

    chars: list = field(default_factory=list)  # the encoded glyphs added: composites, combining marks, ı ȷ made from i j
    extras: list = field(default_factory=list)  # unencoded helper glyphs (.case marks, the apostrophe, the turned comma)
    glyphs: dict = field(default_factory=dict)  # name → RecordingPen, decomposed (what a CFF font holds)
    advances: dict = field(default_factory=dict)
    components: dict = field(default_factory=dict)  # name → [(component name, dx, dy)]
    anchors: dict = field(default_factory=dict)  # name → {anchor name: (x, y)}
    bases: dict = field(default_factory=dict)  # composite char → its base char (for spacing)
    anchored: list = field(default_factory=list)  # the base glyphs the ``mark`` feature places marks on
    marks: dict = field(default_factory=dict)  # combining char → the glyph name it is drawn in
    skipped: dict = field(default_factory=dict)  # char → why it could not be made


def _bounds(rec: RecordingPen):
    b = BoundsPen(None)
    rec.replay(b)
    return b.bounds


def _moved(rec: RecordingPen, transform) -> RecordingPen:
    out = RecordingPen()
    rec.replay(TransformPen(out, transform))
    return out


def _profile(rec: RecordingPen, upm: int):
    pen = kerning.ProfilePen(scale=1 / upm)
    rec.replay(pen)
    return pen.profiles()


def _band(rec: RecordingPen, upm: int, lo: float, hi: float):
    """(xmin, xmax) of the ink between heights lo and hi (units), or the ink's whole width."""
    left, right = _profile(rec, upm)
    rows = (kerning.ROWS * upm >= lo) & (kerning.ROWS * upm <= hi) & ~np.isnan(left)
    if not rows.any():
        b = _bounds(rec)
        return b[0], b[2]
    return float(np.nanmin(left[rows])) * upm, float(np.nanmax(right[rows])) * upm


class _Font:
    """The drawn glyphs and the measures the anchors need."""

    def __init__(self, glyphs: dict, advances: dict, chars, upm: int, stem: int, fixed: bool):
        self.glyphs, self.advances, self.upm, self.fixed = glyphs, advances, upm, fixed
        self.chars = set(chars)
        x = _bounds(glyphs[name("x")]) if "x" in self.chars else None
        self.x_height = x[3] if x else 0.5 * upm
        self.stem = stem if stem > 0 else 0.08 * upm
        gaps = []
        for m in TOP_MARKS:
            b = self.box(charset.COMBINING[m])
            if b:
                gaps.append(b[1] - self.x_height)
        lo, hi = (g * upm for g in GAP_EM)
        self.gap = float(np.clip(np.median(gaps), lo, hi)) if gaps else DEFAULT_GAP_EM * upm

    def has(self, char: str) -> bool:
        return char in self.chars and bool(self.glyphs[name(char)].value)

    def box(self, char: str):
        return _bounds(self.glyphs[name(char)]) if self.has(char) else None


def _dotless(font: _Font, comp: Composition) -> None:
    """ı and ȷ where the font does not draw them: i and j without the contours above the x-height."""
    for base, dotless in DOTLESS.items():
        if font.has(dotless) or not font.has(base) or dotless not in charset.LATIN_CORE:
            continue
        kept, dropped = RecordingPen(), False
        contour = []
        for op, args in font.glyphs[name(base)].value:
            contour.append((op, args))
            if op in ("closePath", "endPath"):
                rec = RecordingPen()
                rec.value = contour
                b = _bounds(rec)
                if b and b[1] > 0.8 * font.x_height:
                    dropped = True
                else:
                    kept.value += contour
                contour = []
        if not dropped or not kept.value:
            comp.skipped[dotless] = f"{base} has no separate dot to drop"
            continue
        n = name(dotless)
        comp.glyphs[n], comp.advances[n] = kept, font.advances[name(base)]
        comp.chars.append(dotless)
        font.glyphs[n] = kept
        font.advances[n] = font.advances[name(base)]
        font.chars.add(dotless)


def _add_mark(comp: Composition, font: _Font, mark_name: str, rec: RecordingPen, attach: str) -> None:
    """A zero-width mark glyph drawn from ``rec`` (units), centred over the preceding glyph's
    place (an o's half advance to the left of the origin), with its own anchor and, for a top
    mark, the anchor a second mark stacks on. An outline of its own, not a component: the
    composites refer to it, and components of components are what fonts avoid (fontbakery's
    nested_components)."""
    b = _bounds(rec)
    o = font.advances.get(name("o"), font.upm // 2)
    # a monospace font's mark keeps the one cell, its ink in the middle of it (as DejaVu Sans Mono's)
    dx = round((o / 2 if font.fixed else -o / 2) - (b[0] + b[2]) / 2)
    comp.glyphs[mark_name] = _moved(rec, (1, 0, 0, 1, dx, 0))
    comp.advances[mark_name] = o if font.fixed else 0
    xmid = (b[0] + b[2]) / 2 + dx
    if attach == "top":
        comp.anchors[mark_name] = {"_top": (round(xmid), round(b[1])), "top": (round(xmid), round(b[3] + font.gap))}
    else:
        # it hangs from its head: the top of its own height (a small ogonek is all within BAND_EM)
        lo, hi = _band(rec, font.upm, b[3] - min(BAND_EM * font.upm, HEAD_SHARE * (b[3] - b[1])), b[3])
        comp.anchors[mark_name] = {f"_{attach}": (round((lo + hi) / 2 + dx), round(b[3]))}


def _marks(font: _Font, comp: Composition) -> None:
    """The combining marks (encoded) from the spacing accents, and the helper marks."""
    for mark, spacing in charset.COMBINING.items():
        if mark not in charset.LATIN_CORE or not font.has(spacing):
            comp.skipped[mark] = f"the font draws no {spacing}"
            continue
        rec = font.glyphs[name(spacing)]
        b = _bounds(rec)
        if mark == COMMA_BELOW:  # the comma, lowered under the baseline by the gap
            rec = _moved(rec, (1, 0, 0, 1, 0, round(-BELOW_GAP * font.gap - b[3])))
        _add_mark(comp, font, name(mark), rec, ATTACH[mark])
        comp.chars.append(mark)
        comp.marks[mark] = name(mark)
        if ATTACH[mark] == "top":  # the flatter capital form, its own outline
            lo = b[1]
            flat = _moved(rec, Transform().translate(0, lo).scale(1, CASE_FLATTEN).translate(0, -lo))
            _add_mark(comp, font, name(mark) + ".case", _rounded(flat), "top")
            comp.extras.append(name(mark) + ".case")
    turned = "\u2018" if font.has("\u2018") else ("," if font.has(",") else None)
    if turned:
        rec = font.glyphs[name(turned)]
        if turned == ",":  # the comma turned about its middle
            b = _bounds(rec)
            mid = ((b[0] + b[2]) / 2, (b[1] + b[3]) / 2)
            rec = _rounded(_moved(rec, Transform().translate(*mid).rotate(math.pi).translate(-mid[0], -mid[1])))
        _add_mark(comp, font, TURNED_COMMA, rec, "top")
        comp.extras.append(TURNED_COMMA)
    apostrophe = next((c for c in ("\u2019", ",", "'") if font.has(c)), None)
    if apostrophe:
        comp.glyphs[APOSTROPHE] = font.glyphs[name(apostrophe)]
        comp.advances[APOSTROPHE] = font.advances[name(apostrophe)] if font.fixed else 0
        comp.extras.append(APOSTROPHE)


def _rounded(rec: RecordingPen) -> RecordingPen:
    out = RecordingPen()
    for op, args in rec.value:
        out.value.append((op, tuple(None if p is None else (round(p[0]), round(p[1])) for p in args)))
    return out


def _base_anchor(font: _Font, base: str, attach: str, case: bool) -> tuple:
    rec = font.glyphs[name(base)]
    b = _bounds(rec)
    if attach == "top":
        lo, hi = _band(rec, font.upm, b[3] - BAND_EM * font.upm, b[3])
        return round((lo + hi) / 2), round(b[3] + font.gap * (CASE_GAP if case else 1.0))
    lo, hi = _band(rec, font.upm, b[1], b[1] + BAND_EM * font.upm)
    if attach == "bottom":
        return round((lo + hi) / 2), round(min(0, b[1]) - BELOW_GAP * font.gap)
    tuck = round(TUCK_STEMS * font.stem)
    if attach == "cedilla":
        return round((lo + hi) / 2), round(b[1] + tuck)
    return round(hi - font.stem / 2), round(b[1] + tuck)  # ogonek: under the last stroke


def _choose(font: _Font, char: str):
    """(base char, mark glyph name, attachment) of a composite, as fonts build it, or why not."""
    base, *marks = unicodedata.normalize("NFD", char)
    if len(marks) != 1:
        return None, f"{len(marks)} marks"
    mark = marks[0]
    attach = ATTACH.get(mark)
    if attach is None:
        return None, f"no attachment for U+{ord(mark):04X}"
    if mark == CEDILLA and base in COMMA_CEDILLA:
        if base == "g":
            return (base, TURNED_COMMA, "top"), None
        mark, attach = COMMA_BELOW, "bottom"
    if mark == CARON and base in APOSTROPHE_CARON:
        return (base, APOSTROPHE, "beside"), None
    if attach == "top" and base in DOTLESS and font.has(DOTLESS[base]):
        base = DOTLESS[base]
    mark_name = name(mark) + (".case" if attach == "top" and base.isupper() else "")
    return (base, mark_name, attach), None


def _beside(font: _Font, comp: Composition, char: str, base: str) -> bool:
    """ď ľ ť Ľ: the apostrophe right of the stem's top, its top at the base's ink top, raised
    where the base's ink reaches under it (t's crossbar); the advance widened to hold it. A
    monospace font keeps its one cell: the gap narrows (``MONO_GAP``), the base moves left into half
    its side bearing and the apostrophe may hang over the cell's edge by ``MONO_OVERHANG_EM``
    (DejaVu Sans Mono's own ď by 0.04 em); False where even so it does not fit (``plan`` then
    puts the caron above)."""
    rec = font.glyphs[name(base)]
    b = _bounds(rec)
    _, stem_right = _band(rec, font.upm, b[3] - BAND_EM * font.upm, b[3])
    a = _bounds(comp.glyphs[APOSTROPHE])
    gap = APOSTROPHE_GAP_STEMS * font.stem * (MONO_GAP if font.fixed else 1.0)
    dx, dy = round(stem_right + gap - a[0]), round(b[3] - a[3])
    adv, shift = font.advances[name(base)], 0
    if font.fixed and a[2] + dx > adv:
        shift = min(a[2] + dx - adv, max(0, round(b[0] / 2)))
        dx -= shift
        if a[2] + dx - adv > MONO_OVERHANG_EM * font.upm:
            return False
    left, right = _profile(rec, font.upm)
    rows = kerning.ROWS * font.upm
    for _ in range(RAISE_STEPS):
        under = (rows >= a[1] + dy - gap) & (rows <= a[3] + dy) & ~np.isnan(right)
        if not under.any() or np.nanmax(right[under]) * font.upm - shift < a[0] + dx:
            break
        dy += round(font.upm * RAISE_EM)
    _compose(font, comp, char, base, APOSTROPHE, dx, dy, shift)
    comp.advances[name(char)] = adv if font.fixed else max(adv, round(a[2] + dx + gap))
    return True


def _compose(font: _Font, comp: Composition, char: str, base: str, mark_name: str, dx: int, dy: int,
             shift: int = 0) -> None:
    """The composite of ``base`` (moved left by ``shift``: a monospace ď's d) and the mark moved by (dx, dy)."""
    n = name(char)
    if font.fixed and mark_name != APOSTROPHE:  # a monospace font's mark stays inside the one cell where it can (``_beside`` placed the apostrophe)
        m, adv = _bounds(comp.glyphs[mark_name]), font.advances[name(base)]
        dx = int(min(max(dx, -m[0]), adv - m[2])) if m[2] - m[0] <= adv else dx
    rec = RecordingPen()
    rec.value = _moved(font.glyphs[name(base)], (1, 0, 0, 1, -shift, 0)).value + \
        _moved(comp.glyphs[mark_name], (1, 0, 0, 1, dx, dy)).value
    comp.glyphs[n] = rec
    comp.advances[n] = font.advances[name(base)]
    comp.components[n] = [(name(base), -shift, 0), (mark_name, dx, dy)]
    comp.bases[char] = base
    comp.chars.append(char)


def buildable(chars) -> str:
    """The characters a font drawing ``chars`` can set: those, the composites of GF Latin Core
    that ``plan`` can build from them (their base, or ı ȷ from i j, and their mark's source:
    the spacing accent, the comma for a comma below, ‘ or the comma turned for ģ, ’ , or ' for the
    apostrophe caron), the combining marks so drawn, and the spaces."""
    have = set(chars) | set(charset.BLANK)
    have |= {d for b, d in DOTLESS.items() if b in have and d in charset.LATIN_CORE}
    sources = {m: {charset.COMBINING[m]} for m in charset.COMBINING}
    have |= {m for m in charset.COMBINING if m in charset.LATIN_CORE and charset.COMBINING[m] in have}
    for char in charset.LATIN_CORE:
        if not charset.is_composite(char) or char in have:
            continue
        base, mark = unicodedata.normalize("NFD", char)[:2]
        if mark == CEDILLA and base in COMMA_CEDILLA:
            need = {"\u2018", ","} if base == "g" else {","}
        elif mark == CARON and base in APOSTROPHE_CARON:
            need = {"\u2019", ",", "'"}
        else:
            need = sources.get(mark, set())
        if base in have and need & have:
            have.add(char)
    for char in list(have):  # a case pair holds both or neither (``plan``'s rule)
        other = char.swapcase()
        if charset.is_composite(char) and len(other) == 1 and other != char and other in charset.LATIN_CORE \
                and other not in have:
            have.discard(char)
    return "".join(sorted(have))


def plan(glyphs: dict, advances: dict, chars, upm: int, stem: int = 0, fixed: bool = False,
         wanted: str = charset.LATIN_CORE) -> Composition:
    """The composites, combining marks and helper glyphs of ``wanted`` that a font of these
    drawn glyphs (name → RecordingPen in font units, advances name → units) can build;
    ``fixed``: a monospace font (no advance widened)."""
    font = _Font(dict(glyphs), dict(advances), chars, upm, stem, fixed)
    comp = Composition()
    _dotless(font, comp)
    _marks(font, comp)
    for char in wanted:
        if not charset.is_composite(char) or font.has(char):
            continue
        choice, why = _choose(font, char)
        if choice is None:
            comp.skipped[char] = why
            continue
        base, mark_name, attach = choice
        if not font.has(base) or mark_name not in comp.glyphs:
            comp.skipped[char] = f"no {base if not font.has(base) else mark_name} to build it from"
            continue
        if attach == "beside":
            if _beside(font, comp, char, base):
                continue
            mark_name, attach = name(CARON) + (".case" if base.isupper() else ""), "top"  # no room beside
            if mark_name not in comp.glyphs:
                comp.skipped[char] = "the apostrophe does not fit the monospace cell and there is no caron"
                continue
        bx, by = _base_anchor(font, base, attach, base.isupper())
        mx, my = comp.anchors[mark_name][f"_{attach}"]
        if attach in ("cedilla", "ogonek"):  # a small mark tucks in at most half its height: it still hangs
            # below the base, and below the baseline where the base's bottom sits above it (a drawn s that floats)
            m, low = _bounds(comp.glyphs[mark_name]), _bounds(font.glyphs[name(base)])[1]
            by = min(by, round(min(low, 0) + TUCK_MAX * (m[3] - m[1])))
        _compose(font, comp, char, base, mark_name, bx - mx, by - my)
    _pairs_only(font, comp, wanted)
    _base_anchors(font, comp)
    return comp


def _pairs_only(font: _Font, comp: Composition, wanted: str) -> None:
    """Drop a composite whose other case cannot be made (ď without Ď: a font's case mapping
    must hold both or neither)."""
    for char in list(comp.bases):
        other = char.swapcase()
        if len(other) == 1 and other != char and other in wanted and other not in comp.bases and not font.has(other):
            n = name(char)
            for d in (comp.glyphs, comp.advances, comp.components, comp.bases):
                d.pop(n if d is not comp.bases else char, None)
            comp.chars.remove(char)
            comp.skipped[char] = f"its other case {other} cannot be made"


def _base_anchors(font: _Font, comp: Composition) -> None:
    """Every letter's anchors (for the ``mark`` feature), the attachments its marks use."""
    for c in charset.LETTERS + "".join(DOTLESS.values()):
        if not font.has(c):
            continue
        comp.anchors[name(c)] = {a: _base_anchor(font, c, a, c.isupper()) for a in ("top", "bottom", "cedilla", "ogonek")}
        comp.anchored.append(name(c))


def feature_text(comp: Composition) -> str:
    """The ``ccmp``, ``mark`` and ``mkmk`` features (feature-file syntax, without the
    languagesystem lines); empty when the font has no combining mark."""
    marks = list(comp.marks.values()) + [e for e in comp.extras if e.endswith(".case")]
    if not comp.marks:
        return ""
    lines, classes = [], set()
    for n in marks:
        (key, (x, y)), = ((k, v) for k, v in comp.anchors[n].items() if k.startswith("_"))
        classes.add(key[1:])
        lines.append(f"markClass {n} <anchor {x} {y}> @MC_{key[1:]};")
    top = [comp.marks[m] for m in TOP_MARKS if m in comp.marks]
    caps = [n for n in comp.anchored if len(n) == 1 and n.isupper()]
    lines.append("feature ccmp {")
    for b, d in DOTLESS.items():
        if top and name(d) in comp.anchored:
            lines.append(f"    sub {name(b)}' [{' '.join(top)}] by {name(d)};")
    if top and caps:
        lines.append(f"    sub [{' '.join(caps)}] [{' '.join(top)}]' by [{' '.join(t + '.case' for t in top)}];")
    lines.append("} ccmp;")
    lines.append("feature mark {")
    for n in comp.anchored:
        parts = [f"<anchor {x} {y}> mark @MC_{a}" for a, (x, y) in comp.anchors[n].items() if a in classes]
        lines.append(f"    pos base {n} {' '.join(parts)};")
    lines.append("} mark;")
    lines.append("feature mkmk {")
    for n in marks:
        if "top" in comp.anchors[n]:
            x, y = comp.anchors[n]["top"]
            lines.append(f"    pos mark {n} <anchor {x} {y}> mark @MC_top;")
    lines.append("} mkmk;")
    return "\n".join(lines) + "\n"
