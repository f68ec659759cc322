"""Fonts of families the corpus never held, given as files: the product against looking up
the most similar existing font (issue "closer to the target style than the most similar
existing font", its targets on "fonts of families never trained on").

    python -m model.evaluate --fonts FILE [FILE ...] [--out docs/unseen.md]

For each font, A B a b (from the file, placed on the canvas as the CLI places them) go
through the whole pipeline (``model.synthesis.pipeline``, refinement on); its other glyphs
are scored at 256² against the file's own: the 48 other letters (L1, IoU at ink > 0.5, the
command count over the file's own) and the digits and punctuation the font has (L1). The
baselines, each as it is:
- ``lookup``: the training font whose A B a b are closest to the references (64² L1 over the
  whole training split, from the nearest-font asset) — what a person would find by looking;
- ``retrieved``: the font the product's retrieval ranks first (``model.synthesis.retrieval``);
- ``synthesized``: DeepVecFont's own 256² images, and ``target``: the images the candidates
  were judged against.
Monospace: whether the source is monospace (``model.outline.fontinfo``: every letter one
advance), and whether the generated font.otf says so (post.isFixedPitch) and is.
Outlines as a type designer sees them (``model.report.outline_quality``), pool beside lookup:
the turning error and the letters whose parts or holes differ from the file's own; on the
written font.otf FontForge's validate flags and tesseract's error rate beside the source file's.
Identity (``model.report.identity``, issue 28): the pool, each source alone (its best refined to
the end), the lookup and the retrieved font ranked among the training fonts and the file's own
letters: whether the file's font ranks first, the nearest training font, weight drift, trait errors.
"""
from __future__ import annotations

import os
import sys
import tempfile
import time

from dataclasses import replace

import numpy as np
from fontTools.ttLib import TTFont
from tqdm import tqdm

from model.outline import fontinfo
from model.outline.charset import LETTERS
from model.outline.fonts import open_font
from model.outline.glyph import command_count, render_outlines
from model.report import identity as I
from model.report import outline_quality as Q
from model.report.evaluate import best_of, each_source_refined, identity_report, iou
from model.synthesis.settings import DEFAULTS, Settings
from model.synthesis import retrieval

REFS = "ABab"
OTHERS = [c for c in LETTERS if c not in REFS]


def lookup(studio, refs, batch: int = 256) -> tuple[int, float]:
    """The training font (style-map index) whose reference letters are closest to ``refs``
    over the whole training split (64² L1), and that distance."""
    images = retrieval.reference_images(refs)
    every = np.arange(len(studio.style_map))
    d = np.concatenate([retrieval.reference_distances(studio.library, every[s:s + batch],
                                                      list(refs.chars), images)
                        for s in range(0, len(every), batch)])
    return int(np.argmin(d)), float(d.min())


IDENTITY = ("model", "nearest", "trace", "pool", "lookup", "retrieved")  # the outputs whose identity is measured


