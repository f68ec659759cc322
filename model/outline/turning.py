"""How much a glyph's outline turns: the total absolute turning of every contour, flattened
(``model.outline.kerning.ProfilePen``'s edges) and resampled every ``STEP`` of the canvas along
its length, the |angle change| summed. Lumpy outlines turn more than the design they trace; an
outline that lost its serifs turns less. It is the turning of the ink's outline: overlapping
contours are united first (skia-pathops), so a design drawn as overlapping strokes (Sora's l is a
stem over a bar: 4π as drawn, 3π as seen) turns as much as the same shape drawn as one contour —
and as much as the overlap-free outlines this project writes. ``model.report.outline_quality.turning_error`` compares
two designs by it, and the selection (``model.synthesis.letter_check``) compares a candidate
with the nearest training fonts' same letter.
"""
from __future__ import annotations

import numpy as np
import pathops

from model.outline.glyph import CURVE, OutlinePen, draw_outline, signed_area
from model.outline.kerning import CURVE_STEPS

STEP = 0.004  # canvas units between resampled points (about 1 px at 256²)
# an ink part or hole smaller than this (canvas units², 20 px at 256² as the topology's specks)
# is a speck: a sliver that two crossing strokes of a refined outline cut off, invisible in text
SPECK_AREA = 20 / 256 ** 2


_T = np.linspace(0, 1, CURVE_STEPS + 1)[1:, None]
_BERNSTEIN = np.hstack([(1 - _T) ** 3, 3 * (1 - _T) ** 2 * _T, 3 * (1 - _T) * _T ** 2, _T ** 3])  # (steps, 4)


def _contours(outline) -> list:
    """The outline's contours as closed polylines (arrays of points), each curve flattened
    into ``CURVE_STEPS`` lines as ``model.outline.kerning.ProfilePen`` does (the same points,
    computed for a whole curve at once)."""
    polys = []
    for start, segments in outline or []:
        pts, cur = [np.asarray([start], float)], start
        for kind, c1, c2, p in segments:
            pts.append(_BERNSTEIN @ np.asarray([cur, c1, c2, p], float) if kind == CURVE else np.asarray([p], float))
            cur = p
        poly = np.concatenate(pts)
        if np.any(poly[-1] != poly[0]):
            poly = np.vstack([poly, poly[:1]])
        polys.append(poly)
    return polys


def ink(outline, speck: float = 0.0) -> list:
    """The outline with overlapping contours united (nonzero fill kept), less the contours
    (parts or holes) of under ``speck`` canvas units² (none by default); as it is where
    skia-pathops cannot simplify it."""
    path = pathops.Path()
    try:
        draw_outline(outline or [], path.getPen())
        # keep_starting_points=True loses a point of a contour it reverses (skia-pathops 0.9.2:
        # a square hole drawn the wrong way round comes back a triangle)
        path.simplify(fix_winding=True, keep_starting_points=False)
        pen = OutlinePen()
        path.draw(pen)
    except (pathops.PathOpsError, ValueError, TypeError):
        return outline
    return despeck(pen.outline(), speck)


def despeck(outline, speck: float = SPECK_AREA) -> list:
    """The contours of an overlap-free outline whose area is at least ``speck`` (the parts
    and holes one sees; a hole dropped is filled)."""
    return [c for c in outline if abs(signed_area(c)) >= speck] if speck > 0 else outline


def turning(outline, speck: float = 0.0) -> float:
    """Total absolute turning (radians) of every contour of the ink's outline (``ink``: specks
    under ``speck`` left out), resampled every ``STEP``."""
    total = 0.0
    for poly in _contours(ink(outline, speck)):
        seg = np.linalg.norm(np.diff(poly, axis=0), axis=1)
        length = seg.sum()
        if length < 3 * STEP:
            continue
        at = np.concatenate([[0], np.cumsum(seg)])
        s = np.arange(0, length, STEP)
        pts = np.stack([np.interp(s, at, poly[:, 0]), np.interp(s, at, poly[:, 1])], 1)
        pts = np.vstack([pts, pts[:2]])  # closed: wrap around
        d = np.diff(pts, axis=0)
        ang = np.arctan2(d[:, 1], d[:, 0])
        total += float(np.abs(np.angle(np.exp(1j * np.diff(ang)))).sum())
    return total
