"""Each training font's category (``model.data.categories``): fontsource's stated Google Fonts
category first, then one advance for all letters (monospace), then the PANOSE/name hint, then
the measured serif trait; the shipped asset names every font of the shipped map, none
"unknown", and the map's colours use it (weight on an ordered scale)."""
from __future__ import annotations

import json

import numpy as np

from app.map import points
from model import DEFAULT_CATEGORIES, DEFAULT_STYLE_MAP
from model.data import categories as C
from model.data.style_map import StyleMap


def test_fontsource_categories_are_read_from_the_packages_source_files(tmp_path):
    for pkg, cat in (("lora", "serif"), ("caveat", "handwriting"), ("odd", "blackletter")):
        (tmp_path / pkg).mkdir()
        (tmp_path / pkg / "source.json").write_text(json.dumps({"package": f"@fontsource/{pkg}", "category": cat}))
    (tmp_path / "broken").mkdir()
    (tmp_path / "broken" / "source.json").write_text("{not json")
    assert C.fontsource_categories(str(tmp_path)) == {"@fontsource/lora": "serif", "@fontsource/caveat": "handwriting"}


def test_the_first_source_that_knows_wins():
    n = 5
    advance = np.tile(np.linspace(0.3, 0.9, 75, dtype=np.float32), (n, 1))
    advance[1, :52] = 0.6  # one advance for every letter: monospace
    meta = [{"full_name": f"F{i}", "row": i, "serif_hint": h}
            for i, h in enumerate(["serif", "unknown", "serif", "unknown", "unknown"])]
    smap = StyleMap(np.zeros((n, 4), np.float32), np.zeros((n, 2), np.float32), advance, meta)
    fc = C.categorise(smap, {0: "@fontsource/x"}, {"@fontsource/x": "display"},
                      np.array([0.9, 0.9, 0.0, 0.5, 0.1]))
    assert [fc.label(i) for i in range(n)] == ["display", "monospace", "serif", "serif", "sans-serif"]
    assert [C.ORIGINS[o] for o in fc.origins] == ["fontsource", "monospace", "panose", "measured", "measured"]


def test_the_shipped_asset_names_every_font_of_the_map_and_colours_it():
    smap = StyleMap.load(DEFAULT_STYLE_MAP)
    fc = C.FontCategories.load(DEFAULT_CATEGORIES)
    assert fc.matches(smap.names())
    got = {n: fc.label(i) for i, n in enumerate(fc.names)}
    assert got["Sarabun Regular"] == "sans-serif"  # fontsource says so
    assert got["DejaVu Sans Mono"] == "monospace"
    assert got["DejaVu Serif"] == "serif"
    assert {fc.label(i) for i in range(len(fc.names))} == set(C.CATEGORIES)
    p = points(smap, fc)
    assert p["categories"]["serif"] == list(C.CATEGORIES) and "unknown" not in p["categories"]["serif"]
    assert p["ordinal"] == ["weight"]
    assert p["categories"]["weight"][:3] == ["thin / extra light", "light", "regular"]
    old = points(smap)  # without the asset: the fonts' own hints, most of them unknown
    assert old["codes"]["serif"].count(old["categories"]["serif"].index("unknown")) > len(smap) / 3
