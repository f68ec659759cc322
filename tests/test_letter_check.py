"""The letter check of the selection (``model.synthesis.letter_check``), with the shipped
checkpoint, style map and nearest-font asset: an O offered as Q loses to a Q-shaped
candidate however well it scores, a J in two pieces loses to one J, a structure shared by
the nearest fonts is what is expected, and a glyph whose refined candidates all broke gets
the one that was intact before refinement."""
import numpy as np
import pytest

from model.outline.fonts import open_font
from model.outline.glyph import path_data, render
from dataclasses import replace
from types import SimpleNamespace

from model.synthesis import judge, selection, stages
from model.synthesis import pool as P
from model.synthesis.letter_check import LetterCheck, topology
from model.synthesis.settings import DEFAULTS
from model.synthesis.studio import Studio

SANS = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"

pytestmark = pytest.mark.slow  # the shipped studio and its letter check, most tests refine candidates


@pytest.fixture(scope="module")
def setup():
    studio = Studio()
    face = open_font(SANS)[0]
    z = studio.encode(studio.references_from_font(SANS, "ABab"))
    _, img256 = studio.images(z)
    return studio, face, LetterCheck.build(studio.library, z, studio.chars, img256)


def _cand(source, detail, outline, raw_score):
    """A pooled candidate with its raw score."""
    x = P.Candidate(source, detail, outline)
    x.attempt("raw", outline, score=raw_score)
    return x


def _refined(x, outline, score=0.05, l1=0.05, ink=100.0):
    """``x`` as refinement would leave it: refined at 64² and at the fine stage to ``outline``."""
    x.attempt("coarse", outline, l1=l1, score=score)
    return x.attempt("fine", outline, l1=l1, score=score, ink=ink)


def _cut(outline, y0, y1):
    """The outline with the band y0 < y < y1 (canvas units) cut out: two pieces of one."""
    import pathops

    from model.outline.glyph import OutlinePen, canonicalize, draw_outline

    shape = pathops.Path()
    draw_outline(outline, shape.getPen())
    band = pathops.Path()
    pen = band.getPen()
    pen.moveTo((-1, y0)), pen.lineTo((2, y0)), pen.lineTo((2, y1)), pen.lineTo((-1, y1)), pen.closePath()
    out = pathops.op(shape, band, pathops.PathOp.DIFFERENCE)
    result = OutlinePen()
    out.draw(result)
    return canonicalize(result.outline())


def test_an_o_offered_as_q_loses_to_a_q(setup):
    studio, face, check = setup
    assert check.gaps["Q"] > 0.005  # the nearest fonts' Q have ink beyond their O: the tail
    o, q = face.outline("O"), face.outline("Q")
    assert check.broken(["Q", "Q"], [o, q]) == [True, False]
    pool = {"Q": [_cand("nearest", "an O", o, 0.01), _cand("model", "sample 1", q, 0.05)]}
    check.mark([("Q", x) for x in pool["Q"]])
    raw, choice = selection.keep_best(pool, keep=3)
    assert pool["Q"][choice["Q"]].detail == "sample 1" and raw["Q"] == q
    # where every candidate fails, the best score still wins (the glyph is never left empty)
    pool = {"Q": [_cand("nearest", "an O", o, 0.01), _cand("trace", "O too", o, 0.02)]}
    check.mark([("Q", x) for x in pool["Q"]])
    assert selection.keep_best(pool, keep=3)[1]["Q"] == 0


