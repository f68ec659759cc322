"""Two glyphs made point-compatible, and the outline between them, as a variable font's masters.

Two outlines are *compatible* when they have the same contours, each with the same number of
segments, point for point: then every point can move on a straight line from one to the other
and the outline at λ is ``(1 − λ) · a + λ · b``, continuous in λ, ``a`` at 0 and ``b`` at 1.
Designs rarely come compatible, so ``match`` makes them so where it can:

- the contours are paired by position and size (``scipy``'s assignment on the distance between
  their centres plus the difference of their log areas); a pairing of an outer contour with a
  hole, a different number of contours, or contours too far apart (``max_shift`` canvas units)
  → not compatible;
- each pair's start points are matched: the rotation of the second contour's segments that puts
  its points closest to the first's at the same fraction of the length round the contour;
- each contour gets the other's points it lacks: both contours' points are placed by their
  fraction of the length; a point of one with no point of the other within ``pair_tol`` of its
  fraction is inserted into the other where that one passes closest to it, between the
  neighbouring points the other has (a segment split by de Casteljau, so that the contour's
  shape does not change; a serif's points then grow out of the plain stem's corner);
- the pair is checked half way: its area keeps its sign and at least ``min_area`` of the
  smaller end's (a contour that twists through itself on the way fails).

A line stays a line where both ends are lines; otherwise it moves as a cubic whose handles lie
at the thirds of the line. Outlines are those of ``model.outline.glyph`` (canvas units).
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import linear_sum_assignment

from model.outline.glyph import CURVE, LINE, canonicalize, signed_area


def _segments(contour) -> list:
    """A contour as [(kind, p0, c1, c2, p3)] with numpy points; lines get handles at thirds."""
    start, segs = contour
    out, p0 = [], np.asarray(start, float)
    for kind, c1, c2, end in segs:
        p3 = np.asarray(end, float)
        if kind == LINE:
            a, b = p0 + (p3 - p0) / 3, p0 + 2 * (p3 - p0) / 3
        else:
            a, b = np.asarray(c1, float), np.asarray(c2, float)
        out.append((kind, p0, a, b, p3))
        p0 = p3
    return out


def _lengths(segs) -> np.ndarray:
    """Each segment's length, the mean of its chord and its control polygon."""
    out = []
    for _, p0, a, b, p3 in segs:
        chord = np.hypot(*(p3 - p0))
        net = np.hypot(*(a - p0)) + np.hypot(*(b - a)) + np.hypot(*(p3 - b))
        out.append((chord + net) / 2)
    return np.maximum(np.asarray(out), 1e-9)


def _starts(segs) -> np.ndarray:
    """The fraction of the contour's length at which each segment starts."""
    n = _lengths(segs)
    return np.concatenate([[0.0], np.cumsum(n)[:-1]]) / n.sum()


def _split(seg, t: float) -> tuple:
    """One segment cut at parameter ``t`` into two of the same kind, the same curve."""
    kind, p0, a, b, p3 = seg
    ab, bc, cd = p0 + (a - p0) * t, a + (b - a) * t, b + (p3 - b) * t
    abc, bcd = ab + (bc - ab) * t, bc + (cd - bc) * t
    m = abc + (bcd - abc) * t
    return (kind, p0, ab, abc, m), (kind, m, bcd, cd, p3)


def _insert(segs, fractions) -> list:
    """The contour with a point inserted at each fraction of its length (segments split)."""
    starts = np.append(_starts(segs), 1.0)
    cuts = {}
    for u in fractions:
        k = int(np.clip(np.searchsorted(starts, u, side="right") - 1, 0, len(segs) - 1))
        cuts.setdefault(k, []).append((u - starts[k]) / max(starts[k + 1] - starts[k], 1e-12))
    out = []
    for k, seg in enumerate(segs):
        done = 0.0
        for t in sorted(cuts.get(k, [])):
            if not 1e-6 < t < 1 - 1e-6:
                continue
            head, seg = _split(seg, (t - done) / (1 - done))
            out.append(head)
            done = t
        out.append(seg)
    return out


def _samples(segs, n: int) -> np.ndarray:
    """``n`` points at equal fractions of the contour's length (by segment parameter)."""
    starts = np.append(_starts(segs), 1.0)
    u = np.arange(n) / n
    k = np.clip(np.searchsorted(starts, u, side="right") - 1, 0, len(segs) - 1)
    t = ((u - starts[k]) / np.maximum(starts[k + 1] - starts[k], 1e-12))[:, None]
    p = np.array([[s[1], s[2], s[3], s[4]] for s in segs])[k]  # (n, 4, 2)
    mt = 1 - t
    return mt ** 3 * p[:, 0] + 3 * mt * mt * t * p[:, 1] + 3 * mt * t * t * p[:, 2] + t ** 3 * p[:, 3]


def _rotation(sa, sb, n: int = 128) -> int:
    """The segment of ``sb`` to start from so that its points lie closest to ``sa``'s at the
    same fractions of the length."""
    pa = _samples(sa, n)
    pb = _samples(sb, n)
    shifts = np.rint(_starts(sb) * n).astype(int) % n
    cost = [float(((pa - np.roll(pb, -s, axis=0)) ** 2).sum()) for s in shifts]
    return int(np.argmin(cost))


