"""Transforms and shapes: where SVG geometry becomes outlines.

- ``parse_transform(text, name) -> fontTools Transform``: an SVG transform list (applied
  right to left, as in SVG);
- ``parse_viewbox(el, name)`` and ``viewbox_transform(vb, width, height, par)``: the viewBox
  and SVG's preserveAspectRatio mapping of it onto a viewport;
- ``draw_ellipse``/``draw_rect``: basic shapes drawn as lines and cubics into a pen (quarter
  circles with the usual cubic constant 0.5523);
- ``outline_bounds(outline)``: exact bounds (curve extrema, not control points);
  ``transform_outline(outline, transform)``.

Malformed transforms and viewBoxes are ``bad-svg`` GlyphErrors.
"""
from __future__ import annotations

import math
import re

from fontTools.misc.transform import Identity, Transform
from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.transformPen import TransformPen

from model.outline.glyph import GlyphError, OutlinePen, draw_outline
from model.outline.svg.units import parse_numbers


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
        args = parse_numbers(m.group(2), f"transform {m.group(1)}()", name)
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


def parse_viewbox(el, name: str) -> tuple[float, float, float, float] | None:
    raw = el.get("viewBox")
    if raw is None or not raw.strip():
        return None
    vb = parse_numbers(raw, "viewBox", name)
    if len(vb) != 4:
        raise GlyphError("bad-svg", f"{name}: the viewBox needs 4 numbers, not {raw!r}")
    if vb[2] <= 0 or vb[3] <= 0:
        raise GlyphError("bad-svg", f"{name}: the viewBox {raw!r} has no area")
    return tuple(vb)


def viewbox_transform(vb, width: float, height: float, par: str | None) -> Transform:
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


_KAPPA = 0.5522847498307936  # cubic control distance for a quarter circle of radius 1


def draw_ellipse(pen, cx, cy, rx, ry):
    k = _KAPPA
    pen.moveTo((cx + rx, cy))
    pen.curveTo((cx + rx, cy + k * ry), (cx + k * rx, cy + ry), (cx, cy + ry))
    pen.curveTo((cx - k * rx, cy + ry), (cx - rx, cy + k * ry), (cx - rx, cy))
    pen.curveTo((cx - rx, cy - k * ry), (cx - k * rx, cy - ry), (cx, cy - ry))
    pen.curveTo((cx + k * rx, cy - ry), (cx + rx, cy - k * ry), (cx + rx, cy))
    pen.closePath()


def draw_rect(pen, x, y, w, h, rx, ry):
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


def transform_outline(outline, transform):
    pen = OutlinePen()
    draw_outline(outline, TransformPen(pen, transform))
    return pen.outline()
