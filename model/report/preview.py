"""Previews of generated fonts: what a person looks at and takes away.

This module owns every picture and bundle made *from* a generated alphabet, never the
generation itself (``model.synthesis``) nor the page around it (``app/``). Most are functions
of outlines and images; ``interpolation_steps`` asks the studio for its cheap previews and
``bundle`` has the studio write the output folder it zips:

- ``command_svg``: one glyph with each drawing command stroked in its own colour of a
  periodic palette and its points marked (the paper's "detailed graphics" figure);
  ``glyph_svg``: the glyph as it will be printed; ``image_png``: a synthesized image.
- ``preview_sheet``: the live view of a latent code (synthesized image next to the raw,
  coloured vector glyph, for every character asked for), cheap enough for a slider.
- ``contact_sheet``: a PNG of a whole result, synthesized | raw coloured | refined per
  glyph of the result's ``chars`` (the checkpoint's set), references marked.
- ``typeset``: a text set in the generated glyphs with their advances.
- ``interpolation_steps``, ``strip_svg``: the paper's interpolation figure, along the line of
  ``model.synthesis.latent.interpolate``.
- ``bundle``: the download, a zip of the output-contract folder (written by
  ``model.synthesis.output`` through ``Studio.write``) plus the contact sheet.
- ``thumb_png``: the style map's hover thumbnails.
- ``placement_svg``: SVG references on the canvas with their advances and the guides
  (baseline, x-height, cap height, descender), to check and correct a placement.
The cost of one slider update is ``model.report.bench.bench_interpolate``.

Everything is drawn on the canvas of ``docs/glyph-canvas.md`` (``viewBox="0 0 1 1"``, y
down, baseline at 0.75); SVG goes to the browser as is and through cairosvg to PNG.
"""
from __future__ import annotations

import base64
import html
import io
import math
import os
import tempfile
import zipfile
from dataclasses import dataclass

import cairosvg
import numpy as np
from PIL import Image

from model.outline.charset import svg_filename
from model.outline.composites import buildable
from model.outline.glyph import CANVAS_EM, CURVE, TOP_EM, path_data
from model.outline.svg.extents import CAP_EM, DESCENDER_EM, XHEIGHT_EM
from model.synthesis import trace as TR
from model.synthesis.latent import interpolate
from model.report.coverage import PANGRAMS

# A periodic palette of ten colours that stay apart from each other on white and from the
# grey glyph body, so that neighbouring commands never share a hue.
SAMPLE_HEAD = "Hamburgefonstiv"
SAMPLE_LANGUAGES = ("German", "French", "Polish", "Czech", "Spanish")
SAMPLE_LINES = 3
SAMPLE_FALLBACK = "The quick brown fox jumps over the lazy dog"


def sample_text(chars: str) -> str:
    """The type tester's first text for fonts of ``chars``: a test word, then sentences of
    European languages that such a font sets whole (its drawn glyphs and the accented letters
    they compose: ``model.outline.composites.buildable``), else the English pangram."""
    have = set(buildable(chars))
    lines = [PANGRAMS[lang] for lang in SAMPLE_LANGUAGES if set(PANGRAMS[lang]) <= have][:SAMPLE_LINES]
    return "\n".join([SAMPLE_HEAD] + (lines or [SAMPLE_FALLBACK]))


PALETTE = ("#e6194b", "#3cb44b", "#4363d8", "#f58231", "#911eb4",
           "#0fa3b1", "#d6338a", "#9a6324", "#2f7d32", "#7a5cff")
BASELINE = TOP_EM / CANVAS_EM  # the baseline's height on the canvas, from the top
INK = "#16181d"
GUIDE = "#c9ced8"
BODY = "#e4e7ee"
REFERENCE = "#d9480f"
SVG_NS = 'xmlns="http://www.w3.org/2000/svg"'


def _n(v: float) -> str:
    # a thousandth of the canvas is a fifth of a pixel even in the largest cells drawn here
    s = f"{v:.3f}".rstrip("0").rstrip(".")
    return "0" if s in ("", "-0") else s


def _pt(p) -> str:
    return f"{_n(p[0])} {_n(p[1])}"


def _esc(text) -> str:
    return html.escape(str(text), quote=True)


# ----------------------------------------------------------------------------- glyphs


def _guides() -> str:
    return (f'<line x1="0" y1="{_n(BASELINE)}" x2="1" y2="{_n(BASELINE)}" stroke="{GUIDE}" '
            f'stroke-width="0.006" stroke-dasharray="0.02 0.015"/>')


