"""Tracing a synthesized glyph image into a vector outline with vtracer (PyPI), the baseline
the paper compares against (it used Adobe Image Trace), and a candidate source of outlines.

Tracers reproduce pixels, not designs: they emit many more commands than a type designer
would. ``trace`` returns vtracer's outline on the canvas as it is; ``simplify`` brings it
down to a command budget with fontTools' own curve fitters: every contour is cut at its
corners and at its extrema (where the tangent turns horizontal or vertical, as a designer
places on-curve points; curves are split there first, and a wiggle of the trace — two
extrema of one axis closer than ``Settings.wiggle`` in that coordinate — is no extremum), each run
between cuts becomes one quadratic spline (``cu2qu``), which ``qu2cu`` refits with as few
cubics as the tolerance allows; cubics that are straight within the tolerance become lines.
The tolerance doubles until the budget is met (the cuts are found once, the runs refitted
at each tolerance).
"""
from __future__ import annotations

import io
import re

import numpy as np
import vtracer
from fontTools.cu2qu import curve_to_quadratic
from fontTools.misc.bezierTools import splitCubicAtT
from fontTools.pens.transformPen import TransformPen
from fontTools.qu2cu import quadratic_to_curves
from fontTools.svgLib.path import parse_path
from PIL import Image

from model.outline.glyph import CURVE, LINE, OutlinePen, canonicalize, command_count
from model.outline.hygiene import extrema_ts

from model.synthesis.settings import DEFAULTS

_PATH = re.compile(r"<path\b([^>]*)/?>", re.S)
_ATTR = re.compile(r'([a-zA-Z-]+)="([^"]*)"')
_TRANSLATE = re.compile(r"translate\(\s*([-0-9.eE]+)[ ,]+([-0-9.eE]+)\s*\)")
_WIGGLE = DEFAULTS.wiggle  # canvas units: extrema of one axis closer than this are a wiggle of the trace
_AXIS_SIN = DEFAULTS.axis_sin  # a join whose tangents are this near an axis (sin) is an extremum there


def trace(image: np.ndarray, threshold: float = 0.5):
    """Coverage image (H, W), ink = 1 → canonical outline on the canvas (may be empty)."""
    h, w = image.shape
    binary = np.where(image >= threshold, 0, 255).astype(np.uint8)
    if binary.min() == 255:
        return []
    buf = io.BytesIO()
    Image.fromarray(binary, mode="L").convert("RGB").save(buf, format="PNG")
    svg = vtracer.convert_raw_image_to_svg(buf.getvalue(), img_format="png", colormode="binary",
                                           mode="spline", filter_speckle=4)
    pen = OutlinePen()
    for m in _PATH.finditer(svg):
        attrs = dict(_ATTR.findall(m.group(1)))
        fill = attrs.get("fill", "#000000").lower()
        if fill not in ("#000000", "#000", "black"):
            continue  # binary mode draws ink in black; anything else is background
        tx = ty = 0.0
        t = _TRANSLATE.search(attrs.get("transform", ""))
        if t:
            tx, ty = float(t.group(1)), float(t.group(2))
        parse_path(attrs.get("d", ""), TransformPen(pen, (1 / w, 0, 0, 1 / h, tx / w, ty / h)))
    return canonicalize(pen.outline())


def _tangents(p0, seg):
    """Unit directions at the start and the end of a segment."""
    kind, c1, c2, p = seg
    pts = [np.asarray(q, float) for q in ((p0, c1, c2, p) if kind == CURVE else (p0, p))]

    def unit(vs):
        for v in vs:
            n = np.hypot(*v)
            if n > 1e-9:
                return v / n
        return np.zeros(2)

    start = unit([q - pts[0] for q in pts[1:]])
    end = unit([pts[-1] - q for q in reversed(pts[:-1])])
    return start, end


def _straight(p0, c1, c2, p, tol):
    """A cubic whose handles lie on its chord (within ``tol``, between the ends) is a line."""
    a, b = np.asarray(p0, float), np.asarray(p, float)
    d = b - a
    length = np.hypot(*d)
    if length < 1e-9:
        return False
    for c in (c1, c2):
        v = np.asarray(c, float) - a
        t = float(v @ d) / length ** 2
        if not -0.02 <= t <= 1.02 or abs(d[0] * v[1] - d[1] * v[0]) / length > tol:
            return False
    return True


