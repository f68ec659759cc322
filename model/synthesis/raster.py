"""Differentiable vector rasterizer in pure torch: cubic Bézier glyphs → soft coverage.

This module owns turning glyph outlines (flat lists of cubic segments on the canvas of
``model.outline.glyph``: (0, 0) top-left, (1, 1) bottom-right, y down) into coverage images
whose gradients reach every control point, so that refinement can fit outlines to an image.
It also owns the conversion from command tensors (``segments_from_tensor``), batching
(``batch_segments``) and a renderer of command tensors (``render_tensor_glyphs``); its
benchmark is ``model.report.bench.bench_raster`` (``python -m model.bench raster``).

Method. Every cubic is sampled at a fixed number of points; the polyline's edges carry
the geometry. A pixel's coverage is ``sigmoid(signed distance / softness)``: the distance
to the nearest *boundary* edge, positive where the nonzero winding number says ink. The
search for that edge and the winding are discrete decisions, so they run without
autograd; only the distance to the chosen edge is recomputed with gradients, which gives
the gradients of the brute-force minimum at a fraction of its cost.

The no-grad passes never form pixels × edges. Each pass enumerates only the pairs that
can matter, found from bounding boxes, so the work grows with the outline's length:
- winding: each edge is paired with the pixel rows it crosses; the signed crossings are
  accumulated along each row (a scanline count);
- boundary: edges with ink on both sides (overlapping contours, a contour inside another
  of the same orientation, coincident edges) draw no boundary under the nonzero rule and
  are dropped, found by the winding number at a probe either side of each edge;
- nearest edge: each boundary edge is paired with the pixels of its bounding box grown by
  the saturation band; a pixel outside every such box is farther than the band from all
  edges, where the sigmoid is saturated and coverage is its winding indicator.
The pair kernels run through ``torch.compile`` with RASTER_COMPILE=1 (or
``compile=True``), and fall back to eager, with identical results, where compiling fails.

Measured against cairosvg (``model.outline.glyph.render``) on the 52 letters of DejaVu Sans:
mean |diff| 0.0024 at 64², 0.00054 at 256² (DejaVu Serif 0.0030, 0.00067), by
``python -m model.bench raster`` and ``tests/test_raster.py``.
"""
from __future__ import annotations

import math
import os
from typing import Sequence

import numpy as np
import torch

from model.outline.glyph import CURVE, END, LINE, MOVE

from model.synthesis.settings import DEFAULTS

DEFAULT_SAMPLES = DEFAULTS.raster_samples  # per cubic; 8, 16, 24 match cairo equally on DejaVu: 16 is margin
DEFAULT_SOFTNESS = DEFAULTS.raster_softness  # pixels; the best match to cairo's antialiasing (bench_raster)
_SATURATION = 12.0  # softnesses; beyond, coverage is 0 or 1 (sigmoid(-12) ≈ 6e-6), no gradient
_Y_BANDS = 1024  # horizontal bands filing edges for point-in-glyph queries
_CHUNK = 1 << 21  # pairs per no-grad pass: bounds memory whatever the batch or outline
_EPS_LEN2 = 1e-30
_PROBE = 1e-5  # canvas units either side of an edge when asking which side has ink
_COMPILE_MIN = 4096  # pairs below which a kernel runs eager


# ---------------------------------------------------------------------------- kernels
# Pair kernels: gathers and arithmetic over one flat list of pairs, the part worth fusing.


def _dist2(px, py, ax, ay, bx, by):
    """Squared distance from points to segments, elementwise; a zero-length segment is a
    point."""
    ex, ey = bx - ax, by - ay
    qx, qy = px - ax, py - ay
    t = ((qx * ex + qy * ey) / (ex * ex + ey * ey).clamp_min(_EPS_LEN2)).clamp(0.0, 1.0)
    dx, dy = qx - t * ex, qy - t * ey
    return dx * dx + dy * dy


