"""The named style sliders' directions (issue 31, item 4): directions in the latent space that move one trait
of a font — weight, width, slant, contrast, x-height, serif — and as little else as they can.

Every training font of the style map has a code z (its A B a b encoded) and traits measured
from its own outlines (``model.outline.traits``, the shipped outline asset). A ridge
regression predicts each trait from the code, t̂ = W z + b, in units of the trait's spread
over the library (its standard deviation; contrast and weight as logarithms, as they are
ratios). A slider's direction is the smallest move of the code, measured by the codes' own
spread (the Mahalanobis length under their covariance Σ, so that it follows the ways fonts
really differ), that raises its trait's prediction by one unit and leaves the prediction of
every other controlled trait where it was:

    D = Σ Wᵀ (W Σ Wᵀ)⁻¹          (W D = I)

so a slider at s moves z by s · D[:, k]: the trait by s spreads of the library, the others
(cap height too, which has no slider) by nothing, as far as the linear prediction goes. A move
stops where the prediction leaves the library's own range (its 5th…95th percentile, ``EDGE``): past it
the decoder draws no font it has learnt (an upright font has no back-slant to go to, a
hairline no lighter weight), so a slider there holds still rather than break the letters. How
far the decoder follows is measured on its images (``model.report.styles``, ``python -m
model.cli.styles check``; the fit may also use the traits of the letters the model draws from
each font's code: ``model.report.styles.decoded_traits``).

The asset (``assets/style_directions.npz``, no pickles): ``names`` (the sliders), ``traits``
(every controlled trait, the sliders first), ``directions`` (len(traits), latent) float32,
``weights``/``bias`` (the standardised prediction t̂ = W z + b), ``low``/``high`` (the library's
``EDGE`` percentiles, standardised), ``mean``/``std`` of each trait over the library (in the
units the fit used), ``r2`` (each trait's cross-validated R² from the codes) and ``fonts`` (how
many fonts the fit used); after ``calibrated``, ``directions_down`` (the directions a move below
zero takes) and ``response`` (2, len(traits), len(traits): the decoder's measured response to
the fitted directions up and down, which the calibration inverted).

The linear prediction is of the fonts' outlines; the decoder does not follow it exactly (a
bolder code of the library is also drawn wider and taller). ``calibrated`` measures what it
does instead: on fonts of the map, the traits of the letters drawn at z ± a·D_k for every
fitted direction k (``model.report.styles.response``), each a column of a response matrix R
(the traits moved per unit of the direction, the fonts' median), one for moves up and one
for moves down; the calibrated directions are D R⁻¹, whose drawn response is the identity as
far as the decoder is linear over a: each slider moves its own trait by one spread a unit and
the others, cap height too, by as little as R measured.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from sklearn.linear_model import Ridge
from sklearn.model_selection import cross_val_score

from model import DEFAULT_STYLE_DIRECTIONS as DEFAULT_PATH
from model.outline import traits as T
from model.outline.glyph import GlyphError

# slider name → the trait it moves (model.outline.traits); in the page's order
SLIDERS = {"weight": "weight", "width": "width", "slant": "slant", "contrast": "contrast",
           "x-height": "x_height", "serif": "serif"}
HELD = ("cap_height",)  # controlled, no slider: the sliders leave it where it was
LOG_TRAITS = ("weight", "contrast")  # ratios: fitted and moved as logarithms
RIDGE_ALPHA = 10.0
GAIN_FLOOR = 0.5  # calibration: a direction's own drawn response taken as at least this (spreads per spread)
EDGE = 5  # a move stops at the library's EDGE-th / (100 − EDGE)-th percentile of the trait


def scaled(trait: str, value: float) -> float:
    """A trait as the fit sees it (a logarithm for the ratios; NaN stays NaN)."""
    if trait in LOG_TRAITS:
        return math.log(value) if value > 0 else float("nan")
    return float(value)


def library_traits(library, progress=None) -> np.ndarray:
    """Every style-map font's ``traits.TRAITS`` from its own outlines: (N, len(TRAITS)),
    NaN where a trait cannot be measured."""
    out = np.full((len(library.style_map), len(T.TRAITS)), np.nan)
    for i in range(len(library.style_map)):
        outlines = {c: o for c, o in zip(T.ALL_LETTERS, library.glyphs(i, T.ALL_LETTERS)) if o}
        if outlines:
            m = T.measure(outlines, 256)
            out[i] = [m[k] for k in T.TRAITS]
        if progress is not None:
            progress(i + 1)
    return out


@dataclass
class StyleDirections:
    names: list  # the sliders, SLIDERS' keys
    traits: list  # the controlled traits: the sliders' traits, then HELD
    directions: np.ndarray  # (len(traits), latent)
    weights: np.ndarray  # (len(traits), latent): the standardised prediction t̂ = W z + b
    bias: np.ndarray
    low: np.ndarray  # the library's ``EDGE`` percentiles of each trait, standardised
    high: np.ndarray
    mean: np.ndarray  # (len(traits),) in the fit's units
    std: np.ndarray
    r2: np.ndarray  # cross-validated, per trait
    fonts: int
    directions_down: np.ndarray | None = None  # (len(traits), latent): a move below zero's; None: ``directions``
    response: np.ndarray | None = None  # (2, K, K): what ``calibrated`` inverted (up, down); None: not calibrated

    def predicted(self, z: np.ndarray) -> np.ndarray:
        """The controlled traits the code ``z`` predicts, in spreads of the library."""
        return self.weights @ np.asarray(z, np.float64) + self.bias

    def steps(self, z: np.ndarray, amounts: dict) -> np.ndarray:
        """How far each controlled trait is moved (spreads): each slider's amount, stopped at
        the library's range (never past the ``EDGE`` percentiles in the direction it moves);
        the held traits 0. A name not a slider, or a non-finite amount, is refused."""
        t = self.predicted(z)
        out = np.zeros(len(self.traits))
        for name, s in (amounts or {}).items():
            if name not in self.names:
                raise ValueError(f"no style slider named {name!r} (there are {', '.join(self.names)})")
            s = float(s)
            if not math.isfinite(s):
                raise ValueError(f"the {name} slider's amount must be a number")
            k = self.traits.index(SLIDERS[name])
            out[k] = max(0.0, min(s, self.high[k] - t[k])) if s > 0 else min(0.0, max(s, self.low[k] - t[k]))
        return out

    @staticmethod
    def slider_trait(name: str) -> str:
        """The trait the slider ``name`` moves."""
        return SLIDERS[name]

    def moved(self, z: np.ndarray, amounts: dict) -> dict:
        """{slider: how far it moves its trait (spreads)} for the sliders in ``amounts``."""
        steps = self.steps(z, amounts)
        return {name: float(steps[self.traits.index(SLIDERS[name])]) for name in amounts}

    def shifted(self, z: np.ndarray, steps: np.ndarray) -> np.ndarray:
        """``z`` moved by ``steps`` (spreads of each controlled trait, as ``steps`` gives them):
        ``directions`` for a move up, ``directions_down`` for a move down."""
        z, steps = np.asarray(z, np.float32), np.asarray(steps, np.float64)
        down = self.directions if self.directions_down is None else self.directions_down
        return (z + np.maximum(steps, 0) @ self.directions + np.minimum(steps, 0) @ down).astype(np.float32)

    def move(self, z: np.ndarray, amounts: dict) -> np.ndarray:
        """``z`` with each slider moved by its amount (``steps``), stopped at the library's range
        only (``model.synthesis.styling`` also stops where the letters break)."""
        return self.shifted(z, self.steps(np.asarray(z, np.float32), amounts))

    def calibrated(self, up: np.ndarray, down: np.ndarray, floor: float = GAIN_FLOOR) -> "StyleDirections":
        """These directions made to move what the decoder draws as they name: ``up``/``down``
        (K traits × K directions) the measured response of the drawn traits (spreads) to a unit
        move along each of ``directions`` upward / ``directions_down`` downward
        (``model.report.styles.response``); calibrating calibrated directions again refines them.
        A direction's own response is taken as at least ``floor`` (a move the decoder barely
        follows, as an upright font's back-slant, is not lengthened past 1 / ``floor``)."""
        measured = np.stack([up, down]).astype(np.float64)
        taken = measured.copy()
        for r in taken:
            np.fill_diagonal(r, np.maximum(np.diag(r), floor))
        below = self.directions if self.directions_down is None else self.directions_down
        made = [(np.linalg.inv(r).T @ d.astype(np.float64)).astype(np.float32)
                for r, d in ((taken[0], self.directions), (taken[1], below))]
        return StyleDirections(self.names, self.traits, made[0], self.weights, self.bias, self.low, self.high,
                               self.mean, self.std, self.r2, self.fonts, made[1], measured)

    def save(self, path: str):
        np.savez_compressed(path, names=np.asarray(self.names), traits=np.asarray(self.traits),
                            directions=self.directions.astype(np.float32), weights=self.weights, bias=self.bias,
                            low=self.low, high=self.high, mean=self.mean, std=self.std, r2=self.r2,
                            fonts=np.int64(self.fonts),
                            **({} if self.response is None else
                               {"directions_down": self.directions_down.astype(np.float32), "response": self.response}))

    @classmethod
    def load(cls, path: str = DEFAULT_PATH, latent: int | None = None) -> "StyleDirections":
        """The asset; ``latent``: the checkpoint's code size, which it must have been made for."""
        with np.load(path, allow_pickle=False) as d:
            sd = cls([str(n) for n in d["names"]], [str(t) for t in d["traits"]], d["directions"].astype(np.float32),
                     *(d[k].astype(np.float64) for k in ("weights", "bias", "low", "high", "mean", "std", "r2")),
                     int(d["fonts"]))
            if "directions_down" in d.files:
                sd.directions_down = d["directions_down"].astype(np.float32)
                sd.response = d["response"].astype(np.float64)
        k = len(sd.traits)
        if sd.directions.ndim != 2 or len(sd.directions) != k or sd.weights.shape != sd.directions.shape \
                or set(sd.names) - set(SLIDERS) or any(len(v) != k for v in (sd.bias, sd.low, sd.high)) \
                or (sd.directions_down is not None and sd.directions_down.shape != sd.directions.shape):
            raise GlyphError("style-directions", f"{path} is not a style-directions file")
        if latent is not None and sd.directions.shape[1] != latent:
            raise GlyphError("style-directions", f"{path} was made for a {sd.directions.shape[1]}-d latent, this "
                                                 f"checkpoint has {latent}")
        return sd


