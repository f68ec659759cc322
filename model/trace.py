"""Tracing a synthesized glyph image into a vector outline with vtracer (PyPI), the baseline
the paper compares against (it used Adobe Image Trace), and a candidate source of outlines.

Tracers reproduce pixels, not designs: they emit many more commands than a type designer
would. ``trace`` returns vtracer's outline on the canvas as it is.
"""
from __future__ import annotations

import io
import re

import numpy as np

from .glyph import OutlinePen, canonicalize

_PATH = re.compile(r"<path\b([^>]*)/?>", re.S)
_ATTR = re.compile(r'([a-zA-Z-]+)="([^"]*)"')
_TRANSLATE = re.compile(r"translate\(\s*([-0-9.eE]+)[ ,]+([-0-9.eE]+)\s*\)")


def trace(image: np.ndarray, threshold: float = 0.5):
    """Coverage image (H, W), ink = 1 → canonical outline on the canvas (may be empty)."""
    import vtracer
    from fontTools.pens.transformPen import TransformPen
    from fontTools.svgLib.path import parse_path
    from PIL import Image

    h, w = image.shape
    binary = np.where(image >= threshold, 0, 255).astype(np.uint8)
    if binary.min() == 255:
        return []
    buf = io.BytesIO()
    Image.fromarray(binary, mode="L").convert("RGB").save(buf, format="PNG")
    svg = vtracer.convert_raw_image_to_svg(buf.getvalue(), img_format="png", colormode="binary",
                                           mode="spline", filter_speckle=4)
    pen = OutlinePen()
    for m in _PATH.finditer(svg):
        attrs = dict(_ATTR.findall(m.group(1)))
        fill = attrs.get("fill", "#000000").lower()
        if fill not in ("#000000", "#000", "black"):
            continue  # binary mode draws ink in black; anything else is background
        tx = ty = 0.0
        t = _TRANSLATE.search(attrs.get("transform", ""))
        if t:
            tx, ty = float(t.group(1)), float(t.group(2))
        parse_path(attrs.get("d", ""), TransformPen(pen, (1 / w, 0, 0, 1 / h, tx / w, ty / h)))
    return canonicalize(pen.outline())
