"""How much every training font's letters turn (``model.outline.turning``), shipped as a small
table beside the style map, for the letter check's expectation of a design's turning
(``model.synthesis.letter_check``).

The five fonts retrieved by a design's references look like its A B a b, but need not turn
like them: a detailed serif's nearest five may all be plainer. ``LetterTurning.like`` asks the
whole corpus instead: the fonts whose reference letters turn most like the user's (mean
|log ratio| over the letters both have), and how much their other letters turn (the median).

The asset (``DEFAULT_PATH``): ``turning`` (fonts, letters) float16 radians, NaN where a font
lacks the letter, in the style map's font order; ``names``, each font's full name (a style map
of other fonts is refused); ``chars``, the letters. It is computed from the nearest-font
outline asset (the same outlines the candidates come from):

    python -m model.cli.nearest turning [--out assets/letter_turning.npz]
"""
from __future__ import annotations

import numpy as np
from tqdm import tqdm

from model import DEFAULT_LETTER_TURNING
from model.outline.charset import LETTERS
from model.outline.turning import turning

DEFAULT_PATH = DEFAULT_LETTER_TURNING


def build(nearest, style_map, chars: str = LETTERS, progress: bool = True) -> dict:
    """The asset's arrays for a style map's fonts, from the nearest-font asset's outlines."""
    table = np.full((len(style_map.meta), len(chars)), np.nan, np.float32)
    for i, m in enumerate(tqdm(style_map.meta, desc="letter turning", disable=not progress)):
        row = int(m["row"])
        for j, c in enumerate(chars):
            if nearest.has(row, c):
                table[i, j] = turning(nearest.outline(row, c))
    return {"turning": table.astype(np.float16), "names": np.array([m["full_name"] for m in style_map.meta]),
            "chars": np.array(chars)}


def save(path: str, arrays: dict) -> None:
    np.savez_compressed(path, **arrays)


class LetterTurning:
    """The table, with the nearest-in-turning look-up."""

    def __init__(self, arrays: dict):
        self.chars = str(arrays["chars"])
        self.names = [str(n) for n in arrays["names"]]
        table = np.asarray(arrays["turning"], np.float32)
        if table.shape != (len(self.names), len(self.chars)):
            raise ValueError("the table's fonts and letters do not agree")
        self.log = np.log(np.where(table > 0, table, np.nan))
        self.slot = {c: j for j, c in enumerate(self.chars)}

    @classmethod
    def load(cls, path: str = DEFAULT_PATH) -> "LetterTurning":
        with np.load(path, allow_pickle=False) as f:
            return cls({k: f[k] for k in f.files})

    def matches(self, meta: list) -> bool:
        """Whether a style map's fonts are the ones tabled here, in the same order."""
        return len(meta) == len(self.names) and all(m["full_name"] == n for m, n in zip(meta, self.names))

    def like(self, turns: dict, k: int, among: np.ndarray | None = None) -> dict:
        """char → the median turning, over the ``k`` fonts (of those ``among`` marks, where
        given) whose letters of ``turns`` (char → radians: the references') turn most like
        them, of each letter of the table; {} where no font has those letters."""
        have = [(self.slot[c], np.log(t)) for c, t in turns.items() if c in self.slot and t > 0]
        if not have:
            return {}
        cols, want = [j for j, _ in have], np.array([v for _, v in have])
        with np.errstate(invalid="ignore"):
            gap = np.abs(self.log[:, cols] - want[None]).mean(1)
        gap = np.where(np.isfinite(gap), gap, np.inf)
        if among is not None:
            gap = np.where(among, gap, np.inf)
        idx = np.argsort(gap, kind="stable")[:k]
        idx = idx[np.isfinite(gap[idx])]
        if not len(idx):
            return {}
        out = {}
        for c, j in self.slot.items():
            v = self.log[idx, j]
            v = v[np.isfinite(v)]
            if len(v):
                out[c] = float(np.exp(np.median(v)))
        return out
