"""How heavy each letter is beside a design's A B a b, fitted over the training fonts, for the
ink step's prediction of each letter's weight (``model.synthesis.ink``).

The ink step asks the fonts whose reference glyphs look most like the user's how heavy their
other letters are beside those glyphs. Five look-alikes are few, and their letters differ from
the design's as their own details do; a model fitted over every font of the library averages
that away but knows only what four small images say. The two err apart: on 30 fonts of the
test split the look-alikes' median predicts each letter's ink with drift 0.051, this model alone
0.054, their blend (``Settings.ink_fitted`` of the log from the model) 0.048.

The model: for each of the 48 letters beyond ``REFS``, the log of its ink at 64² over the
mean ink of the references of its case (A B for a capital, a b for a lowercase letter), as a
ridge regression (``ALPHA``) on the references' features — each one's log ink and log thickest
stroke (the distance transform's largest value) and the first ``COMPONENTS`` principal
components of the four images pooled to 16². Fitted on the fonts that draw all 52 letters.

The asset (``DEFAULT_PATH``): ``refs`` and ``chars`` (the letters it predicts), ``mean`` and
``components`` (the pooled images' principal axes), ``centre`` and ``scale`` (the features'
standardisation), ``coef`` (letters × features) and ``intercept``, ``fonts`` (how many fonts it
was fitted on). It is fitted from the nearest-font outline asset:

    python -m model.cli.nearest ink [--out assets/letter_ink.npz]
"""
from __future__ import annotations

import numpy as np
from scipy.ndimage import distance_transform_edt
from sklearn.decomposition import PCA
from sklearn.linear_model import Ridge
from tqdm import tqdm

from model import DEFAULT_LETTER_INK
from model.outline.charset import LETTERS
from model.outline.glyph import render_outlines

DEFAULT_PATH = DEFAULT_LETTER_INK
REFS = "ABab"
SIDE = 64  # the images' side: the ink step measures ink at 64²
POOL = 4  # the images are pooled to SIDE / POOL for the principal components
COMPONENTS = 64
ALPHA = 100.0  # the ridge penalty (over 800 training fonts held out by family: 100 and 10 alike)


def case_refs(char: str, given) -> list:
    """The references a letter's ink is measured against: those of its case, else all of them."""
    same = [g for g in given if g.isupper() == char.isupper() and g.islower() == char.islower()]
    return same or list(given)


def _inks(images: np.ndarray) -> np.ndarray:
    return images.reshape(*images.shape[:-2], -1).sum(-1)


def features(images: np.ndarray) -> tuple:
    """(fonts, 4, SIDE, SIDE) coverage of the references → (each one's log ink and log thickest
    stroke, the images pooled to SIDE / POOL and flattened)."""
    n = len(images)
    thick = np.array([[distance_transform_edt(x > 0.5).max() for x in f] for f in images]).reshape(n, -1)
    k = SIDE // POOL
    pooled = images.reshape(n, len(REFS), k, POOL, k, POOL).mean((3, 5)).reshape(n, -1)
    return np.c_[np.log(np.maximum(_inks(images), 1.0)), np.log1p(thick)], pooled


def build(nearest, style_map, progress: bool = True, fonts: int | None = None) -> dict:
    """The asset's arrays, fitted on the style map's fonts' outlines in the nearest-font asset
    (the first ``fonts`` of them, where given)."""
    rows = [int(m["row"]) for m in style_map.meta[:fonts]]
    rows = [r for r in rows if all(nearest.has(r, c) for c in LETTERS)]
    images = np.zeros((len(rows), len(LETTERS), SIDE, SIDE), np.float32)
    for j, c in enumerate(tqdm(LETTERS, desc="letter ink", disable=not progress)):
        images[:, j] = render_outlines([nearest.outline(r, c) for r in rows], SIDE)
    chars = [c for c in LETTERS if c not in REFS]
    ref_images = images[:, [LETTERS.index(g) for g in REFS]]
    ink = _inks(images)
    base = np.stack([ink[:, [LETTERS.index(g) for g in case_refs(c, REFS)]].mean(1) for c in chars], 1)
    target = np.log(np.maximum(ink[:, [LETTERS.index(c) for c in chars]], 1e-6) / np.maximum(base, 1e-6))
    scalars, pooled = features(ref_images)
    pca = PCA(COMPONENTS, random_state=0).fit(pooled)
    x = np.c_[scalars, pca.transform(pooled)]
    centre, scale = x.mean(0), x.std(0) + 1e-6
    ridge = Ridge(alpha=ALPHA).fit((x - centre) / scale, target)
    return {"refs": np.array(REFS), "chars": np.array("".join(chars)),
            "mean": pca.mean_.astype(np.float32), "components": pca.components_.astype(np.float32),
            "centre": centre.astype(np.float32), "scale": scale.astype(np.float32),
            "coef": ridge.coef_.astype(np.float32), "intercept": ridge.intercept_.astype(np.float32),
            "fonts": np.array(len(rows))}


def save(path: str, arrays: dict) -> None:
    np.savez_compressed(path, **arrays)


class LetterInk:
    """The fitted model, with its prediction for a design's references."""

    def __init__(self, arrays: dict):
        self.refs, self.chars = str(arrays["refs"]), str(arrays["chars"])
        self.mean = np.asarray(arrays["mean"], np.float64)
        self.components = np.asarray(arrays["components"], np.float64)
        self.centre = np.asarray(arrays["centre"], np.float64)
        self.scale = np.asarray(arrays["scale"], np.float64)
        self.coef = np.asarray(arrays["coef"], np.float64)
        self.intercept = np.asarray(arrays["intercept"], np.float64)
        width = 2 * len(self.refs) + len(self.components)
        if (self.refs != REFS or self.components.shape[1:] != ((SIDE // POOL) ** 2 * len(REFS),)
                or self.coef.shape != (len(self.chars), width) or self.intercept.shape != (len(self.chars),)):
            raise ValueError("the model's arrays do not agree")

    @classmethod
    def load(cls, path: str = DEFAULT_PATH) -> "LetterInk":
        with np.load(path, allow_pickle=False) as f:
            return cls({k: f[k] for k in f.files})

    def predict(self, images: dict) -> dict:
        """{char: coverage (SIDE, SIDE)} of at least the references ``REFS`` → {letter: its
        predicted ink at SIDE²} for the letters the model knows; {} without all the references."""
        if not all(g in images for g in self.refs):
            return {}
        refs = np.stack([np.asarray(images[g], np.float64) for g in self.refs])[None]
        if refs.shape[-2:] != (SIDE, SIDE):
            raise ValueError(f"the references must be drawn at {SIDE}²")
        scalars, pooled = features(refs)
        x = np.c_[scalars, (pooled - self.mean) @ self.components.T]
        log_ratio = ((x - self.centre) / self.scale) @ self.coef.T + self.intercept
        own = dict(zip(self.refs, _inks(refs[0])))
        return {c: float(np.exp(r) * np.mean([own[g] for g in case_refs(c, self.refs)]))
                for c, r in zip(self.chars, log_ratio[0])}
