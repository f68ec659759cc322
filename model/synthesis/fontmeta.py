"""What a generated font says of itself, chosen once per result: its metrics and style
(``font_info``), a monospace design's one advance (``fit_monospace``), its family name
(``family_name``, ``interpolation_family``, ``random_family``, ``check_family``) and where its
glyphs came from and what licence the whole font is under (``provenance``, ``docs/licences.md``).

- **Metrics**: references read from a font file carry that font's own
  (``model.outline.fontinfo.from_ttfont``); SVG references, interpolations and random draws
  take the median of the 5 training fonts nearest to the code (the style map's ``metrics``);
  without those, the canvas's convention (0.9 em above and 0.3 em below the baseline).
- **Monospace**: a monospace source gives every glyph its one advance (scaled like the other
  advances when the references' size differs) and ink wider than 96 % of it is condensed
  about the glyph's centre, in the result itself, so svg/, the fonts and the app agree.
- **Names**: a family a person can type, that fontconfig and CSS take without escaping
  (letters, digits and spaces: ``-``, ``:``, ``,`` and ``=`` are fontconfig pattern syntax) and
  that fits Windows' 31 characters; by default unique to the input and meaningful — a few-shot
  font "<the reference's family> DVF" (its width, weight and slope go into the style names),
  SVG references "Drawn <4 hex of their outlines> DVF", an interpolation "DejaVu Sans x Serif 50"
  (the shared first word said once; t in percent), a random draw "Random 7" ("Random 7 T120"
  at another temperature). A name the reference's licence reserves (an OFL Reserved Font Name,
  Bitstream and Vera under the Vera licence) is never used: "Studio <4 hex> DVF" instead.
- **Provenance**: per glyph the font it came from — the reference font for the references
  kept as given, a training font for a glyph of the pool source "nearest", else the model —
  and each font's licence entry (``model.data.licences``: taken from ``entries``, a dict full
  name → entry the pipeline passes in, else from ``Result.licences``). Name ID 0 lists the
  copyright of every font a glyph came from and the generator line; IDs 13/14 the licence the
  whole font can be shipped under (``licences.output_licence``; the model's glyphs bind
  nothing, so a font of generated glyphs alone is OFL-1.1); PROVENANCE.txt all of it glyph by
  glyph with each font's whole copyright and licence; a note for the person when a licence
  asks for its notice to travel with the glyphs (every licence but public-domain dedications
  does), when a glyph's licence is outside the policy, or when no licence covers the font.
"""
from __future__ import annotations

import hashlib
from dataclasses import replace

from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.transformPen import TransformPen

from model.data import licences as L
from model.data.licence_asset import for_style_map
from model.outline import fontinfo
from model.outline.fontinfo import FontInfo
from model.outline.glyph import CANVAS_EM, GlyphError, OutlinePen, draw_outline, path_data
from model.synthesis.settings import DEFAULTS, FORMATS

NEIGHBOURS = DEFAULTS.neighbours  # the training fonts whose metrics a font without a reference takes
FIT = DEFAULTS.mono_fit  # a monospace glyph's ink may fill this much of its cell
GENERATOR = "DeepVecFont studio (dual-modality vector font synthesis)"
OFL_URL = L.URLS["OFL"]
LICENCE_NOTE = "licence: "  # how a licence notice starts among a result's notes
MAX_FAMILY = FORMATS.max_family  # Windows' limit on name ID 1 (fontbakery's name/family_and_style_max_length)
DEFAULT_BUDGET = FORMATS.family_budget  # a default family leaves room in ID 1 for a style word such as " SemiBold"
SUFFIX = "DVF"


def font_info(style_map, z, refs, ranking=None) -> FontInfo:
    """The metrics and style of the module docstring, for a code and its references."""
    if refs is not None and getattr(refs, "info", None) is not None:
        return refs.info
    idx = ranking.nearest(NEIGHBOURS)[0] if ranking is not None else None
    info = style_map.font_info(z, NEIGHBOURS, idx) if style_map is not None else None
    return info or replace(fontinfo.DEFAULT, notes=[])


def safe_family(text: str) -> str:
    """``text`` with every character but letters, digits and spaces turned into a space, the
    spaces collapsed: a family fontconfig and CSS take without escaping."""
    return " ".join("".join(ch if ch.isalnum() else " " for ch in (text or "")).split())


