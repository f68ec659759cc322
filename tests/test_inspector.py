"""The glyph inspector (issue 31, item 6): a glyph of the current font large — synthesized,
raw and final with every command coloured and its points — and its candidates as thumbnails
whose L1 is one unit for all (64² to the synthesized image), the chosen one marked; a switch
moves the mark. On the shipped checkpoint, a refined random font."""
from __future__ import annotations

import re

import numpy as np
import pytest

from app import html, session
from app.downloads import Downloads
from app.fonts import Fonts
from app.handlers import Generate, inspect_glyph
from model.outline.glyph import render_outlines


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    from model.synthesis.studio import Studio

    studio = Studio()
    gen = Generate(studio, Fonts(studio), Downloads(str(tmp_path_factory.mktemp("insp"))))
    outs = list(gen.random_font(3, 0.8, True, 6, "Ab", None, "ofl", session.initial()))
    return gen, outs[-1]["state"]


def test_the_inspector_shows_the_glyph_large_and_every_candidate(made):
    gen, state = made
    res = session.current_result(state)
    page = inspect_glyph("g", state)
    assert 'data-char="g"' in page and page.count("<figure") == 3 + len(res.pool["g"])
    figures = re.findall(r'<figure class="dvf-thumb( dvf-chosen)?" data-index="(\d+)"', page)
    assert [int(k) for _, k in figures] == list(range(len(res.pool["g"])))
    assert [int(k) for chosen, k in figures if chosen] == [res.choice["g"]]
    shown = [float(x) for x in re.findall(r"· (\d\.\d{4})</figcaption>", page)]
    drawn = render_outlines([c.outline or [] for c in res.pool["g"]], 64)
    truth = [float(np.abs(d - res.images64[res.chars.index("g")]).mean()) for d in drawn]
    assert shown == pytest.approx(truth, abs=1e-4)
    assert inspect_glyph("not a glyph", state) == html.NO_INSPECTOR == inspect_glyph("g", session.initial())


def test_a_switch_moves_the_inspector_s_mark(made):
    gen, state = made
    res = session.current_result(state)
    other = next(k for k in range(len(res.pool["a"])) if k != res.choice["a"])
    out = gen.use_candidate("a", other, "Ab", state)
    assert "now uses candidate" in out["status"], out["status"]
    page = inspect_glyph("a", state)
    assert re.findall(r'dvf-thumb dvf-chosen" data-index="(\d+)"', page) == [str(other)]
