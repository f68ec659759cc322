"""The glyph: one module owns how a glyph is read, placed, stored, drawn and rendered.

A glyph lives on the canvas of ``docs/glyph-canvas.md``: a 1.2 em square, 0.9 em above and
0.3 em below the baseline, centred on the advance. Coordinates here are *canvas units*:
(0, 0) is the canvas' top-left corner, (1, 1) its bottom-right, y points down, exactly the
``viewBox="0 0 1 1"`` of the SVG files the project writes.

Outlines enter through fontTools pens (``OutlinePen``), are canonicalised (fixed start
point, fixed contour order, one orientation), become a command tensor (``encode``) and go
back out through pens (``draw``): to SVG (``svg_document``), to images (``render``), to
fonts (any fontTools pen).

An ``Outline`` is a list of closed contours; a contour is ``(start, segments)`` where
``start`` is an (x, y) tuple and every segment is ``(kind, c1, c2, end)`` with ``kind`` in
{LINE, CURVE}; lines carry ``c1 = c2 = None``. A contour always ends at its start.

The tensor of a glyph (``GlyphTensor``) has ``max_commands + 1`` rows:
- ``types``: int8 command type per row (MOVE, LINE, CURVE, END; rows after the first END
  are END too);
- ``args``: float32 (rows, 6) = (x1, y1, x2, y2, x, y), every pair relative to the pen
  position before the command; unused pairs are 0;
- ``pos``: float32 (rows, 2) the absolute pen position after each command. It makes
  decoding exact (no accumulation of relative rounding) and is what the dataset keeps for
  the start of each contour; a model that predicts only ``args`` decodes by summation.
"""
from __future__ import annotations

import io
import math
from dataclasses import dataclass
from typing import Iterable, Sequence

import cairocffi
import cairosvg
import numpy as np
from fontTools.pens.areaPen import AreaPen
from fontTools.pens.cairoPen import CairoPen
from fontTools.pens.basePen import BasePen
from fontTools.pens.transformPen import TransformPen
from fontTools.svgLib.path import parse_path
from PIL import Image

from model.outline.charset import LETTERS, svg_filename  # noqa: F401  (svg_filename: the UFO names, re-exported)

CHARS = LETTERS  # the 52 letters; a checkpoint's or dataset's own set is its ``chars``
N_CHARS = len(CHARS)
MOVE, LINE, CURVE, END = 0, 1, 2, 3
N_TYPES = 4

CANVAS_EM = 1.2  # side of the square canvas, in em
TOP_EM = 0.9  # canvas top edge above the baseline, in em
DEFAULT_MAX_COMMANDS = 50

_EPS = 1e-9


class GlyphError(ValueError):
    """Bad input at the glyph level: a font that cannot be read, a letter that is missing,
    an outline over the command limit, an SVG that is not a glyph. ``reason`` is a short
    machine-readable tag the dataset builder counts by; ``str(err)`` is the message for a
    person."""

    def __init__(self, reason: str, message: str):
        super().__init__(message)
        self.reason = reason


# --------------------------------------------------------------------------- reading


def elevate(p0, q, p2):
    """A quadratic Bézier (p0, q, p2) as the identical cubic: its two handles and end."""
    c1 = (p0[0] + 2.0 / 3.0 * (q[0] - p0[0]), p0[1] + 2.0 / 3.0 * (q[1] - p0[1]))
    c2 = (p2[0] + 2.0 / 3.0 * (q[0] - p2[0]), p2[1] + 2.0 / 3.0 * (q[1] - p2[1]))
    return c1, c2, (float(p2[0]), float(p2[1]))