def _crossing(py, ax, ay, bx, by):
    """Signed crossing (+1 downward, −1 upward, else 0) of edge a→b with the horizontal
    line y = py, and the crossing's x. The half-open rule in y counts a vertex on the line
    exactly once, so sums over closed contours are winding numbers."""
    up = (ay <= py) & (py < by)
    down = (by <= py) & (py < ay)
    dy = by - ay
    # only read where the edge spans py, so dy != 0 there
    xc = ax + (py - ay) * (bx - ax) / torch.where(dy == 0, torch.ones_like(dy), dy)
    return up.to(torch.int32) - down.to(torch.int32), xc


def _row_pairs(item, rank, ftab, itab, size: int):
    """(edge, pixel row) pairs → histogram key and signed crossing: the crossing counts
    for every pixel of the row whose centre lies to its right. ``ftab`` holds the edges'
    (ax, ay, bx, by), ``itab`` their (first row, glyph)."""
    f, i = ftab.index_select(0, item), itab.index_select(0, item)
    row = i[:, 0] + rank
    py = (row.to(f.dtype) + 0.5) / size
    sign, xc = _crossing(py, f[:, 0], f[:, 1], f[:, 2], f[:, 3])
    first = torch.floor(xc * size - 0.5) + 1  # first pixel i with (i + 0.5) / size > xc
    first = torch.where(sign != 0, first, torch.zeros_like(first)).clamp(0, size).long()
    return (i[:, 1] * size + row) * (size + 1) + first, sign


def _point_pairs(ip, je, px, py, ax, ay, bx, by):
    """(point, edge) pairs → the edge's contribution to the point's winding number."""
    x = px[ip]
    sign, xc = _crossing(py[ip], ax[je], ay[je], bx[je], by[je])
    return torch.where(xc > x, sign, torch.zeros_like(sign))


def _splat_pairs(item, rank, ftab, itab, size: int):
    """(edge, pixel of its grown box) pairs → flat pixel key and squared distance.
    ``ftab`` holds the edges' (ax, ay, bx, by), ``itab`` their box (x0, y0, width) and
    glyph."""
    f, i = ftab.index_select(0, item), itab.index_select(0, item)
    w = i[:, 2]
    px = i[:, 0] + rank % w
    py = i[:, 1] + torch.div(rank, w, rounding_mode="floor")
    key = i[:, 3] * (size * size) + py * size + px
    d = _dist2((px.to(f.dtype) + 0.5) / size, (py.to(f.dtype) + 0.5) / size,
               f[:, 0], f[:, 1], f[:, 2], f[:, 3])
    return key, d


_EAGER = {"rows": _row_pairs, "points": _point_pairs, "splat": _splat_pairs}
_compiled: dict = {}  # kernel name -> its torch.compile'd version
_compile_failed = [False]


def _want_compile(compile: bool | None) -> bool:
    if compile is not None:
        return bool(compile)
    # opt-in: a first compile costs ~20–30 s per process on 2 cores and saves at most
    # ~0.7 ms a glyph-step (64², batched), so it pays only in long refinement runs
    return os.environ.get("RASTER_COMPILE", "0").lower() not in ("0", "", "false", "no", "off")


def compiled_in_use() -> bool:
    """Whether this process runs compiled kernels (some compiled, none failed)."""
    return bool(_compiled) and not _compile_failed[0]


def _call(name, compile: bool, *args):
    """Kernel ``name``, compiled when wanted and possible, else eager. Small inputs stay
    eager: fusing them gains nothing, and sizes 0 and 1 would each cost a recompile. A
    failed compile is remembered, so a machine without a working compiler pays once."""
    if not compile or _compile_failed[0] or args[0].numel() < _COMPILE_MIN:
        return _EAGER[name](*args)
    try:
        if name not in _compiled:
            _compiled[name] = torch.compile(_EAGER[name], dynamic=True)
        return _compiled[name](*args)
    except Exception:  # no compiler, an unsupported op, a backend bug: eager is correct
        _compile_failed[0] = True
        return _EAGER[name](*args)


