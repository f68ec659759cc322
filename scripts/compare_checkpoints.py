"""Two checkpoints on the same unseen fonts: the synthesized images from A B a b against
each font's own glyphs, per group (letters other than the references, digits, punctuation),
at 64² and 256², and the digits and marks taken from DejaVu Sans as the baseline.

    python scripts/compare_checkpoints.py --data data/corpus75 --a assets/deepvecfont.pt \
        --b runs/wide/wide.pt [--exclude-map assets/style_map.npz] [--n 60] [--json OUT]

The fonts: the dataset's test split, less any font whose full name or family is on
``--exclude-map`` (the fonts the other checkpoint trained on), so neither checkpoint saw them.
"""
from __future__ import annotations

import argparse
import json
import sys

import numpy as np
import torch

sys.path.insert(0, __file__.rsplit("/scripts/", 1)[0])

from model import cpu_threads  # noqa: E402
from model.data.style_map import StyleMap  # noqa: E402
from model.outline.charset import DIGITS, LETTERS, PUNCTUATION  # noqa: E402
from model.outline.fonts import open_font  # noqa: E402
from model.outline.glyph import GlyphError, path_data, render  # noqa: E402
from model.synthesis.studio import Studio  # noqa: E402

REFS = "ABab"
DEJAVU = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"


def truth(face, chars, size):
    out = {}
    for c in chars:
        try:
            out[c] = render([path_data(face.outline(c))], size)[0]
        except GlyphError:
            continue
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--data", required=True)
    p.add_argument("--a", required=True)
    p.add_argument("--b", required=True)
    p.add_argument("--exclude-map", default=None)
    p.add_argument("--n", type=int, default=60)
    p.add_argument("--json")
    p.add_argument("--fit-steps", type=int, default=0, help="also score z fitted to the references (this many steps)")
    a = p.parse_args(argv)
    torch.set_num_threads(cpu_threads(1))
    index = json.load(open(f"{a.data}/index.json"))
    fonts = [f for f in index["fonts"] if f["split"] == "test"]
    if a.exclude_map:
        seen = StyleMap.load(a.exclude_map)
        names = {m["full_name"] for m in seen.meta} | {m["family"] for m in seen.meta}
        fonts = [f for f in fonts if f["full_name"] not in names and f["family"] not in names]
    fonts = fonts[:a.n]
    studios = {k: Studio(path, style_map=None, nearest=None, letter_bank=None) for k, path in (("a", a.a), ("b", a.b))}
    dejavu = open_font(DEJAVU)[0]
    base = {c: render([path_data(dejavu.outline(c))], 256)[0] for c in DIGITS + PUNCTUATION}
    rows = []
    for f in fonts:
        try:
            face = open_font(f["path"])[int(f.get("face", 0))]
            row = {"font": f["full_name"]}
            gt64, gt256 = truth(face, LETTERS + DIGITS + PUNCTUATION, 64), truth(face, LETTERS + DIGITS + PUNCTUATION, 256)
            arms = [(k, st, 0) for k, st in studios.items()]
            arms += [(f"{k}fit", st, a.fit_steps) for k, st in studios.items()] if a.fit_steps else []
            for k, st, steps in arms:
                refs = st.references_from_font(f["path"], REFS)
                img64, img256 = st.images(st.fitted(refs, steps)[0] if steps else st.encode(refs))
                for group, chars in (("letters", [c for c in LETTERS if c not in REFS]), ("digits", DIGITS),
                                     ("punctuation", PUNCTUATION)):
                    have = [c for c in chars if c in st.chars and c in gt64]
                    if have:
                        row[f"{k}_{group}_64"] = float(np.mean([np.abs(img64[st.chars.index(c)] - gt64[c]).mean() for c in have]))
                        row[f"{k}_{group}_256"] = float(np.mean([np.abs(img256[st.chars.index(c)] - gt256[c]).mean() for c in have]))
            for group, chars in (("digits", DIGITS), ("punctuation", PUNCTUATION)):
                have = [c for c in chars if c in gt256]
                if have:
                    row[f"dejavu_{group}_256"] = float(np.mean([np.abs(base[c] - gt256[c]).mean() for c in have]))
            rows.append(row)
        except GlyphError as e:
            print(f"skip {f['full_name']}: {e}", file=sys.stderr)
    keys = sorted({k for r in rows for k in r if k != "font"})
    summary = {k: round(float(np.mean([r[k] for r in rows if k in r])), 5) for k in keys}
    summary["fonts"] = len(rows)
    print(json.dumps(summary, indent=1))
    if a.json:
        json.dump({"summary": summary, "rows": rows}, open(a.json, "w"), indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
