"""Where the ink of a letter usually lies: the basis of placing an SVG glyph on the canvas.

``typical_extent(char) -> (top_em, bottom_em, description)`` gives the typical vertical
extent of a letter's ink in em above the baseline (``has_typical_extent(char)``: whether the
table knows it); ``side_bearing(char)`` the side bearing (em, per side) assumed when the
advance is unknown. The numbers: cap height 0.70 em,
x-height 0.50 em, ascenders 0.72 em and descenders 0.22 em below the baseline are the usual
typographic round figures; overshoots, descender depths and the odd letters (Q's tail, t,
i, j) follow the medians measured over 41 regular text faces, where cap height was 0.69 em,
x-height 0.48 em (0.49 at round tops), ascenders 0.72 em, descenders 0.21-0.22 em.
"""
from __future__ import annotations

# Typical vertical extents, in em above the baseline (see the module docstring).
CAP_EM = 0.70
XHEIGHT_EM = 0.50
ASCENDER_EM = 0.72
DESCENDER_EM = -0.22
OVERSHOOT_EM = 0.01
SIDE_BEARING_EM = 0.045  # per side, for letters with upright sides
TIGHT_SIDE_BEARING_EM = 0.015  # diagonal and open letters sit closer to their advance

_TIGHT = set("AJKTVWXYZfjkrtvwxyz")
_EXTENTS: dict[str, tuple[float, float, str]] = {}


def _set(chars: str, top: float, bottom: float, what: str):
    for c in chars:
        _EXTENTS[c] = (top, bottom, what)


_set("ABDEFHIKLMNPRTVWXYZ", CAP_EM, 0.0, f"cap height {CAP_EM:.2f} em")
_set("CGOS", CAP_EM + OVERSHOOT_EM, -OVERSHOOT_EM, f"cap height {CAP_EM:.2f} em (round, with overshoot)")
_set("U", CAP_EM, -OVERSHOOT_EM, f"cap height {CAP_EM:.2f} em")
_set("J", CAP_EM, -2 * OVERSHOOT_EM, f"cap height {CAP_EM:.2f} em")
_set("Q", CAP_EM + OVERSHOOT_EM, -0.15, f"cap height {CAP_EM:.2f} em down to a tail 0.15 em below the baseline")
_set("vwxz", XHEIGHT_EM, 0.0, f"x-height {XHEIGHT_EM:.2f} em")
_set("mnr", XHEIGHT_EM + OVERSHOOT_EM, 0.0, f"x-height {XHEIGHT_EM:.2f} em (arched, with overshoot)")
_set("aceosu", XHEIGHT_EM + OVERSHOOT_EM, -OVERSHOOT_EM, f"x-height {XHEIGHT_EM:.2f} em (round, with overshoot)")
_set("fhkl", ASCENDER_EM, 0.0, f"ascender {ASCENDER_EM:.2f} em")
_set("bd", ASCENDER_EM, -OVERSHOOT_EM, f"ascender {ASCENDER_EM:.2f} em")
_set("i", 0.71, 0.0, "dot top 0.71 em")
_set("t", 0.64, -OVERSHOOT_EM, "stem top 0.64 em")
_set("pq", XHEIGHT_EM + OVERSHOOT_EM, -0.21, f"x-height {XHEIGHT_EM:.2f} em down to a descender 0.21 em")
_DESCENDS = f"x-height {XHEIGHT_EM:.2f} em down to a descender {-DESCENDER_EM:.2f} em"
_set("g", XHEIGHT_EM + OVERSHOOT_EM, DESCENDER_EM, _DESCENDS)
_set("y", XHEIGHT_EM, DESCENDER_EM, _DESCENDS)
_set("j", 0.71, DESCENDER_EM, f"dot top 0.71 em down to a descender {-DESCENDER_EM:.2f} em")
_set("0123456789", CAP_EM, 0.0, f"figure height {CAP_EM:.2f} em")


def typical_extent(char: str | None) -> tuple[float, float, str]:
    """(top, bottom, description): where the ink of ``char`` usually lies, in em above the
    baseline. Characters outside the table are assumed to stand on the baseline at cap
    height, which is right for most symbols a designer would draw as a reference."""
    if char in _EXTENTS:
        return _EXTENTS[char]
    return CAP_EM, 0.0, f"cap height {CAP_EM:.2f} em (assumed: '{char}' is not in the table)"


def side_bearing(char: str | None) -> float:
    return TIGHT_SIDE_BEARING_EM if char in _TIGHT else SIDE_BEARING_EM


def has_typical_extent(char: str | None) -> bool:
    """Whether ``typical_extent`` knows the letter (or figure) rather than assuming cap height."""
    return char in _EXTENTS
