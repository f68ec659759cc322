"""`python -m model.cli.sheets`: the PNG sheets of what a checkpoint does (``model.report.sheets``).

    python -m model.cli.sheets --data DIR [--checkpoint …] [--style-map …] [--out docs] [--fonts 8] [--no-refine]

writes ``test_fonts.png``, ``random_fonts.png`` and ``random_fonts_t<T>.png`` into ``--out``.
"""
from __future__ import annotations

import argparse
import sys

import torch

from model import DEFAULT_CHECKPOINT, DEFAULT_STYLE_MAP, cpu_threads
from model.report.sheets import write_sheets
from model.synthesis.studio import Studio


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m model.cli.sheets")
    p.add_argument("--data", required=True)
    p.add_argument("--checkpoint", default=DEFAULT_CHECKPOINT)
    p.add_argument("--style-map", default=DEFAULT_STYLE_MAP)
    p.add_argument("--out", default="docs")
    p.add_argument("--fonts", type=int, default=8)
    p.add_argument("--no-refine", action="store_true")
    return p


def main(argv=None):
    a = parser().parse_args(argv)
    torch.set_num_threads(cpu_threads())
    paths = write_sheets(Studio(a.checkpoint, a.style_map), a.data, a.out, a.fonts, not a.no_refine)
    print(f"wrote {paths[0]}, {paths[1]} and {paths[2]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
