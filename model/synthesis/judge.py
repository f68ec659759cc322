"""The judge: the verdict on one outline of one glyph, against the brief.

- ``compactness``: the penalty for commands over the letter's budget, ``Settings.compactness``
  × (commands / budget − 1)⁺;
- ``raw``: every pooled candidate's cheap score (cairo L1 at 64² to the target plus the
  compactness penalty), as its raw attempt;
- ``score``: a refined outline's selection score, at 64² and at the fine stage alike — its L1,
  the compactness penalty and ``Settings.turn_weight`` × its lumpiness: |log| of how much more
  (or less) it turns than the brief expects of that letter (``LetterCheck.lumpiness``; lumpy
  traces turn more, traces that melted serifs less);
- ``identity_charge``: at the 64² and the fine stage, a borrowed glyph (a nearest font's,
  refined or as it is) is also charged ``Settings.identity_weight`` × how much closer it stayed
  to the glyph it entered as than the image is — (L1 of the entered glyph to the image − L1 it
  moved)⁺, both at the stage's size — so that a font's glyph wins only where it was brought to
  the design, not where it is still its own font's (issue 28: outputs the visual search
  recognises as the target) — but not a twin's glyph (a font whose own letters draw the
  references: ``brief.twins``), which is the design itself; ``fine_score`` adds it to the fine
  stage's score;
- ``check``: the letter check's word on (char, candidate) pairs at a stage (``LetterCheck.mark``):
  a candidate that fails may win only where every candidate fails.
"""
from __future__ import annotations

import numpy as np

from model.outline.glyph import command_count, render_outlines


def compactness(commands: int, budget: int, weight: float) -> float:
    """The selection score's penalty for commands over the letter's budget."""
    return weight * max(0.0, commands / max(budget, 1) - 1.0)


def raw(brief, pool: dict) -> None:
    """Every candidate's raw attempt, in place: cairo L1 at 64² to the target plus compactness."""
    flat = [(c, cand) for c in pool for cand in pool[c]]
    if flat:
        rendered = render_outlines([cand.raw for _, cand in flat], 64)
        l1 = np.abs(rendered - brief.images64[[brief.slot(c) for c, _ in flat]]).mean((1, 2))
        weight = brief.settings.compactness
        for (c, cand), v in zip(flat, l1):
            cand.attempt("raw", cand.raw, score=float(v) + compactness(command_count(cand.raw), brief.budgets[c],
                                                                          weight))


def score(brief, c: str, l1: float, outline) -> float:
    """A refined outline's selection score (the module text)."""
    s = brief.settings
    return l1 + compactness(command_count(outline), brief.budgets[c], s.compactness) + \
        s.turn_weight * brief.check.lumpiness(c, outline)


def identity_charge(brief, source: str, entered_l1: float, moved: float, font: str) -> float:
    """A borrowed glyph's charge for staying its own font's (the module text); 0 for the others,
    for a twin's (``brief.twins``: its font is the design), when it is off and where nothing was
    measured."""
    w = brief.settings.identity_weight
    if not w or source != "nearest" or font in brief.twins or not (np.isfinite(moved) and np.isfinite(entered_l1)):
        return 0.0
    return w * max(0.0, entered_l1 - moved)


def fine_score(brief, c: str, x) -> float:
    """A fine candidate's selection score (``score`` of its latest attempt's 256² L1, and a
    borrowed glyph's identity charge: the module text)."""
    return score(brief, c, x.l1, x.outline) + identity_charge(brief, x.source, x.raw_l1, x.last.moved, x.detail)


def check(brief, items: list, stage: str = "raw") -> None:
    """The letter check's verdict on (char, Candidate) pairs at ``stage``, in place."""
    brief.check.mark(items, stage)
