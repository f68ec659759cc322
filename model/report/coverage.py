"""What a generated font can set: its coverage of a glyph set, European sentences shaped by
HarfBuzz without a .notdef, and whether every accent sits on its base.

``PANGRAMS`` holds one sentence a language (French, German, Spanish, Portuguese, Polish, Czech,
Turkish, Romanian, Latvian: the GF Latin Core languages whose letters differ most); ``shaped``
shapes them with the font's own features (ccmp, mark, kern) and counts the glyphs HarfBuzz
could not map. ``placement`` reads the TrueType's composite glyphs back — the base and the mark
components where the font put them — and checks each accent as a reader would: a top mark's
ink above the base's ink, a cedilla, ogonek or comma below reaching under the baseline, and the
mark's middle within the base's width (a mark below: the middle of its head, the top
``HEAD`` of it, where it hangs from the base), the apostrophe caron of ď ľ ť Ľ clear of the base's
ink at its height.
"""
from __future__ import annotations

import unicodedata

import numpy as np
import uharfbuzz as hb
from fontTools.pens.boundsPen import BoundsPen
from fontTools.ttLib import TTFont

from model.outline import charset, kerning

PANGRAMS = {
    "French": "Voix ambiguë d'un cœur qui, au zéphyr, préfère les jattes de kiwis. « Ça dû être où ? »",
    "German": "Victor jagt zwölf Boxkämpfer quer über den großen Sylter Deich. Ärger, Öl, Übel.",
    "Spanish": "El pingüino Wenceslao hizo kilómetros bajo exhaustiva lluvia y frío, añoraba a su querido cachorro. ¡Sí! ¿Qué?",
    "Portuguese": "Luís argüia à Júlia que «brações, fé, chá, óxido, pôr, zângão» eram palavras do português.",
    "Polish": "Pchnąć w tę łódź jeża lub ośm skrzyń fig. Źle, Żółw, Ćma, Śnieg, Łąka.",
    "Czech": "Příliš žluťoučký kůň úpěl ďábelské ódy. Ťuk, Ďas, Ňadra, Řeka, Ů.",
    "Turkish": "Pijamalı hasta yağız şoföre çabucak güvendi. İstanbul, Iğdır, Şule, Çağ, Ğ.",
    "Romanian": "Muzicologă în bej vând whisky și tequila, preț fix. Știință, Țară, Ăla, Îți, Âţ.",
    "Latvian": "Glāžšķūņa rūķīši dzērumā čiepj Baha koncertflīģeļu vākus. Ģ Ķ Ļ Ņ Ŗ ŗ Ē Ī Ū.",
}
TOP_TOLERANCE = 2  # font units a top mark's ink may dip into its base's box (rounding)
HEAD = 0.3  # the top share of a mark below whose middle is where it hangs from


def covered(path: str, glyphset: str = charset.LATIN_CORE) -> tuple:
    """(how many of ``glyphset``'s characters the font maps, the missing ones)."""
    cmap = TTFont(path).getBestCmap()
    missing = [c for c in glyphset if ord(c) not in cmap]
    return len(glyphset) - len(missing), missing


def shaped(path: str, texts: dict = PANGRAMS) -> dict:
    """{language: the characters HarfBuzz set as .notdef} for each sentence (empty: all set)."""
    with open(path, "rb") as f:
        font = hb.Font(hb.Face(hb.Blob(f.read())))
    out = {}
    for lang, text in texts.items():
        buf = hb.Buffer()
        buf.add_str(text)
        buf.guess_segment_properties()
        hb.shape(font, buf, {})
        out[lang] = "".join(text[g.cluster] for g in buf.glyph_infos if g.codepoint == 0)
    return out


def _box(glyph_set, name: str, dx: float = 0, dy: float = 0):
    pen = BoundsPen(glyph_set)
    glyph_set[name].draw(pen)
    b = pen.bounds
    return (b[0] + dx, b[1] + dy, b[2] + dx, b[3] + dy) if b else None


def _ink_between(glyph_set, name: str, lo: float, hi: float, upm: int):
    """(leftmost, rightmost) ink of a glyph between heights lo and hi (units), or None."""
    pen = kerning.ProfilePen(glyph_set, scale=1 / upm)
    glyph_set[name].draw(pen)
    left, right = pen.profiles()
    rows = (kerning.ROWS * upm >= lo) & (kerning.ROWS * upm <= hi) & ~np.isnan(right)
    return (float(np.nanmin(left[rows])) * upm, float(np.nanmax(right[rows])) * upm) if rows.any() else None


def placement(path: str) -> dict:
    """{character: what is wrong with its accent} for every two-component composite of the
    TrueType at ``path`` (empty: every accent sits on its base)."""
    tt = TTFont(path)
    glyf, gs, upm = tt["glyf"], tt.getGlyphSet(), tt["head"].unitsPerEm
    by_name = {n: chr(u) for u, n in tt.getBestCmap().items()}
    wrong = {}
    for name, char in by_name.items():
        g = glyf[name]
        if not g.isComposite() or len(g.components) != 2 or not charset.is_composite(char):
            continue
        (b, m) = g.components
        base, mark = _box(gs, b.glyphName, b.x, b.y), _box(gs, m.glyphName, m.x, m.y)
        if base is None or mark is None:
            wrong[char] = "an empty component"
            continue
        kind = unicodedata.normalize("NFD", char)[1]
        middle = (mark[0] + mark[2]) / 2
        if m.glyphName.startswith("caroncomb.alt"):  # beside the stem: right of the base's ink at its height
            ink = _ink_between(gs, b.glyphName, mark[1] - b.y, mark[3] - b.y, upm)
            if ink is not None and mark[0] < ink[1] + b.x - TOP_TOLERANCE:
                wrong[char] = f"the apostrophe (from x {mark[0]:.0f}) overlaps the base's ink (to x {ink[1]:.0f})"
            continue
        if kind in "\u0326\u0327\u0328" and char != "ģ":  # a mark below hangs from its head: its top part's middle
            head = _ink_between(gs, m.glyphName, mark[3] - m.y - HEAD * (mark[3] - mark[1]), mark[3] - m.y, upm)
            middle = (head[0] + head[1]) / 2 + m.x if head else middle
        if not base[0] <= middle <= base[2]:
            wrong[char] = f"the mark's middle {middle:.0f} is outside the base's width {base[0]:.0f}–{base[2]:.0f}"
        elif kind in "\u0326\u0327\u0328" and char != "ģ":
            if mark[1] >= 0:
                wrong[char] = f"the mark below stays above the baseline (its bottom at {mark[1]:.0f})"
        elif mark[1] < base[3] - TOP_TOLERANCE:
            wrong[char] = f"the mark's bottom {mark[1]:.0f} is inside the base's ink (top {base[3]:.0f})"
    return wrong
