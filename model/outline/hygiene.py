"""Outlines as font tools expect them (``clean``): overlaps removed by skia-pathops, an
on-curve point at every horizontal and vertical extremum of every curve (``ExtremaPen``),
no segment shorter than ``TINY`` (a trace's wiggles, which rounding turns into spikes), no
degenerate (sliver or single-point) contours, and outer contours clockwise in y-up
font units (TrueType's order, which the font writers reverse for CFF and UFO).

``ExtremaPen`` is a filter pen: quadratics become cubics; each cubic whose x or y derivative vanishes strictly
inside it (t in ``(EPS_T, 1 − EPS_T)``) is split there with fontTools' ``splitCubicAtT``,
so FontForge's "missing extrema" check and designers' habits are met without changing the
curve's shape (a split reproduces the same curve exactly).
"""
from __future__ import annotations

import pathops
from fontTools.misc.bezierTools import solveQuadratic, splitCubicAtT
from fontTools.pens.areaPen import AreaPen
from fontTools.pens.basePen import decomposeQuadraticSegment
from fontTools.pens.filterPen import FilterPen
from fontTools.pens.recordingPen import RecordingPen
from fontTools.pens.reverseContourPen import ReverseContourPen
from fontTools.pens.roundingPen import RoundingPen

EPS_T = 1e-3  # extrema this near a segment's end are the end point itself
TINY = 3.5  # font units: a segment ending this near where it starts is noise of the trace
MIN_AREA = 200.0  # square font units (0.0002 em²): a contour smaller than this is a sliver, not ink


def extrema_ts(p0, p1, p2, p3) -> list:
    """The parameters in (EPS_T, 1 − EPS_T) where a cubic's x or y derivative is zero."""
    ts = []
    for i in (0, 1):
        a = -p0[i] + 3 * p1[i] - 3 * p2[i] + p3[i]
        b = 2 * (p0[i] - 2 * p1[i] + p2[i])
        c = p1[i] - p0[i]
        ts += [t for t in solveQuadratic(3 * a, 3 * b, 3 * c) if EPS_T < t < 1 - EPS_T]
    return sorted(set(round(t, 9) for t in ts))


class ExtremaPen(FilterPen):
    """Passes an outline on with every cubic split at its interior extrema."""

    def __init__(self, out_pen):
        super().__init__(out_pen)
        self._last = None

    def moveTo(self, pt):
        self._last = pt
        self._outPen.moveTo(pt)

    def lineTo(self, pt):
        self._last = pt
        self._outPen.lineTo(pt)

    def curveTo(self, *points):
        if len(points) != 3:  # a poly-cubic: split it into its cubics as BasePen would
            raise ValueError("ExtremaPen takes one cubic per curveTo")
        ts = extrema_ts(self._last, *points)
        if not ts:
            self._outPen.curveTo(*points)
        else:
            for seg in splitCubicAtT(self._last, *points, *ts):
                self._outPen.curveTo(*seg[1:])
        self._last = points[-1]

    def qCurveTo(self, *points):
        """Quadratics (skia-pathops writes some) become the cubics they are, then split."""
        if points[-1] is None or self._last is None:
            self._last = points[-1]
            self._outPen.qCurveTo(*points)
            return
        for q, end in decomposeQuadraticSegment(points):
            p0 = self._last
            c1 = (p0[0] + 2 / 3 * (q[0] - p0[0]), p0[1] + 2 / 3 * (q[1] - p0[1]))
            c2 = (end[0] + 2 / 3 * (q[0] - end[0]), end[1] + 2 / 3 * (q[1] - end[1]))
            self.curveTo(c1, c2, end)

    def closePath(self):
        self._outPen.closePath()

    def endPath(self):
        self._outPen.endPath()


def _contours(rec: RecordingPen) -> list:
    out, cur = [], []
    for op, args in rec.value:
        cur.append((op, args))
        if op in ("closePath", "endPath"):
            out.append(cur)
            cur = []
    if cur:
        out.append(cur)
    return out


