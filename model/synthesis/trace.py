"""Tracing a synthesized glyph image into a vector outline with vtracer (PyPI), the baseline
the paper compares against (it used Adobe Image Trace), and a candidate source of outlines.

Tracers reproduce pixels, not designs: they emit many more commands than a type designer
would. ``trace`` returns vtracer's outline on the canvas as it is; ``simplify`` brings it
down to a command budget with fontTools' own curve fitters: every contour is cut at its
corners, each run between corners becomes one quadratic spline (``cu2qu``), which
``qu2cu`` refits with as few cubics as the tolerance allows; cubics that are straight
within the tolerance become lines. The tolerance doubles until the budget is met.
"""
from __future__ import annotations

import io
import re

import numpy as np
import vtracer
from fontTools.cu2qu import curve_to_quadratic
from fontTools.pens.transformPen import TransformPen
from fontTools.qu2cu import quadratic_to_curves
from fontTools.svgLib.path import parse_path
from PIL import Image

from model.outline.glyph import CURVE, LINE, OutlinePen, canonicalize, command_count

_PATH = re.compile(r"<path\b([^>]*)/?>", re.S)
_ATTR = re.compile(r'([a-zA-Z-]+)="([^"]*)"')
_TRANSLATE = re.compile(r"translate\(\s*([-0-9.eE]+)[ ,]+([-0-9.eE]+)\s*\)")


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


def _simplify_contour(start, segs, tol, corner_deg):
    n = len(segs)
    ends = [start] + [s[3] for s in segs[:-1]]  # start point of each segment
    tang = [_tangents(ends[i], segs[i]) for i in range(n)]
    cos_lim = np.cos(np.radians(corner_deg))
    # vertex i is where segment i-1 ends and segment i begins
    corners = [i for i in range(n) if float(tang[i - 1][1] @ tang[i][0]) < cos_lim]
    if not corners:
        corners = [0]
    out_start = ends[corners[0]]
    out = []
    for j, c in enumerate(corners):
        stop = corners[(j + 1) % len(corners)]
        run = [segs[k % n] for k in range(c, stop if stop > c else stop + n)] or \
            [segs[k % n] for k in range(c, c + n)]
        out += _fit_run(ends[c], run, tol)
    return out_start, out


def simplify(outline, budget: int, corner_deg: float = 35.0, tol: float = 0.5 / 256, max_tol: float = 6 / 256):
    """Outline → canonical outline of lines and cubics with at most ``budget`` commands where
    a tolerance up to ``max_tol`` (canvas units) allows it; contours that shrink to nothing
    are dropped."""
    best = outline
    while True:
        simple = []
        for start, segs in outline:
            s, out = _simplify_contour(start, segs, tol, corner_deg)
            if len(out) >= 2:
                simple.append((s, out))
        best = canonicalize(simple)
        if command_count(best) <= budget or tol >= max_tol:
            return best
        tol = min(2 * tol, max_tol)
