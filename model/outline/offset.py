"""A glyph made bolder or lighter by moving its outline along its normals, point for point.

``offset(outline, d)`` moves every on-curve point ``d`` canvas units out of the ink (``d`` < 0:
into it) along the bisector of its two tangents — at a corner by d / cos(half the turn), the
miter, at most ``MITER`` × d — and each handle with its on-curve point, so that the contour
keeps its points, its smooth joins and its command count (what a designer's weight tool does,
and what refinement and the letter check expect of a borrowed glyph). Outer contours grow,
counters shrink: the ink lies on one side of every contour's direction of travel (the
canonical outlines of ``model.outline.glyph``: counters run the other way round).

``weight_offset(given, own)`` is the offset that gives a font's glyphs the weight of another's:
over pairs of the same letters, how far the own letter's outline must move for its ink area,
once scaled onto the given letter's box, to match the given one's (area ≈ perimeter × offset
for strokes, solved by a few Newton steps); ``to_area(outline, ratio)`` the glyph whose ink area is
``ratio`` times its own, by the same steps.
"""
from __future__ import annotations

import numpy as np
from fontTools.pens.areaPen import AreaPen
from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.perimeterPen import PerimeterPen
from fontTools.pens.transformPen import TransformPen

from model.outline.glyph import CURVE, OutlinePen, canonicalize, draw_outline, signed_area

MITER = 2.0  # a corner's point moves at most this many times the offset
EPS = 1e-9


def _unit(v) -> np.ndarray:
    n = float(np.hypot(*v))
    return np.asarray(v, float) / n if n > EPS else np.zeros(2)


def _offset_contour(contour, d: float, sign: float):
    start, segs = contour
    n = len(segs)
    on = [np.asarray(seg[3], float) for seg in segs]  # on[k]: the end of segment k (on[-1] = start)
    moves = []
    for k in range(n):
        p = on[k]
        seg_in, seg_out = segs[k], segs[(k + 1) % n]
        before = np.asarray(seg_in[2], float) if seg_in[0] == CURVE else on[k - 1]
        after = np.asarray(seg_out[1], float) if seg_out[0] == CURVE else on[(k + 1) % n]
        t_in, t_out = _unit(p - before), _unit(after - p)
        if not t_in.any():
            t_in = t_out
        if not t_out.any():
            t_out = t_in
        # the normal to the right of the direction of travel; the sign follows the orientation
        n_in, n_out = np.array([-t_in[1], t_in[0]]), np.array([-t_out[1], t_out[0]])
        bis = _unit(n_in + n_out)
        if not bis.any():
            bis = n_in
        cos_half = float(np.clip(np.dot(bis, n_in), 1.0 / MITER, 1.0))
        moves.append(bis * d / cos_half)
    moves = [m * sign for m in moves]
    out = []
    for k, (kind, c1, c2, end) in enumerate(segs):
        m_start, m_end = moves[k - 1], moves[k]
        e = tuple(np.asarray(end, float) + m_end)
        if kind == CURVE:
            out.append((kind, tuple(np.asarray(c1, float) + m_start), tuple(np.asarray(c2, float) + m_end), e))
        else:
            out.append((kind, None, None, e))
    return (out[-1][3], out)


def offset(outline, d: float):
    """The outline with every contour moved ``d`` canvas units out of the ink (the module text)."""
    if not outline or abs(d) < EPS:
        return outline
    contours = [c for c in outline if c[1]]
    if not contours:
        return outline
    # the ink lies on the same side of every contour's direction of travel (counters run the
    # other way round): the largest contour, an outer one, says which side that is
    sign = -1.0 if signed_area(max(contours, key=lambda c: abs(signed_area(c)))) > 0 else 1.0
    return canonicalize([_offset_contour(c, d, sign) for c in contours])


def _measures(outline) -> tuple:
    a, p, b = AreaPen(), PerimeterPen(), BoundsPen(None)
    draw_outline(outline, a)
    draw_outline(outline, p)
    draw_outline(outline, b)
    return abs(a.value), p.value, b.bounds


def stroke_width(outline) -> float:
    """A glyph's mean stroke width in canvas units: twice its ink area over its outline's length
    (exact for a long even stroke; 0 for an empty glyph)."""
    if not outline:
        return 0.0
    area, perimeter, _ = _measures(outline)
    return 2.0 * area / perimeter if perimeter > EPS else 0.0


def _onto(outline, box):
    """``outline`` scaled and moved onto bounding box ``box``."""
    _, _, b = _measures(outline)
    if b is None or box is None:
        return outline
    sx = (box[2] - box[0]) / max(b[2] - b[0], EPS)
    sy = (box[3] - box[1]) / max(b[3] - b[1], EPS)
    pen = OutlinePen()
    draw_outline(outline, TransformPen(pen, (sx, 0, 0, sy, box[0] - sx * b[0], box[1] - sy * b[1])))
    return canonicalize(pen.outline())


def _solve(moved, area: float, rounds: int) -> float:
    """The offset d after which ``moved(d)`` has ink area ``area``: Newton's steps on
    area ≈ perimeter × offset."""
    d = 0.0
    for _ in range(rounds):
        got, perim, _ = _measures(moved(d))
        if perim <= EPS:
            break
        d += (area - got) / perim
    return d


def to_area(outline, ratio: float, rounds: int = 3):
    """``outline`` offset so that its ink area is ``ratio`` times what it was."""
    if not outline:
        return outline
    area, _, _ = _measures(outline)
    return offset(outline, _solve(lambda d: offset(outline, d), area * ratio, rounds))


def weight_offset(given: dict, own: dict, rounds: int = 4) -> float:
    """The offset (canvas units) that gives ``own``'s glyphs the weight of ``given``'s, from the
    letters both have (the module text): per letter the offset after which the own letter, moved
    onto the given one's box as the pool aligns borrowed glyphs, has the given one's ink area —
    Newton's steps on area ≈ perimeter × offset; the median over the letters, 0 where they
    share none."""
    ds = []
    for c, g in given.items():
        o = own.get(c)
        if not g or not o:
            continue
        area_g, _, box = _measures(g)
        ds.append(_solve(lambda d: _onto(offset(o, d), box), area_g, rounds))
    return float(np.median(ds)) if ds else 0.0
