"""An interpolation's two fonts, read once: what lets the font between them be their outlines'.

``Ends`` holds, for fonts A and B of ``python -m model.generate interpolate`` (a style-map
name: the library's outline asset and advances; a font file: its own glyphs), their names,
their outlines and advances of the checkpoint's characters, their licence entries and λ.
``blend(c)`` is the glyph of ``c`` at λ where the two glyphs can be made point-compatible
(``model.outline.morph``): at λ = 0 and 1 the fonts' own glyphs, between them the points
moved on straight lines. ``lends(policy)``: whether the licence policy lets both fonts' glyphs
into the output (a blended glyph is derived from both).
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np

from model.data import licences as L
from model.outline import morph
from model.outline.fonts import open_font
from model.synthesis.settings import DEFAULTS, Settings


@dataclass
class End:
    name: str
    outlines: dict  # char → canonical outline on the canvas
    advances: dict  # char → em
    entry: dict  # licence entry (``model.data.licences``)


@dataclass
class Ends:
    a: End
    b: End
    t: float
    settings: Settings = DEFAULTS
    _matches: dict = field(default_factory=dict, repr=False)

    @property
    def names(self) -> tuple:
        return self.a.name, self.b.name

    def lends(self, policy: str) -> bool:
        return L.allowed(self.a.entry, policy) and L.allowed(self.b.entry, policy)

    def match(self, c: str):
        """The compatible pair of ``c``'s two glyphs (``model.outline.morph.Match``), or None."""
        if c not in self._matches:
            oa, ob = self.a.outlines.get(c), self.b.outlines.get(c)
            s = self.settings
            self._matches[c] = morph.match(oa, ob, s.morph_max_shift, s.morph_pair_tol, s.morph_min_area) \
                if oa and ob else None
        return self._matches[c]

    def blend(self, c: str, t: float | None = None):
        """``c`` at λ (``t``, default the ends' own), or None where the two glyphs are not
        compatible (or one lacks it)."""
        t = self.t if t is None else t
        if t <= 0.0 and self.a.outlines.get(c):
            return self.a.outlines[c]
        if t >= 1.0 and self.b.outlines.get(c):
            return self.b.outlines[c]
        m = self.match(c)
        return m.at(t) if m is not None else None

    def advance(self, c: str, t: float | None = None) -> float | None:
        """The advance at λ where both fonts know theirs."""
        t = self.t if t is None else t
        xa, xb = self.a.advances.get(c), self.b.advances.get(c)
        if xa is None or xb is None or not (np.isfinite(xa) and np.isfinite(xb)):
            return None
        return float((1 - t) * xa + t * xb)


def from_library(library, name: str, chars: str) -> End:
    """A style-map font's end: its outlines from the outline asset, advances from the style map."""
    i = library.style_map.find(name)
    row = library.row(i)
    outlines = {c: library.glyph(row, c) for c in chars if library.outlines is not None and library.has(row, c)}
    adv = library.style_map.advance[i]
    advances = {c: float(adv[k]) for k, c in enumerate(chars[:adv.shape[0]]) if np.isfinite(adv[k])}
    return End(library.name(i), outlines, advances, library.entry(i))


def from_file(path: str, chars: str) -> End:
    """A font file's end: its own glyphs of ``chars``, advances and licence."""
    f = open_font(path)[0]
    outlines = {c: f.outline(c) for c in chars if f.has(c)}
    advances = {c: f.advance(c) for c in outlines}
    info = f.info()
    return End(f.metadata.get("full_name") or os.path.basename(path), outlines, advances,
               L.entry(info.license, info.license_url, info.copyright))


def read(library, font: str, chars: str) -> End | None:
    """The end of a style-map name or a font file; None where its outlines cannot be had (a
    style map without the outline asset, or a name the style map does not hold: the app's fonts
    of the session, whose codes its caller has found)."""
    if os.path.exists(font):
        return from_file(font, chars)
    if library.style_map is None or library.outlines is None:
        return None
    try:
        return from_library(library, font, chars)
    except KeyError:
        return None
