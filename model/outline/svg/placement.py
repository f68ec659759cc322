"""Placement: a set of SVG glyphs → canonical outlines on the project's canvas.

``read_svg_glyphs(items, chars=None, max_bytes=DEFAULT_MAX_BYTES) -> SvgGlyphs``: ``items``
is a list of ``(name, source)`` pairs (a bare path is accepted too); ``source`` is the
file's bytes, or a ``str``/``os.PathLike`` path. ``chars`` (optional, same length, ``None``
entries allowed) says which letter each file is; otherwise the file name tells
(``model.outline.svg.names.char_from_filename``). Returns ``SvgGlyphs(outlines, notes,
advances)``: ``outlines`` maps char → canonical ``Outline`` on the canvas (ready for
``model.outline.glyph.encode``), ``notes`` is a list of one-line remarks saying what was
done and what was ignored, ``advances`` maps char → the advance width in em (read from an
em-box export, otherwise assumed).
GlyphError reasons of its own: ``unknown-char``, ``duplicate-char``, ``bad-argument``.

Where a glyph goes is read from the files where they state it and guessed only where they
do not (``model.outline.svg.frames``): em-box exports (a font editor's: the viewBox height is
the em, the width the advance, the baseline at a common y, or a y-flip that says where it
is) are placed exactly, with their own advances; files that share units (the same length
per user unit, or the same frame) get one scale and, where they agree on it, one baseline,
fitted for the set from where the letters' ink usually lies
(``model.outline.svg.extents.typical_extent``: cap height 0.70 em, x-height 0.50 em,
ascenders 0.72 em, descenders 0.22 em below the baseline, with overshoot for round
letters); anything else is placed one by one, the box's height fixing the scale and its
bottom the baseline. Without an advance in the file the glyph is centred horizontally and
the box width plus typical side bearings is assumed and reported. The notes say which
reading was taken. A document whose viewBox is the project's own canvas (``0 0 1 1``) is
kept exactly where it is drawn. ``legacy=True`` is the placement from before em boxes and
shared units were read, kept for ``model.report.svg_placement``.

A person who sees the placement (the app draws it with its guides: ``model.report.preview.
placement_svg``) may correct it for the whole set: ``scale`` (× the glyphs' size, about their
baseline and centre; the advances follow) and ``shift_em`` (the glyphs moved up by that much
of the em, down if negative), applied after the placement above, within ``SCALE_RANGE`` and
``SHIFT_RANGE_EM``; the notes say so.
"""
from __future__ import annotations

import os
from typing import NamedTuple, Sequence

from fontTools.misc.transform import Transform

from model.outline.glyph import CANVAS_EM, TOP_EM, GlyphError, canonicalize
from model.outline.svg.document import DEFAULT_MAX_BYTES, SvgOutline, load_svg
from model.outline.svg.extents import side_bearing
from model.outline.svg.frames import Placement, plan
from model.outline.svg.geometry import outline_bounds, transform_outline
from model.outline.svg.names import char_from_filename


SCALE_RANGE = (0.5, 2.0)  # a hand correction of the placement's scale
SHIFT_RANGE_EM = (-0.3, 0.3)  # and of its baseline


class SvgGlyphs(NamedTuple):
    outlines: dict  # char -> canonical Outline on the canvas
    notes: list  # one-line remarks for a person
    advances: dict  # char -> assumed advance width, em
    guessed: tuple = ()  # the chars whose file states no advance: centred on their box, advance assumed
    stated: tuple = ()  # the chars whose file states its advance (an em-box export's viewBox width)


def _place(svg: SvgOutline, char, p: Placement):
    """Canvas outline and advance (em). Where the file states the glyph's origin and advance
    (an em box) the advance is centred on the canvas as a font's is; otherwise the glyph's box
    is centred, which is where a font's glyph sits when its side bearings are equal."""
    b = svg.bounds
    k = 1.0 / (p.scale * CANVAS_EM)
    if p.origin is None or p.advance is None:
        cx = (b[0] + b[2]) / 2
        advance = (b[2] - b[0]) / p.scale + 2 * side_bearing(char)
    else:
        advance = p.advance
        cx = p.origin + advance * p.scale / 2
    t = Transform(k, 0, 0, k, 0.5 - cx * k, TOP_EM / CANVAS_EM - p.baseline * k)
    return canonicalize(transform_outline(svg.outline, t)), advance


def check_adjustment(scale, shift_em) -> tuple[float, float]:
    """The hand correction of a placement, checked: (scale, shift in em)."""
    out = []
    for value, what, (low, high) in ((scale, "the placement scale", SCALE_RANGE),
                                     (shift_em, "the placement's shift (em)", SHIFT_RANGE_EM)):
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise GlyphError("options", f"{what} must be a number, not {value!r}") from None
        if not low <= v <= high:  # NaN fails too
            raise GlyphError("options", f"{what} must be in [{low:g}, {high:g}], not {value}")
        out.append(v)
    return out[0], out[1]


