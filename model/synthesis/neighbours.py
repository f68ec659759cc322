"""Where SVG references sit across their advance, when the files do not say: from the
training fonts nearest to them.

An SVG file that is not an em-box export (a drawing tool's box around the ink, an artboard)
states no advance and no origin: ``model.outline.svg`` centres its ink on the canvas and
assumes typical side bearings. Fonts do not centre their ink: a lowercase a leans left of
its advance, an italic's ink right of it, a b's bowl pushes its ink right, and side bearings
differ by design. ``centre_by_neighbours(studio, refs)`` asks the model: the references'
code (the encoder's μ) finds the ``K_NEIGHBOURS`` training fonts nearest in style (the style
map), and each guessed letter is moved so that its ink centre sits where the median of those
fonts puts the same letter's (their canvas outlines, from the nearest-font asset), by at most
``MAX_MOVE_EM``; its advance becomes its ink width plus the median of their side bearings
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

K_NEIGHBOURS = 5
MAX_MOVE_EM = 0.15  # the most a letter is moved across (a wilder guess is the neighbours' doubt)
MIN_NEIGHBOURS = 2  # fonts that must have the letter for their median to count


def _neighbour_rows(studio, refs) -> tuple[list, list]:
    """The style-map indices and dataset rows of the training fonts nearest the references."""
    idx, _ = studio.style_map.nearest(studio.encode(refs), K_NEIGHBOURS)
    idx = [int(i) for i in idx]
    return idx, [int(studio.style_map.meta[i]["row"]) for i in idx]


def _where(studio, char: str, idx: list, rows: list) -> tuple[float, float] | None:
    """(median ink centre on the canvas, median side bearings in em) of ``char`` in the
    neighbour fonts, or None where too few of them have it."""
    col = studio.chars.index(char)
    centres, bearings = [], []
    for i, row in zip(idx, rows):
        if not studio.nearest.has(row, char):
            continue
        b = outline_bounds(studio.nearest.outline(row, char))
        if b is None:
            continue
        centres.append((b[0] + b[2]) / 2)
        adv = float(studio.style_map.advance[i, col])
        if np.isfinite(adv):
            bearings.append(adv - (b[2] - b[0]) * CANVAS_EM)
    if len(centres) < MIN_NEIGHBOURS or len(bearings) < MIN_NEIGHBOURS:
        return None
    return float(np.median(centres)), float(np.median(bearings))


def _usable(studio) -> bool:
    sm, near = studio.style_map, studio.nearest
    return (sm is not None and near is not None and getattr(sm, "advance", None) is not None
            and sm.advance.shape[1] == len(studio.chars))


def centre_by_neighbours(studio, refs):
    """``refs`` with each guessed letter (``refs.guessed``) moved across and given an advance
    from the nearest training fonts (see the module's text); unchanged when there is none to
    guess or the studio lacks its style map or nearest-font asset."""
    todo = [c for c in refs.guessed if c in studio.chars]
    if not todo or not _usable(studio):
        return refs
    idx, rows = _neighbour_rows(studio, refs)
    outlines, advances, moved = dict(refs.outlines), dict(refs.advances), []
    for c in todo:
        where = _where(studio, c, idx, rows)
        b = outline_bounds(outlines[c])
        if where is None or b is None:
            continue
        centre, bearings = where
        limit = MAX_MOVE_EM / CANVAS_EM
        dx = float(np.clip(centre - (b[0] + b[2]) / 2, -limit, limit))
        outlines[c] = canonicalize(transform_outline(outlines[c], Transform(1, 0, 0, 1, dx, 0)))
        advances[c] = round((b[2] - b[0]) * CANVAS_EM + bearings, 4)
        moved.append(f"'{c}' {dx * CANVAS_EM:+.3f} em, advance {advances[c]:.3f} em")
    if not moved:
        return refs
    names = ", ".join(studio.style_map.meta[i]["full_name"] for i in idx)
    note = (f"no advance in the files of {', '.join(c for c in todo)}: each set across its advance where the "
            f"{len(idx)} training fonts nearest in style ({names}) set that letter, with their side bearings ("
            + "; ".join(moved) + ")")
    return replace(refs, outlines=outlines, advances=advances, notes=list(refs.notes) + [note])
