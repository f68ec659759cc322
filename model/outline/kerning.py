"""Spacing glyph pairs by their shapes: side profiles, the visual gap of a pair, class-based
pair kerning computed from the outlines, and its OpenType feature text.

A glyph's **profiles** are, for horizontal rows every ``ROW_EM`` from ``Y0`` to ``Y1`` em,
the leftmost and rightmost ink (in em from the glyph's origin; NaN where the row has none):
the extremes of the outline's crossings with the row, curves flattened (``ProfilePen``).

The **visual gap** of a pair set side by side (the first glyph's advance plus any kerning
apart) is measured over the rows where both glyphs have ink: each row's white space between
them, capped at the narrowest row's plus a depth (an open counter, T's overhang or the space
under P's bowl counts only that deep: ``DEPTH_EM`` for the kerning, ``GAP_DEPTH_EM`` for
reports), averaged. A font's pairs of one kind (capital
then capital, capital then lowercase, …) should show about one gap; **kerning** moves each
pair ``STRENGTH`` of the way to its kind's median gap, never so far that the glyphs come
closer than ``MIN_GAP_EM`` in any row, never apart (``MAX_POSITIVE_EM``), and only where that
is worth ``MIN_UNITS``. Digits are
left to their advances (figures are set tabular). Glyphs whose kerning is the same against
every partner (within ``CLASS_UNITS``) share a class, and the pairs are written as class
pairs (``feature_text``) for fontTools' feature compiler.
"""
from __future__ import annotations

import numpy as np
from fontTools.pens.basePen import BasePen

from model.outline.charset import DIGITS, LETTERS

ROW_EM = 0.005
Y0, Y1 = -0.35, 1.0
ROWS = np.arange(Y0 + ROW_EM / 2, Y1, ROW_EM)
# calibrated on 24 kerned TrueType fonts of the corpus against their designers' kerning
# (``python -m model.cli.kerning calibrate``; docs/measurements.md)
DEPTH_EM = 0.05  # the kerning's own gap cap
STRENGTH = 0.5
GAP_DEPTH_EM = 0.08  # the cap of the visual gap that reports measure
MIN_GAP_EM = 0.02
MIN_UNITS = 10
MAX_NEGATIVE_EM = 0.2
MAX_POSITIVE_EM = 0.0  # designers open pairs up rarely; computed positive kerning made pairs worse
CLASS_UNITS = 6
CURVE_STEPS = 12
LANGUAGES = "languagesystem DFLT dflt;\nlanguagesystem latn dflt;\n"


class ProfilePen(BasePen):
    """Collects an outline's edges, curves flattened into ``CURVE_STEPS`` lines, in the
    units it is drawn in (scaled by ``scale``)."""

    def __init__(self, glyph_set=None, scale: float = 1.0):
        super().__init__(glyph_set)
        self.scale = scale
        self.edges = []
        self._start = self._last = None

    def _moveTo(self, pt):
        self._start = self._last = pt

    def _lineTo(self, pt):
        self.edges.append((*self._last, *pt))
        self._last = pt

    def _curveToOne(self, p1, p2, p3):
        p0 = self._last
        for t in np.linspace(0, 1, CURVE_STEPS + 1)[1:]:
            u = 1 - t
            pt = tuple(u ** 3 * a + 3 * u * u * t * b + 3 * u * t * t * c + t ** 3 * d
                       for a, b, c, d in zip(p0, p1, p2, p3))
            self._lineTo(pt)

    def _qCurveToOne(self, p1, p2):
        p0 = self._last
        for t in np.linspace(0, 1, CURVE_STEPS + 1)[1:]:
            u = 1 - t
            self._lineTo(tuple(u * u * a + 2 * u * t * b + t * t * c for a, b, c in zip(p0, p1, p2)))

    def _closePath(self):
        if self._last is not None and self._start is not None and self._last != self._start:
            self._lineTo(self._start)
        self._start = self._last = None

    _endPath = _closePath

    def profiles(self):
        """(left, right) over ``ROWS`` in the drawn units × scale; NaN where a row has no ink."""
        if not self.edges:
            nan = np.full(len(ROWS), np.nan)
            return nan, nan.copy()
        e = np.asarray(self.edges, np.float64) * self.scale
        x0, y0, x1, y1 = (e[:, i:i + 1] for i in range(4))
        lo, hi = np.minimum(y0, y1), np.maximum(y0, y1)
        y = ROWS[None, :]
        hit = (lo <= y) & (y < hi)
        with np.errstate(divide="ignore", invalid="ignore"):
            x = np.where(hit, x0 + (y - y0) * (x1 - x0) / np.where(hi > lo, y1 - y0, 1.0), np.nan)
        left = np.where(hit.any(0), np.nanmin(np.where(hit, x, np.inf), 0), np.nan)
        right = np.where(hit.any(0), np.nanmax(np.where(hit, x, -np.inf), 0), np.nan)
        return left, right


