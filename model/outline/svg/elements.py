"""The element reader: walks one parsed SVG document and collects its painted fills.

``ElementReader(root, name).read()`` fills ``layers`` (``model.outline.svg.fills.Layer``, in
document order), ``counts`` (what was left out, by kind, for the notes), ``flipped`` (per
layer: drawn with the y axis pointing up) and ``flips`` (the transforms at which the y axis
turned up, e.g. a font editor's ``matrix(1 0 0 -1 0 ascent)``: where the drawing's own
origin, the glyph's origin on the baseline, lands in the document). Geometry enters
through fontTools pens: ``<path d>`` through ``fontTools.svgLib.path.parse_path`` (every
command, arcs included), basic shapes drawn as lines and cubics, each behind a
``TransformPen`` that carries the element's full transform (viewBox, nested ``<svg>``,
``<use>``, group and element transforms). What does not paint a fill is left out and
counted: strokes, text, images, ``fill="none"``, hidden elements,
``<defs>``/``<clipPath>``/``<mask>``/``<style>`` and other non-rendered content,
foreign-namespace elements (Inkscape/Illustrator metadata).

Limits (GlyphError reasons): more than ``MAX_ELEMENTS`` elements after expanding ``<use>``
is ``too-large``; nesting deeper than ``MAX_DEPTH`` or ``<use>`` deeper than
``MAX_USE_DEPTH`` is ``hostile-svg``; a self-referencing ``<use>``, unreadable path data or
coordinates beyond ``MAX_COORDINATE`` (where float32 boolean operations and placement lose
the shape) are ``bad-svg``.
"""
from __future__ import annotations

import math
import re

from fontTools.misc.transform import Identity
from fontTools.pens.transformPen import TransformPen
from fontTools.svgLib.path import parse_path

from model.outline.glyph import GlyphError, OutlinePen
from model.outline.svg.fills import Layer
from model.outline.svg.geometry import (draw_ellipse, draw_rect, outline_bounds, parse_transform, parse_viewbox,
                                        viewbox_transform)
from model.outline.svg.safexml import SVG_NS, XLINK_NS, split_tag
from model.outline.svg.styles import INHERITED, PROPERTIES, CssRule, paint_kind, parse_css, parse_declarations, \
    parse_opacity
from model.outline.svg.units import parse_length, parse_numbers

_NOT_A_NUMBER = re.compile(r"(?i)\b(nan|inf(inity)?)\b")

MAX_DEPTH = 256  # element nesting; far beyond any real export, well below Python's stack
MAX_ELEMENTS = 20_000  # elements visited after expanding <use>; guards against <use> bombs
MAX_USE_DEPTH = 16
MAX_COORDINATE = 1e12


