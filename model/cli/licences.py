"""`python -m model.cli.licences`: the training fonts' licence asset (``model.data.licence_asset``).

    python -m model.cli.licences build --data DATASET [--split train] [--out assets/font_licences.json]
    python -m model.cli.licences stats [--asset assets/font_licences.json]
    python -m model.cli.licences classify FONT   # one font file's licence entry

Bad input is one line on stderr and exit code 2."""
from __future__ import annotations

import argparse
import json
import os
import sys

from model.outline.files import MAX_FONT_BYTES, regular_file
from model.outline.fonts import open_font
from model import DEFAULT_LICENCES
from model.data import licences as L
from model.data.licence_asset import LicenceAsset, build
from model.outline.glyph import GlyphError


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2
        print(f"error: {' '.join(message.split())}", file=sys.stderr)
        sys.exit(2)


def parser() -> argparse.ArgumentParser:
    p = _Parser(prog="python -m model.cli.licences", description="The training fonts' licences.")
    sub = p.add_subparsers(dest="cmd", required=True, parser_class=_Parser)
    b = sub.add_parser("build", help="classify a dataset's fonts into the licence asset")
    b.add_argument("--data", required=True)
    b.add_argument("--split", default="train", choices=("train", "test"))
    b.add_argument("--out", default=DEFAULT_LICENCES)
    s = sub.add_parser("stats", help="fonts per licence class of an asset")
    s.add_argument("--asset", default=DEFAULT_LICENCES)
    c = sub.add_parser("classify", help="one font file's licence entry")
    c.add_argument("font")
    return p


def _classify(path: str) -> dict:
    regular_file(path, "font", MAX_FONT_BYTES)
    info = open_font(path)[0].info()
    return L.entry(info.license, info.license_url, info.copyright)


def main(argv=None) -> int:
    a = parser().parse_args(argv)
    try:
        if a.cmd == "build":
            if not os.path.isfile(os.path.join(a.data, "index.json")):
                raise GlyphError("unreadable", f"--data {a.data}: no index.json (not a dataset folder)")
            r = build(a.data, a.out, a.split)
            print(f"wrote {a.out}: {r['fonts']} fonts, {r['bytes']} bytes; " +
                  ", ".join(f"{k} {v}" for k, v in sorted(r["by_class"].items(), key=lambda kv: -kv[1])))
        elif a.cmd == "stats":
            counts = LicenceAsset.load(a.asset).counts()
            for k in L.CLASSES:
                print(f"{k:20s} {counts.get(k, 0)}")
        else:
            print(json.dumps(_classify(a.font), indent=1, ensure_ascii=False))
    except (GlyphError, OSError, ValueError, KeyError) as e:
        print(f"error: {' '.join(str(e).split())}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