def group_of(char: str) -> str:
    """The kind of a character for spacing: capital, lowercase, figure, mark."""
    if char in LETTERS:
        return "upper" if char.isupper() else "lower"
    return "figure" if char in DIGITS else "mark"


def visual_gaps(right_room: np.ndarray, left: np.ndarray, depth: float = DEPTH_EM) -> tuple:
    """Visual gaps of every pair (a, b): ``right_room[a]`` = a's advance minus its right
    profile (n × rows), ``left[b]`` b's left profile. → (gap n × n, narrowest n × n), NaN
    where the two share no row of ink."""
    g = right_room[:, None, :] + left[None, :, :]  # (n, n, rows)
    both = ~np.isnan(g)
    narrow = np.where(both.any(2), np.nanmin(np.where(both, g, np.inf), 2), np.nan)
    capped = np.minimum(g, narrow[:, :, None] + depth)
    with np.errstate(invalid="ignore"):
        gap = np.where(both.any(2), np.nansum(np.where(both, capped, 0), 2) / np.maximum(both.sum(2), 1), np.nan)
    return gap, narrow


def pair_gap(profile_a, advance_a: float, profile_b, kern: float = 0.0, depth: float = GAP_DEPTH_EM) -> float:
    """The visual gap (em) of one pair: a's (left, right) profiles and advance, b's profiles."""
    gap, _ = visual_gaps((advance_a - profile_a[1])[None] + kern, profile_b[0][None], depth)
    return float(gap[0, 0])


def compute(profiles: dict, advances: dict, upm: int, strength: float = STRENGTH, depth: float = DEPTH_EM) -> dict:
    """{(a, b): units} for the characters of ``profiles`` (char → (left, right) in em) with
    ``advances`` (char → em): the kerning of the module docstring."""
    chars = [c for c in profiles if group_of(c) != "figure" and not np.isnan(profiles[c][0]).all()]
    if len(chars) < 2:
        return {}
    room = np.stack([advances[c] - profiles[c][1] for c in chars])
    left = np.stack([profiles[c][0] for c in chars])
    gap, narrow = visual_gaps(room, left, depth)
    groups = np.asarray([group_of(c) for c in chars])
    target = np.full_like(gap, np.nan)
    for ga in set(groups):
        for gb in set(groups):
            block = np.ix_(groups == ga, groups == gb)
            vals = gap[block]
            if np.isfinite(vals).any():
                target[block] = np.nanmedian(vals)
    kern = strength * (target - gap)
    kern = np.clip(kern, -MAX_NEGATIVE_EM, MAX_POSITIVE_EM)
    kern = np.maximum(kern, np.minimum(0.0, MIN_GAP_EM - narrow))  # never closer than MIN_GAP_EM
    units = np.round(np.nan_to_num(kern) * upm).astype(int)
    return {(a, b): int(units[i, j]) for i, a in enumerate(chars) for j, b in enumerate(chars)
            if abs(units[i, j]) >= MIN_UNITS}


