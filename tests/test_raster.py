"""The differentiable rasterizer: agreement with cairosvg on real glyphs, gradients against
finite differences, the nonzero fill rule, padding, and the command-tensor conversion."""
import numpy as np
import pytest
import torch

from model.outline.fonts import open_font
from model.outline.glyph import CHARS, CURVE, END, LINE, MOVE, GlyphTensor, encode, path_data, render
from model.synthesis.raster import (DEFAULT_SOFTNESS, batch_segments, rasterize, render_tensor_glyphs,
                          segments_from_tensor)


@pytest.fixture(autouse=True)
def eager(monkeypatch):
    # eager whatever the environment says: a first torch.compile costs ~20 s on 2 cores,
    # and the kernels compute the same either way
    monkeypatch.setenv("RASTER_COMPILE", "0")


def _letters(path):
    face = open_font(path)[0]
    return [encode(face.outline(c), 200) for c in CHARS]


@pytest.fixture(scope="module")
def sans_letters(dejavu_sans):
    return _letters(dejavu_sans)


def _line(p, q):
    p, q = np.asarray(p, float), np.asarray(q, float)
    return [p, p + (q - p) / 3, p + 2 * (q - p) / 3, q]


def polygon(*points):
    """Closed polygon as (S, 4, 2) cubic segments."""
    pts = list(points) + [points[0]]
    return torch.tensor(np.array([_line(p, q) for p, q in zip(pts[:-1], pts[1:])]), dtype=torch.float32)


def square(x0, y0, x1, y1, clockwise=True):
    pts = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]  # clockwise on screen (y down)
    return polygon(*(pts if clockwise else pts[::-1]))


def cairo(d, size):
    return render([d], size)[0]


def cairo_diff(segs, d, size=256):
    """Mean |diff| from cairo, at 256² where an axis-aligned edge costs the sigmoid least
    (at 64² an edge on a straight pixel row is the sigmoid's worst case, ~0.03 a pixel)."""
    with torch.no_grad():
        return float(np.abs(rasterize(segs, size=size).numpy() - cairo(d, size)).mean())


def square_d(x0, y0, x1, y1, clockwise=True):
    pts = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
    if not clockwise:
        pts = pts[::-1]
    return "M" + " L".join(f"{x} {y}" for x, y in pts) + " Z"


# ------------------------------------------------------------------ against cairosvg

# measured (softness 0.18 px): Sans 0.00054 mean / 0.00096 worst at 256², 0.0024 / 0.0042
# at 64²; Serif 0.00067 / 0.0011 at 256², 0.0030 / 0.0049 at 64². At 64² a larger share
# of pixels sits on an edge, where a sigmoid of the distance is not the box-filtered area.
BOUNDS = {256: (0.002, 0.003), 64: (0.0035, 0.006)}


@pytest.mark.parametrize("size", [256, 64])
@pytest.mark.parametrize("font", ["dejavu_sans", "dejavu_serif"])
def test_matches_cairo_on_all_letters(font, size, request):
    glyphs = _letters(request.getfixturevalue(font))
    ref = render([path_data(g) for g in glyphs], size)
    with torch.no_grad():
        img = render_tensor_glyphs(glyphs, size).numpy()
    assert img.shape == ref.shape and img.min() >= 0 and img.max() <= 1
    err = np.abs(img - ref).mean(axis=(1, 2))
    mean_bound, worst_bound = BOUNDS[size]
    assert err.mean() <= mean_bound, f"mean |diff| {err.mean():.5f}"
    assert err.max() <= worst_bound, f"worst glyph {CHARS[err.argmax()]}: {err.max():.5f}"


def test_square_is_pixel_exact_away_from_its_edges():
    size = 64
    img = rasterize(square(0.25, 0.25, 0.75, 0.75), size=size).detach().numpy()
    c = (np.arange(size) + 0.5) / size
    x, y = c[None, :], c[:, None]
    ox = np.maximum(np.maximum(0.25 - x, x - 0.75), 0)
    oy = np.maximum(np.maximum(0.25 - y, y - 0.75), 0)
    inside = (ox == 0) & (oy == 0)
    # distance of each pixel centre from the square's boundary, in pixels
    dist = np.where(inside, np.minimum(np.minimum(x - 0.25, 0.75 - x), np.minimum(y - 0.25, 0.75 - y)),
                    np.hypot(ox, oy)) * size
    far = dist > 3
    assert (img[far & inside] == 1).all() and (img[far & ~inside] == 0).all()
    assert cairo_diff(square(0.23, 0.27, 0.71, 0.76), square_d(0.23, 0.27, 0.71, 0.76)) < 0.001
    # the first pixel row inside the top edge is half a pixel in: sigmoid(0.5 / softness)
    assert img[16, 32] == pytest.approx(1 / (1 + np.exp(-0.5 / DEFAULT_SOFTNESS)), abs=1e-5)


