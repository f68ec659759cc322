"""`python -m model.data`: build a dataset from the corpus, print its summary, or write one
font's glyphs as the model sees them. Bad input is one line on stderr and exit code 2."""
from __future__ import annotations

import argparse
import os
import sys

from model.data.corpus import build, export_svg, format_summary
from model.data.dataset import load_index
from model.outline.charset import DRAWN, FULL, LETTERS
from model.outline.glyph import DEFAULT_MAX_COMMANDS, GlyphError

CHARSETS = {"letters": LETTERS, "full": FULL, "drawn": DRAWN}


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m model.data", description="The font corpus as a dataset.")
    sub = p.add_subparsers(dest="cmd", required=True)
    b = sub.add_parser("build", help="build a dataset from font folders")
    b.add_argument("--fonts", nargs="+", required=True)
    b.add_argument("--out", required=True)
    b.add_argument("--max-commands", type=int, default=DEFAULT_MAX_COMMANDS)
    b.add_argument("--image-size", type=int, default=64)
    b.add_argument("--workers", type=int, default=2)
    b.add_argument("--packages", help="keep only files installed by the Debian packages listed in this file")
    b.add_argument("--fontsource", help="a folder written by scripts/fetch_fontsource.py (Google Fonts)")
    b.add_argument("--chars", choices=sorted(CHARSETS), default="full",
                   help="the 52 letters; the letters, digits and punctuation (75); or every character of GF Latin "
                        "Core that is drawn rather than composed (158)")
    s = sub.add_parser("stats", help="print a dataset's build summary")
    s.add_argument("dir")
    e = sub.add_parser("export-svg", help="write a font's glyphs as the model sees them")
    e.add_argument("font")
    e.add_argument("--out", required=True)
    e.add_argument("--face", type=int, default=0)
    e.add_argument("--max-commands", type=int, default=DEFAULT_MAX_COMMANDS)
    return p


def _build(a) -> str:
    folders = list(a.fonts) + ([a.fontsource] if a.fontsource else [])
    missing = [d for d in folders if not os.path.isdir(d)]
    if missing:
        raise GlyphError("unreadable", f"not a folder: {', '.join(missing)}")
    if a.packages and not os.path.isfile(a.packages):
        raise GlyphError("unreadable", f"not a file: {a.packages}")
    return format_summary(build(a.fonts, a.out, a.max_commands, a.image_size, a.workers,
                                packages=a.packages, fontsource=a.fontsource, chars=CHARSETS[a.chars]))


def main(argv=None) -> int:
    a = parser().parse_args(argv)
    try:
        if a.cmd == "build":
            print(_build(a))
        elif a.cmd == "stats":
            index = load_index(a.dir)
            print(format_summary(index["summary"], index.get("fonts")))
        else:
            s = export_svg(a.font, a.out, a.face, a.max_commands)
            print(f"wrote {len(s['glyphs'])} glyphs of {s['source']['full_name']} to {a.out}")
    except (GlyphError, FileNotFoundError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
