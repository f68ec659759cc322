"""`python -m model.bench`: benchmarks that print numbers (``model.report.bench``).

    python -m model.bench train [--data DIR] [--steps N]
        target glyphs per second of a training step (forward + backward + Adam) for the
        default layout (each font's references encoded once, K targets decoded) and for the
        plain loop (one target per font), same number of targets per step, one run.
    python -m model.bench raster [--threads N]
        ms per glyph forward+backward of the differentiable rasterizer at 64² and 256², one
        glyph and 52 batched, eager and compiled, next to cairosvg's forward per glyph.
    python -m model.bench generate [--checkpoint …] [--font FILE | --random SEED] [--samples 20]
        encode / decode / pool / score / refine / total seconds for one font (every glyph of
        the checkpoint): few-shot from A B a b of FILE, or the random draw of SEED (its
        draws and their check counted as encode).
    python -m model.bench interpolate [--word WORD] [--threads 1]
        milliseconds per interpolation-slider update (the app's live preview path).
    python -m model.bench percep [--data DIR]
        seconds per main-model step with and without the VGG perceptual term.
"""
from __future__ import annotations

import argparse
import json
import os
import sys

from model import DEFAULT_CHECKPOINT, DEFAULT_STYLE_MAP
from model.outline.glyph import CHARS
from model.report import bench


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m model.bench")
    sub = p.add_subparsers(dest="cmd", required=True)
    t = sub.add_parser("train")
    t.add_argument("--data", default="data/corpus50")
    t.add_argument("--steps", type=int, default=5)
    t.add_argument("--preset", default="small")
    pc = sub.add_parser("percep")
    pc.add_argument("--data", default="data/corpus50")
    pc.add_argument("--steps", type=int, default=3)
    r_ = sub.add_parser("raster")
    r_.add_argument("--threads", type=int, default=None)
    g = sub.add_parser("generate")
    g.add_argument("--checkpoint", default=DEFAULT_CHECKPOINT)
    g.add_argument("--style-map", default=DEFAULT_STYLE_MAP)
    g.add_argument("--font", default=os.path.join(bench.DEJAVU_DIR, "DejaVuSerif.ttf"))
    g.add_argument("--random", type=int, default=None, metavar="SEED",
                   help="time the random font of this seed instead of a few-shot font")
    g.add_argument("--samples", type=int, default=20)
    g.add_argument("--repeats", type=int, default=1)
    g.add_argument("--sources", nargs="+", default=["model", "model,nearest,trace"],
                   help="candidate pools to time, one after the other in this run")
    st = sub.add_parser("style", help="the style sliders' live preview")
    st.add_argument("--checkpoint", default=DEFAULT_CHECKPOINT)
    st.add_argument("--style-map", default=DEFAULT_STYLE_MAP)
    st.add_argument("--updates", type=int, default=30)
    st.add_argument("--word", default="Hamburgefonstiv")
    st.add_argument("--threads", type=int, default=1)
    it = sub.add_parser("interpolate")
    it.add_argument("--checkpoint", default=DEFAULT_CHECKPOINT)
    it.add_argument("--style-map", default=DEFAULT_STYLE_MAP)
    it.add_argument("--updates", type=int, default=40)
    it.add_argument("--word", default=None, help="preview only these letters instead of all 52")
    it.add_argument("--threads", type=int, default=1)
    return p


def main(argv=None):
    a = parser().parse_args(argv)
    if a.cmd == "style":
        print(json.dumps(bench.bench_style(a.checkpoint, a.style_map, a.updates, a.word, a.threads)))
    elif a.cmd == "interpolate":
        print(json.dumps(bench.bench_interpolate(a.checkpoint, a.style_map, a.updates, a.word or CHARS, a.threads)))
    elif a.cmd == "raster":
        print(json.dumps(bench.bench_raster(threads=a.threads), indent=1))
    elif a.cmd == "generate":
        out = {}
        for src in a.sources:
            r = out[src] = bench.bench_generate(a.checkpoint, a.style_map, a.font, a.samples, a.repeats,
                                                src.split(","), a.random)
            print(bench.generate_line(src, r))
        print(json.dumps(out))
    elif a.cmd == "percep":
        r = bench.bench_percep(a.data, a.steps)
        print(bench.percep_line(r))
        print(json.dumps(r))
    else:
        r = bench.bench_train(a.data, a.steps, a.preset)
        print("\n".join(bench.train_lines(r)))
        print(json.dumps(r))
    return 0


if __name__ == "__main__":
    sys.exit(main())
