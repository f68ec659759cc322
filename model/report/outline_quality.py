"""What a type designer sees in generated outlines, beyond L1 (issue "outlines a type
designer keeps"):

- ``turning(outline)`` (``model.outline.turning``): the total absolute turning of a glyph's
  outline — each contour flattened, resampled every ``STEP`` of the canvas along its length,
  the |angle change| summed; ``turning_error`` compares two designs
  of the same letters as the mean |log ratio| per letter (lumpy traces turn more);
- ``topology(image)``: ink parts and holes of a 256² rendering (ink > 0.5, specks under
  ``SPECK`` pixels ignored; scipy's ``ndimage.label``), and ``topology_mismatches`` between two
  designs (Q without its tail has O's, a broken J has two parts);
- ``fontforge_counts(font)``: FontForge's ``validate()`` flags per glyph of a font file
  (Debian's ``fontforge``, scripted), summed: self-intersecting, wrong direction, missing
  extrema, open contours;
- ``cer_pair(generated, source)``: tesseract's character error rate on the pangram lines of
  ``model.report.ocr`` set in the generated font and in the source font.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import tempfile

import numpy as np

from model.outline.turning import turning
from model.report import ocr
from model.synthesis import letter_check

SPECK = 20  # pixels at 256²: smaller ink parts and holes are noise
FONTFORGE_FLAGS = {0x2: "open", 0x4: "self_intersecting", 0x8: "wrong_direction", 0x20: "missing_extrema"}
_FONTFORGE_SCRIPT = """
import fontforge, json, sys
flags = {flags}
f = fontforge.open(sys.argv[1])
out = {{name: 0 for name in flags.values()}}
out["glyphs"] = 0
for g in f.glyphs():
    if g.isWorthOutputting() and g.foreground and len(g.foreground) > 0:
        out["glyphs"] += 1
        v = g.validate(1)
        for bit, name in flags.items():
            out[name] += bool(v & bit)
print(json.dumps(out))
"""


def turning_error(glyphs: list, truth: list) -> float:
    """Mean |log(turning(glyph) / turning(truth))| over the pairs where both have ink."""
    errs = []
    for g, t in zip(glyphs, truth):
        a, b = turning(g), turning(t)
        if a > 0 and b > 0:
            errs.append(abs(np.log(a / b)))
    return float(np.mean(errs)) if errs else float("nan")


def topology(image: np.ndarray) -> tuple:
    """(ink parts, holes) of a 256² coverage image, specks under ``SPECK`` pixels ignored
    (``model.synthesis.letter_check.topology``, which the selection uses at 128²)."""
    return letter_check.topology(image, SPECK)


def topology_mismatches(images: np.ndarray, truth: np.ndarray) -> int:
    """How many glyphs' (parts, holes) differ from the truth's (both rendered the same way)."""
    return int(sum(topology(a) != topology(b) for a, b in zip(images, truth)))


def fontforge_counts(font_path: str) -> dict | None:
    """FontForge validate's flags summed over a font's glyphs; None without FontForge."""
    if shutil.which("fontforge") is None:
        return None
    with tempfile.TemporaryDirectory(prefix="dvf-ff-") as tmp:
        script = os.path.join(tmp, "check.py")
        with open(script, "w") as f:
            f.write(_FONTFORGE_SCRIPT.format(flags=FONTFORGE_FLAGS))
        r = subprocess.run(["fontforge", "-quiet", "-lang=py", "-script", script, font_path],
                           capture_output=True, text=True, timeout=300)
    if r.returncode != 0 or not r.stdout.strip():
        return None
    return json.loads(r.stdout.strip().splitlines()[-1])


def cer_pair(generated: str, source: str) -> tuple:
    """(character error rate of the generated font, of the source font) on the pangrams;
    (nan, nan) without tesseract."""
    if not ocr.available():
        return float("nan"), float("nan")
    return ocr.font_cer(generated), ocr.font_cer(source)