def evaluate_font(studio, path: str, samples: int = 20, settings: Settings | None = None,
                  library=None) -> dict:
    """One font file's row of the report (the module's text); ``settings``: what the font is made
    with (``samples`` put over it); ``library``: the training fonts' renderings
    (``model.report.identity.LibraryImages``) the outputs are ranked among, or None."""
    face = open_font(path)[0]
    extras = [c for c in studio.chars if c not in LETTERS and face.has(c)]
    truth_outlines = [face.outline(c) for c in OTHERS]
    truth = render_outlines(truth_outlines, 256)
    t0 = time.perf_counter()
    d = studio.design("few-shot", font=path, chars=REFS)
    res = studio.make_font(d, replace(settings or DEFAULTS, samples=samples))
    seconds = time.perf_counter() - t0
    found, dist = lookup(studio, d.refs)
    retrieved = int(res.retrieval.order[0])
    slots = [studio.chars.index(c) for c in OTHERS]
    imgs = {"pool": render_outlines([res.final[c] for c in OTHERS], 256),
            "lookup": render_outlines(studio.library.glyphs(found, OTHERS), 256),
            "retrieved": render_outlines(studio.library.glyphs(retrieved, OTHERS),
                                         256),
            "synthesized": res.synthesized[1][slots] if res.synthesized else res.images256[slots],
            "target": res.images256[slots]}
    row = {"font": face.metadata.get("full_name") or os.path.basename(path), "seconds": round(seconds, 1),
           "lookup_font": studio.style_map.meta[found]["full_name"], "lookup_distance": round(dist, 5),
           "retrieved_font": studio.style_map.meta[retrieved]["full_name"]}
    for m, im in imgs.items():
        row[f"l1_{m}"] = float(np.abs(im - truth).mean())
        row[f"iou_{m}"] = float(iou(im, truth).mean())
    row["command_ratio"] = float(sum(command_count(res.final[c]) for c in OTHERS) /
                                 max(1, sum(command_count(o) for o in truth_outlines)))
    if extras:
        ex_truth = render_outlines([face.outline(c) for c in extras], 256)
        row["extras"] = len(extras)
        row["extras_written"] = sum(bool(res.final.get(c)) for c in extras)
        row["l1_extras"] = float(np.abs(render_outlines([res.final.get(c) or [] for c in extras], 256)
                                        - ex_truth).mean())
    row["source_monospace"] = bool(face.info().fixed_pitch)
    looked_up = studio.library.glyphs(found, OTHERS)
    for m, glyphs in (("pool", [res.final[c] for c in OTHERS]), ("lookup", looked_up)):
        row[f"turning_{m}"] = Q.turning_error(glyphs, truth_outlines)
        row[f"topology_{m}"] = Q.topology_mismatches(imgs[m], truth)
    with tempfile.TemporaryDirectory(prefix="dvf-unseen-") as tmp:
        studio.write(res, os.path.join(tmp, "font"), "Unseen Eval")
        font = os.path.join(tmp, "font", "font.otf")
        otf = TTFont(font)
        row["generated_monospace"] = bool(otf["post"].isFixedPitch) and fontinfo.from_ttfont(otf).fixed_pitch
        row["fontforge"] = Q.fontforge_counts(font)
        try:
            row["cer"], row["cer_source"] = Q.cer_pair(font, path)
        except OSError:  # a source Pillow's FreeType cannot open
            row["cer"], row["cer_source"] = Q.cer_pair(font, font)[0], float("nan")
    if library is not None:  # after the font is written: each source's best refined to the end
        each_source_refined(res, res.sources)
        outs = {s: [best_of(res, c, s) for c in OTHERS] for s in res.sources}
        outs.update({"pool": [res.final[c] for c in OTHERS], "lookup": looked_up,
                     "retrieved": studio.library.glyphs(retrieved, OTHERS)})
        truth = I.Truth.of(dict(zip(OTHERS, truth_outlines)), library.chars, library.size)
        row["identity"] = {m: I.identify(library, dict(zip(OTHERS, outs[m])), truth) for m in IDENTITY if m in outs}
    return row


def evaluate_fonts(studio, paths: list, samples: int = 20, progress: bool = True, settings: Settings | None = None,
                   identity_cache: str | None = None, identity: bool = True) -> dict:
    """Every font's row (``evaluate_font``) and their means; ``identity``: the identity tables, the
    training fonts' renderings cached at ``identity_cache`` (``model.report.identity.LibraryImages.cached``)."""
    lib = I.LibraryImages.cached(studio.library, identity_cache, quiet=not progress) \
        if identity and studio.nearest is not None else None
    rows = [evaluate_font(studio, p, samples, settings, lib)
            for p in tqdm(paths, desc="unseen fonts", disable=not progress, file=sys.stderr)]
    keys = [k for k in rows[0] if k.startswith(("l1_", "iou_", "turning_", "topology_", "cer"))] + ["command_ratio"]
    mean = {k: float(np.nanmean([r[k] for r in rows if k in r])) for k in keys}
    ff = [r["fontforge"] for r in rows if r.get("fontforge")]
    if ff:
        glyphs = max(1, sum(f["glyphs"] for f in ff))
        mean["fontforge"] = {k: sum(f[k] for f in ff) / glyphs for k in ff[0] if k != "glyphs"}
    ex = [r for r in rows if "l1_extras" in r]
    if ex:
        mean["l1_extras"] = float(np.mean([r["l1_extras"] for r in ex]))
    out = {"fonts": rows, "mean": mean}
    if lib is not None:
        out["identity"] = identity_report(lib, {m: [r["identity"][m] for r in rows] for m in IDENTITY
                                                if all(m in r["identity"] for r in rows)})
    return out


