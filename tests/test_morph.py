"""Interpolation between two fonts' outlines (issue 28, item 4): glyphs made point-compatible
(``model.outline.morph``) and the font between two fonts made of them (``model.synthesis.ends``,
the ``blend`` source) — at λ = 0 and 1 the fonts themselves, continuous and monotonic between,
never a third font's glyphs. Real fonts: DejaVu Sans and Serif, and fonts built with FontBuilder."""
import json

import numpy as np
import pytest

from model.outline import morph
from model.outline.fonts import open_font
from model.outline.glyph import LINE, canonicalize, command_count, path_data, render
from model.synthesis import fontmeta
from model.synthesis.settings import DEFAULTS
from model.synthesis.studio import Studio

LETTERS = "AHOSabegnoRQ"


def _images(outlines, size=64) -> np.ndarray:
    return render([path_data(o) for o in outlines], size)


@pytest.fixture(scope="module")
def pair(dejavu_sans, dejavu_serif):
    a, b = open_font(dejavu_sans)[0], open_font(dejavu_serif)[0]
    return {c: (a.outline(c), b.outline(c)) for c in LETTERS}


def test_the_ends_are_the_fonts_and_the_steps_between_are_even_and_monotonic(pair):
    ts = np.linspace(0, 1, 11)
    steps = []
    for c, (a, b) in pair.items():
        m = morph.match(a, b)
        assert m is not None, f"{c}: DejaVu Sans and Serif's {c} are made compatible"
        steps.append(_images([m.at(t) for t in ts]))
        ia, ib = _images([a, b])
        # the same curves with points added: the same pixels but for the rounding of
        # the written coordinates at an edge or two (the two fonts are ~0.04 apart)
        for got, want in ((steps[-1][0], ia), (steps[-1][-1], ib)):
            assert np.abs(got - want).max() < 0.1 and np.abs(got - want).mean() < 5e-4, c
    img = np.stack(steps, 1)  # (step, letter, h, w)
    ia, ib = img[0], img[-1]
    to_a = np.array([np.abs(x - ia).mean() for x in img])
    to_b = np.array([np.abs(x - ib).mean() for x in img])
    assert (np.diff(to_a) > 0).all() and (np.diff(to_b) < 0).all(), (to_a, to_b)
    change = np.array([np.abs(img[k + 1] - img[k]).mean() for k in range(10)])
    assert change.max() <= 2 * change.mean(), change
    # half way is in between: neither end, and each end about as far as the other
    assert 0.3 < to_a[5] / to_b[5] < 3 and to_a[5] > 0.2 * to_a[-1]


def test_a_blend_keeps_lines_and_the_curve_of_each_end(pair):
    a, b = pair["H"]
    m = morph.match(a, a)  # a glyph with itself: the same glyph at every λ, lines kept lines
    mid = m.at(0.5)
    assert mid == canonicalize(a) and command_count(mid) == command_count(a)
    o_a, o_b = pair["o"]
    mid = morph.match(o_a, o_b).at(0.5)
    assert len(mid) == 2  # outer contour and counter


@pytest.mark.parametrize("ca,cb", [("o", "i"), ("B", "l"), ("8", "o")])
def test_glyphs_of_another_structure_are_not_compatible(ca, cb, dejavu_sans):
    f = open_font(dejavu_sans)[0]
    # o (outer + counter) against i (stem + dot): a hole cannot become a dot; B has three contours
    assert morph.match(f.outline(ca), f.outline(cb)) is None


def _box(x0, y0, x1, y1, clockwise=True):
    pts = [(x0, y1), (x1, y1), (x1, y0), (x0, y0)]
    if not clockwise:
        pts = pts[::-1]
    return [(pts[-1], [(LINE, None, None, p) for p in pts])]


def test_a_contour_of_the_other_orientation_or_too_far_is_never_paired():
    square = _box(0.2, 0.2, 0.8, 0.8)
    assert morph.match(square, square) is not None
    assert morph.match(square, _box(0.2, 0.2, 0.8, 0.8, clockwise=False)) is None  # a counter, not an outline
    far = _box(0.7, 0.2, 1.3, 0.8)
    assert morph.match(square, far, max_shift=0.25) is None and morph.match(square, far, max_shift=0.6) is not None


