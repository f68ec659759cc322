"""How well SVG references land on the canvas: the same letters from a font file and from SVGs.

``measure(fonts=None, sets=("ABab", CHARS), conventions=CONVENTIONS, size=256) -> dict``
exports each font's letters as SVG files the way real tools write them, places every set
with ``model.outline.svg.read_svg_glyphs`` (as the app does: all the files of a set at
once) and scores each placed glyph against the same glyph read from the font file onto the
canvas (``model.outline.fonts`` + ``model.outline.glyph.render``): the mean absolute
difference of the two 256² coverage images, averaged over the glyphs of all fonts. Each set
is placed twice, ``before`` (``legacy=True``: the placement from before em boxes and shared
units were read) and ``after`` (the placement now). ``format_report(result)`` prints it;
``python -m model.cli.svg_placement`` runs it. The conventions (``CONVENTIONS``):

- ``em-box``: a font editor's em box, y down: ``viewBox="0 -ascender advance unitsPerEm"``,
  the outline in font units with y flipped in the path data, baseline at y = 0;
- ``fontforge``: FontForge's glyph export as its source (svg.c, ``_ExportSVG``) writes it:
  ``viewBox="min(0, xmin) min(ymin, -descent) advance em"`` around
  ``<g transform="matrix(1 0 0 -1 0 ascent)">``, the outline in font units, y up;
- ``drawing``: a drawing tool's export of one drawing: the viewBox is the glyph's box plus
  a 0.05 em margin in the drawing's coordinates (font units, y down, baseline at y = 0),
  width and height the viewBox's size (one user unit per px in every file);
- ``artboard``: the same, each file re-based onto its own artboard
  (``viewBox="0 0 w h"``), as artboard exports are: the units are shared, the baseline not.

Fonts without one of a set's letters skip that set (reported in ``skipped``).
"""
from __future__ import annotations

import glob
import math
import os
import statistics

import numpy as np
from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.svgPathPen import SVGPathPen
from fontTools.pens.transformPen import TransformPen
from fontTools.ttLib import TTFont, TTLibError

from model.outline.fonts import open_font
from model.outline.glyph import CHARS, GlyphError, path_data, render, svg_filename
from model.outline.svg import read_svg_glyphs

SVG_NS = 'xmlns="http://www.w3.org/2000/svg"'
CONVENTIONS = ("em-box", "fontforge", "drawing", "artboard")
MARGIN_EM = 0.05
DEJAVU_PATTERNS = ("/usr/share/fonts/truetype/dejavu/DejaVu*.ttf", "/usr/share/fonts/dejavu/DejaVu*.ttf",
                   "/usr/share/fonts/**/DejaVu*.ttf", "/usr/local/share/fonts/**/DejaVu*.ttf")


def dejavu_fonts() -> list[str]:
    """The DejaVu fonts on the machine, one path per file name."""
    seen: dict[str, str] = {}
    for pattern in DEJAVU_PATTERNS:
        for path in sorted(glob.glob(pattern, recursive=True)):
            seen.setdefault(os.path.basename(path), path)
    return [seen[k] for k in sorted(seen)]


