"""Whether the named style sliders move what they name (issue 31, item 4), measured on the
letters the model draws (``python -m model.cli.styles check``), and the traits of those letters
for every code of the library (``decoded_traits``, which ``python -m model.cli.styles build``
may fit the directions on)."""
from __future__ import annotations

import numpy as np

from model.data.style_directions import SLIDERS, StyleDirections, drawn
from model.outline import traits as T
from model.synthesis.settings import LIMITS
from model.synthesis.styling import Styler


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


def drawn_traits(studio, directions: StyleDirections, z: np.ndarray) -> np.ndarray:
    """The controlled traits of the letters the model draws from code ``z`` (256²), in the
    library's spreads (NaN where one cannot be measured)."""
    return drawn(directions, studio.images(np.asarray(z, np.float32), chars=T.ALL_LETTERS)[1])


def response(studio, directions: StyleDirections, latents, amount: float = 1.0, progress=None) -> tuple:
    """How the drawn traits follow the fitted directions: for every code of ``latents``, the
    traits drawn at z, z + amount·D_k and z − amount·D_k for each direction k (``directions_down``'s
    for the move down) (the raw move, no
    stop at the library's range); (up, down), each (K traits, K directions): the fonts' median
    change per unit of the direction, upward and downward (``StyleDirections.calibrated``)."""
    K = len(directions.traits)
    up, down = np.full((len(latents), K, K), np.nan), np.full((len(latents), K, K), np.nan)
    for n, z in enumerate(latents):
        z = np.asarray(z, np.float32)
        here = drawn_traits(studio, directions, z)
        below = directions.directions if directions.directions_down is None else directions.directions_down
        for k, (d, b) in enumerate(zip(directions.directions, below)):
            up[n, :, k] = (drawn_traits(studio, directions, z + amount * d) - here) / amount
            down[n, :, k] = (here - drawn_traits(studio, directions, z - amount * b)) / amount
        if progress is not None:
            progress(n + 1)
    return np.nanmedian(up, axis=0), np.nanmedian(down, axis=0)


def sweep(studio, directions: StyleDirections, z: np.ndarray, name: str, steps: int = 7,
          reach: float = LIMITS.style_reach) -> tuple:
    """One slider from −reach to +reach over ``steps`` amounts at code ``z``: (amounts, the
    controlled traits measured on the synthesized 256² letters (steps, len(traits)), in the
    library's spreads). Each move is the app's: stopped at the library's range and where the
    letters break (``model.synthesis.styling``)."""
    amounts = np.linspace(-reach, reach, steps)
    styler = Styler(directions, studio.styler.draw, studio.styler.s) if studio.styler is not None else None
    moved = [styler.styled(z, {name: s}).z if styler is not None else directions.move(z, {name: s}) for s in amounts]
    return amounts, np.asarray([drawn_traits(studio, directions, m) for m in moved])


def judged(directions: StyleDirections, name: str, rows: np.ndarray, tolerance: float,
           share: float | None = None) -> dict:
    """A sweep's verdict: the named trait monotonic (never falling by more than a hundredth of
    a spread between neighbouring amounts), its change over the range, and the largest change
    of any other controlled trait from the middle amount's against the tolerance (spreads;
    with ``share``, an amount's others may also move up to that share of the named trait's
    own move there)."""
    k = directions.traits.index(SLIDERS[name])
    mid = len(rows) // 2
    own = rows[:, k]
    others = np.abs(np.delete(rows, k, axis=1) - np.delete(rows[mid], k))
    allowed = np.maximum(tolerance, (share or 0.0) * np.abs(own - own[mid]))
    drift = np.nanmax(others, axis=0)
    worst = int(np.nanargmax(drift)) if np.isfinite(drift).any() else 0
    other_names = [t for i, t in enumerate(directions.traits) if i != k]
    return {"monotonic": bool(np.all(np.diff(own) > -0.01)), "change": float(own[-1] - own[0]),
            "others_max": float(np.nanmax(drift)), "worst_other": other_names[worst],
            "others_ok": bool(np.all(np.nan_to_num(others) <= allowed[:, None] + 1e-9))}
