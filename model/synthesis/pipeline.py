"""One font from its brief: gather → judge → keep → assemble, then the stages → a ``Result``.

Below the studio, which made the brief (``model.synthesis.brief``) and the model samples with
its networks (``model.synthesis.studio.Studio.font_stages``):

- ``generate(library, brief, samples, sources, seconds)`` → the raw font: every source's
  candidates into the pool (``model.synthesis.sources``); the judge's raw verdicts and the
  best model samples kept (``model.synthesis.judge``, ``selection.keep_best``); the user's
  references kept as given (``keep_given``), an interpolation's glyphs interpolated from its
  fonts' outlines (``keep_blends``); advances (``model.synthesis.spacing``), metrics
  (``fontmeta``), the licences of the fonts that lent candidates, the closest fonts' names and
  the notes (``assemble``);
- ``finish(res, refine, library)``: the stages and the pick (``refine_result`` →
  ``model.synthesis.selection.refine``), then each letter's weight moved toward what the lending
  fonts predict (``model.synthesis.ink``), unless ``refine`` is off; the provenance's notes;
- ``choose``: switch a glyph to another candidate later.

Seconds per stage go into ``Result.seconds`` (encode, retrieve, decode, pool, score, refine,
total), which the summary and ``python -m model.bench generate`` report.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from model.outline.glyph import path_data, render
from model.outline.fontinfo import FontInfo
from model.synthesis import fontmeta, ink, judge, selection, sources as S, spacing
from model.synthesis.brief import Brief
from model.synthesis.pool import Candidate, score_entry


@dataclass
class Result:
    """One generated alphabet: everything the CLI writes and the app shows. Its glyphs are
    those of ``chars`` (the checkpoint's set), in the order of the images."""

    brief: Brief  # what was known before the glyphs were chosen
    pool: dict  # char → [Candidate], kept for refinement and switching
    choice: dict  # char → index of the chosen candidate in its pool
    raw: dict  # char → outline (best-scoring candidate, unrefined)
    final: dict  # char → outline (refined, or raw without refinement)
    sources: list  # the candidate sources used
    seconds: dict
    scores: dict = field(default_factory=dict)  # char → the chosen candidate's row (``pool.score_entry``)
    advances: dict = field(default_factory=dict)  # char → em
    info: FontInfo | None = None  # metrics and style of the font files (``model.synthesis.fontmeta``)
    licences: dict = field(default_factory=dict)  # full name → licence of the fonts that lent candidates
    closest: list = field(default_factory=list)  # [(full name, distance)] of the 3 closest training fonts
    kept: list = field(default_factory=list)  # reference characters kept as the user gave them
    notes: list = field(default_factory=list)
    refined: bool = False
    weighted: list = field(default_factory=list)  # chars whose refined glyph was moved to its lenders' ink (``ink``)
    # the glyphs the written font composes from these (accented letters, combining marks, ı ȷ):
    # char → canvas outline and char → em, set when the font is written (``model.synthesis.output``)
    composed: dict = field(default_factory=dict)
    composed_advances: dict = field(default_factory=dict)

    # what the brief knows, as the writers and the app ask for it
    z = property(lambda self: self.brief.z)
    chars = property(lambda self: self.brief.chars)
    refs = property(lambda self: self.brief.refs)
    images64 = property(lambda self: self.brief.images64)
    images256 = property(lambda self: self.brief.images256)
    synthesized = property(lambda self: self.brief.synthesized)
    retrieval = property(lambda self: self.brief.ranking)
    budgets = property(lambda self: self.brief.budgets)
    check = property(lambda self: self.brief.check)
    target = property(lambda self: self.brief.target.weights)
    references = property(lambda self: list(self.brief.refs.chars) if self.brief.refs else [])
    licence_policy = property(lambda self: self.brief.settings.licences)

    def slot(self, char: str) -> int:
        """The index of a character's images."""
        return self.brief.slot(char)


def generate(library, brief: Brief, samples: list | None, sources, seconds: dict) -> Result:
    """The module text for one brief. ``samples``: the decoder's sampled outlines per glyph
    (a list over ``brief.chars``), for the model source; ``seconds``: what the studio spent on
    the brief so far. → the raw font (``finish`` refines it)."""
    s = brief.settings
    t0 = time.perf_counter()
    sources, notes = S.usable(sources, library)
    pool, lacking = S.gather(brief, library, sources, samples)
    t1 = time.perf_counter()
    judge.raw(brief, pool)
    selection.check_raw(brief, pool)
    raw, choice = selection.keep_best(pool, s.keep)
    t2 = time.perf_counter()
    seconds = {**seconds, "pool": t1 - t0, "score": t2 - t1, "refine": 0.0}
    seconds["total"] = sum(seconds.values())
    res = Result(brief, pool, choice, raw, dict(raw), list(sources), {k: round(v, 3) for k, v in seconds.items()})
    if brief.refs and s.keep_references:
        keep_given(res)
    if brief.blending:
        keep_blends(res)
    assemble(res, library, notes + lacking)
    return res


def assemble(res: Result, library, notes: list) -> None:
    """What the font says besides its outlines: advances, metrics, licences, names, notes."""
    brief = res.brief
    res.advances = spacing.advances(library, brief.z, res.final, brief.refs, brief.chars, brief.ranking,
                                    brief.settings)
    res.info = fontmeta.font_info(library.style_map, brief.z, brief.refs, brief.ranking)
    res.licences = fontmeta.licences(library.style_map, res.pool, library.licence_asset)
    if brief.ends is not None:  # the interpolation's fonts lend as themselves (a font file is in no style map)
        res.licences.update({e.name: e.entry for e in (brief.ends.a, brief.ends.b)})
    if brief.blending:
        for c in res.kept:
            res.advances[c] = brief.ends.advance(c) or res.advances[c]
    if brief.ranking is not None:
        res.closest = brief.ranking.named(library, 3)
    res.notes = (list(brief.refs.notes) if brief.refs else []) + notes + library.damaged()
    for c in brief.chars:
        res.scores[c] = score_entry(res.pool, res.choice, res.budgets, c)


def keep_given(res: Result) -> None:
    """The user's reference glyphs become the chosen candidates of their characters, as given
    (already on the canvas; source "reference"): refinement leaves them alone, and the other
    candidates stay in the pool to switch to."""
    refs = res.refs
    chars = [c for c in refs.chars if c in res.pool]
    rendered = render([path_data(refs.outlines[c]) for c in chars], 256)
    for c, img in zip(chars, rendered):
        l1 = float(np.abs(img - res.images256[res.slot(c)]).mean())
        cand = Candidate("reference", refs.source or "as given", refs.outlines[c])
        cand.attempt("fine", refs.outlines[c], l1=l1, raw_l1=l1, score=0.0, ink=float(img.sum()))
        res.pool[c].append(cand)
        res.choice[c] = len(res.pool[c]) - 1
        res.raw[c] = res.final[c] = refs.outlines[c]
        res.kept.append(c)


def keep_blends(res: Result) -> None:
    """An interpolation's glyphs interpolated from its two fonts' outlines are chosen as they
    are and never refined (``kept``); the other candidates stay in the pool to switch to."""
    for c in res.chars:
        at = [k for k, x in enumerate(res.pool[c]) if x.source == "blend"]
        if not at:
            continue
        cand = res.pool[c][at[0]]
        img = render([path_data(cand.outline)], 256)[0]
        l1 = float(np.abs(img - res.images256[res.slot(c)]).mean())
        cand.attempt("fine", cand.outline, l1=l1, raw_l1=l1, score=0.0, ink=float(img.sum()))
        res.choice[c] = at[0]
        res.raw[c] = res.final[c] = cand.outline
        res.kept.append(c)


def refine_result(res: Result, progress=None, fine_all: bool = False, library=None) -> Result:
    """Refine a result's pool and pick every glyph (``model.synthesis.selection.refine``), in
    place; the other candidates stay in the pool (``choose`` switches to one). ``fine_all``
    takes every source's best to the fine stage (the evaluation measures each source alone
    that way); the choice still follows the margin rule. With the ``library``, the picked
    glyphs' weights are then moved toward their lenders' (``model.synthesis.ink``)."""
    t = time.perf_counter()
    selection.refine(res, progress, fine_all)
    if library is not None:
        moved = ink.matched(res.brief, library, res.final, set(res.kept))
        res.final.update(moved)
        res.weighted = sorted(moved, key=res.chars.index)
    dt = time.perf_counter() - t
    res.seconds["refine"] = round(dt, 3)
    res.seconds["total"] = round(res.seconds["total"] + dt, 3)
    res.refined = True
    return res


def finish(res: Result, refine: bool, progress=None, library=None) -> Result:
    """Refine (unless ``refine`` is off) and add the provenance's notes: the font as written."""
    if refine:
        refine_result(res, progress, library=library)
    res.notes += fontmeta.provenance(res)["notes"]
    return res


def choose(res: Result, char: str, index: int) -> Result:
    """Switch one glyph to another candidate of its pool (refined to the fine stage first if it
    was not), in place."""
    selection.choose(res, char, index)
    return res