def _empty_mark() -> str:
    # a crossed-out cell: the model drew nothing for this character, and that is worth seeing
    return (f'<path d="M0.3 0.3L0.7 0.7M0.7 0.3L0.3 0.7" stroke="{GUIDE}" stroke-width="0.02" '
            f'stroke-linecap="round"/>')


def _short_d(outline) -> str:
    """Path data at the drawing's precision (a thousandth of the canvas), for silhouettes
    that travel with every preview; the files written keep ``path_data``'s full precision."""
    out = []
    for start, segments in outline:
        out.append(f"M{_pt(start)}")
        for kind, c1, c2, p in segments:
            out.append(f"C{_pt(c1)} {_pt(c2)} {_pt(p)}" if kind == CURVE else f"L{_pt(p)}")
        out.append("Z")
    return "".join(out)


def command_elements(outline, palette=PALETTE, points: bool = True, body: str | None = BODY,
                     scale: float = 1.0) -> str:
    """The SVG elements (canvas units) of ``command_svg``, to nest in a larger drawing.
    ``scale`` thickens strokes and points for small renderings."""
    if not outline:
        return _empty_mark()
    w = 0.012 * scale
    n = len(palette)
    # one path per colour, not per command: a glyph of 50 commands costs 10 elements, which
    # keeps the live preview of 52 glyphs small enough to redraw on every slider event
    strokes, dots, handles, controls, starts = ([[] for _ in range(n)] for _ in range(5))
    k = 0  # command index over the whole glyph, so the palette runs on across contours
    for start, segments in outline:
        starts[k % n].append(f"M{_pt(start)}h0")  # the move: a ring where the pen lands
        k += 1
        cur = start
        for kind, c1, c2, p in segments:
            j = k % n
            if kind == CURVE:
                strokes[j].append(f"M{_pt(cur)}C{_pt(c1)} {_pt(c2)} {_pt(p)}")
                handles[j].append(f"M{_pt(cur)}L{_pt(c1)}M{_pt(p)}L{_pt(c2)}")
                controls[j].append(f"M{_pt(c1)}h0M{_pt(c2)}h0")
            else:
                strokes[j].append(f"M{_pt(cur)}L{_pt(p)}")
            dots[j].append(f"M{_pt(p)}h0")
            cur = p
            k += 1
    cap = 'fill="none" stroke-linecap="round"'
    parts = [f'<path d="{_short_d(outline)}" fill="{body}" fill-rule="nonzero"/>'] if body else []
    for j in range(n):
        if strokes[j]:
            parts.append(f'<path d="{"".join(strokes[j])}" stroke="{palette[j]}" stroke-width="{_n(w)}" {cap}/>')
    if points:
        for j in range(n):
            if handles[j]:
                parts.append(f'<path d="{"".join(handles[j])}" stroke="{palette[j]}" stroke-opacity="0.55" '
                             f'stroke-width="{_n(w * 0.35)}" fill="none"/>')
        for j in range(n):
            if controls[j]:  # hollow: a coloured dot with a white one inside
                d = "".join(controls[j])
                parts.append(f'<path d="{d}" stroke="{palette[j]}" stroke-width="{_n(0.02 * scale)}" {cap}/>'
                             f'<path d="{d}" stroke="white" stroke-width="{_n(0.01 * scale)}" {cap}/>')
            if dots[j]:
                parts.append(f'<path d="{"".join(dots[j])}" stroke="{palette[j]}" stroke-width="{_n(0.022 * scale)}" '
                             f'{cap}/>')
    for j in range(n):
        if starts[j]:
            d = "".join(starts[j])
            parts.append(f'<path d="{d}" stroke="{palette[j]}" stroke-width="{_n(0.044 * scale)}" {cap}/>'
                         f'<path d="{d}" stroke="white" stroke-width="{_n(0.026 * scale)}" {cap}/>')
    return "".join(parts)


def command_svg(outline, size: int = 160, palette=PALETTE, points: bool = True, guides: bool = True) -> str:
    """One glyph, each drawing command stroked in its own colour of a periodic palette,
    on-curve points filled, control points hollow with their handles, contour starts as
    rings, over a light silhouette of the filled glyph."""
    return (f'<svg {SVG_NS} viewBox="0 0 1 1" width="{size}" height="{size}">'
            + (_guides() if guides else "") + command_elements(outline, palette, points) + "</svg>")


