"""Generation: from references (a font file or SVG glyphs), from two fonts (interpolation) or
from a seed (random sampling) to a whole 52-letter alphabet, refined and exported.

    python -m model.generate few-shot --font FILE [--chars ABab] --out DIR
    python -m model.generate few-shot --svg A_.svg a.svg … [--chars Aa] --out DIR
    python -m model.generate interpolate --a FONT --b FONT [--t 0.5] --out DIR
    python -m model.generate random [--seed N] [--temperature T] --out DIR
    common: [--checkpoint assets/deepvecfont.pt] [--style-map assets/style_map.npz]
            [--samples 20] [--no-refine] [--name FAMILY] [--seed N]

FONT in ``interpolate`` is a font's name on the style map or a font file. Every command
writes the output contract's folder (``docs/glyph-canvas.md``): ``svg/`` (refined glyphs),
``raw/`` (the best-scoring unrefined candidates), ``font.otf`` and ``summary.json``.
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

from .glyph import (CHARS, N_CHARS, GlyphError, GlyphTensor, OutlinePen, canonicalize, command_count,
                    draw, encode, path_data, render, svg_document, svg_filename)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_CHECKPOINT = os.path.join(ROOT, "assets", "deepvecfont.pt")
DEFAULT_STYLE_MAP = os.path.join(ROOT, "assets", "style_map.npz")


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
    candidates: dict = field(default_factory=dict)  # char → best-scoring outlines, kept for refinement
    refined: bool = False


class Studio:
    """Loads a checkpoint (and the style map) once and generates alphabets."""

    def __init__(self, checkpoint: str = DEFAULT_CHECKPOINT, style_map: str | None = DEFAULT_STYLE_MAP,
                 device: str = "cpu"):
        from .deepvecfont import load_checkpoint
        from .latent_map import StyleMap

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

    # ------------------------------------------------------------------ references

    def references_from_font(self, path: str, chars: str = "ABab", face: int = 0) -> References:
        from .fonts import open_font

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
        from .svg_input import read_svg_glyphs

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

    @torch.no_grad()
    def encode(self, refs: References) -> np.ndarray:
        if not 1 <= len(refs.chars) <= 8:
            raise GlyphError("references", f"give 1 to 8 reference glyphs, not {len(refs.chars)}")
        cfg = self.cfg
        tensors = refs.tensors(cfg.max_commands)
        R, T, S = len(refs.chars), cfg.rows, cfg.image_size
        images = render([path_data(tensors[c]) for c in refs.chars], S)
        mu, _ = self.model.encode(
            torch.from_numpy(images)[None],
            torch.from_numpy(np.stack([tensors[c].types for c in refs.chars]).astype(np.int64))[None],
            torch.from_numpy(np.stack([tensors[c].args for c in refs.chars]))[None],
            torch.tensor([[CHARS.index(c) for c in refs.chars]]),
            torch.tensor([[tensors[c].length for c in refs.chars]]),
            torch.ones(1, R, dtype=torch.bool))
        return mu[0].numpy()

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
        from .refine import merge_ends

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
        from .refine import merge_ends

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

    def generate(self, z: np.ndarray, refs: References | None = None, samples: int = 20, refine: bool = True,
                 seed: int = 0, temperature: float = 0.6, keep: int = 3, progress=None) -> Result:
        """The whole pipeline for one latent code (``refine=False`` stops after choosing the
        raw candidates; ``Studio.refine`` can finish the same result later)."""
        t0 = time.perf_counter()
        seconds = {"encode": 0.0}
        img64, img256 = self.images(z)
        cands = self.candidates(z, samples, temperature, seed)
        t1 = time.perf_counter()
        seconds["decode"] = t1 - t0
        # score every candidate cheaply with cairo against the synthesized image
        flat, owner = [], []
        for c, cs in enumerate(cands):
            for o in cs:
                flat.append(path_data(o))
                owner.append(c)
        scores = np.full(len(flat), np.inf)
        if flat:
            rendered = render(flat, 64)
            scores = np.abs(rendered - img64[np.asarray(owner)]).mean((1, 2))
        owner = np.asarray(owner)
        raw, best_k = {}, {}
        for c in range(N_CHARS):
            idx = np.nonzero(owner == c)[0]
            order = idx[np.argsort(scores[idx])]
            ch = CHARS[c]
            if len(order) == 0:
                raw[ch] = []  # nothing decodable: an empty glyph (reported in the summary)
                continue
            local = {i: j for j, i in enumerate(idx)}
            raw[ch] = cands[c][local[order[0]]]
            best_k[ch] = [cands[c][local[i]] for i in order[:keep]]
        seconds["score"] = time.perf_counter() - t1
        seconds["refine"] = 0.0
        seconds["total"] = time.perf_counter() - t0
        res = Result(np.asarray(z), img64, img256, raw, dict(raw), {}, refs.chars if refs else [],
                     {k: round(v, 3) for k, v in seconds.items()}, candidates=best_k)
        res.advances = self.advances(z, res.final, refs)
        if self.style_map is not None:
            idx, d = self.style_map.nearest(z, 3)
            res.nearest = [(self.style_map.meta[i]["full_name"], float(dd)) for i, dd in zip(idx, d)]
        if refs:
            res.notes = list(refs.notes)
        if refine:
            self.refine(res, progress)
        return res

    def refine(self, res: Result, progress=None) -> Result:
        """Refine a result's kept candidates against its synthesized images, in place.

        Coarse to fine, and only the survivor goes fine: the best candidates per glyph are
        refined at 64², the best of them then at 128² and 256²; skia-pathops then removes
        self-intersections and overlaps."""
        from .refine import refine_batch, remove_overlaps

        t2 = time.perf_counter()
        chars = list(res.candidates)
        if chars:
            batch, who = [], []
            for ch in chars:
                for o in res.candidates[ch]:
                    batch.append(o)
                    who.append(ch)
            t64 = torch.from_numpy(res.images256[[CHARS.index(ch) for ch in who]])
            coarse, after64, _ = refine_batch(batch, t64, steps=(30,), sizes=(64,))
            survivors = []
            for ch in chars:
                ids = [i for i, w in enumerate(who) if w == ch]
                survivors.append(coarse[min(ids, key=lambda i: after64[i])])
            if progress:
                progress(0.5)
            t256 = torch.from_numpy(res.images256[[CHARS.index(ch) for ch in chars]])
            raw_l1 = (torch.from_numpy(render([path_data(res.raw[ch]) for ch in chars], 256)) - t256).abs().mean((1, 2))
            fine, after, _ = refine_batch(survivors, t256, steps=(20, 10), sizes=(128, 256))
            for j, ch in enumerate(chars):
                res.final[ch] = remove_overlaps(fine[j])
                res.scores[ch] = {"raw_l1": round(float(raw_l1[j]), 5), "refined_l1": round(float(after[j]), 5)}
            if progress:
                progress(1.0)
        dt = time.perf_counter() - t2
        res.seconds["refine"] = round(dt, 3)
        res.seconds["total"] = round(res.seconds["total"] + dt, 3)
        res.refined = True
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

            from .glyph import CANVAS_EM, draw_outline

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
        from .otf import build_otf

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
    r.add_argument("--temperature", type=float, default=1.0, help="scale of the latent draw")
    common(r)
    a = p.parse_args(argv)
    try:
        torch.set_num_threads(os.cpu_count() or 1)
        studio = Studio(a.checkpoint, a.style_map)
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
                              temperature=a.seq_temperature)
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
