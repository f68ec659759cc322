"""The training fonts' own outlines, shipped compactly, for the "nearest fonts" candidates.

Refining the most similar existing font (paper §4.9) needs the outlines of every training
font. The dataset shards hold them as float tensors (~90 MB for the letters); the asset
keeps only what decoding needs:

- ``types``: uint8, one per drawing command (MOVE, LINE, CURVE), glyph after glyph;
- ``coords_zz``: uint8 (2, points), the absolute points of those commands (1 for a move or
  line, 3 for a curve) quantised to 1/``SCALE`` of the canvas (1/1024: a quarter pixel at
  256², 1.2 units of a 1000-unit em), delta-coded along the stream, x plane then y plane,
  each delta zigzag-coded (0, −1, 1, −2, … → 0, 1, 2, 3, …) into one byte; the 7 % that do not
  fit are ``ESCAPE`` there and follow in order in ``coords_escape`` (int16). zlib squeezes
  this layout to 18.8 MB where the same deltas as int16 planes (``coords_xy``, still read)
  took 22.6;
- ``glyph_commands``: uint16, each glyph's command count (font-major, ``len(chars)`` per
  font); the glyphs' offsets into both streams follow from it and from ``types``;
- ``rows``: the training-split row of each font (the style map's ``meta[i]["row"]``), and
  ``names``, its full name (a style map from another dataset is refused by name);
- ``chars``: the characters packed, in slot order (any set the dataset holds, by default
  all of it), and ``present`` (fonts, chars): whether the font has that glyph; a glyph the
  font lacks is stored empty (no commands) and flagged here. Assets packed before the
  wider character set have neither: their characters are the 52 letters, all present;
- ``char_commands``: the mean command count per character over the fonts that have it
  (0 where none does), for command budgets.

    python -m model.cli.nearest pack --data DIR [--split train] [--out assets/nearest_outlines.npz]
"""
from __future__ import annotations

import os
import sys

import numpy as np
from tqdm import tqdm

from model import DEFAULT_NEAREST
from model.data.dataset import load_split
from model.outline.charset import LETTERS
from model.outline.fonts import display_names, usable_name
from model.outline.glyph import CURVE, END, LINE, MOVE, OutlinePen

DEFAULT_PATH = DEFAULT_NEAREST
SCALE = 1024.0  # quantisation steps per canvas side (1/4 px at 256²)
OLD_SCALE = 4096.0  # assets packed before the compact format: ``coords`` (points, 2) at 1/4096
ESCAPE = 255  # a zigzag-coded delta too large for a byte


def _glyph_points(t, a, p, n: int) -> list:
    """The absolute points of a glyph's first ``n`` commands (handles before end points)."""
    pts, prev = [], np.zeros(2)
    for i in range(n):
        if t[i] == CURVE:
            pts += [prev + a[i, 0:2], prev + a[i, 2:4]]
        pts.append(p[i])
        prev = p[i]
    return pts


def pack(data: str, out: str, split_name: str = "train", progress: bool = True, chars: str | None = None) -> dict:
    """Pack a dataset split's outlines at ``out``. ``chars``: a prefix of the dataset's
    character set (``model.data.dataset.load_split``); None packs all of it."""
    split = load_split(data, split_name, chars)
    chars = split.chars
    types_out, pts_out, cmd_start = [], [], [0]
    counts = np.zeros((len(split), len(chars)), np.int32)
    present = np.zeros((len(split), len(chars)), bool)
    for row in tqdm(range(len(split)), desc="packing", disable=not progress, file=sys.stderr):
        shard, j = split.locate(row)
        T, A, P = np.asarray(shard["types"][j]), np.asarray(shard["args"][j], np.float64), \
            np.asarray(shard["pos"][j], np.float64)
        present[row] = np.asarray(shard["present"][j], bool)
        for c in range(len(chars)):
            t = T[c]
            n = 0 if not present[row, c] else int(np.argmax(t == END)) if (t == END).any() else len(t)
            counts[row, c] = n
            pts_out += _glyph_points(t, A[c], P[c], n)
            types_out.append(t[:n].astype(np.uint8))
            cmd_start.append(cmd_start[-1] + n)
    q = np.round(np.asarray(pts_out).reshape(-1, 2) * SCALE).astype(np.int64)
    delta = np.diff(q, axis=0, prepend=np.zeros((1, 2), np.int64))
    if len(delta) and np.abs(delta).max() >= 2 ** 15:
        raise ValueError(f"coordinates out of the int16 delta range ({np.abs(delta).max() / SCALE:.2f} canvas)")
    have = present.sum(0)
    zz, escape = zigzag_bytes(np.ascontiguousarray(delta.T))
    arrays = {
        "types": np.concatenate(types_out) if types_out else np.zeros(0, np.uint8),
        "coords_zz": zz,
        "coords_escape": escape,
        "glyph_commands": np.diff(np.asarray(cmd_start, np.int64)).astype(np.uint16),
        "rows": np.asarray([f["row"] for f in split.fonts], np.int32),
        "names": np.asarray([display_names(f)["full_name"] for f in split.fonts], dtype=str),
        "chars": np.asarray(chars),
        "present": present,
        "char_commands": (counts.sum(0) / np.maximum(have, 1)).astype(np.float32),
    }
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    np.savez_compressed(out, **arrays)
    return {"fonts": len(split), "chars": len(chars), "glyphs": int(present.sum()), "bytes": os.path.getsize(out)}