# ------------------------------------------------------------------- sparse plumbing


def _expand(counts):
    """Items with ``counts[i]`` slots each → (item, rank within the item) per slot."""
    total = int(counts.sum())
    item = torch.repeat_interleave(torch.arange(len(counts), device=counts.device), counts,
                                   output_size=total)
    start = torch.cumsum(counts, 0) - counts
    return item, torch.arange(total, device=counts.device) - start[item]


def _pairs_by_key(key_a, key_b, n_keys):
    """All (i, j) with key_a[i] == key_b[j]."""
    order = torch.argsort(key_b)
    counts = torch.bincount(key_b, minlength=n_keys)
    start = torch.cumsum(counts, 0) - counts
    ia, rank = _expand(counts[key_a])
    return ia, order[start[key_a[ia]] + rank]


def _chunks(counts):
    """Consecutive ranges of items holding about _CHUNK slots each."""
    if len(counts) == 0:
        return []
    cum = torch.cumsum(counts, 0)
    total = int(cum[-1])
    if total <= _CHUNK:
        return [(0, len(counts))]
    cuts = torch.searchsorted(cum, torch.arange(_CHUNK, total, _CHUNK, device=cum.device), right=True)
    bounds = sorted({0, len(counts), *(int(c) for c in cuts)})
    return list(zip(bounds[:-1], bounds[1:]))


class _Edges:
    """The polyline edges of a batch that take part in a pass, as flat coordinate columns
    (gathers from 1-D columns are what the pair kernels do most)."""

    def __init__(self, a, b, flat_index, per_glyph):
        self.index = flat_index  # into the (B * E) edge table
        self.glyph = torch.div(flat_index, per_glyph, rounding_mode="floor")
        a2, b2 = a.reshape(-1, 2)[flat_index], b.reshape(-1, 2)[flat_index]
        self.ax, self.ay = a2[:, 0].contiguous(), a2[:, 1].contiguous()
        self.bx, self.by = b2[:, 0].contiguous(), b2[:, 1].contiguous()

    def table(self):
        return torch.stack([self.ax, self.ay, self.bx, self.by], dim=1)

    def __len__(self):
        return len(self.index)

    def subset(self, keep):
        out = _Edges.__new__(_Edges)
        for k in ("index", "glyph", "ax", "ay", "bx", "by"):
            setattr(out, k, getattr(self, k)[keep])
        return out

    def columns(self):
        return self.ax, self.ay, self.bx, self.by


# ---------------------------------------------------------------------------- geometry


def _bernstein(n: int, dtype, device):
    t = torch.linspace(0.0, 1.0, n + 1, dtype=dtype, device=device)
    u = 1.0 - t
    return torch.stack([u ** 3, 3 * u * u * t, 3 * u * t * t, t ** 3], dim=1)  # (n+1, 4)


def _polyline(segments, mask, samples):
    """(B, S, 4, 2) cubics → edge start and end points (B, E, 2) and validity (B, E)."""
    B, S = segments.shape[:2]
    basis = _bernstein(samples, segments.dtype, segments.device)
    pts = torch.einsum("tk,bskd->bstd", basis, segments)  # (B, S, n+1, 2)
    a = pts[:, :, :-1].reshape(B, S * samples, 2)
    b = pts[:, :, 1:].reshape(B, S * samples, 2)
    ok = mask[:, :, None].expand(B, S, samples).reshape(B, S * samples)
    return a, b, ok