def test_lines_stay_lines_where_both_ends_draw_lines():
    a, b = _box(0.2, 0.2, 0.8, 0.8), _box(0.1, 0.3, 0.7, 0.9)
    mid = morph.match(a, b).at(0.5)
    assert all(seg[0] == LINE for _, segs in mid for seg in segs)
    got = _images([mid], 64)[0]
    want = _images([_box(0.15, 0.25, 0.75, 0.85)], 64)[0]
    assert np.abs(got - want).max() < 0.02


# ------------------------------------------------------------------ through the studio


_STUDIO = []


def _studio():
    if not _STUDIO:
        _STUDIO.append(Studio())
    return _STUDIO[0]


def _letters(res, chars):
    return _images([res.final[c] for c in chars])


@pytest.mark.slow
def test_an_interpolation_is_the_two_fonts_outlines_and_never_a_third_font(dejavu_sans, dejavu_serif):
    """The shipped studio, DejaVu Sans ↔ DejaVu Serif (in the library; their Bitstream Vera
    licence lends only under ``licences="any"``): the ends are the fonts, half way is between
    them, and no glyph comes from a third font."""
    from dataclasses import replace

    studio = _studio()
    s = replace(DEFAULTS, samples=2, licences="any")
    letters = [c for c in studio.chars if c.isalpha()]
    fa, fb = open_font(dejavu_sans)[0], open_font(dejavu_serif)[0]
    own_a, own_b = _images([fa.outline(c) for c in letters]), _images([fb.outline(c) for c in letters])
    out = {}
    for t in (0.0, 0.5, 1.0):
        d = studio.design("interpolate", a="DejaVu Sans", b="DejaVu Serif", t=t)
        out[t] = studio.make_font(d, s, refine=False)
    for t, res in out.items():
        srcs = fontmeta._glyph_sources(res)
        third = {font for kind, font in srcs.values() if kind == "nearest"} - {"DejaVu Sans", "DejaVu Serif"}
        assert not third, (t, third)
        blended = [c for c in letters if srcs[c][0] == "blend"]
        assert len(blended) >= 0.9 * len(letters), (t, len(blended))
    d0 = np.abs(_letters(out[0.0], letters) - own_a).mean()
    d1 = np.abs(_letters(out[1.0], letters) - own_b).mean()
    apart = np.abs(own_a - own_b).mean()
    assert d0 < 0.1 * apart and d1 < 0.1 * apart, (d0, d1, apart)
    mid = _letters(out[0.5], letters)
    to_a, to_b = np.abs(mid - own_a).mean(), np.abs(mid - own_b).mean()
    assert 0.3 * apart < to_a < 0.7 * apart and 0.3 * apart < to_b < 0.7 * apart, (to_a, to_b, apart)
    prov = fontmeta.provenance(out[0.5])
    rows = {r["font"]: r for r in prov["borrowed"]}
    assert {"DejaVu Sans", "DejaVu Serif"} <= set(rows)
    assert "Bitstream" in out[0.5].licences["DejaVu Sans"]["copyright"] + out[0.5].licences["DejaVu Sans"]["license"]


@pytest.mark.slow
def test_under_the_default_policy_an_interpolation_of_fonts_that_may_not_lend_uses_no_outline():
    studio = _studio()
    d = studio.design("interpolate", a="DejaVu Sans", b="DejaVu Serif", t=0.5)
    from dataclasses import replace

    res = studio.make_font(d, replace(DEFAULTS, samples=2), refine=False)
    srcs = fontmeta._glyph_sources(res)
    assert not any(kind == "blend" for kind, _ in srcs.values())
    assert not any(font.startswith("DejaVu") for kind, font in srcs.values() if kind == "nearest")
    assert json.dumps(res.notes)  # the notes say it in words
    assert any("licence" in n or "license" in n for n in res.notes), res.notes
