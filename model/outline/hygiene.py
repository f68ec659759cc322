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

import math

import pathops
from fontTools.misc.bezierTools import solveQuadratic, splitCubicAtT
from fontTools.pens.areaPen import AreaPen
from fontTools.pens.basePen import decomposeQuadraticSegment
from fontTools.pens.filterPen import FilterPen
from fontTools.pens.perimeterPen import PerimeterPen
from fontTools.pens.recordingPen import RecordingPen
from fontTools.pens.reverseContourPen import ReverseContourPen
from fontTools.pens.roundingPen import RoundingPen

EPS_T = 1e-3  # extrema this near a segment's end are the end point itself
TINY = 3.5  # font units: a segment ending this near where it starts is noise of the trace
MIN_AREA = 200.0  # square font units (0.0002 em²): a contour smaller than this is a sliver, not ink
MIN_WIDTH = 6.0  # font units: a contour whose mean width (2 × area / perimeter) is less is a needle
SPIKE_COS = -0.985  # a contour turning by more than ~170° at a point: a spike out and back (a needle)
SPIKE_LEN = 30.0  # font units: a spike's segment this short goes where a curve takes part
# font units: a segment this short that turns straight back by its chord is a spike too, whatever
# its handles say (rounding bends a 3-unit curve's handles: a zigzag of 3-4 units at 153° by its
# tangents, 172° by its chords, which FontForge reads as self-intersecting and skia does not)
SPIKE_CHORD = 8.0
SPUR_AREA = 2000.0  # square font units: a contour this small that meets another at a point is a spur
NUDGE = 2.0  # font units a larger contour's meeting point moves into it
TOUCH = 0.75  # font units: an on-curve point this near a line of its own contour touches it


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


def _unit(v):
    n = math.hypot(*v)
    return (v[0] / n, v[1] / n) if n > 1e-9 else None


def _tangents(p0, item) -> tuple:
    """(start, end) unit directions of one segment from ``p0`` (None where it has no length)."""
    pts = [p0, *item[1]]
    start = next((u for q in pts[1:] if (u := _unit((q[0] - p0[0], q[1] - p0[1])))), None)
    end = next((u for q in reversed(pts[:-1]) if (u := _unit((pts[-1][0] - q[0], pts[-1][1] - q[1])))), None)
    return start, end


def _shifted(item, first: bool, d) -> tuple:
    """A segment with its first (or last) control point moved by ``d`` (a line: unchanged)."""
    op, args = item
    if op == "lineTo":
        return item
    args = list(args)
    k = 0 if first else len(args) - 2
    if len(args) >= 2:
        args[k] = (args[k][0] + d[0], args[k][1] + d[1])
    return op, tuple(args)


def _cusp(body, i) -> bool:
    """Whether the contour turns straight back at the end of ``body[i]``: by the tangents there,
    or by the chords where one of the two segments is under ``SPIKE_CHORD``."""
    t_in = _tangents(body[i - 1][1][-1], body[i])[1]
    t_out = _tangents(body[i][1][-1], body[i + 1])[0]
    if t_in and t_out and t_in[0] * t_out[0] + t_in[1] * t_out[1] < SPIKE_COS:
        return True
    a, b, c = body[i - 1][1][-1], body[i][1][-1], body[i + 1][1][-1]
    u, v = (b[0] - a[0], b[1] - a[1]), (c[0] - b[0], c[1] - b[1])
    lu, lv = math.hypot(*u), math.hypot(*v)
    return 0 < min(lu, lv) <= SPIKE_CHORD and (u[0] * v[0] + u[1] * v[1]) / (lu * lv) < SPIKE_COS


def _spiky(rec: RecordingPen) -> bool:
    """Whether any contour of ``rec`` still turns straight back somewhere (``_cusp``)."""
    for contour in _contours(rec):
        body = [item for item in contour if item[0] not in ("closePath", "endPath")]
        if any(_cusp(body, i) for i in range(1, len(body) - 1)):
            return True
    return False


def _chord(body, i) -> float:
    a, b = body[i - 1][1][-1], body[i][1][-1]
    return math.hypot(b[0] - a[0], b[1] - a[1])