def zigzag_bytes(delta: np.ndarray) -> tuple:
    """Signed deltas → (uint8 zigzag codes, ``ESCAPE`` where one does not fit; the int16
    deltas of those, in order)."""
    d = delta.astype(np.int64)
    zz = (d << 1) ^ (d >> 63)
    fits = zz < ESCAPE
    return np.where(fits, zz, ESCAPE).astype(np.uint8), d[~fits].astype(np.int16)


def from_zigzag(zz: np.ndarray, escape: np.ndarray) -> np.ndarray:
    """The inverse of ``zigzag_bytes``: int64 deltas of ``zz``'s shape."""
    z = zz.astype(np.int64)
    d = (z >> 1) ^ -(z & 1)
    far = zz == ESCAPE
    if int(far.sum()) != len(escape):
        raise ValueError("the asset's escaped coordinates do not match their codes")
    d[far] = escape
    return d


class NearestOutlines:
    """Read side of the asset: ``outline(row, char)`` → the training font's outline.

    ``chars`` are the characters packed; ``holds(char)``: whether any font of the asset
    has that glyph (the nearest-font source offers no candidate for the others);
    ``has(row, char)``: whether one font has it."""

    def __init__(self, arrays: dict):
        self.types = arrays["types"]
        if "coords_zz" in arrays or "coords_xy" in arrays:  # the compact formats
            delta = from_zigzag(arrays["coords_zz"], arrays["coords_escape"]) if "coords_zz" in arrays \
                else arrays["coords_xy"].astype(np.int64)
            self.points = np.cumsum(delta.T, axis=0) / SCALE
            self.cmd_start = np.concatenate([[0], np.cumsum(arrays["glyph_commands"].astype(np.int64))])
            per_command = np.where(self.types == CURVE, 3, 1)
            ends = np.concatenate([[0], np.cumsum(per_command)])
            self.pt_start = ends[self.cmd_start]
        else:  # assets packed before it
            self.points = np.cumsum(arrays["coords"].astype(np.int64), axis=0) / OLD_SCALE
            self.cmd_start = arrays["cmd_start"]
            self.pt_start = arrays["pt_start"]
        self.row_index = {int(r): i for i, r in enumerate(arrays["rows"])}
        self.names = [str(n) for n in arrays["names"]]
        self.chars = str(arrays["chars"]) if "chars" in arrays else LETTERS
        self.slot = {c: i for i, c in enumerate(self.chars)}
        self.present = np.asarray(arrays["present"], bool) if "present" in arrays else \
            np.ones((len(self.names), len(self.chars)), bool)
        self.char_commands = arrays["char_commands"]
        if len(self.cmd_start) != len(self.names) * len(self.chars) + 1 or self.present.shape != \
                (len(self.names), len(self.chars)) or len(self.char_commands) != len(self.chars):
            raise ValueError("the asset's glyph offsets, fonts and characters do not agree")

    @classmethod
    def load(cls, path: str = DEFAULT_PATH) -> "NearestOutlines":
        with np.load(path, allow_pickle=False) as f:
            return cls({k: f[k] for k in f.files})

    def __len__(self):
        return len(self.row_index)

    def matches(self, meta: list) -> bool:
        """Whether a style map's fonts (their rows and names) are the ones packed here."""
        def same(m):
            if int(m["row"]) not in self.row_index:
                return False
            mine = self.names[self.row_index[int(m["row"])]]
            # an unusable name here (an asset packed before names were repaired, e.g. '.\x7f')
            # is one the style map shows repaired (model.outline.fonts.display_names)
            return mine == (m.get("full_name") or "") or not usable_name(mine)
        return all(same(m) for m in meta)

    def holds(self, char: str) -> bool:
        """Whether any font of the asset has a glyph for ``char``."""
        return char in self.slot and bool(self.present[:, self.slot[char]].any())

    def has(self, row: int, char: str) -> bool:
        """Whether the training font of dataset row ``row`` has a glyph for ``char``."""
        return char in self.slot and bool(self.present[self.row_index[int(row)], self.slot[char]])

    def typical(self, char: str) -> float:
        """The mean command count of ``char`` over the fonts that have it (0 if none does)."""
        return float(self.char_commands[self.slot[char]])

    def counts(self, row: int, chars: str | None = None) -> np.ndarray:
        """Command counts of one training font's glyphs of ``chars`` (default: all packed;
        0 for a glyph it lacks)."""
        n = len(self.chars)
        g = self.row_index[int(row)] * n
        mine = np.diff(self.cmd_start[g:g + n + 1])
        return mine if chars is None else mine[[self.slot[c] for c in chars]]

    def outline(self, row: int, char: str):
        """The outline of ``char`` in the font of dataset row ``row`` ([] where it lacks it)."""
        g = self.row_index[int(row)] * len(self.chars) + self.slot[char]
        types = self.types[self.cmd_start[g]:self.cmd_start[g + 1]].tolist()
        pts = [tuple(p) for p in self.points[self.pt_start[g]:self.pt_start[g + 1]].tolist()]
        pen = OutlinePen()
        k = 0
        opened = False
        for t in types:
            if t == MOVE:
                if opened:
                    pen.closePath()
                pen.moveTo(pts[k])
                opened = True
                k += 1
            elif t == LINE:
                pen.lineTo(pts[k])
                k += 1
            else:
                pen.curveTo(pts[k], pts[k + 1], pts[k + 2])
                k += 3
        if opened:
            pen.closePath()
        return pen.outline()
