"""Building the style map (``model.data.style_map.StyleMap``) from a trained checkpoint and
a dataset split: each font's z = μ from the references A B a b (``encode_split``), a 2-D
T-SNE of those codes (scikit-learn, perplexity 30, or (n − 1)/3 but at least 2 for n < 91
fonts; PCA init, seed 0), the advance widths and 32² thumbnails of A, a and g averaged down from the
split's 64² images (one advance column per character of the checkpoint, NaN where a font lacks
the glyph), the fonts' display names and metadata, and what their files say of their
metrics and style (``font_metrics``) (``compute``).
The command line is ``python -m model.cli.style_map``.
"""
from __future__ import annotations

import numpy as np
import torch
from sklearn.manifold import TSNE

from model.data.batches import DEFAULT_REFS, Batcher
from model.data.dataset import load_split
from model.data.style_map import THUMB_CHARS, StyleMap
from model.nets.deepvecfont import load_checkpoint
from model.outline import fontinfo
from model.outline.fonts import display_names, open_font
from model.outline.glyph import CHARS, GlyphError

META_KEYS = ("full_name", "family", "style", "weight_class", "italic_angle", "width_class",
             "serif_hint", "license", "row", "format")


@torch.no_grad()
def encode_split(model, split, refs: str = DEFAULT_REFS, batch: int = 64) -> np.ndarray:
    """z = μ of every font of a dataset split from the given reference characters."""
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
    _, mods, _ = load_checkpoint(checkpoint)
    split = load_split(data, split_name, mods["main"].cfg.chars)  # the checkpoint's characters
    latents = encode_split(mods["main"], split)
    xy = TSNE(n_components=2, perplexity=min(perplexity, max(2.0, (len(latents) - 1) / 3)),
              init="pca", random_state=0).fit_transform(latents.astype(np.float64))
    advance = np.stack([np.where(np.asarray(split.get("present", r), bool), np.asarray(split.get("advance", r)), np.nan)
                        for r in range(len(split))])  # NaN: the font lacks that glyph
    idx = [CHARS.index(c) for c in THUMB_CHARS]
    thumbs = np.stack([np.asarray(split.get("images", r))[idx].reshape(len(idx), 32, 2, 32, 2).mean((2, 4))
                       for r in range(len(split))]).round().astype(np.uint8)
    meta = []
    for f in split.fonts:
        rec = {k: f.get(k) for k in META_KEYS}
        rec.update({k: v for k, v in display_names(f).items() if k in ("family", "style", "full_name")})
        rec["license"] = (rec["license"] or "")[:120]
        meta.append(rec)
    return StyleMap(latents, xy.astype(np.float32), advance, meta, thumbs, metrics=font_metrics(split.fonts))


def font_metrics(fonts: list) -> np.ndarray:
    """(N, len(fontinfo.ROW_FIELDS)) what each font file says of its metrics and style, read
    from the files the dataset was built from (NaN rows for a file no longer there)."""
    rows = np.full((len(fonts), len(fontinfo.ROW_FIELDS)), np.nan, np.float32)
    for i, f in enumerate(fonts):
        try:
            faces = open_font(f["path"])
            rows[i] = fontinfo.to_row(faces[int(f.get("face", 0))].info())
        except (GlyphError, OSError, IndexError, KeyError):
            continue
    return rows
