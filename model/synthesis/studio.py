"""The studio: a checkpoint's networks loaded once, beside the training library, and the one
door through which the command line, the app and the evaluation make fonts.

``Studio(checkpoint, style_map, device, nearest, letter_bank, analogy_net, letter_turning)``
loads the networks (a missing checkpoint raises ``FileNotFoundError``, a damaged one
GlyphError "checkpoint"; the loader executes nothing) and the library
(``model.data.library.Library``: style map, outlines, letter turning, letter bank; an
optional asset that is missing or damaged is left out and named in the font's notes). It owns
- encoding: ``references_from_font`` / ``references_from_svg`` (``model.synthesis.references``;
  SVG files that state no advance are set across it by ``model.synthesis.neighbours``),
  ``posterior`` (the encoder's μ, log σ² for 1 to ``LIMITS.max_references`` references),
  ``encode`` (z = μ), ``fitted`` / ``code`` (z fitted to the references,
  ``model.synthesis.fitting``), ``latent_of`` (a style-map name or a font file),
  ``random_code`` (a checked draw, ``model.synthesis.draws``);
- decoding: ``images`` (one synthesized 64² image per character of the checkpoint's set,
  ``chars``, and their 256² super-resolution, bilinear ×4 without an SR network),
  ``candidates`` (sampled sequences), ``preview`` (greedy sequences, for live sliders);
- the door: ``design`` (where a font's code comes from: ``few-shot``, ``interpolate``,
  ``random`` → a ``Design``), ``make_font`` (the brief from the networks, ``model.synthesis.brief``,
  then ``model.synthesis.pipeline``; ``font_stages`` yields the raw font before the finished one),
  ``choose``, ``write`` (``model.synthesis.output``). ``generate`` and ``refine`` are the same
  door for a code without a design (the evaluation's and the tests').
"""
from __future__ import annotations

import os
import time
from dataclasses import dataclass, replace

import numpy as np
import torch

from model import (DEFAULT_ANALOGY, DEFAULT_CHECKPOINT, DEFAULT_LETTER_BANK, DEFAULT_LETTER_TURNING, DEFAULT_NEAREST,
                   DEFAULT_STYLE_DIRECTIONS, DEFAULT_STYLE_MAP, keep_freed_memory)
from model.data.library import Library, load_optional
from model.data.style_directions import StyleDirections
from model.nets import analogy
from model.nets.deepvecfont import load_checkpoint
from model.outline import fontinfo
from model.outline.charset import LETTERS
from model.outline.files import regular_file
from model.outline.glyph import (GlyphError, GlyphTensor, OutlinePen, canonicalize, draw, path_data, render,
                                 render_outlines)
from model.synthesis import brief as B, ends as E, fitting, fontmeta, neighbours, output, pipeline, references, spacing, styling
from model.synthesis.draws import checked_random_latent
from model.synthesis.latent import interpolate
from model.synthesis.limits import check_int, check_range, check_settings, check_temperature
from model.synthesis.references import References
from model.synthesis.refine import merge_ends
from model.synthesis.settings import DEFAULTS, LIMITS, Settings


def _sequence_outline(types, args):
    """One decoded command sequence → its outline, contour ends merged (not canonical)."""
    pen = OutlinePen()
    draw(GlyphTensor(types.numpy(), args.numpy()), pen)
    return merge_ends(pen.outline())


def _codes(z: np.ndarray, n: int) -> torch.Tensor:
    return torch.from_numpy(np.asarray(z, np.float32))[None].expand(n, -1)


def _load_model(path: str, device: str):
    """The checkpoint's networks, or GlyphError("checkpoint") naming what is wrong with it
    (the loader executes nothing: ``weights_only``)."""
    regular_file(path, "checkpoint")
    try:
        cfg, mods, extra = load_checkpoint(path, device)
    except Exception as e:  # torch raises many kinds for a file that is no checkpoint
        raise GlyphError("checkpoint", f"checkpoint {path}: not a DeepVecFont checkpoint "
                                       f"({type(e).__name__})") from None
    if "main" not in mods:
        raise GlyphError("checkpoint", f"checkpoint {path}: holds no main model (only {', '.join(mods)})")
    return cfg, mods, extra


@dataclass
class Design:
    """A font's code and where it came from."""

    z: np.ndarray
    refs: References | None
    name: str  # the family name unless one is given
    extra: dict  # what summary.json records about the design
    seconds: float = 0.0  # reading and encoding the references, or finding the codes
    ends: object = None  # an interpolation's two fonts (``model.synthesis.ends.Ends``)


