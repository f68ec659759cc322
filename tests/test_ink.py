"""Each letter's weight from the fonts that lent it (``model.synthesis.ink``), on the shipped
studio with DejaVu Sans's A B a b as references: the prediction, the offset that gives a glyph
its ink, and the pipeline's use of both."""
from dataclasses import replace

import numpy as np
import pytest

from model.outline.glyph import path_data, render, render_outlines
from model.outline.fonts import open_font
from model.outline.offset import to_area
from model.synthesis import ink
from model.synthesis.letter_check import topology
from model.synthesis.settings import DEFAULTS
from model.synthesis.studio import Design, Studio


@pytest.fixture(scope="module")
def made(dejavu_sans):
    studio = Studio()
    refs = studio.references_from_font(dejavu_sans, "ABab")
    z = studio.encode(refs)
    s = replace(DEFAULTS, samples=2, ink_match=0.0)
    return studio, refs, z, studio.make_font(Design(z, refs, "", {}), s)


def _ink(outline) -> float:
    return float(render_outlines([outline], 64).sum())


def test_an_offset_gives_a_glyph_the_ink_asked(dejavu_sans):
    o = open_font(dejavu_sans)[0].outline("o")
    for ratio in (0.8, 1.25):
        moved = to_area(o, ratio, 3)
        assert abs(_ink(moved) / _ink(o) - ratio) < 0.03, ratio
        assert topology(render([path_data(moved)], 256)[0]) == topology(render([path_data(o)], 256)[0])


def test_letters_move_toward_the_ink_their_lenders_predict(made):
    studio, refs, z, res = made
    assert ink.matched(res.brief, studio.library, res.final, set(res.kept)) == {}  # off in this brief
    brief = replace(res.brief, settings=replace(res.brief.settings, ink_match=1.0))
    chars = [c for c in res.final if res.final[c] and c not in res.kept]
    want = dict(zip(chars, ink.predicted(brief, studio.library, chars)))
    moved = ink.matched(brief, studio.library, res.final, set(res.kept))
    assert len(moved) > 10 and not set(moved) & set(res.kept)  # the references stay as given
    before = np.mean([abs(np.log(_ink(res.final[c]) / want[c])) for c in moved])
    after = np.mean([abs(np.log(_ink(moved[c]) / want[c])) for c in moved])
    assert after < 0.3 * before, (before, after)
    for c, g in moved.items():  # parts and holes as they were
        assert topology(render([path_data(g)], 256)[0]) == topology(render([path_data(res.final[c])], 256)[0]), c


def test_the_pipeline_moves_the_refined_letters_when_asked(made):
    studio, refs, z, res = made
    again = studio.make_font(Design(z, refs, "", {}), replace(DEFAULTS, samples=2, ink_match=1.0))
    changed = [c for c in again.final if c not in again.kept and again.final[c] != res.final[c]]
    assert len(changed) > 10 and all(again.final[c] == res.final[c] for c in again.kept)
    assert set(changed) <= set(again.weighted) and res.weighted == []


def test_without_the_fonts_outlines_the_refined_font_is_made_and_nothing_moves(made):
    """A studio without the nearest-font asset (the outlines the prediction reads) refines as
    before: no lenders, no move, no error."""
    studio, refs, z, _ = made
    bare = Studio(nearest=None)
    res = bare.make_font(Design(z, refs, "", {}), replace(DEFAULTS, samples=2, ink_match=1.0))
    assert res.refined and all(res.final[c] for c in res.final if c not in refs.chars)
    assert ink.matched(res.brief, bare.library, res.final, set(res.kept)) == {}


def test_each_move_takes_the_first_share_of_the_ladder_that_keeps_the_glyph(made):
    """``ink_shares``: a share of 0.25 alone moves every glyph a quarter of the way (in log ink)
    that a share of 1.0 would; no share at all moves nothing; a ladder moves at least the
    glyphs its first rung does."""
    studio, refs, z, res = made
    skip = set(res.kept)

    def moved(shares):
        s = replace(res.brief.settings, ink_match=1.0, ink_shares=shares)
        return ink.matched(replace(res.brief, settings=s), studio.library, res.final, skip)

    full, quarter, ladder = moved((1.0,)), moved((0.25,)), moved((1.0, 0.5, 0.25))
    assert moved(()) == {} and len(full) > 10 and set(full) <= set(ladder)
    both = [c for c in full if c in quarter]
    assert len(both) > 10
    ratio = [np.log(_ink(quarter[c]) / _ink(res.final[c])) / np.log(_ink(full[c]) / _ink(res.final[c]))
             for c in both if abs(np.log(_ink(full[c]) / _ink(res.final[c]))) > 0.05]
    assert len(ratio) > 5 and abs(np.median(ratio) - 0.25) < 0.08, ratio


def test_a_move_that_folds_a_contour_over_is_refused(made, dejavu_sans):
    """``ink._folded``: the share of a glyph's ink its windings miscount — none in a font's own
    glyphs, all of a figure eight, some in a thin k made half as heavy (the offset turns its
    crotch over); with ``ink_fold`` 0 no accepted move adds any."""
    from model.outline.glyph import LINE
    eight = [((0.0, 0.0), [(LINE, None, None, p) for p in ((10.0, 10.0), (10.0, 0.0), (0.0, 10.0), (0.0, 0.0))])]
    assert ink._folded(eight) == pytest.approx(1.0)
    sans = open_font(dejavu_sans)[0]
    assert all(ink._folded(sans.outline(c)) < 1e-6 for c in "aegkBR&")
    thin = open_font(dejavu_sans.replace("DejaVuSans.ttf", "DejaVuSans-ExtraLight.ttf"))[0].outline("k")
    assert ink._folded(to_area(thin, 0.5, 3)) > 0.003
    studio, refs, z, res = made
    s = replace(res.brief.settings, ink_match=1.0)
    free = ink.matched(replace(res.brief, settings=s), studio.library, res.final, set(res.kept))
    kept = ink.matched(replace(res.brief, settings=replace(s, ink_fold=0.0)), studio.library, res.final, set(res.kept))
    assert len(kept) > 10 and set(kept) <= set(free)
    assert all(ink._folded(g) <= ink._folded(res.final[c]) + 1e-9 for c, g in kept.items())
