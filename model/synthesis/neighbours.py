"""Where SVG references sit across their advance, when the files do not say: from the
training fonts nearest to them.

An SVG file that is not an em-box export (a drawing tool's box around the ink, an artboard)
states no advance and no origin: ``model.outline.svg`` centres its ink on the canvas and
assumes typical side bearings. Fonts do not centre their ink: a lowercase a leans left of
its advance, an italic's ink right of it, a b's bowl pushes its ink right, and side bearings
differ by design. ``centre_by_neighbours(library, refs, code, chars)`` asks the model: the
references' code (the encoder's μ) finds the ``Settings.neighbours`` training fonts nearest in
style (the style map), and each guessed letter is moved so that its ink centre sits where the median of those
fonts puts the same letter's (their canvas outlines, from the nearest-font asset), by at most
``Settings.max_move_em``; its advance becomes its ink width plus the median of their side bearings
(advance less ink width, from the style map's advances). Heights stay as placed: the scale
and baseline are the SVG reader's (and the person's correction of them).

Measured on the 6 fonts of families never trained on whose A B a b the model reads
(``docs/measurements.md``): A B a b exported as a drawing tool writes them, placed against
the font file's own canvas, mean L1 at 256² 0.0293 → 0.0228, advance error 0.043 → 0.034 em.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
from fontTools.misc.transform import Transform

from model.outline.glyph import CANVAS_EM, canonicalize
from model.outline.svg import outline_bounds
from model.outline.svg.geometry import transform_outline
from model.synthesis.settings import DEFAULTS, Settings


def _where(library, char: str, col: int, idx: list, rows: list, s: Settings) -> tuple[float, float] | None:
    """(median ink centre on the canvas, median side bearings in em) of ``char`` (the style
    map's advance column ``col``) in the neighbour fonts, or None where too few of them have it."""
    centres, bearings = [], []
    for i, row in zip(idx, rows):
        if not library.has(row, char):
            continue
        b = outline_bounds(library.glyph(row, char))
        if b is None:
            continue
        centres.append((b[0] + b[2]) / 2)
        adv = float(library.style_map.advance[i, col])
        if np.isfinite(adv):
            bearings.append(adv - (b[2] - b[0]) * CANVAS_EM)
    if len(centres) < s.min_neighbours or len(bearings) < s.min_neighbours:
        return None
    return float(np.median(centres)), float(np.median(bearings))


def usable(library, chars: str) -> bool:
    """Whether the library can place letters: a style map with advances of ``chars`` and outlines."""
    sm = library.style_map
    return library.ready and getattr(sm, "advance", None) is not None and sm.advance.shape[1] == len(chars)


def centre_by_neighbours(library, refs, code, chars: str, s: Settings = DEFAULTS):
    """``refs`` with each guessed letter (``refs.guessed``) moved across and given an advance
    from the training fonts nearest ``code`` (the references' μ; see the module's text);
    unchanged when there is none to guess or the library lacks its style map or outlines.
    ``chars``: the checkpoint's characters (the style map's advance columns)."""
    todo = [c for c in refs.guessed if c in chars]
    if not todo or not usable(library, chars):
        return refs
    idx, _ = library.nearest(code, s.neighbours)
    idx = [int(i) for i in idx]
    rows = [library.row(i) for i in idx]
    outlines, advances, moved = dict(refs.outlines), dict(refs.advances), []
    for c in todo:
        where = _where(library, c, chars.index(c), idx, rows, s)
        b = outline_bounds(outlines[c])
        if where is None or b is None:
            continue
        centre, bearings = where
        limit = s.max_move_em / CANVAS_EM
        dx = float(np.clip(centre - (b[0] + b[2]) / 2, -limit, limit))
        outlines[c] = canonicalize(transform_outline(outlines[c], Transform(1, 0, 0, 1, dx, 0)))
        advances[c] = round((b[2] - b[0]) * CANVAS_EM + bearings, 4)
        moved.append(f"'{c}' {dx * CANVAS_EM:+.3f} em, advance {advances[c]:.3f} em")
    if not moved:
        return refs
    names = ", ".join(library.name(i) for i in idx)
    note = (f"no advance in the files of {', '.join(c for c in todo)}: each set across its advance where the "
            f"{len(idx)} training fonts nearest in style ({names}) set that letter, with their side bearings ("
            + "; ".join(moved) + ")")
    return replace(refs, outlines=outlines, advances=advances, notes=list(refs.notes) + [note])
