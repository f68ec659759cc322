"""The painter's model: painted layers of one document → one nonzero outline.

``Layer`` is one painted shape (its contours, its fill rule, whether it is paper, whether it
is the background). ``combine_layers(layers, name) -> (outline, notes)``: dark fills add ink,
white fills cut it away (a counter drawn as a white shape), and a rectangle under everything
that covers the whole viewport is the background. When the result needs it (several shapes,
evenodd fill, white cut-outs), skia-pathops resolves the fills into one non-overlapping
nonzero outline, the project's canonical fill; a failure there is a ``bad-svg`` GlyphError.
"""
from __future__ import annotations

from dataclasses import dataclass

import pathops

from model.outline.glyph import GlyphError, OutlinePen, draw_outline


@dataclass
class Layer:
    contours: list
    evenodd: bool
    paper: bool
    background: bool = False


def combine_layers(layers: list[Layer], name: str) -> tuple[list, list[str]]:
    """Painted layers → one nonzero outline; notes say what had to be resolved."""
    notes = []
    if len(layers) > 1 and layers[0].background:
        notes.append("a rectangle under everything that covers the whole page is taken as the background and ignored")
        layers = layers[1:]
    while layers and layers[0].paper:
        layers = layers[1:]  # white on nothing changes nothing
    if not layers:
        return [], notes
    if len(layers) == 1 and not layers[0].evenodd:
        return layers[0].contours, notes

    def to_path(layer):
        p = pathops.Path()
        draw_outline(layer.contours, p.getPen())
        p.fillType = pathops.FillType.EVEN_ODD if layer.evenodd else pathops.FillType.WINDING
        return p

    try:
        acc = to_path(layers[0])
        acc.simplify(fix_winding=True, keep_starting_points=True)
        for layer in layers[1:]:
            op = pathops.PathOp.DIFFERENCE if layer.paper else pathops.PathOp.UNION
            acc = pathops.op(acc, to_path(layer), op, fix_winding=True, keep_starting_points=True)
    except pathops.PathOpsError as e:
        raise GlyphError("bad-svg", f"{name}: the shapes cannot be merged into one outline ({e})") from None
    pen = OutlinePen()
    acc.draw(pen)
    if any(layer.evenodd for layer in layers):
        notes.append("evenodd fill converted to the project's nonzero fill (holes kept)")
    n_paper = sum(layer.paper for layer in layers)
    if n_paper:
        notes.append(f"{n_paper} white shape{'s' if n_paper > 1 else ''} taken as paper, cut out of the ink below")
    if len(layers) - n_paper > 1:
        notes.append(f"{len(layers) - n_paper} filled shapes merged into one outline")
    return pen.outline(), notes
