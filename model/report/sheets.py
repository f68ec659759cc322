"""Sheets that show what a checkpoint does (PNG, for docs/):

    python -m model.cli.sheets --data DIR [--checkpoint …] [--out docs] [--fonts 8] [--no-refine]

- ``test_fonts.png``: 8 test-split fonts; per font four rows over a set of letters: ground
  truth, synthesized image, vector glyph (refined), and the references (A B a b) marked.
- ``random_fonts.png``: 8 fonts drawn from N(0, I), synthesized image over vector glyph, each
  labelled with how many of its 52 images a nearest-neighbour reader reads as the right letter;
  ``random_fonts_t<T>.png``: the same seeds at the app's default scale T, N(0, T² I)
  (the checked draw of ``model.synthesis.draws``, ``Settings.random_temperature``).

``write_sheets`` makes all three; the reader is ``model.report.evaluate.LetterReader``.
"""
from __future__ import annotations

import os

import numpy as np
from PIL import Image, ImageDraw

from model.data.dataset import load_split
from model.outline.fonts import display_names
from model.outline.glyph import CHARS, path_data, render
from model.report.evaluate import REF_CHARS, LetterReader, font_outlines
from model.synthesis.settings import DEFAULTS
from model.synthesis.references import References

SHOW = "ABabcdefghRSgjkpqyWxz"


def _tile(images, cell=48):
    row = np.concatenate([np.asarray(Image.fromarray(((1 - im) * 255).clip(0, 255).astype(np.uint8)).resize(
        (cell, cell), Image.BILINEAR)) for im in images], 1)
    return row


def _label(strip, text, width=190):
    canvas = Image.new("L", (width + strip.shape[1], strip.shape[0]), 255)
    canvas.paste(Image.fromarray(strip), (width, 0))
    ImageDraw.Draw(canvas).text((4, strip.shape[0] // 2 - 6), text[:30], fill=0)
    return np.asarray(canvas)


def test_sheet(studio, split, rows, refine=True, chars=SHOW):
    blocks = []
    for row in rows:
        gt = font_outlines(split, int(row))
        refs = References(REF_CHARS, {c: gt[c] for c in REF_CHARS})
        z = studio.code(refs)
        res = studio.generate(z, refs, samples=10 if refine else 6, refine=refine)
        idx = [CHARS.index(c) for c in chars]
        gt_img = render([path_data(gt[c]) for c in chars], 64)
        vec = render([path_data(res.final.get(c) or []) for c in chars], 64)
        synth = res.images64[idx]
        name = display_names(split.fonts[int(row)])["full_name"]
        strip = [_label(_tile(gt_img), f"{name}"), _label(_tile(synth), "  synthesized"),
                 _label(_tile(vec), "  vector (refined)" if refine else "  vector (raw)")]
        refmark = np.full_like(strip[0], 255)
        for k, c in enumerate(chars):
            if c in "ABab":
                refmark[:4, 190 + k * 48:190 + (k + 1) * 48] = 0  # a bar over the references
        blocks += [refmark[:6], *strip, np.full((10, strip[0].shape[1]), 255, np.uint8)]
    return np.concatenate(blocks, 0)


def random_sheet(studio, n=8, refine=False, chars=SHOW, reader=None, temperature=1.0):
    """Seeds 0 … n−1 drawn from N(0, T² I), each draw checked as the CLI and the app check it
    (``model.synthesis.draws``). ``reader`` (a ``model.report.evaluate.LetterReader``): label
    each draw with how many of its 52 synthesized images read as the right letter."""
    blocks = []
    for seed in range(n):
        z, _ = studio.random_code(seed, temperature)
        res = studio.generate(z, None, samples=6, refine=refine, seed=seed)
        idx = [CHARS.index(c) for c in chars]
        vec = render([path_data(res.final.get(c) or []) for c in chars], 64)
        near = res.closest[0][0] if res.closest else ""
        read = f", {round(reader.rate(res.images64[:52]) * 52)}/52 read" if reader is not None else ""
        blocks += [_label(_tile(res.images64[idx]), f"seed {seed} T={temperature:g} (near {near})"),
                   _label(_tile(vec), f"  vector{read}"), np.full((10, 190 + 48 * len(chars)), 255, np.uint8)]
    return np.concatenate(blocks, 0)


def write_sheets(studio, data: str, out: str, fonts: int = 8, refine: bool = True) -> list:
    """The three sheets of the module docstring, from the test split of ``data``, into
    ``out`` → their paths."""
    split = load_split(data, "test")
    rows = np.linspace(0, len(split) - 1, fonts).astype(int)
    os.makedirs(out, exist_ok=True)
    paths = [os.path.join(out, "test_fonts.png"), os.path.join(out, "random_fonts.png"),
             os.path.join(out, f"random_fonts_t{DEFAULTS.random_temperature:g}.png")]
    Image.fromarray(test_sheet(studio, split, rows, refine)).save(paths[0])
    reader = LetterReader.from_split(load_split(data, "train"))
    Image.fromarray(random_sheet(studio, 8, refine, reader=reader)).save(paths[1])
    # the app's default scale too
    Image.fromarray(random_sheet(studio, 8, refine, reader=reader, temperature=DEFAULTS.random_temperature)).save(paths[2])
    return paths
