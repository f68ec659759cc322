"""The letter-ink model (``model.data.letter_ink``): fitted on fonts of the shipped library it
predicts how heavy other fonts' letters are beside their A B a b; the shipped asset tells
DejaVu's weights apart; the ink step blends it with the lenders' median
(``Settings.ink_fitted``); a damaged asset is left out and the lenders predict alone."""
from dataclasses import replace

import numpy as np
import pytest

from conftest import find_font
from model import DEFAULT_NEAREST, DEFAULT_STYLE_MAP
from model.data import letter_ink
from model.data.letter_ink import LetterInk, case_refs
from model.data.library import Library
from model.data.nearest import NearestOutlines
from model.data.style_map import StyleMap
from model.outline.charset import LETTERS
from model.outline.fonts import open_font
from model.outline.glyph import render_outlines
from model.synthesis import ink
from model.synthesis.settings import DEFAULTS
from model.synthesis.studio import Design, Studio


def _drawn(outlines: dict) -> dict:
    return dict(zip(LETTERS, render_outlines([outlines[c] for c in LETTERS], 64)))


def _drift(predicted: dict, drawn: dict) -> float:
    return float(np.mean([abs(np.log(predicted[c] / drawn[c].sum())) for c in predicted]))


def _as_refs(drawn: dict) -> dict:
    """Each letter's ink as the mean of its case's references: what knowing nothing predicts."""
    return {c: float(np.mean([drawn[g].sum() for g in case_refs(c, "ABab")])) for c in LETTERS if c not in "ABab"}


@pytest.fixture(scope="module")
def library_fonts():
    near, sm = NearestOutlines.load(DEFAULT_NEAREST), StyleMap.load(DEFAULT_STYLE_MAP)
    return near, sm


def test_a_model_fitted_on_some_fonts_predicts_the_letters_of_others(tmp_path, library_fonts):
    """Fitted on the library's first 300 fonts, saved and loaded back (no pickles), it predicts
    the letters of the next 100 — fonts it never saw — better than the letters' mean ratios over
    the fonts it was fitted on, and far better than taking each letter as heavy as its references."""
    near, sm = library_fonts
    arrays = letter_ink.build(near, sm, progress=False, fonts=300)
    assert int(arrays["fonts"]) == 300 and str(arrays["chars"]) == "".join(c for c in LETTERS if c not in "ABab")
    path = tmp_path / "letter_ink.npz"
    letter_ink.save(str(path), arrays)
    model = LetterInk.load(str(path))
    with np.load(path, allow_pickle=False) as f:  # plain arrays only
        assert all(f[k].dtype != object for k in f.files)
    mean_only = LetterInk({**arrays, "coef": np.zeros_like(arrays["coef"])})  # each letter at its mean ratio
    fitted, flat, same = [], [], []
    for m in sm.meta[300:400]:
        drawn = _drawn({c: near.outline(int(m["row"]), c) for c in LETTERS})
        fitted.append(_drift(model.predict(drawn), drawn))
        flat.append(_drift(mean_only.predict(drawn), drawn))
        same.append(_drift(_as_refs(drawn), drawn))
    assert np.mean(fitted) < 0.85 * np.mean(flat), (np.mean(fitted), np.mean(flat))
    assert np.mean(flat) < 0.6 * np.mean(same), (np.mean(flat), np.mean(same))


def test_the_shipped_model_tells_the_weights_of_dejavu_apart():
    """DejaVu Sans and Sans Bold, Serif and Serif Bold: each font's letters predicted from its
    own A B a b within 0.06 (mean |log ink ratio|), nearer than as heavy as the references, and
    every lowercase letter of a bold predicted heavier than the regular's."""
    model = LetterInk.load()
    for regular, bold in (("DejaVuSans.ttf", "DejaVuSans-Bold.ttf"), ("DejaVuSerif.ttf", "DejaVuSerif-Bold.ttf")):
        preds = {}
        for name in (regular, bold):
            face = open_font(find_font(name))[0]
            drawn = _drawn({c: face.outline(c) for c in LETTERS})
            preds[name] = model.predict(drawn)
            assert _drift(preds[name], drawn) < 0.06, name
            assert _drift(preds[name], drawn) < 0.7 * _drift(_as_refs(drawn), drawn), name
        assert all(preds[bold][c] > preds[regular][c] for c in "cdefghijklmnopqrstuvwxyz")
    assert model.predict({c: np.zeros((64, 64)) for c in "AB"}) == {}  # not all its references


@pytest.fixture(scope="module")
def made(dejavu_serif):
    studio = Studio()
    refs = studio.references_from_font(dejavu_serif, "ABab")
    z = studio.encode(refs)
    return studio, studio.make_font(Design(z, refs, "", {}), replace(DEFAULTS, samples=2, ink_match=0.0))


def test_the_ink_step_blends_the_lenders_median_with_the_model(made):
    """``ink_fitted`` 0: the lenders alone; 1: the model's prediction for every letter it knows
    (the glyphs beyond the letters keep the lenders'); between: the geometric blend."""
    studio, res = made
    chars = [c for c in res.final if res.final[c] and c not in res.kept]
    letters = np.array([c in LETTERS for c in chars])

    def at(share):
        return ink.predicted(replace(res.brief, settings=replace(res.brief.settings, ink_fitted=share)),
                             studio.library, chars)

    lent, model, mixed = at(0.0), at(1.0), at(0.4)
    own = studio.library.ink.predict(dict(zip("ABab", render_outlines([res.brief.refs.outlines[c] for c in "ABab"], 64))))
    assert np.allclose(model[letters], [own[c] for c, l in zip(chars, letters) if l], rtol=1e-6)
    assert np.array_equal(lent[~letters], model[~letters], equal_nan=True) and (~letters).sum() > 20
    assert np.allclose(mixed[letters], np.exp(0.6 * np.log(lent[letters]) + 0.4 * np.log(model[letters])), rtol=1e-6)
    assert np.mean(np.abs(np.log(lent[letters] / model[letters]))) > 0.01  # the two do differ


def test_a_damaged_model_is_left_out_and_the_lenders_predict_alone(tmp_path, made):
    studio, res = made
    bad = tmp_path / "letter_ink.npz"
    bad.write_bytes(b"PK\x03\x04 not a zip archive at all")
    lib = Library.load(DEFAULT_STYLE_MAP, DEFAULT_NEAREST, letter_ink=str(bad))
    assert lib.ink is None and "unreadable" in lib.problems["letter ink"]
    chars = [c for c in res.final if res.final[c] and c not in res.kept]
    alone = ink.predicted(res.brief, lib, chars)
    lent = ink.predicted(replace(res.brief, settings=replace(res.brief.settings, ink_fitted=0.0)), studio.library, chars)
    assert np.array_equal(alone, lent, equal_nan=True)
