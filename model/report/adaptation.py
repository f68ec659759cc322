"""Does the design reach the letters not given? Test-time adaptation of the image decoder
measured on the test split (issue 28, item 2).

For each test font, its A B a b are the references: the code is fitted to them as the CLI fits
it (``Studio.fitted``), then the image decoder is adapted to them (``fitting.adapted_decoder``)
under each configuration (part, steps, lr, reg). On the 48 other letters at 64², against the
font's own:

- ``l1``: mean L1 of the synthesized images (the decoder as trained: ``steps`` 0) — does the
  adaptation carry the references' design to the other letters, or over-fit the four given
  (``ref_l1``: the references' own L1 after adaptation, which always falls);
- ``rank``: the visual font search of ``model.report.identity`` run on the synthesized images
  themselves — the true font's rank among the training library by the same 48 letters: what the
  candidates are judged against, whether it already looks like the target or like a neighbour;
- ``ink``: the weight drift of the images (mean |log ink ratio| per letter).
"""
from __future__ import annotations

import time

import numpy as np
import torch

from model.outline.glyph import CHARS, path_data, render
from model.report import identity as I
from model.report.evaluate import REF_CHARS, font_outlines
from model.synthesis import fitting
from model.synthesis.references import References

OTHERS = list(I.LETTERS)  # the 48 letters not given


def _as_uint8(images: np.ndarray) -> np.ndarray:
    return np.clip(np.rint(images * 255), 0, 255).astype(np.uint8)


def probe_font(studio, split, row: int, configs: list, library=None) -> list:
    """One test font under each configuration → a row per configuration (the module text)."""
    gt = font_outlines(split, row)
    refs = References(REF_CHARS, {c: gt[c] for c in REF_CHARS},
                      {c: float(split.get("advance", row)[CHARS.index(c)]) for c in REF_CHARS})
    z, _, _ = studio.fitted(refs)
    truth = render([path_data(gt[c]) for c in OTHERS], 64)
    truth8 = _as_uint8(truth)
    slots = torch.tensor([studio.chars.index(c) for c in OTHERS])
    ref_slots = [studio.chars.index(c) for c in REF_CHARS]
    ref_images = render([path_data(gt[c]) for c in REF_CHARS], studio.cfg.image_size)
    out = []
    for part, steps, lr, reg in configs:
        t0 = time.perf_counter()
        dec, _, ref_l1 = fitting.adapted_decoder(studio.model, z, ref_images, ref_slots, steps, lr, reg, part)
        with torch.no_grad():
            img = dec(studio.model.condition(torch.from_numpy(np.asarray(z, np.float32))[None].expand(len(slots), -1),
                                             slots)).numpy()
        row_out = {"font": split.fonts[row].get("full_name", str(row)), "part": part, "steps": steps, "lr": lr,
                   "reg": reg, "l1": float(np.abs(img - truth).mean()), "ref_l1": ref_l1,
                   "ink": I.weight_drift(_as_uint8(img), truth8), "seconds": time.perf_counter() - t0}
        if library is not None:
            d = library.distances(_as_uint8(img))
            row_out["rank"] = I.rank_of_truth(d, I.mean_l1(_as_uint8(img), truth8))
        out.append(row_out)
    return out


def summarize(rows: list) -> list:
    """Per configuration: means of l1, ref_l1, ink, the median rank and the share ranked first."""
    keys = sorted({(r["part"], r["steps"], r["lr"], r["reg"]) for r in rows}, key=lambda k: (k[1] > 0, k))
    out = []
    for k in keys:
        mine = [r for r in rows if (r["part"], r["steps"], r["lr"], r["reg"]) == k]
        entry = {"part": k[0], "steps": k[1], "lr": k[2], "reg": k[3], "fonts": len(mine),
                 "l1": float(np.mean([r["l1"] for r in mine])), "ref_l1": float(np.mean([r["ref_l1"] for r in mine])),
                 "ink": float(np.mean([r["ink"] for r in mine])), "seconds": float(np.mean([r["seconds"] for r in mine]))}
        if all("rank" in r for r in mine):
            entry["median_rank"] = float(np.median([r["rank"] for r in mine]))
            entry["first"] = int(sum(r["rank"] == 1 for r in mine))
        out.append(entry)
    return out


def markdown(summary: list) -> list:
    out = ["| adapted | steps | lr | reg | other letters' L1 (64²) | references' L1 | weight drift | "
           "true font's median rank (ranked first) | s |", "|---|---|---|---|---|---|---|---|---|"]
    for e in summary:
        rank = f"{e['median_rank']:g} ({e['first']} of {e['fonts']})" if "median_rank" in e else "—"
        out.append(f"| {e['part'] if e['steps'] else 'as trained'} | {e['steps']} | {e['lr']:g} | {e['reg']:g} | "
                   f"{e['l1']:.4f} | {e['ref_l1']:.4f} | {e['ink']:.3f} | {rank} | {e['seconds']:.2f} |")
    return out
