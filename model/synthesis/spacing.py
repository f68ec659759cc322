"""Advance widths of a generated alphabet (em), the one owner of how a new font is spaced.

With a style map: per character the median advance of the ``Settings.neighbours`` training
fonts nearest to the code, scaled by the median ratio of the references' own advances to those (where the
references know theirs); fonts lacking a glyph (NaN in the map) are left out of its median. The style map's advance columns are the characters of the
dataset it was made from, in slot order (the first 52 are the letters); a character past
its columns (a digit or mark of a wider checkpoint with a letters-only style map) is
spaced as without one. Without one: the ink's width, kept inside a canvas centred on the
advance, plus ``Settings.margin_em`` of margins (``empty_em`` for an empty glyph). The references' own advances
always win for their characters.
"""
from __future__ import annotations

import warnings

import numpy as np
from fontTools.pens.boundsPen import BoundsPen

from model.outline.charset import LETTERS
from model.outline.glyph import CANVAS_EM, draw_outline
from model.synthesis import retrieval
from model.synthesis.settings import DEFAULTS, Settings


def ink_advance(outline, s: Settings = DEFAULTS) -> float:
    """The advance of a glyph from its ink alone: the ink kept inside a canvas centred on
    the advance, plus ``s.margin_em`` (``s.empty_em`` for an empty glyph)."""
    b = BoundsPen(None)
    draw_outline(outline or [], b)
    if not b.bounds:
        return s.empty_em
    # the canvas is centred on the advance: keep the ink inside it with margins
    half = max(0.5 - b.bounds[0], b.bounds[2] - 0.5) * CANVAS_EM
    return 2 * half + s.margin_em


def advances(library, z, outlines: dict, refs, chars: str = LETTERS, ranking=None, s: Settings = DEFAULTS) -> dict:
    """char → advance in em for every character of ``chars`` (see the module docstring)."""
    out = {}
    style_map = library.style_map
    mapped = chars[:style_map.advance.shape[1]] if style_map is not None else ""
    if mapped:
        idx, _ = retrieval.nearest(library, z, s.neighbours, ranking)
        with warnings.catch_warnings():  # numpy warns of a column none of them has: NaN is the answer
            warnings.simplefilter("ignore", RuntimeWarning)
            adv = np.nanmedian(style_map.advance[idx], axis=0)  # (columns,); NaN: none of them has it
        scale = 1.0
        known = [c for c in (refs.advances if refs else {}) if c in mapped and np.isfinite(adv[chars.index(c)])]
        if known:
            ratios = [refs.advances[c] / max(adv[chars.index(c)], 1e-3) for c in known]
            scale = float(np.median(ratios))
        for i, c in enumerate(mapped):
            out[c] = float(adv[i] * scale) if np.isfinite(adv[i]) else ink_advance(outlines.get(c), s)
    for c in chars[len(mapped):]:
        out[c] = ink_advance(outlines.get(c), s)
    if refs:
        out.update(refs.advances)
    return out
