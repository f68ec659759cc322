"""The training fonts as one object: what generation may know of the library it learnt from.

``Library`` holds the style map (every training font's code, names, advances and metrics,
``model.data.style_map``), their outlines (``model.data.nearest``), how much each of their
letters turns (``model.data.letter_turning``) and the letter bank that reads synthesized
letters (``model.data.letter_bank``). Everything below the studio asks it, not the files:
``nearest(z, k, among)`` for the fonts closest in code, ``glyph(row, char)`` for a font's own
outline, ``row``/``name``/``licence`` for a style-map index, ``images(char, size)`` for every font's glyph of a
character as an image (drawn once), ``entry(i)`` for its licence entry
(``model.data.licences``: the shipped licence asset's where it knows the font, else classified
from the style map's own licence text) and ``may_lend(i, policy)`` for whether the licence
policy lets that font's glyphs into a generated font; ``text_pair(policy)`` names two readable
text faces far apart (the app's first interpolation).

``Library.load`` never fails on an optional asset: one that is missing, not a regular file,
damaged or made for other fonts is left out and ``problems`` says why (the pipeline turns
each into a note of the font it makes). Only an unreadable style map is an error (GlyphError
"style-map"); one made for another latent size is left out with a warning.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np

from model import DEFAULT_CATEGORIES, DEFAULT_LETTER_INK
from model.data import licences as L
from model.data.categories import FontCategories
from model.data.letter_bank import LetterBank
from model.data.letter_ink import LetterInk
from model.data.licence_asset import for_style_map
from model.data.letter_turning import LetterTurning
from model.data.nearest import NearestOutlines
from model.data.style_map import StyleMap
from model.outline.files import regular_file
from model.outline.glyph import GlyphError, render_outlines


def load_optional(path: str | None, what: str, load) -> tuple:
    """An optional asset file → (``load(path)`` or None, why it is None or None): missing, not a
    regular file, or unreadable (a damaged .npz fails in zipfile or numpy, a damaged net in
    torch's weights-only unpickler or in load_state_dict, an asset in its own checks)."""
    if not path or not os.path.exists(path):
        return None, f"{path or 'the ' + what} is missing"
    try:
        regular_file(path, what)
        return load(path), None
    except GlyphError as e:
        return None, str(e)
    except Exception as e:
        return None, f"{path} is unreadable ({type(e).__name__})"


def _style_map(path: str) -> StyleMap:
    regular_file(path, "style map")
    try:
        return StyleMap.load(path)
    except Exception as e:  # a damaged .npz fails in zipfile, numpy or json
        raise GlyphError("style-map", f"style map {path}: unreadable ({type(e).__name__})") from None


@dataclass
class Library:
    style_map: StyleMap | None = None
    outlines: NearestOutlines | None = None
    turning: LetterTurning | None = None
    bank: LetterBank | None = None
    categories: FontCategories | None = None  # each font's Google Fonts category (the map's colours)
    ink: LetterInk | None = None  # the letter-ink model fitted on the fonts (the ink step's prediction)
    problems: dict = field(default_factory=dict)  # asset → why it was left out
    named: set = field(default_factory=set)  # the assets a path was given for
    warnings: list = field(default_factory=list)
    _entries: dict = field(default_factory=dict, repr=False)
    _images: dict = field(default_factory=dict, repr=False)  # (char, size) → every font's glyph image

    @classmethod
    def load(cls, style_map: str | None, nearest: str | None, letter_turning: str | None = None,
             letter_bank: str | None = None, latent: int | None = None,
             categories: str | None = DEFAULT_CATEGORIES, letter_ink: str | None = DEFAULT_LETTER_INK) -> "Library":
        lib = cls()
        lib.named = {what for what, path in (("nearest", nearest), ("letter turning", letter_turning),
                                             ("letter bank", letter_bank)) if path}
        lib.style_map = _style_map(style_map) if style_map and os.path.exists(style_map) else None
        if lib.style_map is not None and latent is not None and lib.style_map.latents.shape[1] != latent:
            # a map made with another checkpoint would name the wrong neighbours
            lib.warnings.append(f"style map {style_map} was made for a {lib.style_map.latents.shape[1]}-d "
                                f"latent, this checkpoint has {latent}: map ignored")
            lib.style_map = None
        lib.outlines = lib._matching(nearest, "nearest-font asset", NearestOutlines.load, "nearest")
        lib.turning = lib._matching(letter_turning, "letter-turning table", LetterTurning.load, "letter turning")
        lib.bank, why = load_optional(letter_bank, "letter bank", LetterBank.load)
        if why:
            lib.problems["letter bank"] = why
        lib.categories, why = load_optional(categories, "font categories", FontCategories.load)
        if lib.categories is not None and (lib.style_map is None or not lib.categories.matches(lib.style_map.names())):
            lib.categories, why = None, f"{categories} holds other fonts than the style map"
        if why:
            lib.problems["categories"] = why
        lib.ink, why = load_optional(letter_ink, "letter-ink model", LetterInk.load)
        if why:
            lib.problems["letter ink"] = why
        return lib

    def _matching(self, path, what: str, load, key: str):
        """An asset of the style map's fonts, or None with ``problems[key]`` saying why."""
        asset, why = load_optional(path, what, load)
        if asset is not None and key == "letter turning" and self.style_map is None:
            asset, why = None, f"{path} holds other fonts than the style map"
        elif asset is not None and self.style_map is not None and not asset.matches(self.style_map.meta):
            asset, why = None, f"{path} holds other fonts than the style map"
        if why:
            self.problems[key] = why
        return asset

    @property
    def ready(self) -> bool:
        """Whether the fonts' codes and outlines are both there (nearest-font candidates, retrieval)."""
        return self.style_map is not None and self.outlines is not None

    def damaged(self) -> list:
        """Notes on the optional assets a path was given for that could not be used."""
        return [f"{what}: {why}; generation goes on without it" for what, why in self.problems.items()
                if what in self.named and what != "nearest" and "is missing" not in why]

    # ------------------------------------------------------------------ questions

    def nearest(self, z: np.ndarray, k: int, among: np.ndarray | None = None) -> tuple:
        """The ``k`` fonts nearest in code (of those ``among`` marks): (style-map indices, distances)."""
        return self.style_map.nearest(z, k, among)

    def row(self, i: int) -> int:
        """The dataset row of style-map font ``i`` (the outlines' key)."""
        return int(self.style_map.meta[int(i)]["row"])

    def name(self, i: int) -> str:
        return self.style_map.meta[int(i)]["full_name"]

    def licence(self, i: int) -> str:
        return self.style_map.meta[int(i)].get("license") or ""

    @property
    def licence_asset(self):
        """The shipped licence asset of this style map's fonts, or None."""
        return for_style_map(self.style_map) if self.style_map is not None else None

    def entry(self, i: int) -> dict:
        """Style-map font ``i``'s licence entry (the module text), classified once."""
        i = int(i)
        if i not in self._entries:
            asset = self.licence_asset
            found = asset.get(self.name(i)) if asset is not None else None
            self._entries[i] = found or L.as_entry(self.licence(i))
        return self._entries[i]

    def may_lend(self, i: int, policy: str) -> bool:
        """Whether font ``i``'s glyphs may be borrowed under the licence ``policy``."""
        return L.allowed(self.entry(i), policy)

    def has(self, row: int, char: str) -> bool:
        """Whether the font of dataset row ``row`` has a glyph of ``char`` in the outline asset."""
        return self.outlines.has(row, char)

    def holds(self, char: str) -> bool:
        """Whether the outline asset holds ``char`` at all."""
        return self.outlines is not None and self.outlines.holds(char)

    def glyph(self, row: int, char: str):
        """The font of dataset row ``row``'s own outline of ``char`` on the canvas."""
        return self.outlines.outline(row, char)

    def images(self, char: str, size: int) -> np.ndarray:
        """Every style-map font's own glyph of ``char`` at ``size``² as uint8 coverage, in style-map
        order (blank where a font lacks it), drawn once and kept (4,403 fonts at 64²: ~1 s and
        18 MB a character)."""
        key = (char, int(size))
        if key not in self._images:
            rows = [self.row(i) for i in range(len(self.style_map.meta))]
            have = [k for k, row in enumerate(rows) if self.has(row, char)]
            out = np.zeros((len(rows), size, size), np.uint8)
            if have:
                drawn = render_outlines([self.glyph(rows[k], char) for k in have], size)
                out[have] = np.round(np.clip(drawn, 0, 1) * 255).astype(np.uint8)
            self._images[key] = out
        return self._images[key]

    def glyphs(self, i: int, chars) -> list:
        """Style-map font ``i``'s own outlines of ``chars`` ([] for a glyph it lacks)."""
        row = self.row(i)
        return [self.glyph(row, c) if self.has(row, c) else [] for c in chars]

    def monospaced(self) -> np.ndarray:
        """Which style-map fonts are monospace (by their letters' advances)."""
        return self.style_map.monospaced()

    def text_faces(self, policy: str) -> list:
        """The style-map indices of the upright, regular-weight, normal-width, proportional fonts
        whose style says Regular and that may lend under ``policy``."""
        if self.style_map is None:
            return []
        mono = self.monospaced()
        return [i for i, m in enumerate(self.style_map.meta)
                if m.get("weight_class") == 400 and m.get("width_class") == 5 and not m.get("italic_angle")
                and m.get("style") in ("Regular", "Book", "Roman") and not mono[i] and self.may_lend(i, policy)]

    def text_pair(self, policy: str) -> tuple:
        """Two readable text faces far apart in code, as style-map indices (None, None where the
        map has none): among ``text_faces(policy)`` (lenders, so that their interpolation is their
        outlines blended), the most typical one — nearest the group's mean code — and, among the
        more typical half of the group, the one farthest from it."""
        text = self.text_faces(policy)
        if len(text) < 2:
            return None, None
        z = self.style_map.latents[text]
        typical = np.linalg.norm(z - z.mean(0), axis=1)
        a = int(np.argmin(typical))
        half = np.flatnonzero(typical <= np.median(typical))
        b = int(half[np.argmax(np.linalg.norm(z[half] - z[a], axis=1))])
        return text[a], text[b]
