"""Advance widths of a generated alphabet (em), the one owner of how a new font is spaced.

With a style map: per letter the median advance of the 5 training fonts nearest to the
code, scaled by the median ratio of the references' own advances to those (where the
references know theirs). Without one: the ink's width, kept inside a canvas centred on the
advance, plus 0.08 em of margins (0.5 em for an empty glyph). The references' own advances
always win for their letters.
"""
from __future__ import annotations

import numpy as np
from fontTools.pens.boundsPen import BoundsPen

from model.outline.glyph import CANVAS_EM, CHARS, draw_outline

NEIGHBOURS = 5  # training fonts whose advances are pooled
MARGIN_EM = 0.08  # both sides together, without a style map
EMPTY_EM = 0.5  # an empty glyph's advance, without a style map


def advances(style_map, z, outlines: dict, refs) -> dict:
    """char → advance in em for the 52 letters (see the module docstring)."""
    out = {}
    if style_map is not None:
        idx, _ = style_map.nearest(z, NEIGHBOURS)
        adv = np.median(style_map.advance[idx], axis=0)  # (52,)
        scale = 1.0
        if refs and refs.advances:
            ratios = [refs.advances[c] / max(adv[CHARS.index(c)], 1e-3) for c in refs.advances]
            scale = float(np.median(ratios))
        for i, c in enumerate(CHARS):
            out[c] = float(adv[i] * scale)
    else:
        for c in CHARS:
            b = BoundsPen(None)
            draw_outline(outlines.get(c) or [], b)
            if b.bounds:
                # the canvas is centred on the advance: keep the ink inside it with margins
                half = max(0.5 - b.bounds[0], b.bounds[2] - 0.5) * CANVAS_EM
                out[c] = 2 * half + MARGIN_EM
            else:
                out[c] = EMPTY_EM
    if refs:
        out.update(refs.advances)
    return out
