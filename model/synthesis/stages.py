"""Refinement's two stages, run on (char, Candidate) pairs of a result's pool, each adding an
attempt to every candidate it takes (``model.synthesis.pool``) with the judge's verdict.

- ``coarse``: 64² (``Settings.coarse_steps`` at ``coarse_sizes``); frozen candidates are judged
  as they are; the letter check marks the refined outlines.
- ``fine``: 128², judged at 256² (``fine_steps``, ``fine_sizes``, ``fine_measure``), from each
  candidate's 64² outline, then skia-pathops removes overlaps; the 64² outline is kept instead
  where it scores better at 256² (``better_of``: the fine steps toward a blurred image flatten
  serifs and brackets). A frozen candidate keeps its own glyph, only its overlaps removed
  (font hygiene). The ink at 64² is recorded (the pick refuses a winner refined to nothing).

Refinement itself (``model.synthesis.refine.refine_batch``) keeps smooth nodes smooth.
"""
from __future__ import annotations

import numpy as np
import torch

from model.outline.glyph import render_outlines
from model.synthesis import judge
from model.synthesis.refine import refine_batch, remove_overlaps


def _refine(brief, outlines: list, targets, coarse: bool) -> tuple:
    """``refine_batch`` with the brief's settings: the 64² stage or the fine one."""
    s = brief.settings
    steps, sizes, measure = (s.coarse_steps, s.coarse_sizes, None) if coarse else \
        (s.fine_steps, s.fine_sizes, s.fine_measure)
    return refine_batch(outlines, targets, steps, sizes, lr=s.refine_lr, drift=s.drift, handle=s.handle,
                        measure=measure, order=s.order_weight, end_lr=s.end_lr)


def refine_coarse(brief, char: str, outline) -> list:
    """One outline of ``char`` refined at 64² (a candidate chosen before refinement reached it)."""
    (o,), _, _ = _refine(brief, [outline], torch.from_numpy(brief.images256[[brief.slot(char)]]), True)
    return o


def _frozen_l1(brief, items: list, size: int) -> list:
    """L1 of (char, candidate) pairs' raw outlines to their images at 64² or 256²."""
    if not items:
        return []
    images = brief.images64 if size == 64 else brief.images256
    drawn = render_outlines([x.raw for _, x in items], size)
    return list(np.abs(drawn - images[[brief.slot(c) for c, _ in items]]).mean((1, 2)))


def coarse(brief, items: list) -> None:
    """The 64² stage for (char, candidate) pairs, in place (frozen ones judged as they are)."""
    free = [(c, x) for c, x in items if not x.frozen]
    frozen = [(c, x) for c, x in items if x.frozen]
    outlines, after64 = [], []
    if free:
        t64 = torch.from_numpy(brief.images256[[brief.slot(c) for c, _ in free]])
        outlines, after64, _ = _refine(brief, [cand.raw for _, cand in free], t64, True)
    outlines, after64 = list(outlines) + [x.raw for _, x in frozen], list(after64) + _frozen_l1(brief, frozen, 64)
    items = free + frozen
    moved, entered = _moved(brief, items, outlines, 64), _entered_l1(brief, items, 64)
    for (c, cand), o, v, m, r in zip(items, outlines, after64, moved, entered):
        a = cand.attempt("coarse", o, l1=float(v), raw_l1=r, moved=m)
        a.score = judge.score(brief, c, float(v), o) + judge.identity_charge(brief, cand.source, r, m, cand.detail)
    judge.check(brief, items, "coarse")


def fine(brief, items: list) -> None:
    """The fine stage (128², judged at 256²) and overlap removal for (char, candidate) pairs, in place."""
    frozen = [(c, x) for c, x in items if x.frozen]
    items = [(c, x) for c, x in items if not x.frozen] + frozen
    if not items:
        return
    t256 = torch.from_numpy(brief.images256[[brief.slot(c) for c, _ in items]])
    raw_l1 = (torch.from_numpy(render_outlines([x.raw for _, x in items], 256)) - t256).abs().mean((1, 2))
    free = items[:len(items) - len(frozen)]
    outlines, after = [], []
    if free:
        start = [x.outline if x.stage == "coarse" else x.raw for _, x in free]
        outlines, after, _ = _refine(brief, start, t256[:len(free)], False)
        outlines = [remove_overlaps(o) for o in outlines]
        outlines, after = better_of(brief, free, start, outlines, list(after), t256[:len(free)])
    outlines = list(outlines) + [remove_overlaps(x.raw) for _, x in frozen]
    after = list(after) + list(raw_l1[len(free):])
    inks = render_outlines(outlines, 64).sum((1, 2))
    moved = _moved(brief, items, outlines, 256)
    for (c, x), o, v, r, k, m in zip(items, outlines, after, raw_l1, inks, moved):
        a = x.attempt("fine", o, l1=float(v), raw_l1=float(r), ink=float(k), moved=m)
        a.score = judge.fine_score(brief, c, x)
    judge.check(brief, items, "fine")


def _borrowed(brief, items: list) -> list:
    """The positions of the borrowed glyphs among (char, candidate) pairs where the identity
    charge is on (``judge.identity_charge``)."""
    if not brief.settings.identity_weight:
        return []
    return [k for k, (_, x) in enumerate(items) if x.source == "nearest"]


def _moved(brief, items: list, outlines: list, size: int) -> list:
    """How far (L1 at ``size``²) each borrowed glyph moved from the outline it entered with — what
    the identity charge needs; NaN for the others and when it is off."""
    out = [float("nan")] * len(items)
    at = _borrowed(brief, items)
    if at:
        now = render_outlines([outlines[k] for k in at], size)
        then = render_outlines([items[k][1].raw for k in at], size)
        for k, v in zip(at, np.abs(now - then).mean((1, 2))):
            out[k] = float(v)
    return out


def _entered_l1(brief, items: list, size: int) -> list:
    """The L1 at ``size``² of each borrowed glyph as it entered to its image (NaN for the others
    and when the identity charge is off)."""
    out = [float("nan")] * len(items)
    at = _borrowed(brief, items)
    if at:
        for k, v in zip(at, _frozen_l1(brief, [items[k] for k in at], size)):
            out[k] = float(v)
    return out


def better_of(brief, free: list, start: list, refined: list, after: list, t256) -> tuple:
    """Per candidate the fine outline or the one it started from (overlaps removed), whichever
    has the better selection score at 256² → (outlines, their 256² L1)."""
    before = [remove_overlaps(o) for o in start]
    l1 = np.abs(render_outlines(before, 256) - t256.numpy()).mean((1, 2))
    out, out_l1 = [], []
    for (c, _), a, la, b, lb in zip(free, refined, after, before, l1):
        keep = judge.score(brief, c, float(lb), b) < judge.score(brief, c, float(la), a)
        out.append(b if keep else a)
        out_l1.append(float(lb) if keep else float(la))
    return out, out_l1