def _pixel_winding(edges: _Edges, B, size, compile):
    """Nonzero-rule inside test at every pixel centre, flat (B * size * size,) bool."""
    hist = torch.zeros(B * size * (size + 1), dtype=torch.int32, device=edges.ax.device)
    lo = torch.minimum(edges.ay, edges.by) * size - 0.5
    hi = torch.maximum(edges.ay, edges.by) * size - 0.5
    # a row of slack either side: the exact half-open test in the kernel decides
    r0 = torch.floor(lo).clamp(min=0).long()
    r1 = torch.ceil(hi).clamp(max=size - 1).long()
    counts = (r1 - r0 + 1).clamp(min=0)
    ftab, itab = edges.table(), torch.stack([r0, edges.glyph], dim=1)
    for s, e in _chunks(counts):
        item, rank = _expand(counts[s:e])
        key, sign = _call("rows", compile, item + s, rank, ftab, itab, size)
        hist.index_add_(0, key, sign)
    wind = hist.view(B, size, size + 1).cumsum(dim=2, dtype=torch.int32)[:, :, :size]
    return (wind != 0).reshape(-1)


def _winding_at_points(px, py, pglyph, edges: _Edges, B, compile):
    """Winding numbers at arbitrary points: edges are filed into horizontal bands, each
    point is paired with the edges of its band."""
    nb = _Y_BANDS

    def band(y):  # bands 0 and nb + 1 collect everything above and below the canvas
        return (torch.floor(y * nb).clamp(-1, nb) + 1).long()

    lo = band(torch.minimum(edges.ay, edges.by))
    hi = band(torch.maximum(edges.ay, edges.by))
    item, rank = _expand(hi - lo + 1)
    edge_key = edges.glyph[item] * (nb + 2) + lo[item] + rank
    point_key = pglyph * (nb + 2) + band(py)
    ip, j = _pairs_by_key(point_key, edge_key, B * (nb + 2))
    sign = _call("points", compile, ip, item[j], px, py, *edges.columns())
    return torch.zeros(len(px), dtype=torch.int32, device=px.device).index_add_(0, ip, sign)


def _boundary(edges: _Edges, B, compile):
    """Mask of the edges with ink on exactly one side (see the module docstring)."""
    ex, ey = edges.bx - edges.ax, edges.by - edges.ay
    length = torch.sqrt(ex * ex + ey * ey)
    nx, ny = -ey / length.clamp_min(1e-30), ex / length.clamp_min(1e-30)
    mx, my = 0.5 * (edges.ax + edges.bx), 0.5 * (edges.ay + edges.by)
    px = torch.cat([mx + _PROBE * nx, mx - _PROBE * nx])
    py = torch.cat([my + _PROBE * ny, my - _PROBE * ny])
    w = _winding_at_points(px, py, torch.cat([edges.glyph, edges.glyph]), edges, B, compile)
    n = len(edges)
    return ((w[:n] != 0) != (w[n:] != 0)) & (length > 0)


def _nearest(edges: _Edges, B, size, band, compile):
    """For every pixel closer than ``band`` to some edge: (flat pixel index, flat edge
    index) of its nearest edge. Each edge is paired with the pixels of its bounding box
    grown by ``band``, which holds every pixel within ``band`` of it."""
    def span(u, v):  # pixel centres (i + 0.5) / size within [min - band, max + band]
        lo = torch.ceil((torch.minimum(u, v) - band) * size - 0.5).long().clamp(min=0)
        hi = torch.floor((torch.maximum(u, v) + band) * size - 0.5).long().clamp(max=size - 1)
        return lo, (hi - lo + 1).clamp(min=0)

    x0, w = span(edges.ax, edges.bx)
    y0, h = span(edges.ay, edges.by)
    counts = w * h
    ftab, itab = edges.table(), torch.stack([x0, y0, w, edges.glyph], dim=1)
    dev, dt = edges.ax.device, edges.ax.dtype
    dmin = torch.full((B * size * size,), math.inf, dtype=dt, device=dev)
    chunks = _chunks(counts)

    def pairs(s, e):
        item, rank = _expand(counts[s:e])
        item = item + s
        key, d = _call("splat", compile, item, rank, ftab, itab, size)
        return item, key, d

    # the minimum first (over all chunks), then which edge attains it
    cached = None
    for s, e in chunks:
        item, key, d = pairs(s, e)
        dmin.scatter_reduce_(0, key, d, "amin")
        if len(chunks) == 1:
            cached = item, key, d
    best = torch.full((B * size * size,), -1, dtype=torch.long, device=dev)
    for s, e in chunks:
        item, key, d = cached if cached is not None else pairs(s, e)
        hit = d <= dmin[key]
        best.scatter_reduce_(0, key[hit], item[hit], "amax")
    pix = (dmin <= band * band).nonzero(as_tuple=True)[0]
    return pix, edges.index[best[pix]]