def glyph_svg(outline, size: int = 160, fill: str = INK, guides: bool = True) -> str:
    """The glyph as it is written out: filled, nonzero, no stroke."""
    body = (f'<path d="{path_data(outline)}" fill="{fill}" fill-rule="nonzero"/>' if outline
            else _empty_mark())
    return (f'<svg {SVG_NS} viewBox="0 0 1 1" width="{size}" height="{size}">'
            + (_guides() if guides else "") + body + "</svg>")


# the heights a placement is judged by (em above the baseline), drawn as guides: where the
# ink of a letter usually lies on the canvas (``model.outline.svg.extents``)
# (the ascenders' 0.72 em is too near the cap height to draw apart)
PLACEMENT_GUIDES = (("cap height", CAP_EM), ("x-height", XHEIGHT_EM), ("baseline", 0.0),
                    ("descender", DESCENDER_EM))


def _canvas_y(height_em: float) -> float:
    return (TOP_EM - height_em) / CANVAS_EM


def placement_svg(outlines: dict, advances: dict, order=None, size: int = 150) -> str:
    """Reference glyphs as the model will read them: each on its own canvas (the square the
    encoder sees; ink past its edge is cut), its advance marked, side by side under the
    guides of ``PLACEMENT_GUIDES`` — how a person checks an SVG set's placement."""
    order = [c for c in (order or outlines) if c in outlines]
    label_w = 0.55  # canvas units left of the first glyph, for the guides' names
    W = label_w + max(1, len(order)) * 1.0
    parts = [f'<rect width="{_n(W)}" height="1" fill="white"/>']
    for name, h in PLACEMENT_GUIDES:
        y = _n(_canvas_y(h))
        dash = "" if h == 0.0 else ' stroke-dasharray="0.02 0.015"'
        parts.append(f'<line class="guide" data-guide="{_esc(name)}" x1="0" y1="{y}" x2="{_n(W)}" y2="{y}" '
                     f'stroke="{"#8a93a6" if h == 0.0 else GUIDE}" stroke-width="0.006"{dash}/>'
                     f'<text x="0.02" y="{_n(_canvas_y(h) - 0.014)}" font-size="0.07" fill="#6b7385" '
                     f'font-family="sans-serif">{_esc(name)}</text>')
    for i, c in enumerate(order):
        x0 = label_w + i
        adv = advances.get(c)
        parts.append(f'<g class="reference" data-char="{_esc(c)}" transform="translate({_n(x0)} 0)">'
                     f'<rect width="1" height="1" fill="none" stroke="{GUIDE}" stroke-width="0.004"/>')
        if adv:
            a = adv / CANVAS_EM
            parts.append(f'<rect class="advance" x="{_n(0.5 - a / 2)}" y="0" width="{_n(a)}" height="1" '
                         f'fill="{REFERENCE}" fill-opacity="0.05" stroke="{REFERENCE}" stroke-opacity="0.5" '
                         f'stroke-width="0.004" stroke-dasharray="0.01 0.01"/>')
        parts.append((f'<path d="{path_data(outlines[c])}" fill="{INK}" fill-rule="nonzero"/>'
                      if outlines[c] else _empty_mark()) + "</g>")
    return (f'<svg {SVG_NS} class="dvf-placement" viewBox="0 0 {_n(W)} 1" width="{_n(W * size)}" '
            f'height="{size}">{"".join(parts)}</svg>')


def image_png(coverage: np.ndarray, size: int | None = None) -> bytes:
    """Coverage (H, W), ink = 1, → grey PNG, ink dark on white; resized to ``size``."""
    grey = np.clip(255.0 * (1.0 - np.asarray(coverage, np.float32)), 0, 255).astype(np.uint8)
    im = Image.fromarray(grey, "L")
    if size and size != im.width:
        im = im.resize((size, size), Image.BILINEAR if size < im.width else Image.NEAREST)
    buf = io.BytesIO()
    im.save(buf, "PNG", compress_level=1)  # speed over bytes: these travel once, locally
    return buf.getvalue()


def data_uri(data, mime: str = "image/png") -> str:
    if isinstance(data, str):
        data = data.encode()
    return f"data:{mime};base64,{base64.b64encode(data).decode()}"


