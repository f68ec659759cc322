"""Whether the named style sliders move what they name (issue 31, item 4), measured on the
letters the model draws (``python -m model.cli.styles check``), and the traits of those letters
for every code of the library (``decoded_traits``, which ``python -m model.cli.styles build``
may fit the directions on)."""
from __future__ import annotations

import numpy as np

from model.data.style_directions import SLIDERS, StyleDirections, measured
from model.outline import traits as T
from model.synthesis.settings import LIMITS


def decoded_traits(studio, latents: np.ndarray, progress=None) -> np.ndarray:
    """Every code's ``traits.TRAITS`` measured on the letters the model draws from it (its
    256² synthesized images): (N, len(TRAITS)), NaN where a trait cannot be measured. Fitted
    on these, a direction describes what the decoder does when the code moves."""
    out = np.full((len(latents), len(T.TRAITS)), np.nan)
    for i, z in enumerate(latents):
        _, img = studio.images(np.asarray(z, np.float32), chars=T.ALL_LETTERS)
        m = T.measure(T.Letters.from_images(dict(zip(T.ALL_LETTERS, img))))
        out[i] = [m[k] for k in T.TRAITS]
        if progress is not None:
            progress(i + 1)
    return out


def sweep(studio, directions: StyleDirections, z: np.ndarray, name: str, steps: int = 7,
          reach: float = LIMITS.style_reach) -> tuple:
    """One slider from −reach to +reach over ``steps`` amounts at code ``z``: (amounts, the
    controlled traits measured on the synthesized 256² letters (steps, len(traits)), in the
    library's spreads)."""
    amounts = np.linspace(-reach, reach, steps)
    rows = []
    for s in amounts:
        _, img = studio.images(directions.move(z, {name: s}), chars=T.ALL_LETTERS)
        m = measured(dict(zip(T.ALL_LETTERS, img)))
        rows.append([(m[t] - mu) / sd for t, mu, sd in zip(directions.traits, directions.mean, directions.std)])
    return amounts, np.asarray(rows)


def judged(directions: StyleDirections, name: str, rows: np.ndarray, tolerance: float) -> dict:
    """A sweep's verdict: the named trait monotonic (never falling by more than a hundredth of
    a spread between neighbouring amounts), its change over the range, and the largest change
    of any other controlled trait against the tolerance (spreads)."""
    k = directions.traits.index(SLIDERS[name])
    own = rows[:, k]
    others = np.delete(rows, k, axis=1)
    drift = np.nanmax(np.abs(others - others[len(others) // 2]), axis=0)
    worst = int(np.nanargmax(drift)) if np.isfinite(drift).any() else 0
    other_names = [t for i, t in enumerate(directions.traits) if i != k]
    return {"monotonic": bool(np.all(np.diff(own) > -0.01)), "change": float(own[-1] - own[0]),
            "others_max": float(np.nanmax(drift)), "worst_other": other_names[worst],
            "others_ok": bool(np.nanmax(drift) <= tolerance)}