def check_family(name: str | None, flag: str = "--family") -> str | None:
    """A family a person chose, as given when it is one (letters, digits and spaces, 1 to 31
    characters), GlyphError("options") saying why otherwise; None stays None (the default)."""
    if name is None:
        return None
    if not name.strip():
        raise GlyphError("options", f"{flag} is empty: give a family name, e.g. {flag} \"My Sans\"")
    bad = sorted({ch for ch in name if not (ch.isalnum() or ch == " ")})
    if bad:
        raise GlyphError("options", f"{flag} {name!r}: only letters, digits and spaces ({' '.join(bad)} are "
                                    "fontconfig pattern syntax or need escaping in CSS)")
    if len(name.strip()) > MAX_FAMILY:
        raise GlyphError("options", f"{flag}: at most {MAX_FAMILY} characters (Windows cuts longer family "
                                    f"names), not {len(name.strip())}")
    return " ".join(name.split())


def _code(*parts) -> str:
    """4 hex digits that tell inputs apart."""
    return hashlib.sha1("\x1f".join(str(p) for p in parts).encode()).hexdigest()[:4].upper()


def _fit(base: str, budget: int = DEFAULT_BUDGET, tail: str = "") -> str:
    """``base`` plus ``tail`` within ``budget`` characters: words dropped from the end of ``base``."""
    words = base.split()
    while len(words) > 1 and len(" ".join(words + ([tail] if tail else []))) > budget:
        words.pop()
    out = " ".join(words + ([tail] if tail else []))
    return out if len(out) <= budget else out[:budget].rstrip()


def _reserved(info: FontInfo | None) -> list:
    if info is None:
        return []
    return L.reserved_names(info.copyright, info.license)


def family_name(refs, info: FontInfo) -> str:
    """A few-shot font's family: its reference font's family without the width, weight and
    slope words (its style names say them) plus " DVF"; SVG references "Drawn <code> DVF"; a
    family the reference's licence reserves "Studio <code> DVF" (the module docstring)."""
    from_font = refs is not None and getattr(refs, "info", None) is not None
    if not from_font:
        outlines = getattr(refs, "outlines", {}) or {}
        return f"Drawn {_code(*(f'{c}:{path_data(outlines[c])}' for c in sorted(outlines)))} {SUFFIX}"
    base = safe_family(fontinfo.strip_style_words(info.family or refs.source, info.weight_class, info.width_class,
                                                  info.italic or info.oblique))
    low = base.lower()
    if not base or any(r.lower() in low for r in _reserved(info)):
        return f"Studio {_code(info.family, refs.source)} {SUFFIX}"
    # ID 1 takes the width and weight words too: the family keeps to what is left of 31 characters
    return _fit(base, min(DEFAULT_BUDGET, fontinfo.id1_room(info)), SUFFIX)


def _display(name: str) -> str:
    """A font's full name as an interpolation's family says it: "Regular" and "Book" dropped."""
    words = [w for w in safe_family(name).split() if w.lower() not in ("regular", "book", "normal", "roman")]
    return " ".join(words) or safe_family(name)


def interpolation_family(a: str, b: str, t: float) -> str:
    """"DejaVu Sans x Serif 50" for t = 0.5 between DejaVu Sans and DejaVu Serif: both fonts'
    names, the first words they share said once, t in percent; shortened with a code of the
    inputs where that is over the budget."""
    na, nb = _display(a).split(), _display(b).split()
    shared = 0
    while shared < min(len(na), len(nb)) - 1 and na[shared].lower() == nb[shared].lower():
        shared += 1
    pct = f"{round(100 * float(t))}"
    name = " ".join(na + ["x"] + nb[shared:] + [pct])
    if len(name) <= DEFAULT_BUDGET:
        return name
    code = _code(a, b, t)
    left = _fit(" ".join(na), 9)
    right = _fit(" ".join(nb[shared:] or nb), 8)
    return f"{left} x {right} {pct} {code}"[:DEFAULT_BUDGET].rstrip()


def random_family(seed: int, temperature: float, default: float | None = None) -> str:
    """"Random 7" (or "Random 7 T120" where the temperature is not the default one)."""
    default = DEFAULTS.random_temperature if default is None else default
    name = f"Random {int(seed)}"
    if abs(float(temperature) - float(default)) > 1e-9:
        name += f" T{round(100 * float(temperature))}"
    return name


def font_family(name: str) -> str:
    """The family a font is written under: ``name`` made safe (``safe_family``), within 31
    characters; "Generated" where nothing is left."""
    return _fit(safe_family(name), MAX_FAMILY) or "Generated"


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


def _flat(text: str) -> str:
    return " ".join((text or "").split())


