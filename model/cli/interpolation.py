"""`python -m model.cli.interpolation`: whether interpolations are really in between
(``model.report.interpolation``).

    python -m model.cli.interpolation --pair A B [--pair A B ...] [--steps 11] [--licences ofl|any]
        [--no-refine] [--no-search] [--json FILE]

prints a markdown table (one row per pair) and, on stderr, each pair's figures as JSON.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from dataclasses import replace

import torch

from model import DEFAULT_CHECKPOINT, DEFAULT_STYLE_MAP, cpu_threads
from model.report.interpolation import markdown, report
from model.synthesis.settings import DEFAULTS
from model.synthesis.studio import Studio


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m model.cli.interpolation")
    p.add_argument("--pair", nargs=2, action="append", metavar=("A", "B"), required=True,
                   help="two fonts: style-map names or font files")
    p.add_argument("--steps", type=int, default=11)
    p.add_argument("--licences", choices=("ofl", "any"), default=DEFAULTS.licences)
    p.add_argument("--samples", type=int, default=DEFAULTS.samples)
    p.add_argument("--checkpoint", default=DEFAULT_CHECKPOINT)
    p.add_argument("--style-map", default=DEFAULT_STYLE_MAP)
    p.add_argument("--no-refine", action="store_true")
    p.add_argument("--no-search", action="store_true", help="skip the library search at λ = 0.5")
    p.add_argument("--json", help="write the figures here")
    return p


def main(argv=None) -> int:
    a = parser().parse_args(argv)
    if a.steps < 3:
        print("error: --steps is at least 3 (0, ½ and 1)", file=sys.stderr)
        return 2
    torch.set_num_threads(cpu_threads())
    studio = Studio(a.checkpoint, a.style_map)
    s = replace(DEFAULTS, licences=a.licences, samples=a.samples)
    rows = report(studio, [tuple(p) for p in a.pair], a.steps, s, not a.no_refine, not a.no_search, sys.stderr)
    print("\n".join(markdown(rows)))
    if a.json:
        os.makedirs(os.path.dirname(os.path.abspath(a.json)), exist_ok=True)
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