class OutlinePen(BasePen):
    """Collects an outline as closed contours of lines and cubics.

    TrueType quadratics are degree-elevated to cubics (exact); components are decomposed
    through the glyph set; zero-length segments are dropped; open paths are closed."""

    def __init__(self, glyphSet=None):
        super().__init__(glyphSet)
        self.contours: list[tuple[tuple[float, float], list]] = []
        self._start = None
        self._segments: list = []

    def _moveTo(self, pt):
        self._finish()
        self._start = (float(pt[0]), float(pt[1]))
        self._segments = []

    def _current(self):
        return self._segments[-1][3] if self._segments else self._start

    def _lineTo(self, pt):
        p0 = self._current()
        p = (float(pt[0]), float(pt[1]))
        if abs(p[0] - p0[0]) > _EPS or abs(p[1] - p0[1]) > _EPS:
            self._segments.append((LINE, None, None, p))

    def _curveToOne(self, pt1, pt2, pt3):
        p0 = self._current()
        pts = [(float(x), float(y)) for x, y in (pt1, pt2, pt3)]
        if all(abs(q[0] - p0[0]) <= _EPS and abs(q[1] - p0[1]) <= _EPS for q in pts):
            return  # a curve of zero extent draws nothing
        self._segments.append((CURVE, pts[0], pts[1], pts[2]))

    def _qCurveToOne(self, pt1, pt2):
        self._curveToOne(*elevate(self._current(), pt1, pt2))

    def _closePath(self):
        self._finish()

    def _endPath(self):
        self._finish()

    def _finish(self):
        if self._start is None:
            return
        if self._segments:
            self._lineTo(self._start)  # close explicitly: the contour ends at its start
            last = self._segments[-1]
            # snap the end exactly onto the start (the closing segment may be a curve)
            self._segments[-1] = (last[0], last[1], last[2], self._start)
            self.contours.append((self._start, self._segments))
        self._start, self._segments = None, []

    def outline(self):
        self._finish()
        return self.contours


def canvas_transform(units_per_em: float, advance: float):
    """Affine (xx, xy, yx, yy, dx, dy) from font units onto the canvas (y down)."""
    s = 1.0 / (units_per_em * CANVAS_EM)
    dx = (CANVAS_EM / 2.0 - advance / (2.0 * units_per_em)) / CANVAS_EM
    dy = TOP_EM / CANVAS_EM
    return (s, 0.0, 0.0, -s, dx, dy)


def outline_from_drawable(draw, glyph_set, units_per_em: float, advance: float):
    """Run ``draw(pen)`` through a canvas transform and collect the outline."""
    pen = OutlinePen(glyph_set)
    draw(TransformPen(pen, canvas_transform(units_per_em, advance)))
    return pen.outline()


# --------------------------------------------------------------------- canonical form


def signed_area(contour) -> float:
    """The contour's exact area in canvas units (fontTools' ``AreaPen``: closed form per
    segment), positive = clockwise on screen, since y points down."""
    pen = AreaPen()
    draw_outline([contour], pen)
    return pen.value


def reverse_contour(contour):
    start, segments = contour
    points = [start] + [s[3] for s in segments]  # points[-1] == start
    out = []
    for i in range(len(segments) - 1, -1, -1):
        kind, c1, c2, _ = segments[i]
        out.append((kind, c2, c1, points[i]))
    return (points[-1], out)


def _key(pt):
    return (round(pt[1], 6), round(pt[0], 6))


def canonicalize(outline):
    """Canonical form: the largest contour runs clockwise on screen (all contours are
    reversed together, which keeps the nonzero fill); each contour starts at its top-most,
    then left-most on-curve point; contours are ordered by that start point."""
    contours = [c for c in outline if c[1]]
    if not contours:
        return []
    largest = max(contours, key=lambda c: abs(signed_area(c)))
    if signed_area(largest) < 0:
        contours = [reverse_contour(c) for c in contours]
    result = []
    for start, segments in contours:
        points = [start] + [s[3] for s in segments[:-1]]
        k = min(range(len(points)), key=lambda i: (_key(points[i]), i))
        rotated = segments[k:] + segments[:k]
        result.append((points[k], rotated))
    result.sort(key=lambda c: (_key(c[0]), _key(c[1][0][3])))
    return result


def command_count(outline) -> int:
    """Drawing commands of an outline: one move per contour plus its segments."""
    return sum(1 + len(segs) for _, segs in outline)


# ---------------------------------------------------------------------------- tensor


@dataclass
class GlyphTensor:
    types: np.ndarray  # (rows,) int8
    args: np.ndarray  # (rows, 6) float32, relative
    pos: np.ndarray | None = None  # (rows, 2) float32, absolute end points

    @property
    def length(self) -> int:
        """Number of drawing commands before the first END."""
        ends = np.nonzero(self.types == END)[0]
        return int(ends[0]) if len(ends) else len(self.types)