def _short(text: str, n: int) -> str:
    """A licence text on one line, at most ``n`` characters, cut at a word's end."""
    flat = _flat(text)
    if len(flat) <= n:
        return flat
    return flat[:n - 1].rsplit(" ", 1)[0].rstrip(" ,;") + "…"


def _asks_notice(entry: dict) -> bool:
    """Whether a licence asks for its notice to travel: every licence but a public-domain
    dedication (no copyright held)."""
    return entry["class"] != "public-domain"


def licences(style_map, pool: dict, asset=None) -> dict:
    """full name → licence entry (``model.data.licences``) of every training font that lent a
    candidate to ``pool``: the licence asset's (``asset``, else the one shipped for this style
    map, ``model.data.licence_asset``) where it knows the font, else classified from the style
    map's own licence text."""
    lent = {x.detail for cands in pool.values() for x in cands if x.source == "nearest"}
    if style_map is None or not lent:
        return {}
    if asset is None:
        asset = for_style_map(style_map)
    out = {}
    for m in style_map.meta:
        if m["full_name"] in lent:
            known = asset.get(m["full_name"]) if asset is not None else None
            out[m["full_name"]] = known or _from_style_map(m.get("license") or "")
    return out


STYLE_MAP_TEXT = FORMATS.style_map_text  # characters of a licence text a style map keeps


def _from_style_map(text: str) -> dict:
    """The entry of a style map's (cut) licence text: classified, the cut word dropped and said."""
    e = L.as_entry(text)
    if len(text) >= STYLE_MAP_TEXT:
        e["license"] = L.clean(text).rsplit(None, 1)[0] + " […] (the style map keeps the first 120 characters; "\
            "the licence asset assets/font_licences.json holds the whole text)"
        e["copyright"] = e["copyright"] if e["copyright"].endswith(".") else ""
    return e


def reference_entry(refs) -> dict | None:
    """The licence entry of the references' font (None for SVG references: the person's own)."""
    info = getattr(refs, "info", None) if refs is not None else None
    if info is None:
        return None
    return L.entry(info.license, info.license_url, info.copyright)


def _glyph_sources(res) -> dict:
    """char → ("reference" | "nearest" | "blend" | "generated", font name or "") of the glyphs the
    font holds (a blend: its two fonts' names joined by " × ")."""
    out = {}
    kept = set(getattr(res, "kept", []) or [])
    for c in res.chars:
        if not res.final.get(c):
            continue
        i = res.choice.get(c)
        cands = res.pool.get(c, [])
        cand = cands[i] if i is not None and i < len(cands) else None
        if cand is not None and cand.source == "blend":
            out[c] = ("blend", cand.detail)
        elif c in kept:
            out[c] = ("reference", res.refs.source if res.refs is not None else "")
        elif cand is not None and cand.source == "nearest":
            out[c] = ("nearest", cand.detail)
        else:
            out[c] = ("generated", "")
    return out


