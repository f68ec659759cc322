"""`python -m model.cli.svg_placement`: how well SVG references land on the canvas
(``model.report.svg_placement``).

    python -m model.cli.svg_placement [--fonts FILE ...] [--no-dejavu] [--sets ABab all]
        [--conventions em-box fontforge drawing artboard] [--size 256] [--json OUT] [--model]

Exports each font's letters as SVG files in each convention (a font editor's em box y
down; FontForge's glyph export, y up under a flip; a drawing tool's box plus margin in the
drawing's coordinates; the same re-based onto artboards), places every set with
``read_svg_glyphs`` before (the legacy per-file placement) and after, and prints the mean
L1 at 256² of each placed reference against the same glyph read from the font file onto
the canvas. The fonts: the DejaVu fonts on the machine, plus any given.
"""
from __future__ import annotations

import argparse
import json
import sys

import torch

from model import cpu_threads
from model.outline.glyph import CHARS
from model.report.svg_placement import CONVENTIONS, dejavu_fonts, few_shot_routes, format_report, measure
from model.synthesis.studio import Studio


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m model.cli.svg_placement",
                                description="SVG references against the font file's canvas rendering")
    p.add_argument("--fonts", nargs="*", default=[], help="font files measured besides the DejaVu fonts")
    p.add_argument("--no-dejavu", action="store_true", help="only the fonts given with --fonts")
    p.add_argument("--sets", nargs="*", default=["ABab", "all"],
                   help="letter sets placed together ('all': the 52 letters); default ABab all")
    p.add_argument("--conventions", nargs="*", default=list(CONVENTIONS), choices=CONVENTIONS)
    p.add_argument("--size", type=int, default=256, help="image side for the L1 (default 256)")
    p.add_argument("--json", help="also write the numbers here")
    p.add_argument("--few-shot", action="store_true",
                   help="instead: generate whole fonts from A B a b given as the font file and as each convention's "
                        "SVGs (the shipped checkpoint), and compare the other letters' L1 at 256²")
    p.add_argument("--samples", type=int, default=20, help="with --few-shot: candidates per glyph")
    p.add_argument("--model", action="store_true",
                   help="'after' as the studio reads the files (the shipped checkpoint's nearest fonts set the "
                        "letters of files without an advance across it)")
    return p


def main(argv=None) -> int:
    args = parser().parse_args(argv)
    fonts = ([] if args.no_dejavu else dejavu_fonts()) + list(args.fonts)
    if not fonts:
        print("no fonts: install fonts-dejavu-core or give --fonts", file=sys.stderr)
        return 2
    sets = [CHARS if s == "all" else s for s in args.sets]
    bad = [c for s in sets for c in s if c not in CHARS]
    if bad:
        print(f"--sets takes letters A-Z a-z (or 'all'), not {' '.join(sorted(set(bad)))}", file=sys.stderr)
        return 2
    if args.few_shot:
        torch.set_num_threads(cpu_threads())
        studio = Studio()
        result = few_shot_routes(studio, fonts, [c for c in args.conventions if c != "fontforge"], samples=args.samples)
        for row in result["fonts"]:
            print(json.dumps(row))
        print("mean L1 of the other letters:", json.dumps({k: round(v, 4) for k, v in result["mean"].items()}),
              "ratio to the font file's:", json.dumps({k: round(v, 3) for k, v in result["ratio"].items()}))
        if args.json:
            with open(args.json, "w") as f:
                json.dump(result, f, indent=1)
        return 0
    studio = None
    if args.model:
        torch.set_num_threads(cpu_threads())
        studio = Studio()
    result = measure(fonts, sets, args.conventions, args.size, studio)
    print(format_report(result))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(result, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
