"""Generation: from references (a font file or SVG glyphs), from two fonts (interpolation) or
from a seed (random sampling) to a whole 52-letter alphabet, refined and exported.

    python -m model.generate few-shot --font FILE [--chars ABab] --out DIR
    python -m model.generate few-shot --svg A_.svg a.svg … [--chars Aa] --out DIR
    python -m model.generate interpolate --a FONT --b FONT [--t 0.5] --out DIR
    python -m model.generate random [--seed N] [--temperature T] --out DIR
    common: [--checkpoint assets/deepvecfont.pt] [--style-map assets/style_map.npz]
            [--samples 20] [--no-refine] [--name FAMILY] [--seed N]
            [--sources model,nearest,trace] [--k-nearest 1] [--compactness 0.005]

FONT in ``interpolate`` is a font's name on the style map or a font file. Every command
writes the output contract's folder (``docs/glyph-canvas.md``): ``svg/`` (refined glyphs),
``raw/`` (the best-scoring unrefined candidates), ``font.otf`` and ``summary.json`` (with,
per glyph, the winning candidate's source, its L1 to the synthesized image before and after
refinement and its command count, and the whole candidate pool).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from dataclasses import dataclass, field

import numpy as np
import torch

from model import DEFAULT_CHECKPOINT, DEFAULT_NEAREST, DEFAULT_STYLE_MAP, ROOT, cpu_threads
from model.outline.glyph import (CHARS, N_CHARS, GlyphError, GlyphTensor, OutlinePen, canonicalize, command_count,
                    draw, encode, path_data, render, svg_document, svg_filename)

SOURCES = ("model", "nearest", "trace")
DEFAULT_SOURCES = SOURCES
FINE_MARGIN = 1.5  # a source's best goes to the fine stage if within this × the glyph's best at 64²
MIN_INK = 0.25  # a winner draws at least this share of the synthesized image's ink (where any can)
# random fonts: z ~ N(0, T² I). At T = 1 (the prior itself) 80 % of the shipped checkpoint's
# draws read as a font, at T = 0.8 91 % (docs/measurements.md): the default trades a little
# variety for fewer misses
RANDOM_TEMPERATURE = 0.8
COMPACTNESS = 0.005  # selection score: L1 + this × (commands / budget − 1)⁺


@dataclass
class References:
    chars: list  # characters
    outlines: dict  # char → canonical outline
    advances: dict = field(default_factory=dict)  # char → em, where known
    notes: list = field(default_factory=list)
    source: str = ""

    def tensors(self, max_commands):
        return {c: encode(self.outlines[c], max_commands) for c in self.chars}


@dataclass
class Candidate:
    """One candidate outline of a glyph in the pool."""

    source: str  # model | nearest | trace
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

    def __post_init__(self):
        if self.outline is None:
            self.outline = self.raw

    @property
    def commands(self) -> int:
        return command_count(self.outline)

    def label(self) -> str:
        return {"model": f"model {self.detail}", "nearest": f"nearest font {self.detail}",
                "trace": f"traced image ({self.detail})"}.get(self.source, self.source)


def _in_margin(cand, lead: float) -> bool:
    return cand.coarse_score <= FINE_MARGIN * lead + 0.002


def _compact(commands: int, budget: int, weight: float) -> float:
    return weight * max(0.0, commands / max(budget, 1) - 1.0)


def _r(v):
    return None if v != v else round(float(v), 5)


def _score_entry(res, c) -> dict:
    i = res.choice.get(c)
    if i is None:
        return {"source": None, "commands": 0}
    x = res.pool[c][i]
    return {"source": x.source, "detail": x.detail, "raw_l1": _r(x.raw_l1), "refined_l1": _r(x.l1) if
            x.stage == "fine" else None, "commands": x.commands, "budget": res.budgets.get(c)}


def align(outline, image: np.ndarray):
    """Scale and move an outline so that its bounding box matches the ink box (> 0.5) of an
    image of the canvas (scale kept within ½ and 2 per axis)."""
    from fontTools.pens.boundsPen import BoundsPen
    from fontTools.pens.transformPen import TransformPen

    from model.outline.glyph import draw_outline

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
class Result:
    """One generated alphabet: everything the CLI writes and the app shows."""

    z: np.ndarray
    images64: np.ndarray  # (52, 64, 64) synthesized
    images256: np.ndarray  # (52, 256, 256) super-resolved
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
    compactness: float = COMPACTNESS
    refined: bool = False


class Studio:
    """Loads a checkpoint (and the style map) once and generates alphabets."""

    def __init__(self, checkpoint: str = DEFAULT_CHECKPOINT, style_map: str | None = DEFAULT_STYLE_MAP,
                 device: str = "cpu", nearest: str | None = DEFAULT_NEAREST):
        from model.nets.deepvecfont import load_checkpoint
        from model.data.style_map import StyleMap

        if not os.path.exists(checkpoint):
            raise FileNotFoundError(f"no checkpoint at {checkpoint}")
        self.checkpoint = checkpoint
        self.cfg, mods, self.extra = load_checkpoint(checkpoint, device)
        self.model = mods["main"]
        self.sr = mods.get("sr")
        self.style_map = StyleMap.load(style_map) if style_map and os.path.exists(style_map) else None
        self.warnings = []
        if self.style_map is not None and self.style_map.latents.shape[1] != self.cfg.latent:
            # a map made with another checkpoint would name the wrong neighbours
            self.warnings.append(f"style map {style_map} was made for a {self.style_map.latents.shape[1]}-d "
                                 f"latent, this checkpoint has {self.cfg.latent}: map ignored")
            self.style_map = None
        from model.data.nearest import NearestOutlines

        self.nearest, self.nearest_problem = None, None
        if not nearest or not os.path.exists(nearest):
            self.nearest_problem = f"{nearest or 'the nearest-font outline asset'} is missing"
        else:
            try:
                self.nearest = NearestOutlines.load(nearest)
            except (OSError, ValueError, KeyError) as e:
                self.nearest_problem = f"{nearest} is unreadable ({e})"
        if self.nearest is not None and self.style_map is not None and not self.nearest.matches(self.style_map.meta):
            self.nearest_problem = f"{nearest} holds other fonts than the style map"
            self.nearest = None

    # ------------------------------------------------------------------ references

    def references_from_font(self, path: str, chars: str = "ABab", face: int = 0) -> References:
        from model.outline.fonts import open_font

        faces = open_font(path)
        if not 0 <= face < len(faces):
            raise GlyphError("unreadable", f"{path}: no face {face}")
        f = faces[face]
        chars = _check_chars(chars)
        missing = [c for c in chars if not f.has(c)]
        if missing:
            raise GlyphError("missing-letters", f"{os.path.basename(path)} has no glyph for {' '.join(missing)}")
        outlines = {c: f.outline(c) for c in chars}
        self._check_commands(outlines)
        return References(chars, outlines, {c: f.advance(c) for c in chars},
                          source=f.metadata.get("full_name") or os.path.basename(path))

    def references_from_svg(self, files: list, chars: str | None = None) -> References:
        from model.outline.svg.reader import read_svg_glyphs

        items = [(os.path.basename(p), open(p, "rb").read()) if isinstance(p, str) else p for p in files]
        outlines, notes, advances = read_svg_glyphs(items, list(chars) if chars else None)
        self._check_commands(outlines)
        order = [c for c in CHARS if c in outlines]
        return References(order, outlines, advances, notes, source="SVG references")

    def _check_commands(self, outlines):
        for c, o in outlines.items():
            n = command_count(o)
            if n > self.cfg.max_commands:
                raise GlyphError("too-many-commands", f"reference '{c}' has {n} drawing commands; the model reads "
                                 f"at most {self.cfg.max_commands} (simplify the outline)")

    # ---------------------------------------------------------------------- latent

    def encode(self, refs: References) -> np.ndarray:
        """The references' code z = μ."""
        return self.posterior(refs)[0]

    @torch.no_grad()
    def posterior(self, refs: References) -> tuple:
        """The encoder's (μ, log σ²) for the references, each (latent,)."""
        if not 1 <= len(refs.chars) <= 8:
            raise GlyphError("references", f"give 1 to 8 reference glyphs, not {len(refs.chars)}")
        cfg = self.cfg
        tensors = refs.tensors(cfg.max_commands)
        R, T, S = len(refs.chars), cfg.rows, cfg.image_size
        images = render([path_data(tensors[c]) for c in refs.chars], S)
        mu, logvar = self.model.encode(
            torch.from_numpy(images)[None],
            torch.from_numpy(np.stack([tensors[c].types for c in refs.chars]).astype(np.int64))[None],
            torch.from_numpy(np.stack([tensors[c].args for c in refs.chars]))[None],
            torch.tensor([[CHARS.index(c) for c in refs.chars]]),
            torch.tensor([[tensors[c].length for c in refs.chars]]),
            torch.ones(1, R, dtype=torch.bool))
        return mu[0].numpy(), logvar[0].numpy()

    def latent_of(self, font: str) -> np.ndarray:
        """A font's code: a style-map name, or a font file encoded from A B a b."""
        if os.path.exists(font):
            return self.encode(self.references_from_font(font, "ABab"))
        if self.style_map is None:
            raise GlyphError("unknown-font", f"'{font}' is not a file and there is no style map to look it up")
        try:
            return self.style_map.latents[self.style_map.find(font)]
        except KeyError as e:
            raise GlyphError("unknown-font", e.args[0]) from None

    # -------------------------------------------------------------------- decoding

    @torch.no_grad()
    def images(self, z: np.ndarray):
        zt = torch.from_numpy(np.asarray(z, np.float32))[None].expand(N_CHARS, -1)
        img64 = self.model.decode_image(zt, torch.arange(N_CHARS))
        img256 = self.sr(img64) if self.sr is not None else torch.nn.functional.interpolate(
            img64[:, None], scale_factor=4, mode="bilinear")[:, 0]
        return img64.numpy(), img256.numpy()

    @torch.no_grad()
    def preview(self, z: np.ndarray, chars: str = CHARS):
        """The cheap view of a code, for live sliders: synthesized 64² images and one greedy
        (temperature ≈ 0) vector glyph per character, unrefined. → (images (n, 64, 64),
        {char: outline})."""
        from model.synthesis.refine import merge_ends

        idx = torch.tensor([CHARS.index(c) for c in chars])
        zt = torch.from_numpy(np.asarray(z, np.float32))[None].expand(len(chars), -1).contiguous()
        img = self.model.decode_image(zt, idx).numpy()
        types, args = self.model.sample_sequences(zt, idx, n=1, temperature=0.0)
        outlines = {}
        for i, c in enumerate(chars):
            pen = OutlinePen()
            draw(GlyphTensor(types[i, 0].numpy(), args[i, 0].numpy()), pen)
            outlines[c] = canonicalize(merge_ends(pen.outline()))
        return img, outlines

    @torch.no_grad()
    def candidates(self, z: np.ndarray, n: int = 20, temperature: float = 0.6, seed: int = 0):
        """n sampled outlines per character: list (52) of lists of outlines."""
        from model.synthesis.refine import merge_ends

        gen = torch.Generator().manual_seed(seed)
        zt = torch.from_numpy(np.asarray(z, np.float32))[None].expand(N_CHARS, -1).contiguous()
        types, args = self.model.sample_sequences(zt, torch.arange(N_CHARS), n=n, temperature=temperature,
                                                  generator=gen)
        out = []
        for c in range(N_CHARS):
            cands = []
            for k in range(n):
                pen = OutlinePen()
                draw(GlyphTensor(types[c, k].numpy(), args[c, k].numpy()), pen)
                o = merge_ends(pen.outline())
                if o:
                    cands.append(canonicalize(o))
            out.append(cands)
        return out

    # ------------------------------------------------------------------- the pool

    def budgets(self, z: np.ndarray, refs: References | None) -> dict:
        """Typical command count per letter for this design: the corpus' mean per letter
        scaled by how the references compare with the corpus' mean for their letters; with
        no references, the median of the 5 nearest training fonts; without the outline
        asset, the references' mean (or the corpus mean of 25)."""
        typical = None if self.nearest is None else self.nearest.char_commands
        if refs and refs.outlines and typical is not None:
            ratio = float(np.median([command_count(refs.outlines[c]) / max(typical[CHARS.index(c)], 1.0)
                                     for c in refs.chars]))
            counts = typical * ratio
        elif typical is not None and self.style_map is not None:
            idx, _ = self.style_map.nearest(z, 5)
            counts = np.median(np.stack([self.nearest.counts(self.style_map.meta[i]["row"]) for i in idx]), 0)
        elif refs and refs.outlines:
            counts = np.full(N_CHARS, np.mean([command_count(o) for o in refs.outlines.values()]))
        else:
            counts = np.full(N_CHARS, 25.0)
        return {c: int(max(5, round(float(counts[i])))) for i, c in enumerate(CHARS)}

    def _sources(self, sources) -> tuple[tuple, list]:
        sources = tuple(dict.fromkeys(sources))
        bad = [s for s in sources if s not in SOURCES]
        if bad or not sources:
            raise GlyphError("sources", f"candidate sources are {', '.join(SOURCES)}, not "
                             f"{', '.join(bad) or 'none'}")
        notes = []
        if "nearest" in sources and (self.nearest is None or self.style_map is None):
            why = self.nearest_problem or "there is no style map"
            notes.append(f"nearest-font candidates are off: {why}; the pool uses "
                         f"{', '.join(s for s in sources if s != 'nearest') or 'nothing'}")
            sources = tuple(s for s in sources if s != "nearest")
            if not sources:
                raise GlyphError("sources", notes[0])
        return sources, notes

    def generate(self, z: np.ndarray, refs: References | None = None, samples: int = 20, refine: bool = True,
                 seed: int = 0, temperature: float = 0.6, keep: int = 3, sources=DEFAULT_SOURCES,
                 k_nearest: int = 1, compactness: float = COMPACTNESS, progress=None) -> Result:
        """The whole pipeline for one latent code: gather the candidate pool (``sources``:
        model samples, the ``k_nearest`` training fonts' glyphs aligned to the synthesized
        image, the synthesized image traced and simplified), score every candidate with
        cairo against the synthesized image, keep the ``keep`` best model samples, then
        refine (``refine=False`` stops before; ``Studio.refine`` can finish the same result
        later). The selection score is L1 to the synthesized image plus ``compactness`` ×
        the share of commands over the letter's budget."""
        from model.synthesis.trace import simplify, trace

        t0 = time.perf_counter()
        sources, notes = self._sources(sources)
        seconds = {"encode": 0.0}
        img64, img256 = self.images(z)
        budgets = self.budgets(z, refs)
        pool = {c: [] for c in CHARS}
        if "model" in sources:
            for c, cs in zip(CHARS, self.candidates(z, samples, temperature, seed)):
                pool[c] += [Candidate("model", f"sample {k + 1}", o) for k, o in enumerate(cs)]
        t1 = time.perf_counter()
        seconds["decode"] = t1 - t0
        if "nearest" in sources:
            idx, _ = self.style_map.nearest(z, k_nearest)
            for i in idx:
                row, name = self.style_map.meta[i]["row"], self.style_map.meta[i]["full_name"]
                for j, c in enumerate(CHARS):
                    pool[c].append(Candidate("nearest", name, align(self.nearest.outline(row, c), img256[j])))
        if "trace" in sources:
            for j, c in enumerate(CHARS):
                # a faint synthesized image (a weak model) is traced at half its own peak
                traced = trace(img256[j], threshold=min(0.5, max(0.05, 0.5 * float(img256[j].max()))))
                if traced:
                    pool[c].append(Candidate("trace", "vtracer", simplify(traced, budgets[c])))
        t2 = time.perf_counter()
        seconds["pool"] = t2 - t1
        # score every candidate cheaply with cairo against the synthesized image
        flat = [(c, cand) for c in CHARS for cand in pool[c]]
        if flat:
            rendered = render([path_data(cand.raw) for _, cand in flat], 64)
            l1 = np.abs(rendered - img64[[CHARS.index(c) for c, _ in flat]]).mean((1, 2))
            for (c, cand), v in zip(flat, l1):
                cand.raw_score = float(v) + _compact(cand.commands, budgets[c], compactness)
        raw, choice = {}, {}
        for c in CHARS:
            model = sorted((x for x in pool[c] if x.source == "model"), key=lambda x: x.raw_score)[:keep]
            pool[c] = model + [x for x in pool[c] if x.source != "model"]
            if not pool[c]:
                raw[c] = []  # nothing decodable: an empty glyph (reported in the summary)
                continue
            choice[c] = min(range(len(pool[c])), key=lambda i: pool[c][i].raw_score)
            raw[c] = pool[c][choice[c]].raw
        seconds["score"] = time.perf_counter() - t2
        seconds["refine"] = 0.0
        seconds["total"] = time.perf_counter() - t0
        res = Result(np.asarray(z), img64, img256, raw, dict(raw), {}, refs.chars if refs else [],
                     {k: round(v, 3) for k, v in seconds.items()}, pool=pool, choice=choice, budgets=budgets,
                     sources=list(sources), compactness=compactness)
        res.advances = self.advances(z, res.final, refs)
        if self.style_map is not None:
            idx, d = self.style_map.nearest(z, 3)
            res.nearest = [(self.style_map.meta[i]["full_name"], float(dd)) for i, dd in zip(idx, d)]
        res.notes = (list(refs.notes) if refs else []) + notes
        for c in CHARS:
            res.scores[c] = _score_entry(res, c)
        if refine:
            self.refine(res, progress)
        return res

    def refine(self, res: Result, progress=None, fine_all: bool = False) -> Result:
        """Refine a result's pool against its synthesized images, in place.

        Coarse to fine, and only survivors go fine: every candidate is refined at 64², the
        best of each source per glyph then at 128² and 256² (unless it is already far
        behind the glyph's best: ``FINE_MARGIN``), skia-pathops removes
        self-intersections and overlaps, and the best by the selection score wins. The
        other candidates stay in ``res.pool`` (``Studio.choose`` switches to one).
        ``fine_all`` takes every source's best to the fine stage (the evaluation measures
        each source alone that way); the choice still follows the margin rule."""
        from model.synthesis.refine import refine_batch

        t2 = time.perf_counter()
        flat = [(c, cand) for c in CHARS for cand in res.pool.get(c, [])]
        if flat:
            t64 = torch.from_numpy(res.images256[[CHARS.index(c) for c, _ in flat]])
            coarse, after64, _ = refine_batch([cand.raw for _, cand in flat], t64, steps=(30,), sizes=(64,))
            for (c, cand), o, v in zip(flat, coarse, after64):
                cand.outline, cand.stage, cand.l1 = o, "coarse", float(v)
                cand.score = cand.coarse_score = float(v) + _compact(command_count(o), res.budgets[c],
                                                                     res.compactness)
            if progress:
                progress(0.5)
            survivors = []
            for c in CHARS:
                best = [min(mine, key=lambda x: x.score) for s in res.sources
                        if (mine := [x for x in res.pool.get(c, []) if x.source == s])]
                # a source whose best is far behind at 64² does not catch up at 256²: skip it
                lead = min((x.score for x in best), default=0.0)
                survivors += [(c, x) for x in best if fine_all or _in_margin(x, lead)]
            self._fine(res, survivors)
            for c in CHARS:
                if res.pool.get(c):
                    lead = min(x.coarse_score for x in res.pool[c])
                    fine = [i for i, x in enumerate(res.pool[c]) if x.stage == "fine" and _in_margin(x, lead)]
                    want = MIN_INK * float(res.images64[CHARS.index(c)].sum())
                    # a candidate refined to (nearly) nothing matches a faint image well: it must not win
                    inked = [i for i in fine if res.pool[c][i].ink >= max(want, 1.0)] or \
                        [i for i in fine if res.pool[c][i].ink >= 1.0]
                    res.choice[c] = min(inked or fine, key=lambda i: res.pool[c][i].score)
                    res.final[c] = res.pool[c][res.choice[c]].outline
                res.scores[c] = _score_entry(res, c)
            if progress:
                progress(1.0)
        dt = time.perf_counter() - t2
        res.seconds["refine"] = round(dt, 3)
        res.seconds["total"] = round(res.seconds["total"] + dt, 3)
        res.refined = True
        return res

    def _fine(self, res: Result, items: list):
        """The fine stage (128², 256²) and overlap removal for (char, candidate) pairs."""
        from model.synthesis.refine import refine_batch, remove_overlaps

        if not items:
            return
        t256 = torch.from_numpy(res.images256[[CHARS.index(c) for c, _ in items]])
        raw_l1 = (torch.from_numpy(render([path_data(x.raw) for _, x in items], 256)) - t256).abs().mean((1, 2))
        start = [x.outline if x.stage == "coarse" else x.raw for _, x in items]
        fine, after, _ = refine_batch(start, t256, steps=(20, 10), sizes=(128, 256))
        fine = [remove_overlaps(o) for o in fine]
        inks = render([path_data(o) for o in fine], 64).sum((1, 2))
        for (c, x), o, v, r, k in zip(items, fine, after, raw_l1, inks):
            x.outline, x.stage, x.ink = o, "fine", float(k)
            x.raw_l1, x.l1 = float(r), float(v)
            x.score = x.l1 + _compact(x.commands, res.budgets[c], res.compactness)

    def choose(self, res: Result, char: str, index: int) -> Result:
        """Switch one glyph to another candidate of its pool (refined to the fine stage
        first if it was not), in place."""
        cands = res.pool.get(char) or []
        if not 0 <= index < len(cands):
            raise GlyphError("candidate", f"'{char}' has {len(cands)} candidates; there is no number {index + 1}")
        if cands[index].stage != "fine":
            if cands[index].stage == "raw":
                from model.synthesis.refine import refine_batch

                t64 = torch.from_numpy(res.images256[[CHARS.index(char)]])
                (o,), _, _ = refine_batch([cands[index].raw], t64, steps=(30,), sizes=(64,))
                cands[index].outline, cands[index].stage = o, "coarse"
            self._fine(res, [(char, cands[index])])
        res.choice[char] = index
        res.final[char] = cands[index].outline
        res.scores[char] = _score_entry(res, char)
        return res

    def advances(self, z, outlines: dict, refs: References | None) -> dict:
        """Advance widths: the nearest training fonts' advances for each letter, scaled to the
        references' own where those are known; without a style map, ink width + margins."""
        out = {}
        if self.style_map is not None:
            idx, _ = self.style_map.nearest(z, 5)
            adv = np.median(self.style_map.advance[idx], axis=0)  # (52,)
            scale = 1.0
            if refs and refs.advances:
                ratios = [refs.advances[c] / max(adv[CHARS.index(c)], 1e-3) for c in refs.advances]
                scale = float(np.median(ratios))
            for i, c in enumerate(CHARS):
                out[c] = float(adv[i] * scale)
        else:
            from fontTools.pens.boundsPen import BoundsPen

            from model.outline.glyph import CANVAS_EM, draw_outline

            for c in CHARS:
                b = BoundsPen(None)
                draw_outline(outlines.get(c) or [], b)
                if b.bounds:
                    # the canvas is centred on the advance: keep the ink inside it with margins
                    half = max(0.5 - b.bounds[0], b.bounds[2] - 0.5) * CANVAS_EM
                    out[c] = 2 * half + 0.08
                else:
                    out[c] = 0.5
        if refs:
            out.update(refs.advances)
        return out

    # ---------------------------------------------------------------------- output

    def write(self, res: Result, out: str, name: str = "DeepVecFont Generated", extra: dict | None = None) -> dict:
        from model.outline.otf import build_otf

        os.makedirs(os.path.join(out, "svg"), exist_ok=True)
        os.makedirs(os.path.join(out, "raw"), exist_ok=True)
        glyphs, raw = {}, {}
        for c in CHARS:
            fn = svg_filename(c)
            with open(os.path.join(out, "svg", fn), "w") as f:
                f.write(svg_document(path_data(res.final.get(c) or [])))
            with open(os.path.join(out, "raw", fn), "w") as f:
                f.write(svg_document(path_data(res.raw.get(c) or [])))
            glyphs[c], raw[c] = f"svg/{fn}", f"raw/{fn}"
        build_otf(os.path.join(out, "font.otf"), {c: o for c, o in res.final.items() if o}, res.advances, family=name)
        summary = {
            "glyphs": glyphs, "raw": raw, "references": list(res.references), "seconds": res.seconds,
            "checkpoint": os.path.relpath(self.checkpoint, ROOT) if self.checkpoint.startswith(ROOT) else self.checkpoint,
            "font": "font.otf", "family": name,
            "commands": {c: command_count(res.final.get(c) or []) for c in CHARS},
            "scores": res.scores, "nearest_fonts": [{"name": n, "distance": round(d, 4)} for n, d in res.nearest],
            "advances_em": {c: round(v, 4) for c, v in res.advances.items()},
            "empty": [c for c in CHARS if not res.final.get(c)],
            "notes": res.notes, "latent": [round(float(v), 5) for v in res.z],
            "sources": list(res.sources),
            "pool": {c: [{"source": x.source, "detail": x.detail, "stage": x.stage, "raw_l1": _r(x.raw_l1),
                          "refined_l1": _r(x.l1) if x.stage == "fine" else None, "commands": x.commands,
                          "chosen": i == res.choice.get(c)} for i, x in enumerate(res.pool.get(c, []))]
                     for c in CHARS},
        }
        summary.update(extra or {})
        with open(os.path.join(out, "summary.json"), "w") as f:
            json.dump(summary, f, indent=1)
        return summary


