"""Where candidates come from: each source offers outlines of a font's glyphs to its pool.

A source has a ``name`` (what ``--sources`` and the summary call it) and ``offer(brief,
library, pool) → notes``, which appends its ``Candidate``s to the pool's glyphs:

- ``model`` (``Model``): the decoder's sampled sequences of the code (the studio samples
  them, ``Settings.samples`` per glyph at ``Settings.seq_temperature``);
- ``nearest`` (``Nearest``): the ``Settings.k_nearest`` closest training fonts' own glyphs
  (of those whose licence lets them lend, ``Brief.lenders``),
  scaled and moved onto the target's ink box (``align``) — with ``Settings.weight_transfer``
  also each offset to the references' weight first (``model.outline.offset``) — and, with references, the same
  fonts' glyphs as they are, where the font places them, never refined (``AsIs``: a font that
  draws the references almost exactly lends its glyphs unchanged);
- ``trace`` (``Trace``): the target image traced by vtracer and simplified to the glyph's budget;
- for an interpolation whose two fonts may lend (``Brief.blending``), ``Blend``: the two fonts'
  outlines interpolated where they are compatible (``model.synthesis.ends``), chosen as they
  are (``pipeline.keep_blends``); and in place of the nearest fonts, ``EndGlyphs``: the two
  fonts' own glyphs aligned to the target, refined like the nearest fonts' — never a third
  font's glyphs (where the licence policy keeps the two fonts out: the model's and traces' only).

``check_names`` reads the command line's names, ``usable`` drops ``nearest`` (with a note) where
the library lacks its outlines or style map. A source offers nothing for a character the
outline asset does not hold or a font lacks.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.transformPen import TransformPen

from model.data import licences as L
from model.outline.glyph import GlyphError, OutlinePen, canonicalize, draw_outline
from model.outline.offset import offset, weight_offset
from model.synthesis.pool import Candidate
from model.synthesis.trace import simplify, trace

NAMES = ("model", "nearest", "trace")


def check_names(sources: str) -> tuple:
    """The comma-separated source names of the command line, checked against ``NAMES``."""
    names = tuple(dict.fromkeys(s.strip() for s in (sources or "").split(",") if s.strip()))
    bad = [s for s in names if s not in NAMES]
    if bad or not names:
        raise GlyphError("sources", f"--sources are of {', '.join(NAMES)}, not {', '.join(bad) or 'none'}")
    return names


def usable(sources, library) -> tuple[tuple, list]:
    """The sources asked for, without repeats and checked → (sources, notes): ``nearest`` is
    dropped, with a note saying why, where the outline asset or the style map is missing."""
    sources = tuple(dict.fromkeys(sources))
    bad = [s for s in sources if s not in NAMES]
    if bad or not sources:
        raise GlyphError("sources", f"candidate sources are {', '.join(NAMES)}, not {', '.join(bad) or 'none'}")
    notes = []
    if "nearest" in sources and not library.ready:
        why = library.problems.get("nearest") or "there is no style map"
        notes.append(f"nearest-font candidates are off: {why}; the pool uses "
                     f"{', '.join(s for s in sources if s != 'nearest') or 'nothing'}")
        sources = tuple(s for s in sources if s != "nearest")
        if not sources:
            raise GlyphError("sources", notes[0])
    return sources, notes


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


@dataclass
class Model:
    """The decoder's samples: a list over the pool's characters of lists of outlines."""

    samples: list
    name: str = "model"

    def offer(self, brief, library, pool: dict) -> list:
        for c, cs in zip(list(pool), self.samples):
            pool[c] += [Candidate("model", f"sample {k + 1}", o) for k, o in enumerate(cs)]
        return []


@dataclass
class Nearest:
    """The closest fonts' glyphs aligned to the target's images."""

    name: str = "nearest"

    def offer(self, brief, library, pool: dict) -> list:
        s = brief.settings
        idx = brief.borrowed(s.k_nearest)
        offered = set()
        for i in idx:
            row, name = library.row(i), library.name(i)
            d = weight_of(brief, library, row) if s.weight_transfer and brief.refs else 0.0
            for j, c in enumerate(pool):
                if library.has(row, c) and brief.lends(i, c, s.k_nearest):
                    own = library.glyph(row, c)
                    pool[c].append(Candidate("nearest", name, align(own, brief.images256[j])))
                    if abs(d) >= s.min_weight_offset:
                        pool[c].append(Candidate("nearest", name, align(offset(own, d), brief.images256[j]),
                                                 variant="weight-matched"))
                    offered.add(c)
        return [c for c in pool if c not in offered]


def weight_of(brief, library, row: int) -> float:
    """The offset that gives the library font of ``row`` the references' weight
    (``model.outline.offset.weight_offset`` on the reference letters both have)."""
    own = {c: library.glyph(row, c) for c in brief.refs.chars if library.has(row, c)}
    return weight_offset({c: brief.refs.outlines[c] for c in own}, own)


@dataclass
class AsIs:
    """With references, the closest fonts' glyphs as they are (frozen)."""

    name: str = "nearest"

    def offer(self, brief, library, pool: dict) -> list:
        if brief.lenders is None or brief.lenders.by != "references":
            return []
        idx = brief.borrowed(brief.settings.k_nearest)
        for i in idx:
            row, name = library.row(i), library.name(i)
            for c in pool:
                if library.has(row, c) and brief.lends(i, c, brief.settings.k_nearest):
                    pool[c].append(Candidate("nearest", name, library.glyph(row, c), frozen=True))
        return []


