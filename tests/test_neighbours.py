"""SVG references whose files state no advance are set across it where the training fonts
nearest in style set the same letters (``model.synthesis.neighbours``), with the shipped
checkpoint, style map and nearest-font asset; em-box exports, which state it, stay as read."""
import numpy as np
import pytest

from model.outline.fonts import open_font
from model.outline.glyph import path_data, render, svg_filename
from model.outline.svg import read_svg_glyphs
from model.report.svg_placement import FontExport
from model.synthesis.studio import Studio

MONO = "/usr/share/fonts/truetype/dejavu/DejaVuSansMono.ttf"

pytestmark = pytest.mark.slow  # the shipped studio encodes every set of references


@pytest.fixture(scope="module")
def studio():
    return Studio()


def _items(path, letters, convention):
    export = FontExport(path)
    return [(svg_filename(c), export.svg(c, convention)) for c in letters]


def test_drawing_exports_take_their_neighbours_advances_and_offsets(studio):
    """DejaVu Sans Mono, a training font, whose neighbours are monospace fonts: every letter
    has one advance, which the typical side bearings miss by far and the neighbours' nearly
    give; the letters land nearer the font's own canvas."""
    face, letters = open_font(MONO)[0], "ABab"
    items = _items(MONO, letters, "drawing")
    alone = read_svg_glyphs(items)
    refs = studio.references_from_svg(items, letters)
    assert set(alone.guessed) == set(letters) and refs.guessed == list(letters)
    err = lambda adv: max(abs(adv[c] - face.advance(c)) for c in letters)  # noqa: E731
    assert err(alone.advances) > 0.05 and err(refs.advances) < 0.5 * err(alone.advances), (alone.advances,
                                                                                              refs.advances)
    truth = render([path_data(face.outline(c)) for c in letters], 256)
    l1 = lambda outs: float(np.abs(render([path_data(outs[c]) for c in letters], 256) - truth).mean())  # noqa: E731
    assert l1(refs.outlines) < 0.7 * l1(alone.outlines), (l1(refs.outlines), l1(alone.outlines))
    assert "training fonts nearest in style" in refs.notes[-1] and "Mono" in refs.notes[-1], refs.notes[-1]
    # the heights are the reader's: only moved across
    for c in letters:
        a, b = np.array(alone.outlines[c][0][0]), np.array(refs.outlines[c][0][0])
        assert abs(a[1] - b[1]) < 1e-9, c


def test_em_box_exports_and_studios_without_the_asset_are_left_alone(studio):
    letters = "ABab"
    boxes = _items(MONO, letters, "em-box")
    refs = studio.references_from_svg(boxes, letters)
    alone = read_svg_glyphs(boxes)
    assert refs.guessed == [] and refs.outlines == alone.outlines and refs.advances == alone.advances
    bare = Studio(nearest=None)
    drawn = _items(MONO, letters, "drawing")
    assert bare.references_from_svg(drawn, letters).advances == read_svg_glyphs(drawn).advances


def test_em_box_exports_of_one_advance_are_a_monospace_design(studio, dejavu_sans):
    """DejaVu Sans Mono exported with its em boxes states one advance for every letter: a
    monospace design (retrieved among monospace fonts); DejaVu Sans's exports, and drawings
    whose advances are assumed (the same mono letters), are not."""
    letters = "ABab"
    mono = studio.references_from_svg(_items(MONO, letters, "em-box"), letters)
    assert mono.monospaced and set(read_svg_glyphs(_items(MONO, letters, "em-box")).stated) == set(letters)
    assert not studio.references_from_svg(_items(dejavu_sans, letters, "em-box"), letters).monospaced
    drawn = studio.references_from_svg(_items(MONO, letters, "drawing"), letters)
    assert not drawn.monospaced and read_svg_glyphs(_items(MONO, letters, "drawing")).stated == ()
