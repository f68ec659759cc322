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
"""
from __future__ import annotations

import os
import sys
import tempfile
import time

import numpy as np
from fontTools.ttLib import TTFont
from tqdm import tqdm

from model.outline import fontinfo
from model.outline.charset import LETTERS
from model.outline.fonts import open_font
from model.outline.glyph import command_count, render_outlines
from model.report.evaluate import iou
from model.synthesis import retrieval
from model.synthesis.pipeline import design, make_font

REFS = "ABab"
OTHERS = [c for c in LETTERS if c not in REFS]


def lookup(studio, refs, batch: int = 256) -> tuple[int, float]:
    """The training font (style-map index) whose reference letters are closest to ``refs``
    over the whole training split (64² L1), and that distance."""
    images = retrieval.reference_images(refs)
    every = np.arange(len(studio.style_map))
    d = np.concatenate([retrieval.reference_distances(studio.nearest, studio.style_map, every[s:s + batch],
                                                      list(refs.chars), images)
                        for s in range(0, len(every), batch)])
    return int(np.argmin(d)), float(d.min())


def evaluate_font(studio, path: str, samples: int = 20) -> dict:
    """One font file's row of the report (the module's text)."""
    face = open_font(path)[0]
    extras = [c for c in studio.chars if c not in LETTERS and face.has(c)]
    truth = render_outlines([face.outline(c) for c in OTHERS], 256)
    t0 = time.perf_counter()
    d = design(studio, "few-shot", font=path, chars=REFS)
    res = make_font(studio, d, samples=samples)
    seconds = time.perf_counter() - t0
    found, dist = lookup(studio, d.refs)
    retrieved = int(res.retrieval.order[0])
    slots = [studio.chars.index(c) for c in OTHERS]
    imgs = {"pool": render_outlines([res.final[c] for c in OTHERS], 256),
            "lookup": render_outlines(retrieval.font_glyphs(studio.nearest, studio.style_map, found, OTHERS), 256),
            "retrieved": render_outlines(retrieval.font_glyphs(studio.nearest, studio.style_map, retrieved, OTHERS),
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
                                 max(1, sum(command_count(face.outline(c)) for c in OTHERS)))
    if extras:
        ex_truth = render_outlines([face.outline(c) for c in extras], 256)
        row["extras"] = len(extras)
        row["extras_written"] = sum(bool(res.final.get(c)) for c in extras)
        row["l1_extras"] = float(np.abs(render_outlines([res.final.get(c) or [] for c in extras], 256)
                                        - ex_truth).mean())
    row["source_monospace"] = bool(face.info().fixed_pitch)
    with tempfile.TemporaryDirectory(prefix="dvf-unseen-") as tmp:
        studio.write(res, os.path.join(tmp, "font"), "Unseen Eval")
        otf = TTFont(os.path.join(tmp, "font", "font.otf"))
        row["generated_monospace"] = bool(otf["post"].isFixedPitch) and fontinfo.from_ttfont(otf).fixed_pitch
    return row


def evaluate_fonts(studio, paths: list, samples: int = 20, progress: bool = True) -> dict:
    rows = [evaluate_font(studio, p, samples) for p in tqdm(paths, desc="unseen fonts", disable=not progress,
                                                             file=sys.stderr)]
    keys = [k for k in rows[0] if k.startswith(("l1_", "iou_"))] + ["command_ratio"]
    mean = {k: float(np.mean([r[k] for r in rows if k in r])) for k in keys}
    ex = [r for r in rows if "l1_extras" in r]
    if ex:
        mean["l1_extras"] = float(np.mean([r["l1_extras"] for r in ex]))
    return {"fonts": rows, "mean": mean}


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
    lines += ["", f"Pool L1 / lookup L1: **{m['l1_pool'] / m['l1_lookup']:.3f}** (target ≤ 0.85)."]
    return "\n".join(lines) + "\n"
