"""Reference glyphs from SVG files: reading what a designer exports and placing it on the canvas.

This package owns the way into the project for glyphs drawn outside a font: one SVG file per
glyph, as Inkscape, Illustrator, Figma, a font editor or the project itself writes them.

Public API (re-exported here; import from ``model.outline.svg``)
- ``read_svg_glyphs(items, chars=None, max_bytes=DEFAULT_MAX_BYTES, *, legacy=False, scale=1,
  shift_em=0) -> SvgGlyphs``: the whole job (``placement``): files → canonical canvas outlines,
  notes, advances and the letters whose advance was assumed (``guessed``); ``scale`` and
  ``shift_em`` are a person's correction of the placement. Em-box exports (a font editor's: viewBox height = the em, width = the advance,
  the baseline at y = 0 or where a y-flip puts it) are placed exactly with their advances;
  files sharing units get one fitted scale and baseline (``frames``); the rest one by one.
- ``read_svg_outline(data, name="glyph.svg", max_bytes=DEFAULT_MAX_BYTES) -> SvgOutline``
  and ``load_svg(source, name=None, max_bytes=DEFAULT_MAX_BYTES) -> SvgOutline``
  (``document``): one document → its filled outline in its own user units.
- ``char_from_filename(name) -> str | None`` (``names``): ``A_.svg`` → "A" (UFO),
  ``a.svg`` → "a", ``uni0041.svg`` → "A", ``glyph-A.svg`` → "A", ``ampersand.svg`` → "&".
- ``typical_extent(char) -> (top_em, bottom_em, description)`` and the heights
  ``CAP_EM``, ``XHEIGHT_EM``, ``ASCENDER_EM``, ``DESCENDER_EM`` (``extents``): where the
  ink of a letter usually lies; the basis of the placement, with where the numbers come from.
- Helpers others may use: ``parse_transform(text) -> fontTools Transform`` (an SVG transform
  list) and ``outline_bounds(outline) -> (xmin, ymin, xmax, ymax) | None`` (``geometry``).

The modules, one concept each: ``safexml`` (defused XML parsing), ``units`` (numbers and
lengths), ``geometry`` (transforms, viewBox, shapes, bounds), ``styles`` (CSS cascade and
paint), ``elements`` (the element walker), ``fills`` (the painter's model, skia-pathops),
``document`` (one file → one outline), ``extents`` (typical letter extents), ``names``
(letters from file names), ``frames`` (which files share a coordinate system and how each
maps onto the em: em boxes, shared units, one by one), ``placement`` (a set of files on the
canvas).

Every refusal or failure is a ``model.outline.glyph.GlyphError`` whose ``reason`` is one of
``too-large``, ``unreadable``, ``hostile-svg`` (entity declarations, external references,
absurd nesting), ``not-svg``, ``bad-svg`` (malformed XML, path data, numbers or
transforms), ``empty-glyph``, ``unknown-char``, ``duplicate-char``, ``bad-argument``.
"""
from model.outline.svg.document import DEFAULT_MAX_BYTES, SvgOutline, load_svg, read_svg_outline
from model.outline.svg.extents import ASCENDER_EM, CAP_EM, DESCENDER_EM, XHEIGHT_EM, typical_extent
from model.outline.svg.geometry import outline_bounds, parse_transform
from model.outline.svg.names import char_from_filename
from model.outline.svg.placement import SvgGlyphs, read_svg_glyphs

__all__ = ["ASCENDER_EM", "CAP_EM", "DEFAULT_MAX_BYTES", "DESCENDER_EM", "XHEIGHT_EM", "SvgGlyphs", "SvgOutline",
           "char_from_filename", "load_svg", "outline_bounds", "parse_transform", "read_svg_glyphs",
           "read_svg_outline", "typical_extent"]
