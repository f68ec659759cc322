"""Placement: a set of SVG glyphs → canonical outlines on the project's canvas.

``read_svg_glyphs(items, chars=None, max_bytes=DEFAULT_MAX_BYTES) -> SvgGlyphs``: ``items``
is a list of ``(name, source)`` pairs (a bare path is accepted too); ``source`` is the
file's bytes, or a ``str``/``os.PathLike`` path. ``chars`` (optional, same length, ``None``
entries allowed) says which letter each file is; otherwise the file name tells
(``model.outline.svg.names.char_from_filename``). Returns ``SvgGlyphs(outlines, notes,
advances)``: ``outlines`` maps char → canonical ``Outline`` on the canvas (ready for
``model.outline.glyph.encode``), ``notes`` is a list of one-line remarks saying what was
done and what was ignored, ``advances`` maps char → the advance width assumed, in em.
GlyphError reasons of its own: ``unknown-char``, ``duplicate-char``, ``bad-argument``.

The SVG's coordinates are arbitrary, so the glyph is placed from its bounding box and from
what letter it is: ``model.outline.svg.extents.typical_extent`` gives where that letter's
ink usually lies (cap height 0.70 em, x-height 0.50 em, ascenders 0.72 em, descenders
0.22 em below the baseline, with overshoot for round letters); the box's height fixes the
scale and its bottom the baseline. The glyph is centred horizontally (the advance is
unknown: the box width plus typical side bearings is assumed and reported). Glyphs given
together that share one coordinate system (same viewBox and size) get one common
transform, the median of the per-glyph estimates, so their relative sizes and baselines
survive; when their per-glyph scales disagree by more than a factor two they were not drawn
at one size and are placed one by one. A document whose viewBox is the project's own canvas
(``0 0 1 1``) is kept exactly where it is drawn.
"""
from __future__ import annotations

import os
import statistics
from dataclasses import dataclass
from typing import NamedTuple, Sequence

from fontTools.misc.transform import Transform

from model.outline.glyph import CANVAS_EM, TOP_EM, GlyphError, canonicalize
from model.outline.svg.document import DEFAULT_MAX_BYTES, SvgOutline, load_svg
from model.outline.svg.extents import side_bearing, typical_extent
from model.outline.svg.geometry import outline_bounds, transform_outline
from model.outline.svg.names import char_from_filename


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
    return canonicalize(transform_outline(svg.outline, t)), advance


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


def _placements(svgs: list[SvgOutline], letters: list[str], notes: list[str]) -> dict[int, tuple[float, float, str]]:
    """(scale, baseline, how) for every glyph not on the canvas: one common transform per
    shared coordinate system, unless the letters' sizes disagree; notes said on the way."""
    placement: dict[int, tuple[float, float, str]] = {}
    groups: dict[tuple, list[int]] = {}
    for i, svg in enumerate(svgs):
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
    return placement


def read_svg_glyphs(items: Sequence, chars: Sequence[str | None] | None = None,
                    max_bytes: int = DEFAULT_MAX_BYTES) -> SvgGlyphs:
    """Reference glyphs from SVG files → canonical canvas outlines, notes and advances.

    ``items``: ``(name, source)`` pairs or bare paths; ``source`` is bytes (the file) or a
    path. ``chars``: the letter of each item (``None`` entries: from the file name)."""
    items = list(items)
    if chars is not None and len(chars) != len(items):
        raise GlyphError("bad-argument", f"{len(items)} SVG files but {len(chars)} characters given")
    svgs, letters = _load_all(items, chars, max_bytes)
    notes: list[str] = [n for svg in svgs for n in svg.notes]
    placement = _placements(svgs, letters, notes)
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
