"""The output folder: the one writer of what ``python -m model.generate`` leaves in ``--out``.

The contract is ``docs/glyph-canvas.md``'s: ``svg/`` (the final, refined glyphs, one SVG
per character under ``svg_filename``), ``raw/`` (the best-scoring unrefined candidates,
same names), ``font.otf`` (``model.outline.otf``) and ``summary.json``, which holds

- ``glyphs``, ``raw``: char → file; ``references``; ``seconds`` per stage; ``checkpoint``
  (relative to the repository where it lies inside it); ``font``, ``family``;
- ``commands`` per glyph, ``empty`` (glyphs drawn as nothing), ``advances_em``,
  ``latent`` (the code, 5 decimals), ``nearest_fonts`` (the style map's 3 nearest);
- ``scores``: per glyph the winning candidate's source, its L1 to the synthesized image
  before and after refinement and its command count (``model.synthesis.pool.score_entry``);
- ``sources`` and ``pool``: every candidate of every glyph, the chosen one marked;
- ``notes`` and whatever ``extra`` adds (the interpolation's or random draw's settings).
"""
from __future__ import annotations

import json
import os

from model import ROOT
from model.outline.glyph import CHARS, command_count, path_data, svg_document, svg_filename
from model.outline.otf import build_otf
from model.synthesis.pool import candidate_row


def _checkpoint_name(checkpoint: str) -> str:
    return os.path.relpath(checkpoint, ROOT) if checkpoint.startswith(ROOT) else checkpoint


def write(res, out: str, checkpoint: str, name: str = "DeepVecFont Generated", extra: dict | None = None) -> dict:
    """Write a result's folder at ``out`` (made where missing) → the summary written."""
    os.makedirs(os.path.join(out, "svg"), exist_ok=True)
    os.makedirs(os.path.join(out, "raw"), exist_ok=True)
    glyphs, raw = {}, {}
    for c in CHARS:
        fn = svg_filename(c)
        with open(os.path.join(out, "svg", fn), "w") as f:
            f.write(svg_document(path_data(res.final.get(c) or [])))
        with open(os.path.join(out, "raw", fn), "w") as f:
            f.write(svg_document(path_data(res.raw.get(c) or [])))
        glyphs[c], raw[c] = f"svg/{fn}", f"raw/{fn}"
    build_otf(os.path.join(out, "font.otf"), {c: o for c, o in res.final.items() if o}, res.advances, family=name)
    summary = {
        "glyphs": glyphs, "raw": raw, "references": list(res.references), "seconds": res.seconds,
        "checkpoint": _checkpoint_name(checkpoint), "font": "font.otf", "family": name,
        "commands": {c: command_count(res.final.get(c) or []) for c in CHARS},
        "scores": res.scores, "nearest_fonts": [{"name": n, "distance": round(d, 4)} for n, d in res.nearest],
        "advances_em": {c: round(v, 4) for c, v in res.advances.items()},
        "empty": [c for c in CHARS if not res.final.get(c)],
        "notes": res.notes, "latent": [round(float(v), 5) for v in res.z],
        "sources": list(res.sources),
        "pool": {c: [{**candidate_row(x, stage=True), "chosen": i == res.choice.get(c)}
                     for i, x in enumerate(res.pool.get(c, []))] for c in CHARS},
    }
    summary.update(extra or {})
    with open(os.path.join(out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
    return summary
