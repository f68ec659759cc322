"""Each training font's category, Google Fonts' five: serif, sans-serif, display, handwriting,
monospace (issue 31, item 5: the map coloured by what the corpus says of its fonts, not by a
grey "unknown" for most of them).

Where a category comes from, first found wins:
1. ``fontsource``: the Google Fonts category its fontsource package states (the
   ``source.json`` that ``scripts/fetch_fontsource.py`` writes beside the fonts);
2. ``monospace``: the font's letters share one advance (``StyleMap.monospaced``);
3. ``panose``: its PANOSE/name hint (``serif_hint``: serif, sans, script → handwriting);
4. ``measured``: its own outlines' serif trait (``model.outline.traits.serif``, measured on the
   shipped outline asset) at least ``SERIF_MEASURED`` → serif, else sans-serif.

The asset (``assets/font_categories.npz``, no pickles): ``names`` (the style map's full names,
in its order), ``codes`` (uint8 indices into ``labels``), ``labels`` (``CATEGORIES``),
``origins`` (uint8 indices into ``ORIGINS``)."""
from __future__ import annotations

import json
import os
from dataclasses import dataclass

import numpy as np

CATEGORIES = ("serif", "sans-serif", "display", "handwriting", "monospace")
ORIGINS = ("fontsource", "monospace", "panose", "measured")
SERIF_MEASURED = 0.35  # the serif trait from which a font without a stated category counts as a serif
_HINTS = {"serif": "serif", "sans": "sans-serif", "script": "handwriting", "decorative": "display"}


def fontsource_categories(folder: str) -> dict:
    """{package name (``@fontsource/…``): category} from a fontsource folder's source.json files."""
    out = {}
    for entry in sorted(os.listdir(folder)) if folder and os.path.isdir(folder) else []:
        path = os.path.join(folder, entry, "source.json")
        try:
            with open(path) as f:
                src = json.load(f)
        except (OSError, ValueError):
            continue
        if isinstance(src, dict) and src.get("category") in CATEGORIES and isinstance(src.get("package"), str):
            out[src["package"]] = src["category"]
    return out


@dataclass
class FontCategories:
    names: list
    codes: np.ndarray  # (N,) uint8 into CATEGORIES
    origins: np.ndarray  # (N,) uint8 into ORIGINS

    def label(self, i: int) -> str:
        return CATEGORIES[int(self.codes[i])]

    def matches(self, names: list) -> bool:
        return list(self.names) == list(names)

    def counts(self) -> dict:
        """{origin: {category: fonts}}."""
        out = {}
        for o, c in zip(self.origins, self.codes):
            d = out.setdefault(ORIGINS[int(o)], {})
            d[CATEGORIES[int(c)]] = d.get(CATEGORIES[int(c)], 0) + 1
        return out

    def save(self, path: str):
        np.savez_compressed(path, names=np.asarray(self.names), codes=self.codes.astype(np.uint8),
                            origins=self.origins.astype(np.uint8), labels=np.asarray(CATEGORIES))

    @classmethod
    def load(cls, path: str) -> "FontCategories":
        with np.load(path, allow_pickle=False) as d:
            if tuple(str(x) for x in d["labels"]) != CATEGORIES:
                raise ValueError(f"{path} names other categories")
            fc = cls([str(n) for n in d["names"]], d["codes"].astype(np.uint8), d["origins"].astype(np.uint8))
        if not len(fc.names) == len(fc.codes) == len(fc.origins) or fc.codes.max(initial=0) >= len(CATEGORIES):
            raise ValueError(f"{path} is not a font-categories file")
        return fc


def categorise(style_map, packages: dict, stated: dict, serif_trait: np.ndarray) -> FontCategories:
    """The categories of a style map's fonts. ``packages``: {dataset row: fontsource package}
    (the corpus index); ``stated``: {package: category} (``fontsource_categories``);
    ``serif_trait``: (N,) each font's measured serif trait (NaN: unmeasured)."""
    mono = style_map.monospaced()
    codes, origins = [], []
    for i, m in enumerate(style_map.meta):
        cat = stated.get(packages.get(int(m["row"]), ""))
        if cat is not None:
            origin = "fontsource"
        elif mono[i]:
            cat, origin = "monospace", "monospace"
        elif m.get("serif_hint") in _HINTS:
            cat, origin = _HINTS[m["serif_hint"]], "panose"
        elif m.get("serif_hint") == "mono":
            cat, origin = "monospace", "panose"
        else:
            s = float(serif_trait[i])
            cat, origin = ("serif" if np.isfinite(s) and s >= SERIF_MEASURED else "sans-serif"), "measured"
        codes.append(CATEGORIES.index(cat))
        origins.append(ORIGINS.index(origin))
    return FontCategories(style_map.names(), np.asarray(codes, np.uint8), np.asarray(origins, np.uint8))
