"""All the font files of a generated alphabet, written side by side from one layout
(``otf.font_data``): ``font.otf`` (CFF), ``font.ttf`` (TrueType), ``font.woff2`` (for the
web) and ``font.ufo`` (the editable source). ``FILES`` names them as the output folder
holds them."""
from __future__ import annotations

import os

from model.outline import otf
from model.outline.fontinfo import FontInfo
from model.outline.ufo import build_ufo

FILES = {"otf": "font.otf", "ttf": "font.ttf", "woff2": "font.woff2", "ufo": "font.ufo"}


def write_fonts(folder: str, outlines: dict, advances: dict, family: str, info: FontInfo | None = None,
                provenance: dict | None = None) -> otf.FontData:
    """Write the four formats of ``FILES`` into ``folder``; returns the layout they share."""
    data = otf.font_data(outlines, advances, family, info, provenance=provenance)
    otf.write_otf(os.path.join(folder, FILES["otf"]), data)
    ttf = otf.write_ttf(os.path.join(folder, FILES["ttf"]), data)
    otf.write_woff2(os.path.join(folder, FILES["woff2"]), ttf)
    build_ufo(os.path.join(folder, FILES["ufo"]), data, otf.space_advance(data))
    return data
