"""The generation pipeline for one latent code: pool → scores → refinement → a ``Result``.

- ``design``: where a font's code comes from, as ``python -m model.generate`` names it:
  ``few-shot`` (references from a font file or SVG files, encoded), ``interpolate`` (two
  fonts' codes, style-map names or font files, mixed at λ = t), ``random`` (a seeded draw
  from the prior, ``model.synthesis.latent``) → a ``Design`` (code, references, default
  family name, what the summary records about it, the seconds it took).
- ``generate``: the candidate pool of ``model.synthesis.pool`` for the synthesized images
  (``Studio.images``, ``Studio.candidates``), scored, the best model samples kept, then
  ``refine_result`` unless asked not to.
- ``refine_result``: coarse to fine, only survivors go fine. A glyph's candidates are refined
  at 64² (12 steps), of its model samples only the best (``REFINED_SAMPLES``; the others stay
  in the pool for ``choose``: refining all 3 kept cost 28 % more time for 0.2 % lower L1 on 6
  unseen fonts; 30 steps at 64² and a margin of 1.5 cost 15–30 % more for no lower L1 on 3
  of them and 2 random draws, ``docs/measurements.md``); per glyph each source's best goes on
  to 128² (15 steps, judged at 256²: ``fine_stage``) only if its 64² score is within
  ``FINE_MARGIN`` × the glyph's best + ``FINE_SLACK`` (1.0, 0: the best that passes the
  letter check, and any better one that fails it; the 64² score charges lumps as the fine
  score does, so the lumpy trace that fits best need not be the one that goes on);
  skia-pathops removes overlaps; the best by the
  fine score (``fine_score``: the selection score plus ``TURN_WEIGHT`` × how far its turning
  is from the nearest fonts' letter) wins among the fine candidates within the margin that
  draw at least ``MIN_INK`` of the synthesized image's ink (``COARSE``, ``FINE``: steps per
  size of ``model.synthesis.refine.refine_batch``, which keeps smooth nodes smooth).
  At every stage a candidate that fails the letter check (``model.synthesis.letter_check``:
  the parts and holes its letter has in the nearest fonts, the stroke that tells a Q from
  an O) ranks after all that pass, and the margin counts from the best that passes; where
  every refined candidate fails, the one intact before (``_intact_instead``) wins, and where
  none ever passed, the closest of the check's own fonts' glyphs that pass, as drawn
  (``_designed_instead``: a stencil font retrieved first gaps every stroke of the image).
  ``tests/test_pool.py`` holds the margin rule to within 0.002 L1 of the best single source.
- ``choose``: switch one glyph to another candidate of its pool (refined first).

Seconds per stage go into ``Result.seconds`` (encode, decode, pool, score, refine, total),
which the summary and ``python -m model.bench generate`` report.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import torch

from model.outline import fontinfo
from model.outline.charset import LETTERS
from model.outline.fontinfo import FontInfo
from model.outline.glyph import GlyphError, command_count, path_data, render, render_outlines
from model.synthesis import fontmeta
from model.synthesis import pool as P
from model.synthesis import retrieval, target
from model.synthesis.limits import check_generation, check_int, check_range, check_temperature
from model.synthesis.draws import checked_random_latent
from model.synthesis.fitting import MAX_STEPS as FIT_MAX, STEPS as FIT_STEPS
from model.synthesis.latent import RANDOM_TEMPERATURE, interpolate
from model.synthesis.letter_check import LetterCheck
from model.synthesis.references import References
from model.synthesis.refine import refine_batch, remove_overlaps
from model.synthesis.retrieval import Retrieval

REFINED_SAMPLES = 1  # model samples per glyph refinement takes (of the ``keep`` in the pool)
# a source's best goes to the fine stage if its 64² score is within FINE_MARGIN × the glyph's
# best that passes the letter check + FINE_SLACK: that best, and those that beat it but fail
# the check (the fine stage may mend them). Simulated on 14 test fonts with every source's
# best refined to 256² (pool L1 to the truth): margin 1.25 + 0.002 0.02657 with 106 fine
# candidates a font, 1.0 + 0 0.02651 with 58, the leader alone 0.02661 with 48
FINE_MARGIN = 1.0
FINE_SLACK = 0.0
# the pick is among the fine candidates within this wider margin (all of them, unless
# ``fine_all`` took every source's best to the fine stage)
PICK_MARGIN = 1.25
PICK_SLACK = 0.002
MIN_INK = 0.25  # a winner draws at least this share of the synthesized image's ink (where any can)
# score per unit of |log| turning beyond or short of the expected turning (``LetterCheck.turning``).
# Session 11, 16 test fonts simulated on their pools: 0.05 0.147 / 0.02905 (turning error / 256²
# L1 to the truth), 0.1 0.138 / 0.02928, 0.2 0.137 / 0.02964. Session 12, with refinement that
# no longer adds lumps, the corpus' fonts in the expectation and the 64² outline kept where the
# fine steps flatten it, the whole pipeline on 16 test fonts / 5 unseen families: 0.1 0.102 /
# 0.085 (L1 0.0300 / 0.0343; before keeping the 64² outline), 0.2 0.090 / 0.072 (0.0300 /
# 0.0344), 0.3 0.091 / 0.066 (0.0302 / 0.0348)
TURN_WEIGHT = 0.2
FALLBACK_L1 = 0.12  # an intact fall-back (letter check) may be this far from the image (L1 at 256²), no more
# the 64² stage: 12 steps. On 8 test fonts (the whole pipeline, the pool's 256² L1 to the truth,
# turning error, letters whose parts/holes differ, seconds of refinement on 1 thread): 20 steps
# 0.0260 / 0.140 / 1.25 / 6.9 s, 15 0.0256 / 0.137 / 1.25 / 6.1 s, 12 0.0257 / 0.142 / 1.0 / 5.1 s
COARSE = dict(steps=(12,), sizes=(64,))
# the fine stage: 15 steps at 128², judged at 256². On 6 test fonts (the pick's 256² L1 to the
# truth, the same survivors): 20 at 128² + 10 at 256² 0.02690 in 5.9 s a font (1 thread),
# 10 + 5 0.02701, 8 at 256² 0.02691, 15 at 128² 0.02675 in 2.3 s
FINE = dict(steps=(15,), sizes=(128,), measure=256)


@dataclass
class Result:
    """One generated alphabet: everything the CLI writes and the app shows. Its glyphs are
    those of ``chars`` (the checkpoint's set), in the order of the images."""

    z: np.ndarray
    images64: np.ndarray  # (len(chars), 64, 64) the target: synthesized, or more (``target``)
    images256: np.ndarray  # (len(chars), 256, 256) super-resolved (and, with references, blended)
    raw: dict  # char → outline (best-scoring candidate, unrefined)
    final: dict  # char → outline (refined, or raw with --no-refine)
    advances: dict  # char → em
    references: list
    seconds: dict
    scores: dict = field(default_factory=dict)  # char → {"raw_l1":…, "refined_l1":…}
    nearest: list = field(default_factory=list)  # [(full name, distance)]
    notes: list = field(default_factory=list)
    pool: dict = field(default_factory=dict)  # char → [Candidate], kept for refinement and switching
    choice: dict = field(default_factory=dict)  # char → index of the chosen candidate in its pool
    budgets: dict = field(default_factory=dict)  # char → typical command count
    sources: list = field(default_factory=list)
    compactness: float = P.COMPACTNESS
    refined: bool = False
    chars: str = LETTERS  # the characters of the glyphs and images, in slot order
    kept: list = field(default_factory=list)  # reference characters kept as the user gave them
    info: FontInfo = None  # metrics and style of the font files (``model.synthesis.fontmeta``)
    refs: References | None = None
    licences: dict = field(default_factory=dict)  # full name → licence of the fonts that lent candidates
    check: LetterCheck = field(default_factory=LetterCheck)  # the letter check of this code's glyphs
    retrieval: Retrieval | None = None  # the training fonts closest to the design (``model.synthesis.retrieval``)
    target: list = field(default_factory=list)  # [(source, weight)] of the images (``model.synthesis.target``)
    synthesized: tuple = ()  # (64², 256²): DeepVecFont's own images, where ``images*`` are a target made of more

    def slot(self, char: str) -> int:
        """The index of a character's images."""
        return self.chars.index(char)


# ------------------------------------------------------------------------ designs


@dataclass
class Design:
    """A font's code and where it came from."""

    z: np.ndarray
    refs: References | None
    name: str  # the family name unless one is given
    extra: dict  # what summary.json records about the design
    seconds: float = 0.0  # reading and encoding the references, or finding the codes


def design(studio, cmd: str, font: str | None = None, svg: list | None = None, chars: str | None = None,
           a: str | None = None, b: str | None = None, t: float = 0.5, seed: int = 0,
           temperature: float = RANDOM_TEMPERATURE, fit_steps: int = FIT_STEPS, svg_scale: float = 1.0,
           svg_shift: float = 0.0) -> Design:
    """The code of ``few-shot`` (``font`` or ``svg``, ``chars``; ``svg_scale``, ``svg_shift``:
    a person's correction of the SVG files' placement), ``interpolate`` (``a``,
    ``b``, ``t``) or ``random`` (``seed``, ``temperature``)."""
    refs, extra = None, {}
    t0 = time.perf_counter()
    if cmd == "few-shot":
        if bool(font) == bool(svg):
            raise GlyphError("references", "give either --font FILE or --svg FILE …")
        if chars is not None and not chars.strip():
            raise GlyphError("references", "--chars is empty: name 1 to 8 reference characters, e.g. ABab")
        refs = studio.references_from_font(font, chars or "ABab") if font else studio.references_from_svg(
            svg, chars, svg_scale, svg_shift)
        z, before, after = studio.fitted(refs, check_int(fit_steps, "--fit-steps", 0, FIT_MAX))
        name = fontmeta.family_name(refs, refs.info or fontinfo.DEFAULT)
        extra = {"fit": {"steps": fit_steps, "reference_l1_at_mu": round(before, 5),
                         "reference_l1_fitted": round(after, 5)}}
        if svg:
            extra["svg_placement"] = {"scale": float(svg_scale), "shift_em": float(svg_shift)}
    elif cmd == "interpolate":
        check_range(t, "--t", 0.0, 1.0)
        z = interpolate(studio.latent_of(a), studio.latent_of(b), t)
        name = "DVF Interpolated"
        extra = {"interpolation": {"a": a, "b": b, "t": t}}
    else:
        check_temperature(temperature)
        z, draws = checked_random_latent(studio, seed, temperature, studio.letter_bank)
        name = f"DVF Random {seed}"
        extra = {"random": {"seed": seed, "temperature": temperature, "draws": draws["draws"],
                            "passed_check": draws["passed"], "checks": draws["attempts"]}}
    return Design(z, refs, name, extra, time.perf_counter() - t0)


def make_font(studio, d: Design, **options) -> Result:
    """``generate`` for a design, its encoding time counted in the result's seconds."""
    res = generate(studio, d.z, d.refs, **options)
    res.seconds["encode"] = round(d.seconds, 3)
    res.seconds["total"] = round(res.seconds["total"] + d.seconds, 3)
    return res


# --------------------------------------------------------------------- generation


def generate(studio, z: np.ndarray, refs: References | None = None, samples: int = 20, refine: bool = True,
             seed: int = 0, temperature: float = 0.6, keep: int = 3, sources=P.DEFAULT_SOURCES, k_nearest: int = 1,
             compactness: float = P.COMPACTNESS, progress=None, keep_references: bool = True,
             check_letters: bool = True, blend: bool = True) -> Result:
    """The whole pipeline for one latent code: gather the candidate pool (``sources``:
    model samples, the ``k_nearest`` training fonts' glyphs aligned to the synthesized
    image, the synthesized image traced and simplified), score every candidate with
    cairo against the synthesized image, keep the ``keep`` best model samples, then
    refine (``refine=False`` stops before; ``refine_result`` can finish the same
    result later). The selection score is L1 to the synthesized image plus ``compactness`` ×
    the share of commands over the letter's budget; ``check_letters=False`` turns the letter
    check off (L1 alone decides). With references the images candidates are judged against are
    the synthesized ones blended with the retrieved fonts' glyphs (``model.synthesis.target``;
    ``blend=False``: the synthesized images alone)."""
    check_generation(samples, temperature, k_nearest, compactness, seed)
    t0 = time.perf_counter()
    sources, notes = P.check_sources(sources, studio.nearest, studio.style_map, studio.nearest_problem)
    seconds = {"encode": 0.0}
    synth64, synth256 = img64, img256 = studio.images(z)
    chars = studio.chars
    tr = time.perf_counter()
    mu = studio.encode(refs) if refs else None
    ranking = retrieval.retrieve(studio, mu if refs else z, refs)
    tgt = _target(studio, ranking, refs, z, img64, img256) if refs and blend else target.Target(img64, img256)
    img64, img256 = tgt.images64, tgt.images256
    seconds["retrieve"] = time.perf_counter() - tr
    budgets = P.budgets(studio.nearest, studio.style_map, z, refs, chars, ranking)
    pool = {c: [] for c in chars}
    if "model" in sources:
        P.add_model(pool, studio.candidates(z, samples, temperature, seed))
    t1 = time.perf_counter()
    seconds["decode"] = t1 - t0 - seconds["retrieve"]
    if "nearest" in sources:
        lacking = P.add_nearest(pool, studio.nearest, studio.style_map, z, k_nearest, img256, ranking)
        if ranking is not None and ranking.by == "references":
            P.add_retrieved(pool, studio.nearest, studio.style_map, ranking, k_nearest)
        if lacking:
            others = ", ".join(s for s in sources if s != "nearest") or "nothing"
            notes.append(f"nearest-font candidates: the nearest training fonts have no {' '.join(lacking)}; "
                         f"those glyphs pool {others} only")
    if "trace" in sources:
        P.add_trace(pool, img256, budgets)
    t2 = time.perf_counter()
    seconds["pool"] = t2 - t1
    P.score(pool, img64, budgets, compactness)
    check = LetterCheck.build(studio, z, chars, img256, ranking, refs) if check_letters else LetterCheck()
    mark_raw(check, pool, keep)
    raw, choice = P.keep_best(pool, keep)
    seconds["score"] = time.perf_counter() - t2
    seconds["refine"] = 0.0
    seconds["total"] = time.perf_counter() - t0
    res = Result(np.asarray(z), img64, img256, raw, dict(raw), {}, refs.chars if refs else [],
                 {k: round(v, 3) for k, v in seconds.items()}, pool=pool, choice=choice, budgets=budgets,
                 sources=list(sources), compactness=compactness, chars=chars, check=check)
    if refs and keep_references:
        keep_given(res, refs)
    res.retrieval, res.target, res.synthesized = ranking, tgt.weights, (synth64, synth256)
    res.advances = studio.advances(z, res.final, refs, ranking)
    res.info, res.refs = fontmeta.font_info(studio.style_map, z, refs, ranking), refs
    res.licences = fontmeta.licences(studio.style_map, pool)
    if ranking is not None:
        res.nearest = ranking.named(studio.style_map, 3)
    res.notes = (list(refs.notes) if refs else []) + notes
    for c in chars:
        res.scores[c] = P.score_entry(res, c)
    if refine:
        refine_result(res, progress)
    res.notes += fontmeta.provenance(res)["notes"]
    return res


def _target(studio, ranking, refs, z, img64, img256) -> target.Target:
    """The images a few-shot font's candidates are judged against: the retrieval-conditioned
    synthesis net's where the studio has one, else the blend (``model.synthesis.target``). The
    synthesized images' distance is the references' L1 at the code they were drawn from (the
    fitted one: on 60 test fonts the blend's 64² L1 0.0254 with it, 0.0267 with the distance at
    μ; retrieval 0.0324, the synthesized images 0.0282)."""
    far = studio.reference_l1(z, refs)
    if studio.analogy is not None:
        return target.synthesize(studio.analogy, studio.nearest, studio.style_map, ranking, refs, studio.chars,
                                 img64, img256, far, retrieval.reference_images(refs))
    return target.blend(studio.nearest, studio.style_map, ranking, studio.chars, img64, img256, far)


def mark_raw(check: LetterCheck, pool: dict, keep: int) -> None:
    """Letter-check the raw candidates ``keep_best`` can keep, as if every one were checked:
    the other sources' and each glyph's ``keep`` best model samples by raw score, and the rest
    of a glyph's samples only where one of those fails (``keep_best`` then reaches further
    down). Checking all 20 samples of each of 75 glyphs made the score stage 4.9 s, this 3.5 s
    (``python -m model.bench generate``, idle machine)."""
    first, ranked = [], {}
    for c, cands in pool.items():
        ranked[c] = sorted((x for x in cands if x.source == "model"), key=lambda x: x.raw_score)
        first += [(c, x) for x in cands if x.source != "model"] + [(c, x) for x in ranked[c][:keep]]
    check.mark(first)
    rest = [(c, x) for c, xs in ranked.items() if any(x.broken for x in xs[:keep]) for x in xs[keep:]]
    if rest:
        check.mark(rest)


def keep_given(res: Result, refs: References) -> None:
    """The user's reference glyphs become the chosen candidates of their characters, as given
    (already on the canvas; source "reference"): refinement leaves them alone, and the other
    candidates stay in the pool to switch to."""
    chars = [c for c in refs.chars if c in res.pool]
    rendered = render([path_data(refs.outlines[c]) for c in chars], 256)
    for c, img in zip(chars, rendered):
        l1 = float(np.abs(img - res.images256[res.slot(c)]).mean())
        cand = P.Candidate("reference", refs.source or "as given", refs.outlines[c], stage="fine",
                           raw_l1=l1, l1=l1, score=0.0, coarse_score=0.0, ink=float(img.sum()))
        res.pool[c].append(cand)
        res.choice[c] = len(res.pool[c]) - 1
        res.raw[c] = res.final[c] = refs.outlines[c]
        res.kept.append(c)


# --------------------------------------------------------------------- refinement


def _in_margin(cand, lead: float, margin: float = FINE_MARGIN, slack: float = FINE_SLACK) -> bool:
    return cand.coarse_score <= margin * lead + slack


def _frozen_l1(res: Result, items: list, size: int) -> list:
    """L1 of (char, candidate) pairs' raw outlines to their images at 64² or 256²."""
    if not items:
        return []
    images = res.images64 if size == 64 else res.images256
    drawn = render_outlines([x.raw for _, x in items], size)
    return list(np.abs(drawn - images[[res.slot(c) for c, _ in items]]).mean((1, 2)))


def coarse_stage(res: Result, items: list) -> None:
    """The 64² stage for (char, candidate) pairs, in place (frozen ones judged as they are)."""
    free = [(c, x) for c, x in items if not x.frozen]
    frozen = [(c, x) for c, x in items if x.frozen]
    coarse, after64 = [], []
    if free:
        t64 = torch.from_numpy(res.images256[[res.slot(c) for c, _ in free]])
        coarse, after64, _ = refine_batch([cand.raw for _, cand in free], t64, **COARSE)
    coarse, after64 = list(coarse) + [x.raw for _, x in frozen], list(after64) + _frozen_l1(res, frozen, 64)
    items = free + frozen
    for (c, cand), o, v in zip(items, coarse, after64):
        cand.outline, cand.stage, cand.l1 = o, "coarse", float(v)
        cand.score = cand.coarse_score = selection_score(res, c, float(v), o)
    res.check.mark(items, "coarse")


def fine_stage(res: Result, items: list) -> None:
    """The fine stage (128², 256²) and overlap removal for (char, candidate) pairs, in place.
    A candidate refined at 64² keeps that outline instead where it scores better at 256²
    (``_better_of``: the fine steps toward a blurred image flatten serifs and brackets)."""
    frozen = [(c, x) for c, x in items if x.frozen]
    items = [(c, x) for c, x in items if not x.frozen] + frozen
    if not items:
        return
    t256 = torch.from_numpy(res.images256[[res.slot(c) for c, _ in items]])
    raw_l1 = (torch.from_numpy(render_outlines([x.raw for _, x in items], 256)) - t256).abs().mean((1, 2))
    free = items[:len(items) - len(frozen)]
    fine, after = [], []
    if free:
        start = [x.outline if x.stage == "coarse" else x.raw for _, x in free]
        fine, after, _ = refine_batch(start, t256[:len(free)], **FINE)
        fine = [remove_overlaps(o) for o in fine]
        fine, after = _better_of(res, free, start, fine, list(after), t256[:len(free)])
    # a retrieved font's own glyph stays as drawn, only its overlaps removed (font hygiene)
    fine, after = list(fine) + [remove_overlaps(x.raw) for _, x in frozen], list(after) + list(raw_l1[len(free):])
    inks = render_outlines(fine, 64).sum((1, 2))
    for (c, x), o, v, r, k in zip(items, fine, after, raw_l1, inks):
        x.outline, x.stage, x.ink = o, "fine", float(k)
        x.raw_l1, x.l1 = float(r), float(v)
        x.score = fine_score(res, c, x)
    res.check.mark(items, "fine")


def _better_of(res: Result, free: list, start: list, fine: list, after: list, t256) -> tuple:
    """Per candidate the fine outline or the one it started from (overlaps removed), whichever
    has the better selection score at 256² → (outlines, their 256² L1)."""
    before = [remove_overlaps(o) for o in start]
    l1 = np.abs(render_outlines(before, 256) - t256.numpy()).mean((1, 2))
    out, out_l1 = [], []
    for (c, _), a, la, b, lb in zip(free, fine, after, before, l1):
        keep = selection_score(res, c, float(lb), b) < selection_score(res, c, float(la), a)
        out.append(b if keep else a)
        out_l1.append(float(lb) if keep else float(la))
    return out, out_l1


def selection_score(res: Result, c: str, l1: float, outline) -> float:
    """A refined candidate's score, at 64² and at the fine stage alike: its L1, the
    compactness penalty and ``TURN_WEIGHT`` × how far its turning is from the nearest fonts'
    same letter (where the letter check knows them)."""
    return l1 + P.compactness(command_count(outline), res.budgets[c], res.compactness) + \
        TURN_WEIGHT * res.check.lumpiness(c, outline)


def fine_score(res: Result, c: str, x) -> float:
    """A fine candidate's selection score (``selection_score`` of its 256² L1)."""
    return selection_score(res, c, x.l1, x.outline)


def _survivors(res: Result, fine_all: bool) -> list:
    """Per glyph each source's best after 64², unless far behind the glyph's best."""
    survivors = []
    for c in res.chars:
        best = [min(mine, key=lambda x: (x.broken, x.score)) for s in res.sources
                if (mine := [x for x in res.pool.get(c, []) if x.source == s and x.stage != "raw"])]
        # a source whose best is far behind at 64² does not catch up at 256²: skip it (behind
        # the best that passes the letter check, where one does)
        lead = _lead(best)
        survivors += [(c, x) for x in best if fine_all or _in_margin(x, lead)]
    return survivors


def _lead(cands) -> float:
    """The best 64² score among candidates that pass the letter check (all, if none does)."""
    cands = list(cands)
    return min((x.coarse_score for x in ([x for x in cands if not x.broken] or cands)), default=0.0)


def _pick(res: Result, c: str) -> None:
    """The winner of one glyph among its fine candidates within ``PICK_MARGIN`` of its lead."""
    if res.pool.get(c):
        lead = _lead(x for x in res.pool[c] if x.stage in ("coarse", "fine"))
        fine = [i for i, x in enumerate(res.pool[c])
                if x.stage == "fine" and _in_margin(x, lead, PICK_MARGIN, PICK_SLACK)] or \
            [i for i, x in enumerate(res.pool[c]) if x.stage == "fine"]  # the check moved the lead: all fine
        want = MIN_INK * float(res.images64[res.slot(c)].sum())
        # a candidate refined to (nearly) nothing matches a faint image well: it must not win
        inked = [i for i in fine if res.pool[c][i].ink >= max(want, 1.0)] or \
            [i for i in fine if res.pool[c][i].ink >= 1.0]
        res.choice[c] = min(inked or fine, key=lambda i: (res.pool[c][i].broken, res.pool[c][i].score))
        if res.pool[c][res.choice[c]].broken:
            _intact_instead(res, c)
        res.final[c] = res.pool[c][res.choice[c]].outline
    res.scores[c] = P.score_entry(res, c)


def _intact_instead(res: Result, c: str) -> None:
    """Every refined candidate of ``c`` fails the letter check: the one that passed at the
    latest stage (refinement pulled its tail or its dot into a faulty image) wins in the
    outline it passed with — refined at 64², or a nearest font's own glyph as aligned —
    scored at 256² like a fine candidate, unless its L1 to the image is over ``FALLBACK_L1``;
    none: the choice stays."""
    order = {"coarse": 0, "raw": 1}
    # unrefined, only a designed outline will do (a raw sample or trace is no letter yet)
    passed = [i for i, x in enumerate(res.pool[c]) if x.intact and x.intact[0] in order
              and (x.intact[0] == "coarse" or x.source == "nearest")]
    if not passed:
        _designed_instead(res, c)
        return
    i = min(passed, key=lambda k: (order[res.pool[c][k].intact[0]], res.pool[c][k].coarse_score))
    x = res.pool[c][i]
    img, raw = render([path_data(x.intact[1]), path_data(x.raw)], 256)
    goal = res.images256[res.slot(c)]
    l1 = float(np.abs(img - goal).mean())
    if l1 > FALLBACK_L1:
        return  # so far from the image that it is another design's shape, not this one's
    x.outline, x.broken, x.l1, x.raw_l1 = x.intact[1], False, l1, float(np.abs(raw - goal).mean())
    x.score = fine_score(res, c, x)
    x.stage, x.ink = "fine", float(render([path_data(x.outline)], 64)[0].sum())
    res.choice[c] = i
    before = "refinement" if x.intact[0] == "raw" else "its 256² stage"
    res.notes.append(f"letter check: '{c}' is {x.source} ({x.detail}) as it was before {before}: every refined "
                     f"candidate had lost part of its structure (a tail, a dot, a stroke)")


def _designed_instead(res: Result, c: str) -> None:
    """No candidate of ``c`` ever passed the letter check (the image itself lacks the letter's
    structure: a stencil font retrieved first puts gaps into every stroke): the closest to the
    image of the check's own fonts' glyphs that pass, aligned to the image as nearest-font
    candidates are and kept as drawn, wins, unless it is over ``FALLBACK_L1`` from the image."""
    goal = res.images256[res.slot(c)]
    found = [(name, lic, P.align(o, goal)) for name, lic, o in res.check.designs(c)]
    found = [f for f, bad in zip(found, res.check.broken([c] * len(found), [o for _, _, o in found])) if not bad]
    if not found:
        return
    drawn = render_outlines([o for _, _, o in found], 256)
    l1 = np.abs(drawn - goal[None]).mean((1, 2))
    k = int(np.argmin(l1))
    if l1[k] > FALLBACK_L1:
        return
    name, lic, outline = found[k]
    res.licences.setdefault(name, lic)  # the font now lends a glyph: its licence goes with it
    x = P.Candidate("nearest", name, outline, stage="fine", raw_l1=float(l1[k]), l1=float(l1[k]),
                    ink=float(render_outlines([outline], 64)[0].sum()), intact=("raw", outline))
    x.score = x.coarse_score = fine_score(res, c, x)
    res.pool[c].append(x)
    res.choice[c] = len(res.pool[c]) - 1
    res.notes.append(f"letter check: '{c}' is {name}'s own, aligned to the image: no candidate had the "
                     f"structure the nearest fonts give it (its parts and holes)")


def _to_refine(cands: list) -> list:
    """The candidates refinement takes: all but the model samples after the best
    ``REFINED_SAMPLES`` of the glyph (``pool.sample_rank``, as ``keep_best`` ranks); those stay in the
    pool, refined when chosen (``choose``)."""
    model = sorted((x for x in cands if x.source == "model"), key=P.sample_rank)
    later = set(map(id, model[REFINED_SAMPLES:]))
    return [x for x in cands if id(x) not in later]


def refine_result(res: Result, progress=None, fine_all: bool = False) -> Result:
    """Refine a result's pool against its synthesized images, in place (see the module
    docstring). The other candidates stay in ``res.pool`` (``choose`` switches to one).
    ``fine_all`` takes every source's best to the fine stage (the evaluation measures
    each source alone that way); the choice still follows the margin rule."""
    t2 = time.perf_counter()
    flat = [(c, cand) for c in res.chars if c not in res.kept for cand in _to_refine(res.pool.get(c, []))]
    if flat:
        coarse_stage(res, flat)
        if progress:
            progress(0.5)
        fine_stage(res, [(c, x) for c, x in _survivors(res, fine_all) if c not in res.kept])
        for c in res.chars:
            if c not in res.kept:
                _pick(res, c)
        if progress:
            progress(1.0)
    dt = time.perf_counter() - t2
    res.seconds["refine"] = round(dt, 3)
    res.seconds["total"] = round(res.seconds["total"] + dt, 3)
    res.refined = True
    return res


def choose(res: Result, char: str, index: int) -> Result:
    """Switch one glyph to another candidate of its pool (refined to the fine stage
    first if it was not), in place."""
    cands = res.pool.get(char) or []
    if not 0 <= index < len(cands):
        raise GlyphError("candidate", f"'{char}' has {len(cands)} candidates; there is no number {index + 1}")
    if cands[index].stage != "fine":
        if cands[index].stage == "raw" and not cands[index].frozen:
            t64 = torch.from_numpy(res.images256[[res.slot(char)]])
            (o,), _, _ = refine_batch([cands[index].raw], t64, **COARSE)
            cands[index].outline, cands[index].stage = o, "coarse"
        fine_stage(res, [(char, cands[index])])
    res.choice[char] = index
    res.final[char] = cands[index].outline
    res.scores[char] = P.score_entry(res, char)
    return res