def _fit_run(p0, segs, tol):
    """Segments of one smooth run → as few lines/cubics as ``tol`` allows."""
    if all(s[0] == LINE for s in segs):
        return [(LINE, None, None, segs[-1][3])] if len(segs) > 1 and _collinear(p0, segs, tol) else list(segs)
    quads, cur = [], p0
    for kind, c1, c2, p in segs:
        if kind == LINE:
            quads.append([cur, ((cur[0] + p[0]) / 2, (cur[1] + p[1]) / 2), p])
        else:
            spline = curve_to_quadratic([cur, c1, c2, p], tol / 4)
            quads.append([tuple(q) for q in spline])
        cur = p
    out, cur = [], p0
    for curve in quadratic_to_curves(quads, tol, all_cubic=True):
        _, c1, c2, p = [tuple(map(float, q)) for q in curve]
        out.append((LINE, None, None, p) if _straight(cur, c1, c2, p, tol) else (CURVE, c1, c2, p))
        cur = p
    return out


def _collinear(p0, segs, tol):
    a, b = np.asarray(p0, float), np.asarray(segs[-1][3], float)
    d = b - a
    length = np.hypot(*d)
    if length < 1e-9:
        return False
    return all(abs(d[0] * (s[3][1] - a[1]) - d[1] * (s[3][0] - a[0])) / length <= tol for s in segs[:-1])


def _split_extrema(start, segs):
    """Curves split at their interior extrema → (segments, {vertex: axis}) where vertex i
    (segment i's start) is an extremum: 0 where the tangent is vertical (an x extremum), 1
    where it is horizontal."""
    out, axes, cur = [], {}, start
    for kind, c1, c2, p in segs:
        if kind == CURVE:
            ts = extrema_ts(cur, c1, c2, p)
            pieces = splitCubicAtT(cur, c1, c2, p, *ts) if ts else [(cur, c1, c2, p)]
            for k, (_, a, b, e) in enumerate(pieces):
                out.append((CURVE, tuple(a), tuple(b), tuple(e)))
                if k < len(pieces) - 1:
                    d = np.subtract(pieces[k + 1][1], e)
                    axes[len(out)] = int(abs(d[1]) <= abs(d[0]))
        else:
            out.append((kind, c1, c2, p))
        cur = p
    return out, axes


def _extrema(ends, tang, axes: dict) -> list:
    """The vertices that are extrema: split points and joins whose tangents both lie along
    an axis, less the wiggles (consecutive extrema of one axis within ``Settings.wiggle``)."""
    ext = dict(axes)
    for i in range(len(ends)):
        for axis in (0, 1):  # the tangent's component along the axis vanishes on both sides
            if abs(tang[i - 1][1][axis]) < _AXIS_SIN and abs(tang[i][0][axis]) < _AXIS_SIN:
                ext.setdefault(i, axis)
    keep = sorted(ext)
    for axis in (0, 1):
        mine = [i for i in keep if ext[i] == axis]
        wiggles = {i for a, b in zip(mine, mine[1:]) if abs(ends[a][axis] - ends[b][axis]) < _WIGGLE for i in (a, b)}
        keep = [i for i in keep if i not in wiggles]
    return keep


def _runs(start, segs, corner_deg) -> list:
    """A contour cut at its corners and extrema → its runs, each (start point, segments);
    the cuts do not depend on the tolerance, so ``simplify`` finds them once."""
    segs, axes = _split_extrema(start, segs)
    n = len(segs)
    ends = [start] + [s[3] for s in segs[:-1]]  # start point of each segment
    tang = [_tangents(ends[i], segs[i]) for i in range(n)]
    cos_lim = np.cos(np.radians(corner_deg))
    # vertex i is where segment i-1 ends and segment i begins
    corners = sorted({i for i in range(n) if float(tang[i - 1][1] @ tang[i][0]) < cos_lim} |
                     set(_extrema(ends, tang, axes))) or [0]
    runs = []
    for j, c in enumerate(corners):
        stop = corners[(j + 1) % len(corners)]
        run = [segs[k % n] for k in range(c, stop if stop > c else stop + n)] or \
            [segs[k % n] for k in range(c, c + n)]
        runs.append((ends[c], run))
    return runs


def simplify(outline, budget: int, corner_deg: float = DEFAULTS.corner_deg, tol: float = DEFAULTS.trace_tol,
             max_tol: float = DEFAULTS.trace_max_tol):
    """Outline → canonical outline of lines and cubics with at most ``budget`` commands where
    a tolerance up to ``max_tol`` (canvas units) allows it; contours that shrink to nothing
    are dropped. The first tolerance is a pixel at 256²: half a pixel fitted JetBrains Mono's
    75 traced images with the same 256² L1 (0.01292) and 0.1 more commands, in 1.7× the time."""
    contours = [_runs(start, segs, corner_deg) for start, segs in outline]
    while True:
        simple = []
        for runs in contours:
            out = [seg for p0, run in runs for seg in _fit_run(p0, run, tol)]
            if len(out) >= 2:
                simple.append((runs[0][0], out))
        best = canonicalize(simple)
        if command_count(best) <= budget or tol >= max_tol:
            return best
        tol = min(2 * tol, max_tol)