def thumb_png(thumbs: np.ndarray, scale: int = 2) -> bytes:
    """A style map thumbnail row ((k, h, w) uint8 coverage, ink = 255) → one PNG, the
    glyphs side by side, enlarged by ``scale`` for a hover card."""
    row = np.concatenate(list(np.asarray(thumbs)), axis=1)
    im = Image.fromarray(255 - row.astype(np.uint8), "L")
    if scale != 1:
        im = im.resize((im.width * scale, im.height * scale), Image.BILINEAR)
    buf = io.BytesIO()
    im.save(buf, "PNG")
    return buf.getvalue()


def svg_png(svg: str, scale: float = 1.0) -> bytes:
    return cairosvg.svg2png(bytestring=svg.encode(), background_color="white", scale=scale)


# ------------------------------------------------------------------------ live preview


def quick_glyphs(studio, z, chars: str) -> tuple:
    """The cheap view of a code that shows what a font made from it looks like: its 256²
    synthesized images and their traces (simplified to the model's command budget; not
    refined) → (images (n, 256, 256), {char: outline}); ~0.05 s a glyph."""
    _, img = studio.images(z, chars=chars)
    return img, {c: TR.simplify(TR.trace(im), studio.cfg.max_commands) for c, im in zip(chars, img)}


def preview_sheet(images: np.ndarray, outlines: dict, chars: str | None = None, columns: int = 13,
                  cell: int = 56, coloured: bool = True) -> str:
    """The slider's view of one code: per character the synthesized image and, beside it,
    the raw vector glyph with its commands coloured. ``images`` (n, h, w) follow ``chars``
    (default: the characters of ``outlines``, in its order, as ``Studio.preview`` returns
    them). One SVG document, ``data-char`` on every cell."""
    chars = "".join(outlines) if chars is None else chars
    n = len(chars)
    cols = max(1, min(columns, n))
    rows = math.ceil(n / cols)
    gap, label = 6, 14
    cw, ch = 2 * cell + gap, cell + label
    W, H = cols * (cw + gap) - gap, rows * (ch + gap) - gap
    out = [f'<svg {SVG_NS} class="dvf-preview" viewBox="0 0 {W} {H}" width="{W}" height="{H}">']
    for i, c in enumerate(chars):
        r, k = divmod(i, cols)
        x, y = k * (cw + gap), r * (ch + gap)
        o = outlines.get(c) or []
        vec = command_elements(o, points=False, scale=1.6) if coloured else (
            f'<path d="{path_data(o)}" fill="{INK}"/>' if o else _empty_mark())
        out.append(
            f'<g class="dvf-pcell" data-char="{_esc(c)}" transform="translate({x} {y})">'
            f'<text x="0" y="11" font-family="DejaVu Sans, sans-serif" font-size="11" fill="#5c6370">{_esc(c)}</text>'
            f'<rect x="0" y="{label}" width="{cw}" height="{cell}" fill="white" stroke="#e3e6ec"/>'
            f'<image x="0" y="{label}" width="{cell}" height="{cell}" href="{data_uri(image_png(images[i]))}"/>'
            f'<svg x="{cell + gap}" y="{label}" width="{cell}" height="{cell}" viewBox="0 0 1 1">{vec}</svg></g>')
    out.append("</svg>")
    return "".join(out)


# ---------------------------------------------------------------------- contact sheet


def contact_sheet(result, title: str = "", columns: int = 6, cell: int = 96) -> bytes:
    """A PNG of a whole result: for each of its glyphs (``result.chars``) the synthesized
    image, the raw vector glyph (commands coloured) and the refined glyph; references framed
    and tagged."""
    return svg_png(contact_sheet_svg(result, title, columns, cell))