def rasterize(segments: torch.Tensor, mask: torch.Tensor | None = None, size: int = 64,
              softness: float = DEFAULT_SOFTNESS, samples: int = DEFAULT_SAMPLES,
              compile: bool | None = None) -> torch.Tensor:
    """Soft coverage (B, size, size) in [0, 1], ink = 1, of glyphs given as cubics.

    ``segments`` (B, S, 4, 2) control points in canvas units (or (S, 4, 2) for one glyph);
    ``mask`` (B, S) bool marks real segments (padding has no effect). The segments of a
    glyph form closed contours; the fill is nonzero. ``softness`` is in pixels. Pixel
    (row j, column i) has its centre at ((i + 0.5) / size, (j + 0.5) / size). Gradients
    flow to ``segments``; the dtype follows it (float64 works). ``compile`` overrides the
    RASTER_COMPILE environment variable (RASTER_COMPILE=1 turns torch.compile on; off by
    default, since the first compiled call costs ~20–30 s per process). Results are the
    same either way."""
    single = segments.dim() == 3
    if single:
        segments = segments[None]
        mask = None if mask is None else mask[None]
    if mask is None:
        mask = torch.ones(segments.shape[:2], dtype=torch.bool, device=segments.device)
    mask = mask.to(device=segments.device, dtype=torch.bool)
    B = segments.shape[0]
    a, b, ok = _polyline(segments, mask, samples)
    s_canvas = softness / size
    fuse = _want_compile(compile)
    with torch.no_grad():
        edges = _Edges(a.detach(), b.detach(), ok.reshape(-1).nonzero(as_tuple=True)[0], a.shape[1])
        inside = _pixel_winding(edges, B, size, fuse)
        target = edges.subset(_boundary(edges, B, fuse)) if len(edges) else edges
        pix, edge = _nearest(target, B, size, _SATURATION * s_canvas, fuse)
        sign = inside[pix].to(segments.dtype) * 2 - 1
    base = inside.to(segments.dtype)
    if len(pix) == 0:
        out = base + 0.0 * segments[mask].sum()  # keeps the graph connected for backward
    else:
        col = (pix % size).to(segments.dtype)
        row = (torch.div(pix, size, rounding_mode="floor") % size).to(segments.dtype)
        ea, eb = a.reshape(-1, 2)[edge], b.reshape(-1, 2)[edge]
        d = _dist2((col + 0.5) / size, (row + 0.5) / size, ea[:, 0], ea[:, 1], eb[:, 0], eb[:, 1])
        # the tiny floor keeps sqrt's gradient finite for a pixel centre on an edge
        cov = torch.sigmoid(sign * (d + 1e-14).sqrt() / s_canvas)
        out = base.index_put((pix,), cov)
    out = out.reshape(B, size, size)
    return out[0] if single else out


# ------------------------------------------------------------------------ conversions


