"""Differentiable vector rasterizer in pure torch: cubic Bézier glyphs → soft coverage.

This module owns turning glyph outlines (flat lists of cubic segments on the canvas of
``model.glyph``: (0, 0) top-left, (1, 1) bottom-right, y down) into coverage images whose
gradients reach every control point, so that refinement can fit outlines to an image.
It also owns the conversion from command tensors (``segments_from_tensor``), batching
(``batch_segments``), a convenience renderer (``render_tensor_glyphs``) and its benchmark
(``bench_raster``).

Method. Every cubic is sampled at a fixed number of points; the polyline edges carry the
geometry. A pixel's coverage is ``sigmoid(signed distance / softness)``: the distance to
the nearest *boundary* edge, positive where the nonzero winding number says ink. The
search for that edge and the winding are discrete decisions, so they run without autograd;
only the distance to the chosen edge is recomputed with gradients, which gives the same
gradients as differentiating the brute-force minimum at a fraction of the cost.

To keep the search cheap at 256², the image is cut into tiles: a tile whose centre is far
from every edge is saturated (coverage is exactly its winding indicator), and the pixels
of the other tiles only look at the edges that can possibly be nearest to them (a bound
from the tile's centre, checked, never assumed). Winding numbers come from a scanline
count per pixel row, and edges with ink on both sides (overlapping contours, a contour
inside another of the same orientation) are dropped from the distance search, since they
draw no boundary under the nonzero rule.
"""
from __future__ import annotations

import math
import os
import time
from typing import Sequence

import numpy as np
import torch

from .glyph import CURVE, END, LINE, MOVE

DEFAULT_SAMPLES = 16  # points per cubic; 16 keeps the flattening error < 0.05 px at 256²
DEFAULT_SOFTNESS = 0.3  # in pixels; chosen against cairo's antialiasing (see bench/tests)
_SATURATION = 16.0  # sigmoid(-16) ≈ 1e-7: beyond this many softnesses coverage is exact
_CHUNK = 1 << 21  # elements per no-grad temporary: bounds memory at any batch size
_EPS_LEN2 = 1e-20
_PROBE = 1e-5  # canvas units either side of an edge when asking which side has ink

_compile_failed = False
_compiled: dict = {}


# ---------------------------------------------------------------------------- kernels


def _dist2(px, py, ax, ay, bx, by):
    """Squared distance from points to segments, broadcasting; zero-length segments are
    points."""
    ex, ey = bx - ax, by - ay
    qx, qy = px - ax, py - ay
    t = ((qx * ex + qy * ey) / (ex * ex + ey * ey).clamp_min(_EPS_LEN2)).clamp(0.0, 1.0)
    dx, dy = qx - t * ex, qy - t * ey
    return dx * dx + dy * dy


def _nearest(px, py, ax, ay, bx, by, bad):
    """Minimum squared distance over the last axis and its index; ``bad`` edges never win."""
    d = _dist2(px, py, ax, ay, bx, by).masked_fill(bad, math.inf)
    return d.min(dim=-1)


def _winding_at(px, py, ax, ay, bx, by, ok):
    """Nonzero-rule winding number of points (..., 1) against edges (..., E), summed over
    the last axis. A half-open rule in y counts a vertex on the ray exactly once."""
    up = (ay <= py) & (py < by)
    down = (by <= py) & (py < ay)
    dy = by - ay
    # the crossing's x; the division is only used where the edge spans py, so dy != 0
    xc = ax + (py - ay) * (bx - ax) / torch.where(dy == 0, torch.ones_like(dy), dy)
    right = xc > px
    w = (up & right & ok).to(torch.int32) - (down & right & ok).to(torch.int32)
    return w.sum(dim=-1)


def _kernel(name):
    """Kernel ``name``, compiled when asked and possible, else the eager function. A
    failure to compile is remembered so the machine pays for it once."""
    fn = {"nearest": _nearest, "winding": _winding_at}[name]
    if not _want_compile() or _compile_failed:
        return fn
    if name not in _compiled:
        _compiled[name] = torch.compile(fn, dynamic=True)
    return _compiled[name]


_compile_flag: list = [None]


def _want_compile() -> bool:
    if _compile_flag[0] is not None:
        return _compile_flag[0]
    return os.environ.get("RASTER_COMPILE", "0").lower() not in ("0", "", "false", "no", "off")


def _call(name, *args):
    global _compile_failed
    fn = _kernel(name)
    if fn is _nearest or fn is _winding_at:
        return fn(*args)
    try:
        return fn(*args)
    except Exception:  # no compiler, an unsupported op, a backend bug: eager is correct
        _compile_failed = True
        return {"nearest": _nearest, "winding": _winding_at}[name](*args)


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