def encode(outline, max_commands: int = DEFAULT_MAX_COMMANDS) -> GlyphTensor:
    """Outline (canonical) → command tensor with ``max_commands + 1`` rows."""
    n = command_count(outline)
    if n > max_commands:
        raise GlyphError("too-many-commands", f"{n} drawing commands, more than the limit of {max_commands}")
    rows = max_commands + 1
    types = np.full(rows, END, np.int8)
    args = np.zeros((rows, 6), np.float64)
    pos = np.zeros((rows, 2), np.float64)
    cur = (0.0, 0.0)
    i = 0
    for start, segments in outline:
        types[i] = MOVE
        args[i, 4:] = (start[0] - cur[0], start[1] - cur[1])
        pos[i] = start
        cur = start
        i += 1
        for kind, c1, c2, p in segments:
            types[i] = kind
            if kind == CURVE:
                args[i, 0:2] = (c1[0] - cur[0], c1[1] - cur[1])
                args[i, 2:4] = (c2[0] - cur[0], c2[1] - cur[1])
            args[i, 4:] = (p[0] - cur[0], p[1] - cur[1])
            pos[i] = p
            cur = p
            i += 1
    return GlyphTensor(types, args.astype(np.float32), pos.astype(np.float32))


def draw(tensor: GlyphTensor, pen) -> None:
    """Command tensor → any fontTools pen (canvas units). Exact when ``pos`` is present;
    otherwise positions are the running sum of relative arguments. Tolerates model output:
    a line or curve before any move starts a contour at the current point."""
    types = np.asarray(tensor.types)
    args = np.asarray(tensor.args, dtype=np.float64)
    pos = None if tensor.pos is None else np.asarray(tensor.pos, dtype=np.float64)
    cur = (0.0, 0.0)
    open_contour = False
    for i in range(len(types)):
        t = int(types[i])
        if t == END:
            break
        if t == MOVE:
            if open_contour:
                pen.closePath()
            end = tuple(pos[i]) if pos is not None else (cur[0] + args[i, 4], cur[1] + args[i, 5])
            pen.moveTo(end)
            open_contour = True
            cur = end
            continue
        if not open_contour:
            pen.moveTo(cur)
            open_contour = True
        end = tuple(pos[i]) if pos is not None else (cur[0] + args[i, 4], cur[1] + args[i, 5])
        if t == LINE:
            pen.lineTo(end)
        else:
            pen.curveTo((cur[0] + args[i, 0], cur[1] + args[i, 1]),
                        (cur[0] + args[i, 2], cur[1] + args[i, 3]), end)
        cur = end
    if open_contour:
        pen.closePath()


def decode(tensor: GlyphTensor):
    """Command tensor → outline (not re-canonicalised)."""
    pen = OutlinePen()
    draw(tensor, pen)
    return pen.outline()


def draw_outline(outline, pen) -> None:
    for start, segments in outline:
        pen.moveTo(start)
        for kind, c1, c2, p in segments:
            if kind == LINE:
                pen.lineTo(p)
            else:
                pen.curveTo(c1, c2, p)
        pen.closePath()


# ------------------------------------------------------------------------------- SVG


def _num(v: float) -> str:
    s = f"{v:.6f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


class SVGPathPen(BasePen):
    """Writes an SVG path ``d`` with absolute M, L, C and Z only (the output contract
    allows no H/V shorthands)."""

    def __init__(self, glyphSet=None):
        super().__init__(glyphSet)
        self.parts: list[str] = []

    def _moveTo(self, pt):
        self.parts.append(f"M{_num(pt[0])} {_num(pt[1])}")

    def _lineTo(self, pt):
        self.parts.append(f"L{_num(pt[0])} {_num(pt[1])}")

    def _curveToOne(self, p1, p2, p3):
        self.parts.append("C" + " ".join(_num(v) for v in (*p1, *p2, *p3)))

    def _qCurveToOne(self, p1, p2):
        self._curveToOne(*elevate(self._getCurrentPoint(), p1, p2))

    def _closePath(self):
        self.parts.append("Z")

    def _endPath(self):
        self.parts.append("Z")

    def d(self) -> str:
        return " ".join(self.parts)


def path_data(glyph) -> str:
    """SVG ``d`` for a GlyphTensor or an Outline."""
    pen = SVGPathPen()
    if isinstance(glyph, GlyphTensor):
        draw(glyph, pen)
    else:
        draw_outline(glyph, pen)
    return pen.d()


def svg_document(d: str, size: int = 256) -> str:
    """One glyph as an SVG file of the output contract."""
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 1 1" width="{size}" height="{size}">'
        f'<path d="{d}" fill="black" fill-rule="nonzero"/></svg>\n'
    )


