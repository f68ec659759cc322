"""Coordinate systems: which SVG files of a set share one, and how each maps onto the em.

``plan(svgs, letters, legacy=False) -> (placements, notes)``: for every file not on the
project's canvas a ``Placement`` (SVG user units per em, the user y of the baseline and,
where the file states them, the user x of the glyph's origin and its advance in em), and
notes saying what was read and what was assumed. The readings, tried in this order:

1. Em-box exports. A font editor writes one file per glyph whose viewBox is the glyph's em
   box: its height is the font's em (unitsPerEm), its width the glyph's advance, and the
   baseline sits at one y whatever the width. Files whose viewBoxes share a height and a
   baseline are one coordinate system: the em, the baseline and each advance are read, not
   guessed. The baseline comes from
   - a y-flip above all the ink (FontForge's glyph export, read in its source, svg.c
     ``_ExportSVG``: ``viewBox="minx -descent advance em"`` around
     ``<g transform="matrix(1 0 0 -1 0 ascent)">`` with the outline in font units, y up; the
     same for any writer of ``scale(1,-1)`` or ``matrix(1 0 0 -1 x y)``): the baseline is
     where the flip puts y = 0 and the glyph's origin where it puts x = 0;
   - a viewBox that starts above y = 0 and ends below it, the outline y down
     (``viewBox="0 -ascender advance em"``): the baseline is y = 0, the origin x = 0;
   - a viewBox that starts at y = 0, the em as a page whose top is the ascender line
     (FontForge's documented import convention, viewBox ``0 0 … 1000`` with the baseline at
     y = ascent; an em-high Illustrator artboard or Inkscape page): the em is read and one
     baseline fitted for the set as for shared units below (two files at least, whose letters
     agree on it).
   A reading is taken only where it is plausible: for all but a quarter of the files (a J
   with a tail, an italic f) the viewBox is not the ink's box with an even margin (that is a
   drawing's export), the ink lies within the advance give or take 0.15 em, and each known
   letter's top and bottom lie within 0.25 and 0.15 em of where that letter usually does
   (``model.outline.svg.extents``); and the em the letters imply is within 30 % of the
   viewBox height (15 % when the baseline is fitted).
2. Shared units. Files that state their size in the same units (the same length per user
   unit from width/height over the viewBox, or no viewBox, where a user unit is a px), or that
   have the very same frame, were drawn at one scale. One scale is fitted for the set, the
   median over the files of the scale each letter's typical extent implies, and one
   baseline, the median of where the bottoms of the letters that stand on it (not J, Q or
   descenders, whose depths vary by font) put it, when those agree within 0.03 em (from five
   letters on, between the 10th and 90th percentiles: an italic f's tail does not decide) —
   the viewBoxes are windows onto one drawing. When they do not (each file re-based to its own
   box, as artboard exports are), every file keeps its own baseline under the common scale.
   Where the fitted em lies within 20 % of a usual unitsPerEm (1000, 2048, 2000, 1024, 4096:
   the likeliest by the corpus' frequencies and the fit's spread) the set was drawn in font
   units, as a drawing tool keeps them when a font editor's outlines are pasted or exported
   into it, and the em is taken to be that number (the notes say so). Letters whose implied
   scales differ by more than a factor two (from five letters on, the 90th over the 10th
   percentile) were not drawn at one size: they are placed one by one.
3. One by one: each file from its own letter's typical extent (the box's height gives the
   scale, its bottom the baseline), with a note when the set's units are unrelated.

``legacy=True`` is the placement from before em boxes and shared units were read (identical
frames shared one transform, everything else one by one), kept to measure the difference
(``model.report.svg_placement``).
"""
from __future__ import annotations

import math
import statistics
from dataclasses import dataclass

from model.outline.glyph import GlyphError
from model.outline.svg.document import SvgOutline
from model.outline.svg.extents import has_typical_extent, typical_extent
from model.outline.svg.geometry import viewbox_transform
from model.outline.svg.units import parse_length