def test_checking_only_what_can_be_kept_keeps_what_checking_all_keeps(setup):
    """``selection.check_raw`` checks a glyph's lower model samples only where one of its best ``keep``
    fails, and only until ``keep`` pass: the kept samples and the raw winner are those of checking
    every candidate."""
    studio, face, check = setup
    o, q = face.outline("O"), face.outline("Q")

    def pool():  # Q: the best two samples are O-shaped, the third a Q; B: all fine
        return {"Q": [_cand("model", f"sample {i}", o if i < 2 else q, 0.01 * (i + 1))
                      for i in range(5)] + [_cand("nearest", "an O", o, 0.001)],
                "B": [_cand("model", f"sample {i}", face.outline("B"), 0.01 * (i + 1))
                      for i in range(5)]}

    every, lazy = pool(), pool()
    check.mark([(c, x) for c in every for x in every[c]])
    calls = []
    original = check.broken
    check.broken = lambda chars, outlines: calls.append(len(chars)) or original(chars, outlines)
    try:
        selection.check_raw(SimpleNamespace(settings=replace(DEFAULTS, keep=2), check=check), lazy)
    finally:
        del check.broken
    # Q's best two and its nearest glyph, B's best two; then Q's next samples, only until two pass
    # (samples 2 and 3: sample 4 could not be kept, so it is never checked)
    assert calls == [2 + 1 + 2, 2]
    want, got = selection.keep_best(every, 2), selection.keep_best(lazy, 2)
    assert [x.detail for x in every["Q"]] == [x.detail for x in lazy["Q"]] == ["sample 2", "sample 3", "an O"]
    assert want[1] == got[1] and lazy["Q"][got[1]["Q"]].detail == "sample 2"
    assert [x.detail for x in lazy["B"]] == ["sample 0", "sample 1"]


def test_a_j_in_two_pieces_is_broken(setup):
    studio, face, check = setup
    j = face.outline("J")
    assert check.expected["J"] == {(1, 0)}  # the nearest fonts agree: one piece, no hole
    two = _cut(j, 0.45, 0.47)
    assert topology(render([path_data(two)], 128)[0]) == (2, 0)
    assert check.broken(["J", "J"], [two, j]) == [True, False]


def test_expected_structures_are_the_nearest_fonts_majority(setup):
    studio, face, check = setup
    for c, want in {"O": (1, 1), "B": (1, 2), "i": (2, 0), "o": (1, 1)}.items():
        assert check.expected.get(c) == {want}, c
    # a studio without the asset and the bank expects nothing and fails nothing
    bare = Studio(nearest=None, letter_bank=None)
    z = bare.encode(bare.references_from_font(SANS, "ABab"))
    none = LetterCheck.build(bare.library, z, bare.chars, bare.images(z)[1])
    assert none.expected == {} and none.gaps == {}
    assert none.broken(["Q"], [face.outline("O")]) == [False]


def test_structures_two_of_the_nearest_fonts_share_are_allowed_once_three_agree(setup):
    """Q drawn as B (tail closing a second counter) by three fonts and as O by two: both are
    Q; a g drawn one way by four and another by one: only the four's; a 2–2–1 split: nothing."""
    from model.synthesis.letter_check import _expected

    studio, face, check = setup
    look = dict(zip("OBil", render([path_data(face.outline(c)) for c in "OBil"], DEFAULTS.check_size)))
    fonts = {"Q": "BBBOO", "g": "OOOOB", "x": "OOBBi"}
    renders = {(c, row): look[shape] for c, shapes in fonts.items() for row, shape in enumerate(shapes)}
    assert _expected(renders, DEFAULTS.agree, DEFAULTS.also, DEFAULTS.speck) == {"Q": {(1, 2), (1, 1)}, "g": {(1, 1)}}


def test_where_the_nearest_fonts_allow_two_structures_the_designs_image_picks_one(setup):
    """Q allowed with one counter and with two (its tail closing a second): a design whose own Q
    image has one counter checks its Q candidates for one — a two-counter Q is then broken; an
    image with a structure none of the fonts has leaves both allowed."""
    from model.synthesis.letter_check import _as_drawn

    studio, face, _ = setup
    look = dict(zip("OBi", render([path_data(face.outline(c)) for c in "OBi"], 256)))
    both = {"Q": {(1, 1), (1, 2)}, "O": {(1, 1)}}
    for drawn, want in (("O", {(1, 1)}), ("B", {(1, 2)}), ("i", {(1, 1), (1, 2)})):
        images = np.zeros((len(studio.chars), 256, 256), np.float32)
        images[studio.chars.index("Q")] = look[drawn]
        narrowed = _as_drawn(both, images, studio.chars, DEFAULTS)
        assert narrowed == {"Q": want, "O": {(1, 1)}}, drawn
    images[studio.chars.index("Q")] = look["O"]
    check = LetterCheck(_as_drawn(both, images, studio.chars, DEFAULTS))
    assert check.broken(["Q", "Q"], [face.outline("B"), face.outline("O")]) == [True, False]
    assert LetterCheck(both).broken(["Q"], [face.outline("B")]) == [False]


