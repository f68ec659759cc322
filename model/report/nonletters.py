"""The glyphs beyond the letters, judged against the fonts that draw them, and what a written
font covers.

For each evaluated font, every character of the checkpoint's set beyond the 52 letters that the
test font has (its dataset ``present`` mask) is compared at 256² (mean L1, ink = 1) with the
generated font's refined glyph, grouped as ``model.outline.charset.group_of`` groups them
(digits, punctuation, symbols, marks). The floor beside it is the same glyph taken from DejaVu
Sans as it is — one well-made font standing in for every design; a model that draws the
design's own glyphs should beat it.

``covered`` of a written font: its code points of GF Latin Core, the pangrams HarfBuzz set with
a .notdef, and the accents that do not sit on their base (``model.report.coverage``).
"""
from __future__ import annotations

import os

import numpy as np

from model.data.dataset import load_split
from model.outline import charset
from model.outline.fonts import open_font
from model.outline.glyph import GlyphTensor, decode, path_data, render
from model.report import coverage

FLOOR_FONT = "DejaVuSans.ttf"
RARE = 0.5  # a character fewer than this share of the training fonts draw is reported alone
FLOOR_DIRS = ("/usr/share/fonts/truetype/dejavu", "/usr/share/fonts/dejavu", "/usr/share/fonts/TTF")


def floor_face():
    """DejaVu Sans's face, or None where the machine has none."""
    for d in FLOOR_DIRS:
        p = os.path.join(d, FLOOR_FONT)
        if os.path.exists(p):
            return open_font(p)[0]
    return None


class NonLetters:
    """The test split read with the checkpoint's whole set, and the L1s gathered per group."""

    def __init__(self, data: str, split_name: str, chars: str):
        self.chars = [c for c in chars if c not in charset.LETTERS]
        self.split = load_split(data, split_name, chars=chars) if self.chars else None
        self.face = floor_face()
        self.l1 = {"pool": {}, "DejaVu Sans": {}}
        self.by_char = {}  # char → the pool's L1 on every evaluated font that draws it

    def truth(self, row: int) -> dict:
        """The test font's own glyphs beyond the letters (those it has)."""
        shard, j = self.split.locate(row)
        full = self.split.chars
        present = np.asarray(self.split.get("present", row)) if "present" in shard else np.ones(len(full), bool)
        out = {}
        for c in self.chars:
            i = full.index(c)
            if present[i]:
                g = decode(GlyphTensor(np.asarray(shard["types"][j][i]), np.asarray(shard["args"][j][i]),
                                       np.asarray(shard["pos"][j][i])))
                if g:
                    out[c] = g
        return out

    def add(self, row: int, final: dict) -> None:
        """One font's refined glyphs (char → outline) against its truth, and the floor's."""
        if self.split is None:
            return
        truth = self.truth(row)
        chars = [c for c in truth if final.get(c)]
        if not chars:
            return
        gt = render([path_data(truth[c]) for c in chars], 256)
        ours = render([path_data(final[c]) for c in chars], 256)
        floor = [c for c in chars if self.face is not None and self.face.has(c)]
        theirs = render([path_data(self.face.outline(c)) for c in floor], 256) if floor else None
        for k, c in enumerate(chars):
            group = charset.group_of(c)
            self.l1["pool"].setdefault(group, []).append(float(np.abs(ours[k] - gt[k]).mean()))
            self.by_char.setdefault(c, []).append(self.l1["pool"][group][-1])
            if c in floor:
                self.l1["DejaVu Sans"].setdefault(group, []).append(
                    float(np.abs(theirs[floor.index(c)] - gt[k]).mean()))

    def table(self) -> dict:
        """{method: {group: {"l1": mean, "glyphs": n}}}."""
        return {m: {g: {"l1": float(np.mean(v)), "glyphs": len(v)} for g, v in sorted(groups.items())}
                for m, groups in self.l1.items() if groups}

    def rare(self, share: dict, below: float = RARE) -> dict:
        """{char: {"l1": the pool's mean, "fonts": n, "share": its share of the training fonts}}
        for the characters fewer than ``below`` of the training fonts draw (``share``: char →
        share, the library's ``present`` mask)."""
        return {c: {"l1": float(np.mean(v)), "fonts": len(v), "share": float(share[c])}
                for c, v in sorted(self.by_char.items(), key=lambda kv: share.get(kv[0], 1.0))
                if share.get(c, 1.0) < below}


def covered(font_path: str) -> dict:
    """GF Latin Core coverage of a written TrueType, its pangrams' .notdefs, misplaced accents."""
    n, missing = coverage.covered(font_path)
    notdef = {lang: chars for lang, chars in coverage.shaped(font_path).items() if chars}
    return {"covered": n, "of": len(charset.LATIN_CORE), "missing": "".join(missing),
            "notdef_languages": sorted(notdef), "misplaced": sorted(coverage.placement(font_path))}


def markdown(table: dict, cover: list, rare: dict | None = None) -> list:
    """The report's lines: L1 per group beside the floor, the rare characters one by one, and
    the coverage of the written fonts."""
    lines = []
    if table:
        groups = sorted({g for t in table.values() for g in t})
        lines += ["", "Glyphs beyond the letters, refined, against the test fonts that draw them (L1 at 256², "
                      "`model/report/nonletters.py`; DejaVu Sans's own glyph as the floor):", "",
                  "| group | " + " | ".join(table) + " |", "|---|" + "---|" * len(table)]
        for g in groups:
            cells = [f"{t[g]['l1']:.4f} ({t[g]['glyphs']})" if g in t else "" for t in table.values()]
            lines.append(f"| {g} | " + " | ".join(cells) + " |")
    if rare:
        lines += ["", "Characters fewer than half the training fonts draw, refined, against the test fonts that "
                      "draw them: " + ", ".join(f"{c} {v['l1']:.4f} ({v['fonts']} fonts; {v['share']:.0%} of the "
                                                 f"training fonts)" for c, v in rare.items()) + "."]
    if cover:
        n = np.mean([c["covered"] for c in cover])
        full = sum(c["covered"] == c["of"] for c in cover)
        notdef = sum(bool(c["notdef_languages"]) for c in cover)
        misplaced = sum(len(c["misplaced"]) for c in cover)
        lines += ["", f"GF Latin Core: {n:.1f} of {cover[0]['of']} code points a font on average, all of them in "
                      f"{full} of {len(cover)} fonts; the pangrams of {len(coverage.PANGRAMS)} languages set with a "
                      f".notdef in {notdef} fonts; accents off their base: {misplaced} in all."]
    return lines
