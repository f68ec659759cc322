"""How many commands each glyph of a design should take: the budget the judge's compactness
charges against (``model.synthesis.judge``) and traces are simplified to.

Where the outline asset holds a character: the corpus' mean for it scaled by how the
references compare with the corpus' mean for their characters; with no references, the
median of the ``Settings.neighbours`` nearest training fonts that have the glyph. Without
the outline asset, every letter gets the references' mean (or ``Settings.default_budget``).

A character the asset does not hold (the digits and marks of a wider checkpoint with a
letters-only asset) or no nearest font has gets the corpus' typical count for that character
(``Settings.typical_commands``) scaled the way this design's letters compare with the corpus:
× (the letters' budgets summed / their typical counts summed). So an ornate design gets an
ornate '&', and a period stays small. No budget is below ``Settings.min_budget``.
"""
from __future__ import annotations

import numpy as np

from model.outline.charset import LETTERS
from model.outline.glyph import command_count
from model.synthesis import retrieval
from model.synthesis.settings import DEFAULTS, Settings


def typical(library, c: str, s: Settings = DEFAULTS) -> float:
    """The corpus' typical command count of a character: the outline asset's mean where it
    holds the character, else ``s.typical_commands`` (``s.typical_letter`` for a letter)."""
    if library.holds(c):
        return library.outlines.char_commands[library.outlines.slot[c]]
    return s.typical_commands.get(c, s.typical_letter)


def _measured(library, z: np.ndarray, refs, chars: str, ranking, s: Settings) -> dict:
    """The budgets the module text measures → {char: count} for those it can."""
    near = library.outlines
    held = [c for c in chars if library.holds(c)]
    if refs and refs.outlines and near is not None:
        ratio = float(np.median([command_count(refs.outlines[c]) / max(typical(library, c, s), 1.0)
                                 for c in refs.chars]))
        counts = near.char_commands * ratio
        return {c: counts[near.slot[c]] for c in held}
    if near is not None and library.style_map is not None:
        idx, _ = retrieval.nearest(library, z, s.neighbours, ranking)
        rows = [library.row(i) for i in idx]
        out = {}
        for c in held:
            have = [near.counts(r)[near.slot[c]] for r in rows if near.has(r, c)]
            if have:
                out[c] = np.median(have)
        return out
    if refs and refs.outlines:
        mean = np.mean([command_count(o) for o in refs.outlines.values()])
        return {c: mean for c in chars if c in LETTERS}
    return {c: s.default_budget for c in chars if c in LETTERS}


def budgets(library, z: np.ndarray, refs, chars: str = LETTERS, ranking=None, s: Settings = DEFAULTS) -> dict:
    """Typical command count per glyph of ``chars`` for this design (the module text)."""
    counts = _measured(library, z, refs, chars, ranking, s)
    letters = [c for c in counts if c in LETTERS]
    scale = float(sum(counts[c] for c in letters) / sum(typical(library, c, s) for c in letters)) if letters else 1.0
    for c in chars:
        if c not in counts:
            counts[c] = typical(library, c, s) * scale
    return {c: int(max(s.min_budget, round(float(counts[c])))) for c in chars}