def _wedged(p):
    """The P with a solid square at the foot of its stem (the wedge a twisted contour leaves)."""
    import pathops

    from model.outline.glyph import OutlinePen, canonicalize, draw_outline, render_outlines

    ys, xs = np.nonzero(render_outlines([p], 256)[0] > 0.5)
    cx, cy, h = xs.min() / 256 + 0.05, ys.max() / 256 - 0.11, 0.11
    shape, square = pathops.Path(), pathops.Path()
    draw_outline(p, shape.getPen())
    pen = square.getPen()
    pen.moveTo((cx - h, cy - h)), pen.lineTo((cx + h, cy - h)), pen.lineTo((cx + h, cy + h)), pen.lineTo((cx - h, cy + h))
    pen.closePath()
    drawn = OutlinePen()
    pathops.op(shape, square, pathops.PathOp.UNION).draw(drawn)
    return canonicalize(drawn.outline())


def test_a_candidate_thicker_than_any_stroke_of_the_references_is_a_blob(setup):
    """DejaVu Sans's A B a b as references: a P with a solid square at the foot of its stem
    (the wedge a twisted contour leaves; its parts and counter as the P's) holds a square far
    thicker than any of their strokes and is broken; the P itself passes, and so do a bullet and
    a pilcrow, solid by design; a check without references measures nothing and passes both P's."""
    from model.outline.glyph import render_outlines
    from model.synthesis.letter_check import thickness

    studio, face, _ = setup
    refs = studio.references_from_font(SANS, "ABab")
    z = studio.encode(refs)
    check = LetterCheck.build(studio.library, z, studio.chars, studio.images(z)[1], refs=refs)
    p = face.outline("P")
    wedge = _wedged(p)
    own, blob = (render_outlines([g], DEFAULTS.check_size)[0] for g in (p, wedge))
    assert topology(blob) == topology(own) == (1, 1)
    assert thickness(own) <= check.thickest < thickness(blob) / DEFAULTS.blob_ratio, \
        (thickness(own), check.thickest, thickness(blob))
    assert check.broken(["P", "P"], [p, wedge]) == [False, True]
    # a bullet and a pilcrow are solid by design: only letters are asked
    solid = [face.outline(c) for c in "•¶"]
    assert min(thickness(img) for img in render_outlines(solid, DEFAULTS.check_size)) > \
        DEFAULTS.blob_ratio * check.thickest
    assert check.broken(list("•¶"), solid) == [False, False]
    assert LetterCheck(expected=check.expected, gaps=check.gaps, partners=check.partners).broken(
        ["P", "P"], [p, wedge]) == [False, False]


def test_without_references_the_synthesized_images_say_how_thick_a_stroke_may_be(setup):
    """A random draw (far from every training font) and a code with no references (an
    interpolation's) have no references to measure: the thickest stroke of their own synthesized
    A B a b stands in (``blob_letters``), so a wedged P is still a blob there and the P passes;
    with ``blob_letters`` empty nothing is measured and both pass."""
    from model.outline.glyph import render_outlines
    from model.synthesis.letter_check import thickness

    studio, face, _ = setup
    p = face.outline("P")
    wedge = _wedged(p)
    ab = [studio.chars.index(c) for c in "ABab"]
    thick = {g: thickness(render_outlines([o], 256)[0]) for g, o in (("P", p), ("wedge", wedge))}
    draw = studio.random_code(5, 0.8)[0]
    sans = studio.encode(studio.references_from_font(SANS, "ABab"))
    for z, alone in ((draw, True), (sans, False)):
        img = studio.images(z)[1]
        check = LetterCheck.build(studio.library, z, studio.chars, img)
        limit = DEFAULTS.blob_ratio * check.thickest
        assert check.thickest == max(thickness(x) for x in img[ab]) > 0
        assert thick["wedge"] > limit
        assert check.broken(["P", "P"], [p, wedge]) == [thick["P"] > limit, True]
        assert (check.expected == {}) == alone  # the draw's check holds nothing else
        off = LetterCheck.build(studio.library, z, studio.chars, img, s=replace(DEFAULTS, blob_letters=""))
        assert off.thickest == 0
        if alone:  # nothing else checks a draw: the wedge passes
            assert off.broken(["P"], [wedge]) == [False]
    assert thick["P"] <= limit  # DejaVu Sans's own P is no blob at its own code


