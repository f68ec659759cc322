"""Benchmarks that print numbers (never timed tests), as ``python -m model.bench`` runs them
(``model.cli.bench``):

- ``bench_train``: target glyphs per second of a training step (forward + backward + Adam)
  for the default layout (each font's references encoded once, K targets decoded) and for
  the plain loop (one target per font), same number of targets per step, one run.
- ``bench_raster``: ms per glyph forward+backward of the differentiable rasterizer
  (``model.synthesis.raster``) at 64² and 256², one glyph ('g') and the 52 letters of
  DejaVu Sans batched, eager and compiled, next to cairosvg's forward per glyph, with the
  mean |diff| from cairosvg (the numbers in the rasterizer's docstring).
- ``bench_generate``: encode / decode / pool / score / refine / total seconds for one
  52-glyph few-shot font (``model.synthesis.pipeline``; README's "one 52-glyph font").
- ``bench_interpolate``: milliseconds per interpolation-slider update, the app's live
  preview path (``Studio.preview`` + ``model.report.preview.preview_sheet``); target 150 ms.
- ``bench_percep``: seconds per main-model step with and without the VGG perceptual term.

Warm-up runs are not counted; raster reports the best of its repeats, interpolate the
median, 90th percentile and maximum, the others means; the thread count goes with the numbers.
"""
from __future__ import annotations

import glob
import math
import os
import time

import numpy as np
import torch

from model import cpu_threads
from model.data.batches import Batcher
from model.data.dataset import load_index, load_split
from model.nets.deepvecfont import DeepVecFont, NeuralRasterizer, Perceptual, make_config
from model.outline.fonts import open_font
from model.outline.glyph import CHARS, encode, path_data, render
from model.report.preview import preview_sheet, quick_glyphs, typeset
from model.synthesis.latent import interpolate
from model.synthesis.raster import (DEFAULT_SAMPLES, DEFAULT_SOFTNESS, batch_segments, compiled_in_use, rasterize,
                                    render_tensor_glyphs, segments_from_tensor)
from model.synthesis.studio import Studio, options

DEJAVU_DIR = "/usr/share/fonts/truetype/dejavu"
INTERPOLATE_TARGET_MS = 150  # the slider's target per update, reported next to the numbers


# ---------------------------------------------------------------------- training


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
                   sources=("model", "nearest", "trace"), random_seed: int | None = None) -> dict:
    """Seconds per stage for a whole font (every glyph of the checkpoint) with a candidate pool
    of ``sources``: few-shot from A B a b of ``font``, or the random draw of ``random_seed``
    (its draws and their legibility check are the encode stage)."""
    torch.set_num_threads(cpu_threads())
    studio = Studio(checkpoint, style_map)
    runs = []
    for i in range(repeats + 1):  # the first run warms up
        if random_seed is None:
            d = studio.design("few-shot", font=font, chars="ABab")
        else:
            d = studio.design("random", seed=random_seed)
        res = studio.make_font(d, options(samples=samples, seed=i, sources=sources))
        if i:
            runs.append(dict(res.seconds))
    return {k: round(float(np.mean([r[k] for r in runs])), 3) for k in runs[0]}


# ---------------------------------------------------------------------- raster


def _dejavu_glyphs(name="DejaVuSans.ttf"):
    path = os.path.join(DEJAVU_DIR, name)
    if not os.path.exists(path):
        hits = glob.glob(f"/usr/share/fonts/**/{name}", recursive=True)
        if not hits:
            raise FileNotFoundError(f"{name} not found: install fonts-dejavu-core")
        path = hits[0]
    face = open_font(path)[0]
    return [encode(face.outline(c), 200) for c in CHARS]


def bench_raster(repeats: int = 3, threads: int | None = None) -> dict:
    """Forward + backward ms per glyph at 64² and 256², one glyph ('g') and the 52 letters
    of DejaVu Sans as one batch, eager and compiled (compiled rows run eager where this
    machine cannot compile; ``compiled`` says which), next to cairosvg's forward ms per
    glyph (``model.outline.glyph.render``, the 52 letters on one sheet), with the mean |diff|
    from cairosvg. Best of ``repeats`` after a warm-up; the first compile is reported.
    ``threads`` sets torch's intra-op threads for the run (restored after): on a machine
    shared with a training job, 1 thread gives steadier numbers than oversubscribing."""
    previous = torch.get_num_threads()
    if threads:
        torch.set_num_threads(threads)
    try:
        return _bench(repeats)
    finally:
        torch.set_num_threads(previous)


def _timed(fn, n, repeats):
    """(best ms per item of ``repeats`` calls, seconds of the warm-up call)."""
    t0 = time.perf_counter()
    fn()  # warm-up, and the compile in compiled mode
    first = time.perf_counter() - t0
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return 1000.0 * best / n, first