def _nearest_fraction(segs, point, lo: float, hi: float, n: int = 256) -> float:
    """The fraction in (``lo``, ``hi``) of the contour's length at which it passes closest to
    ``point`` (sampled at ``n`` fractions), or the middle of the range where no sample lies in it."""
    u = np.arange(n) / n
    inside = (u > lo) & (u < hi)
    if not inside.any():
        return (lo + hi) / 2
    d = np.hypot(*(_samples(segs, n)[inside] - point).T)
    return float(u[inside][int(np.argmin(d))])


def _pair(sa, sb, tol: float) -> tuple:
    """Both contours with the points they lack inserted, point for point in order: a point of
    one with no partner goes into the other where that one passes closest to it, between the
    neighbouring points it does have (a serif's points grow out of the plain stem's corner, not
    out of the middle of its edges)."""
    fa, fb = _starts(sa), _starts(sb)
    add_a, add_b = [], []
    i = j = 0
    gap = tol / 4
    while i < len(fa) or j < len(fb):
        if i < len(fa) and j < len(fb) and abs(fa[i] - fb[j]) < tol:
            i, j = i + 1, j + 1
        elif j >= len(fb) or (i < len(fa) and fa[i] < fb[j]):
            lo = max(fb[j - 1] if j else 0.0, add_b[-1] if add_b else 0.0) + gap
            hi = (fb[j] if j < len(fb) else 1.0) - gap
            add_b.append(_nearest_fraction(sb, sa[i][1], lo, hi))
            i += 1
        else:
            lo = max(fa[i - 1] if i else 0.0, add_a[-1] if add_a else 0.0) + gap
            hi = (fa[i] if i < len(fa) else 1.0) - gap
            add_a.append(_nearest_fraction(sa, sb[j][1], lo, hi))
            j += 1
    return _insert(sa, add_a), _insert(sb, add_b)


def _area(segs) -> float:
    return signed_area(_contour(segs))


def _contour(segs, kinds=None):
    """[(kind, p0, c1, c2, p3)] → a ``model.outline.glyph`` contour."""
    out = []
    for k, (kind, _, a, b, p3) in enumerate(segs):
        kind = kinds[k] if kinds is not None else kind
        end = (float(p3[0]), float(p3[1]))
        out.append((LINE, None, None, end) if kind == LINE else
                   (CURVE, (float(a[0]), float(a[1])), (float(b[0]), float(b[1])), end))
    return (out[-1][3], out)


def _centre(segs) -> np.ndarray:
    return np.mean([s[1] for s in segs], axis=0)


class Match:
    """Two outlines made compatible: ``at(t)`` is the outline at λ = t."""

    def __init__(self, pairs: list):
        self.pairs = pairs  # [(segments of a, segments of b)], point for point

    def at(self, t: float):
        contours = []
        for sa, sb in self.pairs:
            segs, kinds = [], []
            for x, y in zip(sa, sb):
                pts = [(1 - t) * p + t * q for p, q in zip(x[1:], y[1:])]
                segs.append((CURVE, *pts))
                kinds.append(LINE if x[0] == LINE and y[0] == LINE else CURVE)
            contours.append(_contour(segs, kinds))
        return canonicalize(contours)


def match(a, b, max_shift: float = 0.25, pair_tol: float = 0.02, min_area: float = 0.3) -> Match | None:
    """Outlines ``a`` and ``b`` made compatible (the module docstring), or None where they
    cannot be."""
    ca = [_segments(c) for c in a if c[1]]
    cb = [_segments(c) for c in b if c[1]]
    if not ca or len(ca) != len(cb):
        return None
    area_a, area_b = np.array([_area(s) for s in ca]), np.array([_area(s) for s in cb])
    if (np.abs(area_a) < 1e-9).any() or (np.abs(area_b) < 1e-9).any():
        return None
    centre_a, centre_b = np.array([_centre(s) for s in ca]), np.array([_centre(s) for s in cb])
    dist = np.hypot(*(centre_a[:, None] - centre_b[None]).transpose(2, 0, 1))
    size = np.abs(np.log(np.abs(area_a)[:, None] / np.abs(area_b)[None]))
    wrong = np.sign(area_a)[:, None] != np.sign(area_b)[None]
    cost = dist + 0.1 * size + 1e3 * wrong
    rows, cols = linear_sum_assignment(cost)
    pairs = []
    for i, j in zip(rows, cols):
        if wrong[i, j] or dist[i, j] > max_shift:
            return None
        sa, sb = ca[i], cb[j]
        k = _rotation(sa, sb)
        sa, sb = _pair(sa, sb[k:] + sb[:k], pair_tol)
        if len(sa) != len(sb):  # two points fell on one spot of a segment: no point-for-point pairing
            return None
        mid = _area([(CURVE, *[(p + q) / 2 for p, q in zip(x[1:], y[1:])]) for x, y in zip(sa, sb)])
        if np.sign(mid) != np.sign(area_a[i]) or abs(mid) < min_area * min(abs(area_a[i]), abs(area_b[j])):
            return None
        pairs.append((sa, sb))
    return Match(pairs)
