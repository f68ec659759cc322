"""The glyph inspector (issue 31, item 6): a glyph of the current font large — synthesized,
raw and final with every command coloured and its points — and its candidates as thumbnails
whose L1 is one unit for all (64² to the synthesized image), the chosen one marked; a switch
moves the mark, a click on a thumbnail picks it. The session's history of fonts, to go back to.
On the shipped checkpoint, a refined random font."""
from __future__ import annotations

import os
import re
import zipfile

import gradio as gr
import numpy as np
import pytest

from app import html, session
from app.downloads import Downloads
from app.fonts import Fonts
from app.handlers import Generate, candidate_l1s, inspect_glyph, thumb_pick
from model.outline.glyph import path_data, render, render_outlines, svg_filename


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


def test_the_candidate_list_speaks_the_inspector_s_one_unit(made):
    gen, state = made
    res = session.current_result(state)
    update = gen.candidates("g", state)
    labels = [label for label, _ in update["choices"]]
    shown = [float(re.search(r"· L1 (\d\.\d{4}) ·", label).group(1)) for label in labels]
    assert shown == pytest.approx(candidate_l1s(res, "g"), abs=1e-4)
    assert not any("64²" in label for label in labels)  # no label in another unit than the rest


def test_a_click_on_a_thumbnail_picks_that_candidate(made):
    gen, state = made
    res = session.current_result(state)
    last = len(res.pool["g"]) - 1
    assert thumb_pick("g", state, gr.EventData(None, {"index": last}))["value"] == last
    for bad in (last + 1, -1, True, "1", None):
        assert isinstance(thumb_pick("g", state, gr.EventData(None, {"index": bad})), type(gr.skip()))
    assert isinstance(thumb_pick("g", session.initial(), gr.EventData(None, {"index": 0})), type(gr.skip()))


def test_the_session_keeps_its_fonts_to_go_back_to(made, tmp_path):
    gen, state = made
    first = session.current(state)
    outs = list(gen.random_font(4, 0.8, False, 4, "Ab", None, "ofl", state))
    state2 = outs[-1]["state"]
    second = session.current(state2)
    assert second["name"] != first["name"]
    strip = outs[-1]["history"]
    names = re.findall(r'class="dvf-kept( dvf-chosen)?" data-name="([^"]+)"', strip)
    assert [n for _, n in names] == [second["name"], first["name"]]  # newest first
    assert [n for chosen, n in names if chosen] == [second["name"]]
    # a click on the first font puts it back: its very result, grid and downloads
    back = gen.history_pick("Ab", state2, gr.EventData(None, {"name": first["name"]}))
    assert session.current(back["state"])["result"] is first["result"]
    assert back["grid"] == html.grid(first["result"])
    assert first["name"] in back["status"] and first["name"] in back["info"]
    assert os.path.basename(back["files"][0]).startswith(re.sub(r"[^A-Za-z0-9]+", "-", first["name"]).strip("-"))
    with zipfile.ZipFile(back["files"][0]) as z:
        written = re.search(r' d="([^"]*)"', z.read(f"svg/{svg_filename('A')}").decode()).group(1)
    drawn = render([written, path_data(first["result"].final["A"]), path_data(second["result"].final["A"])], 64)
    assert np.abs(drawn[0] - drawn[1]).max() < 0.02  # the first font's A, not the second's
    assert np.abs(drawn[0] - drawn[2]).mean() > 0.002
    assert re.findall(r'data-name="([^"]+)" title', back["history"])[0] == second["name"]
    # a name the session does not keep: said, nothing on screen changes
    miss = gen.history_pick("Ab", state2, gr.EventData(None, {"name": "Elsewhere #9"}))
    assert set(miss) == {"status"} and "keeps no font" in miss["status"]


def test_the_history_keeps_the_last_fonts_only():
    state = session.initial()
    for k in range(session.MAX_KEPT + 3):
        state = session.with_font(state, f"F #{k}", [0.0], (0.0, 0.0), _Result(), "random", {})
    names = [k["name"] for k in session.kept(state)]
    assert names == [f"F #{k}" for k in range(session.MAX_KEPT + 2, 2, -1)]
    with pytest.raises(KeyError):
        session.restore(state, "F #0")
    assert session.current(session.restore(state, "F #5"))["name"] == "F #5"


class _Result:
    """What ``session.with_font`` reads of a result: the names of its closest fonts."""
    closest = (("Some Font", 0.1),)