def contact_sheet_svg(result, title: str = "", columns: int = 6, cell: int = 96) -> str:
    refs = set(result.references)
    images = result.images256 if result.images256 is not None else result.images64
    pad, gap, label, head = 10, 4, 16, 40 if title else 8
    cw = 3 * cell + 2 * gap
    ch = cell + label
    rows = math.ceil(len(result.chars) / columns)
    W = 2 * pad + columns * cw + (columns - 1) * 3 * gap
    H = head + pad + rows * ch + (rows - 1) * 3 * gap + pad + 18
    out = [f'<svg {SVG_NS} width="{W}" height="{H}" viewBox="0 0 {W} {H}" font-family="DejaVu Sans, sans-serif">',
           f'<rect width="{W}" height="{H}" fill="white"/>']
    if title:
        out.append(f'<text x="{pad}" y="26" font-size="18" font-weight="bold" fill="{INK}">{_esc(title)}</text>')
    for i, c in enumerate(result.chars):
        r, k = divmod(i, columns)
        x, y = pad + k * (cw + 3 * gap), head + pad + r * (ch + 3 * gap)
        is_ref = c in refs
        out.append(f'<g transform="translate({x} {y})">')
        out.append(f'<text x="0" y="12" font-size="12" fill="{INK}">{_esc(c)}</text>')
        if is_ref:
            out.append(f'<text x="16" y="12" font-size="10" fill="{REFERENCE}" font-weight="bold">reference</text>')
        for j in range(3):
            colour = REFERENCE if is_ref else "#d5d9e0"
            out.append(f'<rect x="{j * (cell + gap)}" y="{label}" width="{cell}" height="{cell}" fill="white" '
                       f'stroke="{colour}" stroke-width="{2 if is_ref else 1}"/>')
        out.append(f'<image x="0" y="{label}" width="{cell}" height="{cell}" '
                   f'href="{data_uri(image_png(images[i], cell))}"/>')
        raw, final = result.raw.get(c) or [], result.final.get(c) or []
        out.append(f'<svg x="{cell + gap}" y="{label}" width="{cell}" height="{cell}" viewBox="0 0 1 1">'
                   f'{_guides()}{command_elements(raw, scale=1.3)}</svg>')
        body = f'<path d="{path_data(final)}" fill="{INK}"/>' if final else _empty_mark()
        out.append(f'<svg x="{2 * (cell + gap)}" y="{label}" width="{cell}" height="{cell}" viewBox="0 0 1 1">'
                   f'{_guides()}{body}</svg></g>')
    out.append(f'<text x="{pad}" y="{H - 8}" font-size="11" fill="#5c6370">each glyph: synthesized image | '
               f'raw vector glyph, one colour per drawing command | refined glyph</text></svg>')
    return "".join(out)


# ------------------------------------------------------------------------ type tester


@dataclass
class Typeset:
    svg: str
    width_em: float
    height_em: float
    missing: list  # characters of the text the font has no glyph for, in order of appearance
    elements: str = ""  # the drawing without its <svg> root, in em, to nest elsewhere


def space_width(advances: dict) -> float:
    """The word space, as ``model.outline.otf`` writes it into the font."""
    return max(0.2, min(0.4, advances["i"] * 0.9)) if "i" in advances else 0.25


def typeset(outlines: dict, advances: dict, text: str, em: float = 48.0, max_width_em: float | None = None,
            margin_em: float = 0.25, fill: str = INK, line_gap: float = 1.25) -> Typeset:
    """Set ``text`` in the glyphs: each letter's canvas is centred on its advance (the
    canvas' own convention), so the pen moves by the advances alone. Lines break at
    newlines and, given ``max_width_em``, between words. A character the font lacks is
    drawn as an empty box, so the gap shows."""
    space = space_width(advances)
    missing: list = []

    def width(word):
        return sum(advances.get(c, 0.5) for c in word)

    lines: list[str] = []
    for para in text.split("\n"):
        if max_width_em is None:
            lines.append(para)
            continue
        cur = ""
        for word in para.split(" "):
            trial = f"{cur} {word}" if cur else word
            if cur and width(trial.replace(" ", "")) + space * trial.count(" ") > max_width_em:
                lines.append(cur)
                cur = word
            else:
                cur = trial
        lines.append(cur)
    line_h = CANVAS_EM * line_gap
    body, widest = [], 0.0
    for li, line in enumerate(lines):
        pen = margin_em
        base = margin_em + TOP_EM + li * line_h
        for c in line:
            if c == " ":
                pen += space
                continue
            if c not in outlines:
                if c not in missing:
                    missing.append(c)
                body.append(f'<rect x="{_n(pen + 0.05)}" y="{_n(base - 0.7)}" width="0.4" height="0.7" fill="none" '
                            f'stroke="{GUIDE}" stroke-width="0.03"/>')
                pen += 0.5
                continue
            adv = advances.get(c, 0.5)
            if outlines[c]:
                # canvas → em: scale by the canvas side, its centre on the advance's middle
                body.append(f'<path transform="translate({_n(pen + adv / 2 - CANVAS_EM / 2)} {_n(base - TOP_EM)}) '
                            f'scale({CANVAS_EM})" d="{path_data(outlines[c])}"/>')
            pen += adv
        widest = max(widest, pen)
    W = max(widest, margin_em) + margin_em
    H = max(1, len(lines)) * line_h + 2 * margin_em - (line_gap - 1) * CANVAS_EM
    inner = f'<rect width="{_n(W)}" height="{_n(H)}" fill="white"/><g fill="{fill}" fill-rule="nonzero">{"".join(body)}</g>'
    svg = (f'<svg {SVG_NS} class="dvf-typeset" viewBox="0 0 {_n(W)} {_n(H)}" width="{_n(W * em)}" '
           f'height="{_n(H * em)}">{inner}</svg>')
    return Typeset(svg, W, H, missing, inner)