def test_a_glyph_whose_refined_candidates_all_broke_takes_the_intact_one(setup):
    """A real result whose J candidates are replaced by: a split J that scores best, and a whole
    J that refinement then splits. The pick takes the whole J as it was before refinement."""
    studio, face, check = setup
    refs = studio.references_from_font(SANS, "ABab")
    res = studio.generate(studio.encode(refs), refs, samples=2, refine=False, seed=0)
    j, two = face.outline("J"), _cut(face.outline("J"), 0.45, 0.47)
    res.pool["J"] = [P.Candidate("trace", "split", two), P.Candidate("nearest", "whole", j)]
    res.check.mark([("J", x) for x in res.pool["J"]])
    assert [x.broken for x in res.pool["J"]] == [True, False] and res.pool["J"][1].intact == ("raw", j)
    for x in res.pool["J"]:  # as refinement would leave them: both split, the split one better
        _refined(x, two)
    res.check.mark([("J", x) for x in res.pool["J"]], "fine")
    assert [x.broken for x in res.pool["J"]] == [True, True]
    selection.pick(res, "J")
    assert res.pool["J"][res.choice["J"]].detail == "whole" and res.final["J"] == j
    assert any("letter check: 'J'" in n for n in res.notes)


def test_a_glyph_no_candidate_ever_drew_whole_takes_a_checked_fonts_own(setup):
    """Every J candidate split, before refinement and after (an image with a gap in the stroke,
    as a stencil font retrieved first makes): the J comes from one of the fonts the check asked,
    drawn as that font draws it, aligned to the image, with that font's licence named (DejaVu
    Sans's nearest fonts are Bitstream Vera's: every licence may lend here)."""
    studio, face, check = setup
    refs = studio.references_from_font(SANS, "ABab")
    res = studio.generate(studio.encode(refs), refs, samples=2, refine=False, seed=0, licences="any")
    two = _cut(face.outline("J"), 0.45, 0.47)
    res.pool["J"] = [P.Candidate("trace", "split", two)]
    res.check.mark([("J", x) for x in res.pool["J"]])
    x = res.pool["J"][0]
    _refined(x, two)
    res.check.mark([("J", x)], "fine")
    assert x.broken and x.intact is None
    selection.pick(res, "J")
    won = res.pool["J"][res.choice["J"]]
    names = [name for _, name, _ in res.check.fonts]
    assert won.source == "nearest" and won.detail in names and res.final["J"] is won.outline
    drawn = render([path_data(won.outline)], 256)[0]
    assert topology(drawn, 20) == (1, 0)  # one piece
    assert np.abs(drawn - res.images256[res.slot("J")]).mean() < DEFAULTS.fallback_l1
    assert won.detail in res.licences and any(f"'J' is {won.detail}'s own" in n for n in res.notes)


def test_fonts_far_from_every_training_font_are_not_checked(setup):
    """A random draw sits 8–9 latent units from its nearest training fonts: their structure
    is not this design's, so nothing is expected of it (and nothing fails)."""
    studio, face, _ = setup
    z, _ = studio.random_code(5, 0.8)
    assert float(np.median(studio.style_map.nearest(z, 5)[1])) > 5.0
    far = LetterCheck.build(studio.library, z, studio.chars, studio.images(z)[1])
    assert far.expected == {} and far.gaps == {} and far.turning == {}
    # with references, how much the letters turn is still expected (from the font whose
    # references turn most like them), of the structure only what all five fonts agree on
    refs = studio.references_from_font(SANS, "ABab")
    far = LetterCheck.build(studio.library, z, studio.chars, studio.images(z)[1], refs=refs)
    assert far.gaps == {} and far.broken(["Q"], [face.outline("O")]) == [False]
    assert far.expected and all(len(v) == 1 for v in far.expected.values())
    assert far.expected.get("o") == {(1, 1)} and far.broken(["o", "o"], [face.outline("o"), face.outline("c")]) == \
        [False, True]
    assert abs(far.turning["o"] / 12.57 - 1) < 0.3 and far.lumpiness("o", _wiggled(face.outline("o"), 0.01)) > 0.1


