"""`python -m model.cli.categories`: each training font's Google Fonts category, for the map
(``model.data.categories``).

    python -m model.cli.categories --data DATASET --fontsource FS [--style-map M] [--nearest N]
                                   [--out assets/font_categories.npz]

prints how many fonts each origin (fontsource, monospace, PANOSE, measured) gave each category.
"""
from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np

from model import DEFAULT_CATEGORIES, DEFAULT_NEAREST, DEFAULT_STYLE_MAP
from model.data import categories as C
from model.data.library import Library
from model.outline import traits as T


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m model.cli.categories")
    p.add_argument("--data", required=True, help="the dataset the style map was made from (its index.json)")
    p.add_argument("--fontsource", required=True, help="the folder scripts/fetch_fontsource.py wrote")
    p.add_argument("--style-map", default=DEFAULT_STYLE_MAP)
    p.add_argument("--nearest", default=DEFAULT_NEAREST)
    p.add_argument("--out", default=DEFAULT_CATEGORIES)
    return p


def main(argv=None) -> int:
    a = parser().parse_args(argv)
    lib = Library.load(a.style_map, a.nearest)
    if not lib.ready:
        print(f"error: needs the style map and the outline asset ({lib.problems})", file=sys.stderr)
        return 2
    with open(os.path.join(a.data, "index.json")) as f:
        index = json.load(f)
    packages = {int(m["row"]): m["package"] for m in index["fonts"] if m.get("package") and "row" in m
                and m.get("split") == "train"}
    stated = C.fontsource_categories(a.fontsource)
    if not stated:
        print(f"error: no fontsource category found under {a.fontsource}", file=sys.stderr)
        return 2
    serif = np.full(len(lib.style_map), np.nan)
    for i, m in enumerate(lib.style_map.meta):
        if stated.get(packages.get(int(m["row"]), "")) is None:  # only the fonts no package names
            outlines = {c: o for c, o in zip(T.ALL_LETTERS, lib.glyphs(i, T.ALL_LETTERS)) if o}
            serif[i] = T.serif(outlines, 256) if outlines else np.nan
    fc = C.categorise(lib.style_map, packages, stated, serif)
    fc.save(a.out)
    print(f"{len(fc.names)} fonts → {a.out}")
    for origin, counts in fc.counts().items():
        print(f"  {origin}: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items(), key=lambda kv: -kv[1])))
    return 0


if __name__ == "__main__":
    sys.exit(main())
