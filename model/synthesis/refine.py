"""Refinement (paper §3.8): candidate vector glyphs are pulled onto the synthesized image.

A candidate outline becomes a set of free points (on-curve points, shared where contours
close, and curve handles); lines are cubics whose handles sit at thirds of the line, so
they stay straight. The command types are fixed. Adam moves the points to lower the L1
between the differentiable rendering (``model.synthesis.raster``) and the target image, with a small
penalty against points drifting from where they started, against handles collapsing
onto their end points and against a curve's handles getting out of order along its chord
(``disorder``: how a nearly straight curve becomes a loop); after every step the smooth
nodes' handles are put back on their common tangent, an extremum's on its axis
(``model.synthesis.structure``). Coarse to fine:
most steps at a low resolution, the last ones at the target's. Afterwards skia-pathops
removes self-intersections and overlaps, keeping the fill.

The step counts and sizes a caller asks for are the stages' (``model.synthesis.stages``); the
learning rate and penalty weights are ``model.synthesis.settings``'. ``merge_ends`` tidies
the decoder's sampled contours before they enter the pool.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pathops
import torch

from model.outline.glyph import CURVE, LINE, OutlinePen, canonicalize, command_count, draw_outline
from model.synthesis import raster
from model.outline.turning import despeck
from model.synthesis.settings import DEFAULTS
from model.synthesis.structure import Projection, Structure




@dataclass
class Parametrised:
    points: np.ndarray  # (P, 2) canvas units
    segs: np.ndarray  # (S, 4) point indices: start, c1, c2, end; c1 = c2 = -1 for lines
    contour_of_seg: np.ndarray  # (S,)

    @property
    def n_segments(self):
        return len(self.segs)


def parametrise(outline) -> Parametrised:
    points, segs, owner = [], [], []
    for ci, (start, segments) in enumerate(outline):
        s_idx = len(points)
        points.append(start)
        cur = s_idx
        for k, (kind, c1, c2, p) in enumerate(segments):
            last = k == len(segments) - 1
            if kind == CURVE:
                points.append(c1)
                points.append(c2)
                i1, i2 = len(points) - 2, len(points) - 1
            else:
                i1 = i2 = -1
            if last:
                end = s_idx  # the contour closes on its own start: one shared point
            else:
                points.append(p)
                end = len(points) - 1
            segs.append((cur, i1, i2, end))
            owner.append(ci)
            cur = end
    return Parametrised(np.asarray(points, np.float32).reshape(-1, 2), np.asarray(segs, np.int64).reshape(-1, 4),
                        np.asarray(owner, np.int64))


def segments_from_points(points: torch.Tensor, segs: torch.Tensor) -> torch.Tensor:
    """(P, 2) points + (S, 4) indices → (S, 4, 2) cubic control points, differentiably."""
    a = points[segs[:, 0]]
    b = points[segs[:, 3]]
    line = segs[:, 1] < 0
    c1 = torch.where(line[:, None], a + (b - a) / 3, points[segs[:, 1].clamp(min=0)])
    c2 = torch.where(line[:, None], a + 2 * (b - a) / 3, points[segs[:, 2].clamp(min=0)])
    return torch.stack([a, c1, c2, b], 1)


def to_outline(par: Parametrised, points: np.ndarray):
    """Points back into an outline with the original structure."""
    outline = []
    for ci in np.unique(par.contour_of_seg):
        rows = par.segs[par.contour_of_seg == ci]
        start = tuple(map(float, points[rows[0, 0]]))
        segments = []
        for s, i1, i2, e in rows:
            end = tuple(map(float, points[e]))
            if i1 < 0:
                segments.append((LINE, None, None, end))
            else:
                segments.append((CURVE, tuple(map(float, points[i1])), tuple(map(float, points[i2])), end))
        outline.append((start, segments))
    return outline


def merge_ends(outline, tol: float = DEFAULTS.merge_tol):
    """Sampled contours rarely end exactly on their start: when the last end point is near
    the start, move it there (dropping the closing line the decoder added)."""
    out = []
    for start, segments in outline:
        segs = list(segments)
        if len(segs) >= 3 and segs[-1][0] == LINE:
            prev_end = segs[-2][3]
            if abs(prev_end[0] - start[0]) + abs(prev_end[1] - start[1]) < tol:
                k, c1, c2, _ = segs[-2]
                segs = segs[:-2] + [(k, c1, c2, start)]
        if len(segs) >= 2:
            out.append((start, segs))
    return out


def _samples(size: int) -> int:
    """Polyline points per cubic for the rasterizer at a size: 8 at 64² gives the same fits as
    16 (mean L1 0.01832 vs 0.01827 on 364 candidates) at 2.5× the speed, and at the fine stage's
    128² the same fonts (6 test fonts of corpus158, 158 glyphs: the letters' L1 to the truth
    0.03428 either way; ``docs/measurements.md``, "A 158-glyph font in 15 s"); the 256² measure keeps 16."""
    return 8 if size <= 128 else 16


def disorder(seg: torch.Tensor) -> torch.Tensor:
    """How far each cubic of (..., 4, 2) control points has its handles out of order along
    its chord: a first handle behind the start, a second beyond the end, or the two crossed
    (canvas units). Crossed handles are how a nearly straight curve becomes a loop or a kink."""
    p0, c1, c2, p3 = seg.unbind(-2)
    chord = p3 - p0
    length = chord.norm(dim=-1)
    u = chord / (length[..., None] + 1e-9)
    a1, a2 = ((c1 - p0) * u).sum(-1), ((c2 - p0) * u).sum(-1)
    return torch.relu(-a1) + torch.relu(a2 - length) + torch.relu(a1 - a2)


def refine_batch(outlines: list, targets: torch.Tensor, steps: tuple, sizes: tuple, lr: float = DEFAULTS.refine_lr,
                 drift: float = DEFAULTS.drift, handle: float = DEFAULTS.handle, keep_structure: bool = True,
                 measure: int | None = None, order: float = DEFAULTS.order_weight, end_lr: float = DEFAULTS.end_lr):
    """Refine several outlines at once against their target images (B, H, W) in [0, 1].
    ``keep_structure``: each outline's smooth nodes stay smooth and its extrema stay on their
    axis (``model.synthesis.structure``: the handles are projected back after every step).
    ``measure``: the size the L1 before and after is taken at (default: the last of ``sizes``).
    ``order``: the weight of a curve's handles getting out of order beyond how they started
    (``disorder``): a nearly straight curve pulled into a loop or a kink is a lump, not the
    image's shape. The step size falls linearly from ``lr`` to ``end_lr`` × ``lr``.

    Returns (refined outlines, final L1 per outline at that size, L1 before)."""
    measure = measure or sizes[-1]
    pars = [parametrise(o) for o in outlines]
    P = max(len(p.points) for p in pars)
    S = max(p.n_segments for p in pars)
    B = len(pars)
    pts0 = torch.zeros(B, P, 2)
    seg_idx = torch.zeros(B, S, 4, dtype=torch.long)
    seg_mask = torch.zeros(B, S, dtype=torch.bool)
    for b, p in enumerate(pars):
        pts0[b, :len(p.points)] = torch.from_numpy(p.points)
        seg_idx[b, :p.n_segments] = torch.from_numpy(p.segs).clamp(min=-1)
        seg_idx[b, p.n_segments:] = 0
        seg_mask[b, :p.n_segments] = True
    is_line = seg_idx[..., 1] < 0
    project = Projection([Structure.of(p) for p in pars], P) if keep_structure else None
    if project is not None:
        project(pts0)  # nearly smooth (rounded font units, a sample) becomes exactly smooth
    pts = pts0.clone().requires_grad_(True)
    opt = torch.optim.Adam([pts], lr=lr)
    total, done = sum(steps), 0
    curve = (seg_mask & ~is_line).float()

    def segments():
        flat = pts.reshape(-1, 2)
        offs = (torch.arange(B) * P)[:, None, None]
        idx = torch.where(seg_idx < 0, seg_idx, seg_idx + offs).reshape(-1, 4)
        return segments_from_points(flat, idx).view(B, S, 4, 2)

    def target_at(size):
        if targets.shape[-1] == size:
            return targets
        return torch.nn.functional.interpolate(targets[:, None], size=(size, size), mode="area")[:, 0]

    with torch.no_grad():
        seg = segments()
        last = raster.rasterize(seg, seg_mask, measure, samples=_samples(measure))
        before = (last - target_at(measure)).abs().mean((1, 2))
        order0 = disorder(seg)
    for n, size in zip(steps, sizes):
        tgt = target_at(size)
        for _ in range(n):
            seg = segments()
            img = raster.rasterize(seg, seg_mask, size, samples=_samples(size))
            l1 = (img - tgt).abs().mean((1, 2))
            move = ((pts - pts0) ** 2).sum(-1).mean(-1)
            # handles collapsing onto their end points make cusps: keep them ≥ ~1 px out
            h1 = (seg[:, :, 1] - seg[:, :, 0]).norm(dim=-1)
            h2 = (seg[:, :, 2] - seg[:, :, 3]).norm(dim=-1)
            collapse = ((torch.relu(1.0 / 256 - h1) + torch.relu(1.0 / 256 - h2)) * curve).sum(-1)
            lumps = (torch.relu(disorder(seg) - order0) * curve).sum(-1)
            loss = (l1 + drift * move + handle * collapse + order * lumps).sum()
            opt.zero_grad()
            loss.backward()
            for g in opt.param_groups:
                g["lr"] = lr * (1 - (1 - end_lr) * done / max(total - 1, 1))
            done += 1
            opt.step()
            if project is not None:
                project(pts)
    with torch.no_grad():
        last = raster.rasterize(segments(), seg_mask, measure, samples=_samples(measure))
        final = (last - target_at(measure)).abs().mean((1, 2))
    result = [to_outline(p, pts[b, :len(p.points)].detach().numpy()) for b, p in enumerate(pars)]
    return result, final.numpy(), before.numpy()


def remove_overlaps(outline, max_growth: float = DEFAULTS.max_growth):
    """Resolve self-intersections and overlapping contours with skia-pathops (nonzero fill
    kept), then back to a canonical outline, without the specks two crossing strokes cut off
    (``model.outline.turning.despeck``: parts and holes under 20 px at 256²; a thin serif
    pulled onto an image without it crosses its neighbour). Pathops splits curves where they
    cross; when that would grow the glyph past ``max_growth`` × its commands (+4), the refined
    outline is kept as it is (its fill is the same under nonzero; only the compactness
    differs). Falls back to the input if pathops fails."""
    try:
        path = pathops.Path()
        draw_outline(outline, path.getPen())
        path.simplify(fix_winding=True, keep_starting_points=False)
        pen = OutlinePen()
        path.draw(pen)
        result = canonicalize(despeck(pen.outline()))
        if not result or command_count(result) > max_growth * command_count(outline) + 4:
            return outline
        return result
    except Exception:
        return outline
