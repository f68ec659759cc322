"""The selection: which candidate of each glyph is refined how far, and which one wins.

Before refinement (``keep_best``): per glyph the ``Settings.keep`` best model samples stay in the
pool (``sample_rank``: those that pass the letter check first, then by raw score) and the raw
winner is the best raw score, a candidate that fails the letter check after every one that
passes. ``check_raw`` letter-checks the raw candidates ``keep_best`` can keep, as if every one
were checked (checking all 20 samples of each of 75 glyphs made the score stage 4.9 s, this 3.5 s):
the best ``keep`` samples of each glyph, and where some of them fail, the next ones in raw-score
order until ``keep`` pass (a 158-glyph font: 1,130 checked instead of 1,836).

Refinement, coarse to fine (``refine``): every candidate but the model samples after the best
``Settings.refined_samples`` (``to_refine``) is refined at 64²; per glyph each source's best goes on
to the fine stage (``survivors``) only if its 64² score is within ``fine_margin`` × the glyph's
lead + ``fine_slack`` — the lead is the best 64² score among candidates that pass the letter
check (``lead``; all, if none does); ``fine_all`` takes every source's best. The winner
(``pick``) is the best fine candidate within ``pick_margin`` × the lead + ``pick_slack`` that draws
at least ``min_ink`` of the image's ink, one that passes the letter check before any that fails.
Where every refined candidate fails, the one intact at the latest stage before wins in the
outline it passed with (``intact_instead``); where none ever passed, the closest of the letter
check's own fonts' glyphs that pass, as drawn (``designed_instead``: a stencil font retrieved
first gaps every stroke of the image) — either only within ``fallback_l1`` of the image.

The functions work on a ``model.synthesis.pipeline.Result`` (its brief, pool, choice, final
outlines and notes), in place.
"""
from __future__ import annotations

import numpy as np

from model.outline.glyph import GlyphError, path_data, render, render_outlines
from model.synthesis import judge, stages
from model.synthesis.pool import Candidate, score_entry
from model.synthesis.sources import align


def sample_rank(x: Candidate) -> tuple:
    """How model samples rank before refinement: those that pass the letter check first, then
    by raw score."""
    return x.broken, x.raw_score


def check_raw(brief, pool: dict) -> None:
    """Letter-check the raw candidates ``keep_best`` can keep (the module text)."""
    keep = brief.settings.keep
    first, ranked = [], {}
    for c, cands in pool.items():
        ranked[c] = sorted((x for x in cands if x.source == "model"), key=lambda x: x.raw_score)
        first += [(c, x) for x in cands if x.source != "model"] + [(c, x) for x in ranked[c][:keep]]
    judge.check(brief, first)
    # the later samples of a glyph whose first ones fail, in raw-score order, only as many as
    # may still be kept: past the ``keep``-th that passes, none can be (all are kept unchecked)
    short = {c: keep - sum(not x.broken for x in xs[:keep]) for c, xs in ranked.items()}
    seen = dict.fromkeys(ranked, keep)
    while True:
        ask = {c: ranked[c][seen[c]:seen[c] + n] for c, n in short.items() if n > 0 and seen[c] < len(ranked[c])}
        if not ask:
            return
        judge.check(brief, [(c, x) for c, xs in ask.items() for x in xs])
        for c, xs in ask.items():
            seen[c] += len(xs)
            short[c] -= sum(not x.broken for x in xs)


def keep_best(pool: dict, keep: int) -> tuple[dict, dict]:
    """Keep the ``keep`` best model samples per glyph (in place) → (raw, choice): the raw
    winner's outline per glyph ([] where the pool is empty) and its index."""
    raw, choice = {}, {}
    for c in pool:
        model = sorted((x for x in pool[c] if x.source == "model"), key=sample_rank)[:keep]
        pool[c] = model + [x for x in pool[c] if x.source != "model"]
        if not pool[c]:
            raw[c] = []  # nothing decodable: an empty glyph (reported in the summary)
            continue
        choice[c] = min(range(len(pool[c])), key=lambda i: (pool[c][i].broken, pool[c][i].raw_score))
        raw[c] = pool[c][choice[c]].raw
    return raw, choice


def in_margin(cand: Candidate, lead: float, margin: float, slack: float) -> bool:
    return cand.coarse_score <= margin * lead + slack


def lead(cands) -> float:
    """The best 64² score among candidates that pass the letter check (all, if none does)."""
    cands = list(cands)
    return min((x.coarse_score for x in ([x for x in cands if not x.broken] or cands)), default=0.0)


def to_refine(cands: list, refined_samples: int) -> list:
    """The candidates refinement takes: all but the model samples after the best
    ``refined_samples`` of the glyph (``sample_rank``); those stay in the pool, refined when chosen."""
    model = sorted((x for x in cands if x.source == "model"), key=sample_rank)
    later = set(map(id, model[refined_samples:]))
    return [x for x in cands if id(x) not in later]


def survivors(res, fine_all: bool) -> list:
    """Per glyph each source's best after 64², unless far behind the glyph's lead."""
    s = res.brief.settings
    out = []
    for c in res.chars:
        best = [min(mine, key=lambda x: (x.broken, x.score)) for src in res.sources
                if (mine := [x for x in res.pool.get(c, []) if x.source == src and x.stage != "raw"])]
        first = lead(best)
        out += [(c, x) for x in best if fine_all or in_margin(x, first, s.fine_margin, s.fine_slack)]
    return out


