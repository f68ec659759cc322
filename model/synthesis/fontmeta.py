"""What a generated font says of itself, chosen once per result: its metrics and style
(``font_info``), a monospace design's one advance (``fit_monospace``), its family name
(``family_name``) and where its glyphs came from (``provenance``).

- **Metrics**: references read from a font file carry that font's own
  (``model.outline.fontinfo.from_ttfont``); SVG references, interpolations and random draws
  take the median of the 5 training fonts nearest to the code (the style map's ``metrics``);
  without those, the canvas's convention (0.9 em above and 0.3 em below the baseline).
- **Monospace**: a monospace source gives every glyph its one advance (scaled like the other
  advances when the references' size differs) and ink wider than 96 % of it is condensed
  about the glyph's centre, in the result itself, so svg/, the fonts and the app agree.
- **Provenance**: the references (and, when they are kept as given, their font's licence),
  the existing fonts whose glyphs won a character (pool source "nearest") with their
  licences, and a note for the person when a licence asks for its notice to travel with
  the glyphs (every licence but public-domain dedications does).
"""
from __future__ import annotations

from dataclasses import replace

from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.transformPen import TransformPen

from model.outline import fontinfo
from model.outline.fontinfo import FontInfo
from model.outline.glyph import CANVAS_EM, OutlinePen, draw_outline

NEIGHBOURS = 5
FIT = 0.96  # a monospace glyph's ink may fill this much of its cell
GENERATOR = "DeepVecFont studio (dual-modality vector font synthesis)"
NO_NOTICE = ("public domain", "cc0", "unlicense")
OFL_URL = "https://openfontlicense.org"
LICENCE_NOTE = "licence: "  # how a licence notice starts among a result's notes


def font_info(style_map, z, refs, ranking=None) -> FontInfo:
    """The metrics and style of the module docstring, for a code and its references."""
    if refs is not None and getattr(refs, "info", None) is not None:
        return refs.info
    idx = ranking.nearest(NEIGHBOURS)[0] if ranking is not None else None
    info = style_map.font_info(z, NEIGHBOURS, idx) if style_map is not None else None
    return info or replace(fontinfo.DEFAULT, notes=[])


def family_name(refs, info: FontInfo) -> str:
    """A few-shot font's family: its reference font's family (not its full name: the style
    words follow the weight and slope) plus " DVF"; SVG references: "SVG references DVF"."""
    base = (info.family if refs is not None and getattr(refs, "info", None) is not None else "") or refs.source
    return f"{base} DVF"


def _fitted(outline, k: float, dx: float):
    """The outline condensed by ``k`` about the canvas's centre, then moved ``dx`` (canvas units)."""
    pen = OutlinePen()
    draw_outline(outline, TransformPen(pen, (k, 0, 0, 1, 0.5 * (1 - k) + dx, 0)))
    return pen.outline()