def _drop_tiny(contour) -> list:
    """A contour without its segments that end within ``TINY`` of where they start (a traced
    outline's wiggles collapse into spikes and self-touching points once rounded)."""
    if not contour or contour[0][0] != "moveTo":
        return contour
    start = cur = contour[0][1][0]
    out = [contour[0]]
    for op, args in contour[1:]:
        if op in ("closePath", "endPath"):
            out.append((op, args))
            continue
        end = args[-1]
        if abs(end[0] - cur[0]) < TINY and abs(end[1] - cur[1]) < TINY:
            continue
        out.append((op, args))
        cur = end
    # the last kept segment should not stop just short of the start (closePath draws the rest)
    while len(out) > 2 and out[-2][0] == "lineTo" and abs(out[-2][1][-1][0] - start[0]) < TINY \
            and abs(out[-2][1][-1][1] - start[1]) < TINY:
        del out[-2]
    return out


def tidy(rec: RecordingPen) -> RecordingPen:
    """A rounded outline without what rounding left degenerate: segments that end where they
    start with their handles there too (zero length), a closing line onto the start point,
    and contours that collapsed to less than a triangle."""
    out = RecordingPen()
    for contour in _contours(rec):
        if not contour or contour[0][0] != "moveTo":
            continue
        start = cur = contour[0][1][0]
        kept = [contour[0]]
        for op, args in contour[1:]:
            if op in ("closePath", "endPath"):
                if len(kept) > 1 and kept[-1][0] == "lineTo" and kept[-1][1][-1] == start:
                    kept.pop()
                kept.append((op, args))
            elif all(pt == cur for pt in args):
                continue
            else:
                kept.append((op, args))
                cur = args[-1]
        if len(kept) >= 4 or (len(kept) == 3 and kept[1][0] != "lineTo"):
            for op, args in kept:
                getattr(out, op)(*args)
    return out


def _area(contour) -> float:
    pen = AreaPen()
    for op, args in contour:
        getattr(pen, op)(*args)
    return pen.value


def clean(rec: RecordingPen) -> RecordingPen:
    """The outline recorded in ``rec`` (font units, y up) cleaned as the module docstring
    says. A glyph skia-pathops cannot simplify is kept as it is, but for the extrema."""
    path = pathops.Path()
    try:
        rec.replay(path.getPen())
        path.simplify(fix_winding=True, keep_starting_points=True)
        simple = RecordingPen()
        path.draw(simple)
    except (pathops.PathOpsError, ValueError, TypeError):
        simple = rec
    out = RecordingPen()
    pen = ExtremaPen(out)
    contours = [c for c in map(_drop_tiny, _contours(simple)) if len(c) > 3 and abs(_area(c)) > 0]
    # slivers go, but never all the ink: a glyph of nothing but thin strokes keeps them
    kept = [c for c in contours if abs(_area(c)) >= MIN_AREA] or contours
    if not kept:
        return out
    # skia's outer contours run counter-clockwise (y up): the largest contour decides the order
    flip = _area(max(kept, key=lambda c: abs(_area(c)))) > 0
    target = ReverseContourPen(pen) if flip else pen
    for contour in kept:
        for op, args in contour:
            getattr(target, op)(*args)
    return out


def _crosses(rec: RecordingPen) -> bool:
    """Whether skia-pathops finds anything to resolve in an outline (a crossing or a loop)."""
    a, b = pathops.Path(), pathops.Path()
    try:
        rec.replay(a.getPen())
        rec.replay(b.getPen())
        b.simplify(fix_winding=False, keep_starting_points=True)
    except (pathops.PathOpsError, ValueError, TypeError):
        return False
    return a != b


def clean_rounded(rec: RecordingPen, round_func, passes: int = 3) -> RecordingPen:
    """``clean`` then rounded to integers by ``round_func`` and ``tidy``'d; where rounding made
    a crossing (micro-loops of a trace's wiggles), cleaned and rounded again, up to ``passes``."""
    out = rec
    for _ in range(passes):
        rounded = RecordingPen()
        clean(out).replay(RoundingPen(rounded, roundFunc=round_func))
        out = tidy(rounded)
        if not _crosses(out):
            break
    if not out.value and rec.value:  # ink too thin to survive: rounded as it is rather than lost
        plain = RecordingPen()
        rec.replay(RoundingPen(plain, roundFunc=round_func))
        return plain
    return out
