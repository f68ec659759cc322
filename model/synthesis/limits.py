"""The ranges every generation setting must lie in, checked before any work starts — the one
checker of them for the command line and the app alike (the ranges themselves are
``model.synthesis.settings.LIMITS``).

Each ``check_*`` returns the value or raises ``GlyphError("options", …)`` naming the setting
(by its command-line flag) and the range; ``check_settings`` checks a whole ``Settings``. The
ranges are what the pipeline was built and measured for: 1–64 candidates per glyph (the app's
slider; 20 is the paper's N_s), sampling temperatures in (0, 3] (the decoder and the prior are
untested beyond), at most 10 nearest fonts in the pool, a compactness weight in [0, 1],
interpolation at t in [0, 1], seeds in [0, 2³²).
"""
from __future__ import annotations

import math

from model.data.licences import POLICIES
from model.outline.glyph import GlyphError
from model.synthesis.settings import LIMITS

MAX_SAMPLES = LIMITS.max_samples
MAX_TEMPERATURE = LIMITS.max_temperature
MAX_K_NEAREST = LIMITS.max_k_nearest
MAX_SEED = LIMITS.max_seed
MAX_NAME = LIMITS.max_name
MAX_TEXT = LIMITS.max_text
MAX_WORD = LIMITS.max_word
ADAPT_PARTS = ("norm", "net", "all")  # what test-time adaptation may move (``fitting.adapted_decoder``)
LICENCE_POLICIES = POLICIES  # whose glyphs a font may borrow (``Settings.licences``, ``--licences``)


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
    return check_range(value, flag, 0.0, LIMITS.max_temperature, low_open=True)


def check_text(value: str, flag: str, limit: int) -> str:
    if value is not None and len(value) > limit:
        raise GlyphError("options", f"{flag} is {len(value):,} characters long; at most {limit:,}")
    return value


def check_generation(samples=20, seq_temperature=0.6, k_nearest=1, compactness=0.005, seed=0, name=None) -> None:
    """The settings of one generated font, as the command line names them."""
    check_int(samples, "--samples", 1, LIMITS.max_samples)
    check_temperature(seq_temperature, "--seq-temperature")
    check_int(k_nearest, "--k-nearest", 1, LIMITS.max_k_nearest)
    check_range(compactness, "--compactness", 0.0, 1.0)
    check_int(seed, "--seed", 0, LIMITS.max_seed)
    if name is not None:
        check_text(name, "--name", LIMITS.max_name)
        if not name.strip() or not name.isprintable():
            raise GlyphError("options", "--name must be printable text")


def check_settings(s):
    """A whole ``Settings`` (the ranges a person may ask for) → ``s``."""
    check_generation(s.samples, s.seq_temperature, s.k_nearest, s.compactness, s.seed)
    check_int(s.fit_steps, "--fit-steps", 0, LIMITS.max_fit_steps)
    check_int(s.adapt_steps, "adapt_steps", 0, LIMITS.max_fit_steps)
    if s.adapt_part not in ADAPT_PARTS:
        raise GlyphError("options", f"adapt_part is one of {', '.join(ADAPT_PARTS)}, not {s.adapt_part!r}")
    check_temperature(s.random_temperature)
    return s
