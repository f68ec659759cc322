"""Weight by outline offsetting (issue 28, item 2: trait transfer): DejaVu Sans made as bold as
DejaVu Sans Bold from their A B a b alone, and the bold made as light, point for point."""
import numpy as np
import pytest

from conftest import find_font
from model.outline.fonts import open_font
from model.outline.glyph import command_count, render_outlines
from model.outline.offset import offset, weight_offset
from model.synthesis.sources import align

REFS = "ABab"
OTHERS = "HOSegnoQRkx"


@pytest.fixture(scope="module")
def fonts():
    return open_font(find_font("DejaVuSans.ttf"))[0], open_font(find_font("DejaVuSans-Bold.ttf"))[0]


@pytest.mark.parametrize("bolder", [True, False])
def test_the_references_weight_reaches_the_other_letters(fonts, bolder):
    src, dst = fonts if bolder else fonts[::-1]
    d = weight_offset({c: dst.outline(c) for c in REFS}, {c: src.outline(c) for c in REFS})
    assert (d > 0) == bolder and 0.01 < abs(d) < 0.06, d
    want = render_outlines([dst.outline(c) for c in OTHERS], 256)
    plain = render_outlines([align(src.outline(c), want[k]) for k, c in enumerate(OTHERS)], 256)
    moved = [offset(src.outline(c), d) for c in OTHERS]
    got = render_outlines([align(o, want[k]) for k, o in enumerate(moved)], 256)
    before, after = np.abs(plain - want).mean(), np.abs(got - want).mean()
    assert after < 0.5 * before, (before, after)  # measured: 0.063 → 0.016 bolder, 0.055 → 0.020 lighter
    for c, o in zip(OTHERS, moved):  # point for point: the same commands, contours and counters
        assert command_count(o) == command_count(src.outline(c)) and len(o) == len(src.outline(c)), c
    ink = render_outlines(moved, 64).sum()
    assert (ink > render_outlines([src.outline(c) for c in OTHERS], 64).sum()) == bolder


def test_no_offset_is_the_glyph_itself_and_letters_in_common_decide(fonts):
    sans, bold = fonts
    o = sans.outline("O")
    assert offset(o, 0.0) == o
    assert weight_offset({"A": bold.outline("A")}, {"b": sans.outline("b")}) == 0.0  # no letter in common
    assert weight_offset({c: sans.outline(c) for c in REFS}, {c: sans.outline(c) for c in REFS}) == pytest.approx(0, abs=1e-4)
