"""`python -m model.cli.style_map`: compute the style map of a dataset split with a trained
checkpoint and write it (``model.data.style_map_build.compute``, ``StyleMap.save``); or, with
``--density-only``, fit the latent density (``model.data.density``) to an existing map's codes
and write the map back with it."""
from __future__ import annotations

import argparse
import sys

import torch

from model import DEFAULT_CHECKPOINT, DEFAULT_STYLE_MAP, cpu_threads
from model.data.density import COMPONENTS, LatentDensity
from model.data.style_map import StyleMap
from model.data.style_map_build import compute


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m model.cli.style_map")
    p.add_argument("--checkpoint", default=DEFAULT_CHECKPOINT)
    p.add_argument("--data", default="data/corpus50")
    p.add_argument("--split", default="train")
    p.add_argument("--out", default=DEFAULT_STYLE_MAP)
    p.add_argument("--density-only", action="store_true", help="refit only the latent density of the map at --out")
    p.add_argument("--components", type=int, default=COMPONENTS)
    a = p.parse_args(argv)
    torch.set_num_threads(cpu_threads())
    if a.density_only:
        sm = StyleMap.load(a.out)
    else:
        sm = compute(a.checkpoint, a.data, a.split)
    sm.density = LatentDensity.fit(sm.latents, a.components)
    sm.save(a.out)
    print(f"wrote {len(sm)} fonts to {a.out} (latent density: {len(sm.density.weights)} components)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
