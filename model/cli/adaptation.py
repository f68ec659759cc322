"""`python -m model.cli.adaptation`: test-time adaptation of the image decoder on the test
split (``model.report.adaptation``).

    python -m model.cli.adaptation --data DIR [--n 30] [--config norm:30:1e-3:1 ...] [--no-search]

``--config PART:STEPS:LR:REG`` (repeatable; the decoder as trained is always measured) names
what adapts ("norm", "net" or "all"), the Adam steps, the step size and the pull back.
Prints a markdown table and, with ``--json``, writes every font's row.
"""
from __future__ import annotations

import argparse
import json
import sys

import numpy as np
import torch
from tqdm import tqdm

from model import DEFAULT_CHECKPOINT, DEFAULT_STYLE_MAP, cpu_threads
from model.data.dataset import load_split
from model.report import adaptation as A
from model.report import identity as I
from model.synthesis.studio import Studio


def _config(text: str) -> tuple:
    part, steps, lr, reg = text.split(":")
    if part not in ("norm", "net", "all"):
        raise argparse.ArgumentTypeError(f"what adapts is norm, net or all, not {part!r}")
    return part, int(steps), float(lr), float(reg)


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m model.cli.adaptation")
    p.add_argument("--data", required=True)
    p.add_argument("--split", default="test")
    p.add_argument("--n", type=int, default=30)
    p.add_argument("--config", type=_config, action="append", default=[])
    p.add_argument("--checkpoint", default=DEFAULT_CHECKPOINT)
    p.add_argument("--style-map", default=DEFAULT_STYLE_MAP)
    p.add_argument("--no-search", action="store_true", help="skip the library search (the rank)")
    p.add_argument("--json")
    return p


def main(argv=None) -> int:
    a = parser().parse_args(argv)
    torch.set_num_threads(cpu_threads())
    studio = Studio(a.checkpoint, a.style_map)
    split = load_split(a.data, a.split)
    lib = None if a.no_search else I.LibraryImages.cached(studio.library)
    rows_at = np.unique(np.linspace(0, len(split) - 1, min(a.n, len(split))).astype(int))
    configs = [("norm", 0, 0.0, 0.0)] + a.config
    rows = []
    for r in tqdm(rows_at, desc="adapting", file=sys.stderr):
        rows += A.probe_font(studio, split, int(r), configs, lib)
    print("\n".join(A.markdown(A.summarize(rows))))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