def _rows_per_chunk(rows: int, per_row: int) -> int:
    return max(1, min(rows, _CHUNK // max(1, per_row)))


def _pixel_winding(a, b, ok, size):
    """Winding number of every pixel centre (B, size, size) by counting, per pixel row,
    where each edge crosses the row and accumulating the signed crossings along x."""
    B, E, _ = a.shape
    y = (torch.arange(size, dtype=a.dtype, device=a.device) + 0.5) / size
    out = torch.empty(B, size, size, dtype=torch.int32, device=a.device)
    step = _rows_per_chunk(B, size * E)
    for s in range(0, B, step):
        ax, ay = a[s:s + step, None, :, 0], a[s:s + step, None, :, 1]
        bx, by = b[s:s + step, None, :, 0], b[s:s + step, None, :, 1]
        o = ok[s:s + step, None, :]
        py = y[None, :, None]
        up = (ay <= py) & (py < by) & o
        down = (by <= py) & (py < ay) & o
        dy = by - ay
        xc = ax + (py - ay) * (bx - ax) / torch.where(dy == 0, torch.ones_like(dy), dy)
        # a crossing at xc lies left of pixel i when (i + 0.5) / size > xc
        first = torch.floor(xc * size - 0.5) + 1
        first = torch.nan_to_num(first, nan=0.0).clamp(0, size).long()
        sign = up.to(torch.int32) - down.to(torch.int32)
        hist = torch.zeros(*sign.shape[:2], size + 1, dtype=torch.int32, device=a.device)
        hist.scatter_add_(2, first, sign)
        out[s:s + step] = hist.cumsum(dim=2)[:, :, :size]
    return out


def _boundary_edges(a, b, ok):
    """Edges with ink on exactly one side; the others (inside another contour of the fill,
    degenerate) draw no boundary under the nonzero rule, so they are not distance targets."""
    B, E, _ = a.shape
    e = b - a
    length = e.norm(dim=-1, keepdim=True)
    n = torch.stack([-e[..., 1], e[..., 0]], dim=-1) / length.clamp_min(1e-12)
    mid = 0.5 * (a + b)
    probes = torch.cat([mid + _PROBE * n, mid - _PROBE * n], dim=1)  # (B, 2E, 2)
    wind = torch.empty(B, 2 * E, dtype=torch.int32, device=a.device)
    step = _rows_per_chunk(2 * E, B * E)
    for s in range(0, 2 * E, step):
        p = probes[:, s:s + step]
        wind[:, s:s + step] = _call("winding", p[..., 0:1], p[..., 1:2],
                                    a[:, None, :, 0], a[:, None, :, 1],
                                    b[:, None, :, 0], b[:, None, :, 1], ok[:, None, :])
    left, right = wind[:, :E] != 0, wind[:, E:] != 0
    return ok & (left != right) & (length[..., 0] > 0)


def _tiles(size: int, tile: int, dtype, device):
    n = -(-size // tile)
    k = torch.arange(tile, dtype=dtype, device=device)
    j = torch.arange(n, dtype=dtype, device=device)
    # pixel centres of tile (ty, tx), pixel (ky, kx): ((t * tile + k + 0.5) / size)
    centre = (j * tile + (tile - 1) / 2.0 + 0.5) / size
    cy, cx = torch.meshgrid(centre, centre, indexing="ij")
    off = (k - (tile - 1) / 2.0) / size
    oy, ox = torch.meshgrid(off, off, indexing="ij")
    radius = math.sqrt(2.0) * (tile - 1) / 2.0 / size
    return n, cx.reshape(-1), cy.reshape(-1), ox.reshape(-1), oy.reshape(-1), radius


def _search(a, b, target, size, band, tile, k_edges):
    """Index of the nearest target edge for every pixel that can be unsaturated.

    Returns (batch index, flat pixel index, edge index) of those pixels; every other pixel
    is farther than ``band`` from all target edges."""
    B, E, _ = a.shape
    dev, dt = a.device, a.dtype
    n, cx, cy, ox, oy, radius = _tiles(size, tile, dt, dev)
    T = n * n
    bad = ~target
    # lower bound on the nearest distance in each tile, from its centre
    cmin = torch.empty(B, T, dtype=dt, device=dev)
    step = _rows_per_chunk(T, B * E)
    for s in range(0, T, step):
        d, _ = _call("nearest", cx[None, s:s + step, None], cy[None, s:s + step, None],
                     a[:, None, :, 0], a[:, None, :, 1], b[:, None, :, 0], b[:, None, :, 1],
                     bad[:, None, :])
        cmin[:, s:s + step] = d
    cmin = cmin.sqrt()
    active = (cmin - radius) <= band
    tb, tt = active.nonzero(as_tuple=True)
    empty = torch.zeros(0, dtype=torch.long, device=dev)
    if tb.numel() == 0:
        return empty, empty, empty
    m = cmin[tb, tt]
    need = torch.minimum(m + 2 * radius, torch.full_like(m, band) + radius)
    n_target = target.sum(dim=1)[tb]
    ea = a.reshape(B * E, 2)
    eb = b.reshape(B * E, 2)
    bad_flat = bad.reshape(B * E)
    # candidates per tile: the k nearest to its centre; grown until every edge that could be
    # nearest to some pixel of the tile (centre distance <= need) is among them
    k = min(k_edges, E)
    while True:
        cd = torch.empty(len(tb), k, dtype=dt, device=dev)
        ci = torch.empty(len(tb), k, dtype=torch.long, device=dev)
        step = _rows_per_chunk(len(tb), E)
        for s in range(0, len(tb), step):
            bb, tt_ = tb[s:s + step], tt[s:s + step]
            d = _dist2(cx[tt_, None], cy[tt_, None], a[bb, :, 0], a[bb, :, 1], b[bb, :, 0], b[bb, :, 1])
            d = d.masked_fill(bad[bb], math.inf)
            v, i = d.topk(k, dim=1, largest=False, sorted=True)
            cd[s:s + step], ci[s:s + step] = v, i
        kth = cd[:, -1].sqrt()
        if k == E or bool(((kth > need) | (n_target <= k)).all()):
            break
        k = min(E, 2 * k)
    gi = ci + (tb * E)[:, None]  # rows of the flattened edge table
    P = ox.numel()
    px = cx[tt, None] + ox[None, :]  # (N, P)
    py = cy[tt, None] + oy[None, :]
    best = torch.empty(len(tb), P, dtype=torch.long, device=dev)
    step = _rows_per_chunk(len(tb), P * k)
    for s in range(0, len(tb), step):
        g = gi[s:s + step, None, :]
        _, i = _call("nearest", px[s:s + step, :, None], py[s:s + step, :, None],
                     ea[g, 0], ea[g, 1], eb[g, 0], eb[g, 1], bad_flat[g])
        best[s:s + step] = torch.gather(ci[s:s + step], 1, i)
    # tiles overhang the image when tile does not divide size: drop those pixels
    kx = torch.arange(P, device=dev) % tile
    ky = torch.arange(P, device=dev) // tile
    x = (tt % n)[:, None] * tile + kx[None, :]
    y = (tt // n)[:, None] * tile + ky[None, :]
    inside = (x < size) & (y < size)
    bidx = tb[:, None].expand_as(x)[inside]
    return bidx, (y * size + x)[inside], best[inside]


def rasterize(segments: torch.Tensor, mask: torch.Tensor | None = None, size: int = 64,
              softness: float = DEFAULT_SOFTNESS, samples: int = DEFAULT_SAMPLES,
              tile: int | None = None, k_edges: int = 64, compile: bool | None = None) -> torch.Tensor:
    """Soft coverage (B, size, size) in [0, 1], ink = 1, of glyphs given as cubics.

    ``segments`` (B, S, 4, 2) control points in canvas units (or (S, 4, 2) for one glyph);
    ``mask`` (B, S) bool marks real segments (padding has no effect). The segments of a
    glyph form closed contours; the fill is nonzero. ``softness`` is in pixels. Pixel
    (row j, column i) has its centre at ((i + 0.5) / size, (j + 0.5) / size). Gradients
    flow to ``segments``; dtype follows it (float64 works). ``compile`` overrides the
    RASTER_COMPILE environment variable (off by default: the first compile costs ~20 s)."""
    single = segments.dim() == 3
    if single:
        segments = segments[None]
        mask = None if mask is None else mask[None]
    if mask is None:
        mask = torch.ones(segments.shape[:2], dtype=torch.bool, device=segments.device)
    mask = mask.to(torch.bool)
    B = segments.shape[0]
    if compile is not None:
        _compile_flag[0] = bool(compile)
    try:
        a, b, ok = _polyline(segments, mask, samples)
        s_canvas = softness / size
        with torch.no_grad():
            ad, bd = a.detach(), b.detach()
            wind = _pixel_winding(ad, bd, ok, size)
            target = _boundary_edges(ad, bd, ok)
            tile_px = tile if tile is not None else max(4, size // 32)
            bi, pi, ei = _search(ad, bd, target, size, _SATURATION * s_canvas, tile_px, k_edges)
            inside = wind.reshape(B, size * size) != 0
            sign = inside[bi, pi].to(segments.dtype) * 2 - 1
        base = inside.to(segments.dtype)
        if len(bi) == 0:
            out = base + 0.0 * segments.sum()  # keeps the graph connected for backward
        else:
            px = ((pi % size).to(segments.dtype) + 0.5) / size
            py = ((pi // size).to(segments.dtype) + 0.5) / size
            ea, eb = a[bi, ei], b[bi, ei]
            d = _dist2(px, py, ea[:, 0], ea[:, 1], eb[:, 0], eb[:, 1])
            # the tiny floor keeps sqrt's gradient finite for a pixel centre on an edge
            cov = torch.sigmoid(sign * (d + 1e-14).sqrt() / s_canvas)
            out = base.index_put((bi, pi), cov)
    finally:
        if compile is not None:
            _compile_flag[0] = None
    out = out.reshape(B, size, size)
    return out[0] if single else out


# ------------------------------------------------------------------------ conversions


def segments_from_tensor(types, args, pos=None, always_close: bool = False) -> tuple[torch.Tensor, int]:
    """Glyph command tensor (``model.glyph``: types (T,), args (T, 6) relative, optional
    pos (T, 2) absolute) → cubic segments (S, 4, 2) and S, drawn as ``model.glyph.draw``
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
    zero = args.new_zeros(1, 2)
    if pos is not None:
        end = pos[:n]
        before = torch.cat([zero, end[:-1]], dim=0)  # the pen before each command
    else:
        end = torch.cumsum(args[:, 4:6], dim=0)
        before = torch.cat([zero, end[:-1]], dim=0)
    c1 = before + args[:, 0:2]
    c2 = before + args[:, 2:4]
    line_c1 = before + (end - before) / 3.0
    line_c2 = before + (end - before) * (2.0 / 3.0)
    is_curve = torch.as_tensor(t == CURVE)[:, None]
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
    dtype = torch.promote_types(segs[0].dtype, torch.float32) if not segs[0].is_floating_point() else segs[0].dtype
    S = max(1, max(s.shape[0] for s in segs))
    out, mask = [], torch.zeros(len(segs), S, dtype=torch.bool)
    for i, s in enumerate(segs):
        s = s.to(dtype).reshape(-1, 4, 2)
        mask[i, :s.shape[0]] = True
        out.append(torch.cat([s, s.new_zeros(S - s.shape[0], 4, 2)], dim=0))
    return torch.stack(out), mask


def render_tensor_glyphs(glyphs: Sequence, size: int = 64, **kwargs) -> torch.Tensor:
    """GlyphTensors → coverage (n, size, size) through ``rasterize`` (the differentiable
    counterpart of ``model.glyph.render_glyphs``)."""
    segs = [segments_from_tensor(g.types, g.args, g.pos)[0] for g in glyphs]
    if not segs:
        return torch.zeros(0, size, size)
    seg, mask = batch_segments(segs)
    return rasterize(seg, mask, size, **kwargs)


# ---------------------------------------------------------------------------- bench


def _dejavu_glyphs(path="/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"):
    from .fonts import open_font
    from .glyph import CHARS, encode

    face = open_font(path)[0]
    return [encode(face.outline(c), 200) for c in CHARS]


def bench_raster(repeats: int = 3) -> dict:
    """ms per glyph of forward + backward at 64² and 256², one glyph ('g') and a batch of
    the 52 letters of DejaVu Sans, eager and compiled (when this machine compiles), next
    to cairosvg's forward time per glyph; plus the mean |difference| from cairosvg."""
    from .glyph import CHARS, path_data, render

    glyphs = _dejavu_glyphs()
    segs = [segments_from_tensor(g.types, g.args, g.pos)[0] for g in glyphs]
    batch, mask = batch_segments(segs)
    one = segs[CHARS.index("g")][None]
    paths = [path_data(g) for g in glyphs]
    result = {"threads": torch.get_num_threads(), "segments": int(mask.sum()), "ms_per_glyph": {}}

    def timed(fn, n):
        fn()  # warm-up (and the compile, for the compiled mode)
        best = math.inf
        for _ in range(repeats):
            t0 = time.perf_counter()
            fn()
            best = min(best, time.perf_counter() - t0)
        return 1000.0 * best / n

    for size in (64, 256):
        ref = render(paths, size)
        with torch.no_grad():
            img = rasterize(batch, mask, size, compile=False)
        result[f"mean_abs_diff_{size}"] = round(float(np.abs(img.numpy() - ref).mean()), 5)
        row = {"cairosvg_forward": round(timed(lambda: render(paths, size), len(paths)), 3)}
        modes = [("eager", False), ("compiled", True)]
        for mode, comp in modes:
            for name, (x, m) in {"single": (one, None), "batch52": (batch, mask)}.items():
                def step(x=x, m=m):
                    x = x.clone().requires_grad_(True)
                    rasterize(x, m, size, compile=comp).sum().backward()
                try:
                    row[f"{mode}_{name}"] = round(timed(step, x.shape[0]), 3)
                except Exception as e:  # a compile failure must not lose the eager numbers
                    row[f"{mode}_{name}"] = f"failed: {type(e).__name__}"
            if comp and _compile_failed:
                row["compiled_note"] = "torch.compile failed here; the compiled rows ran eager"
        result["ms_per_glyph"][size] = row
    return result
