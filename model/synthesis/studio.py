"""The studio: a checkpoint loaded once, with its style map and nearest-font outlines, that
turns references into codes and codes into images and outlines.

``Studio(checkpoint, style_map, device, nearest)`` owns
- loading and checking the assets (paths from ``model``: ``DEFAULT_CHECKPOINT``,
  ``DEFAULT_STYLE_MAP``, ``DEFAULT_NEAREST``): a missing checkpoint raises
  ``FileNotFoundError``; a style map made for another latent size is ignored with a
  warning; a missing, unreadable or mismatched nearest-font asset leaves ``nearest`` None
  and says why in ``nearest_problem`` (the pool then runs without that source);
- encoding: ``references_from_font`` / ``references_from_svg`` (``model.synthesis.references``;
  SVG files that state no advance are set across it by ``model.synthesis.neighbours``),
  ``posterior`` (the encoder's μ, log σ² for 1 to ``MAX_REFERENCES`` references),
  ``encode`` (z = μ), ``latent_of`` (a style-map name or a font file);
- decoding: ``images`` (one synthesized 64² image per character of the checkpoint's set,
  ``chars`` = ``cfg.chars``, and their 256² super-resolution, bilinear ×4 without an SR
  network), ``candidates`` (sampled sequences), ``preview`` (greedy sequences, temperature
  0, for live sliders). A checkpoint made before the wider set draws the 52 letters, one of
  the wider set all 75 characters; references may be any of them.

The rest are thin entries to the modules that own them, kept for the app and the tests:
``generate`` / ``refine`` / ``choose`` (``model.synthesis.pipeline``), ``advances``
(``model.synthesis.spacing``), ``write`` (``model.synthesis.output``).
"""
from __future__ import annotations

import os

import numpy as np
import torch

from model import (DEFAULT_ANALOGY, DEFAULT_CHECKPOINT, DEFAULT_LETTER_BANK, DEFAULT_LETTER_TURNING, DEFAULT_NEAREST,
                   DEFAULT_STYLE_MAP)
from model.data.letter_bank import LetterBank
from model.data.letter_turning import LetterTurning
from model.data.nearest import NearestOutlines
from model.data.style_map import StyleMap
from model.nets import analogy
from model.nets.deepvecfont import load_checkpoint
from model.outline.files import regular_file
from model.outline.glyph import (GlyphError, GlyphTensor, OutlinePen, canonicalize, draw, path_data, render,
                                 render_outlines)
from model.synthesis import fitting, neighbours, output, pipeline, references, spacing
from model.synthesis.latent import RANDOM_TEMPERATURE  # noqa: F401  (app/ imports it from here)
from model.synthesis.pool import COMPACTNESS, DEFAULT_SOURCES
from model.synthesis.references import References
from model.synthesis.refine import merge_ends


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


def _load_asset(path: str | None, what: str, load) -> tuple:
    """An optional asset file → (``load(path)`` or None, why it is None or None): missing, not a
    regular file, or unreadable (a damaged .npz fails in zipfile or numpy, a damaged net in
    torch's weights-only unpickler or in load_state_dict, an asset in its own checks)."""
    if not path or not os.path.exists(path):
        return None, f"{path or 'the ' + what} is missing"
    try:
        regular_file(path, what)
        return load(path), None
    except GlyphError as e:
        return None, str(e)
    except Exception as e:
        return None, f"{path} is unreadable ({type(e).__name__})"


def _load_style_map(path: str) -> StyleMap:
    regular_file(path, "style map")
    try:
        return StyleMap.load(path)
    except Exception as e:  # a damaged .npz fails in zipfile, numpy or json
        raise GlyphError("style-map", f"style map {path}: unreadable ({type(e).__name__})") from None


