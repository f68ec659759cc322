"""Latent codes that come from no references: the random draw and the interpolation line.

The one owner of how a code is drawn from the prior (``python -m model.generate random``,
the app's random font, the evaluation's prior legibility, the random sheets) and of the
straight line between two codes (``python -m model.generate interpolate``, the app's
slider and strip).

- ``random_latent(latent, seed, temperature, n=None)``: z ~ N(0, T² I), float32, from
  ``numpy.random.default_rng(seed)``: one code of size ``latent``, or ``n`` of them as
  (n, latent) with ``n``. A seed is a font: the same seed gives the same code.
- ``interpolate(za, zb, t)``: (1 − t) · za + t · zb in float32.

``Settings.random_temperature`` is the default T: at T = 1 (the prior itself) 80 % of the shipped
checkpoint's draws read as a font, at T = 0.8 91 % (``docs/measurements.md``), so the
default trades a little variety for fewer misses.
"""
from __future__ import annotations

import numpy as np


def random_latent(latent: int, seed: int, temperature: float, n: int | None = None) -> np.ndarray:
    """The latent draw of ``python -m model.generate random --seed --temperature``: (latent,)
    float32, or (n, latent) with ``n``."""
    shape = latent if n is None else (n, latent)
    return np.random.default_rng(seed).standard_normal(shape).astype(np.float32) * temperature


def interpolate(za: np.ndarray, zb: np.ndarray, t: float) -> np.ndarray:
    """The code at λ = t on the straight line from A to B, as ``model.generate interpolate``."""
    return ((1.0 - t) * np.asarray(za, np.float32) + t * np.asarray(zb, np.float32)).astype(np.float32)
