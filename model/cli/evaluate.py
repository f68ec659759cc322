"""`python -m model.evaluate`: the paper's evaluation (``model.report.evaluate``).

    python -m model.evaluate --data DIR [--split test] [--n 100] [--out docs/eval.md]
        [--checkpoint assets/deepvecfont.pt] [--style-map assets/style_map.npz] [--samples 20]
        [--k-nearest 1] [--set NAME=VALUE ...] [--nearest assets/nearest_outlines.npz]
        [--identity-cache FILE.npz] [--prior-only [--ocr-seeds 64] [--temperature 0.8] [--pairs A|B ...]]
    python -m model.evaluate --fonts FILE [FILE ...] [--out docs/unseen.md] [--set NAME=VALUE ...]

``--set NAME=VALUE`` (repeatable) sweeps a generation setting (a field of
``model.synthesis.settings.Settings``, the value parsed by its type: ``--set turn_weight=0.3``,
``--set sources=model,trace``, ``--set check_letters=false``, ``--set coarse_steps=12,6``); it
wins over ``--samples`` and ``--k-nearest``; an unknown name or a bad value is a one-line error,
exit 2. The identity tables (``model.report.identity``) rank every output among the training
fonts of the nearest-font asset, whose 64² renderings are made once and cached at
``--identity-cache`` (default: the user's cache folder, named by the asset).

Writes ``--out`` (Markdown) and the numbers beside it (``.json``) and prints the Markdown;
``--prior-only`` prints only how letter-like random codes are, as JSON and Markdown, and, with
``--ocr-seeds N`` (default 64; 0: off), the random fonts of seeds 0…N−1 made whole and read by
tesseract (``model.report.random_fonts``), and the interpolations between ``--pairs``.
"""
from __future__ import annotations

import argparse
import json
import os
import sys

import torch

from dataclasses import replace

from model import DEFAULT_CHECKPOINT, DEFAULT_LETTER_BANK, DEFAULT_NEAREST, DEFAULT_STYLE_MAP, cpu_threads
from model.data.letter_bank import LetterBank
from model.report import identity, unseen
from model.report.evaluate import evaluate, parse_settings, prior_markdown, prior_report, write_report
from model.report.random_fonts import interpolation_report, markdown, random_font_report
from model.synthesis.settings import DEFAULTS
from model.synthesis.studio import Studio


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m model.evaluate")
    p.add_argument("--data", help="the dataset; with --prior-only, \"none\" skips its part (the letter reader, the test fonts)")
    p.add_argument("--split", default="test")
    p.add_argument("--n", type=int, default=100)
    p.add_argument("--out", default="docs/eval.md")
    p.add_argument("--checkpoint", default=DEFAULT_CHECKPOINT)
    p.add_argument("--style-map", default=DEFAULT_STYLE_MAP)
    p.add_argument("--samples", type=int, default=20)
    p.add_argument("--k-nearest", type=int, default=1)
    p.add_argument("--prior-only", action="store_true",
                   help="only how letter-like random codes are (printed; --out is left alone)")
    p.add_argument("--ocr-seeds", type=int, default=64, help="random fonts read by tesseract (--prior-only)")
    p.add_argument("--temperature", type=float, default=DEFAULTS.random_temperature)
    p.add_argument("--pairs", nargs="*", default=[], help="style-map font pairs 'A|B' to interpolate")
    p.add_argument("--letter-bank", default=DEFAULT_LETTER_BANK)
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE", dest="assignments",
                   help="a generation setting (a field of model.synthesis.settings.Settings), repeatable")
    p.add_argument("--nearest", default=DEFAULT_NEAREST, help="the training fonts' outlines")
    p.add_argument("--identity-cache", help="the training fonts' 64² renderings for the identity tables (.npz)")
    p.add_argument("--fonts", nargs="+", help="font files of families the corpus never held: the product against "
                                              "the most similar existing font (model.report.unseen); --out default "
                                              "docs/unseen.md")
    return p


def main(argv=None):
    p = parser()
    a = p.parse_args(argv)
    try:
        a.settings, _ = parse_settings(a.assignments, replace(DEFAULTS, samples=a.samples, k_nearest=a.k_nearest))
    except ValueError as e:
        print(f"error: {' '.join(str(e).split())}", file=sys.stderr)
        return 2
    torch.set_num_threads(cpu_threads())
    if a.fonts:
        return _unseen(a)
    if not a.data:
        p.error("--data is required (or --fonts FILE ...)")
    if a.prior_only:
        rep = prior_report(a.data, a.checkpoint) if a.data != "none" else None
        if rep:
            print(json.dumps(rep))
            print("\n".join(prior_markdown(rep["prior"], rep["spread"])))
        if a.ocr_seeds or a.pairs:
            studio = Studio(a.checkpoint, a.style_map)
            lib = identity.LibraryImages.cached(studio.library, a.identity_cache) \
                if a.ocr_seeds and studio.library.outlines is not None else None
            fonts = random_font_report(studio, range(a.ocr_seeds), a.temperature, LetterBank.load(a.letter_bank),
                                       a.samples, library=lib) if a.ocr_seeds else None
            interp = interpolation_report(studio, [p.split("|") for p in a.pairs], samples=a.samples) if a.pairs else None
            print(json.dumps({"random_fonts": fonts, "interpolation": interp}))
            print("\n".join(markdown(fonts, interp) if fonts else []))
        return 0
    s = a.settings
    r = evaluate(a.data, a.split, a.n, a.checkpoint, a.style_map, s.samples, s.k_nearest, nearest=a.nearest,
                 settings=s, identity_cache=a.identity_cache)
    print(write_report(r, a.out, a.checkpoint, a.data, a.split))
    return 0


def _unseen(a) -> int:
    studio = Studio(a.checkpoint, a.style_map, nearest=a.nearest)
    rep = unseen.evaluate_fonts(studio, a.fonts, a.settings.samples, settings=a.settings, identity_cache=a.identity_cache)
    out = a.out if a.out != "docs/eval.md" else "docs/unseen.md"
    md = unseen.markdown(rep, "python -m model.evaluate --fonts " + " ".join(os.path.relpath(f) for f in a.fonts))
    with open(out, "w") as f:
        f.write(md)
    with open(os.path.splitext(out)[0] + ".json", "w") as f:
        json.dump(rep, f, indent=1)
    print(md)
    return 0


if __name__ == "__main__":
    sys.exit(main())