def fit_monospace(final: dict, advances: dict, info: FontInfo, kept=()) -> list:
    """Give every glyph of a monospace design its one advance (``advances``, in place) and
    fit its ink inside the cell (``final``, in place; the references too: a cell is a cell):
    condensed about its centre to at most ``FIT`` of the cell, then moved in where it still
    pokes out → the characters changed. Nothing changes for a proportional design. ``kept``:
    the references kept as given, whose own advances set the cell when they are known."""
    if not info.fixed_pitch or not info.fixed_advance:
        return []
    adv = info.fixed_advance
    known = sorted(advances[c] for c in kept if c in advances)
    if known:  # references of another size than their font's advance: keep their scale
        adv = known[len(known) // 2]
    changed = []
    for c in list(advances):
        advances[c] = adv
        o = final.get(c)
        b = BoundsPen(None)
        draw_outline(o or [], b)
        if not b.bounds:
            continue
        width = (b.bounds[2] - b.bounds[0]) * CANVAS_EM
        k = min(1.0, FIT * adv / width) if width else 1.0
        # the ink's edges in em from the cell's left edge (the canvas is centred on the advance)
        left = ((0.5 + k * (b.bounds[0] - 0.5)) - 0.5) * CANVAS_EM + adv / 2
        right = ((0.5 + k * (b.bounds[2] - 0.5)) - 0.5) * CANVAS_EM + adv / 2
        margin = (1 - FIT) / 2 * adv
        shift = max(0.0, margin - left) - max(0.0, right - (adv - margin))
        if k < 1.0 or shift:
            final[c] = _fitted(o, k, shift / CANVAS_EM)
            changed.append(c)
    return changed


def _short(text: str, n: int) -> str:
    """A licence text on one line, at most ``n`` characters."""
    flat = " ".join((text or "").split())
    return flat if len(flat) <= n else flat[:n - 1].rstrip() + "…"


def _asks_notice(license_text: str) -> bool:
    """Whether a licence asks for its notice to travel: any licence text, unless it only
    dedicates the work to the public domain (no copyright held)."""
    low = (license_text or "").lower()
    if not low.strip():
        return False
    held = "copyright" in low or "(c)" in low or "©" in low or "licen" in low
    return held or not any(k in low for k in NO_NOTICE)


def licences(style_map, pool: dict) -> dict:
    """full name → licence of every training font that lent a candidate to ``pool``."""
    lent = {x.detail for cands in pool.values() for x in cands if x.source == "nearest"}
    if style_map is None or not lent:
        return {}
    return {m["full_name"]: m.get("license") or "" for m in style_map.meta if m["full_name"] in lent}


def provenance(res) -> dict:
    """{"description", "license", "license_url", "borrowed": [{font, license, chars}],
    "notes"} for the font's name table, the zip's PROVENANCE.txt and the person."""
    refs, licences = res.refs, res.licences
    borrowed = {}
    for c, i in res.choice.items():
        cand = res.pool.get(c, [])[i] if i is not None and i < len(res.pool.get(c, [])) else None
        if cand is not None and cand.source == "nearest" and res.final.get(c):
            borrowed.setdefault(cand.detail, []).append(c)
    rows = [{"font": f, "license": _short(licences.get(f, ""), 500), "chars": "".join(cs)} for f, cs in borrowed.items()]
    kept = [c for c in getattr(res, "kept", [])]
    ref_info = getattr(refs, "info", None) if refs is not None else None
    src = refs.source if refs is not None else ""
    desc = f"Generated by {GENERATOR}"
    desc += f" from the references {''.join(refs.chars)} of {src}." if refs is not None else "."
    parts = []
    if kept and ref_info is not None and ref_info.license:
        parts.append(f"The glyphs {''.join(kept)} are {src}'s own: {_short(ref_info.license, 300)}")
    for r in rows:
        parts.append(f"The glyphs {r['chars']} are adapted from {r['font']} ({_short(r['license'], 200) or 'licence unknown'})")
    license_text = " ".join(parts) or "The glyphs were generated; no glyph of an existing font is included."
    notes = []
    for r in rows:
        if _asks_notice(r["license"]):
            notes.append(f"{LICENCE_NOTE}{r['chars']} come from {r['font']}, whose licence ({_short(r['license'], 80)}) "
                         f"asks that its notice go with the glyphs; it is in the font's licence record and "
                         f"PROVENANCE.txt")
    url = OFL_URL if any("ofl" in r["license"].lower() or "open font license" in r["license"].lower()
                         for r in rows) else ""
    return {"description": desc, "license": license_text, "license_url": url, "borrowed": rows, "notes": notes}


def provenance_text(prov: dict, family: str) -> str:
    """PROVENANCE.txt: the same facts for a person reading the zip."""
    lines = [f"{family}", "", prov["description"], "", "Licences of what the font contains:", prov["license"]]
    if prov["borrowed"]:
        lines += ["", "Glyphs adapted from existing fonts:"]
        lines += [f"  {r['chars']}: {r['font']} — {r['license'] or 'licence unknown'}" for r in prov["borrowed"]]
    return "\n".join(lines) + "\n"
