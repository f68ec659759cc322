"""Benchmarks that print numbers (never timed tests).

    python -m model.bench train [--data DIR] [--steps N]
        target glyphs per second of a training step (forward + backward + Adam) for the
        default layout (each font's references encoded once, K targets decoded) and for the
        plain loop (one target per font), same number of targets per step, one run.
    python -m model.bench raster [--threads N]
        ms per glyph forward+backward of the differentiable rasterizer at 64² and 256², one
        glyph and 52 batched, eager and compiled, next to cairosvg's forward per glyph.
    python -m model.bench generate [--checkpoint …] [--font FILE] [--samples 20]
        encode / decode / score / refine / total seconds for one 52-glyph font.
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
import time

import numpy as np
import torch

from model import DEFAULT_CHECKPOINT, DEFAULT_STYLE_MAP, cpu_threads


def _seconds_per_step(model, ndr, batcher, steps, percep=None) -> float:
    """Mean seconds of a full training step (batch, forward, backward, Adam); the first
    step only warms up allocators and is not counted."""
    opt = torch.optim.Adam(model.parameters(), lr=1e-4)
    times = []
    for i in range(steps + 1):
        t = time.perf_counter()
        losses = model(batcher.batch(), ndr, percep)
        opt.zero_grad()
        losses["total"].backward()
        opt.step()
        if i:
            times.append(time.perf_counter() - t)
    return sum(times) / len(times)


def bench_train(data: str, steps: int, preset: str = "small") -> dict:
    from model.data.corpus import load_index, load_split
    from model.nets.deepvecfont import DeepVecFont, NeuralRasterizer, make_config
    from model.training.loop import Batcher

    torch.set_num_threads(cpu_threads())
    index = load_index(data)
    split = load_split(data, "train")
    base = make_config(preset)
    base.arg_mean, base.arg_std = index["arg_stats"]["mean"], index["arg_stats"]["std"]
    targets_per_step = base.batch_fonts * base.targets
    layouts = {
        "default": dict(batch_fonts=base.batch_fonts, targets=base.targets),
        "one-target-per-font": dict(batch_fonts=targets_per_step, targets=1),
    }
    results = {"preset": preset, "targets_per_step": targets_per_step, "threads": torch.get_num_threads()}
    for name, layout in layouts.items():
        cfg = make_config(preset, **layout)
        cfg.arg_mean, cfg.arg_std = base.arg_mean, base.arg_std
        torch.manual_seed(0)
        model, ndr = DeepVecFont(cfg), NeuralRasterizer(cfg).requires_grad_(False)
        batcher = Batcher(split, cfg, seed=0)
        sec = _seconds_per_step(model, ndr, batcher, steps)
        results[name] = {"seconds_per_step": round(sec, 3), "target_glyphs_per_second": round(targets_per_step / sec, 1)}
    results["speedup"] = round(results["default"]["target_glyphs_per_second"]
                               / results["one-target-per-font"]["target_glyphs_per_second"], 2)
    return results


def bench_percep(data: str, steps: int, preset: str = "small") -> dict:
    """Seconds per main-model training step with and without the perceptual term."""
    from model.data.corpus import load_index, load_split
    from model.nets.deepvecfont import DeepVecFont, NeuralRasterizer, Perceptual, make_config
    from model.training.loop import Batcher

    torch.set_num_threads(cpu_threads())
    index = load_index(data)
    split = load_split(data, "train")
    percep = Perceptual()
    out = {}
    for name, w in (("without", 0.0), ("with", 1e-3)):
        cfg = make_config(preset, w_percep=w)
        cfg.arg_mean, cfg.arg_std = index["arg_stats"]["mean"], index["arg_stats"]["std"]
        torch.manual_seed(0)
        model, ndr = DeepVecFont(cfg), NeuralRasterizer(cfg).requires_grad_(False)
        out[name] = round(_seconds_per_step(model, ndr, Batcher(split, cfg, seed=0), steps, percep), 3)
    out["cost_ratio"] = round(out["with"] / out["without"], 2)
    return out


def bench_generate(checkpoint: str, style_map: str, font: str, samples: int, repeats: int = 1,
                   sources=("model", "nearest", "trace")) -> dict:
    """Seconds per stage for a whole 52-glyph few-shot font (A B a b from ``font``) with a
    candidate pool of ``sources``."""
    from model.synthesis.studio import Studio

    torch.set_num_threads(cpu_threads())
    studio = Studio(checkpoint, style_map)
    runs = []
    for i in range(repeats + 1):  # the first run warms up
        t = time.perf_counter()
        refs = studio.references_from_font(font, "ABab")
        z = studio.encode(refs)
        enc = time.perf_counter() - t
        res = studio.generate(z, refs, samples=samples, refine=True, seed=i, sources=sources)
        sec = dict(res.seconds)
        sec["encode"] = round(enc, 3)
        sec["total"] = round(sec["total"] + enc, 3)
        if i:
            runs.append(sec)
    return {k: round(float(np.mean([r[k] for r in runs])), 3) for k in runs[0]}


def main(argv=None):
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
    g.add_argument("--font", default="/usr/share/fonts/truetype/dejavu/DejaVuSerif.ttf")
    g.add_argument("--samples", type=int, default=20)
    g.add_argument("--repeats", type=int, default=1)
    g.add_argument("--sources", nargs="+", default=["model", "model,nearest,trace"],
                   help="candidate pools to time, one after the other in this run")
    it = sub.add_parser("interpolate")
    it.add_argument("--checkpoint", default=DEFAULT_CHECKPOINT)
    it.add_argument("--style-map", default=DEFAULT_STYLE_MAP)
    it.add_argument("--updates", type=int, default=40)
    it.add_argument("--word", default=None, help="preview only these letters instead of all 52")
    it.add_argument("--threads", type=int, default=1)
    a = p.parse_args(argv)
    if a.cmd == "interpolate":
        from model.outline.glyph import CHARS
        from model.report.preview import bench_interpolate

        r = bench_interpolate(a.checkpoint, a.style_map, a.updates, a.word or CHARS, a.threads)
        print(json.dumps(r))
    if a.cmd == "raster":
        from model.synthesis.raster import bench_raster

        r = bench_raster(threads=a.threads)
        print(json.dumps(r, indent=1))
    if a.cmd == "generate":
        out = {}
        for src in a.sources:
            r = out[src] = bench_generate(a.checkpoint, a.style_map, a.font, a.samples, a.repeats, src.split(","))
            print(f"{src:>20}: " + "  ".join(f"{k} {v:.2f} s" for k, v in r.items()))
        print(json.dumps(out))
    if a.cmd == "percep":
        r = bench_percep(a.data, a.steps)
        print(f"main step without perceptual: {r['without']} s, with: {r['with']} s ({r['cost_ratio']}x)")
        print(json.dumps(r))
    if a.cmd == "train":
        r = bench_train(a.data, a.steps, a.preset)
        for name in ("default", "one-target-per-font"):
            print(f"{name:>22}: {r[name]['target_glyphs_per_second']:8.1f} target glyphs/s "
                  f"({r[name]['seconds_per_step']} s/step, {r['targets_per_step']} targets/step)")
        print(f"{'speedup':>22}: {r['speedup']}x   ({r['threads']} threads)")
        print(json.dumps(r))
    return 0


if __name__ == "__main__":
    sys.exit(main())