class FontExport:
    """One font's glyphs written out as SVG files in each convention."""

    def __init__(self, path: str):
        self.font = TTFont(path, fontNumber=0, lazy=True)
        self.glyphs = self.font.getGlyphSet()
        self.cmap = self.font.getBestCmap() or {}
        self.upm = self.font["head"].unitsPerEm
        hhea = self.font["hhea"]
        asc, desc = hhea.ascent, -hhea.descent
        if asc + desc <= 0:
            asc, desc = 0.8 * self.upm, 0.2 * self.upm
        # FontForge keeps ascent + descent = em
        self.ascent = round(self.upm * asc / (asc + desc))
        self.descent = self.upm - self.ascent

    def has(self, char: str) -> bool:
        return ord(char) in self.cmap

    def _path(self, char: str, matrix) -> tuple[str, tuple | None]:
        name = self.cmap[ord(char)]
        pen = SVGPathPen(self.glyphs)
        bounds = BoundsPen(self.glyphs)
        self.glyphs[name].draw(TransformPen(pen, matrix))
        self.glyphs[name].draw(TransformPen(bounds, matrix))
        return pen.getCommands(), bounds.bounds

    def advance(self, char: str) -> float:
        return self.font["hmtx"][self.cmap[ord(char)]][0]

    def svg(self, char: str, convention: str) -> bytes:
        adv = self.advance(char)
        if convention == "em-box":
            d, _ = self._path(char, (1, 0, 0, -1, 0, 0))
            return (f'<svg {SVG_NS} viewBox="0 {-self.ascent:g} {adv:g} {self.upm:g}">'
                    f'<path d="{d}"/></svg>').encode()
        if convention == "fontforge":
            d, b = self._path(char, (1, 0, 0, 1, 0, 0))
            minx = min(0.0, b[0]) if b else 0.0
            miny = min(b[1], -self.descent) if b else -self.descent
            return (f'<?xml version="1.0" standalone="no"?>\n<svg {SVG_NS} version="1.1" viewBox="'
                    f'{math.floor(minx)} {math.floor(miny)} {math.ceil(adv)} {self.upm}">\n'
                    f'  <g transform="matrix(1 0 0 -1 0 {self.ascent})">\n'
                    f'   <path fill="currentColor"\nd="{d}" />\n  </g>\n\n</svg>\n').encode()
        d, b = self._path(char, (1, 0, 0, -1, 0, 0))
        m = MARGIN_EM * self.upm
        x, y, w, h = b[0] - m, b[1] - m, b[2] - b[0] + 2 * m, b[3] - b[1] + 2 * m
        if convention == "drawing":
            return (f'<svg {SVG_NS} width="{w:g}" height="{h:g}" viewBox="{x:g} {y:g} {w:g} {h:g}">'
                    f'<path d="{d}"/></svg>').encode()
        if convention == "artboard":
            return (f'<svg {SVG_NS} width="{w:g}" height="{h:g}" viewBox="0 0 {w:g} {h:g}">'
                    f'<g transform="translate({-x:g} {-y:g})"><path d="{d}"/></g></svg>').encode()
        raise ValueError(f"unknown convention {convention!r}")


def _kind(note: str) -> str:
    for key, kind in (("placed from its em box", "em box"), ("common transform", "common transform"),
                      ("common scale", "common scale"), ("placed by bounding box", "bounding box")):
        if key in note:
            return kind
    return "other"


def _l1(im, n: int, block: int) -> list[float]:
    """Mean |diff| of each glyph of ``block`` (1: before, 2: after) against block 0, the truth."""
    return [float(np.abs(im[i] - im[block * n + i]).mean()) for i in range(n)]


def _score_set(face, export: FontExport, letters: str, convention: str, size: int, studio=None) -> dict:
    """``studio``: "after" as the studio reads the files (the neighbours' placement across,
    ``model.synthesis.neighbours``), not the SVG reader alone."""
    items = [(svg_filename(c), export.svg(c, convention)) for c in letters]
    before = read_svg_glyphs(items, legacy=True)
    after = read_svg_glyphs(items) if studio is None else studio.references_from_svg(items, letters)
    truth = [face.outline(c) for c in letters]
    paths = [path_data(o) for o in truth]
    paths += [path_data(before.outlines[c]) for c in letters] + [path_data(after.outlines[c]) for c in letters]
    im = render(paths, size)
    n = len(letters)
    kinds = [_kind(note) for note in after.notes if "' placed" in note]
    return {"before": _l1(im, n, 1), "after": _l1(im, n, 2),
            "advance_before": [abs(before.advances[c] - face.advance(c)) for c in letters],
            "advance_after": [abs(after.advances[c] - face.advance(c)) for c in letters],
            "kinds": kinds}


