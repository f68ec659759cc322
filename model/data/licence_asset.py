"""The training fonts' licences, shipped beside the style map: ``assets/font_licences.json``.

The style map keeps 120 characters of each font's licence text and no class; generation needs
each lending font's class (``model.data.licences``), its whole copyright and licence and the
licence's URL. The asset holds them per style-map font, the texts stored once each (many fonts
share the OFL's or the GPL's)::

    {"version": 1, "split": "train", "texts": ["<licence text>", …],
     "fonts": [{"row": 0, "full_name": "ABeeZee Italic", "class": "OFL", "copyright": "…",
                "license": 3, "url": "https://openfontlicense.org", "origin": "fontsource licence id",
                "reserved_names": []}, …]}

    python -m model.cli.licences build --data DATASET [--split train] [--out assets/font_licences.json]
    python -m model.cli.licences stats [--asset assets/font_licences.json]

``LicenceAsset.matches(style_map.meta)`` holds the asset to the style map by row and full name
(an asset of another dataset is refused, as the nearest-outline asset is); ``get(full_name)``
→ the font's licence entry.
"""
from __future__ import annotations

import json
import os
from collections import Counter

import numpy as np

from model import DEFAULT_LICENCES
from model.data import licences as L
from model.outline.fonts import display_names, usable_name

VERSION = 1
MAX_BYTES = 64 * 1024 * 1024


def build(data: str, out: str, split: str = "train", doc_root: str = L.DOC_ROOT) -> dict:
    """Write the asset of a dataset split's fonts (their ``index.json`` entries, classified by
    ``licences.entry_from_meta`` where the index holds no class) → {fonts, by class, bytes}."""
    with open(os.path.join(data, "index.json")) as f:
        index = json.load(f)
    texts, where, fonts = [], {}, []
    for meta in index["fonts"]:
        if meta.get("split") != split:
            continue
        e = L.entry_from_meta(meta, doc_root)
        if meta.get("license_class") in L.CLASSES:  # the corpus build's own judgement (it saw the package)
            e["class"], e["name"] = meta["license_class"], L.NAMES[meta["license_class"]]
        k = where.setdefault(e["license"], len(texts))
        if k == len(texts):
            texts.append(e["license"])
        fonts.append({"row": int(meta["row"]), "full_name": display_names(meta)["full_name"], "class": e["class"],
                      "copyright": e["copyright"], "license": k, "url": e["url"], "origin": e["origin"],
                      "reserved_names": e["reserved_names"]})
    fonts.sort(key=lambda r: r["row"])
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    with open(out, "w") as f:
        json.dump({"version": VERSION, "split": split, "texts": texts, "fonts": fonts}, f, ensure_ascii=False)
    return {"fonts": len(fonts), "by_class": dict(Counter(r["class"] for r in fonts)), "bytes": os.path.getsize(out)}


class LicenceAsset:
    """Read side of the asset: ``get(full_name)`` → licence entry; ``counts()`` per class."""

    def __init__(self, doc: dict):
        if doc.get("version") != VERSION or not isinstance(doc.get("fonts"), list) or \
                not isinstance(doc.get("texts"), list):
            raise ValueError("not a font licence asset (version, fonts, texts)")
        self.texts = doc["texts"]
        self.fonts = doc["fonts"]
        self.by_name, self.by_row = {}, {}
        for r in self.fonts:
            if r.get("class") not in L.CLASSES or not 0 <= int(r.get("license", -1)) < len(self.texts):
                raise ValueError(f"the asset's entry for {r.get('full_name')!r} is damaged")
            self.by_name.setdefault(r["full_name"], r)
            self.by_row[int(r["row"])] = r

    @classmethod
    def load(cls, path: str = DEFAULT_LICENCES) -> "LicenceAsset":
        if os.path.getsize(path) > MAX_BYTES:
            raise ValueError(f"{path} is over {MAX_BYTES >> 20} MB")
        with open(path, encoding="utf-8") as f:
            return cls(json.load(f))

    def __len__(self):
        return len(self.fonts)

    def entry(self, r: dict) -> dict:
        return {"class": r["class"], "name": L.NAMES[r["class"]], "copyright": r.get("copyright", ""),
                "license": self.texts[int(r["license"])], "url": r.get("url", ""), "origin": r.get("origin", ""),
                "reserved_names": list(r.get("reserved_names", []))}

    def get(self, full_name: str) -> dict | None:
        r = self.by_name.get(full_name)
        return self.entry(r) if r is not None else None

    def entries(self) -> dict:
        """full name → entry of every font (what ``fontmeta.provenance`` takes as ``entries``)."""
        return {n: self.entry(r) for n, r in self.by_name.items()}

    def matches(self, meta: list) -> bool:
        """Whether a style map's fonts (rows and full names) are the ones classified here."""
        def same(m):
            r = self.by_row.get(int(m["row"]))
            return r is not None and (r["full_name"] == m.get("full_name") or not usable_name(r["full_name"]))
        return len(meta) == len(self.by_row) and all(same(m) for m in meta)

    def counts(self) -> dict:
        return dict(Counter(r["class"] for r in self.fonts))


_CACHE: dict = {}


def for_style_map(style_map, path: str = DEFAULT_LICENCES):
    """The shipped asset when it exists and matches ``style_map`` (read once per map), else None."""
    key = (id(style_map), path)
    if key not in _CACHE:
        asset = None
        if path and os.path.isfile(path):
            try:
                asset = LicenceAsset.load(path)
            except (OSError, ValueError, KeyError, TypeError):
                asset = None
            if asset is not None and not asset.matches(style_map.meta):
                asset = None
        _CACHE[key] = (style_map, asset)  # the map is held so that its id is not reused
    return _CACHE[key][1]


_MASKS: dict = {}


def allowed_mask(style_map, policy=L.DEFAULT_POLICY, asset=None):
    """(N,) bool over the style map's fonts: which may lend glyphs under ``policy``
    (``licences.allowed``), judged by the licence asset where it knows the font (``asset``, else
    the shipped one for this map) and by the style map's own licence text otherwise. What a
    candidate source passes as ``StyleMap.nearest(z, k, among=mask)``; computed once per map,
    policy and asset."""
    if asset is None:
        asset = for_style_map(style_map)
    key = (id(style_map), str(policy), id(asset))
    if key not in _MASKS:
        mask = np.zeros(len(style_map.meta), bool)
        for i, m in enumerate(style_map.meta):
            e = asset.get(m["full_name"]) if asset is not None else None
            mask[i] = L.allowed(e if e is not None else L.as_entry(m.get("license") or ""), policy)
        _MASKS[key] = (style_map, asset, mask)
    return _MASKS[key][2]
