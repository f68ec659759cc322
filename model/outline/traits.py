"""A font's style traits, measured from the ink of its letters (issue 28, the app's named sliders).

Every trait is a function of a dict char → outline (canvas outlines, ``model.outline.glyph``:
canvas 0…1, y down, 1.2 em tall, the baseline 0.9 em below the top). The letters are rendered
with ``render_outlines`` (coverage, ink = 1) at ``SIZE``² and measured in em; a letter that is
missing or draws nothing is left out, and a trait none of its letters can give is NaN.

- ``x_height``: the top of the ink of the flat-topped lowercase (x z v w y u), median;
- ``cap_height``: the same of the flat-topped capitals (H E F I K L T Z);
- ``stem``: the vertical stem width, the horizontal ink run through the middle of the stem of
  l and I at mid-height and of H's stems at a quarter of its height (below the crossbar), median;
- ``thickness``: the horizontal strokes' thickness, the vertical ink run at the middle column
  through the top and the bottom of o, H's crossbar and e's bar, median;
- ``contrast``: stem / thickness;
- ``slant``: degrees, positive leaning right: the stems of l, I (their middle 60 %, each row's
  stem centre) and of d, b, h above the x-height (each row's right edge of the stem: their top
  serif's flag is on the left), fitted with a line, median of the letters' angles;
- ``serif``: 0…1, how much wider than the stem the foot and the top of I, l and the foot of i
  are (a foot ``SERIF_FULL`` times the stem or more scores 1; as wide as the stem, 0), mean;
- ``weight``: the stem width over the x-height;
- ``darkness``: the letters' mean ink coverage of their ink box;
- ``width``: the ink width of ordinary lowercase letters (a b c d e g h k n o p q s u v x y z)
  over the x-height, each letter's the median over the rows of its x-height band of its ink's
  extent across the row (a shear keeps it, so oblique letters are not wider), mean.

Horizontal distances are measured along rows and vertical along columns, with the coverage of
the edge pixels counted (a run's width is the sum of its coverage), so 1/``SIZE`` of the canvas
is not the resolution. ``measure`` gives them all from one rendering of the letters
(``Letters``); each trait function takes either the dict or a ``Letters``.
"""
from __future__ import annotations

import math

import numpy as np

from model.outline.glyph import CANVAS_EM, TOP_EM, render_outlines

SIZE = 512  # the side the letters are measured at (0.0023 em per pixel)
INK = 0.02  # coverage above which a pixel is ink
SERIF_FULL = 2.0  # a foot or top this many stems wide is a full serif
END_EM = 0.06  # the band at a stem's end a serif is looked for in, em

X_LETTERS = "xzvwyu"
CAP_LETTERS = "HEFIKLTZ"
STEM_LETTERS = "lIH"
THICK_LETTERS = "oHe"
SLANT_LETTERS = "lIdbh"
SERIF_LETTERS = "Ili"
WIDTH_LETTERS = "abcdeghknopqsuvxyz"
TRAITS = ("x_height", "cap_height", "stem", "thickness", "contrast", "slant", "serif", "weight", "darkness", "width")
ALL_LETTERS = "".join(sorted(set(X_LETTERS + CAP_LETTERS + STEM_LETTERS + THICK_LETTERS + SLANT_LETTERS
                                 + SERIF_LETTERS + WIDTH_LETTERS)))


class Letters:
    """The letters of a font rendered once at ``size``², and where the baseline is."""

    def __init__(self, outlines: dict, size: int = SIZE):
        self.size = size
        self.em = CANVAS_EM / size  # em per pixel
        self.base = TOP_EM / CANVAS_EM * size  # the baseline's pixel edge from the top
        chars = [c for c, o in outlines.items() if o and c.isalpha()]
        images = render_outlines([outlines[c] for c in chars], size) if chars else []
        self.images = {c: im for c, im in zip(chars, images) if im.max() > INK}
        self._xh = None

    @classmethod
    def from_images(cls, images: dict) -> "Letters":
        """Letters already rendered: {char: coverage image (size, size), ink = 1} on the canvas,
        such as the model's synthesized images (all of one size)."""
        L = cls({})
        kept = {c: np.asarray(im, np.float64) for c, im in images.items() if c.isalpha() and np.max(im) > INK}
        if kept:
            L.size = next(iter(kept.values())).shape[-1]
            L.em = CANVAS_EM / L.size
            L.base = TOP_EM / CANVAS_EM * L.size
        L.images = kept
        return L

    def __contains__(self, c: str) -> bool:
        return c in self.images

    def get(self, letters: str) -> list:
        """(char, image) of the ``letters`` present."""
        return [(c, self.images[c]) for c in letters if c in self.images]

    def height(self, edge_px: float) -> float:
        """A pixel edge (from the top) as em above the baseline."""
        return (self.base - edge_px) * self.em

    def row(self, height_em: float) -> int:
        """The pixel row whose centre is nearest ``height_em`` above the baseline."""
        return int(round(self.base - height_em / self.em - 0.5))

    def rows_between(self, lo_em: float, hi_em: float) -> range:
        """The rows whose centres lie between two heights (em above the baseline)."""
        return range(max(0, self.row(hi_em)), min(self.size, self.row(lo_em) + 1))

    @property
    def x_height(self) -> float:
        if self._xh is None:
            self._xh = x_height(self)
        return self._xh