def pick(res, c: str) -> None:
    """The winner of one glyph among its fine candidates (the module text)."""
    s, brief = res.brief.settings, res.brief
    pool = res.pool.get(c)
    if pool:
        first = lead(x for x in pool if x.stage in ("coarse", "fine"))
        fine = [i for i, x in enumerate(pool) if x.stage == "fine" and in_margin(x, first, s.pick_margin, s.pick_slack)] \
            or [i for i, x in enumerate(pool) if x.stage == "fine"]  # the check moved the lead: all fine
        want = s.min_ink * float(brief.images64[brief.slot(c)].sum())
        # a candidate refined to (nearly) nothing matches a faint image well: it must not win
        inked = [i for i in fine if pool[i].ink >= max(want, 1.0)] or [i for i in fine if pool[i].ink >= 1.0]
        res.choice[c] = min(inked or fine, key=lambda i: (pool[i].broken, pool[i].score))
        if pool[res.choice[c]].broken:
            intact_instead(res, c)
        res.final[c] = res.pool[c][res.choice[c]].outline
    res.scores[c] = score_entry(res.pool, res.choice, res.budgets, c)


def intact_instead(res, c: str) -> None:
    """Every refined candidate of ``c`` fails the letter check: the one that passed at the
    latest stage (refinement pulled its tail or its dot into a faulty image) wins in the
    outline it passed with — refined at 64², or a nearest font's own glyph as aligned —
    scored at 256² like a fine candidate, unless it is over ``fallback_l1`` from the image;
    none: ``designed_instead``."""
    brief = res.brief
    order = {"coarse": 0, "raw": 1}
    # unrefined, only a designed outline will do (a raw sample or trace is no letter yet)
    passed = [i for i, x in enumerate(res.pool[c]) if x.intact and x.intact[0] in order
              and (x.intact[0] == "coarse" or x.source == "nearest")]
    if not passed:
        designed_instead(res, c)
        return
    i = min(passed, key=lambda k: (order[res.pool[c][k].intact[0]], res.pool[c][k].coarse_score))
    x = res.pool[c][i]
    stage, outline = x.intact
    img, raw = render([path_data(outline), path_data(x.raw)], 256)
    goal = brief.images256[brief.slot(c)]
    l1 = float(np.abs(img - goal).mean())
    if l1 > brief.settings.fallback_l1:
        return  # so far from the image that it is another design's shape, not this one's
    a = x.attempt("fine", outline, l1=l1, raw_l1=float(np.abs(raw - goal).mean()), broken=False,
                  ink=float(render([path_data(outline)], 64)[0].sum()))
    a.score = judge.fine_score(brief, c, x)
    res.choice[c] = i
    before = "refinement" if stage == "raw" else "its 256² stage"
    res.notes.append(f"letter check: '{c}' is {x.source} ({x.detail}) as it was before {before}: every refined "
                     f"candidate had lost part of its structure (a tail, a dot, a stroke)")


def designed_instead(res, c: str) -> None:
    """No candidate of ``c`` ever passed the letter check: the closest to the image of the
    check's own fonts' glyphs that pass, aligned as nearest-font candidates are and kept as
    drawn, wins, unless it is over ``fallback_l1`` from the image."""
    brief = res.brief
    goal = brief.images256[brief.slot(c)]
    found = [(name, lic, align(o, goal)) for name, lic, o in brief.check.designs(c, brief.lending.__contains__)]
    found = [f for f, bad in zip(found, brief.check.broken([c] * len(found), [o for _, _, o in found])) if not bad]
    if not found:
        return
    drawn = render_outlines([o for _, _, o in found], 256)
    l1 = np.abs(drawn - goal[None]).mean((1, 2))
    k = int(np.argmin(l1))
    if l1[k] > brief.settings.fallback_l1:
        return
    name, lic, outline = found[k]
    res.licences.setdefault(name, lic)  # the font now lends a glyph: its licence goes with it
    x = Candidate("nearest", name, outline)
    x.attempt("raw", outline, checked=True)
    a = x.attempt("fine", outline, l1=float(l1[k]), raw_l1=float(l1[k]),
                  ink=float(render_outlines([outline], 64)[0].sum()))
    a.score = judge.fine_score(brief, c, x)
    res.pool[c].append(x)
    res.choice[c] = len(res.pool[c]) - 1
    res.notes.append(f"letter check: '{c}' is {name}'s own, aligned to the image: no candidate had the "
                     f"structure the nearest fonts give it (its parts and holes)")


def refine(res, progress=None, fine_all: bool = False) -> None:
    """Refine a result's pool and pick each glyph's winner, in place (the module text); the
    user's kept references are left alone."""
    brief, s = res.brief, res.brief.settings
    flat = [(c, x) for c in res.chars if c not in res.kept for x in to_refine(res.pool.get(c, []), s.refined_samples)]
    if not flat:
        return
    stages.coarse(brief, flat)
    if progress:
        progress(0.5)
    stages.fine(brief, [(c, x) for c, x in survivors(res, fine_all) if c not in res.kept])
    for c in res.chars:
        if c not in res.kept:
            pick(res, c)
    if progress:
        progress(1.0)


def choose(res, char: str, index: int) -> None:
    """Switch one glyph to candidate ``index`` of its pool (refined to the fine stage first if
    it was not), in place."""
    cands = res.pool.get(char) or []
    if not 0 <= index < len(cands):
        raise GlyphError("candidate", f"'{char}' has {len(cands)} candidates; there is no number {index + 1}")
    x = cands[index]
    if x.stage != "fine":
        if x.stage == "raw" and not x.frozen:
            x.attempt("coarse", stages.refine_coarse(res.brief, char, x.raw))
        stages.fine(res.brief, [(char, x)])
    res.choice[char] = index
    res.final[char] = x.outline
    res.scores[char] = score_entry(res.pool, res.choice, res.budgets, char)