def segments_from_tensor(types, args, pos=None, always_close: bool = False) -> tuple[torch.Tensor, int]:
    """Glyph command tensor (``model.outline.glyph``: types (T,), args (T, 6) relative, optional
    pos (T, 2) absolute) → cubic segments (S, 4, 2) and S, drawn as ``model.outline.glyph.draw``
    draws it: stop at the first END, a drawing command with no open contour starts one at
    the pen, a contour that does not end exactly at its start is closed by a line back to
    it (``always_close`` adds that line even when it has zero length, so that S depends on
    the types alone, as refinement wants). Lines become cubics with controls at 1/3 and
    2/3. Differentiable in ``args`` and ``pos`` (torch inputs)."""
    args = torch.as_tensor(args)
    if not args.is_floating_point():
        args = args.float()
    if pos is not None:
        pos = torch.as_tensor(pos).to(args.dtype)
    t = np.asarray(types.detach().cpu() if isinstance(types, torch.Tensor) else types).astype(np.int64)
    ends = np.nonzero(t == END)[0]
    n = int(ends[0]) if len(ends) else len(t)
    t = t[:n]
    args = args[:n]
    end = pos[:n] if pos is not None else torch.cumsum(args[:, 4:6], dim=0)
    before = torch.cat([args.new_zeros(1, 2), end], dim=0)[:n]  # the pen before each command
    c1 = before + args[:, 0:2]
    c2 = before + args[:, 2:4]
    line_c1 = before + (end - before) / 3.0
    line_c2 = before + (end - before) * (2.0 / 3.0)
    is_curve = torch.as_tensor(t == CURVE, device=args.device)[:, None]
    c1 = torch.where(is_curve, c1, line_c1)
    c2 = torch.where(is_curve, c2, line_c2)
    cubic = torch.stack([before, c1, c2, end], dim=1)  # (n, 4, 2)

    # contour structure is discrete: worked out on the types, then gathered with gradients
    pieces = []  # ("seg", row) or ("close", (start kind, row), last drawing row)
    start = None
    last = None
    for i in range(n):
        if t[i] == MOVE:
            if last is not None:
                pieces.append(("close", start, last))
            start, last = ("move", i), None
        elif t[i] in (LINE, CURVE):
            if start is None:
                start = ("pen", i)  # drawing with no open contour starts one at the pen
            pieces.append(("seg", i))
            last = i
    if last is not None:
        pieces.append(("close", start, last))
    out = []
    for p in pieces:
        if p[0] == "seg":
            out.append(cubic[p[1]])
            continue
        (kind, row), last = p[1], p[2]
        s_pt = end[row] if kind == "move" else before[row]
        e_pt = end[last]
        if always_close or bool((s_pt != e_pt).any()):
            out.append(torch.stack([e_pt, e_pt + (s_pt - e_pt) / 3.0,
                                    e_pt + (s_pt - e_pt) * (2.0 / 3.0), s_pt]))
    if not out:
        return args.new_zeros(0, 4, 2), 0
    return torch.stack(out), len(out)


def batch_segments(segment_list: Sequence) -> tuple[torch.Tensor, torch.Tensor]:
    """Pad per-glyph (S_i, 4, 2) segments into (B, S, 4, 2) and a (B, S) mask; gradients
    flow back to the inputs."""
    segs = [torch.as_tensor(s) for s in segment_list]
    if not segs:
        return torch.zeros(0, 1, 4, 2), torch.zeros(0, 1, dtype=torch.bool)
    dtype = segs[0].dtype if segs[0].is_floating_point() else torch.float32
    S = max(1, max(s.shape[0] for s in segs))  # S >= 1 keeps an all-empty batch well-formed
    out, mask = [], torch.zeros(len(segs), S, dtype=torch.bool, device=segs[0].device)
    for i, s in enumerate(segs):
        s = s.to(dtype).reshape(-1, 4, 2)
        mask[i, :s.shape[0]] = True
        out.append(torch.cat([s, s.new_zeros(S - s.shape[0], 4, 2)], dim=0))
    return torch.stack(out), mask


def render_tensor_glyphs(glyphs: Sequence, size: int = 64, **kwargs) -> torch.Tensor:
    """GlyphTensors → coverage (n, size, size) through ``rasterize`` (the differentiable
    counterpart of ``model.outline.glyph.render_glyphs``)."""
    segs = [segments_from_tensor(g.types, g.args, g.pos)[0] for g in glyphs]
    if not segs:
        return torch.zeros(0, size, size)
    seg, mask = batch_segments(segs)
    return rasterize(seg, mask, size, **kwargs)