def _despike(contour) -> list:
    """A contour without its spikes, where it goes out and turns straight back (a trace's
    needle, which FontForge reads as self-intersecting): between two lines the tip goes,
    however long the needle; where a curve takes part, the shorter of the two segments
    (if under ``SPIKE_LEN``) goes and its neighbour reaches over it."""
    body = [item for item in contour if item[0] not in ("closePath", "endPath")]
    tail = contour[len(body):]
    i = 1
    while len(body) > 3 and i < len(body) - 1:
        if not _cusp(body, i):
            i += 1
            continue
        a, b = body[i - 1][1][-1], body[i][1][-1]
        c = body[i + 1][1][-1]
        if body[i][0] == body[i + 1][0] == "lineTo" or _chord(body, i + 1) <= min(_chord(body, i), SPIKE_LEN):
            # the next segment goes; this one ends where that one ended
            end = _shifted(body[i], False, (c[0] - b[0], c[1] - b[1]))
            body[i] = (end[0], (*end[1][:-1], c))
            del body[i + 1]
        elif _chord(body, i) <= SPIKE_LEN:
            # this segment goes; the next starts where it started
            body[i + 1] = _shifted(body[i + 1], True, (a[0] - b[0], a[1] - b[1]))
            del body[i]
        else:
            i += 1
            continue
        i = max(1, i - 1)
    return body + tail


def _unpinch(contour) -> list:
    """A contour that passes twice through one on-curve point (skia-pathops joins a needle to
    the stroke it touches that way) → the loops on either side, as contours of their own."""
    body = [item for item in contour if item[0] not in ("closePath", "endPath")]
    if len(body) < 3 or body[0][0] != "moveTo":
        return [contour]
    seen = {}
    for i, (op, args) in enumerate(body):
        pt = args[-1]
        if pt in seen and not (seen[pt] == 0 and i == len(body) - 1):  # (the last may close on the start)
            j = seen[pt]  # body[j] and body[i] end at the same point: body[j+1 .. i] is a loop
            loop = [("moveTo", (pt,))] + body[j + 1:i + 1] + [("closePath", ())]
            rest = body[:j + 1] + body[i + 1:] + [("closePath", ())]
            return _unpinch(rest) + _unpinch(loop)
        seen[pt] = i
    return [contour]


def _line_touches(body: list) -> tuple | None:
    """(point index, line index) of the first on-curve point of a closed contour's ``body``
    (its moveTo and segments, the closing line explicit) that lies within ``TOUCH`` of the
    inside of a line it does not end or start (FontForge reads that as self-intersecting;
    skia-pathops leaves it: a stroke refined to a sliver, rounded onto its neighbour)."""
    pts = [item[1][-1] for item in body]
    for k in range(1, len(body)):
        if body[k][0] != "lineTo":
            continue
        (ax, ay), (bx, by) = pts[k - 1], pts[k]
        dx, dy = bx - ax, by - ay
        length2 = dx * dx + dy * dy
        if length2 < 4 * TOUCH * TOUCH:
            continue
        for i, (px, py) in enumerate(pts):
            if i in (k - 1, k) or (i == 0 and k == len(body) - 1) or (k == 1 and i == len(body) - 1):
                continue
            t = ((px - ax) * dx + (py - ay) * dy) / length2
            if 0 < t < 1 and abs((px - ax) * dy - (py - ay) * dx) / math.sqrt(length2) < TOUCH:
                return i, k
    return None


def _closed_body(contour) -> tuple:
    """(the contour's moveTo and segments with its closing line drawn, whether that line was
    added), or (None, False) for what is no closed contour of three or more segments."""
    body = [item for item in contour if item[0] not in ("closePath", "endPath")]
    if len(body) < 3 or body[0][0] != "moveTo":
        return None, False
    closing = body[-1][1][-1] != body[0][1][0]
    return (body + [("lineTo", (body[0][1][0],))] if closing else body), closing


def _unstick(contour) -> list:
    """A contour with each on-curve point that touches one of its own lines moved ``NUDGE``
    units towards the middle of its two neighbours, off that line (a stroke refined into a
    sliver keeps its ink: a T's thinned arm stays an arm)."""
    body, closing = _closed_body(contour)
    if body is None:
        return contour
    tail = [item for item in contour if item[0] in ("closePath", "endPath")]
    for _ in range(len(body)):
        hit = _line_touches(body)
        if hit is None:
            break
        i = hit[0]
        n = len(body) - 1  # body[0] and body[n] are the same point
        before, after = body[(i - 1) % n if i else n - 1][1][-1], body[(i + 1) % n][1][-1]
        (x, y), mx, my = body[i][1][-1], (before[0] + after[0]) / 2, (before[1] + after[1]) / 2
        d = math.hypot(mx - x, my - y) or 1.0
        moved = (x + NUDGE * (mx - x) / d, y + NUDGE * (my - y) / d)
        for j in ((0, n) if i in (0, n) else (i,)):
            op, args = body[j]
            body[j] = (op, (*args[:-1], moved))
    if closing:
        body.pop()
    return body + (tail or [("closePath", ())])


