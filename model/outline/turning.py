"""How much a glyph's outline turns: the total absolute turning of every contour, flattened
(``model.outline.kerning.ProfilePen``'s edges) and resampled every ``STEP`` of the canvas along
its length, the |angle change| summed. Lumpy outlines turn more than the design they trace; an
outline that lost its serifs turns less. ``model.report.outline_quality.turning_error`` compares
two designs by it, and the selection (``model.synthesis.letter_check``) compares a candidate
with the nearest training fonts' same letter.
"""
from __future__ import annotations

import numpy as np

from model.outline.glyph import draw_outline
from model.outline.kerning import ProfilePen

STEP = 0.004  # canvas units between resampled points (about 1 px at 256²)


def _contours(outline) -> list:
    """The outline's contours as polylines (arrays of points), curves flattened."""
    pen = ProfilePen()
    draw_outline(outline or [], pen)
    polys, cur = [], []
    for x0, y0, x1, y1 in pen.edges:
        if cur and (abs(cur[-1][0] - x0) > 1e-9 or abs(cur[-1][1] - y0) > 1e-9):
            polys.append(np.asarray(cur))
            cur = []
        if not cur:
            cur.append((x0, y0))
        cur.append((x1, y1))
    if cur:
        polys.append(np.asarray(cur))
    return polys


def turning(outline) -> float:
    """Total absolute turning (radians) of every contour, resampled every ``STEP``."""
    total = 0.0
    for poly in _contours(outline):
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
