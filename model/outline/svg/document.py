"""One SVG document → its filled outline, in the document's own user units.

- ``read_svg_outline(data, name="glyph.svg", max_bytes=DEFAULT_MAX_BYTES) -> SvgOutline``:
  one document (bytes or text) → its filled outline in the root viewBox's coordinates (y
  down), with the notes and the coordinate frame;
- ``load_svg(source, name=None, max_bytes=DEFAULT_MAX_BYTES) -> SvgOutline``: the same from
  a path or bytes; a file is measured before it is read.

The document is parsed by ``model.outline.svg.safexml``, walked by
``model.outline.svg.elements`` and its fills resolved by ``model.outline.svg.fills``.
GlyphError reasons: ``too-large`` (over ``max_bytes``, 5 MB by default), ``unreadable``,
``hostile-svg``, ``not-svg``, ``bad-svg``, ``empty-glyph`` (no filled outline, with why),
``bad-argument``.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field

from model.outline.glyph import GlyphError, signed_area
from model.outline.svg.elements import ElementReader
from model.outline.svg.fills import combine_layers
from model.outline.svg.geometry import outline_bounds, parse_viewbox
from model.outline.svg.safexml import SVG_NS, parse_xml, split_tag

DEFAULT_MAX_BYTES = 5_000_000


@dataclass
class SvgOutline:
    """One SVG document's filled outline, before placement.

    ``outline`` is in the root's user units (viewBox coordinates, y down), filled nonzero,
    not yet canonical. ``frame`` identifies the coordinate system (viewBox, width, height,
    preserveAspectRatio as written): documents with equal frames were drawn on the same
    page. ``on_canvas`` is true for the project's own canvas (viewBox 0 0 1 1). ``flip`` is
    ``(x, y)``, where the drawing's origin lands in user units, when all the ink is drawn y up
    under one y-flip transform (a font editor's ``matrix(1 0 0 -1 0 ascent)``: the glyph's
    origin on the baseline), else ``None``."""

    name: str
    outline: list
    frame: tuple
    on_canvas: bool
    notes: list[str] = field(default_factory=list)
    flip: tuple | None = None

    @property
    def bounds(self):
        return outline_bounds(self.outline)


_COUNT_NOTES = {
    "stroked-only": "stroked-only shape{s} ignored (no fill; only filled outlines are read)",
    "unfilled": "shape{s} with fill=\"none\" ignored",
    "stroke-ignored": "stroke{s} of filled shapes ignored (only fills are read)",
    "text": "text element{s} not read (convert text to outlines/paths before exporting)",
    "image": "embedded image{s} not read (trace bitmaps to paths)",
    "foreign-object": "foreignObject element{s} not read",
    "hidden": "hidden element{s} skipped",
    "clip": "clip path{s}/mask{s} not applied (the unclipped shapes are read)",
    "use-external": "<use> of another file not followed",
    "use-missing": "<use> of a missing id ignored",
    "css": "CSS rules with complex selectors not applied",
}

_EMPTY_WHY = {
    "stroked-only": "its shapes are only stroked, turn strokes into outlines (Stroke to Path)",
    "unfilled": 'its shapes have fill="none"',
    "text": "text is not read, convert it to paths",
    "image": "embedded images are not read",
    "hidden": "hidden elements are skipped",
}


def read_svg_outline(data: bytes | str, name: str = "glyph.svg", max_bytes: int = DEFAULT_MAX_BYTES) -> SvgOutline:
    """One SVG document → its filled outline in its own user units (see ``SvgOutline``).

    Raises GlyphError: ``too-large``, ``hostile-svg``, ``not-svg``, ``bad-svg``,
    ``empty-glyph``."""
    if not isinstance(data, (bytes, bytearray, memoryview, str)):
        raise GlyphError("bad-argument", f"{name}: expected the SVG's bytes or text, got {type(data).__name__}")
    if isinstance(data, memoryview):
        data = data.tobytes()
    if len(data) > max_bytes:
        raise GlyphError("too-large", f"{name}: {len(data) / 1e6:.1f} MB, more than the {max_bytes / 1e6:g} MB "
                         "limit for one glyph SVG")
    root = parse_xml(data, name)
    ns, local = split_tag(root.tag)
    if local != "svg" or ns not in (SVG_NS, ""):
        raise GlyphError("not-svg", f"{name}: XML, but not SVG (the root element is <{local}>)")
    reader = ElementReader(root, name)
    reader.read()
    outline, notes = combine_layers(reader.layers, name)
    counts = dict(reader.counts)
    counts.pop("foreign", None)  # editor metadata (sodipodi:namedview, i:pgf): nothing to tell
    for key, text in _COUNT_NOTES.items():
        n = counts.get(key)
        if n:
            notes.append(text if key == "css" else f"{n} {text.format(s='s' if n > 1 else '')}")
    notes = [f"{name}: {n}" for n in notes]
    area = sum(abs(signed_area(c)) for c in outline)
    b = outline_bounds(outline) if outline else None
    if not outline or b is None or b[2] - b[0] <= 0 or b[3] - b[1] <= 0 or area <= 1e-9 * max(
            (b[2] - b[0]) * (b[3] - b[1]), 1e-300):
        why = [text for key, text in _EMPTY_WHY.items() if counts.get(key)]
        if any(layer.paper for layer in reader.layers):
            why.append("white shapes count as paper, not ink")
        detail = f": {'; '.join(why)}" if why else ""
        raise GlyphError("empty-glyph", f"{name}: no filled outline to read{detail}")
    vb = parse_viewbox(root, name)
    frame = (vb, (root.get("width") or "").strip(), (root.get("height") or "").strip(),
             (root.get("preserveAspectRatio") or "").strip())
    on_canvas = vb == (0.0, 0.0, 1.0, 1.0) and not frame[3].startswith("none")
    return SvgOutline(name, outline, frame, on_canvas, notes, _flip(reader))


def _flip(reader: ElementReader) -> tuple | None:
    """Where the drawing's origin lands, when every ink layer is drawn y up under the same
    axis-aligned flip (nested translates below the flip, as components are, do not matter)."""
    ink = [f for layer, f in zip(reader.layers, reader.flipped) if not layer.paper and not layer.background]
    if not ink or not all(ink) or len(reader.flips) != 1:
        return None
    xx, xy, yx, yy, dx, dy = next(iter(reader.flips))
    if xy != 0 or yx != 0 or xx <= 0 or yy >= 0:
        return None
    return dx, dy


def load_svg(source, name: str | None = None, max_bytes: int = DEFAULT_MAX_BYTES) -> SvgOutline:
    """``read_svg_outline`` for bytes or a path; a file is measured before it is read, so
    an oversized one costs nothing."""
    if isinstance(source, (str, os.PathLike)):
        path = os.fspath(source)
        name = name or os.path.basename(path)
        try:
            size = os.stat(path).st_size
            if size > max_bytes:
                raise GlyphError("too-large", f"{name}: {size / 1e6:.1f} MB, more than the {max_bytes / 1e6:g} MB "
                                 "limit for one glyph SVG")
            with open(path, "rb") as f:
                data = f.read(max_bytes + 1)  # the file may have grown since stat
        except GlyphError:
            raise
        except OSError as e:
            raise GlyphError("unreadable", f"{name}: cannot read the file ({e.strerror or e})") from None
        return read_svg_outline(data, name, max_bytes)
    return read_svg_outline(source, name or "glyph.svg", max_bytes)