def fit(latents: np.ndarray, values: np.ndarray, names=tuple(SLIDERS), held=HELD, alpha: float = RIDGE_ALPHA,
        folds: int = 5, edge: float = EDGE) -> StyleDirections:
    """The directions from the library's codes (N, latent) and traits (N, len(traits.TRAITS),
    in traits' units): fonts with every controlled trait measured, each trait winsorised at its
    1st/99th percentile and standardised; a move stops at the ``edge``-th percentiles."""
    controlled = [SLIDERS[n] for n in names] + [t for t in held if t not in [SLIDERS[n] for n in names]]
    cols = [T.TRAITS.index(t) for t in controlled]
    y = np.array([[scaled(t, v) for t, v in zip(controlled, row)] for row in values[:, cols]], np.float64)
    keep = np.isfinite(y).all(1)
    x, y = np.asarray(latents, np.float64)[keep], y[keep]
    lo, hi = np.percentile(y, 1, axis=0), np.percentile(y, 99, axis=0)
    y = np.clip(y, lo, hi)
    mean, std = y.mean(0), y.std(0)
    y = (y - mean) / std
    W, b, r2 = np.zeros((len(controlled), x.shape[1])), np.zeros(len(controlled)), np.zeros(len(controlled))
    for k in range(len(controlled)):
        model = Ridge(alpha=alpha)
        r2[k] = float(np.mean(cross_val_score(model, x, y[:, k], cv=folds, scoring="r2")))
        model.fit(x, y[:, k])
        W[k], b[k] = model.coef_, model.intercept_
    cov = np.cov(x, rowvar=False)
    D = cov @ W.T @ np.linalg.inv(W @ cov @ W.T)  # (latent, K): W D = I
    low, high = np.percentile(y, edge, axis=0), np.percentile(y, 100 - edge, axis=0)
    return StyleDirections(list(names), controlled, D.T.astype(np.float32), W, b, low, high, mean, std, r2,
                           int(keep.sum()))


def measured(images: dict) -> dict:
    """The controlled traits of a font drawn as images {char: coverage, ink = 1}, in the fit's
    units (``scaled``)."""
    m = T.measure(T.Letters.from_images(images))
    return {k: scaled(k, v) if np.isfinite(v) else float("nan") for k, v in m.items()}


def drawn(directions: StyleDirections, images: np.ndarray) -> np.ndarray:
    """The controlled traits of the letters ``T.ALL_LETTERS`` drawn as ``images`` (in that
    order), in spreads of the library (NaN where one cannot be measured)."""
    m = measured(dict(zip(T.ALL_LETTERS, images)))
    return np.array([(m[t] - mu) / sd for t, mu, sd in zip(directions.traits, directions.mean, directions.std)])