def provenance(res, entries: dict | None = None, policy=None) -> dict:
    """What the font says of where its glyphs came from (the module docstring): {"description",
    "copyright" (ID 0), "license" (ID 13), "license_url" (ID 14), "license_name",
    "license_class", "license_problems", "references", "borrowed": [{font, class, license_name,
    license, copyright, url, origin, chars, allowed}], "glyphs": {char: font or "generated"},
    "notes"}. ``entries``: full name → licence entry (or licence text) of the fonts glyphs may
    come from (default: ``res.licences``); ``policy``: the licence policy the glyphs were lent
    under (``licences.allowed``; default: ``res.licence_policy`` where set, else "ofl"), for the notes."""
    policy = policy or getattr(res, "licence_policy", None) or L.DEFAULT_POLICY
    refs = res.refs
    known = dict(getattr(res, "licences", None) or {})
    known.update(entries or {})
    sources = _glyph_sources(res)
    ref_entry = reference_entry(refs)
    src = refs.source if refs is not None else ""
    borrowed = {}
    ends = getattr(getattr(res, "brief", None), "ends", None)
    for c, (kind, font) in sources.items():
        if kind == "nearest":
            borrowed.setdefault(font, []).append(c)
        elif kind == "blend":
            for name in ends.names:
                borrowed.setdefault(name, []).append(c)
    rows = []
    for font, cs in borrowed.items():
        e = L.as_entry(known.get(font, ""))
        rows.append({"font": font, "class": e["class"], "license_name": e["name"], "license": e["license"],
                     "copyright": e["copyright"], "url": e["url"], "origin": e.get("origin", ""),
                     "chars": "".join(cs), "allowed": L.allowed(e, policy)})
    kept = [c for c, (kind, _) in sources.items() if kind == "reference"]
    parts = [{"class": L.GENERATED}] if any(k == "generated" for k, _ in sources.values()) else []
    if kept and ref_entry is not None:
        parts.append(ref_entry)
    parts += [{"class": r["class"], "license": r["license"], "url": r["url"]} for r in rows]
    out = L.output_licence(parts)
    lines = []
    if kept and ref_entry is not None:
        lines.append(_flat(ref_entry["copyright"]) or f"glyphs of {src}: copyright not stated in the font")
    for r in rows:
        lines.append(_flat(r["copyright"]) or f"glyphs of {r['font']}: copyright not recorded")
    lines = list(dict.fromkeys(x.rstrip(" ;") for x in lines))
    lines.append(f"Glyphs generated by {GENERATOR}")
    copyright = "; ".join(lines)
    desc = f"Generated by {GENERATOR}"
    desc += f" from the references {''.join(refs.chars)} of {src}." if refs is not None else "."
    notes = []
    for r in rows:
        if _asks_notice(r):
            notes.append(f"{LICENCE_NOTE}{r['chars']} come from {r['font']}, whose licence ({r['license_name']}) "
                         f"asks that its notice go with the glyphs; it is in the font's copyright record and "
                         f"PROVENANCE.txt")
        if not r["allowed"]:
            notes.append(f"{LICENCE_NOTE}{r['chars']} come from {r['font']} under {r['license_name']}, which the "
                         f"licence policy '{policy}' does not allow")
    if out.cls == "none":
        notes.append(f"{LICENCE_NOTE}{out.text}")
    elif out.cls != "OFL":
        notes.append(f"{LICENCE_NOTE}the font as a whole is under the {out.name} (its strictest part), not the OFL")
    references = None
    if refs is not None:
        references = {"source": src, "chars": "".join(refs.chars), "kept": "".join(kept),
                      "license_class": ref_entry["class"] if ref_entry else "the person's own drawings",
                      "license": ref_entry["license"] if ref_entry else "", "copyright":
                      ref_entry["copyright"] if ref_entry else "", "url": ref_entry["url"] if ref_entry else ""}
    return {"description": desc, "copyright": copyright, "license": _flat(out.text), "license_text": out.text,
            "license_url": out.url,
            "license_name": out.name, "license_class": out.cls, "license_problems": list(out.problems),
            "references": references, "borrowed": rows,
            "glyphs": {c: (font or src or "the references") if kind != "generated" else "generated"
                       for c, (kind, font) in sources.items()},
            "notes": notes}


def provenance_text(prov: dict, family: str) -> str:
    """PROVENANCE.txt: the same facts for a person reading the zip — the licence of the whole
    font, the copyright lines, every glyph's source and every source font's whole copyright and
    licence."""
    lines = [family, "", prov["description"], "",
             f"Licence of the whole font: {prov.get('license_name', '')}", prov.get("license_text") or prov["license"]]
    if prov.get("license_url"):
        lines.append(prov["license_url"])
    lines += ["", "Copyright (name ID 0):", prov.get("copyright", ""), "", "Glyph by glyph:"]
    for c, font in prov.get("glyphs", {}).items():
        lines.append(f"  {c}  {font}")
    ref = prov.get("references")
    if ref and ref.get("kept"):
        lines += ["", f"The references {ref['kept']}, kept as given, are {ref['source']}'s own.",
                  f"  Licence: {ref['license_class']}", f"  Copyright: {ref['copyright'] or 'not stated'}"]
        if ref.get("url"):
            lines.append(f"  URL: {ref['url']}")
        if ref.get("license"):
            lines += ["  Licence text:"] + [f"    {x}" for x in ref["license"].splitlines()]
    elif ref:
        lines += ["", f"The references {ref['chars']} of {ref['source']} were drawn anew by the model."]
    if prov["borrowed"]:
        lines += ["", "Glyphs adapted from existing fonts:"]
        for r in prov["borrowed"]:
            lines += [f"  {r['chars']}: {r['font']}", f"    Licence: {r['license_name']} ({r['class']}; "
                      f"{r.get('origin') or 'as recorded'})", f"    Copyright: {r['copyright'] or 'not stated'}"]
            if r.get("url"):
                lines.append(f"    URL: {r['url']}")
            if r.get("license"):
                lines += ["    Licence text:"] + [f"      {x}" for x in r["license"].splitlines()]
    for p in prov.get("license_problems", []):
        lines.append(f"Not distributable: {p}.")
    return "\n".join(lines) + "\n"
