"""The paper's evaluation, measured here (Tables 1 and 3, §4.9, the compactness figure).

    python -m model.evaluate --data DIR [--split test] [--n 100] [--out docs/eval.md]
        [--checkpoint assets/deepvecfont.pt] [--style-map assets/style_map.npz] [--samples 20]

For n fonts of the split (spread evenly over it), with A B a b as references, on the 48
other glyphs at 256² (cairosvg, ink = 1): mean L1 and IoU (ink > 0.5) against the ground
truth for
- raw: the best-scoring sampled candidate, unrefined (w/o R);
- refined: after differentiable refinement (w/ R);
- RFS: the most similar training font (nearest latent code) refined against the
  synthesized image (§4.9);
- retrieval: the training font whose A B a b look most like the references, as it is;
- trace: the synthesized 256² image traced by vtracer;
- image: the synthesized (super-resolved) image itself, for reference;
plus mean command counts of each against the ground truth, and the validation losses
(image L1, MDN, command CE) for N_r = 1, 2, 4, 8 references (Table 3).
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import sys
import time

import numpy as np
import torch

from .glyph import CHARS, GlyphTensor, command_count, decode, path_data, render

REF_SETS = {1: "A", 2: "Aa", 4: "ABab", 8: "ABCDabcd"}


def iou(a, b):
    a, b = a > 0.5, b > 0.5
    union = (a | b).sum((-1, -2))
    return np.where(union > 0, (a & b).sum((-1, -2)) / np.maximum(union, 1), 1.0)


def font_outlines(split, row):
    shard, j = split.locate(row)
    types, args, pos = shard["types"][j], shard["args"][j], shard["pos"][j]
    return {c: decode(GlyphTensor(np.asarray(types[i]), np.asarray(args[i]), np.asarray(pos[i])))
            for i, c in enumerate(CHARS)}


def evaluate(data: str, split_name: str, n: int, checkpoint: str, style_map: str, samples: int = 20,
             progress: bool = True) -> dict:
    from tqdm import tqdm

    from .data import load_split
    from .generate import References, Studio
    from .refine import refine_batch
    from .trace import trace

    studio = Studio(checkpoint, style_map)
    split = load_split(data, split_name)
    train = load_split(data, "train")
    rows = np.unique(np.linspace(0, len(split) - 1, min(n, len(split))).astype(int))
    ref_chars = list("ABab")
    others = [c for c in CHARS if c not in ref_chars]
    oi = [CHARS.index(c) for c in others]
    ri = [CHARS.index(c) for c in ref_chars]
    train_refs = np.stack([np.asarray(train.get("images", r))[ri] for r in range(len(train))]).astype(np.float32) / 255
    methods = ("raw", "refined", "rfs", "retrieval", "trace", "image")
    l1 = {m: [] for m in methods}
    ious = {m: [] for m in methods}
    cmds = {m: [] for m in ("gt", "raw", "refined", "rfs", "retrieval", "trace")}
    seconds = []
    for row in tqdm(rows, desc="evaluating", disable=not progress, file=sys.stderr):
        gt = font_outlines(split, int(row))
        gt_img = render([path_data(gt[c]) for c in others], 256)
        refs = References(ref_chars, {c: gt[c] for c in ref_chars},
                          {c: float(split.get("advance", int(row))[CHARS.index(c)]) for c in ref_chars})
        t = time.perf_counter()
        z = studio.encode(refs)
        res = studio.generate(z, refs, samples=samples, refine=True)
        seconds.append(time.perf_counter() - t)
        # RFS: the nearest training font's glyphs, refined onto the synthesized image
        near = int(studio.style_map.nearest(z, 1)[0][0]) if studio.style_map is not None else 0
        near_row = studio.style_map.meta[near]["row"] if studio.style_map is not None else 0
        near_out = font_outlines(train, near_row)
        rfs, _, _ = refine_batch([near_out[c] for c in others], torch.from_numpy(res.images256[oi]))
        # retrieval by the references' pixels
        ref_img = np.asarray(split.get("images", int(row)))[ri].astype(np.float32) / 255
        best = int(np.argmin(np.abs(train_refs - ref_img[None]).mean((1, 2, 3))))
        retr = font_outlines(train, best)
        traced = [trace(res.images256[i]) for i in oi]
        outs = {
            "raw": [res.raw.get(c) or [] for c in others],
            "refined": [res.final.get(c) or [] for c in others],
            "rfs": rfs,
            "retrieval": [retr[c] for c in others],
            "trace": traced,
        }
        for m, glyphs in outs.items():
            img = render([path_data(g) for g in glyphs], 256)
            l1[m].append(np.abs(img - gt_img).mean((1, 2)))
            ious[m].append(iou(img, gt_img))
            cmds[m].append([command_count(g) for g in glyphs])
        synth = res.images256[oi]
        l1["image"].append(np.abs(synth - gt_img).mean((1, 2)))
        ious["image"].append(iou(synth, gt_img))
        cmds["gt"].append([command_count(gt[c]) for c in others])
    table = {m: {"l1": float(np.mean(np.concatenate(l1[m]))), "iou": float(np.mean(np.concatenate(ious[m])))}
             for m in methods}
    for m in cmds:
        if m in table:
            table[m]["commands"] = float(np.mean(np.concatenate(cmds[m])))
    nr = validation_by_refs(studio, split, rows)
    return {"fonts": int(len(rows)), "table": table, "gt_commands": float(np.mean(np.concatenate(cmds["gt"]))),
            "by_refs": nr, "seconds_per_font": float(np.mean(seconds)), "samples": samples}


@torch.no_grad()
def validation_by_refs(studio, split, rows) -> dict:
    """Table 3: validation losses with 1, 2, 4 and 8 references (z = μ)."""
    from .train import Batcher

    cfg = studio.model.cfg
    batcher = Batcher(split, cfg, seed=0)
    out = {}
    for k, refs in REF_SETS.items():
        ri = [CHARS.index(c) for c in refs]
        targets = [i for i in range(len(CHARS)) if CHARS[i] not in "ABCDabcd"][::5]
        sums, nb = {}, 0
        for s in range(0, len(rows), 16):
            b = batcher.batch(rows=rows[s:s + 16], refs=ri, target_chars=targets)
            losses = studio.model(b, None, None, sample_z=False)
            for key in ("l1", "mdn", "ce"):
                sums[key] = sums.get(key, 0.0) + float(losses[key])
            nb += 1
        out[k] = {key: v / nb for key, v in sums.items()}
    return out


def to_markdown(r: dict, checkpoint: str, data: str, split: str) -> str:
    t = r["table"]
    names = {"raw": "raw (w/o R)", "refined": "refined (w/ R)", "rfs": "RFS (nearest font refined)",
             "retrieval": "retrieval (most similar font)", "trace": "trace (vtracer on synthesized image)",
             "image": "synthesized image (SR 256²)"}
    lines = [
        "# Evaluation", "",
        f"- date: {datetime.date.today().isoformat()}",
        f"- checkpoint: `{checkpoint}`",
        f"- data: `{data}`, split `{split}`, {r['fonts']} fonts, references A B a b, the 48 other glyphs, 256²",
        f"- machine: {platform.machine()}, {os.cpu_count()} cores, torch {torch.__version__}; "
        f"{r['seconds_per_font']:.1f} s per font (generation with refinement, N_s = {r['samples']})",
        f"- command: `python -m model.evaluate --data {data} --split {split} --n {r['fonts']}`", "",
        "| method | L1 ↓ | IoU ↑ | commands per glyph |", "|---|---|---|---|",
    ]
    for m in ("raw", "refined", "rfs", "retrieval", "trace", "image"):
        c = f"{t[m]['commands']:.1f}" if "commands" in t[m] else "–"
        lines.append(f"| {names[m]} | {t[m]['l1']:.4f} | {t[m]['iou']:.3f} | {c} |")
    lines.append(f"| ground truth | 0 | 1 | {r['gt_commands']:.1f} |")
    lines += ["", "Validation losses by number of references (Table 3), z = μ:", "",
              "| N_r | references | image L1 | MDN | command CE |", "|---|---|---|---|---|"]
    for k, v in r["by_refs"].items():
        lines.append(f"| {k} | {REF_SETS[int(k)]} | {v['l1']:.4f} | {v['mdn']:.4f} | {v['ce']:.4f} |")
    return "\n".join(lines) + "\n"


def main(argv=None):
    from .generate import DEFAULT_CHECKPOINT, DEFAULT_STYLE_MAP

    p = argparse.ArgumentParser(prog="python -m model.evaluate")
    p.add_argument("--data", required=True)
    p.add_argument("--split", default="test")
    p.add_argument("--n", type=int, default=100)
    p.add_argument("--out", default="docs/eval.md")
    p.add_argument("--checkpoint", default=DEFAULT_CHECKPOINT)
    p.add_argument("--style-map", default=DEFAULT_STYLE_MAP)
    p.add_argument("--samples", type=int, default=20)
    a = p.parse_args(argv)
    torch.set_num_threads(os.cpu_count() or 1)
    r = evaluate(a.data, a.split, a.n, a.checkpoint, a.style_map, a.samples)
    md = to_markdown(r, os.path.relpath(a.checkpoint), a.data, a.split)
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    with open(a.out, "w") as f:
        f.write(md)
    with open(os.path.splitext(a.out)[0] + ".json", "w") as f:
        json.dump(r, f, indent=1)
    print(md)
    return 0


if __name__ == "__main__":
    sys.exit(main())