def _touching(rec: RecordingPen) -> bool:
    """Whether a contour of ``rec`` has an on-curve point on one of its own lines."""
    return any(body is not None and _line_touches(body) is not None
               for body, _ in map(_closed_body, _contours(rec)))


def _end(item) -> tuple:
    return (round(item[1][-1][0]), round(item[1][-1][1]))


def _nudge(contour, points: set) -> list:
    """The contour with its on-curve points at ``points`` (rounded) moved ``NUDGE`` units
    towards the contour's centre."""
    ends = [item[1][-1] for item in contour if item[1]]
    cx, cy = sum(p[0] for p in ends) / len(ends), sum(p[1] for p in ends) / len(ends)
    out = []
    for op, args in contour:
        if args and _end((op, args)) in points:
            x, y = args[-1]
            d = math.hypot(cx - x, cy - y) or 1.0
            args = (*args[:-1], (x + NUDGE * (cx - x) / d, y + NUDGE * (cy - y) / d))
        out.append((op, args))
    return out


def _untouch(contours: list) -> list:
    """Contours that meet at an on-curve point (FontForge reads that as self-intersecting;
    skia-pathops leaves it): the smaller one goes where it is a spur (under ``SPUR_AREA``),
    else its meeting point moves into it."""
    owners: dict = {}
    for k, contour in enumerate(contours):
        for item in contour:
            if item[1]:
                owners.setdefault(_end(item), set()).add(k)
    drop, moves = set(), {}
    for pt, ks in owners.items():
        for k in sorted(ks, key=lambda k: abs(_area(contours[k])))[:-1]:  # all but the largest
            if abs(_area(contours[k])) < SPUR_AREA:
                drop.add(k)
            else:
                moves.setdefault(k, set()).add(pt)
    out = [_nudge(c, moves[k]) if k in moves else c for k, c in enumerate(contours) if k not in drop]
    return out or contours


def _width(contour) -> float:
    """Mean width of a contour: 2 × |area| / perimeter (a needle's is about nothing)."""
    pen = PerimeterPen()
    for op, args in contour:
        getattr(pen, op)(*args)
    return 2 * abs(_area(contour)) / pen.value if pen.value else 0.0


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
    pieces = [piece for c in _contours(simple) for piece in _unpinch(_unstick(_despike(_drop_tiny(c))))]
    contours = [c for c in map(_despike, pieces) if len(c) > 3 and abs(_area(c)) > 0]
    # slivers and needles go, but never all the ink: a glyph of nothing but thin strokes keeps them
    kept = _untouch([c for c in contours if abs(_area(c)) >= MIN_AREA and _width(c) >= MIN_WIDTH] or contours)
    if not kept:
        return out
    # skia's outer contours run counter-clockwise (y up): the largest contour decides the order
    flip = _area(max(kept, key=lambda c: abs(_area(c)))) > 0
    target = ReverseContourPen(pen) if flip else pen
    for contour in kept:
        for op, args in contour:
            getattr(target, op)(*args)
    return out


def _on_curve(rec: RecordingPen) -> set:
    """The outline's on-curve points (to 1/100 unit)."""
    return {(round(args[-1][0], 2), round(args[-1][1], 2)) for op, args in rec.value if args and args[-1] is not None}


def _crosses(rec: RecordingPen) -> bool:
    """Whether skia-pathops finds anything to resolve in an outline (a crossing, a loop, an
    overlap): its simplification splits segments where they cross and drops what overlaps,
    so its on-curve points differ from the outline's (it may reverse contours, start them
    elsewhere or write a cubic as the quadratic it is: those keep the points)."""
    path = pathops.Path()
    simple = RecordingPen()
    try:
        rec.replay(path.getPen())
        path.simplify(fix_winding=False, keep_starting_points=True)
        path.draw(simple)
    except (pathops.PathOpsError, ValueError, TypeError):
        return False
    return _on_curve(simple) != _on_curve(rec)


def clean_rounded(rec: RecordingPen, round_func, passes: int = 3) -> RecordingPen:
    """``clean`` then rounded to integers by ``round_func`` and ``tidy``'d; where rounding made
    a crossing (micro-loops of a trace's wiggles), a spike or a point on its own contour's line,
    cleaned and rounded again, up to ``passes``."""
    out = rec
    for _ in range(passes):
        rounded = RecordingPen()
        clean(out).replay(RoundingPen(rounded, roundFunc=round_func))
        out = tidy(rounded)
        if not _crosses(out) and not _spiky(out) and not _touching(out):
            break
    if not out.value and rec.value:  # ink too thin to survive: rounded as it is rather than lost
        plain = RecordingPen()
        rec.replay(RoundingPen(plain, roundFunc=round_func))
        return plain
    return out