def _letters(outlines, size: int = SIZE) -> Letters:
    return outlines if isinstance(outlines, Letters) else Letters(outlines, size)


def _median(values) -> float:
    values = [v for v in values if v is not None and np.isfinite(v)]
    return float(np.median(values)) if values else float("nan")


def _mean(values) -> float:
    values = [v for v in values if v is not None and np.isfinite(v)]
    return float(np.mean(values)) if values else float("nan")


# ------------------------------------------------------------------------------ the ink


def top_edge(img: np.ndarray) -> float:
    """The ink's top edge in pixels from the top (the partly covered first row counted)."""
    p = img.max(1)
    r = int(np.argmax(p > INK))
    return r + 1.0 - float(p[r])


def bottom_edge(img: np.ndarray) -> float:
    """The ink's bottom edge in pixels from the top."""
    p = img.max(1)
    r = len(p) - 1 - int(np.argmax(p[::-1] > INK))
    return r + float(p[r])


def runs(line: np.ndarray) -> list:
    """The ink runs along a row or column: [(width = the run's coverage sum, centre, far edge)]
    in pixels (the far edge: where the run ends, its last pixel's coverage counted)."""
    ink = line > INK
    if not ink.any():
        return []
    edges = np.diff(np.concatenate([[0], ink.astype(np.int8), [0]]))
    out = []
    for a, b in zip(np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0]):
        cov = line[a:b].astype(np.float64)
        w = float(cov.sum())
        out.append((w, float((cov * (np.arange(a, b) + 0.5)).sum() / w), float(b - 1 + cov[-1])))
    return out


def extent(line: np.ndarray) -> float:
    """The ink's extent along a row in pixels, first to last inked pixel, their coverage counted."""
    idx = np.nonzero(line > INK)[0]
    if not len(idx):
        return 0.0
    a, b = idx[0], idx[-1]
    return float(b - a + 1 - (1 - line[a]) - (1 - line[b])) if b > a else float(line[a])


def _span(L: Letters, img: np.ndarray) -> tuple:
    """(bottom, top) of a letter's ink, em above the baseline."""
    return L.height(bottom_edge(img)), L.height(top_edge(img))


# ----------------------------------------------------------------------------- the traits


def x_height(outlines, size: int = SIZE) -> float:
    """Top of the ink of x z v w y u, median (em above the baseline)."""
    L = _letters(outlines, size)
    return _median([L.height(top_edge(im)) for _, im in L.get(X_LETTERS)])


def cap_height(outlines, size: int = SIZE) -> float:
    """Top of the ink of H E F I K L T Z, median (em)."""
    L = _letters(outlines, size)
    return _median([L.height(top_edge(im)) for _, im in L.get(CAP_LETTERS)])


def _row_widths(L: Letters, img: np.ndarray, lo: float, hi: float, which) -> list:
    """Per row between two heights, ``which(runs)`` of the row's runs (None: skipped)."""
    out = []
    for r in L.rows_between(lo, hi):
        v = which(runs(img[r]))
        if v is not None:
            out.append(v)
    return out


def _widest(rs):
    return max(r[0] for r in rs) if rs else None


def stem(outlines, size: int = SIZE) -> float:
    """The vertical stem width (em): l and I at mid-height, H's stems at a quarter of its height."""
    L = _letters(outlines, size)
    values = []
    for c, im in L.get(STEM_LETTERS):
        b, t = _span(L, im)
        h = t - b
        if c == "H":
            at, pick = b + 0.25 * h, lambda rs: float(np.mean([r[0] for r in rs])) if len(rs) >= 2 else None
        else:
            at, pick = b + 0.5 * h, lambda rs: _widest(rs) if len(rs) == 1 else None
        w = _row_widths(L, im, at - 0.04 * h, at + 0.04 * h, pick)
        if w:
            values.append(float(np.median(w)) * L.em)
    return _median(values)