def tensor_from_svg_path(d: str, max_commands: int = DEFAULT_MAX_COMMANDS) -> GlyphTensor:
    """Inverse of ``path_data`` for paths on the canvas (no re-canonicalisation)."""
    pen = OutlinePen()
    parse_path(d, pen)
    return encode(pen.outline(), max_commands)


# ----------------------------------------------------------------------------- images

CAIRO_SIDE = 32767  # the longest side of a cairo image surface
_COVERAGE = np.arange(256).astype(np.float32) / 255.0  # an A8 pixel's byte → its ink


def render(paths: Sequence[str], size: int = 64, columns: int = 16) -> np.ndarray:
    """Render SVG path data strings (canvas units) with cairosvg; returns float32 coverage
    (n, size, size), ink = 1 − gray/255 on white. Glyphs are laid out on one sheet (each in
    its own clipping viewport at integer pixel offsets, so every cell equals a single
    render) to pay cairosvg's per-call cost once."""
    n = len(paths)
    if n == 0:
        return np.zeros((0, size, size), np.float32)
    most = columns * max(1, CAIRO_SIDE // size)  # a sheet's glyphs (``render_outlines``)
    if n > most:
        return np.concatenate([render(paths[i:i + most], size, columns) for i in range(0, n, most)])
    cols = min(columns, n)
    rows = math.ceil(n / cols)
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{cols * size}" height="{rows * size}">']
    for i, d in enumerate(paths):
        r, c = divmod(i, cols)
        parts.append(
            f'<svg x="{c * size}" y="{r * size}" width="{size}" height="{size}" viewBox="0 0 1 1">'
            f'<path d="{d}" fill="black" fill-rule="nonzero"/></svg>'
        )
    parts.append("</svg>")
    png = cairosvg.svg2png(bytestring="".join(parts).encode(), background_color="white")
    sheet = np.asarray(Image.open(io.BytesIO(png)).convert("L"), dtype=np.float32)
    ink = 1.0 - sheet / 255.0
    out = np.empty((n, size, size), np.float32)
    for i in range(n):
        r, c = divmod(i, cols)
        out[i] = ink[r * size:(r + 1) * size, c * size:(c + 1) * size]
    return out


def render_outlines(outlines: Sequence, size: int = 64, columns: int = 16) -> np.ndarray:
    """``render`` for outlines (or GlyphTensors) drawn straight into cairo through fontTools'
    CairoPen: the same coverage as cairosvg's (within 1e-7) at a seventh of the time, as
    no SVG text is written and parsed (1,200 glyphs at 64²: 2.9 s → 0.43 s)."""
    n = len(outlines)
    if n == 0:
        return np.zeros((0, size, size), np.float32)
    most = columns * max(1, CAIRO_SIDE // size)  # glyphs one sheet holds: cairo's surfaces end at 32,767 px a side
    if n > most:
        return np.concatenate([render_outlines(outlines[i:i + most], size, columns) for i in range(0, n, most)])
    cols = min(columns, n)
    rows = math.ceil(n / cols)
    surface = cairocffi.ImageSurface(cairocffi.FORMAT_A8, cols * size, rows * size)
    ctx = cairocffi.Context(surface)
    ctx.set_fill_rule(cairocffi.FILL_RULE_WINDING)
    for i, glyph in enumerate(outlines):
        r, c = divmod(i, cols)
        ctx.save()
        ctx.rectangle(c * size, r * size, size, size)
        ctx.clip()
        ctx.translate(c * size, r * size)
        ctx.scale(size, size)
        ctx.new_path()
        pen = CairoPen(None, ctx)
        draw(glyph, pen) if isinstance(glyph, GlyphTensor) else draw_outline(glyph, pen)
        ctx.fill()
        ctx.restore()
    surface.flush()
    sheet = np.frombuffer(surface.get_data(), np.uint8).reshape(rows * size, surface.get_stride())
    # cell by cell through a table of the 256 coverages (the whole sheet converted at once,
    # 1,600 glyphs at 256², streamed 0.9 GB through memory: 2.2 s; this 0.25 s, the same floats)
    out = np.empty((n, size, size), np.float32)
    for i in range(n):
        r, c = divmod(i, cols)
        np.take(_COVERAGE, sheet[r * size:(r + 1) * size, c * size:(c + 1) * size], out=out[i])
    return out


def render_glyphs(glyphs: Iterable, size: int = 64) -> np.ndarray:
    """GlyphTensors or Outlines → coverage images (n, size, size)."""
    return render_outlines(list(glyphs), size)
