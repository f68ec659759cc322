"""`python -m model.cli.nearest pack --data DIR [--split train] [--out assets/nearest_outlines.npz]`:
write the nearest-font outline asset (``model.data.nearest``) from a dataset;
`python -m model.cli.nearest turning [--out assets/letter_turning.npz]`: the letter-turning
table (``model.data.letter_turning``) of the shipped style map's fonts, from that asset;
`python -m model.cli.nearest ink [--out assets/letter_ink.npz]`: the letter-ink model
(``model.data.letter_ink``) fitted on the same fonts' outlines."""
from __future__ import annotations

import argparse
import sys

from model import DEFAULT_NEAREST, DEFAULT_STYLE_MAP
from model.data import letter_ink, letter_turning
from model.data.nearest import DEFAULT_PATH, NearestOutlines, pack
from model.data.style_map import StyleMap


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m model.cli.nearest")
    sub = p.add_subparsers(dest="cmd", required=True)
    k = sub.add_parser("pack", help="write the nearest-font outline asset from a dataset")
    k.add_argument("--data", required=True)
    k.add_argument("--split", default="train")
    k.add_argument("--out", default=DEFAULT_PATH)
    t = sub.add_parser("turning", help="write the letter-turning table of the style map's fonts")
    t.add_argument("--nearest", default=DEFAULT_NEAREST)
    t.add_argument("--style-map", default=DEFAULT_STYLE_MAP)
    t.add_argument("--out", default=letter_turning.DEFAULT_PATH)
    i = sub.add_parser("ink", help="fit the letter-ink model on the style map's fonts")
    i.add_argument("--nearest", default=DEFAULT_NEAREST)
    i.add_argument("--style-map", default=DEFAULT_STYLE_MAP)
    i.add_argument("--out", default=letter_ink.DEFAULT_PATH)
    a = p.parse_args(argv)
    if a.cmd in ("turning", "ink"):
        return _from_fonts(a)
    try:
        r = pack(a.data, a.out, a.split)
    except FileNotFoundError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"wrote {a.out}: {r['fonts']} fonts, {r['glyphs']} glyphs, {r['bytes'] / 2 ** 20:.2f} MiB")
    return 0


def _from_fonts(a) -> int:
    try:
        near, sm = NearestOutlines.load(a.nearest), StyleMap.load(a.style_map)
    except (FileNotFoundError, OSError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if not near.matches(sm.meta):
        print(f"error: {a.nearest} holds other fonts than {a.style_map}", file=sys.stderr)
        return 2
    if a.cmd == "ink":
        arrays = letter_ink.build(near, sm)
        letter_ink.save(a.out, arrays)
        print(f"wrote {a.out}: fitted on {int(arrays['fonts'])} fonts, {len(str(arrays['chars']))} letters")
        return 0
    arrays = letter_turning.build(near, sm)
    letter_turning.save(a.out, arrays)
    print(f"wrote {a.out}: {len(arrays['names'])} fonts × {len(str(arrays['chars']))} letters")
    return 0


if __name__ == "__main__":
    sys.exit(main())