class Studio:
    """Loads a checkpoint (and the style map) once and generates alphabets."""

    def __init__(self, checkpoint: str = DEFAULT_CHECKPOINT, style_map: str | None = DEFAULT_STYLE_MAP,
                 device: str = "cpu", nearest: str | None = DEFAULT_NEAREST,
                 letter_bank: str | None = DEFAULT_LETTER_BANK, analogy_net: str | None = DEFAULT_ANALOGY,
                 letter_turning: str | None = DEFAULT_LETTER_TURNING):
        if not os.path.exists(checkpoint):
            raise FileNotFoundError(f"no checkpoint at {checkpoint}")
        self.checkpoint = checkpoint
        self.cfg, mods, self.extra = _load_model(checkpoint, device)
        self.model = mods["main"]
        self.sr = mods.get("sr")
        self.style_map = _load_style_map(style_map) if style_map and os.path.exists(style_map) else None
        self.warnings = []
        if self.style_map is not None and self.style_map.latents.shape[1] != self.cfg.latent:
            # a map made with another checkpoint would name the wrong neighbours
            self.warnings.append(f"style map {style_map} was made for a {self.style_map.latents.shape[1]}-d "
                                 f"latent, this checkpoint has {self.cfg.latent}: map ignored")
            self.style_map = None
        self.nearest, self.nearest_problem = self._load_nearest(nearest)
        # the reader that checks random draws (model.synthesis.draws); without it the check
        # still refuses empty and noisy draws
        self.letter_bank = LetterBank.load(letter_bank) if letter_bank and os.path.isfile(letter_bank) else None
        self.analogy, self.analogy_problem = self._load_analogy(analogy_net)
        self.letter_turning, self.letter_turning_problem = self._load_letter_turning(letter_turning)

    def _load_letter_turning(self, path: str | None) -> tuple:
        """The corpus' letter-turning table (``model.data.letter_turning``) → (table or None, why
        it is None or None); without it the letter check expects the retrieved fonts' turning."""
        table, why = _load_asset(path, "letter-turning table", LetterTurning.load)
        if table is not None and (self.style_map is None or not table.matches(self.style_map.meta)):
            return None, f"{path} holds other fonts than the style map"
        return table, why

    def _load_analogy(self, path: str | None) -> tuple:
        """The retrieval-conditioned synthesis net (``model.nets.analogy``) → (net or None, why
        it is None or None); without it the target is the blend (``model.synthesis.target``)."""
        # a damaged file fails in torch's unpickler (weights only) or in load_state_dict
        net, why = _load_asset(path, "synthesis net", lambda p: analogy.load(p)[0])
        if net is not None and net.cfg.chars != self.chars:
            return None, f"{path} was trained for other characters than this checkpoint's"
        return net, why

    @property
    def chars(self) -> str:
        """The characters this checkpoint's networks draw, in slot order (``cfg.chars``)."""
        return self.cfg.chars

    def _load_nearest(self, path: str | None) -> tuple:
        """The nearest-font outline asset → (asset or None, why it is None or None)."""
        asset, why = _load_asset(path, "nearest-font asset", NearestOutlines.load)
        if asset is not None and self.style_map is not None and not asset.matches(self.style_map.meta):
            return None, f"{path} holds other fonts than the style map"
        return asset, why

    # ------------------------------------------------------------------ references

    def references_from_font(self, path: str, chars: str = "ABab", face: int = 0) -> References:
        return references.from_font(path, chars, face, self.cfg.max_commands, self.cfg.chars)

    def references_from_svg(self, files: list, chars: str | None = None, scale: float = 1.0,
                            shift_em: float = 0.0) -> References:
        refs = references.from_svg(files, chars, self.cfg.max_commands, self.cfg.chars, scale, shift_em)
        return neighbours.centre_by_neighbours(self, refs)  # the files that state no advance

    # ---------------------------------------------------------------------- latent

    def encode(self, refs: References) -> np.ndarray:
        """The references' code z = μ."""
        return self.posterior(refs)[0]

    def code(self, refs: References, steps: int = fitting.STEPS) -> np.ndarray:
        """The code a few-shot font is made from: z fitted to the references (``fitted``)."""
        return self.fitted(refs, steps)[0]

    def fitted(self, refs: References, steps: int = fitting.STEPS) -> tuple:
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

    @torch.no_grad()
    def images(self, z: np.ndarray):
        """The synthesized images of a code, one per character of ``chars``:
        (64² (n, 64, 64), 256² (n, 256, 256))."""
        n = len(self.chars)
        img64 = self.model.decode_image(_codes(z, n), torch.arange(n))
        img256 = self.sr(img64) if self.sr is not None else torch.nn.functional.interpolate(
            img64[:, None], scale_factor=4, mode="bilinear")[:, 0]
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

    # ------------------------------------------------------ pipeline, spacing, output

    def generate(self, z: np.ndarray, refs: References | None = None, samples: int = 20, refine: bool = True,
                 seed: int = 0, temperature: float = 0.6, keep: int = 3, sources=DEFAULT_SOURCES,
                 k_nearest: int = 1, compactness: float = COMPACTNESS, progress=None,
                 keep_references: bool = True, check_letters: bool = True) -> pipeline.Result:
        """``model.synthesis.pipeline.generate`` with this studio."""
        return pipeline.generate(self, z, refs, samples=samples, refine=refine, seed=seed, temperature=temperature,
                                 keep=keep, sources=sources, k_nearest=k_nearest, compactness=compactness,
                                 progress=progress, keep_references=keep_references, check_letters=check_letters)

    def refine(self, res: pipeline.Result, progress=None, fine_all: bool = False) -> pipeline.Result:
        """``model.synthesis.pipeline.refine_result``: refine a result's pool, in place."""
        return pipeline.refine_result(res, progress, fine_all)

    def choose(self, res: pipeline.Result, char: str, index: int) -> pipeline.Result:
        """``model.synthesis.pipeline.choose``: switch one glyph to another candidate."""
        return pipeline.choose(res, char, index)

    def advances(self, z, outlines: dict, refs: References | None, ranking=None) -> dict:
        """Advance widths in em of every character of ``chars`` (``model.synthesis.spacing``;
        the fonts of ``ranking``, a ``model.synthesis.retrieval.Retrieval``, where given)."""
        return spacing.advances(self.style_map, z, outlines, refs, self.chars, ranking)

    def write(self, res: pipeline.Result, out: str, name: str = "DeepVecFont Generated",
              extra: dict | None = None) -> dict:
        """The output folder (``model.synthesis.output``) → its summary."""
        return output.write(res, out, self.checkpoint, name, extra)