# ------------------------------------------------------------------------ fill rule


def test_orientation_of_a_single_contour_does_not_matter():
    cw, ccw = square(0.2, 0.3, 0.7, 0.6), square(0.2, 0.3, 0.7, 0.6, clockwise=False)
    assert torch.allclose(rasterize(cw, size=64), rasterize(ccw, size=64), atol=1e-6)


def test_counter_contour_makes_a_hole_only_when_opposite():
    size = 64
    outer, d_outer = square(0.2, 0.2, 0.8, 0.8), square_d(0.2, 0.2, 0.8, 0.8)
    alone = rasterize(outer, size=size)
    for clockwise, hole in ((False, True), (True, False)):
        inner = square(0.4, 0.4, 0.6, 0.6, clockwise=clockwise)
        img = rasterize(torch.cat([outer, inner]), size=size)
        centre = img[29:35, 29:35]
        d = d_outer + " " + square_d(0.4, 0.4, 0.6, 0.6, clockwise=clockwise)
        assert cairo_diff(torch.cat([outer, inner]), d) < 0.001
        if hole:
            assert (centre == 0).all()
        else:
            assert (centre == 1).all()
            # the inner contour has ink on both sides: it draws no edge at all
            assert torch.allclose(img, alone, atol=1e-5)  # float rounding differs by CPU (2.7e-6 seen)


def test_overlapping_contours_leave_no_seam():
    size = 64
    a, b = square(0.2, 0.2, 0.6, 0.6), square(0.4, 0.4, 0.8, 0.8)
    img = rasterize(torch.cat([a, b]), size=size)
    d = square_d(0.2, 0.2, 0.6, 0.6) + " " + square_d(0.4, 0.4, 0.8, 0.8)
    assert cairo_diff(torch.cat([a, b]), d) < 0.001
    # pixels along the other square's edges inside the union are fully inked
    assert (img[30:35, 30:35] == 1).all()


# --------------------------------------------------------------- padding and batches


def test_padding_has_no_effect(sans_letters):
    segs = [segments_from_tensor(g.types, g.args, g.pos)[0] for g in sans_letters[:8]]
    batch, mask = batch_segments(segs)
    assert mask.sum() == sum(len(s) for s in segs) and mask.shape[1] == max(len(s) for s in segs)
    batch = batch.clone()
    batch[~mask] = torch.rand(int((~mask).sum()), 4, 2) * 2 - 0.5  # garbage in the padding
    batch.requires_grad_(True)
    img = rasterize(batch, mask, size=64)
    for i, s in enumerate(segs):
        assert torch.allclose(img[i], rasterize(s, size=64), atol=1e-6), CHARS[i]
    (img * torch.rand_like(img)).sum().backward()
    assert (batch.grad[~mask] == 0).all() and batch.grad[mask].abs().sum() > 0


def test_empty_glyph_renders_zero():
    empty = GlyphTensor(np.full(5, END, np.int8), np.zeros((5, 6), np.float32))
    segs, n = segments_from_tensor(empty.types, empty.args)
    assert n == 0 and segs.shape == (0, 4, 2)
    batch, mask = batch_segments([segs, square(0.1, 0.1, 0.3, 0.3)])
    batch.requires_grad_(True)
    img = rasterize(batch, mask, size=64)
    assert (img[0] == 0).all() and img[1].sum() > 0
    img.sum().backward()  # an empty glyph still has a graph
    assert (rasterize(batch[:1], torch.zeros(1, batch.shape[1], dtype=torch.bool), size=32) == 0).all()


# ------------------------------------------------------------------------ gradients


