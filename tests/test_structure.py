"""Refinement keeps a drawing's structure (``model.synthesis.structure``): DejaVu Serif's
letters pulled onto DejaVu Sans Bold's images move a long way, and still every node that was
smooth stays smooth within 1° and every extremum keeps its horizontal or vertical tangent;
without the projection the same refinement bends them."""
import numpy as np
import pytest
import torch

from model.outline.fonts import open_font
from model.outline.glyph import path_data, render
from model.synthesis import refine
from model.synthesis.refine import parametrise, refine_batch
from model.synthesis.structure import Structure, angle, off_axis, tangent

SERIF = "/usr/share/fonts/truetype/dejavu/DejaVuSerif.ttf"
BOLD = "/usr/share/fonts/truetype/dejavu/DejaVuSans-Bold.ttf"
CHARS = "oSgaJ"


@pytest.fixture(scope="module")
def refined():
    serif, bold = open_font(SERIF)[0], open_font(BOLD)[0]
    start = [serif.outline(c) for c in CHARS]
    target = torch.from_numpy(render([path_data(bold.outline(c)) for c in CHARS], 256))
    kept, after, before = refine_batch(start, target, steps=(30, 20), sizes=(64, 128))
    free, after_free, _ = refine_batch(start, target, steps=(30, 20), sizes=(64, 128), keep_structure=False)
    return start, kept, free, after, before, after_free


def smooth_nodes(before, after=None) -> list:
    """For every smooth node of outline ``before`` (as ``Structure.of`` finds them): (degrees
    between its two tangents, its tangent's angle to the node's axis or None where it is no
    extremum), measured in ``after`` — the same outline refined (the same commands), by default
    ``before`` itself. What the tests hold refinement to."""
    par = parametrise(before)
    s = Structure.of(par)
    pts = par.points if after is None else parametrise(after).points
    out = []
    for p, hi, ho, axis in s.curves:
        t_in, t_out = pts[p] - pts[hi], pts[ho] - pts[p]
        out.append((angle(t_in, t_out), off_axis(tangent(t_in, t_out), axis) if axis else None))
    for p, h, q in s.lines:
        out.append((angle(pts[p] - pts[h], pts[q] - pts[p]), None))
    return out


def test_the_letters_have_smooth_nodes_and_extrema_to_keep():
    serif = open_font(SERIF)[0]
    for c in CHARS:
        s = Structure.of(parametrise(serif.outline(c)))
        nodes = smooth_nodes(serif.outline(c))
        assert len(s.curves) >= 4 and any(off is not None for _, off in nodes), c
        assert max(a for a, _ in nodes) <= 4.0, c


@pytest.mark.slow
def test_smooth_nodes_stay_smooth_and_extrema_on_their_axis(refined):
    start, kept, free, after, before, _ = refined
    assert (after < 0.75 * before).all(), (before, after)  # they did move onto the bold shapes
    for c, s, k in zip(CHARS, start, kept):
        nodes = smooth_nodes(s, k)
        assert max(a for a, _ in nodes) <= 1.0, (c, max(a for a, _ in nodes))
        assert max(off for _, off in nodes if off is not None) <= 0.5, c


@pytest.mark.slow
def test_without_the_projection_the_same_refinement_bends_them(refined):
    start, kept, free, after, _, after_free = refined
    worst = [max(a for a, _ in smooth_nodes(s, f)) for s, f in zip(start, free)]
    assert max(worst) > 2.0, worst
    # keeping the structure costs little fidelity
    assert float(np.mean(after)) <= float(np.mean(after_free)) * 1.25 + 0.002, (after, after_free)


def _disorder(outline) -> float:
    """The summed ``disorder`` of an outline's curves (handles out of order along the chord)."""
    from model.synthesis.refine import disorder, segments_from_points

    p = parametrise(outline)
    seg = segments_from_points(torch.from_numpy(p.points), torch.from_numpy(p.segs))
    return float((disorder(seg) * torch.from_numpy(p.segs[:, 1] >= 0)).sum())


@pytest.mark.slow
def test_curves_keep_their_handles_in_order_and_do_not_loop():
    """DejaVu Sans's a, g and Q pulled onto DejaVu Serif's images at 64² (the pool's first
    stage): without the order term their handles cross along the chord (how a nearly straight
    curve becomes a loop, which the outline's turning then counts); with it they stay in order,
    for the same L1."""
    from model.outline.turning import turning

    sans, serif = open_font("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf")[0], open_font(SERIF)[0]
    chars = "agQ"
    start = [sans.outline(c) for c in chars]
    assert sum(map(_disorder, start)) == 0.0
    target = torch.from_numpy(render([path_data(serif.outline(c)) for c in chars], 256))
    # steps twice the pipeline's and constant (its 64² stage when this term was made)
    loose, l1_loose, _ = refine_batch(start, target, steps=(20,), sizes=(64,), order=0.0, lr=0.004, end_lr=1.0)
    kept, l1_kept, _ = refine_batch(start, target, steps=(20,), sizes=(64,), lr=0.004, end_lr=1.0)
    assert sum(map(_disorder, loose)) > 0.05
    assert sum(map(_disorder, kept)) < 0.2 * sum(map(_disorder, loose))
    assert l1_kept.mean() < 1.1 * l1_loose.mean()
    assert sum(turning(o) for o in kept) < sum(turning(o) for o in loose)