INK_MARGIN_EM = 0.15  # how far ink may stand outside its advance in an em-box export
TOP_TOLERANCE_EM = 0.25
BOTTOM_TOLERANCE_EM = 0.15
SIZE_TOLERANCE = 0.30  # the letters' implied em against the viewBox height, baseline read
FITTED_SIZE_TOLERANCE = 0.15  # the same where the baseline has to be fitted
HUG_TOLERANCE = 0.002  # em: a viewBox this close to an even margin around the ink is a drawing's box
MAX_ODD_FILES = 0.25  # the share of a set's files that may look unlike em boxes (J's tail, an italic f)
BASELINE_AGREEMENT_EM = 0.03  # the spread of the baselines the letters standing on it imply
ANCHOR_DEPTH_EM = 0.015  # letters whose ink ends at most this far below the baseline stand on it
MAX_SCALE_SPREAD = 2.0
# the unitsPerEm fonts use, with how many of the 4706 faces of the corpus (data/corpus75) use
# each; a set drawn in units whose fitted em lands near one was drawn in font units
USUAL_UNITS_PER_EM = {1000: 3839, 2048: 487, 2000: 206, 1024: 64, 4096: 10}
FIT_SPREAD = 0.05  # the spread (sd of the log) of an em fitted from four letters' typical extents
# how far a fitted em may lie from a usual unitsPerEm and still be taken as it: the fit
# assumes a cap height of 0.70 em: 95 % of the training fonts that state one (3,492 in the
# style map's metrics) imply an em within 20 % (cap heights 0.58–0.84 em), 84 % within 8 %. On 14 fonts of
# families never trained on, A B a b exported as a drawing tool does (font units): 8 % read
# 0.0254 mean L1 at 256², 20 % 0.0165; DejaVu's 22 unchanged (0.0299). A set drawn at another
# scale that lands within it is placed wrong by up to that much: the app's preview shows it,
# and its scale control corrects it.
USUAL_EM_TOLERANCE = 0.20


@dataclass
class Placement:
    """How one file maps onto the em (the canvas follows from it)."""

    scale: float  # SVG user units per em
    baseline: float  # user y of the baseline (y down)
    how: str  # for the file's note
    origin: float | None = None  # user x of the glyph's origin, where the file states it
    advance: float | None = None  # em, where the file states it


@dataclass
class Estimate:
    scale: float  # SVG user units per em
    baseline: float  # SVG y of the baseline (y down)
    what: str


def estimate(bounds, char) -> Estimate:
    """Scale and baseline from a letter's ink box and where that letter's ink usually lies."""
    top, bottom, what = typical_extent(char)
    scale = (bounds[3] - bounds[1]) / (top - bottom)
    baseline = bounds[3] + bottom * scale
    if bottom == 0:
        where = "baseline at the bottom"
    elif bottom > -0.05:
        where = f"baseline {-bottom:.2f} em above the bottom (overshoot)"
    else:
        where = f"baseline {-bottom:.2f} em above the bottom (descender)"
    return Estimate(scale, baseline, f"{where}; scale from {what}")


def describe_frame(frame) -> str:
    vb, w, h, _ = frame
    parts = []
    if vb is not None:
        parts.append("viewBox " + " ".join(f"{v:g}" for v in vb))
    if w or h:
        parts.append(f"size {w or '?'} x {h or '?'}")
    return ", ".join(parts) or "no viewBox or size"


def unit_of(frame) -> float | None:
    """px per user unit where the file states it (SVG: without a viewBox a user unit is a px;
    with one, width and height over it), else None."""
    vb, w, h, par = frame
    if vb is None:
        return 1.0
    try:
        wl = parse_length(w, 100.0, None, "width", "") if w and "%" not in w else None
        hl = parse_length(h, 100.0, None, "height", "") if h and "%" not in h else None
    except GlyphError:
        return None
    if not wl or not hl or wl <= 0 or hl <= 0:
        return None
    return viewbox_transform(vb, wl, hl, par).xx


