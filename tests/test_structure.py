"""Refinement keeps a drawing's structure (``model.synthesis.structure``): DejaVu Serif's
letters pulled onto DejaVu Sans Bold's images move a long way, and still every node that was
smooth stays smooth within 1° and every extremum keeps its horizontal or vertical tangent;
without the projection the same refinement bends them."""
import numpy as np
import pytest
import torch

from model.outline.fonts import open_font
from model.outline.glyph import path_data, render
from model.synthesis.refine import parametrise, refine_batch, smooth_nodes
from model.synthesis.structure import Structure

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


def test_the_letters_have_smooth_nodes_and_extrema_to_keep():
    serif = open_font(SERIF)[0]
    for c in CHARS:
        s = Structure.of(parametrise(serif.outline(c)))
        nodes = smooth_nodes(serif.outline(c))
        assert len(s.curves) >= 4 and any(off is not None for _, off in nodes), c
        assert max(a for a, _ in nodes) <= 4.0, c


def test_smooth_nodes_stay_smooth_and_extrema_on_their_axis(refined):
    start, kept, free, after, before, _ = refined
    assert (after < 0.75 * before).all(), (before, after)  # they did move onto the bold shapes
    for c, s, k in zip(CHARS, start, kept):
        nodes = smooth_nodes(s, k)
        assert max(a for a, _ in nodes) <= 1.0, (c, max(a for a, _ in nodes))
        assert max(off for _, off in nodes if off is not None) <= 0.5, c


def test_without_the_projection_the_same_refinement_bends_them(refined):
    start, kept, free, after, _, after_free = refined
    worst = [max(a for a, _ in smooth_nodes(s, f)) for s, f in zip(start, free)]
    assert max(worst) > 2.0, worst
    # keeping the structure costs little fidelity
    assert float(np.mean(after)) <= float(np.mean(after_free)) * 1.25 + 0.002, (after, after_free)
