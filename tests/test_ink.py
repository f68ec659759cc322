"""Each letter's weight from the fonts that lent it (``model.synthesis.ink``), on the shipped
studio with DejaVu Sans's A B a b as references: the prediction, the offset that gives a glyph
its ink, and the pipeline's use of both."""
from dataclasses import replace

import numpy as np
import pytest

from conftest import find_font
from model.outline.glyph import OutlinePen, path_data, render, render_outlines
from model.outline.fonts import open_font
from model.outline.offset import stroke_width, to_area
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
    brief = replace(res.brief, settings=replace(res.brief.settings, ink_match=1.0, ink_match_beyond=1.0))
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
        s = replace(res.brief.settings, ink_match=1.0, ink_shares=shares, ink_fold=1.0)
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
    s = replace(res.brief.settings, ink_match=1.0, ink_fold=1.0)
    free = ink.matched(replace(res.brief, settings=s), studio.library, res.final, set(res.kept))
    kept = ink.matched(replace(res.brief, settings=replace(s, ink_fold=0.0)), studio.library, res.final, set(res.kept))
    assert len(kept) > 10 and set(kept) <= set(free)
    assert all(ink._folded(g) <= ink._folded(res.final[c]) + 1e-9 for c, g in kept.items())


def test_the_library_draws_every_fonts_glyph_of_a_character_once(made):
    """``Library.images``: row i is style-map font i's own glyph at the size asked (blank where
    the font lacks it), the same array on the second ask."""
    studio = made[0]
    lib = studio.library
    img = lib.images("g", 64)
    assert img.shape == (len(lib.style_map.meta), 64, 64) and img.dtype == np.uint8
    assert lib.images("g", 64) is img
    for i in (0, 17, len(img) - 1):
        row = lib.row(i)
        own = render_outlines([lib.glyph(row, "g")], 64)[0] if lib.has(row, "g") else np.zeros((64, 64))
        assert np.abs(img[i] / 255.0 - own).max() <= 0.5 / 255 + 1e-6
    lacking = [i for i in range(len(img)) if not lib.has(lib.row(i), "g")]
    assert all(not img[i].any() for i in lacking)


def test_lenders_are_the_fonts_whose_references_look_most_alike(made):
    """``ink_lenders_from``: "library" looks over every font by its own A B a b against the
    references (DejaVu Sans's: a Vera of the library comes first, nearer than the retrieval's
    first), in rising distance, no other font nearer; "ranking" is the retrieval's order, the one
    the glyphs beyond the letters are predicted from either way."""
    studio, refs, z, res = made
    lib = studio.library
    k = DEFAULTS.ink_lenders * DEFAULTS.ink_lender_search
    near = ink.lenders(replace(res.brief, settings=replace(res.brief.settings, ink_lenders_from="library")), lib)
    assert len(near) == k
    mine = render_outlines([refs.outlines[c] for c in "ABab"], 64)

    def far(i):
        return float(np.abs(render_outlines([lib.glyph(lib.row(i), c) for c in "ABab"], 64) - mine).mean())

    apart = [far(i) for i in near]
    assert apart[0] < 0.005 and all(a <= b + 1e-4 for a, b in zip(apart, apart[1:])), apart
    ranked = ink.lenders(replace(res.brief, settings=replace(res.brief.settings, ink_lenders_from="ranking")), lib)
    assert list(ranked) == list(res.brief.ranking.nearest(k)[0])
    assert apart[0] <= far(ranked[0]) + 1e-4
    others = np.setdiff1d(np.arange(len(lib.style_map.meta)), near)
    every = [i for i in np.random.default_rng(0).choice(others, 300, replace=False)
             if all(lib.has(lib.row(i), c) for c in "ABab")]
    assert len(every) > 250 and min(far(i) for i in every) >= apart[-1] - 1e-4  # none of the others nearer
    # the letters' predictions come from these lenders, the rest's from the ranking either way
    chars = [c for c in res.final if res.final[c] and c not in res.kept]
    look = ink.predicted(replace(res.brief, settings=replace(res.brief.settings, ink_lenders_from="library")), lib, chars)
    rank = ink.predicted(replace(res.brief, settings=replace(res.brief.settings, ink_lenders_from="ranking")), lib, chars)
    letters = np.array([c.isalpha() for c in chars])
    assert np.array_equal(look[~letters], rank[~letters], equal_nan=True) and (~letters).sum() > 20
    assert np.mean(look[letters] != rank[letters]) > 0.2  # (the two agree on many of a Vera clone's)


