"""Sheets that show what a checkpoint does (PNG, for docs/):

    python -m model.report.sheets --data DIR [--checkpoint …] [--out docs] [--fonts 8] [--no-refine]

- ``test_fonts.png``: 8 test-split fonts; per font four rows over a set of letters: ground
  truth, synthesized image, vector glyph (refined), and the references (A B a b) marked.
- ``random_fonts.png``: 8 fonts drawn from N(0, I), synthesized image over vector glyph, each
  labelled with how many of its 52 images a nearest-neighbour reader reads as the right letter;
  ``random_fonts_t<T>.png``: the same seeds at the app's default scale T, N(0, T² I).
"""
from __future__ import annotations

import argparse
import os
import sys

import numpy as np
import torch

from model import cpu_threads
from PIL import Image, ImageDraw

from model.outline.glyph import CHARS, path_data, render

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
    from model.report.evaluate import font_outlines
    from model.outline.fonts import display_names
    from model.synthesis.studio import References

    blocks = []
    for row in rows:
        gt = font_outlines(split, int(row))
        refs = References(list("ABab"), {c: gt[c] for c in "ABab"})
        z = studio.encode(refs)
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
    """Seeds 0 … n−1 drawn from N(0, T² I). ``reader`` (an ``evaluate.LetterReader``): label
    each draw with how many of its 52 synthesized images read as the right letter."""
    blocks = []
    for seed in range(n):
        z = np.random.default_rng(seed).standard_normal(studio.cfg.latent).astype(np.float32) * temperature
        res = studio.generate(z, None, samples=6, refine=refine, seed=seed)
        idx = [CHARS.index(c) for c in chars]
        vec = render([path_data(res.final.get(c) or []) for c in chars], 64)
        near = res.nearest[0][0] if res.nearest else ""
        read = f", {round(reader.rate(res.images64) * 52)}/52 read" if reader is not None else ""
        blocks += [_label(_tile(res.images64[idx]), f"seed {seed} T={temperature:g} (near {near})"),
                   _label(_tile(vec), f"  vector{read}"), np.full((10, 190 + 48 * len(chars)), 255, np.uint8)]
    return np.concatenate(blocks, 0)


def main(argv=None):
    from model.data.corpus import load_split
    from model.synthesis.studio import DEFAULT_CHECKPOINT, DEFAULT_STYLE_MAP, RANDOM_TEMPERATURE, Studio

    p = argparse.ArgumentParser(prog="python -m model.report.sheets")
    p.add_argument("--data", required=True)
    p.add_argument("--checkpoint", default=DEFAULT_CHECKPOINT)
    p.add_argument("--style-map", default=DEFAULT_STYLE_MAP)
    p.add_argument("--out", default="docs")
    p.add_argument("--fonts", type=int, default=8)
    p.add_argument("--no-refine", action="store_true")
    a = p.parse_args(argv)
    torch.set_num_threads(cpu_threads())
    studio = Studio(a.checkpoint, a.style_map)
    split = load_split(a.data, "test")
    rows = np.linspace(0, len(split) - 1, a.fonts).astype(int)
    os.makedirs(a.out, exist_ok=True)
    Image.fromarray(test_sheet(studio, split, rows, not a.no_refine)).save(os.path.join(a.out, "test_fonts.png"))
    from model.report.evaluate import LetterReader

    reader = LetterReader.from_split(load_split(a.data, "train"))
    Image.fromarray(random_sheet(studio, 8, not a.no_refine, reader=reader)).save(os.path.join(a.out, "random_fonts.png"))
    # the app's default scale too
    t = RANDOM_TEMPERATURE
    Image.fromarray(random_sheet(studio, 8, not a.no_refine, reader=reader, temperature=t)).save(
        os.path.join(a.out, f"random_fonts_t{t:g}.png"))
    print(f"wrote {a.out}/test_fonts.png, {a.out}/random_fonts.png and {a.out}/random_fonts_t{t:g}.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