def markdown(rep: dict, command: str) -> str:
    m = rep["mean"]
    lines = ["# Fonts of families never trained on", "", f"`{command}`", "",
             "A B a b given (from the font file); the 48 other letters at 256² against the file's own. "
             "lookup: the training font whose A B a b are closest (whole training split), as it is; retrieved: "
             "the product's first retrieved font, as it is; target: the images the pool was judged against.", "",
             "| font | pool L1 | lookup L1 | retrieved L1 | synthesized L1 | target L1 | pool IoU | lookup IoU | "
             "commands / source's | digits & marks L1 | monospace (source → font) | lookup font | s |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rep["fonts"]:
        ex = f"{r['l1_extras']:.4f} ({r['extras_written']}/{r['extras']})" if "l1_extras" in r else "–"
        lines.append(f"| {r['font']} | {r['l1_pool']:.4f} | {r['l1_lookup']:.4f} | {r['l1_retrieved']:.4f} | "
                     f"{r['l1_synthesized']:.4f} | {r['l1_target']:.4f} | {r['iou_pool']:.3f} | {r['iou_lookup']:.3f} | "
                     f"{r['command_ratio']:.2f} | {ex} | {r['source_monospace']} → {r['generated_monospace']} | "
                     f"{r['lookup_font']} ({r['lookup_distance']:.4f}) | {r['seconds']} |")
    lines.append(f"| **mean** | **{m['l1_pool']:.4f}** | {m['l1_lookup']:.4f} | {m['l1_retrieved']:.4f} | "
                 f"{m['l1_synthesized']:.4f} | {m['l1_target']:.4f} | {m['iou_pool']:.3f} | {m['iou_lookup']:.3f} | "
                 f"{m['command_ratio']:.2f} | {m.get('l1_extras', float('nan')):.4f} | | | |")
    lines += ["", f"Pool L1 / lookup L1: **{m['l1_pool'] / m['l1_lookup']:.3f}** (target ≤ 0.85).", ""]
    lines += _quality_lines(rep)
    lines += _identity_lines(rep)
    return "\n".join(lines) + "\n"


IDENTITY_NAMES = {"model": "model samples refined", "nearest": "nearest fonts refined", "trace": "traced image refined",
                  "pool": "**pool**", "lookup": "lookup (most similar font by A B a b, as it is)",
                  "retrieved": "the product's first retrieved font, as it is"}


def _identity_lines(rep: dict) -> list:
    """The identity tables, then per font the pool's rank and nearest training font."""
    ident = rep.get("identity")
    if not ident:
        return []
    lines = I.markdown(ident["table"], IDENTITY_NAMES, ident["library_fonts"])
    lines += ["", "| font | pool: rank of the truth | pool: nearest training font (L1) | pool: L1 to the truth | "
              "lookup: rank of the truth |", "|---|---|---|---|---|"]
    for r in rep["fonts"]:
        p, k = r["identity"]["pool"], r["identity"]["lookup"]
        lines.append(f"| {r['font']} | {p['rank']} | {p['nearest_font']} ({p['distance_nearest']:.4f}) | "
                     f"{p['distance_truth']:.4f} | {k['rank']} |")
    lines += ["", f"(the library's renderings: {ident['library_seconds']:.1f} s "
              f"{'rendering' if ident['library_built'] else 'loading the cache'}; ranking "
              f"{ident['rank_seconds']:.2f} s per output)"]
    return lines


def _ff(counts: dict | None) -> str:
    if not counts:
        return "–"
    return " / ".join(str(counts.get(k, 0)) for k in ("self_intersecting", "wrong_direction", "missing_extrema"))


def _quality_lines(rep: dict) -> list:
    """The outline-quality table of the report (rows without those numbers: none)."""
    rows = [r for r in rep["fonts"] if "turning_pool" in r]
    if not rows:
        return []
    m = rep["mean"]
    lines = ["Outlines as a type designer sees them: turning error (mean |log ratio| of the ink's total turning "
             "per letter, `model.outline.turning`), letters whose parts or holes differ from the file's own (256²), "
             "FontForge's validate on font.otf (glyphs self-intersecting / wrong direction / missing extrema, of "
             "the glyphs it holds) and tesseract's character error rate on the pangrams (the source file's beside it).",
             "", "| font | turning pool | turning lookup | topology pool | topology lookup | FontForge | CER (source) |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        glyphs = (r.get("fontforge") or {}).get("glyphs", "–")
        lines.append(f"| {r['font']} | {r['turning_pool']:.3f} | {r['turning_lookup']:.3f} | {r['topology_pool']} | "
                     f"{r['topology_lookup']} | {_ff(r.get('fontforge'))} of {glyphs} | "
                     f"{100 * r['cer']:.1f} % ({100 * r['cer_source']:.1f} %) |")
    ff = m.get("fontforge")
    ffs = " / ".join(f"{100 * ff.get(k, 0):.1f} %" for k in ("self_intersecting", "wrong_direction", "missing_extrema")) \
        if ff else "–"
    lines.append(f"| **mean** | **{m['turning_pool']:.3f}** | {m['turning_lookup']:.3f} | **{m['topology_pool']:.2f}** | "
                 f"{m['topology_lookup']:.2f} | {ffs} | {100 * m['cer']:.1f} % ({100 * m['cer_source']:.1f} %) |")
    return lines