# ---------------------------------------------------------------------- interpolation


def interpolation_steps(studio, za, zb, steps: int = 7, chars: str = "ABGabg", ends=None):
    """``steps`` codes evenly from A (λ = 0) to B (λ = 1), each previewed:
    [(λ, images (n, 64, 64), {char: outline}, advances)]; with ``ends``
    (``model.synthesis.ends.Ends``) the glyphs the font will have where the two fonts' outlines
    blend (``blended``), the decoder's greedy ones elsewhere."""
    out = []
    for t in np.linspace(0.0, 1.0, steps):
        z = interpolate(za, zb, float(t))
        images, outlines = studio.preview(z, chars)
        advances = studio.advances(z, outlines, None)
        blended(ends, float(t), outlines, advances)
        out.append((float(t), images, outlines, advances))
    return out


def blended(ends, t: float, outlines: dict, advances: dict) -> list:
    """Where ``ends`` blend a glyph at λ = ``t``, its outline and advance in place of the
    preview's, in place → the characters replaced."""
    done = []
    if ends is None:
        return done
    for c in list(outlines):
        o = ends.blend(c, t)
        if o:
            outlines[c] = o
            advances[c] = ends.advance(c, t) or advances.get(c)
            done.append(c)
    return done


def strip_svg(steps, text: str, em: float = 34.0, labels: tuple = ("A", "B")) -> str:
    """The interpolation figure: one line of ``text`` per step, λ written beside it."""
    rows, width = [], 0.0
    for t, _, outlines, advances in steps:
        ts = typeset(outlines, advances, text, em=em, margin_em=0.1)
        rows.append((t, ts))
        width = max(width, ts.width_em)
    label_w = 3.2
    H = sum(ts.height_em for _, ts in rows)
    W = label_w + width
    out = [f'<svg {SVG_NS} class="dvf-strip" viewBox="0 0 {_n(W)} {_n(H)}" width="{_n(W * em)}" '
           f'height="{_n(H * em)}" font-family="DejaVu Sans, sans-serif"><rect width="{_n(W)}" height="{_n(H)}" '
           f'fill="white"/>']
    y = 0.0
    for i, (t, ts) in enumerate(rows):
        name = f" {labels[0]}" if i == 0 else (f" {labels[1]}" if i == len(rows) - 1 else "")
        out.append(f'<text x="0.1" y="{_n(y + ts.height_em * 0.62)}" font-size="0.42" fill="#5c6370">'
                   f'λ={t:.2f}{_esc(name)}</text>')
        out.append(f'<g transform="translate({_n(label_w)} {_n(y)})">{ts.elements}</g>')
        y += ts.height_em
    out.append("</svg>")
    return "".join(out)


# ---------------------------------------------------------------------------- bundle


def bundle(studio, result, zip_path: str, name: str = "DeepVecFont Generated", extra: dict | None = None) -> dict:
    """The download: the output-contract folder that ``Studio.write`` makes (svg/ and raw/
    under their contract names, font.otf, font.ttf, font.woff2, the font.ufo source,
    PROVENANCE.txt, summary.json) plus ``contact_sheet.png``, zipped at ``zip_path``: written
    under a temporary name beside it and renamed when whole, so a zip at ``zip_path`` is never
    half-written. Returns the summary."""
    part = f"{zip_path}.part-{os.getpid()}"
    try:
        with tempfile.TemporaryDirectory(prefix="dvf-bundle-") as tmp:
            summary = studio.write(result, tmp, name, extra)
            with open(os.path.join(tmp, "contact_sheet.png"), "wb") as f:
                f.write(contact_sheet(result, title=name))
            with zipfile.ZipFile(part, "w", zipfile.ZIP_DEFLATED) as z:
                for folder, _, files in sorted(os.walk(tmp)):
                    for fn in sorted(files):
                        full = os.path.join(folder, fn)
                        z.write(full, os.path.relpath(full, tmp))
        os.replace(part, zip_path)
    finally:
        if os.path.exists(part):
            os.remove(part)
    return summary