# ------------------------------------------------------------------------------- em boxes


@dataclass
class _EmBox:
    em: float  # user units per em: the viewBox height
    origin: float  # user x of the glyph's origin
    baseline: float | None  # user y of the baseline; None: fitted for the set
    width: float  # the advance in user units: the viewBox width
    convention: str


def _em_box(svg: SvgOutline) -> _EmBox | None:
    vb, _, _, par = svg.frame
    if vb is None or par.startswith("none"):
        return None
    x, y, w, h = vb
    origin = 0.0 if x <= 0.0 < x + w else x
    if svg.flip is not None:
        fx, fy = svg.flip
        return _EmBox(h, fx, fy, w, f"y up under a flip, as FontForge exports a glyph: baseline at y = {fy:g}, "
                                    f"origin at x = {fx:g}")
    if y < 0.0 < y + h:
        return _EmBox(h, origin, 0.0, w, "y down with the baseline at y = 0, viewBox 0 -ascender advance em")
    return _EmBox(h, origin, None, w, "the em as the page, its top the ascender line: FontForge's import "
                                      "convention, an em-high artboard or page")


def _em_key(box: _EmBox, vb) -> tuple:
    em = f"{box.em:.9g}"
    if box.baseline is None:
        return em, "fitted", round(vb[1] / box.em, 6) + 0.0
    return em, "read", round(box.baseline / box.em, 6) + 0.0


def _file_problem(svg: SvgOutline, char: str, box: _EmBox, baseline: float) -> str | None:
    """Why one file does not read as an em box, or None."""
    b, vb, em = svg.bounds, svg.frame[0], box.em
    margins = (b[0] - vb[0], b[1] - vb[1], vb[0] + vb[2] - b[2], vb[1] + vb[3] - b[3])
    if max(margins) - min(margins) <= HUG_TOLERANCE * em:
        return f"{svg.name}: the viewBox is the ink's box with an even margin, a drawing's export"
    if b[0] < box.origin - INK_MARGIN_EM * em or b[2] > box.origin + box.width + INK_MARGIN_EM * em:
        return f"{svg.name}: the ink lies outside the viewBox's advance"
    top, bottom = (baseline - b[1]) / em, (baseline - b[3]) / em
    t, bt, _ = typical_extent(char)
    if has_typical_extent(char):
        if abs(top - t) > TOP_TOLERANCE_EM or abs(bottom - bt) > BOTTOM_TOLERANCE_EM:
            return f"{svg.name}: '{char}' would reach from {bottom:.2f} to {top:.2f} em"
    elif top > 1.2 or bottom < -0.6:
        return f"{svg.name}: '{char}' would reach from {bottom:.2f} to {top:.2f} em"
    return None


def _em_box_problem(members, boxes, baselines, svgs, letters) -> str | None:
    """Why the em-box reading does not fit the set, or None when it does: most files must
    look like em boxes (a letter of unusual shape, a J with a tail, may not) and the em the
    letters imply must be near the viewBox height."""
    problems = [p for i in members if (p := _file_problem(svgs[i], letters[i], boxes[i], baselines[i]))]
    if len(problems) > MAX_ODD_FILES * len(members):
        return "; ".join(problems[:3]) + (f" and {len(problems) - 3} more" if len(problems) > 3 else "")
    ratio = statistics.median(estimate(svgs[i].bounds, letters[i]).scale / boxes[i].em for i in members)
    tolerance = FITTED_SIZE_TOLERANCE if boxes[members[0]].baseline is None else SIZE_TOLERANCE
    if abs(ratio - 1.0) > tolerance:
        return f"the letters imply an em of {ratio:.2f} viewBox heights"
    return None


