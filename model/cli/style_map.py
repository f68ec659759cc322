"""`python -m model.cli.style_map`: compute the style map of a dataset split with a trained
checkpoint and write it (``model.data.style_map_build.compute``, ``StyleMap.save``)."""
from __future__ import annotations

import argparse
import sys

import torch

from model import DEFAULT_CHECKPOINT, DEFAULT_STYLE_MAP, cpu_threads
from model.data.style_map_build import compute


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m model.cli.style_map")
    p.add_argument("--checkpoint", default=DEFAULT_CHECKPOINT)
    p.add_argument("--data", default="data/corpus50")
    p.add_argument("--split", default="train")
    p.add_argument("--out", default=DEFAULT_STYLE_MAP)
    a = p.parse_args(argv)
    torch.set_num_threads(cpu_threads())
    sm = compute(a.checkpoint, a.data, a.split)
    sm.save(a.out)
    print(f"wrote {len(sm)} fonts to {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