def measure(fonts: list[str] | None = None, sets=("ABab", CHARS), conventions=CONVENTIONS, size: int = 256,
            studio=None) -> dict:
    """Mean L1 at ``size``² of each placed SVG reference against the font file's own canvas
    rendering, per convention and letter set, before and after (see the module docstring);
    with a ``studio``, "after" is the studio's reading (sets the model cannot read skipped)."""
    fonts = list(fonts) if fonts else dejavu_fonts()
    acc: dict[tuple, dict] = {}
    skipped, used = [], []
    for path in fonts:
        try:
            face = open_font(path)[0]
            export = FontExport(path)
        except (GlyphError, OSError, KeyError, TTLibError) as e:  # Type 1 and other non-sfnt files
            skipped.append(f"{os.path.basename(path)}: not read ({type(e).__name__}: {e})")
            continue
        used.append(os.path.basename(path))
        for letters in sets:
            missing = [c for c in letters if not face.has(c) or not export.has(c)]
            if missing:
                skipped.append(f"{os.path.basename(path)}: set {_set_name(letters)} lacks {' '.join(missing)}")
                continue
            for convention in conventions:
                try:
                    got = _score_set(face, export, letters, convention, size, studio)
                except GlyphError as e:  # over the checkpoint's command limit, a set too large
                    skipped.append(f"{os.path.basename(path)}: {convention} {_set_name(letters)} not read ({e})")
                    continue
                row = acc.setdefault((convention, _set_name(letters)), {k: [] for k in got})
                for k, v in got.items():
                    row[k].extend(v)
    rows = []
    for (convention, set_name), row in acc.items():
        kinds = {k: row["kinds"].count(k) for k in sorted(set(row["kinds"]))}
        rows.append({"convention": convention, "set": set_name, "glyphs": len(row["before"]),
                     "before": statistics.fmean(row["before"]), "after": statistics.fmean(row["after"]),
                     "worst_after": max(row["after"]),
                     "advance_error_before": statistics.fmean(row["advance_before"]),
                     "advance_error_after": statistics.fmean(row["advance_after"]), "read_as": kinds})
    return {"fonts": used, "skipped": skipped, "size": size, "rows": rows}


def _set_name(letters: str) -> str:
    return "52 letters" if letters == CHARS else letters


def format_report(result: dict) -> str:
    lines = [f"SVG references against the font file's canvas rendering: mean L1 at {result['size']}², "
             f"{len(result['fonts'])} fonts",
             f"{'convention':<11} {'set':<11} {'glyphs':>6} {'before':>8} {'after':>8} {'worst':>8} "
             f"{'adv.err before':>14} {'after':>8}  read as (after)"]
    for r in result["rows"]:
        kinds = ", ".join(f"{k} {n}" for k, n in r["read_as"].items())
        lines.append(f"{r['convention']:<11} {r['set']:<11} {r['glyphs']:>6} {r['before']:>8.5f} {r['after']:>8.5f} "
                     f"{r['worst_after']:>8.5f} {r['advance_error_before']:>14.5f} {r['advance_error_after']:>8.5f}"
                     f"  {kinds}")
    lines.append("before: legacy placement (per file, by bounding box); after: em boxes and shared units read; "
                 "adv.err: mean |advance − font's advance|, em")
    lines += [f"skipped: {s}" for s in result["skipped"]]
    return "\n".join(lines)


def few_shot_routes(studio, fonts: list[str], conventions=("em-box", "drawing"), letters: str = "ABab",
                    samples: int = 20, refine: bool = True) -> dict:
    """What placement costs the generated font: each font's ``letters`` given as the font
    file (the reference route) and as SVG exports in each convention, the whole pipeline run
    from each (same seed), and the other letters scored against the font at 256² (mean L1).
    → {"fonts": [{font, route: l1}], "mean": {route: l1}, "ratio": {convention: mean / font's}}."""
    others = [c for c in CHARS if c not in letters]
    rows = []
    for path in fonts:
        face, export = open_font(path)[0], FontExport(path)
        truth = render([path_data(face.outline(c)) for c in others], 256)
        routes = {"font": studio.references_from_font(path, letters)}
        for conv in conventions:
            routes[conv] = studio.references_from_svg([(svg_filename(c), export.svg(c, conv)) for c in letters],
                                                      letters)
        row = {"font": os.path.basename(path)}
        for name, refs in routes.items():
            res = studio.generate(studio.code(refs), refs, samples=samples, refine=refine, seed=0)
            got = render([path_data(res.final.get(c) or []) for c in others], 256)
            row[name] = float(np.abs(got - truth).mean())
        rows.append(row)
    names = ["font", *conventions]
    mean = {k: float(np.mean([r[k] for r in rows])) for k in names}
    return {"fonts": rows, "mean": mean, "ratio": {k: mean[k] / mean["font"] for k in conventions}}
