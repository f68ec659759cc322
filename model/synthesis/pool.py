"""The candidate pool: per glyph the outlines refinement may start from, and their scores.

The one owner of
- the sources (``SOURCES``): ``model`` (sampled sequences of the decoder), ``nearest`` (the
  k nearest training fonts' own glyphs, from ``model.data.nearest``, scaled and moved onto
  the synthesized image's ink box by ``align``), ``trace`` (the synthesized 256² image
  traced by vtracer and simplified to the letter's budget, ``model.synthesis.trace``);
  ``check_sources`` turns ``nearest`` off, with a note, where its asset or the style map
  is missing;
- the command budget per glyph (``budgets``);
- the selection score: L1 to the synthesized image plus ``COMPACTNESS`` × (commands /
  budget − 1)⁺ (``compactness``); ``score`` gives every candidate its cheap score (cairo at
  64²), ``keep_best`` keeps the ``keep`` best model samples and picks the raw winner, a
  candidate that fails the letter check (``Candidate.broken``) after all that pass;
- how a candidate is written down (``candidate_row``, ``score_entry``), for the summary.

``Candidate`` is one outline of a glyph with its history through refinement; a pool is
{char: [Candidate]} over the characters the checkpoint draws, in the order of its
synthesized images (``Studio.chars``): the functions here take the pool's own key order as
the images' order. The nearest-font source offers nothing for a character its asset does
not hold (the shipped asset holds the letters only) or a nearest font lacks.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.transformPen import TransformPen

from model.outline.charset import LETTERS
from model.outline.glyph import GlyphError, OutlinePen, canonicalize, command_count, draw_outline, render_outlines
from model.synthesis import retrieval
from model.synthesis.trace import simplify, trace

SOURCES = ("model", "nearest", "trace")
DEFAULT_SOURCES = SOURCES
COMPACTNESS = 0.005  # selection score: L1 + this × (commands / budget − 1)⁺
DEFAULT_BUDGET = 25.0  # commands per letter when neither references nor the outline asset say
# The corpus' mean command count of each digit and mark (data/corpus75, training split, 4403
# fonts, over the fonts that have the glyph) and of the 52 letters together: the budgets of
# the characters an outline asset does not hold (``budgets``)
TYPICAL_COMMANDS = {"0": 19.7, "1": 12.7, "2": 22.1, "3": 28.5, "4": 19.9, "5": 24.2, "6": 26.2, "7": 11.8,
                    "8": 31.1, "9": 26.1, ".": 7.0, ",": 9.5, ":": 14.0, ";": 16.4, "!": 14.1, "?": 26.7,
                    "'": 6.6, '"': 13.3, "-": 5.8, "(": 11.8, ")": 11.8, "&": 37.0, "/": 6.4}
TYPICAL_LETTER = 20.7


@dataclass
class Candidate:
    """One candidate outline of a glyph in the pool."""

    source: str  # model | nearest | trace | reference (the user's own glyph, kept as given)
    detail: str  # "sample 3", the nearest font's name, "vtracer"
    raw: list  # the outline as it entered the pool
    outline: list = None  # refined as far as ``stage``
    stage: str = "raw"  # raw | coarse (64²) | fine (256², overlaps removed)
    raw_score: float = float("nan")  # cairo L1 at 64² to the synthesized image (+ compactness)
    raw_l1: float = float("nan")  # L1 at 256² before refinement (fine candidates)
    l1: float = float("nan")  # L1 at 256² after refinement (fine) or at 64² (coarse)
    score: float = float("nan")
    coarse_score: float = float("nan")  # score after the 64² stage
    ink: float = 0.0  # coverage sum at 64² of the fine outline
    frozen: bool = False  # judged as it is, never refined (a retrieved font's own glyph)
    broken: bool = False  # fails the letter check at its stage (``model.synthesis.letter_check``)
    intact: tuple = None  # (stage, outline): the latest stage at which it passed the check

    def __post_init__(self):
        if self.outline is None:
            self.outline = self.raw

    @property
    def commands(self) -> int:
        return command_count(self.outline)

    def label(self) -> str:
        return {"model": f"model {self.detail}",
                "nearest": f"nearest font {self.detail}" + (", as it is" if self.frozen else ""),
                "trace": f"traced image ({self.detail})",
                "reference": f"your reference ({self.detail})"}.get(self.source, self.source)


def compactness(commands: int, budget: int, weight: float) -> float:
    """The selection score's penalty for commands over the letter's budget."""
    return weight * max(0.0, commands / max(budget, 1) - 1.0)


# ------------------------------------------------------------------------ sources


def check_source_names(sources: str) -> tuple:
    """The comma-separated source names of the command line, checked against ``SOURCES``."""
    names = tuple(dict.fromkeys(s.strip() for s in (sources or "").split(",") if s.strip()))
    bad = [s for s in names if s not in SOURCES]
    if bad or not names:
        raise GlyphError("sources", f"--sources are of {', '.join(SOURCES)}, not {', '.join(bad) or 'none'}")
    return names


def check_sources(sources, nearest, style_map, nearest_problem: str | None) -> tuple[tuple, list]:
    """The sources asked for, without repeats and checked → (sources, notes): ``nearest``
    is dropped, with a note saying why, where the outline asset or the style map is missing."""
    sources = tuple(dict.fromkeys(sources))
    bad = [s for s in sources if s not in SOURCES]
    if bad or not sources:
        raise GlyphError("sources", f"candidate sources are {', '.join(SOURCES)}, not "
                         f"{', '.join(bad) or 'none'}")
    notes = []
    if "nearest" in sources and (nearest is None or style_map is None):
        why = nearest_problem or "there is no style map"
        notes.append(f"nearest-font candidates are off: {why}; the pool uses "
                     f"{', '.join(s for s in sources if s != 'nearest') or 'nothing'}")
        sources = tuple(s for s in sources if s != "nearest")
        if not sources:
            raise GlyphError("sources", notes[0])
    return sources, notes


def _typical(nearest, c: str) -> float:
    """The corpus' typical command count of a character: the outline asset's mean where it
    holds the character, else ``TYPICAL_COMMANDS`` (``TYPICAL_LETTER`` for a letter)."""
    if nearest is not None and nearest.holds(c):
        return nearest.char_commands[nearest.slot[c]]
    return TYPICAL_COMMANDS.get(c, TYPICAL_LETTER)


def _measured(nearest, style_map, z: np.ndarray, refs, chars: str, ranking=None) -> dict:
    """The budgets ``budgets`` measures (see there) → {char: count} for those it can."""
    held = [c for c in chars if nearest is not None and nearest.holds(c)]
    if refs and refs.outlines and nearest is not None:
        ratio = float(np.median([command_count(refs.outlines[c]) / max(_typical(nearest, c), 1.0)
                                 for c in refs.chars]))
        counts = nearest.char_commands * ratio
        return {c: counts[nearest.slot[c]] for c in held}
    if nearest is not None and style_map is not None:
        idx, _ = retrieval.nearest(style_map, z, 5, ranking)
        rows = [style_map.meta[i]["row"] for i in idx]
        out = {}
        for c in held:
            have = [nearest.counts(r)[nearest.slot[c]] for r in rows if nearest.has(r, c)]
            if have:
                out[c] = np.median(have)
        return out
    if refs and refs.outlines:
        mean = np.mean([command_count(o) for o in refs.outlines.values()])
        return {c: mean for c in chars if c in LETTERS}
    return {c: DEFAULT_BUDGET for c in chars if c in LETTERS}


def budgets(nearest, style_map, z: np.ndarray, refs, chars: str = LETTERS, ranking=None) -> dict:
    """Typical command count per glyph of ``chars`` for this design (at least 5).

    Where the outline asset holds a character: the corpus' mean for it scaled by how the
    references compare with the corpus' mean for their characters; with no references, the
    median of the 5 nearest training fonts that have the glyph. Without the outline asset,
    every letter gets the references' mean (or ``DEFAULT_BUDGET``).

    A character the asset does not hold (the digits and marks of a wider checkpoint with the
    letters-only asset) or no nearest font has gets the corpus' typical count for that
    character (``TYPICAL_COMMANDS``, measured on data/corpus75) scaled the way this design's
    letters compare with the corpus: × (the letters' budgets summed / their typical counts
    summed). So an ornate design gets an ornate '&', and a period stays small."""
    counts = _measured(nearest, style_map, z, refs, chars, ranking)
    letters = [c for c in counts if c in LETTERS]
    scale = float(sum(counts[c] for c in letters) / sum(_typical(nearest, c) for c in letters)) if letters else 1.0
    for c in chars:
        if c not in counts:
            counts[c] = _typical(nearest, c) * scale
    return {c: int(max(5, round(float(counts[c])))) for c in chars}


def align(outline, image: np.ndarray):
    """Scale and move an outline so that its bounding box matches the ink box (> 0.5) of an
    image of the canvas (scale kept within ½ and 2 per axis)."""
    ink = image > 0.5
    b = BoundsPen(None)
    draw_outline(outline, b)
    if not ink.any() or b.bounds is None:
        return outline
    h, w = image.shape
    cols, rows = np.nonzero(ink.any(0))[0], np.nonzero(ink.any(1))[0]
    ix0, ix1, iy0, iy1 = cols[0] / w, (cols[-1] + 1) / w, rows[0] / h, (rows[-1] + 1) / h
    bx0, by0, bx1, by1 = b.bounds
    sx = float(np.clip((ix1 - ix0) / max(bx1 - bx0, 1e-6), 0.5, 2.0))
    sy = float(np.clip((iy1 - iy0) / max(by1 - by0, 1e-6), 0.5, 2.0))
    # keep the centres together (clipped scales would otherwise shift the glyph)
    dx = (ix0 + ix1) / 2 - sx * (bx0 + bx1) / 2
    dy = (iy0 + iy1) / 2 - sy * (by0 + by1) / 2
    pen = OutlinePen()
    draw_outline(outline, TransformPen(pen, (sx, 0, 0, sy, dx, dy)))
    return canonicalize(pen.outline())


def add_model(pool: dict, samples: list) -> None:
    """Model samples (a list over the pool's characters of lists of outlines) into the pool."""
    for c, cs in zip(list(pool), samples):
        pool[c] += [Candidate("model", f"sample {k + 1}", o) for k, o in enumerate(cs)]


def add_nearest(pool: dict, nearest, style_map, z: np.ndarray, k: int, img256: np.ndarray, ranking=None) -> list:
    """The ``k`` nearest training fonts' glyphs (of ``ranking``, a ``retrieval.Retrieval``,
    where given), each aligned to its synthesized image → the characters none of them has a
    glyph for (those get no nearest-font candidate)."""
    idx, _ = retrieval.nearest(style_map, z, k, ranking)
    offered = set()
    for i in idx:
        row, name = style_map.meta[i]["row"], style_map.meta[i]["full_name"]
        for j, c in enumerate(pool):
            if nearest.has(row, c):
                pool[c].append(Candidate("nearest", name, align(nearest.outline(row, c), img256[j])))
                offered.add(c)
    return [c for c in pool if c not in offered]


def add_retrieved(pool: dict, nearest, style_map, ranking, k: int) -> None:
    """The glyphs of the ``k`` fonts closest to the references (``ranking``), as they are:
    placed where the font places them, never refined (``Candidate.frozen``), so a font that
    draws the references almost exactly can lend its own glyphs unchanged."""
    idx, _ = ranking.nearest(k)
    for i in idx:
        row, name = style_map.meta[int(i)]["row"], style_map.meta[int(i)]["full_name"]
        for c in pool:
            if nearest.has(row, c):
                pool[c].append(Candidate("nearest", name, nearest.outline(row, c), frozen=True))


def add_trace(pool: dict, img256: np.ndarray, budget: dict) -> None:
    """Each synthesized image traced and simplified to its glyph's budget."""
    for j, c in enumerate(pool):
        # a faint synthesized image (a weak model) is traced at half its own peak
        traced = trace(img256[j], threshold=min(0.5, max(0.05, 0.5 * float(img256[j].max()))))
        if traced:
            pool[c].append(Candidate("trace", "vtracer", simplify(traced, budget[c])))


# ------------------------------------------------------------------------- scores


def score(pool: dict, img64: np.ndarray, budget: dict, weight: float) -> None:
    """Every candidate's cheap score, in place: cairo L1 at 64² to the synthesized image
    plus the compactness penalty."""
    slot = {c: j for j, c in enumerate(pool)}
    flat = [(c, cand) for c in pool for cand in pool[c]]
    if flat:
        rendered = render_outlines([cand.raw for _, cand in flat], 64)
        l1 = np.abs(rendered - img64[[slot[c] for c, _ in flat]]).mean((1, 2))
        for (c, cand), v in zip(flat, l1):
            cand.raw_score = float(v) + compactness(cand.commands, budget[c], weight)


def sample_rank(x: Candidate) -> tuple:
    """How model samples rank before refinement: those that pass the letter check first, then
    by raw score."""
    return x.broken, x.raw_score


def keep_best(pool: dict, keep: int) -> tuple[dict, dict]:
    """Keep the ``keep`` best-scoring model samples per glyph (in place) → (raw, choice):
    the raw winner's outline per glyph ([] where the pool is empty) and its index."""
    raw, choice = {}, {}
    for c in pool:
        # a candidate that fails the letter check ranks after every one that passes
        model = sorted((x for x in pool[c] if x.source == "model"), key=sample_rank)[:keep]
        pool[c] = model + [x for x in pool[c] if x.source != "model"]
        if not pool[c]:
            raw[c] = []  # nothing decodable: an empty glyph (reported in the summary)
            continue
        choice[c] = min(range(len(pool[c])), key=lambda i: (pool[c][i].broken, pool[c][i].raw_score))
        raw[c] = pool[c][choice[c]].raw
    return raw, choice


# ---------------------------------------------------------------------- summaries


def _r(v):
    return None if v != v else round(float(v), 5)


def candidate_row(x: Candidate, stage: bool = False) -> dict:
    """A candidate as the summary records it (with its stage where ``stage``)."""
    row = {"source": x.source, "detail": x.detail}
    if x.frozen:
        row["as_is"] = True  # a retrieved font's own glyph, never refined
    if stage:
        row["stage"] = x.stage
    row.update({"raw_l1": _r(x.raw_l1), "refined_l1": _r(x.l1) if x.stage == "fine" else None,
                "commands": x.commands})
    return row


def score_entry(res, c: str) -> dict:
    """The summary's ``scores`` entry of one glyph: its chosen candidate and budget."""
    i = res.choice.get(c)
    if i is None:
        return {"source": None, "commands": 0}
    entry = {**candidate_row(res.pool[c][i]), "budget": res.budgets.get(c)}
    if res.pool[c][i].broken:
        entry["letter_check"] = "failed by every candidate"
    return entry
