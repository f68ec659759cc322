"""`python -m model.cli.kerning`: pair spacing measured as text is set (``model.report.spacing``).

    python -m model.cli.kerning compare SOURCE GENERATED   # the pairs' visual gaps in two fonts
    python -m model.cli.kerning self FONT ...              # the computed kerning vs the designer's
    python -m model.cli.kerning calibrate [--fonts F ...] [--limit 24]

``calibrate`` takes kerned TrueType fonts (by default the machine's /usr/share/fonts/truetype,
shuffled with seed 0) and prints, for each kerning strength and depth, the mean |Δ| in em
between the designer's kerned visual gaps and the unkerned / computed ones.
"""
from __future__ import annotations

import argparse
import glob
import json
import sys

import numpy as np

from model.report import spacing


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m model.cli.kerning", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    c = sub.add_parser("compare", help="the pairs' visual gaps of a generated font against its source")
    c.add_argument("source")
    c.add_argument("generated")
    c.add_argument("--pairs", action="store_true", help="print every pair")
    s = sub.add_parser("self", help="the computed kerning of fonts against their designers'")
    s.add_argument("fonts", nargs="+")
    k = sub.add_parser("calibrate", help="the kerning's strength and depth against designers' kerning")
    k.add_argument("--fonts", nargs="*", help="font files (default: the machine's TrueType fonts)")
    k.add_argument("--limit", type=int, default=24)
    k.add_argument("--strengths", type=float, nargs="*", default=[0.35, 0.45, 0.5, 0.55, 0.7])
    k.add_argument("--depths", type=float, nargs="*", default=[0.03, 0.05, 0.08])
    return p


def main(argv=None) -> int:
    a = parser().parse_args(argv)
    if a.cmd == "compare":
        r = spacing.compare(a.source, a.generated)
        per = r.pop("per_pair", {})
        print(json.dumps(r))
        if a.pairs:
            for p, v in per.items():
                print(p, json.dumps(v))
    elif a.cmd == "self":
        for f in a.fonts:
            print(f, json.dumps(spacing.self_kerning(f)))
    else:
        paths = a.fonts or sorted(glob.glob("/usr/share/fonts/truetype/*/*.ttf"))
        if not a.fonts:
            np.random.default_rng(0).shuffle(paths)
        fonts = spacing.kerned_fonts(paths, a.limit)
        print(f"{len(fonts)} kerned fonts: {' '.join(f[0].rsplit('/', 1)[-1] for f in fonts)}")
        for s, d, plain, ours in spacing.calibrate(fonts, a.strengths, a.depths):
            print(f"strength {s:.2f} depth {d:.2f}: mean |Δgap| unkerned {plain:.4f} em, computed {ours:.4f} em")
    return 0


if __name__ == "__main__":
    sys.exit(main())