def _bench(repeats: int) -> dict:
    glyphs = _dejavu_glyphs()
    segs = [segments_from_tensor(g.types, g.args, g.pos)[0] for g in glyphs]
    batch, mask = batch_segments(segs)
    one = segs[CHARS.index("g")][None]
    paths = [path_data(g) for g in glyphs]
    result = {"threads": torch.get_num_threads(), "segments_52": int(mask.sum()),
              "segments_g": int(one.shape[1]), "samples": DEFAULT_SAMPLES,
              "softness_px": DEFAULT_SOFTNESS}
    for comp in (False, True):
        for size in (64, 256):
            row = result.setdefault(f"{size}px", {})
            for name, (x, m) in (("single", (one, None)), ("batch52", (batch, mask))):
                def step(x=x, m=m):
                    x = x.clone().requires_grad_(True)
                    rasterize(x, m, size, compile=comp).sum().backward()
                ms, first = _timed(step, x.shape[0], repeats)
                row[f"{'compiled' if comp else 'eager'}_{name}_ms"] = round(ms, 3)
                if comp:  # the compiles happen in these warm-ups (none left once cached)
                    result.setdefault("compiled_warmup_s", {})[f"{size}px_{name}"] = round(first, 1)
    result["compiled"] = compiled_in_use()
    for size in (64, 256):
        row = result[f"{size}px"]
        row["cairosvg_forward_ms"] = round(_timed(lambda: render(paths, size), len(paths), repeats)[0], 3)
        with torch.no_grad():
            img = render_tensor_glyphs(glyphs, size, compile=False).numpy()
        row["mean_abs_diff_vs_cairosvg"] = round(float(np.abs(img - render(paths, size)).mean()), 5)
    return result


# ------------------------------------------------------------------ live preview


def bench_style(checkpoint: str, style_map: str, updates: int = 30, word: str = "Hamburgefonstiv",
                threads: int = 1, font: int = 0) -> dict:
    """Milliseconds per style-slider update, the app's preview path on the server: move the
    code (``Studio.styler``: stopped at the library's range and where the letters break), synthesize the word's letters at 256² and trace them
    (``quick_glyphs``), set the word and draw the sheet. The weight slider sweeps back and forth."""
    torch.set_num_threads(threads)
    studio = Studio(checkpoint, style_map)
    if studio.style_map is None or studio.styles is None:
        raise FileNotFoundError(f"needs the style map and the style directions ({studio.styles_problem})")
    z0, chars = studio.style_map.latents[font].astype(np.float32), "".join(dict.fromkeys(word))

    def update(s):
        t0 = time.perf_counter()
        z = studio.styler.styled(z0, {"weight": s}).z
        images, outlines = quick_glyphs(studio, z, chars)
        advances = studio.advances(z, outlines, None)
        typeset(outlines, advances, word, em=56)
        preview_sheet(images, outlines, chars)
        return time.perf_counter() - t0

    for s in (0.0, 1.0):  # warm-up
        update(s)
    ms = np.asarray([update(2.0 * abs(((i / 10.0) % 2.0) - 1.0) - 1.0) for i in range(updates)]) * 1e3
    return {"word": word, "letters": len(chars), "updates": updates, "threads": threads,
            "ms_per_update": {"median": round(float(np.median(ms)), 1), "p90": round(float(np.percentile(ms, 90)), 1),
                              "max": round(float(ms.max()), 1)}}


def bench_interpolate(checkpoint: str, style_map: str, updates: int = 40, chars: str = CHARS,
                      threads: int = 1, a: int = 0, b: int = -1) -> dict:
    """Milliseconds per interpolation-slider update, the app's cheap path end to end on the
    server: mix the two codes, ``Studio.preview`` (synthesized images + greedy vector
    glyphs), draw ``preview_sheet``. ``threads`` is the torch thread count the app runs
    with (one core of two per queue). Fonts ``a``/``b`` index the style map."""
    torch.set_num_threads(threads)
    studio = Studio(checkpoint, style_map)
    if studio.style_map is None:
        raise FileNotFoundError(f"no style map at {style_map}")
    za, zb = studio.style_map.latents[a], studio.style_map.latents[b]

    def update(t):
        t0 = time.perf_counter()
        z = interpolate(za, zb, t)
        images, outlines = studio.preview(z, chars)
        t1 = time.perf_counter()
        preview_sheet(images, outlines, chars)
        t2 = time.perf_counter()
        return t2 - t0, t1 - t0

    for t in (0.0, 0.5):  # warm-up: allocators, lazy imports
        update(t)
    # a drag: λ sweeps back and forth in small steps, as slider events arrive
    ts = [abs(((i / 20.0) % 2.0) - 1.0) for i in range(updates)]
    total, model = zip(*(update(t) for t in ts))
    ms = np.asarray(total) * 1e3
    return {"chars": len(chars), "updates": updates, "threads": threads,
            "ms_per_update": {"median": round(float(np.median(ms)), 1), "p90": round(float(np.percentile(ms, 90)), 1),
                              "max": round(float(ms.max()), 1)},
            "ms_model_median": round(float(np.median(model) * 1e3), 1),
            "ms_drawing_median": round(float(np.median(ms - np.asarray(model) * 1e3)), 1),
            "target_ms": INTERPOLATE_TARGET_MS}


# ----------------------------------------------------------------------- reports


def train_lines(r: dict) -> list:
    """``bench_train``'s result as ``python -m model.bench train`` prints it (before its JSON)."""
    lines = [f"{name:>22}: {r[name]['target_glyphs_per_second']:8.1f} target glyphs/s "
             f"({r[name]['seconds_per_step']} s/step, {r['targets_per_step']} targets/step)"
             for name in ("default", "one-target-per-font")]
    return lines + [f"{'speedup':>22}: {r['speedup']}x   ({r['threads']} threads)"]


def percep_line(r: dict) -> str:
    return f"main step without perceptual: {r['without']} s, with: {r['with']} s ({r['cost_ratio']}x)"


def generate_line(sources: str, r: dict) -> str:
    return f"{sources:>20}: " + "  ".join(f"{k} {v:.2f} s" for k, v in r.items())
