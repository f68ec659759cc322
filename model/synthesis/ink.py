"""Each letter's weight from the fonts that lent it: the refined glyphs moved toward the ink
their design should have.

The synthesized images' weight drifts letter to letter (an e lighter than its font, a g
heavier), and the glyphs refined toward them carry the drift. How heavy one letter is beside
the others is a trait of a design that the fonts nearest to it share: for each of the
``Settings.ink_lenders`` fonts nearest to the references (``lenders``: with
``Settings.ink_lenders_from`` "library", those whose own glyphs of the reference characters look
most like them over the whole library; "ranking", the retrieval's order, which the glyphs beyond
the letters always take), a letter's ink at 64²
over that font's mean ink of the reference letters of its case (A B for a capital, a b for a
lowercase letter, all of them for the rest), times the references' own mean ink of the same,
predicts the letter's ink; the median over the fonts is the prediction (``predicted``; each glyph
from the nearest ``ink_lenders`` that draw it, as few fonts draw every symbol of a wide character
set). For a letter, where the references hold A B a b, that median is blended with the
letter-ink model fitted on the whole library (``model.data.letter_ink``; ``Settings.ink_fitted``
of the log from it): the look-alikes are few and err with their own details, the model averages
those away but knows only four small images, and the two err apart. On 30 fonts of the test
split the prediction's drift against the truth is 0.051 with the library's lenders alone, 0.059
with the ranking's, 0.054 with the model alone and 0.048 blended (the output's own: 0.092; all
four references for every letter: 0.063). Each glyph of the result (not the references, not an
interpolation's kept blends) is then offset along its normals (``model.outline.offset``) so that
its ink area moves toward the prediction (in log ratio): for a letter lighter than it
``Settings.ink_match`` of the way at a stroke width of ``ink_stroke``, further the thinner its
strokes (``_thickening``), ``ink_thin`` for one heavier — a thickened stroke that lies off the
truth's adds L1 along its length, a thinned one takes some away — and ``ink_match_beyond`` for the
glyphs that are not letters (on the test split drift 0.058 → 0.0499 at L1 0.8875 × retrieval;
docs/measurements.md "A letter-ink model beside the lenders"); at most ``ink_leave`` left undone; a move that changes the
glyph's parts or holes (``letter_check.topology`` at ``check_size``) is tried at the next share of
``Settings.ink_shares`` (1, then ½), then given up (``matched``); so is one that folds a contour over
where ``Settings.ink_fold`` asks (unchecked by default: the second nearest font brought the turning back).
"""
from __future__ import annotations

import numpy as np
import pathops
from model.data.letter_ink import case_refs
from model.outline.glyph import draw_outline, render_outlines
from model.outline.offset import stroke_width, to_area
from model.synthesis.letter_check import topology
from model.synthesis.retrieval import every_distance, reference_images


def _ink(outlines: list) -> np.ndarray:
    return render_outlines(outlines, 64).reshape(len(outlines), -1).sum(1)


def lenders(brief, library) -> np.ndarray:
    """The style-map indices of the fonts a prediction looks among, nearest first
    (``Settings.ink_lenders`` × ``Settings.ink_lender_search`` of them): with ``ink_lenders_from``
    "library", the fonts whose own glyphs of the reference characters look most like the
    references (mean L1 at ``retrieval_size``², over the whole library, by the first
    ``search_chars`` of them; a font that lacks one is left out), with "ranking" the
    retrieval's order (the shortlist nearest in code, ranked so).
    On the test split the first predicts each letter's ink with drift 0.051, the second 0.059:
    the shortlist by code misses many of the fonts that look most like the design."""
    s, refs = brief.settings, brief.refs
    k = s.ink_lenders * s.ink_lender_search
    given = [c for c in refs.chars if library.holds(c)][:s.search_chars]
    if s.ink_lenders_from == "ranking" or not given:
        return brief.ranking.nearest(k)[0]
    images = reference_images(refs, s.retrieval_size)[[refs.chars.index(c) for c in given]]
    far, lacking = every_distance(library, given, images)
    far[lacking] = np.inf
    order = np.argsort(far, kind="stable")[:k]
    return order[np.isfinite(far[order])]


def predicted(brief, library, chars: list) -> np.ndarray | None:
    """The predicted ink at 64² of each of ``chars`` (the module text; NaN for a character
    none of the lenders draws and the letter-ink model does not know), or None where there are
    no references, no fonts' outlines or no lender at all."""
    s, refs = brief.settings, brief.refs
    if not refs or brief.ranking is None or not library.ready:
        return None
    given = list(refs.chars)
    drawn = render_outlines([refs.outlines[c] for c in given], 64)
    own = dict(zip(given, drawn.reshape(len(given), -1).sum(1)))
    alike = [case_refs(c, given) for c in chars]
    preds = [[] for _ in chars]  # per character, the lenders' predictions, nearest first
    # the letters' lenders by how the references look; the rest's by the ranking (fonts whose
    # letters look alike need not draw digits or symbols alike: symbols 0.0401 against 0.0400)
    by_look = [k for k, c in enumerate(chars) if c.isalpha()]
    rest = [k for k, c in enumerate(chars) if not c.isalpha()]
    for idx, mine in ((lenders(brief, library), by_look),
                      (brief.ranking.nearest(s.ink_lenders * s.ink_lender_search)[0], rest)):
        for i in idx if mine else ():
            row = library.row(int(i))
            todo = [k for k in mine if len(preds[k]) < s.ink_lenders and library.has(row, chars[k])]
            if not todo or not all(library.has(row, g) for g in given):
                continue
            theirs = dict(zip(given, _ink([library.glyph(row, g) for g in given])))
            inks = _ink([library.glyph(row, chars[k]) for k in todo])
            for k, ink in zip(todo, inks):
                a = alike[k]
                preds[k].append(ink * np.mean([own[g] for g in a]) / max(np.mean([theirs[g] for g in a]), 1e-6))
    fitted = library.ink.predict(dict(zip(given, drawn))) if library.ink is not None and s.ink_fitted > 0 else {}
    if not any(preds) and not fitted:
        return None
    return np.array([_blend(np.median(p) if p else np.nan, fitted.get(c), s.ink_fitted)
                     for c, p in zip(chars, preds)])


