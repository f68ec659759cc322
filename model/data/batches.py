"""Training batches from a memory-mapped split: the one owner of how references and targets are drawn.

``Batcher(split, cfg, rows=None, seed=0)`` reads fonts from a split written by
``model.data.corpus`` (``load_split``) and draws batches as dicts of tensors:

- ``ref_*`` (``images``, ``types``, ``args``, ``chars``, ``lengths``, ``mask``): per font
  two random upper-case and two random lower-case references (``cfg.n_refs`` in all), or,
  with probability ``cfg.random_ref_prob``, 1–8 random characters (the mask marks the ones
  present);
- ``tgt_*`` (``images``, ``types``, ``args``, ``chars``, ``lengths``): ``cfg.targets``
  random target characters per font.

The character slots are the split's (``load_split(..., chars)``), the first of ``cfg.chars``. Targets
and random references are drawn only from the glyphs a font has (``present``): a font
without digits is trained on its letters, so the losses never see a missing target.
Images are scaled from the split's bytes to [0, 1]; all glyphs of a font are read once per
batch row. ``batch(rows=..., refs=..., target_chars=...)`` fixes any of the random
choices (validation, evaluation, the style map); ``DEFAULT_REFS`` (A B a b, the paper's
references) are the fixed ones they use.
"""
from __future__ import annotations

import numpy as np
import torch

from model.nets.deepvecfont import Config
from model.outline.glyph import END

DEFAULT_REFS = "ABab"
UPPER = list(range(26))
LOWER = list(range(26, 52))


class Batcher:
    """Draws training batches from a memory-mapped split. Per font: references (two random
    upper + two random lower, or with ``random_ref_prob`` 1–8 random characters) and
    ``targets`` random target characters, all 52 glyphs of the font read once."""

    def __init__(self, split, cfg: Config, rows=None, seed: int = 0):
        if not cfg.chars.startswith(split.chars):
            raise ValueError(f"the split's {len(split.chars)} characters are not the first of the model's "
                             f"{cfg.n_chars}: load it with load_split(..., chars=cfg.chars)")
        self.split, self.cfg = split, cfg
        self.rows = np.arange(len(split)) if rows is None else np.asarray(rows)
        self.rng = np.random.default_rng(seed)

    def font(self, row):
        shard, j = self.split.locate(int(row))
        return (np.asarray(shard["types"][j]), np.asarray(shard["args"][j]),
                np.asarray(shard["lengths"][j]), np.asarray(shard["images"][j]),
                np.flatnonzero(shard["present"][j]))

    def choose_refs(self, present):
        cfg = self.cfg
        if self.rng.random() < cfg.random_ref_prob:
            n = int(self.rng.integers(1, 9))
            return list(self.rng.choice(present, n, replace=False))
        half = cfg.n_refs // 2
        return list(self.rng.choice(UPPER, half, replace=False)) + \
            list(self.rng.choice(LOWER, cfg.n_refs - half, replace=False))

    def batch(self, n_fonts=None, targets=None, refs=None, rows=None, target_chars=None):
        cfg = self.cfg
        n_fonts = n_fonts or cfg.batch_fonts
        K = len(target_chars) if target_chars is not None else (targets or cfg.targets)
        rows = rows if rows is not None else self.rng.choice(self.rows, n_fonts, replace=len(self.rows) < n_fonts)
        fonts = [self.font(row) for row in rows]
        ref_lists = [list(refs) if refs is not None else self.choose_refs(f[4]) for f in fonts]
        R = max(len(r) for r in ref_lists)
        B, T, S = len(rows), cfg.rows, cfg.image_size
        out = {
            "ref_images": np.zeros((B, R, S, S), np.float32), "ref_types": np.full((B, R, T), END, np.int64),
            "ref_args": np.zeros((B, R, T, 6), np.float32), "ref_chars": np.zeros((B, R), np.int64),
            "ref_lengths": np.zeros((B, R), np.int64), "ref_mask": np.zeros((B, R), bool),
            "tgt_images": np.zeros((B, K, S, S), np.float32), "tgt_types": np.zeros((B, K, T), np.int64),
            "tgt_args": np.zeros((B, K, T, 6), np.float32), "tgt_chars": np.zeros((B, K), np.int64),
            "tgt_lengths": np.zeros((B, K), np.int64),
        }
        for b, ((types, args, lengths, images, present), rl) in enumerate(zip(fonts, ref_lists)):
            for r, c in enumerate(rl):
                out["ref_images"][b, r] = images[c] / 255.0
                out["ref_types"][b, r], out["ref_args"][b, r] = types[c], args[c]
                out["ref_chars"][b, r], out["ref_lengths"][b, r], out["ref_mask"][b, r] = c, lengths[c], True
            tc = target_chars if target_chars is not None else self.rng.choice(present, K, replace=False)
            for k, c in enumerate(tc):
                out["tgt_images"][b, k] = images[c] / 255.0
                out["tgt_types"][b, k], out["tgt_args"][b, k] = types[c], args[c]
                out["tgt_chars"][b, k], out["tgt_lengths"][b, k] = c, lengths[c]
        return {k: torch.from_numpy(v) for k, v in out.items()}