def options(base: Settings = DEFAULTS, **given) -> Settings:
    """A ``Settings`` from the generation options as the command line names them (``samples``,
    ``seed``, ``temperature`` for the decoder's sampling, ``keep``, ``sources``, ``k_nearest``,
    ``compactness``, ``keep_references``, ``check_letters``, ``blend``); None leaves a value as it is."""
    rename = {"temperature": "seq_temperature"}
    values = {rename.get(k, k): v for k, v in given.items() if v is not None}
    if "sources" in values:
        values["sources"] = tuple(values["sources"])
    return replace(base, **values)


class Studio:
    """Loads a checkpoint and the training library once and makes fonts."""

    def __init__(self, checkpoint: str = DEFAULT_CHECKPOINT, style_map: str | None = DEFAULT_STYLE_MAP,
                 device: str = "cpu", nearest: str | None = DEFAULT_NEAREST,
                 letter_bank: str | None = DEFAULT_LETTER_BANK, analogy_net: str | None = DEFAULT_ANALOGY,
                 letter_turning: str | None = DEFAULT_LETTER_TURNING,
                 style_directions: str | None = DEFAULT_STYLE_DIRECTIONS):
        if not os.path.exists(checkpoint):
            raise FileNotFoundError(f"no checkpoint at {checkpoint}")
        keep_freed_memory()  # a studio makes font after font: freed blocks are asked for again
        self.checkpoint = checkpoint
        self.cfg, mods, self.extra = _load_model(checkpoint, device)
        self.model = mods["main"]
        self.sr = mods.get("sr")
        self.library = Library.load(style_map, nearest, letter_turning, letter_bank, self.cfg.latent)
        self.warnings = self.library.warnings
        self._between = {}  # (a, b, policy) → Ends or None (``between``)
        # without the retrieval-conditioned synthesis net the target is the blend (``model.synthesis.target``)
        self.analogy, self.analogy_problem = load_optional(analogy_net, "synthesis net", lambda p: analogy.load(p)[0])
        if self.analogy is not None and not set(LETTERS) <= set(self.analogy.cfg.chars):  # the rest: the blend
            self.analogy, self.analogy_problem = None, f"{analogy_net} was not trained for this checkpoint's letters"
        if analogy_net and self.analogy_problem and "is missing" not in self.analogy_problem:
            self.library.problems["synthesis net"] = self.analogy_problem
            self.library.named.add("synthesis net")
        self.styles, self.styles_problem = load_optional(style_directions, "style directions",
                                                         lambda p: StyleDirections.load(p, self.cfg.latent))
        # the sliders applied, stopped where the letters break (``model.synthesis.styling``)
        self.styler = self.styles and styling.Styler(self.styles, lambda z: self.images(z, chars=styling.PROBE)[1])

    @property
    def chars(self) -> str:
        """The characters this checkpoint's networks draw, in slot order (``cfg.chars``)."""
        return self.cfg.chars

    @property
    def style_map(self):
        return self.library.style_map

    @property
    def nearest(self):
        """The training fonts' outlines (``model.data.nearest``), or None."""
        return self.library.outlines

    @property
    def nearest_problem(self) -> str | None:
        return self.library.problems.get("nearest")

    @property
    def letter_bank(self):
        return self.library.bank

    @property
    def letter_turning(self):
        return self.library.turning

    @property
    def letter_turning_problem(self) -> str | None:
        return self.library.problems.get("letter turning")

    # ------------------------------------------------------------------ references

    def references_from_font(self, path: str, chars: str = "ABab", face: int = 0) -> References:
        return references.from_font(path, chars, face, self.cfg.max_commands, self.cfg.chars)

    def references_from_svg(self, files: list, chars: str | None = None, scale: float = 1.0,
                            shift_em: float = 0.0) -> References:
        refs = references.from_svg(files, chars, self.cfg.max_commands, self.cfg.chars, scale, shift_em)
        if not [c for c in refs.guessed if c in self.chars] or not neighbours.usable(self.library, self.chars):
            return refs
        # the files that state no advance, set across it where the nearest fonts set that letter
        return neighbours.centre_by_neighbours(self.library, refs, self.encode(refs), self.chars)

    # ---------------------------------------------------------------------- latent

    def encode(self, refs: References) -> np.ndarray:
        """The references' code z = μ."""
        return self.posterior(refs)[0]

    def code(self, refs: References, steps: int = DEFAULTS.fit_steps) -> np.ndarray:
        """The code a few-shot font is made from: z fitted to the references (``fitted``)."""
        return self.fitted(refs, steps)[0]

    def fitted(self, refs: References, steps: int = DEFAULTS.fit_steps) -> tuple:
        """z fitted so the decoder redraws the references (``model.synthesis.fitting``), from
        z = μ → (z, the references' 64² L1 at μ, at z)."""
        mu, _ = self.posterior(refs)
        tensors = refs.tensors(self.cfg.max_commands)
        images = render([path_data(tensors[c]) for c in refs.chars], self.cfg.image_size)
        return fitting.fit(self.model, mu, images, [self.cfg.chars.index(c) for c in refs.chars], steps)

    @torch.no_grad()
    def posterior(self, refs: References) -> tuple:
        """The encoder's (μ, log σ²) for the references, each (latent,)."""
        references.check_count(len(refs.chars))
        cfg = self.cfg
        tensors = refs.tensors(cfg.max_commands)
        R = len(refs.chars)
        images = render([path_data(tensors[c]) for c in refs.chars], cfg.image_size)
        mu, logvar = self.model.encode(
            torch.from_numpy(images)[None],
            torch.from_numpy(np.stack([tensors[c].types for c in refs.chars]).astype(np.int64))[None],
            torch.from_numpy(np.stack([tensors[c].args for c in refs.chars]))[None],
            torch.tensor([[cfg.chars.index(c) for c in refs.chars]]),
            torch.tensor([[tensors[c].length for c in refs.chars]]),
            torch.ones(1, R, dtype=torch.bool))
        return mu[0].numpy(), logvar[0].numpy()

    @torch.no_grad()
    def reference_l1(self, z: np.ndarray, refs: References) -> float:
        """How well the decoder at ``z`` redraws the references: mean L1 at the model's image
        size (64²) of its images of the reference characters to the references as given."""
        tensors = refs.tensors(self.cfg.max_commands)
        given = render_outlines([tensors[c] for c in refs.chars], self.cfg.image_size)
        idx = torch.tensor([self.chars.index(c) for c in refs.chars])
        drawn = self.model.decode_image(_codes(z, len(idx)), idx).numpy()
        return float(np.abs(drawn - given).mean())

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

    def adapted(self, z: np.ndarray, refs: References, s: Settings = DEFAULTS):
        """The image decoder adapted to the references at code ``z`` (``fitting.adapted_decoder``)."""
        tensors = refs.tensors(self.cfg.max_commands)
        images = render([path_data(tensors[c]) for c in refs.chars], self.cfg.image_size)
        return fitting.adapted_decoder(self.model, z, images, [self.cfg.chars.index(c) for c in refs.chars],
                                       s.adapt_steps, s.adapt_lr, s.adapt_reg, s.adapt_part)[0]

    @torch.no_grad()
    def images(self, z: np.ndarray, decoder=None, chars: str | None = None):
        """The synthesized images of a code, one per character of ``chars`` (default: all the
        checkpoint draws): (64² (n, 64, 64), 256² (n, 256, 256)); ``decoder``: an adapted image
        decoder (``adapted``). Decoded ``Settings.image_batch`` glyphs at a time (the same images, in less memory)."""
        chars = self.chars if chars is None else chars
        n, k = len(chars), DEFAULTS.image_batch
        codes, slots = _codes(z, n), torch.tensor([self.chars.index(c) for c in chars], dtype=torch.long)
        img64 = torch.cat([decoder(self.model.condition(codes[i:i + k], slots[i:i + k])) if decoder is not None
                           else self.model.decode_image(codes[i:i + k], slots[i:i + k]) for i in range(0, n, k)])
        img256 = torch.cat([self.sr(img64[i:i + k]) for i in range(0, n, k)]) if self.sr is not None else \
            torch.nn.functional.interpolate(img64[:, None], scale_factor=4, mode="bilinear")[:, 0]
        return img64.numpy(), img256.numpy()

    @torch.no_grad()
    def preview(self, z: np.ndarray, chars: str | None = None):
        """The cheap view of a code, for live sliders: synthesized 64² images and one greedy
        (temperature ≈ 0) vector glyph per character of ``chars`` (default: all the
        checkpoint draws), unrefined. → (images (n, 64, 64), {char: outline})."""
        chars = self.chars if chars is None else chars
        missing = [c for c in chars if c not in self.chars]
        if missing:
            raise GlyphError("unknown-char", f"this checkpoint does not draw {' '.join(missing)}")
        idx = torch.tensor([self.chars.index(c) for c in chars], dtype=torch.long)
        zt = _codes(z, len(chars)).contiguous()
        img = self.model.decode_image(zt, idx).numpy()
        types, args = self.model.sample_sequences(zt, idx, n=1, temperature=0.0)
        return img, {c: canonicalize(_sequence_outline(types[i, 0], args[i, 0])) for i, c in enumerate(chars)}

    @torch.no_grad()
    def candidates(self, z: np.ndarray, n: int = 20, temperature: float = 0.6, seed: int = 0):
        """n sampled outlines per character: a list over ``chars`` of lists of outlines (empty
        ones left out)."""
        gen = torch.Generator().manual_seed(seed)
        m = len(self.chars)
        types, args = self.model.sample_sequences(_codes(z, m).contiguous(), torch.arange(m), n=n,
                                                  temperature=temperature, generator=gen)
        out = []
        for c in range(m):
            outlines = (_sequence_outline(types[c, k], args[c, k]) for k in range(n))
            out.append([canonicalize(o) for o in outlines if o])
        return out

    # ------------------------------------------------------------------ the door

    def random_code(self, seed: int, temperature: float, s: Settings = DEFAULTS, bank=None) -> tuple:
        """A random font's code: the first draw of ``seed`` that passes the check (read by ``bank``,
        by default the library's letter bank) → (z, report)."""
        return checked_random_latent(self.model, self.library, self.cfg.latent, seed, temperature, s, bank)

    def design(self, cmd: str, font: str | None = None, svg: list | None = None, chars: str | None = None,
               a: str | None = None, b: str | None = None, t: float = 0.5, seed: int = 0,
               temperature: float = DEFAULTS.random_temperature, fit_steps: int = DEFAULTS.fit_steps,
               svg_scale: float = 1.0, svg_shift: float = 0.0) -> Design:
        """The code of ``few-shot`` (``font`` or ``svg``, ``chars``: a string of reference characters,
        or for SVG files one character or None (from the file's name) per file; ``svg_scale``, ``svg_shift``:
        a person's correction of the SVG files' placement), ``interpolate`` (``a``, ``b``, ``t``)
        or ``random`` (``seed``, ``temperature``)."""
        refs, extra = None, {}
        t0 = time.perf_counter()
        if cmd == "few-shot":
            if bool(font) == bool(svg):
                raise GlyphError("references", "give either --font FILE or --svg FILE …")
            if isinstance(chars, str) and not chars.strip():
                raise GlyphError("references", "--chars is empty: name 1 to 8 reference characters, e.g. ABab")
            refs = self.references_from_font(font, chars or "ABab") if font else self.references_from_svg(
                svg, chars, svg_scale, svg_shift)
            z, before, after = self.fitted(refs, check_int(fit_steps, "--fit-steps", 0, LIMITS.max_fit_steps))
            name = fontmeta.family_name(refs, refs.info or fontinfo.DEFAULT)
            extra = {"fit": {"steps": fit_steps, "reference_l1_at_mu": round(before, 5),
                             "reference_l1_fitted": round(after, 5)}}
            if svg:
                extra["svg_placement"] = {"scale": float(svg_scale), "shift_em": float(svg_shift)}
        elif cmd == "interpolate":
            check_range(t, "--t", 0.0, 1.0)
            return self.interpolation(self.latent_of(a), self.latent_of(b), t, a, b, time.perf_counter() - t0)
        else:
            check_temperature(temperature)
            z, draws = self.random_code(seed, temperature)
            name = fontmeta.random_family(seed, temperature)
            extra = {"random": {"seed": seed, "temperature": temperature, "draws": draws["draws"],
                                "passed_check": draws["passed"], "checks": draws["attempts"]}}
        return Design(z, refs, name, extra, time.perf_counter() - t0)

    def interpolation(self, za: np.ndarray, zb: np.ndarray, t: float, a: str, b: str, seconds: float = 0.0,
                      s: Settings = DEFAULTS) -> Design:
        """The design at λ = ``t`` between the codes of fonts ``a`` and ``b`` (style-map names or
        font files), with the two fonts' own outlines where they can be had (``model.synthesis.ends``)."""
        ea, eb = E.read(self.library, a, self.chars), E.read(self.library, b, self.chars)
        ends = E.Ends(ea, eb, float(t), s) if ea is not None and eb is not None else None
        return Design(interpolate(za, zb, t), None, fontmeta.interpolation_family(a, b, t),
                      {"interpolation": {"a": a, "b": b, "t": t}}, seconds, ends)

    def between(self, a: str, b: str, policy: str = DEFAULTS.licences):
        """The two fonts of an interpolation as their outlines blend (``model.synthesis.ends``),
        kept per pair (the live slider asks at every step); None where they cannot lend them
        (the licence ``policy``, ``Settings.morph`` off, outlines the library lacks)."""
        key = (a, b, policy)
        if key not in self._between:
            ea, eb = E.read(self.library, a, self.chars), E.read(self.library, b, self.chars)
            ends = E.Ends(ea, eb, 0.0) if ea is not None and eb is not None else None
            if len(self._between) >= LIMITS.kept_pairs:
                self._between.pop(next(iter(self._between)))
            self._between[key] = ends if ends is not None and DEFAULTS.morph and ends.lends(policy) else None
        return self._between[key]

    def brief(self, z: np.ndarray, refs: References | None, s: Settings = DEFAULTS, ends=None) -> tuple:
        """The brief of a code (``model.synthesis.brief``) and the model source's samples, from
        the networks → (brief, samples, seconds)."""
        t0 = time.perf_counter()
        synthesized = self.images(z, self.adapted(z, refs, s) if refs and s.adapt_steps else None)
        tr = time.perf_counter()
        mu = self.encode(refs) if refs else None
        far = self.reference_l1(z, refs) if refs and s.blend else None
        if ends is not None and ends.settings is not s:
            ends = replace(ends, settings=s, _matches={})
        brief = B.prepare(self.library, z, refs, self.chars, synthesized, mu, far, self.analogy, s, ends)
        t1 = time.perf_counter()
        samples = self.candidates(z, s.samples, s.seq_temperature, s.seed) if "model" in s.sources else None
        t2 = time.perf_counter()
        return brief, samples, {"encode": 0.0, "retrieve": t1 - tr, "decode": (tr - t0) + (t2 - t1)}

    def font_stages(self, d: Design, s: Settings = DEFAULTS, refine: bool = True, progress=None):
        """The font of a design with settings ``s``, as it is made: yields the raw font (before
        refinement, when ``refine``: the app shows it at once) and then the finished one — the
        brief, the pool, the stages and the pick (``model.synthesis.pipeline``)."""
        check_settings(s)
        brief, samples, seconds = self.brief(d.z, d.refs, s, d.ends)
        seconds["encode"] = d.seconds
        res = pipeline.generate(self.library, brief, samples, s.sources, seconds)
        if refine:
            yield res
        yield pipeline.finish(res, refine, progress, self.library)

    def make_font(self, d: Design, s: Settings = DEFAULTS, refine: bool = True, progress=None) -> pipeline.Result:
        """The finished font of a design (``font_stages``)."""
        for res in self.font_stages(d, s, refine, progress):
            pass
        return res

    def generate(self, z: np.ndarray, refs: References | None = None, refine: bool = True, progress=None,
                 **given) -> pipeline.Result:
        """``make_font`` for a code without a design, the options named as the command line names
        them (``options``)."""
        return self.make_font(Design(z, refs, "", {}), options(**given), refine, progress)

    def refine(self, res: pipeline.Result, progress=None, fine_all: bool = False) -> pipeline.Result:
        """Refine a result made with ``refine=False``, in place (``pipeline.refine_result``)."""
        return pipeline.refine_result(res, progress, fine_all, self.library)

    def choose(self, res: pipeline.Result, char: str, index: int) -> pipeline.Result:
        """Switch one glyph to another candidate (``pipeline.choose``)."""
        return pipeline.choose(res, char, index)

    def advances(self, z, outlines: dict, refs: References | None = None, ranking=None) -> dict:
        """Advance widths in em of every character of ``chars`` (``model.synthesis.spacing``)."""
        return spacing.advances(self.library, z, outlines, refs, self.chars, ranking)

    def write(self, res: pipeline.Result, out: str, name: str = "DeepVecFont Generated",
              extra: dict | None = None) -> dict:
        """The output folder (``model.synthesis.output``) → its summary."""
        return output.write(res, out, self.checkpoint, name, extra)