def adjusted(outline, scale: float, shift_em: float):
    """``outline`` on the canvas scaled by ``scale`` about the canvas' centre line at the
    baseline, then moved up by ``shift_em``."""
    if scale == 1.0 and shift_em == 0.0:
        return outline
    base = TOP_EM / CANVAS_EM
    t = Transform(scale, 0, 0, scale, 0.5 * (1 - scale), base * (1 - scale) - shift_em / CANVAS_EM)
    return canonicalize(transform_outline(outline, t))


def _adjustment_note(scale: float, shift_em: float) -> str | None:
    parts = []
    if scale != 1.0:
        parts.append(f"scaled ×{scale:.3g}")
    if shift_em:
        parts.append(f"moved {'up' if shift_em > 0 else 'down'} {abs(shift_em):.3g} em")
    return f"placement corrected by hand: every glyph {' and '.join(parts)}" if parts else None


def _canvas_overflow(outline) -> str | None:
    b = outline_bounds(outline)
    if b is None:
        return None
    over = max(-b[0], -b[1], b[2] - 1.0, b[3] - 1.0)
    if over > 1e-3:
        return f"extends {over * CANVAS_EM:.2f} em past the canvas edge (it will be cut off in images)"
    return None


def _item_name_source(i: int, item) -> tuple[str, object]:
    if isinstance(item, (str, os.PathLike)):
        return os.path.basename(os.fspath(item)), item
    try:
        name, source = item
    except (TypeError, ValueError):
        raise GlyphError("bad-argument", f"item {i}: expected (name, bytes or path), got "
                         f"{type(item).__name__}") from None
    return os.path.basename(os.fspath(name)), source


def _load_all(items: list, chars, max_bytes: int) -> tuple[list[SvgOutline], list[str]]:
    """Every item read, each with its letter (given, or from the file name); one file per letter."""
    svgs: list[SvgOutline] = []
    letters: list[str] = []
    for i, item in enumerate(items):
        name, source = _item_name_source(i, item)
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
    return svgs, letters


def read_svg_glyphs(items: Sequence, chars: Sequence[str | None] | None = None,
                    max_bytes: int = DEFAULT_MAX_BYTES, *, legacy: bool = False, scale: float = 1.0,
                    shift_em: float = 0.0) -> SvgGlyphs:
    """Reference glyphs from SVG files → canonical canvas outlines, notes and advances.

    ``items``: ``(name, source)`` pairs or bare paths; ``source`` is bytes (the file) or a
    path. ``chars``: the letter of each item (``None`` entries: from the file name).
    ``legacy``: the placement from before em boxes and shared units were read.
    ``scale``, ``shift_em``: a person's correction of the placement (``adjusted``)."""
    scale, shift_em = check_adjustment(scale, shift_em)
    items = list(items)
    if chars is not None and len(chars) != len(items):
        raise GlyphError("bad-argument", f"{len(items)} SVG files but {len(chars)} characters given")
    svgs, letters = _load_all(items, chars, max_bytes)
    notes: list[str] = [n for svg in svgs for n in svg.notes]
    placement, found = plan(svgs, letters, legacy)
    notes.extend(found)
    outlines, advances, guessed, said = {}, {}, [], []
    for i, svg in enumerate(svgs):
        char = letters[i]
        if svg.on_canvas:
            outline = canonicalize(svg.outline)
            b = svg.bounds
            advance = (b[2] - b[0]) * CANVAS_EM + 2 * side_bearing(char)
            how = "already on the project's canvas (viewBox 0 0 1 1); kept as drawn"
            stated = False
        else:
            how, stated = placement[i].how, placement[i].advance is not None
            outline, advance = _place(svg, char, placement[i])
        outline, advance = adjusted(outline, scale, shift_em), advance * scale
        if not stated and not svg.on_canvas:
            guessed.append(char)
        if stated:
            said.append(char)
            note = f"{svg.name}: '{char}' {how}; advance {advance:.4g} em (the viewBox width)"
        else:
            note = f"{svg.name}: '{char}' {how}; advance assumed {advance:.2f} em"
        overflow = _canvas_overflow(outline)
        if overflow:
            note += f"; {overflow}"
        notes.append(note)
        outlines[char] = outline
        advances[char] = round(advance, 4)
    by_hand = _adjustment_note(scale, shift_em)
    if by_hand:
        notes.append(by_hand)
    return SvgGlyphs(outlines, notes, advances, tuple(guessed), tuple(said))
