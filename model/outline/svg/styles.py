"""The cascade and the paint of SVG elements: what fills, what is paper, what is hidden.

- ``PROPERTIES``: the presentation properties read (fill, fill-rule, fill-opacity, opacity,
  stroke, display, visibility, color); ``INHERITED``: those a child inherits;
- ``parse_declarations(text)``: a ``style`` attribute or CSS block → its properties;
- ``parse_css(text, start) -> (rules, skipped)``: ``<style>`` rules with simple selectors
  (``tag``, ``.class``, ``#id`` and their compounds), the kind design tools write, as
  ``CssRule`` objects with their specificity; ``skipped`` says whether anything else was left out;
- ``paint_kind(value, color)`` → ``"none"``, ``"ink"`` or ``"paper"``: what a fill does to a
  black-on-white glyph (only near-white, every channel at least 240 of 255, is paper; every
  other colour, gradient or pattern is ink);
- ``parse_opacity(value)``: a number or percentage, 1 when unreadable.
"""
from __future__ import annotations

import re
from dataclasses import dataclass


_CSS_RULE = re.compile(r"([^{}]+)\{([^{}]*)\}")
_SIMPLE_SELECTOR = re.compile(r"(\*|[A-Za-z][\w-]*)?((?:[.#][\w-]+)*)")
PROPERTIES = {"fill", "fill-rule", "fill-opacity", "opacity", "stroke", "display", "visibility", "color"}
INHERITED = ("fill", "fill-rule", "fill-opacity", "stroke", "visibility", "color")


def parse_declarations(text: str) -> dict[str, str]:
    out = {}
    for part in text.split(";"):
        if ":" in part:
            key, value = part.split(":", 1)
            key = key.strip().lower()
            if key in PROPERTIES:
                out[key] = value.replace("!important", "").strip()
    return out


@dataclass
class CssRule:
    specificity: tuple[int, int, int]
    order: int
    tag: str | None
    classes: frozenset
    ident: str | None
    declarations: dict


def parse_css(text: str, start: int) -> tuple[list[CssRule], bool]:
    """Rules with simple selectors (``tag``, ``.class``, ``#id`` and their compounds), the
    kind design tools write; the flag says whether anything else was left out."""
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    rules, skipped = [], False
    for i, m in enumerate(_CSS_RULE.finditer(text)):
        decls = parse_declarations(m.group(2))
        for sel in m.group(1).split(","):
            sel = sel.strip()
            if sel.startswith("@") or not sel:
                skipped = True
                continue
            sm = _SIMPLE_SELECTOR.fullmatch(sel)
            if not sm or not (sm.group(1) or sm.group(2)):
                skipped = True
                continue
            tag = sm.group(1) if sm.group(1) not in (None, "*") else None
            parts = re.findall(r"([.#])([\w-]+)", sm.group(2))
            classes = frozenset(v for k, v in parts if k == ".")
            ids = [v for k, v in parts if k == "#"]
            rules.append(CssRule((len(ids), len(classes), 1 if tag else 0), start + i, tag, classes,
                                  ids[0] if ids else None, decls))
    return rules, skipped


_HEX_COLOR = re.compile(r"#([0-9a-f]{3,4}|[0-9a-f]{6}|[0-9a-f]{8})")
_RGB_COLOR = re.compile(r"rgba?\(([^)]*)\)")


def paint_kind(value: str | None, color: str | None) -> str:
    """'none', 'ink' or 'paper' for a fill value: what the fill does to a black-on-white
    glyph. Only (near) white is paper; every other colour, gradient or pattern is ink."""
    v = (value or "black").strip().lower()
    if v in ("none", "transparent"):
        return "none"
    if v == "currentcolor":
        return paint_kind(color or "black", None)
    if v.startswith("url("):
        return "ink"
    rgb, alpha = None, 1.0
    m = _HEX_COLOR.fullmatch(v)
    if m:
        h = m.group(1)
        if len(h) in (3, 4):
            h = "".join(ch * 2 for ch in h)
        rgb = [int(h[i:i + 2], 16) for i in (0, 2, 4)]
        if len(h) == 8:
            alpha = int(h[6:8], 16) / 255
    m = _RGB_COLOR.fullmatch(v)
    if m:
        parts = [p.strip() for p in re.split(r"[,\s/]+", m.group(1).strip()) if p.strip()]
        try:
            vals = [float(p[:-1]) * 2.55 if p.endswith("%") else float(p) for p in parts[:3]]
            rgb = vals if len(vals) == 3 else None
            if len(parts) > 3:
                alpha = float(parts[3][:-1]) / 100 if parts[3].endswith("%") else float(parts[3])
        except ValueError:
            rgb = None
    if v == "white":
        rgb = [255, 255, 255]
    if alpha <= 0:
        return "none"
    if rgb is not None and min(rgb) >= 240:
        return "paper"
    return "ink"


def parse_opacity(value: str | None) -> float:
    if value is None:
        return 1.0
    try:
        v = value.strip()
        return float(v[:-1]) / 100 if v.endswith("%") else float(v)
    except ValueError:
        return 1.0
