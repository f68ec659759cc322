"""A selection that cannot pick a broken letter: each candidate outline is checked for the
contour structure its letter has in this style and, for letters that are another letter
plus a stroke, for having that stroke; a candidate that fails may win its glyph only when
every candidate fails at every stage (``model.synthesis.pipeline`` then falls back to the
stage at which one passed: an unrefined candidate with its tail beats a refined one without).

``LetterCheck.build(library, z, chars, images256, ranking, refs, settings)`` gathers, once per font, from the
``Settings.neighbours`` training fonts closest to the design (``ranking``, ``model.synthesis.retrieval``: by the
references where there are any; else nearest to the code; their outlines, from the nearest-font asset; nothing
when they are not near, ``Settings.near``: a random draw's nearest fonts are other designs):
- the structures allowed for each character (``topology`` of a rendering: ink parts and
  holes, specks ignored): where at least ``agree`` of them share one, each shared by at least
  ``also``; none where they disagree (a double-storey g beside single-storey ones says
  nothing). An i or j has two parts, a J
  one, an O one hole, a B two. Where they allow several, the one the design's own image
  (``images256``, the target) has is kept, if it is one of them (``_as_drawn``);
- for each letter of ``Settings.pairs`` (Q and O, G and C, R and P, E and F, h and n, j and i, y and
  v), how much ink the stroke that tells it from its partner has: ``extra_ink``, the ink
  outside the partner grown by ``reach`` pixels, median over those fonts. A candidate with
  less than ``pair_share`` of that beyond this font's own partner (its synthesized image) is
  the partner, not the letter: a Q without its tail is an O ("QUICK" read as "OUICK"), a G
  without its spur a C. (On DejaVu Sans and Serif, Abhaya Libre, Bree Serif and Acme the
  synthesized Q image itself has no ink beyond the O image, where the fonts' own Q have
  0.008–0.025: refinement toward it removes a tail, hence the pipeline's fall-back.)
- how much each character's outline turns (``model.outline.turning``) in the one of those
  fonts whose A B a b turn most like the references (``styled``), scaled by how much more or
  less the references turn than its same letters (the median ratio, within ``style_range``: a
  design with more serifs or wigglier strokes turns more in every letter), and, where the
  library has the corpus' letter-turning table (``model.data.letter_turning``), the median of
  the ``turn_neighbours`` training fonts whose reference letters turn most like the user's
  (monospace ones for a monospace design), the two mixed (``turn_like`` of the log on the
  table's side: ``expectation``); without references, the fonts' median (of at least
  ``agree``): ``lumpiness`` of a
  candidate is |log| of its turning over that, which the pipeline's 64² and fine scores
  charge (``Settings.turn_weight``): lumpy traces turn more, traces that melted serifs less.
The letter bank was tried as a reader here and dropped: on the training fonts' own glyphs it
reads Q right 63 % of the time, l 64 %, I 69 % (``docs/measurements.md``).

Structures are taken at 256², the evaluation's size (``check_size``): at 128² a stroke's 1 px gap
at 256² closes. ``check.designs(char)`` gives the
asked fonts' own glyphs of a character, for the pipeline's last fall-back.

``check.broken(chars, outlines)`` → for each (char, outline) whether it fails.
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

import numpy as np
import torch
from scipy import ndimage

from model.outline.glyph import render_outlines
from model.outline.turning import SPECK_AREA, turning
from model.synthesis import retrieval
from model.synthesis.settings import DEFAULTS, Settings


def topology(image: np.ndarray, speck: int = DEFAULTS.speck) -> tuple:
    """(ink parts, holes) of a coverage image (ink > 0.5), parts and holes under ``speck``
    pixels ignored (scipy's ``ndimage.label``)."""
    ink = image > 0.5
    rows, cols = np.flatnonzero(ink.any(1)), np.flatnonzero(ink.any(0))
    if not len(rows):
        return 0, 0
    # the ink's box: background outside it reaches the border either way (2-3× faster at 256²)
    ink = ink[rows[0]:rows[-1] + 1, cols[0]:cols[-1] + 1]
    labels, n = ndimage.label(ink)
    parts = int((np.bincount(labels.ravel())[1:] >= speck).sum()) if n else 0
    # a background border joins every background part that reaches the edge into one
    bg, m = ndimage.label(np.pad(~ink, 1, constant_values=True))
    sizes = np.bincount(bg.ravel())
    sizes[[0, bg[0, 0]]] = 0
    return parts, int((sizes >= speck).sum())


def _renders(library, rows: list, chars: str, size: int) -> tuple:
    """(char, row) → the size² rendering of that glyph of the training font of ``row``, for
    every character the nearest-font asset holds and the font has (rendered once per font),
    and (char, row) → the ``turning`` of that glyph."""
    items = [(c, r) for c in chars if library.holds(c) for r in rows if library.has(r, c)]
    outlines = [library.glyph(r, c) for c, r in items]
    images = render_outlines(outlines, size) if items else []
    return dict(zip(items, images)), {item: turning(o) for item, o in zip(items, outlines)}


def _expected(renders: dict, agree: int, also: int, speck: int) -> dict:
    """char → the set of (parts, holes) a candidate may have: where at least ``agree`` of the
    rendered fonts share one, every structure at least ``also`` of them have (a Q whose tail
    closes a second counter and one whose tail does not are both Q)."""
    seen: dict = {}
    for (c, _), img in renders.items():
        seen.setdefault(c, []).append(topology(img, speck))
    out = {}
    for c, tops in seen.items():
        counts = Counter(tops)
        if counts.most_common(1)[0][1] >= agree:
            out[c] = {shape for shape, n in counts.items() if n >= also}
    return out


def grow(partner: np.ndarray, reach: int = DEFAULTS.reach) -> np.ndarray:
    """``partner`` grown by ``reach`` pixels (its size and weight errors absorbed)."""
    return ndimage.maximum_filter(partner, size=2 * reach + 1)


def extra_ink(image: np.ndarray, grown: np.ndarray) -> float:
    """The mean ink of ``image`` outside ``grown`` (a partner passed through ``grow``): the
    stroke a letter has beyond its partner (a Q's tail beyond its O)."""
    return float(np.clip(image - grown, 0.0, 1.0).mean())


def _pair_gaps(renders: dict, rows: list, chars: str, s: Settings) -> dict:
    """letter → the median extra ink of it over its partner in the rendered fonts."""
    out = {}
    for c, partner in s.pairs.items():
        both = [r for r in rows if (c, r) in renders and (partner, r) in renders]
        if c in chars and partner in chars and len(both) >= s.agree:
            out[c] = float(np.median([extra_ink(renders[c, r], grow(renders[partner, r], s.reach)) for r in both]))
    return out


def _median(turns: dict, rows: list, agree: int) -> dict:
    """char → the median turning of it over the fonts of ``rows`` (at least ``agree`` have it)."""
    out: dict = {}
    for (c, r), t in turns.items():
        if r in rows:
            out.setdefault(c, []).append(t)
    return {c: float(np.median(t)) for c, t in out.items() if len(t) >= agree}


def reference_turning(refs) -> dict:
    """char → the turning of each reference glyph that has ink."""
    return {c: turning(refs.outlines[c]) for c in refs.chars if refs.outlines.get(c)} if refs else {}


def _ratio(turns: dict, row: int, mine: dict) -> float | None:
    """The median ratio of the references' turning (``mine``) to the font of ``row``'s same letters."""
    q = [t / turns[c, row] for c, t in mine.items() if turns.get((c, row), 0) > 0 and t > 0]
    return float(np.median(q)) if q else None


def styled(turns: dict, rows: list, refs, s: Settings = DEFAULTS) -> dict:
    """char → the turning a letter is expected to have, from the (char, row) turnings of the
    nearest fonts. Without references: their median. With: the letters of the font among them
    whose own references' letters turn most like the user's (the median ratio closest to 1),
    × that ratio (within ``style_range``); a letter that font lacks, the median × the same ratio.
    (16 test fonts and 5 unseen, |log| of the estimate over the truth's turning: the median × the
    references' ratio to the median 0.122 / 0.145, the median of the fonts' letters each × its own
    ratio 0.119 / 0.142, the closest-turning font's 0.082 / 0.071: a serif design's nearest five
    mix serif and sans fonts, and their median is a sans.)"""
    median = _median(turns, rows, s.agree)
    mine = reference_turning(refs)
    ratios = {r: q for r in rows if (q := _ratio(turns, r, mine))}
    if not ratios:
        return median
    best = min(ratios, key=lambda r: abs(np.log(ratios[r])))
    k = float(np.clip(ratios[best], *s.style_range))
    chars = set(median) | {c for c, r in turns if r == best}
    return {c: k * (turns[c, best] if (c, best) in turns else median[c]) for c in chars}


def expectation(library, turns: dict, rows: list, refs, s: Settings = DEFAULTS) -> dict:
    """char → the expected turning (the module text): ``styled`` mixed with the letter-turning
    table's fonts that turn like the references, where the library has it and there are any."""
    mine = styled(turns, rows, refs, s)
    if library.turning is None or not refs:
        return mine
    among = library.monospaced() if refs.monospaced else None
    like = library.turning.like(reference_turning(refs), s.turn_neighbours, among)
    return {c: float(np.exp(s.turn_like * np.log(like[c]) + (1 - s.turn_like) * np.log(t))) if c in like else t
            for c, t in mine.items()}


def _as_drawn(expected: dict, images256: np.ndarray, chars: str, s: Settings) -> dict:
    """``expected`` with each letter the nearest fonts allow several structures for (a Q whose
    tail closes a second counter and one whose tail does not) narrowed to the one the design's
    own image has, where that is one of them."""
    some = [c for c, shapes in expected.items() if len(shapes) > 1 and c in chars]
    if not some:
        return expected
    drawn = _small(images256[[chars.index(c) for c in some]], s.check_size)
    out = dict(expected)
    for c, img in zip(some, drawn):
        shape = topology(img, s.speck)
        if shape in expected[c]:
            out[c] = {shape}
    return out


def thickness(image: np.ndarray) -> int:
    """The thickest stroke of a coverage image: how many pixels (chessboard steps) its deepest
    ink pixel lies from the background — a square of side 2 × that − 1 fits in its ink."""
    return int(ndimage.distance_transform_cdt(image > 0.5, metric="chessboard").max())


def _references_thickest(refs, s: Settings) -> int:
    """The thickest stroke of the references' glyphs at ``check_size`` (0 without any)."""
    drawn = [refs.outlines[c] for c in refs.chars if refs.outlines.get(c)] if refs else []
    return max((thickness(img) for img in render_outlines(drawn, s.check_size)), default=0) if drawn else 0


def _images_thickest(images256: np.ndarray, chars: str, s: Settings) -> int:
    """Without references, the thickest stroke of the synthesized images of
    ``Settings.blob_letters`` (those of ``chars``) at ``check_size``: on 30 test fonts the
    thickest stroke of any other letter of the truth is 0.8–1.3 × it, under ``blob_ratio``."""
    have = [chars.index(c) for c in s.blob_letters if c in chars]
    if not have or images256 is None:
        return 0
    return max(thickness(img) for img in _small(np.asarray(images256)[have], s.check_size))


def _small(images256: np.ndarray, size: int) -> np.ndarray:
    x = torch.from_numpy(np.asarray(images256, np.float32))[:, None]
    return torch.nn.functional.avg_pool2d(x, x.shape[-1] // size)[:, 0].numpy()


@dataclass
class LetterCheck:
    expected: dict = field(default_factory=dict)  # char → the set of (parts, holes) allowed
    gaps: dict = field(default_factory=dict)  # letter → its partner's distance in the nearest fonts
    partners: dict = field(default_factory=dict)  # letter → its partner's synthesized image at check_size², grown
    turning: dict = field(default_factory=dict)  # char → the turning expected of it (``styled``)
    fonts: list = field(default_factory=list)  # (dataset row, name, licence) of the fonts it asked
    near: object = field(default=None, repr=False, compare=False)  # the library their outlines came from

    settings: Settings = field(default=DEFAULTS, repr=False, compare=False)
    thickest: int = 0  # the references' thickest stroke (``thickness``; without any, the synthesized images'); 0: no blob check

    @classmethod
    def build(cls, library, z, chars: str, images256: np.ndarray, ranking=None, refs=None,
              s: Settings = DEFAULTS) -> "LetterCheck":
        if not library.ready:
            return cls(settings=s)
        sm = library.style_map
        idx, _ = retrieval.nearest(library, z, s.neighbours, ranking)
        dist = np.linalg.norm(sm.latents[idx] - np.asarray(z, np.float32)[None], axis=1)
        rows = [library.row(i) for i in idx]
        # only where they are near: a random draw's nearest fonts are other designs (few-shot
        # codes of unseen fonts lie 1.0–3.2 from theirs, random draws at T = 0.8 8–9.3)
        far = float(np.median(dist)) > s.near
        if far and not refs:  # a random draw: only the blob check, by its own images
            return cls(settings=s, thickest=_images_thickest(images256, chars, s))
        renders, turns = _renders(library, rows, chars, s.check_size)
        fonts = [(r, library.name(i), library.licence(i)) for r, i in zip(rows, idx)]
        if far:
            # fonts this far from the references' code say little of this style's structure:
            # only what all of them agree on (an R's one counter, an h's none); how much its
            # letters turn, the one whose A B a b turn like the references still says
            k = s.neighbours
            return cls(_expected(renders, k, k, s.speck), turning=expectation(library, turns, rows, refs, s),
                       fonts=fonts, near=library, settings=s, thickest=_references_thickest(refs, s))
        thick = _references_thickest(refs, s) if refs else _images_thickest(images256, chars, s)
        gaps = _pair_gaps(renders, rows, chars, s)
        partners = {c: grow(img, s.reach) for c, img in
                    zip(gaps, _small(images256[[chars.index(s.pairs[c]) for c in gaps]], s.check_size))} \
            if gaps else {}
        expected = _as_drawn(_expected(renders, s.agree, s.also, s.speck), images256, chars, s)
        if ranking is not None and ranking.by == "references" and len(ranking.distance) and \
                float(ranking.distance[0]) < s.same_design:
            # the first font draws the references nearly as given: its own structures are this
            # design's too (Mallanna's nearest, NATS at 0.013: its R's open bowl, its Q's tail)
            for c in expected:
                if (c, rows[0]) in renders:
                    expected[c].add(topology(renders[c, rows[0]], s.speck))
        return cls(expected, gaps, partners, expectation(library, turns, rows, refs, s), fonts, library, s, thick)

    def designs(self, char: str, may_lend=None) -> list:
        """(font name, licence, outline) of ``char`` in the fonts the check asked (those
        ``may_lend(name)`` allows), each as drawn."""
        if self.near is None or not self.near.holds(char):
            return []
        return [(name, lic, self.near.glyph(r, char)) for r, name, lic in self.fonts
                if self.near.has(r, char) and (may_lend is None or may_lend(name))]

    def lumpiness(self, char: str, outline) -> float:
        """|log| of how much more (or less) the outline turns than the nearest fonts' same
        letter (``model.outline.turning``); 0 where they say nothing."""
        want = self.turning.get(char)
        have = turning(outline, SPECK_AREA) if want else 0.0  # the specks the fine stage removes left out
        return abs(float(np.log(have / want))) if want and have > 0 else 0.0

    def broken(self, chars: list, outlines: list) -> list:
        """For each (char, outline): whether it fails the structure, is its partner or, a letter,
        holds a blob (a bullet or a pilcrow's bowl is solid by design)."""
        todo = [i for i, c in enumerate(chars) if c in self.expected or c in self.gaps or
                (self.thickest and c.isalpha())]
        out = [False] * len(chars)
        if not todo:
            return out
        s = self.settings
        for at in range(0, len(todo), s.check_sheet):  # a sheet at a time: its images stay in the cache
            part = todo[at:at + s.check_sheet]
            for i, img in zip(part, render_outlines([outlines[i] for i in part], s.check_size)):
                c = chars[i]
                wrong = c in self.expected and topology(img, s.speck) not in self.expected[c]
                if c in self.gaps and not wrong:
                    wrong = extra_ink(img, self.partners[c]) < s.pair_share * self.gaps[c]
                if self.thickest and c.isalpha() and not wrong:
                    wrong = thickness(img) > s.blob_ratio * self.thickest
                out[i] = bool(wrong)
        return out

    def mark(self, items: list, stage: str = "raw") -> None:
        """The verdict on (char, Candidate) pairs at ``stage``, on each one's attempt there (raw:
        the outline as pooled; else its latest, refined one)."""
        for _, x in items:
            if not x.attempts:
                x.attempt("raw", x.raw)
        outs = [x.raw if stage == "raw" else x.outline for _, x in items]
        for (_, x), bad in zip(items, self.broken([c for c, _ in items], outs)):
            x.last.broken, x.last.checked = bad, True
