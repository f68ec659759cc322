"""Validation during training: fixed batches of the test split and Table 3's columns on them,
per group of characters.

``make_val_batches(split, cfg, n_fonts)`` → {group: batches}: for the letters, the first
``n_fonts`` fonts of the split with A B a b (``model.data.batches.DEFAULT_REFS``) as
references and 8 fixed other targets per font, spread evenly over the remaining 48 letters,
in batches of 16 fonts; where ``cfg.chars`` holds them, the same for 4 fixed digits, 4
punctuation marks, 4 symbols (@ % # €) and 4 spacing accents (´ ¨ ˆ ˜), on the first ``n_fonts``
fonts that have them. The same batches at
every validation and after a resume. ``validate(kind, module, ndr, batches, cfg, device)``:
per group the mean over its batches of image L1, MDN loss, command CE, KL and, with a
rasterizer, its loss (main), image L1 (ndr) and the 256² image L1 (sr); the letters' columns
keep their plain names (``l1``, ``mdn`` …, comparable with every earlier run), the others are
prefixed (``digits_l1``, ``punctuation_mdn`` …).
"""
from __future__ import annotations

import numpy as np
import torch
import torch.nn.functional as F

from model.data.batches import DEFAULT_REFS, Batcher
from model.outline.charset import LETTERS
from model.training.losses import ndr_loss, render_targets, to_device

# where the checkpoint draws them: 4 each of the digits, the punctuation, and of the wider set's
# symbols and spacing accents (the marks composites are built of)
GROUP_TARGETS = {"digits": "0258", "punctuation": ".,?&", "symbols": "@%#\u20ac", "marks": "\u00b4\u00a8\u02c6\u02dc"}


def _batches(batcher, rows, refs, targets):
    return [batcher.batch(rows=rows[s:s + 16], refs=refs, target_chars=targets) for s in range(0, len(rows), 16)]


def make_val_batches(split, cfg, n_fonts) -> dict:
    """Fixed validation batches per group: A B a b as references; 8 fixed other letters, and
    4 of each other group (``GROUP_TARGETS``) where the model draws them."""
    batcher = Batcher(split, cfg, seed=1234)
    refs = [cfg.chars.index(c) for c in DEFAULT_REFS]
    others = [i for i in range(len(LETTERS)) if i not in refs]
    letters = [others[i] for i in np.linspace(0, len(others) - 1, 8).astype(int)]
    out = {"letters": _batches(batcher, np.arange(min(n_fonts, len(split))), refs, letters)}
    for group, chars in GROUP_TARGETS.items():
        if not all(c in cfg.chars for c in chars):
            continue
        targets = [cfg.chars.index(c) for c in chars]
        rows = [r for r in range(len(split)) if np.asarray(split.get("present", r))[targets].all()][:n_fonts]
        if rows:
            out[group] = _batches(batcher, np.asarray(rows), refs, targets)
    return out


@torch.no_grad()
def validate(kind, module, ndr, batches, cfg, device) -> dict:
    """Table 3's columns on the test split, per group: image L1, MDN loss, command CE
    (main); image L1 (ndr, sr). The letters' columns unprefixed."""
    out = {}
    for group, group_batches in batches.items():
        prefix = "" if group == "letters" else f"{group}_"
        out.update({prefix + k: v for k, v in _validate_group(kind, module, ndr, group_batches, cfg, device).items()})
    return out


def _validate_group(kind, module, ndr, batches, cfg, device) -> dict:
    module.eval()
    sums, n = {}, 0
    for batch in batches:
        if kind == "sr":
            target256 = render_targets(batch).to(device)
            b = to_device(batch, device)
            pred = module(b["tgt_images"].flatten(0, 1))
            vals = {"l1_256": F.l1_loss(pred, target256)}
        else:
            b = to_device(batch, device)
            if kind == "main":
                ls = module(b, ndr, None, sample_z=False)
                vals = {k: ls[k] for k in ("l1", "mdn", "ce", "kl") if k in ls}
                if "ras" in ls:
                    vals["ras"] = ls["ras"]
            else:
                vals = {"l1": ndr_loss(module, b, cfg)["l1"]}
        for k, v in vals.items():
            sums[k] = sums.get(k, 0.0) + float(v)
        n += 1
    return {k: round(v / max(n, 1), 5) for k, v in sums.items()}