@dataclass
class Blend:
    """An interpolation's glyphs from its two fonts' outlines (frozen: they are the design)."""

    name: str = "blend"

    def offer(self, brief, library, pool: dict) -> list:
        e = brief.ends
        for c in pool:
            o = e.blend(c)
            if o:
                pool[c].append(Candidate("blend", " × ".join(e.names), o, frozen=True))
        return [c for c in pool if not pool[c] or pool[c][-1].source != "blend"]


@dataclass
class EndGlyphs:
    """An interpolation's two fonts' own glyphs aligned to the target (refined like the
    nearest fonts'), for the glyphs their outlines cannot be interpolated."""

    name: str = "nearest"

    def offer(self, brief, library, pool: dict) -> list:
        for j, c in enumerate(pool):
            for end in (brief.ends.a, brief.ends.b):
                if end.outlines.get(c):
                    pool[c].append(Candidate("nearest", end.name, align(end.outlines[c], brief.images256[j])))
        return []


@dataclass
class Trace:
    """Each target image traced and simplified to its glyph's budget."""

    name: str = "trace"

    def offer(self, brief, library, pool: dict) -> list:
        s = brief.settings
        for j, c in enumerate(pool):
            img = brief.images256[j]
            # a faint image (a weak model) is traced at half its own peak
            traced = trace(img, threshold=min(0.5, max(0.05, 0.5 * float(img.max()))))
            if traced:
                pool[c].append(Candidate("trace", "vtracer", simplify(traced, brief.budgets[c], s.corner_deg,
                                                                       s.trace_tol, s.trace_max_tol)))
        return []


def gather(brief, library, sources: tuple, samples: list | None) -> tuple[dict, list]:
    """The pool of the sources named (model samples first, then the nearest fonts', then
    traces) → (pool, notes)."""
    pool = {c: [] for c in brief.chars}
    notes = []
    if "model" in sources:
        Model(samples).offer(brief, library, pool)
    if brief.blending:
        unmatched = Blend().offer(brief, library, pool)
        if unmatched:
            notes.append(f"interpolated outlines: {' '.join(unmatched)} of {' and '.join(brief.ends.names)} are "
                         f"drawn too differently to interpolate point for point; those glyphs are the model's "
                         f"and traces' of the interpolated code" +
                         (", or the two fonts' own refined toward it" if "nearest" in sources else ""))
        if "nearest" in sources:
            EndGlyphs().offer(brief, library, pool)
    elif brief.between:
        refused = [e.name for e in (brief.ends.a, brief.ends.b) if not L.allowed(e.entry, brief.settings.licences)]
        notes.append(f"interpolated outlines are off: the licence of {' and '.join(refused)} does not let its "
                     f"glyphs into a font you may ship under the OFL (allow any licence to use them); every glyph "
                     f"is the model's or a trace of the interpolated code, none a third font's")
    elif "nearest" in sources:
        lacking = Nearest().offer(brief, library, pool)
        AsIs().offer(brief, library, pool)
        if lacking:
            others = ", ".join(s for s in sources if s != "nearest") or "nothing"
            notes.append(f"nearest-font candidates: the nearest training fonts have no {' '.join(lacking)}; "
                         f"those glyphs pool {others} only")
    if "trace" in sources:
        Trace().offer(brief, library, pool)
    return pool, notes
