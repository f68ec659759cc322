"""Twins: fonts that are the same design under different family names, kept on one side of
the train/test split.

Two fonts are twins when their reference letters A B a b, rendered at 64², are within mean
L1 ``TWIN_L1`` = 0.01 of each other (the threshold the evaluation uses: below it a test
font is, to the eye, a training font). Splitting by family alone leaves twins across the
split (42 of 100 test fonts of the Debian-only corpus had one), which makes the test split
easy. ``groups`` joins fonts that share a family key or are twins (union–find), and the
builder sends each group to one side.

Finding all pairs below the threshold among n fonts is done in blocks with a matrix
product: since coverage lies in [0, 1], |d|² ≤ |d| per pixel, so mean squared difference
≤ mean L1 and every twin pair passes a squared-distance filter at the same threshold; only
the pairs that pass are measured in L1.
"""
from __future__ import annotations

import numpy as np
import torch

TWIN_L1 = 0.01
TWIN_CHARS = "ABab"
BLOCK = 1024


def twin_pairs(images: np.ndarray, threshold: float = TWIN_L1) -> list[tuple[int, int, float]]:
    """(i, j, L1) for every pair i < j whose images (n, k, S, S) uint8 or float in [0, 1]
    differ by mean L1 below ``threshold``."""
    n = len(images)
    if n < 2:
        return []
    x = torch.from_numpy(np.ascontiguousarray(images).reshape(n, -1)).float()
    if images.dtype == np.uint8:
        x /= 255.0
    d = x.shape[1]
    sq = (x * x).sum(1)
    out = []
    for a in range(0, n, BLOCK):
        xa = x[a:a + BLOCK]
        for b in range(a, n, BLOCK):
            xb = x[b:b + BLOCK]
            msq = (sq[a:a + BLOCK, None] + sq[None, b:b + BLOCK] - 2 * xa @ xb.T) / d
            ii, jj = torch.nonzero(msq < threshold + 1e-6, as_tuple=True)
            keep = (ii + a) < (jj + b)
            for i, j in zip((ii[keep] + a).tolist(), (jj[keep] + b).tolist()):
                l1 = float((x[i] - x[j]).abs().mean())
                if l1 < threshold:
                    out.append((i, j, l1))
    return out


class _UnionFind:
    def __init__(self, n: int):
        self.parent = list(range(n))

    def find(self, i: int) -> int:
        while self.parent[i] != i:
            self.parent[i] = self.parent[self.parent[i]]
            i = self.parent[i]
        return i

    def union(self, i: int, j: int):
        ri, rj = self.find(i), self.find(j)
        if ri != rj:
            self.parent[max(ri, rj)] = min(ri, rj)


def groups(keys: list[str], pairs) -> list[int]:
    """A group id per font: fonts with the same key (family) or joined by a twin pair share
    one."""
    uf = _UnionFind(len(keys))
    first = {}
    for i, k in enumerate(keys):
        if k in first:
            uf.union(first[k], i)
        else:
            first[k] = i
    for i, j, *_ in pairs:
        uf.union(i, j)
    return [uf.find(i) for i in range(len(keys))]


def across(pairs, sides: list[str]) -> int:
    """How many twin pairs have their fonts on different sides."""
    return sum(sides[i] != sides[j] for i, j, *_ in pairs)