def _plan_em_boxes(svgs, letters, todo, notes) -> dict[int, Placement]:
    boxes = {i: box for i in todo if (box := _em_box(svgs[i])) is not None}
    groups: dict[tuple, list[int]] = {}
    for i, box in boxes.items():
        groups.setdefault(_em_key(box, svgs[i].frame[0]), []).append(i)
    out: dict[int, Placement] = {}
    for members in groups.values():
        first = boxes[members[0]]
        names = ", ".join(svgs[i].name for i in members)
        fitted = first.baseline is None
        if fitted:
            common, _ = _fit_baseline(members, svgs, letters, first.em)
            if len(members) < 2 or common is None:
                continue  # one page, or letters that do not stand on one line: not an em page
            baselines = {i: common for i in members}
        else:
            baselines = {i: boxes[i].baseline for i in members}
        problem = _em_box_problem(members, boxes, baselines, svgs, letters)
        if problem:
            if svgs[members[0]].flip is not None:
                notes.append(f"{names}: drawn y up like a font editor's export, but not read as an em box ({problem})")
            continue
        plural = "s" if len(members) > 1 else ""
        where = (f"one baseline fitted for the set at y = {baselines[members[0]]:.4g}" if fitted else
                 "the baseline read from the file" + plural)
        notes.append(f"{names}: em-box export{plural} ({first.convention}): one coordinate system, 1 em = "
                     f"{first.em:g} units (the viewBox height), {where}, each advance the viewBox width")
        for i in members:
            box = boxes[i]
            how = (f"placed from its em box (1 em = {box.em:g} units, baseline at y = {baselines[i]:.4g}"
                   f"{', fitted' if fitted else ''})")
            out[i] = Placement(box.em, baselines[i], how, box.origin, box.width / box.em)
    return out


# ---------------------------------------------------------------------------- shared units


def _describe_units(key: tuple, frame) -> str:
    if key[0] == "frame":
        return describe_frame(frame)
    if frame[0] is None:
        return "no viewBox: user units are px"
    return f"1 user unit = {float(key[1]):.4g} px, from width and height over the viewBox"


def _usual_em(scale: float) -> float | None:
    """The usual unitsPerEm a fitted em most likely is (the corpus' frequencies times how well
    each explains the fit), where one lies within the tolerance: the drawing is in font units."""
    def score(u):
        return math.log(USUAL_UNITS_PER_EM[u]) - math.log(scale / u) ** 2 / (2 * FIT_SPREAD ** 2)
    best = max(USUAL_UNITS_PER_EM, key=score)
    return float(best) if abs(math.log(scale / best)) <= math.log(1.0 + USUAL_EM_TOLERANCE) else None


def _fit_words(fitted: float, snapped: float | None) -> str:
    words = f"the median of the per-letter estimates: 1 em = {fitted:.4g} units"
    if snapped:
        words += (f", within {USUAL_EM_TOLERANCE:.0%} of {snapped:g}, a usual unitsPerEm: taken as drawn in font "
                  f"units, 1 em = {snapped:g} units")
    return words


def _stands_on_baseline(char: str) -> bool:
    return has_typical_extent(char) and typical_extent(char)[1] > -ANCHOR_DEPTH_EM


def _deciles(values: list[float]) -> tuple[float, float]:
    """The lowest and highest value, or, from five values on, the 10th and 90th percentiles:
    one letter of odd shape (a short j, an italic f with a tail) does not decide."""
    if len(values) < 5:
        return min(values), max(values)
    d = statistics.quantiles(values, n=10, method="inclusive")
    return d[0], d[-1]


def _spread(scales: list[float], legacy: bool) -> float:
    """How far the letters' implied scales disagree, as a factor."""
    low, high = (min(scales), max(scales)) if legacy else _deciles(scales)
    return high / low


