"""The style map: every training font's latent code (z = μ from A B a b), its T-SNE
position, its names and metadata, and its advance widths.

    python -m model.data.style_map --checkpoint assets/deepvecfont.pt --data data/corpus50
                               --out assets/style_map.npz

The file is a plain ``.npz`` (no pickles): arrays ``latents`` (N, latent) float16, ``xy``
(N, 2) float32 T-SNE coordinates, ``advance`` (N, 52) float16 in em, and ``meta``, one JSON
string with a record per font (full name, family, style, weight class, italic angle, width
class, serif hint, licence, dataset row), and ``thumbs`` (N, 3, 32, 32) uint8 renderings of
A, a and g for hover previews. The app draws it; generation uses it to name the
nearest fonts of a new design and to borrow their metrics.
"""
from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass

import numpy as np
import torch

from model.outline.glyph import CHARS

META_KEYS = ("full_name", "family", "style", "weight_class", "italic_angle", "width_class",
             "serif_hint", "license", "row", "format")
DEFAULT_REFS = "ABab"
THUMB_CHARS = "Aag"


@dataclass
class StyleMap:
    latents: np.ndarray  # (N, latent) float32
    xy: np.ndarray  # (N, 2)
    advance: np.ndarray  # (N, 52)
    meta: list  # dicts
    thumbs: np.ndarray | None = None  # (N, len(THUMB_CHARS), 32, 32) uint8 coverage, for hover previews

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

    def nearest(self, z: np.ndarray, k: int = 3):
        """k nearest training fonts to latent code z: (indices, distances)."""
        d = np.linalg.norm(self.latents - np.asarray(z, np.float32)[None], axis=1)
        idx = np.argsort(d)[:k]
        return idx, d[idx]

    def place(self, z: np.ndarray, k: int = 3) -> np.ndarray:
        """A map position for a new code: inverse-distance mean of its nearest fonts' xy."""
        idx, d = self.nearest(z, k)
        w = 1.0 / np.maximum(d, 1e-6)
        return (self.xy[idx] * w[:, None]).sum(0) / w.sum()

    def save(self, path: str):
        extra = {} if self.thumbs is None else {"thumbs": self.thumbs.astype(np.uint8)}
        np.savez_compressed(path, latents=self.latents.astype(np.float16), xy=self.xy.astype(np.float32),
                            advance=self.advance.astype(np.float16), meta=np.array(json.dumps(self.meta)), **extra)

    @classmethod
    def load(cls, path: str) -> "StyleMap":
        with np.load(path, allow_pickle=False) as f:
            return cls(f["latents"].astype(np.float32), f["xy"].astype(np.float32),
                       f["advance"].astype(np.float32), json.loads(str(f["meta"])),
                       f["thumbs"] if "thumbs" in f.files else None)


@torch.no_grad()
def encode_split(model, split, refs: str = DEFAULT_REFS, batch: int = 64) -> np.ndarray:
    """z = μ of every font of a dataset split from the given reference characters."""
    from model.training.loop import Batcher

    cfg = model.cfg
    ref_idx = [CHARS.index(c) for c in refs]
    batcher = Batcher(split, cfg, seed=0)
    out = []
    for s in range(0, len(split), batch):
        rows = np.arange(s, min(s + batch, len(split)))
        b = batcher.batch(rows=rows, refs=ref_idx, target_chars=[0])
        mu, _ = model.encode(b["ref_images"], b["ref_types"], b["ref_args"], b["ref_chars"],
                             b["ref_lengths"], b["ref_mask"])
        out.append(mu.numpy())
    return np.concatenate(out)


def compute(checkpoint: str, data: str, split_name: str = "train", perplexity: float = 30.0) -> StyleMap:
    from sklearn.manifold import TSNE

    from model.data.corpus import load_split
    from model.nets.deepvecfont import load_checkpoint

    _, mods, _ = load_checkpoint(checkpoint)
    split = load_split(data, split_name)
    latents = encode_split(mods["main"], split)
    xy = TSNE(n_components=2, perplexity=min(perplexity, max(2.0, (len(latents) - 1) / 3)),
              init="pca", random_state=0).fit_transform(latents.astype(np.float64))
    advance = np.stack([np.asarray(split.get("advance", r)) for r in range(len(split))])
    idx = [CHARS.index(c) for c in THUMB_CHARS]
    thumbs = np.stack([np.asarray(split.get("images", r))[idx].reshape(len(idx), 32, 2, 32, 2).mean((2, 4))
                       for r in range(len(split))]).round().astype(np.uint8)
    from model.outline.fonts import display_names

    meta = []
    for f in split.fonts:
        rec = {k: f.get(k) for k in META_KEYS}
        rec.update({k: v for k, v in display_names(f).items() if k in ("family", "style", "full_name")})
        rec["license"] = (rec["license"] or "")[:120]
        meta.append(rec)
    return StyleMap(latents, xy.astype(np.float32), advance, meta, thumbs)


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m model.data.style_map")
    p.add_argument("--checkpoint", default="assets/deepvecfont.pt")
    p.add_argument("--data", default="data/corpus50")
    p.add_argument("--split", default="train")
    p.add_argument("--out", default="assets/style_map.npz")
    a = p.parse_args(argv)
    torch.set_num_threads(2)
    sm = compute(a.checkpoint, a.data, a.split)
    sm.save(a.out)
    print(f"wrote {len(sm)} fonts to {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