def inherit(pairs: dict, bases: dict, profiles: dict, advances: dict, upm: int) -> dict:
    """``pairs`` with every composite (``bases``: char → the base it is built on) kerned as its
    base is, against every partner and composite alike, but never so far that the pair comes
    closer than ``MIN_GAP_EM`` in a row where both have ink (an accent over an overhang)."""
    if not bases or not pairs:
        return pairs
    chars = [c for c in profiles if group_of(bases.get(c, c)) != "figure" and not np.isnan(profiles[c][0]).all()]
    index = {c: i for i, c in enumerate(chars)}
    room = np.stack([advances[c] - profiles[c][1] for c in chars])
    left = np.stack([profiles[c][0] for c in chars])
    new = [c for c in chars if c in bases]
    out = dict(pairs)
    for rows, cols in (([index[c] for c in new], list(range(len(chars)))),
                       (list(range(len(chars))), [index[c] for c in new])):
        if not rows or not cols:
            continue
        g = room[rows][:, None, :] + left[cols][None, :, :]
        narrow = np.where(np.isnan(g), np.inf, g).min(2)  # the pair's narrowest row (inf: no shared row)
        floor = np.minimum(0.0, MIN_GAP_EM - narrow) * upm
        for i, r in enumerate(rows):
            a = chars[r]
            for j, k in enumerate(cols):
                b = chars[k]
                v = pairs.get((bases.get(a, a), bases.get(b, b)), 0)
                if v and (a in bases or b in bases):
                    v = int(round(max(v, floor[i, j])))
                    if abs(v) >= MIN_UNITS:
                        out[(a, b)] = v
    return out


def _classes(pairs: dict, chars: list, side: int) -> list:
    """Chars grouped so that members kern alike (within ``CLASS_UNITS``) against every partner."""
    partners = sorted({p[1 - side] for p in pairs})
    rows = {c: np.asarray([pairs.get((c, o) if side == 0 else (o, c), 0) for o in partners]) for c in chars}
    classes = []
    for c in chars:
        for cl in classes:
            if np.abs(rows[cl[0]] - rows[c]).max(initial=0) <= CLASS_UNITS:
                cl.append(c)
                break
        else:
            classes.append([c])
    return classes


def class_pairs(pairs: dict) -> tuple:
    """(left classes, right classes, {(left index, right index): units}) for ``pairs``; a
    class pair's value is its members' mean, kept where it is worth ``MIN_UNITS``."""
    firsts = sorted({a for a, _ in pairs})
    seconds = sorted({b for _, b in pairs})
    lefts, rights = _classes(pairs, firsts, 0), _classes(pairs, seconds, 1)
    values = {}
    for i, lc in enumerate(lefts):
        for j, rc in enumerate(rights):
            v = int(round(np.mean([pairs.get((a, b), 0) for a in lc for b in rc])))
            if abs(v) >= MIN_UNITS:
                values[(i, j)] = v
    return lefts, rights, values


def feature_text(pairs: dict, glyph_name) -> str:
    """The ``kern`` feature (class pairs, OpenType's PairPos format 2) in feature-file syntax;
    ``glyph_name``: char → the font's glyph name. Empty when there is nothing to kern."""
    if not pairs:
        return ""
    lefts, rights, values = class_pairs(pairs)
    if not values:
        return ""
    lines = [LANGUAGES.strip()]
    for prefix, classes in (("L", lefts), ("R", rights)):
        for i, cl in enumerate(classes):
            lines.append(f"@{prefix}{i} = [{' '.join(glyph_name(c) for c in cl)}];")
    lines.append("feature kern {")
    lines += [f"    pos @L{i} @R{j} {v};" for (i, j), v in sorted(values.items())]
    lines.append("} kern;")
    return "\n".join(lines) + "\n"


def kerned_value(classes: tuple, a: str, b: str) -> int:
    """What class pairs (``class_pairs``' result) give the pair (a, b), in units (0 when none)."""
    lefts, rights, values = classes
    i = next((k for k, cl in enumerate(lefts) if a in cl), None)
    j = next((k for k, cl in enumerate(rights) if b in cl), None)
    return values.get((i, j), 0) if i is not None and j is not None else 0