class ElementReader:
    """Walks one parsed document and collects its painted fills as layers."""

    def __init__(self, root, name: str):
        self.root = root
        self.name = name
        self.layers: list[Layer] = []
        self.flipped: list[bool] = []  # per layer: drawn under a y-flip (y up, as fonts draw)
        self.flips: set[tuple] = set()  # the transforms at which the y axis turned up
        self.counts: dict[str, int] = {}
        self.ids = {}
        self.rules: list[CssRule] = []
        self.visits = 0
        self.viewport = None  # (x, y, w, h) of the root in user units, for background detection
        css_skipped = False
        for el in root.iter():
            ns, local = split_tag(el.tag)
            if ns not in (SVG_NS, ""):
                continue
            ident = el.get("id")
            if ident is not None and ident not in self.ids:
                self.ids[ident] = el
            if local == "style" and (el.get("type") or "text/css").lower() == "text/css":
                rules, skipped = parse_css("".join(el.itertext()), len(self.rules))
                self.rules.extend(rules)
                css_skipped |= skipped
        if css_skipped:
            self._count("css")

    def _count(self, what: str, n: int = 1):
        self.counts[what] = self.counts.get(what, 0) + n

    def _specified(self, el, local: str) -> dict:
        """Presentation attributes < matching CSS rules < the style attribute."""
        props = {k: v.strip() for k, v in el.attrib.items() if k in PROPERTIES}
        if self.rules:
            classes = set((el.get("class") or "").split())
            ident = el.get("id")
            hits = [r for r in self.rules
                    if (r.tag is None or r.tag == local) and r.classes <= classes
                    and (r.ident is None or r.ident == ident)]
            for r in sorted(hits, key=lambda r: (r.specificity, r.order)):
                props.update(r.declarations)
        if el.get("style"):
            props.update(parse_declarations(el.get("style")))
        return props

    def read(self) -> None:
        name = self.name
        vb = parse_viewbox(self.root, name)
        ctm = Identity
        width, height = self.root.get("width"), self.root.get("height")
        if vb is not None:
            ref_w, ref_h = vb[2], vb[3]
            self.viewport = vb
            par = (self.root.get("preserveAspectRatio") or "").split()
            w = parse_length(width, 100.0, None, "width", name) if width and "%" not in width else None
            h = parse_length(height, 100.0, None, "height", name) if height and "%" not in height else None
            if par and par[0] == "none" and w and h and w > 0 and h > 0:
                # a stretched viewBox: keep x in viewBox units and stretch y as it is shown
                r = (h / vb[3]) / (w / vb[2])
                ctm = Identity.scale(1, r)
                self.viewport = (vb[0], vb[1] * r, vb[2], vb[3] * r)
        else:
            w = parse_length(width, 100.0, None, "width", name) if width and "%" not in width else None
            h = parse_length(height, 100.0, None, "height", name) if height and "%" not in height else None
            ref_w, ref_h = (w or 100.0), (h or 100.0)
            if w and h:
                self.viewport = (0.0, 0.0, w, h)
        self.ref = (ref_w, ref_h)
        style = {"fill": "black", "fill-rule": "nonzero", "fill-opacity": "1", "stroke": "none",
                 "visibility": "visible", "color": "black"}
        self._children(self.root, ctm, self._inherit(style, self._specified(self.root, "svg")), 1, ())

    def _inherit(self, parent: dict, specified: dict) -> dict:
        out = dict(parent)
        for k in INHERITED:
            v = specified.get(k)
            if v is not None and v != "inherit":
                out[k] = v
        return out

    def _children(self, el, ctm, style, depth, uses):
        for child in el:
            self._element(child, ctm, style, depth + 1, uses)

    def _element(self, el, ctm, parent_style, depth, uses):
        name = self.name
        ns, local = split_tag(el.tag)
        if ns is None:
            return
        if ns not in (SVG_NS, ""):
            self._count("foreign")
            return
        self.visits += 1
        if self.visits > MAX_ELEMENTS:
            raise GlyphError("too-large", f"{name}: more than {MAX_ELEMENTS} elements (after expanding <use>); "
                             "not a single glyph")
        if depth > MAX_DEPTH:
            raise GlyphError("hostile-svg", f"{name}: refused: elements nested more than {MAX_DEPTH} levels deep")
        if local in ("defs", "clipPath", "mask", "pattern", "marker", "symbol", "style", "script", "title",
                     "desc", "metadata", "linearGradient", "radialGradient", "filter", "font", "font-face",
                     "cursor", "view"):
            return  # not rendered where it stands
        specified = self._specified(el, local)
        if specified.get("display", "").lower() == "none" or parse_opacity(specified.get("opacity")) <= 0:
            self._count("hidden")
            return
        style = self._inherit(parent_style, specified)
        if el.get("clip-path") or el.get("mask") or "clip-path" in (el.get("style") or ""):
            self._count("clip")
        if el.get("transform"):
            before = ctm
            ctm = ctm.transform(parse_transform(el.get("transform"), name))
            if before.yy > 0 > ctm.yy:
                self.flips.add(tuple(ctm))
        if local in ("g", "a"):
            self._children(el, ctm, style, depth, uses)
        elif local == "switch":
            # a renderer draws the first child it supports; tools put a foreign fallback first
            for child in el:
                cns, clocal = split_tag(child.tag)
                if cns in (SVG_NS, "") and clocal != "foreignObject" and child.get("requiredExtensions") is None:
                    self._element(child, ctm, style, depth + 1, uses)
                    break
        elif local == "svg":
            self._nested_svg(el, ctm, style, depth, uses)
        elif local == "use":
            self._use(el, ctm, style, depth, uses)
        elif local in ("text", "tspan", "textPath", "flowRoot"):
            self._count("text")
        elif local == "image":
            self._count("image")
        elif local == "foreignObject":
            self._count("foreign-object")
        elif local in ("path", "rect", "circle", "ellipse", "polygon", "polyline", "line"):
            self._shape(el, local, ctm, style)

    def _nested_svg(self, el, ctm, style, depth, uses):
        name = self.name
        ref_w, ref_h = self.ref
        x = parse_length(el.get("x"), ref_w, 0.0, "x", name)
        y = parse_length(el.get("y"), ref_h, 0.0, "y", name)
        w = parse_length(el.get("width"), ref_w, ref_w, "width", name)
        h = parse_length(el.get("height"), ref_h, ref_h, "height", name)
        if w <= 0 or h <= 0:
            return
        t = ctm.translate(x, y)
        vb = parse_viewbox(el, name)
        if vb is not None:
            t = t.transform(viewbox_transform(vb, w, h, el.get("preserveAspectRatio")))
        self._children(el, t, style, depth, uses)

    def _use(self, el, ctm, style, depth, uses):
        name = self.name
        href = el.get("href") or el.get(f"{{{XLINK_NS}}}href") or ""
        if not href.startswith("#"):
            self._count("use-external")
            return
        target = self.ids.get(href[1:])
        if target is None:
            self._count("use-missing")
            return
        if href in uses:
            raise GlyphError("bad-svg", f"{name}: <use> refers to itself through {href}")
        if len(uses) >= MAX_USE_DEPTH:
            raise GlyphError("hostile-svg", f"{name}: refused: <use> elements nested more than {MAX_USE_DEPTH} deep")
        ref_w, ref_h = self.ref
        t = ctm.translate(parse_length(el.get("x"), ref_w, 0.0, "x", name), parse_length(el.get("y"), ref_h, 0.0, "y", name))
        uses = uses + (href,)
        _, tlocal = split_tag(target.tag)
        if tlocal == "symbol":
            vb = parse_viewbox(target, name)
            w = parse_length(el.get("width"), ref_w, None, "width", name)
            h = parse_length(el.get("height"), ref_h, None, "height", name)
            if vb is not None and w and h:
                t = t.transform(viewbox_transform(vb, w, h, target.get("preserveAspectRatio")))
            specified = self._specified(target, "symbol")
            if target.get("transform"):
                t = t.transform(parse_transform(target.get("transform"), name))
            self._children(target, t, self._inherit(style, specified), depth + 1, uses)
        else:
            self._element(target, t, style, depth + 1, uses)

    def _shape(self, el, local, ctm, style):
        name = self.name
        stroked = paint_kind(style.get("stroke"), style.get("color")) != "none"
        paint = "none" if local == "line" else paint_kind(style.get("fill"), style.get("color"))
        if paint != "none" and parse_opacity(style.get("fill-opacity")) <= 0:
            paint = "none"
        if style.get("visibility", "visible") in ("hidden", "collapse"):
            self._count("hidden")
            return
        if paint == "none":
            self._count("stroked-only" if stroked or local == "line" else "unfilled")
            return
        if stroked:
            self._count("stroke-ignored")
        pen = OutlinePen()
        tpen = TransformPen(pen, ctm)
        ref_w, ref_h = self.ref
        ref_d = math.hypot(ref_w, ref_h) / math.sqrt(2)
        try:
            if local == "path":
                d = el.get("d") or ""
                if d.strip():
                    if _NOT_A_NUMBER.search(d):
                        raise GlyphError("bad-svg", f"{name}: the <path> data holds a value that is not a "
                                                    "number (NaN or infinity)")
                    parse_path(d, tpen)
            elif local == "rect":
                w = parse_length(el.get("width"), ref_w, 0.0, "width", name)
                h = parse_length(el.get("height"), ref_h, 0.0, "height", name)
                if w > 0 and h > 0:
                    rx = parse_length(el.get("rx"), ref_w, None, "rx", name)
                    ry = parse_length(el.get("ry"), ref_h, None, "ry", name)
                    rx = ry if rx is None else rx
                    ry = rx if ry is None else ry
                    rx = min(max(rx or 0.0, 0.0), w / 2)
                    ry = min(max(ry or 0.0, 0.0), h / 2)
                    draw_rect(tpen, parse_length(el.get("x"), ref_w, 0.0, "x", name),
                               parse_length(el.get("y"), ref_h, 0.0, "y", name), w, h, rx, ry)
            elif local == "circle":
                r = parse_length(el.get("r"), ref_d, 0.0, "r", name)
                if r > 0:
                    draw_ellipse(tpen, parse_length(el.get("cx"), ref_w, 0.0, "cx", name),
                                  parse_length(el.get("cy"), ref_h, 0.0, "cy", name), r, r)
            elif local == "ellipse":
                rx = parse_length(el.get("rx"), ref_w, None, "rx", name)
                ry = parse_length(el.get("ry"), ref_h, None, "ry", name)
                rx = ry if rx is None else rx
                ry = rx if ry is None else ry
                if rx and ry and rx > 0 and ry > 0:
                    draw_ellipse(tpen, parse_length(el.get("cx"), ref_w, 0.0, "cx", name),
                                  parse_length(el.get("cy"), ref_h, 0.0, "cy", name), rx, ry)
            else:  # polygon, polyline: a filled polyline is closed for filling, as renderers do
                pts = parse_numbers(el.get("points") or "", f"<{local}> points", name)
                pts = pts[: len(pts) // 2 * 2]
                if len(pts) >= 6:
                    tpen.moveTo((pts[0], pts[1]))
                    for i in range(2, len(pts), 2):
                        tpen.lineTo((pts[i], pts[i + 1]))
                    tpen.closePath()
        except GlyphError:
            raise
        except (ValueError, IndexError, ZeroDivisionError, OverflowError) as e:
            what = "path data" if local == "path" else "shape"
            raise GlyphError("bad-svg", f"{name}: cannot read the <{local}> {what} ({e})") from None
        contours = pen.outline()
        if not contours:
            return
        b = outline_bounds(contours)
        if not all(math.isfinite(v) and abs(v) < MAX_COORDINATE for v in b):
            # beyond this, boolean operations in float32 and placement lose the shape
            raise GlyphError("bad-svg", f"{name}: a <{local}> has coordinates beyond ±{MAX_COORDINATE:g} "
                             "after its transforms")
        layer = Layer(contours, style.get("fill-rule", "nonzero").strip() == "evenodd", paint == "paper")
        if not self.layers and local == "rect" and self.viewport is not None and not layer.paper:
            layer.background = self._covers_viewport(contours)
        self.layers.append(layer)
        self.flipped.append(ctm.yy < 0)

    def _covers_viewport(self, contours) -> bool:
        b = outline_bounds(contours)
        x, y, w, h = self.viewport
        tol_x, tol_y = 0.005 * w, 0.005 * h
        return (b is not None and b[0] <= x + tol_x and b[1] <= y + tol_y
                and b[2] >= x + w - tol_x and b[3] >= y + h - tol_y)