def _wiggled(outline, amp: float, seed: int = 0):
    """The outline with its curve handles jittered by ``amp`` canvas units: lumps."""
    from model.outline.glyph import CURVE

    rng = np.random.default_rng(seed)
    jit = lambda q: (q[0] + rng.normal(0, amp), q[1] + rng.normal(0, amp))  # noqa: E731
    return [(start, [(k, jit(c1), jit(c2), p) if k == CURVE else (k, c1, c2, p) for k, c1, c2, p in segs])
            for start, segs in outline]


def test_a_lumpy_candidate_loses_to_a_clean_one_that_draws_nearly_as_close(setup):
    """The nearest fonts' turning of each letter is known; an o whose curves wiggle turns more
    and, though its L1 is a little lower, loses the pick to the clean o."""
    studio, face, check = setup
    assert len(check.turning) >= 60 and abs(check.turning["o"] - 12.57) < 1.0  # a ring turns 4π
    clean, lumpy = face.outline("o"), _wiggled(face.outline("o"), 0.01)
    gap = check.lumpiness("o", lumpy) - check.lumpiness("o", clean)
    assert check.lumpiness("o", clean) < 0.02 and gap > 0.1
    refs = studio.references_from_font(SANS, "ABab")
    res = studio.generate(studio.encode(refs), refs, samples=2, refine=False, seed=0)
    res.pool["o"] = [P.Candidate("trace", "lumpy", lumpy), P.Candidate("nearest", "clean", clean)]
    # the lumpy one draws closer to the image by half of what its lumps cost
    for x, l1 in zip(res.pool["o"], (0.01, 0.01 + 0.5 * DEFAULTS.turn_weight * gap)):
        a = x.attempt("fine", x.raw, l1=l1, ink=100.0)
        a.score = judge.fine_score(res.brief, "o", x)  # its first score: the 64² score charges lumps too
    selection.pick(res, "o")
    assert res.pool["o"][res.choice["o"]].detail == "clean"


def test_the_expected_turning_follows_how_much_the_references_turn(setup):
    """References that turn more than the nearest fonts' same letters (lumpier or more
    detailed: here DejaVu Sans's A B a b wiggled) raise every letter's expected turning by their
    ratio to the font that turns most like them; plain DejaVu Sans's barely move it; the ratio is
    bounded; and of two fonts, the letters of the one whose references turn like the user's
    are expected (a serif design's nearest fonts mixing serif and sans)."""
    from model.outline.turning import turning
    from model.synthesis.letter_check import _median, _renders, styled
    from model.synthesis.references import References

    studio, face, check = setup
    rows = [r for r, _, _ in check.fonts]
    _, turns = _renders(studio.library, rows, studio.chars, DEFAULTS.check_size)
    median = _median(turns, rows, DEFAULTS.agree)
    plain = studio.references_from_font(SANS, "ABab")
    assert styled(turns, rows, None) == median
    same = styled(turns, rows, plain)
    assert abs(same["o"] / median["o"] - 1) < 0.15
    wiggly = References(list("ABab"), {c: _wiggled(face.outline(c), 0.012, seed=i) for i, c in enumerate("ABab")})
    up = styled(turns, rows, wiggly)
    ratios = [float(np.median([turning(wiggly.outlines[c]) / turns[c, r] for c in "ABab"])) for r in rows]
    best = int(np.argmin(np.abs(np.log(ratios))))
    assert min(ratios) > 1.15 and up["o"] == pytest.approx(turns["o", rows[best]] * min(ratios[best], DEFAULTS.style_range[1]))
    far = References(list("ABab"), {c: _wiggled(face.outline(c), 0.05, seed=i) for i, c in enumerate("ABab")})
    assert styled(turns, rows, far)["o"] / turns["o", rows[int(np.argmin([
        abs(np.log(np.median([turning(far.outlines[c]) / turns[c, r] for c in "ABab"]))) for r in rows]))]] \
        == pytest.approx(DEFAULTS.style_range[1])
    # two fonts, DejaVu Serif's letters under row 1 and Sans's under row 2: Serif references expect Serif's
    serif = open_font("/usr/share/fonts/truetype/dejavu/DejaVuSerif.ttf")[0]
    two = {(c, r): turning(f.outline(c)) for c in "ABabHI" for r, f in ((1, serif), (2, face))}
    by_serif = styled(two, [1, 2], studio.references_from_font("/usr/share/fonts/truetype/dejavu/DejaVuSerif.ttf", "ABab"))
    assert by_serif["H"] == pytest.approx(turning(serif.outline("H")), rel=0.05)
    assert styled(two, [1, 2], plain)["H"] == pytest.approx(turning(face.outline("H")), rel=0.05)