def test_turning_is_the_inks_outline_however_the_contours_overlap():
    """An L drawn as one contour and as a stem over a bar (the way Sora draws its l) turn the
    same 3π (five convex corners and one concave); a square drawn twice over itself turns as one
    square, 2π; a real o, two rings, 4π."""
    from model.outline.glyph import LINE
    from model.outline.turning import turning

    def poly(*pts):
        return (pts[0], [(LINE, None, None, p) for p in pts[1:] + (pts[0],)])

    one = [poly((0.3, 0.2), (0.4, 0.2), (0.4, 0.7), (0.6, 0.7), (0.6, 0.8), (0.3, 0.8))]
    two = [poly((0.3, 0.2), (0.4, 0.2), (0.4, 0.8), (0.3, 0.8)), poly((0.3, 0.7), (0.6, 0.7), (0.6, 0.8), (0.3, 0.8))]
    assert turning(one) == pytest.approx(3 * np.pi, abs=0.05)
    assert turning(two) == pytest.approx(turning(one), abs=0.05)
    square = poly((0.2, 0.2), (0.8, 0.2), (0.8, 0.8), (0.2, 0.8))
    assert turning([square, square]) == pytest.approx(2 * np.pi, abs=0.05)
    o = open_font(SERIF)[0].outline("o")
    assert turning(o) == pytest.approx(4 * np.pi, abs=0.1)  # two rings


@pytest.mark.slow
@pytest.mark.parametrize("path", [SERIF, "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"])
def test_an_outline_refined_toward_its_own_image_stays_as_it_is(path):
    """A finished design refined toward its own rendering (the pipeline's 64² stage) has
    nothing to gain: its L1 does not grow and its outline turns as it did (within 2 %). With
    the optimiser's steps a constant quarter pixel at 64² (lr 0.004, no decay) the points
    jitter around the fit: L1 0.0028 → 0.0048 and 1–4 % more turning on these letters."""
    from model.outline.turning import turning
    from model.synthesis.settings import DEFAULTS

    face = open_font(path)[0]
    start = [face.outline(c) for c in "aegkRSWQ"]
    target = torch.from_numpy(render([path_data(o) for o in start], 256))
    kept, after, before = refine_batch(start, target, DEFAULTS.coarse_steps, DEFAULTS.coarse_sizes)
    assert after.mean() <= before.mean(), (before.mean(), after.mean())
    change = np.mean([abs(np.log(turning(o) / turning(s))) for o, s in zip(kept, start)])
    assert change < 0.02, change


def test_overlap_removal_drops_the_specks_crossing_strokes_cut_off():
    """A refined outline whose thin serif crossed its neighbour leaves slivers of a few pixels
    after the overlaps are removed: each one turns 2π more. ``remove_overlaps`` drops parts and
    holes under 20 px at 256² (``despeck``); an i's dot (60 px) and its counter-sized hole stay;
    the turning of the ink without specks is the stem's and dot's alone."""
    from model.outline.glyph import LINE, signed_area
    from model.outline.turning import SPECK_AREA, turning
    from model.synthesis.refine import remove_overlaps

    def box(x0, y0, x1, y1):
        return ((x0, y0), [(LINE, None, None, p) for p in ((x1, y0), (x1, y1), (x0, y1), (x0, y0))])

    px = 1 / 256
    stem, dot = box(0.45, 0.40, 0.55, 0.80), box(0.47, 0.25, 0.47 + 8 * px, 0.25 + 7.5 * px)
    sliver, crumb = box(0.56, 0.60, 0.56 + 6 * px, 0.60 + 0.5 * px), box(0.30, 0.50, 0.30 + px, 0.50 + 2 * px)
    hole = box(0.48, 0.50, 0.48 + 5 * px, 0.50 + 5 * px)  # 25 px, drawn the other way round: a counter
    hole = (hole[0], [(LINE, None, None, p) for p in ((0.48, 0.50 + 5 * px), (0.48 + 5 * px, 0.50 + 5 * px),
                                                      (0.48 + 5 * px, 0.50), (0.48, 0.50))])
    out = remove_overlaps([stem, dot, sliver, crumb, hole])
    areas = sorted(round(abs(signed_area(c)) / px ** 2) for c in out)
    assert areas == [25, 60, 2621], areas
    assert SPECK_AREA == pytest.approx(20 * px ** 2)
    assert turning([stem, dot, sliver, crumb, hole]) == pytest.approx(turning(out) + 4 * np.pi, abs=0.05)
    assert turning([stem, dot, sliver, crumb, hole], SPECK_AREA) == pytest.approx(turning(out), abs=0.01)