def _fit_baseline(members, svgs, letters, scale) -> tuple[float | None, dict[int, float]]:
    """Where each file's letter puts the baseline at this scale, and the one baseline of the
    set: the median of the letters standing on it (tails and descenders vary by font), or None
    when those disagree by more than ``BASELINE_AGREEMENT_EM``."""
    own = {i: svgs[i].bounds[3] + typical_extent(letters[i])[1] * scale for i in members}
    anchors = [own[i] for i in members if _stands_on_baseline(letters[i])]
    if len(anchors) < 2:
        anchors = list(own.values())
    low, high = _deciles(anchors)
    return (statistics.median(anchors) if high - low <= BASELINE_AGREEMENT_EM * scale else None), own


def _common(members, where, svgs, letters, est, notes, legacy) -> dict[int, Placement] | None:
    """One scale (and, where the files agree on it, one baseline) for files in one system."""
    names = ", ".join(svgs[i].name for i in members)
    scales = [est[i].scale for i in members]
    spread = _spread(scales, legacy)
    if spread > MAX_SCALE_SPREAD:
        # a factor two between letters means they were not drawn at one size
        notes.append(f"{names}: same coordinate system ({where}) but sizes disagree by {spread:.1f}x; "
                     "placed one by one")
        return None
    scale = statistics.median(scales)
    fitted, snapped = scale, None if legacy else _usual_em(scale)
    if snapped:
        scale = snapped
    if legacy:
        common = statistics.median(est[j].baseline for j in members)
        own = {i: common for i in members}
    else:
        common, own = _fit_baseline(members, svgs, letters, scale)
    if common is not None:
        notes.append(f"{names}: same coordinate system ({where}); one common placement, {_fit_words(fitted, snapped)}, "
                     f"baseline at y = {common:.4g}")
        how = "placed with the common transform (relative sizes and baselines kept)"
        return {i: Placement(scale, common, how) for i in members}
    notes.append(f"{names}: same units ({where}); one common scale, {_fit_words(fitted, snapped)}; the files do "
                 "not agree on a baseline (each viewBox is its own box), so each letter's baseline comes from its "
                 "own bottom")
    how = "placed with the common scale (relative sizes kept) and its own baseline"
    return {i: Placement(scale, own[i], how) for i in members}


def _plan_shared(svgs, letters, todo, notes, legacy) -> dict[int, Placement]:
    groups: dict[tuple, list[int]] = {}
    for i in todo:
        unit = None if legacy else unit_of(svgs[i].frame)
        key = ("frame", svgs[i].frame) if unit is None else ("unit", f"{unit:.6g}")
        groups.setdefault(key, []).append(i)
    est = {i: estimate(svgs[i].bounds, letters[i]) for i in todo}
    out: dict[int, Placement] = {}
    for key, members in groups.items():
        if len(members) > 1:
            placed = _common(members, _describe_units(key, svgs[members[0]].frame), svgs, letters, est, notes,
                             legacy)
            if placed:
                out.update(placed)
                continue
        for i in members:
            e = est[i]
            out[i] = Placement(e.scale, e.baseline, f"placed by bounding box; {e.what}")
    if not legacy and len(groups) > 1:
        names = ", ".join(svgs[i].name for i in todo)
        kinds = "; ".join(f"{', '.join(svgs[i].name for i in m)}: {_describe_units(k, svgs[m[0]].frame)}"
                          for k, m in groups.items())
        notes.append(f"{names}: unrelated units ({kinds}); no common scale, so each group of files in one "
                     "coordinate system (or each file) is placed on its own")
    return out


def plan(svgs: list[SvgOutline], letters: list[str], legacy: bool = False) -> tuple[dict[int, Placement], list[str]]:
    """A ``Placement`` for every file not on the project's canvas, and the notes."""
    notes: list[str] = []
    todo = [i for i, svg in enumerate(svgs) if not svg.on_canvas]
    placements = {} if legacy else _plan_em_boxes(svgs, letters, todo, notes)
    rest = [i for i in todo if i not in placements]
    placements.update(_plan_shared(svgs, letters, rest, notes, legacy))
    return placements, notes