def test_a_letter_far_off_its_prediction_moves_nearly_all_the_way():
    """``ink_leave``: at most that much of a gap is left undone; within it, ``ink_match`` of
    the gap is moved for a letter lighter than its prediction, ``ink_thin`` for one heavier
    (``ink_match_beyond`` either way for a glyph that is not a letter); the default leaves the
    share alone."""
    s = replace(DEFAULTS, ink_match=0.5, ink_thin=0.5, ink_leave=0.02)
    assert ink._step(0.3, s) == pytest.approx(0.28) and ink._step(-0.3, s) == pytest.approx(-0.28)
    assert ink._step(0.02, s) == pytest.approx(0.01)
    assert ink._step(0.3, replace(DEFAULTS, ink_match=0.5)) == 0.15
    apart = replace(DEFAULTS, ink_match=0.8, ink_match_beyond=0.25)
    assert ink._step(0.2, apart) == pytest.approx(0.16) and ink._step(0.2, apart, letter=False) == pytest.approx(0.05)
    thin = replace(DEFAULTS, ink_match=0.6, ink_thin=1.0, ink_match_beyond=0.5)
    assert ink._step(0.2, thin) == pytest.approx(0.12) and ink._step(-0.2, thin) == pytest.approx(-0.2)
    assert ink._step(-0.2, thin, letter=False) == pytest.approx(-0.1)
    # a lighter letter's share by its stroke width: ink_match at ink_stroke, × (ink_stroke / w) ** ½
    # within [ink_match_least, 1]; a heavier one is thinned by ink_thin whatever its width
    wide = replace(thin, ink_stroke=0.06, ink_stroke_power=0.5, ink_match_least=0.4)
    assert ink._step(0.2, wide, width=0.06) == pytest.approx(0.12)
    assert ink._step(0.2, wide, width=0.06 / 2.25) == pytest.approx(0.2 * 0.9)
    assert ink._step(0.2, wide, width=0.06 / 16) == pytest.approx(0.2)  # all of it, no more
    assert ink._step(0.2, wide, width=0.06 * 16) == pytest.approx(0.08)  # at least 0.4 of it
    assert ink._step(-0.2, wide, width=0.06 / 16) == ink._step(-0.2, wide, width=0.06 * 16) == pytest.approx(-0.2)
    assert ink._step(0.2, replace(wide, ink_stroke_power=0.0), width=0.01) == pytest.approx(0.12)


def test_a_stroke_width_is_twice_the_area_over_the_length(dejavu_sans):
    """``stroke_width``: a w × h bar gives w h / (w + h), a long thin one nearly w — a bar built
    here, and DejaVu Sans's and Sans Bold's l (bars of their stems' widths, the bold's twice as
    wide at the same height)."""
    pen = OutlinePen()
    for x, y in ((0.4, 0.2), (0.43, 0.2), (0.43, 0.8), (0.4, 0.8)):
        (pen.lineTo if x != 0.4 or y != 0.2 else pen.moveTo)((x, y))
    pen.closePath()
    assert stroke_width(pen.outline()) == pytest.approx(0.03 * 0.6 / 0.63, rel=1e-6)
    assert stroke_width([]) == 0.0
    widths = []
    for path in (dejavu_sans, find_font("DejaVuSans-Bold.ttf")):
        bar = open_font(path)[0].outline("l")
        (x0, y0), (x1, y1) = np.min([p[3] for p in bar[0][1]], 0), np.max([p[3] for p in bar[0][1]], 0)
        w, h = x1 - x0, y1 - y0
        assert len(bar) == 1 and stroke_width(bar) == pytest.approx(w * h / (w + h), rel=1e-6)
        widths.append(w)
    assert 1.8 < widths[1] / widths[0] < 2.1


def test_digits_and_symbols_move_by_their_own_share(made):
    """In ``matched``: with ``ink_match_beyond`` 0 only letters move; the digits and symbols a
    share of 1 moves are left as they were."""
    studio, refs, z, res = made
    skip = set(res.kept)
    s = replace(res.brief.settings, ink_match=1.0)
    every = ink.matched(replace(res.brief, settings=replace(s, ink_match_beyond=1.0)), studio.library, res.final, skip)
    letters = ink.matched(replace(res.brief, settings=replace(s, ink_match_beyond=0.0)), studio.library, res.final, skip)
    beyond = [c for c in every if not c.isalpha()]
    assert len(beyond) > 5 and not any(not c.isalpha() for c in letters)
    assert {c for c in every if c.isalpha()} == set(letters)