def _blend(lent: float, fitted: float | None, share: float) -> float:
    """The lenders' median and the letter-ink model's prediction, ``share`` of the log from the
    model's; either alone where the other is missing (NaN where both are)."""
    if fitted is None or fitted <= 0:
        return lent
    if not np.isfinite(lent) or lent <= 0:
        return fitted
    return float(np.exp((1.0 - share) * np.log(lent) + share * np.log(fitted)))


def matched(brief, library, final: dict, skip) -> dict:
    """{char: outline} for the glyphs of ``final`` moved toward their predicted ink (the
    module text); the characters of ``skip`` and empty glyphs are left out."""
    s = brief.settings
    chars = [c for c in final if final[c] and c not in skip]
    if s.ink_match <= 0 or not chars:
        return {}
    want = predicted(brief, library, chars)
    if want is None:
        return {}
    have = _ink([final[c] for c in chars])
    steps = [(c, _step(float(np.log(w / h)), s, c.isalpha(), stroke_width(final[c])))
             for c, w, h in zip(chars, want, have) if h > 0 and w > 0]  # NaN fails both: no lender draws it
    steps = [(c, step) for c, step in steps if abs(step) >= s.ink_min_log]
    before = _structures([final[c] for c, _ in steps], s)
    allowed = {c: _folded(final[c]) + s.ink_fold for c, _ in steps} if s.ink_fold < 1 else None
    out = {}
    for share in s.ink_shares:  # all the glyphs of a share on one sheet
        tried = [(c, to_area(final[c], float(np.exp(share * step)), s.ink_rounds), was)
                 for (c, step), was in zip(steps, before) if c not in out]
        for (c, moved, was), now in zip(tried, _structures([m for _, m, _ in tried], s)):
            if now == was and (allowed is None or _folded(moved) <= allowed[c]):
                out[c] = moved
    return {c: out[c] for c, _ in steps if c in out}


def _step(gap: float, s, letter: bool = True, width: float | None = None) -> float:
    """The move (log ink) of a glyph ``gap`` away from its prediction: for a letter lighter than
    its prediction ``ink_match`` of the way at a stroke ``width`` of ``ink_stroke``, more for a
    thinner one, less for a thicker (``_thickening``), ``ink_thin`` for one heavier
    (``ink_match_beyond`` both ways for the rest: fonts draw digits, punctuation and symbols less
    alike than letters, so their lenders predict them less well), but never leaving more than
    ``ink_leave`` of it undone — a glyph far off its prediction is off by more than the
    prediction's own error, a near one within it."""
    share = (_thickening(s, width) if gap > 0 else s.ink_thin) if letter else s.ink_match_beyond
    if (1.0 - share) * abs(gap) <= s.ink_leave:
        return share * gap
    return gap - float(np.sign(gap)) * s.ink_leave


def _thickening(s, width: float | None) -> float:
    """The share of its gap a letter lighter than its prediction moves: where the prediction
    errs, a thickened stroke that lies off the truth's adds L1 along its whole length while the
    weight it corrects is the more of the stroke the thinner it is — so a thin stroke moves further
    for the same L1 (``ink_match`` × (``ink_stroke`` / width) ** ``ink_stroke_power``, within
    [``ink_match_least``, 1])."""
    if not width or width <= 0 or s.ink_stroke_power == 0:
        return s.ink_match
    return float(np.clip(s.ink_match * (s.ink_stroke / width) ** s.ink_stroke_power, s.ink_match_least, 1.0))


def _structures(outlines: list, s) -> list:
    """The parts and holes of each outline at ``check_size``."""
    return [topology(img, s.speck) for img in render_outlines(outlines, s.check_size)]


def _folded(outline) -> float:
    """The share of an outline's ink that its contours' windings miscount: a loop an offset
    turned over counts against the ink in the contours' signed areas, yet is filled (1 where
    skia-pathops cannot untangle the outline at all)."""
    path = pathops.Path()
    draw_outline(outline, path.getPen())
    signed = path.area
    try:
        path.simplify()
    except pathops.PathOpsError:  # skia gives up on some degenerate curves: counted as all folded
        return 1.0
    return max(0.0, path.area - signed) / max(path.area, 1e-9)
