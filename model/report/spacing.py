"""How a font spaces its pairs, measured as a reader sees it: each pair shaped by HarfBuzz
(uharfbuzz: the font's own advances and GPOS kerning, as browsers and pango set text) and
its visual gap taken from the two glyphs' outlines (``model.outline.kerning.pair_gap``).

``pair_gaps(font, pairs)`` → {pair: gap in em, kerned and not}; ``compare(source, generated)``
sets the same pairs in two fonts and reports the mean |difference| of their gaps, with and
without the generated font's kerning; ``self_kerning(font)`` runs the project's kerning on a
font's own outlines and compares the result with the kerning its designer made — the check
that the algorithm kerns as designers do.
"""
from __future__ import annotations

import numpy as np
import uharfbuzz as hb
from fontTools.ttLib import TTFont

from model.outline import kerning
from model.outline.charset import FULL

PAIRS = ("AV", "AW", "AY", "AT", "LT", "LV", "LY", "To", "Ta", "Te", "Ty", "Tr", "Yo", "Ya", "Ye", "Va",
         "Ve", "Vo", "Wa", "We", "Wo", "P.", "P,", "F.", "F,", "T.", "Y.", "V.", "r.", "y.", "v.", "ky", "rv",
         "'A", "A'", "L'", "\"A", "fo", "av", "yo", "ov", "(A", "A)", "/A", "A/")


def _shaper(path: str):
    with open(path, "rb") as f:
        blob = hb.Blob(f.read())
    return hb.Font(hb.Face(blob))


def _advance(font, text: str, kern: bool) -> int:
    """The first glyph's advance in ``text`` (units), with or without the kern feature."""
    buf = hb.Buffer()
    buf.add_str(text)
    buf.guess_segment_properties()
    hb.shape(font, buf, {"kern": kern})
    return buf.glyph_positions[0].x_advance


def profiles(tt: TTFont) -> tuple:
    """(char → (left, right) profiles in em, char → advance in em) of a font's set characters."""
    upm = tt["head"].unitsPerEm
    cmap, gs = tt.getBestCmap(), tt.getGlyphSet()
    prof, adv = {}, {}
    for c in FULL:
        name = cmap.get(ord(c))
        if name is None:
            continue
        pen = kerning.ProfilePen(gs, scale=1 / upm)
        gs[name].draw(pen)
        prof[c] = pen.profiles()
        adv[c] = tt["hmtx"][name][0] / upm
    return prof, adv


def pair_gaps(path: str, pairs=PAIRS) -> dict:
    """{pair: (gap unkerned, gap kerned)} in em for the pairs the font has both glyphs of."""
    tt, font = TTFont(path), _shaper(path)
    upm = tt["head"].unitsPerEm
    prof, _ = profiles(tt)
    out = {}
    for p in pairs:
        if p[0] not in prof or p[1] not in prof:
            continue
        plain, kerned = _advance(font, p, False) / upm, _advance(font, p, True) / upm
        gaps = (kerning.pair_gap(prof[p[0]], plain, prof[p[1]]), kerning.pair_gap(prof[p[0]], kerned, prof[p[1]]))
        if np.isfinite(gaps).all():
            out[p] = gaps
    return out


def compare(source: str, generated: str, pairs=PAIRS) -> dict:
    """The generated font's pair gaps against the source's (kerned): mean |Δ| in em without
    and with the generated font's kerning, over the pairs both fonts have."""
    src, gen = pair_gaps(source, pairs), pair_gaps(generated, pairs)
    common = [p for p in src if p in gen]
    if not common:
        return {"pairs": 0}
    plain = [abs(gen[p][0] - src[p][1]) for p in common]
    kerned = [abs(gen[p][1] - src[p][1]) for p in common]
    return {"pairs": len(common), "unkerned": float(np.mean(plain)), "kerned": float(np.mean(kerned)),
            "per_pair": {p: {"source": round(src[p][1], 4), "generated": round(gen[p][0], 4),
                             "generated_kerned": round(gen[p][1], 4)} for p in common}}


def self_kerning(path: str, pairs=PAIRS, strength: float = kerning.STRENGTH, depth: float = kerning.DEPTH_EM,
                 measured=None) -> dict:
    """The project's kerning computed from a font's own outlines and advances, against the
    font's own kerning, in visual gap (em) over ``pairs``: mean |Δ| to the designer's
    kerned gaps unkerned and with the computed kerning. ``measured``: (profiles, advances,
    pair_gaps) already read, to try several settings on one font."""
    prof, adv, src = measured or (*profiles(TTFont(path)), pair_gaps(path, pairs))
    classes = kerning.class_pairs(kerning.compute(prof, adv, 1000, strength, depth))
    plain, ours = [], []
    for p, (unkerned, kerned) in src.items():
        k = kerning.kerned_value(classes, p[0], p[1]) / 1000
        plain.append(abs(unkerned - kerned))
        ours.append(abs(kerning.pair_gap(prof[p[0]], adv[p[0]] + k, prof[p[1]]) - kerned))
    return {"pairs": len(src), "unkerned": float(np.mean(plain)) if plain else float("nan"),
            "computed": float(np.mean(ours)) if ours else float("nan")}


def kerned_fonts(paths, limit: int = 24, min_pairs: int = 30) -> list:
    """(path, profiles, advances, pair gaps) of up to ``limit`` fonts among ``paths`` that have
    kerning (their pairs move by ≥ 0.01 em on average) and at least ``min_pairs`` of ``PAIRS``."""
    out = []
    for path in paths:
        if len(out) >= limit:
            break
        try:
            tt = TTFont(path)
            if "GPOS" not in tt and "kern" not in tt:
                continue
            src = pair_gaps(path)
        except Exception:  # a font the shaper or fontTools cannot read is simply not used
            continue
        if len(src) >= min_pairs and np.mean([abs(u - k) for u, k in src.values()]) >= 0.01:
            out.append((path, *profiles(tt), src))
    return out


def calibrate(fonts: list, strengths, depths) -> list:
    """[(strength, depth, mean |Δ| unkerned, mean |Δ| computed)] over ``kerned_fonts``' fonts."""
    rows = []
    for s in strengths:
        for d in depths:
            r = [self_kerning(f[0], strength=s, depth=d, measured=f[1:]) for f in fonts]
            rows.append((s, d, float(np.mean([x["unkerned"] for x in r])), float(np.mean([x["computed"] for x in r]))))
    return rows
