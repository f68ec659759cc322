"""The style map: every training font's latent code (z = μ from A B a b), its T-SNE
position, its names and metadata, and its advance widths. This module owns the file and
its reading (``StyleMap``); ``model.data.style_map_build`` computes one:

    python -m model.cli.style_map --checkpoint assets/deepvecfont.pt --data data/corpus50
                                  --out assets/style_map.npz

The file is a plain ``.npz`` (no pickles): arrays ``latents`` (N, latent) float16, ``xy``
(N, 2) float32 T-SNE coordinates, ``advance`` (N, C) float16 in em (one column per character of the
checkpoint it was made with, NaN where a font lacks the glyph), and ``meta``, one JSON
string with a record per font (full name, family, style, weight class, italic angle, width
class, serif hint, licence, dataset row), and ``thumbs`` (N, 3, 32, 32) uint8 renderings of
A, a and g for hover previews, and ``metrics`` (N, len(``fontinfo.ROW_FIELDS``)) float32:
each font's vertical metrics, x-height, cap height, weight, width, slope and monospace
(``model.outline.fontinfo.to_row``; NaN unknown; absent from maps made before it). The app draws it;
generation uses it to name the nearest fonts of a new design and to borrow their metrics.
"""
from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from model.outline import fontinfo

THUMB_CHARS = "Aag"


@dataclass
class StyleMap:
    latents: np.ndarray  # (N, latent) float32
    xy: np.ndarray  # (N, 2)
    advance: np.ndarray  # (N, C): the checkpoint's characters, NaN where a font lacks one
    meta: list  # dicts
    thumbs: np.ndarray | None = None  # (N, len(THUMB_CHARS), 32, 32) uint8 coverage, for hover previews
    metrics: np.ndarray | None = None  # (N, len(fontinfo.ROW_FIELDS)): what the fonts say of themselves

    def __len__(self):
        return len(self.meta)

    def names(self) -> list[str]:
        return [m["full_name"] for m in self.meta]

    def find(self, name: str) -> int:
        """Index of a font by full name (exact, then case-insensitive, then substring)."""
        names = self.names()
        if name in names:
            return names.index(name)
        low = [n.lower() for n in names]
        if name.lower() in low:
            return low.index(name.lower())
        hits = [i for i, n in enumerate(low) if name.lower() in n]
        if hits:
            return min(hits, key=lambda i: len(names[i]))
        raise KeyError(f"no font named '{name}' on the style map")

    def nearest(self, z: np.ndarray, k: int = 3, among: np.ndarray | None = None):
        """k nearest training fonts to latent code z (of those ``among`` marks, where given):
        (indices, distances)."""
        d = np.linalg.norm(self.latents - np.asarray(z, np.float32)[None], axis=1)
        if among is not None:
            d = np.where(among, d, np.inf)
        idx = np.argsort(d)[:k]
        idx = idx[np.isfinite(d[idx])]
        return idx, d[idx]

    def place(self, z: np.ndarray, k: int = 3) -> np.ndarray:
        """A map position for a new code: inverse-distance mean of its nearest fonts' xy."""
        idx, d = self.nearest(z, k)
        w = 1.0 / np.maximum(d, 1e-6)
        return (self.xy[idx] * w[:, None]).sum(0) / w.sum()

    def save(self, path: str):
        extra = {} if self.thumbs is None else {"thumbs": self.thumbs.astype(np.uint8)}
        if self.metrics is not None:
            extra["metrics"] = self.metrics.astype(np.float32)
        np.savez_compressed(path, latents=self.latents.astype(np.float16), xy=self.xy.astype(np.float32),
                            advance=self.advance.astype(np.float16), meta=np.array(json.dumps(self.meta)), **extra)

    @classmethod
    def load(cls, path: str) -> "StyleMap":
        with np.load(path, allow_pickle=False) as f:
            arrays = {k: f[k] for k in f.files}
        return cls(arrays["latents"].astype(np.float32), arrays["xy"].astype(np.float32),
                   arrays["advance"].astype(np.float32), json.loads(str(arrays["meta"])),
                   arrays.get("thumbs"), arrays.get("metrics"))

    def monospaced(self, letters: int = 52) -> np.ndarray:
        """(N,) bool: the fonts whose letters (the first ``letters`` columns) all have one
        advance, within ``fontinfo.MONO_TOLERANCE`` of the widest (what a font file's own flag
        says is not enough: Noto Sans Mono, Courier and Latin Modern Mono leave it unset)."""
        a = self.advance[:, :letters].astype(np.float64)
        known = np.isfinite(a).sum(1) >= 2
        with np.errstate(invalid="ignore"):
            hi, lo = np.nanmax(np.where(known[:, None], a, 0), 1), np.nanmin(np.where(known[:, None], a, 0), 1)
        return known & (hi > 0) & (hi - lo <= fontinfo.MONO_TOLERANCE * hi)

    def font_info(self, z: np.ndarray, k: int = 5, idx=None):
        """The metrics and style the ``k`` fonts nearest to ``z`` (or the fonts ``idx``) share
        (``fontinfo.median``), or None for a map without metrics."""
        if self.metrics is None or not fontinfo.BASE_ROW_FIELDS <= self.metrics.shape[1] <= len(fontinfo.ROW_FIELDS):
            return None
        idx = self.nearest(z, k)[0] if idx is None else idx
        names = ", ".join(self.meta[i]["full_name"] for i in idx)
        return fontinfo.median(self.metrics[idx], f"the {len(idx)} nearest training fonts' metrics ({names})")