def test_a_lumpy_trace_that_fits_best_at_64_does_not_take_the_fine_stage_alone(setup):
    """The 64² score charges lumps as the fine score does: against an image of the lumpy o
    itself, which it fits exactly, the lumpy o still scores behind a clean o that fits it less
    well by less than its lumps cost, and the fine stage takes the clean one
    (``stages.coarse``, ``selection.survivors``; both judged as they are)."""
    from model.outline.glyph import render_outlines

    studio, face, _ = setup
    clean, lumpy = face.outline("o"), _wiggled(face.outline("o"), 0.01)
    refs = studio.references_from_font(SANS, "ABab")
    res = studio.generate(studio.encode(refs), refs, samples=2, refine=False, seed=0)
    gap = res.check.lumpiness("o", lumpy) - res.check.lumpiness("o", clean)
    res.images256[res.slot("o")] = render_outlines([lumpy], 256)[0]
    res.images64[res.slot("o")] = render_outlines([lumpy], 64)[0]
    res.pool["o"] = [P.Candidate("trace", "lumpy", lumpy, frozen=True), P.Candidate("nearest", "clean", clean, frozen=True)]
    stages.coarse(res.brief, [("o", x) for x in res.pool["o"]])
    x = {c.detail: c for c in res.pool["o"]}
    assert x["lumpy"].l1 < x["clean"].l1 < x["lumpy"].l1 + DEFAULTS.turn_weight * gap
    assert x["clean"].coarse_score < x["lumpy"].coarse_score
    assert [c.detail for ch, c in selection.survivors(res, False) if ch == "o"] == ["clean"]


def test_the_expected_turning_asks_the_corpus_fonts_that_turn_like_the_references(setup):
    """The letter-turning table (``model.data.letter_turning``, shipped): its values are the
    turning of the nearest-font asset's outlines; DejaVu Sans Mono's A B a b, every DejaVu font
    left out, find among the 20 fonts whose A B a b turn most like them a sans i, l and I (the
    i 4π) unless only monospace fonts are asked, whose slab i turns 7π as DejaVu Sans Mono's
    own does (mean |log| over its other letters 0.05 → 0.005). The check's expectation is the
    retrieved fonts' (``styled``) mixed with the table's by ``turn_like``; a studio without the
    table expects the retrieved fonts' alone."""
    from model.outline.turning import turning
    from model.synthesis.letter_check import _renders, expectation, styled

    studio, _, check = setup
    table, sm = studio.letter_turning, studio.style_map
    assert table is not None and table.matches(sm.meta)
    i = next(k for k, m in enumerate(sm.meta) if m["full_name"] == "DejaVu Serif")
    row = int(sm.meta[i]["row"])
    assert np.exp(table.log[i, table.slot["g"]]) == pytest.approx(turning(studio.nearest.outline(row, "g")), rel=2e-3)
    mono_font = open_font("/usr/share/fonts/truetype/dejavu/DejaVuSansMono.ttf")[0]
    own = {c: turning(mono_font.outline(c)) for c in table.chars}
    others = np.array(["DejaVu" not in m["full_name"] for m in sm.meta])
    refs = {c: own[c] for c in "ABab"}
    plain, slab = table.like(refs, 20, others), table.like(refs, 20, others & sm.monospaced())
    assert plain["i"] == pytest.approx(4 * np.pi, rel=0.02) and slab["i"] == pytest.approx(own["i"], rel=0.02)
    err = lambda est: np.mean([abs(np.log(est[c] / own[c])) for c in own if c not in refs])  # noqa: E731
    assert err(slab) < 0.02 and err(plain) > 0.04
    # the check's expectation: the two mixed, monospace fonts asked for monospace references
    mono_refs = studio.references_from_font("/usr/share/fonts/truetype/dejavu/DejaVuSansMono.ttf", "ABab")
    rows = [r for r, _, _ in check.fonts]
    _, turns = _renders(studio.library, rows, studio.chars, DEFAULTS.check_size)
    mine = styled(turns, rows, mono_refs)
    like = table.like({c: turning(mono_refs.outlines[c]) for c in "ABab"}, DEFAULTS.turn_neighbours, sm.monospaced())
    mixed = expectation(studio.library, turns, rows, mono_refs)
    k = DEFAULTS.turn_like
    for c in "ilo":
        assert mixed[c] == pytest.approx(like[c] ** k * mine[c] ** (1 - k), rel=1e-6)
    assert expectation(Studio(letter_turning=None).library, turns, rows, mono_refs) == mine