def _check_chars(chars: str) -> list:
    chars = [c for c in chars if not c.isspace()]
    bad = [c for c in chars if c not in CHARS]
    if bad:
        raise GlyphError("references", f"references must be letters A–Z or a–z, not {' '.join(bad)}")
    if len(set(chars)) != len(chars):
        raise GlyphError("references", "a reference character is given twice")
    if not 1 <= len(chars) <= 8:
        raise GlyphError("references", f"give 1 to 8 reference characters, not {len(chars)}")
    return chars


# ----------------------------------------------------------------------------- CLI


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m model.generate", description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)

    def common(sp):
        sp.add_argument("--out", required=True)
        sp.add_argument("--checkpoint", default=DEFAULT_CHECKPOINT)
        sp.add_argument("--style-map", default=DEFAULT_STYLE_MAP)
        sp.add_argument("--samples", type=int, default=20, help="candidates per glyph (N_s)")
        sp.add_argument("--no-refine", action="store_true")
        sp.add_argument("--name", default=None, help="family name of the OpenType font")
        sp.add_argument("--seed", type=int, default=0)
        sp.add_argument("--seq-temperature", type=float, default=0.6)
        sp.add_argument("--sources", default=",".join(DEFAULT_SOURCES),
                        help="candidate sources for refinement, of model,nearest,trace (the paper's own "
                             "setting: --sources model --compactness 0)")
        sp.add_argument("--k-nearest", type=int, default=1, help="nearest training fonts in the pool")
        sp.add_argument("--compactness", type=float, default=COMPACTNESS,
                        help="selection weight of commands over the letter's budget")
        sp.add_argument("--nearest", default=DEFAULT_NEAREST, help="the nearest-font outline asset")

    f = sub.add_parser("few-shot", help="from reference glyphs")
    f.add_argument("--font")
    f.add_argument("--svg", nargs="+")
    f.add_argument("--chars", default=None)
    common(f)
    i = sub.add_parser("interpolate", help="between two fonts")
    i.add_argument("--a", required=True)
    i.add_argument("--b", required=True)
    i.add_argument("--t", type=float, default=0.5)
    common(i)
    r = sub.add_parser("random", help="a new font from the latent prior")
    r.add_argument("--temperature", type=float, default=RANDOM_TEMPERATURE,
                   help=f"scale of the latent draw (1 = N(0, I); default {RANDOM_TEMPERATURE})")
    common(r)
    a = p.parse_args(argv)
    try:
        torch.set_num_threads(cpu_threads())
        studio = Studio(a.checkpoint, a.style_map, nearest=a.nearest)
        refs, extra = None, {}
        t0 = time.perf_counter()
        if a.cmd == "few-shot":
            if bool(a.font) == bool(a.svg):
                raise GlyphError("references", "give either --font FILE or --svg FILE …")
            refs = studio.references_from_font(a.font, a.chars or "ABab") if a.font else \
                studio.references_from_svg(a.svg, a.chars)
            z = studio.encode(refs)
            name = a.name or f"{refs.source} DVF"
        elif a.cmd == "interpolate":
            if not 0.0 <= a.t <= 1.0:
                raise GlyphError("interpolate", f"--t must be within 0 and 1, not {a.t}")
            za, zb = studio.latent_of(a.a), studio.latent_of(a.b)
            z = (1 - a.t) * za + a.t * zb
            name = a.name or "DVF Interpolated"
            extra = {"interpolation": {"a": a.a, "b": a.b, "t": a.t}}
        else:
            z = np.random.default_rng(a.seed).standard_normal(studio.cfg.latent).astype(np.float32) * a.temperature
            name = a.name or f"DVF Random {a.seed}"
            extra = {"random": {"seed": a.seed, "temperature": a.temperature}}
        t_enc = time.perf_counter() - t0
        res = studio.generate(z, refs, samples=a.samples, refine=not a.no_refine, seed=a.seed,
                              temperature=a.seq_temperature, sources=[s.strip() for s in a.sources.split(",") if s.strip()],
                              k_nearest=a.k_nearest, compactness=a.compactness)
        res.seconds["encode"] = round(t_enc, 3)
        res.seconds["total"] = round(res.seconds["total"] + t_enc, 3)
        studio.write(res, a.out, name, extra)
    except (GlyphError, FileNotFoundError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"wrote {a.out}: 52 glyphs, font.otf ({res.seconds['total']:.1f} s)")
    for note in res.notes:
        print(f"note: {note}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