def thickness(outlines, size: int = SIZE) -> float:
    """The horizontal strokes' thickness (em): the vertical runs at the middle column through the
    top and bottom of o, H's crossbar and e's bar."""
    L = _letters(outlines, size)
    values = []
    for c, im in L.get(THICK_LETTERS):
        cols = np.nonzero(im.max(0) > INK)[0]
        mid = (cols[0] + cols[-1]) // 2
        half = max(1, (cols[-1] - cols[0]) // 40)
        per_col = []
        for x in range(mid - half, mid + half + 1):
            rs = runs(im[:, x])
            if c == "o" and len(rs) == 2:
                per_col += [rs[0][0], rs[-1][0]]
            elif c == "H" and len(rs) == 1:
                per_col.append(rs[0][0])
            elif c == "e" and len(rs) == 3:
                per_col.append(rs[1][0])
        if per_col:
            values.append(float(np.median(per_col)) * L.em)
    return _median(values)


def contrast(outlines, size: int = SIZE) -> float:
    """Vertical stem width over horizontal stroke thickness."""
    L = _letters(outlines, size)
    return stem(L) / thickness(L)


def slant(outlines, size: int = SIZE) -> float:
    """The stems' lean in degrees (positive: the top to the right), median over l, I, d, b, h."""
    L = _letters(outlines, size)
    xh = L.x_height
    angles = []
    for c, im in L.get(SLANT_LETTERS):
        b, t = _span(L, im)
        if c in "lI":
            lo, hi = b + 0.2 * (t - b), t - 0.2 * (t - b)
        elif np.isfinite(xh) and t > xh:
            lo, hi = xh + 0.15 * (t - xh), t - 0.15 * (t - xh)
        else:
            continue
        ys, xs = [], []
        for r in L.rows_between(lo, hi):
            rs = runs(im[r])
            if rs:
                _, centre, right = max(rs)
                ys.append(L.height(r + 0.5))
                # l, I: the stem's centre; d, b, h: its right edge (a serif's flag is on the left)
                xs.append((centre if c in "lI" else right) * L.em)
        if len(ys) >= 5:
            shift = np.polyfit(ys, xs, 1)[0]  # em across per em up
            angles.append(math.degrees(math.atan(shift)))
    return _median(angles)


def serif(outlines, size: int = SIZE) -> float:
    """0…1: how much wider the foot and top of I, l (the foot of i) are than their stem mid-way."""
    L = _letters(outlines, size)
    xh = L.x_height
    scores = []
    for c, im in L.get(SERIF_LETTERS):
        b, t = _span(L, im)
        if c == "i":
            if not np.isfinite(xh):
                continue
            t = xh  # the stem under the dot
        h = t - b
        mid = _row_widths(L, im, b + 0.4 * h, b + 0.6 * h, _widest)
        if not mid:
            continue
        w_mid = float(np.median(mid))
        ends = [(b, b + END_EM)] + ([] if c == "i" else [(t - END_EM, t)])
        for lo, hi in ends:
            w = [float(im[r].sum()) for r in L.rows_between(lo, hi)]
            if w and w_mid > 0:
                scores.append(float(np.clip((max(w) / w_mid - 1) / (SERIF_FULL - 1), 0, 1)))
    return _mean(scores)


def weight(outlines, size: int = SIZE) -> float:
    """The stem width over the x-height."""
    L = _letters(outlines, size)
    return stem(L) / L.x_height


def darkness(outlines, size: int = SIZE) -> float:
    """The letters' mean ink coverage of their own ink box."""
    L = _letters(outlines, size)
    values = []
    for im in L.images.values():
        rows, cols = np.nonzero(im.max(1) > INK)[0], np.nonzero(im.max(0) > INK)[0]
        box = im[rows[0]:rows[-1] + 1, cols[0]:cols[-1] + 1]
        values.append(float(box.mean()))
    return _mean(values)


def width(outlines, size: int = SIZE) -> float:
    """The mean ink width of ordinary lowercase letters over the x-height (per letter the median
    of its ink's extent across the rows of its x-height band)."""
    L = _letters(outlines, size)
    xh = L.x_height
    if not np.isfinite(xh) or xh <= 0:
        return float("nan")
    values = []
    for _, im in L.get(WIDTH_LETTERS):
        e = [extent(im[r]) for r in L.rows_between(0.15 * xh, 0.85 * xh)]
        e = [v for v in e if v > 0]
        if e:
            values.append(float(np.median(e)) * L.em / xh)
    return _mean(values)


def measure(outlines, size: int = SIZE) -> dict:
    """Every trait of ``TRAITS`` from one rendering of the letters → {trait: value (NaN: unmeasurable)}."""
    L = _letters(outlines, size)
    with np.errstate(divide="ignore", invalid="ignore"):
        s, t = stem(L), thickness(L)
        return {"x_height": L.x_height, "cap_height": cap_height(L), "stem": s, "thickness": t,
                "contrast": s / t, "slant": slant(L), "serif": serif(L), "weight": s / L.x_height,
                "darkness": darkness(L), "width": width(L)}


def errors(output: dict, truth: dict) -> dict:
    """|output trait − truth trait| for two ``measure`` results (NaN where either is)."""
    return {k: abs(output[k] - truth[k]) for k in TRAITS}
