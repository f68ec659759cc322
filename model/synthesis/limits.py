"""The ranges every generation setting must lie in, checked before any work starts — the one
owner of them for the command line and the app alike.

Each ``check_*`` returns the value or raises ``GlyphError("options", …)`` naming the
setting (by its command-line flag) and the range. The ranges are what the pipeline was
built and measured for: 1–64 candidates per glyph (the app's slider; 20 is the paper's
N_s), sampling temperatures in (0, 3] (the decoder and the prior are untested beyond), at
most 10 nearest fonts in the pool, a compactness weight in [0, 1], interpolation at t in
[0, 1], seeds in [0, 2³²).
"""
from __future__ import annotations

import math

from model.outline.glyph import GlyphError

MAX_SAMPLES = 64
MAX_TEMPERATURE = 3.0
MAX_K_NEAREST = 10
MAX_SEED = 2 ** 32 - 1
MAX_NAME = 64  # characters of a family name
MAX_TEXT = 2000  # characters of text set in a generated font (the type tester)
MAX_WORD = 64  # characters of a live-preview word


def _finite(value, flag: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise GlyphError("options", f"{flag} must be a number, not {value!r}") from None
    if not math.isfinite(v):
        raise GlyphError("options", f"{flag} must be a finite number, not {value}")
    return v


def check_range(value, flag: str, low: float, high: float, low_open: bool = False) -> float:
    v = _finite(value, flag)
    if v > high or v < low or (low_open and v == low):
        bracket = "(" if low_open else "["
        raise GlyphError("options", f"{flag} must be in {bracket}{low:g}, {high:g}], not {value}")
    return v


def check_int(value, flag: str, low: int, high: int) -> int:
    v = _finite(value, flag)
    if v != int(v) or not low <= v <= high:
        raise GlyphError("options", f"{flag} must be a whole number from {low} to {high}, not {value}")
    return int(v)


def check_temperature(value, flag: str = "--temperature") -> float:
    return check_range(value, flag, 0.0, MAX_TEMPERATURE, low_open=True)


def check_text(value: str, flag: str, limit: int) -> str:
    if value is not None and len(value) > limit:
        raise GlyphError("options", f"{flag} is {len(value):,} characters long; at most {limit:,}")
    return value


def check_generation(samples=20, seq_temperature=0.6, k_nearest=1, compactness=0.005, seed=0, name=None) -> None:
    """The settings of one generated font, as ``make_font`` takes them."""
    check_int(samples, "--samples", 1, MAX_SAMPLES)
    check_temperature(seq_temperature, "--seq-temperature")
    check_int(k_nearest, "--k-nearest", 1, MAX_K_NEAREST)
    check_range(compactness, "--compactness", 0.0, 1.0)
    check_int(seed, "--seed", 0, MAX_SEED)
    if name is not None:
        check_text(name, "--name", MAX_NAME)
        if not name.strip() or not name.isprintable():
            raise GlyphError("options", "--name must be printable text")
