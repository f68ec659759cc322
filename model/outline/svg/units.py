"""SVG numbers and lengths, read strictly.

``parse_numbers(text, what, name)`` → the list of numbers in an attribute (finite, or a
``bad-svg`` GlyphError); ``parse_length(value, ref, default, what, name)`` → an SVG length in
user units: CSS absolute units at 96 px per inch, ``em`` as 16 px and ``ex`` as 8 px (the
browsers' defaults, as no font is known), percentages of ``ref`` (the viewport side).
"""
from __future__ import annotations

import math
import re

from model.outline.glyph import GlyphError


_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_NUMBER_RE = re.compile(_NUMBER)
_LENGTH_RE = re.compile(rf"\s*({_NUMBER})\s*(px|pt|pc|mm|cm|in|em|ex|%)?\s*", re.I)
_UNITS = {None: 1.0, "px": 1.0, "pt": 96 / 72, "pc": 16.0, "mm": 96 / 25.4, "cm": 96 / 2.54,
          "in": 96.0, "em": 16.0, "ex": 8.0}


def parse_numbers(text: str, what: str, name: str) -> list[float]:
    rest = _NUMBER_RE.sub(" ", text)
    if rest.replace(",", " ").strip():
        raise GlyphError("bad-svg", f"{name}: cannot read the numbers of {what} ({text[:60]!r})")
    values = [float(v) for v in _NUMBER_RE.findall(text)]
    if not all(math.isfinite(v) for v in values):
        raise GlyphError("bad-svg", f"{name}: {what} holds a number that is not finite")
    return values


def parse_length(value: str | None, ref: float, default: float | None, what: str, name: str) -> float | None:
    """An SVG length in user units; percentages of ``ref`` (the viewport side)."""
    if value is None or value.strip() in ("", "auto"):
        return default
    m = _LENGTH_RE.fullmatch(value)
    if not m:
        raise GlyphError("bad-svg", f"{name}: cannot read the length {what}={value!r}")
    v = float(m.group(1))
    unit = m.group(2).lower() if m.group(2) else None
    if not math.isfinite(v):
        raise GlyphError("bad-svg", f"{name}: {what}={value!r} is not a finite length")
    return v * ref / 100.0 if unit == "%" else v * _UNITS[unit]
