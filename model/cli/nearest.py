"""`python -m model.cli.nearest pack --data DIR [--split train] [--out assets/nearest_outlines.npz]`:
write the nearest-font outline asset (``model.data.nearest``) from a dataset."""
from __future__ import annotations

import argparse
import sys

from model.data.nearest import DEFAULT_PATH, pack


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m model.cli.nearest")
    sub = p.add_subparsers(dest="cmd", required=True)
    k = sub.add_parser("pack", help="write the nearest-font outline asset from a dataset")
    k.add_argument("--data", required=True)
    k.add_argument("--split", default="train")
    k.add_argument("--out", default=DEFAULT_PATH)
    a = p.parse_args(argv)
    try:
        r = pack(a.data, a.out, a.split)
    except FileNotFoundError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"wrote {a.out}: {r['fonts']} fonts, {r['glyphs']} glyphs, {r['bytes'] / 2 ** 20:.2f} MiB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
