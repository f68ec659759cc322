"""Random fonts as a user gets them, judged by an outside reader: for each seed, the checked
draw (``model.synthesis.draws``) made into a whole refined font (``font.otf``), pangram lines
set in it and read back by tesseract (``model.report.ocr``); and interpolations between two
readable fonts at t = 0.25, 0.5, 0.75.

``random_font_report(studio, seeds, temperature, bank)`` → per seed: the character error
rate, the draws the check took, the latent distance to the nearest training font and its
name, the seconds; with ``library`` (``model.report.identity.LibraryImages``) also the written
outlines' distance to the nearest training font (mean L1 of the 48 non-reference letters at
64², issue 28: a random draw is a new design when no training font is within ``TWIN`` of it);
and the summary (mean CER, the share of fonts at ≤ 5 %, the worst, the closest font).
"""
from __future__ import annotations

import os
import tempfile
import time

import numpy as np

from model.report import identity as I, ocr
from model.synthesis.latent import interpolate

GOOD_CER = 0.05
TWIN = I.TWIN  # closer than this to a training font (48 letters at 64²), an output is that font (issue 28)


def _font_cer(studio, z, samples: int, refine: bool, name: str, keep: list | None = None) -> tuple[float, float]:
    t0 = time.perf_counter()
    res = studio.generate(z, None, samples=samples, refine=refine)
    if keep is not None:
        keep.append(res)
    with tempfile.TemporaryDirectory(prefix="dvf-ocr-") as tmp:
        out = os.path.join(tmp, "font")
        studio.write(res, out, name)
        return ocr.font_cer(os.path.join(out, "font.otf")), time.perf_counter() - t0


def outline_novelty(library, res) -> dict:
    """How far a result's written letters are from the closest training font (``library``:
    ``identity.LibraryImages``) → its name and the mean L1 at 64²."""
    images = I.letter_images({c: res.final.get(c) or [] for c in library.chars}, library.chars, library.size)
    d = library.distances(images)
    k = int(np.argmin(d))
    return {"outline_nearest_font": library.names[k], "outline_distance": round(float(d[k]), 4)}


def summarise(rows: list) -> dict:
    cers = np.array([r["cer"] for r in rows])
    out = {"fonts": len(rows), "mean_cer": round(float(cers.mean()), 4),
           "share_at_most_5pct": round(float((cers <= GOOD_CER).mean()), 3),
           "worst_cer": round(float(cers.max()), 4)}
    near = [r["outline_distance"] for r in rows if "outline_distance" in r]
    if near:
        out.update({"closest_outline_distance": min(near), "within_twin": int(sum(d < TWIN for d in near))})
    return out


def random_font_report(studio, seeds, temperature: float, bank, samples: int = 20, refine: bool = True,
                       library=None) -> dict:
    rows = []
    for seed in seeds:
        z, draw = studio.random_code(seed, temperature, bank=bank)
        made = []
        cer, secs = _font_cer(studio, z, samples, refine, f"DVF Random {seed}", made)
        idx, dist = studio.style_map.nearest(z, 1) if studio.style_map is not None else ([None], [None])
        rows.append({"seed": seed, "cer": round(cer, 4), "draws": draw["draws"], "passed": draw["passed"],
                     "nearest_font": studio.style_map.names()[idx[0]] if idx[0] is not None else None,
                     "nearest_distance": None if dist[0] is None else round(float(dist[0]), 3),
                     "seconds": round(secs, 1)})
        if library is not None:
            rows[-1].update(outline_novelty(library, made[0]))
    return {"temperature": temperature, "rows": rows, **summarise(rows)}


def interpolation_report(studio, pairs, ts=(0.25, 0.5, 0.75), samples: int = 20, refine: bool = True) -> dict:
    """For pairs of style-map font names: tesseract's CER of the fonts at each t."""
    rows = []
    for a, b in pairs:
        za, zb = studio.latent_of(a), studio.latent_of(b)
        for t in ts:
            cer, _ = _font_cer(studio, interpolate(za, zb, t), samples, refine, f"DVF {t}")
            rows.append({"a": a, "b": b, "t": t, "cer": round(cer, 4)})
    return {"rows": rows, **summarise(rows)}


def markdown(rep: dict, interp: dict | None = None) -> list:
    lines = [f"Random fonts at T = {rep['temperature']:g} read by tesseract (four pangram lines set in each "
             f"font.otf at 48 px): mean character error rate {rep['mean_cer']:.1%}, "
             f"{rep['share_at_most_5pct']:.0%} of {rep['fonts']} fonts at ≤ 5 %, worst {rep['worst_cer']:.1%}.", "",
             "| seed | CER | draws checked | nearest training font (latent distance) | nearest by the written "
             "outlines (L1, 48 letters at 64²) | s |", "|---|---|---|---|---|---|"]
    lines += [f"| {r['seed']} | {r['cer']:.1%} | {r['draws']} | {r['nearest_font']} ({r['nearest_distance']}) | "
              f"{r.get('outline_nearest_font', '—')} ({r.get('outline_distance', '—')}) | "
              f"{r['seconds']} |" for r in rep["rows"]]
    if "within_twin" in rep:
        lines.insert(1, f"By the written outlines the closest training font is {rep['closest_outline_distance']:.4f} "
                        f"away; {rep['within_twin']} of {rep['fonts']} fonts within {TWIN} (a twin).")
    if interp:
        lines += ["", f"Interpolations (t = 0.25, 0.5, 0.75): mean CER {interp['mean_cer']:.1%}, worst "
                      f"{interp['worst_cer']:.1%}.", "", "| A | B | t | CER |", "|---|---|---|---|"]
        lines += [f"| {r['a']} | {r['b']} | {r['t']} | {r['cer']:.1%} |" for r in interp["rows"]]
    return lines