def test_the_letter_turning_table_is_made_from_the_nearest_font_asset(tiny_checkpoint, tiny_nearest, tmp_path):
    """``python -m model.cli.nearest turning`` on a style map and its nearest-font asset: one
    row per font, each letter's turning as ``model.outline.turning`` measures the asset's
    outline; a style map of other fonts is refused with a message."""
    from model import DEFAULT_NEAREST
    from model.cli.nearest import main
    from model.data.letter_turning import LetterTurning
    from model.data.nearest import NearestOutlines
    from model.data.style_map import StyleMap
    from model.outline.turning import turning

    _, smap = tiny_checkpoint
    out = str(tmp_path / "turning.npz")
    assert main(["turning", "--nearest", tiny_nearest, "--style-map", smap, "--out", out]) == 0
    table, sm, near = LetterTurning.load(out), StyleMap.load(smap), NearestOutlines.load(tiny_nearest)
    assert table.matches(sm.meta) and table.log.shape == (len(sm.meta), 52)
    for i in (0, len(sm.meta) - 1):
        row = int(sm.meta[i]["row"])
        for c in "Qg":
            assert np.exp(table.log[i, table.slot[c]]) == pytest.approx(turning(near.outline(row, c)), rel=2e-3)
    assert not table.matches(sm.meta[1:])
    shipped = str(tmp_path / "other.npz")
    assert main(["turning", "--nearest", DEFAULT_NEAREST, "--style-map", smap, "--out", shipped]) == 2


def test_a_candidate_whose_fine_steps_flatten_it_keeps_its_64_outline(setup):
    """Of a candidate's outline after 64² (here DejaVu Serif's n) and after the fine steps (here
    as if they had flattened it into DejaVu Sans's n, which the image shows: L1 0), the one with
    the better selection score at 256² is kept (``stages.better_of``): the serif n where the
    design is expected to turn as it does (its L1 costs less than the flat n's missing turning),
    the flat n where nothing is expected."""
    import torch

    from model.outline.turning import turning

    studio, face, _ = setup
    serif = open_font("/usr/share/fonts/truetype/dejavu/DejaVuSerif.ttf")[0]
    refs = studio.references_from_font(SANS, "ABab")
    res = studio.generate(studio.encode(refs), refs, samples=2, refine=False, seed=0)
    start, flat = serif.outline("n"), face.outline("n")
    res.images256[res.slot("n")] = render([path_data(flat)], 256)[0]
    t256 = torch.from_numpy(res.images256[[res.slot("n")]])
    x = P.Candidate("nearest", "DejaVu Serif", start)
    lumps = abs(np.log(turning(flat) / turning(start)))
    l1_start = float(np.abs(render([path_data(start)], 256)[0] - res.images256[res.slot("n")]).mean())
    assert DEFAULTS.turn_weight * lumps > l1_start > 0.02  # the turning it lacks costs more than the L1
    res.check.turning = {"n": turning(start)}
    (kept,), (l1,) = stages.better_of(res.brief, [("n", x)], [start], [flat], [0.0], t256)
    assert turning(kept) == pytest.approx(turning(start), rel=1e-3) and l1 == pytest.approx(l1_start, abs=1e-4)
    res.check.turning = {}
    (kept,), (l1,) = stages.better_of(res.brief, [("n", x)], [start], [flat], [0.0], t256)
    assert turning(kept) == pytest.approx(turning(flat), rel=1e-3) and l1 == 0.0