def test_gradients_match_central_differences(sans_letters):
    # float64 makes central differences trustworthy: truncation is O(h²) and rounding
    # ~ eps·|L|/h ≈ 1e-16·50/1e-7 = 5e-8 against gradients of order 1–100; measured, the
    # two agree to ~1e-9 relative (median over all coordinates of 'o', 'A', 's'), 1e-5
    # leaves room. The loss is only piecewise smooth: where a pixel sits exactly on a
    # medial axis (two edges at the same distance) or where a contour's start point is
    # moved apart from its end (the same point, twice), the one-sided derivatives differ
    # and the analytic one is one of them; the points checked are on-curve points inside
    # a contour and control points.
    g = sans_letters[CHARS.index("o")]
    types = g.types
    pos = torch.tensor(g.pos, dtype=torch.float64, requires_grad=True)
    args = torch.tensor(g.args, dtype=torch.float64, requires_grad=True)
    weight = torch.rand(64, 64, generator=torch.Generator().manual_seed(0), dtype=torch.float64)

    def loss(p, a):
        segs, _ = segments_from_tensor(types, a, p)
        return (rasterize(segs, size=64) * weight).sum()

    loss(pos, args).backward()
    interior = [i for i in range(g.length - 1) if types[i] == CURVE and types[i + 1] == CURVE]
    curves = [i for i in range(g.length) if types[i] == CURVE]
    checks = [(pos, (interior[0], 0)), (pos, (interior[-1], 1)),
              (args, (curves[1], 0)), (args, (curves[-2], 3))]
    h = 1e-7
    for tensor, idx in checks:
        with torch.no_grad():
            plus, minus = tensor.detach().clone(), tensor.detach().clone()
            plus[idx] += h
            minus[idx] -= h
            if tensor is pos:
                fd = (loss(plus, args.detach()) - loss(minus, args.detach())) / (2 * h)
            else:
                fd = (loss(pos.detach(), plus) - loss(pos.detach(), minus)) / (2 * h)
        grad = float(tensor.grad[idx])
        assert abs(grad) > 0.1, idx
        assert grad == pytest.approx(float(fd), rel=1e-5), idx


# ----------------------------------------------------------------------- conversion


def test_segments_from_tensor_follows_the_pen(sans_letters):
    g = sans_letters[CHARS.index("B")]
    with_pos, n = segments_from_tensor(g.types, g.args, g.pos)
    # every row but the moves is one segment: encoded contours close exactly
    assert n == int(((g.types == LINE) | (g.types == CURVE)).sum())
    # by summation the pen drifts by rounding, so a contour may get a ~1e-7 closing line;
    # always_close gives both the same layout to compare
    a, _ = segments_from_tensor(g.types, g.args, g.pos, always_close=True)
    b, _ = segments_from_tensor(g.types, g.args, always_close=True)
    assert torch.allclose(a, b, atol=1e-5)
    assert (with_pos[1:, 0] == with_pos[:-1, 3]).sum() >= n - 3  # continuity inside contours
    rows = [i for i in range(g.length) if g.types[i] == LINE]
    k = [i for i in range(g.length) if g.types[i] != MOVE].index(rows[0])
    p0, c1, c2, p1 = with_pos[k]
    assert torch.allclose(c1, p0 + (p1 - p0) / 3) and torch.allclose(c2, p0 + 2 * (p1 - p0) / 3)
    # always_close: one (here zero-length) closing line per contour, so S depends on types only
    _, m = segments_from_tensor(g.types, g.args, g.pos, always_close=True)
    assert m == n + int((g.types == MOVE).sum())


def test_open_contour_is_closed_like_cairo_closes_it():
    # model output: a move, two lines, no way back, then a drawing command before any move
    types = np.array([LINE, MOVE, LINE, LINE, END, END], np.int8)
    args = np.zeros((6, 6), np.float32)
    args[0, 4:] = (0.1, 0.1)
    args[1, 4:] = (0.1, 0.0)   # move to (0.2, 0.1)
    args[2, 4:] = (0.6, 0.2)   # (0.8, 0.3)
    args[3, 4:] = (-0.4, 0.5)  # (0.4, 0.8)
    g = GlyphTensor(types, args)
    segs, n = segments_from_tensor(g.types, g.args)
    # the first line (from the pen at the origin) is a degenerate contour: line + closing
    assert n == 5
    assert torch.allclose(segs[-1, 0], torch.tensor([0.4, 0.8]))  # the closing line
    assert torch.allclose(segs[-1, 3], torch.tensor([0.2, 0.1]))
    img = render_tensor_glyphs([g], 64)[0].numpy()
    assert np.abs(img - cairo(path_data(g), 64)).mean() < 0.003
