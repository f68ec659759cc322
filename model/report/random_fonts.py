"""Random fonts as a user gets them, judged by an outside reader: for each seed, the checked
draw (``model.synthesis.draws``) made into a whole refined font (``font.otf``), pangram lines
set in it and read back by tesseract (``model.report.ocr``); and interpolations between two
readable fonts at t = 0.25, 0.5, 0.75.

``random_font_report(studio, seeds, temperature, bank)`` → per seed: the character error
rate, the draws the check took, the latent distance to the nearest training font and its
name, the seconds; and the summary (mean CER, the share of fonts at ≤ 5 %, the worst).
"""
from __future__ import annotations

import os
import tempfile
import time

import numpy as np

from model.report import ocr
from model.synthesis.latent import interpolate

GOOD_CER = 0.05


def _font_cer(studio, z, samples: int, refine: bool, name: str) -> tuple[float, float]:
    t0 = time.perf_counter()
    res = studio.generate(z, None, samples=samples, refine=refine)
    with tempfile.TemporaryDirectory(prefix="dvf-ocr-") as tmp:
        out = os.path.join(tmp, "font")
        studio.write(res, out, name)
        return ocr.font_cer(os.path.join(out, "font.otf")), time.perf_counter() - t0


def summarise(rows: list) -> dict:
    cers = np.array([r["cer"] for r in rows])
    return {"fonts": len(rows), "mean_cer": round(float(cers.mean()), 4),
            "share_at_most_5pct": round(float((cers <= GOOD_CER).mean()), 3),
            "worst_cer": round(float(cers.max()), 4)}


def random_font_report(studio, seeds, temperature: float, bank, samples: int = 20, refine: bool = True) -> dict:
    rows = []
    for seed in seeds:
        z, draw = studio.random_code(seed, temperature, bank=bank)
        cer, secs = _font_cer(studio, z, samples, refine, f"DVF Random {seed}")
        idx, dist = studio.style_map.nearest(z, 1) if studio.style_map is not None else ([None], [None])
        rows.append({"seed": seed, "cer": round(cer, 4), "draws": draw["draws"], "passed": draw["passed"],
                     "nearest_font": studio.style_map.names()[idx[0]] if idx[0] is not None else None,
                     "nearest_distance": None if dist[0] is None else round(float(dist[0]), 3),
                     "seconds": round(secs, 1)})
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
             "| seed | CER | draws checked | nearest training font (latent distance) | s |", "|---|---|---|---|---|"]
    lines += [f"| {r['seed']} | {r['cer']:.1%} | {r['draws']} | {r['nearest_font']} ({r['nearest_distance']}) | "
              f"{r['seconds']} |" for r in rep["rows"]]
    if interp:
        lines += ["", f"Interpolations (t = 0.25, 0.5, 0.75): mean CER {interp['mean_cer']:.1%}, worst "
                      f"{interp['worst_cer']:.1%}.", "", "| A | B | t | CER |", "|---|---|---|---|"]
        lines += [f"| {r['a']} | {r['b']} | {r['t']} | {r['cer']:.1%} |" for r in interp["rows"]]
    return lines
