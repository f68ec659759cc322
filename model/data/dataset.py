"""A built dataset, read back: ``index.json`` and the memory-mapped shards of each split.

A dataset folder holds ``index.json`` (per font: where it came from, its names, licence and
metadata, its split and row; the build summary; the character set; argument statistics)
and, per split, shards of at most ``SHARD_FONTS`` fonts as plain ``.npy`` arrays that
``np.load(..., mmap_mode='r')`` maps without reading. With C characters (``index["chars"]``):

    types   int8    (n, C, T+1)      command types (MOVE, LINE, CURVE, END)
    args    float32 (n, C, T+1, 6)   relative arguments
    pos     float32 (n, C, T+1, 2)   absolute end points
    lengths int16   (n, C)           commands per glyph (0 where the glyph is missing)
    advance float32 (n, C)           advance widths in em
    present bool    (n, C)           the font has this glyph (the letters always)
    images  uint8   (n, C, S, S)     coverage · 255 at the image size (blank where missing)

Datasets of version 1 have the 52 letters only and no ``present`` array (all present).
A reader asks for the characters it was made for (``load_split(..., chars=CHARS)``): the set
must be a prefix of the dataset's (the letters always are), and the arrays are sliced views
of the maps, so nothing is read until used.
"""
from __future__ import annotations

import json
import os
from dataclasses import dataclass

import numpy as np

from model.outline.charset import LETTERS

SHARD_FONTS = 1024
ARRAYS = ("types", "args", "pos", "lengths", "advance", "images")


@dataclass
class Split:
    """One split of a dataset, memory-mapped; ``chars`` are the characters of its arrays."""

    root: str
    name: str
    fonts: list  # index entries of this split, ordered by row
    shards: list  # per shard, a dict of memory-mapped arrays (sliced to ``chars``)
    chars: str

    def __len__(self):
        return len(self.fonts)

    def locate(self, row: int):
        entry = self.fonts[row]
        return self.shards[int(entry["shard"].rsplit("-", 1)[1])], entry["shard_row"]

    def get(self, key: str, row: int):
        shard, j = self.locate(row)
        return shard[key][j]


def load_index(root: str) -> dict:
    path = os.path.join(root, "index.json")
    if not os.path.exists(path):
        raise FileNotFoundError(f"{root}: no index.json (not a dataset folder; build one with "
                                "'python -m model.data build')")
    with open(path) as f:
        return json.load(f)


def _prefix(index: dict, chars: str | None) -> str:
    have = index.get("chars") or ""
    if chars is None:
        return have
    chars = str(chars)
    if not have.startswith(chars):
        raise ValueError(f"the dataset's characters ({len(have)}) do not start with the "
                         f"{len(chars)} asked for")
    return chars


def load_split(root: str, name: str, chars: str | None = LETTERS) -> Split:
    """The split ``name`` ('train' or 'test'); ``chars`` (a prefix of the dataset's set;
    default: the 52 letters, None: all of it) selects the character slots the arrays show."""
    index = load_index(root)
    chars = _prefix(index, chars)
    k = len(chars)
    fonts = sorted((f for f in index["fonts"] if f["split"] == name), key=lambda f: f["row"])
    shards = []
    for d in sorted({f["shard"] for f in fonts}):
        full = os.path.join(root, d)
        maps = {key: np.load(os.path.join(full, f"{key}.npy"), mmap_mode="r")[:, :k] for key in ARRAYS}
        present = os.path.join(full, "present.npy")
        maps["present"] = (np.load(present, mmap_mode="r")[:, :k] if os.path.exists(present)
                           else np.ones(maps["lengths"].shape, bool))
        shards.append(maps)
    return Split(root, name, fonts, shards, chars)
