"""The generation line as each session sees it (issue 31, item 2): one font at a time per
session, the fonts ahead of it and an estimate from the last generations' times; a refused or
failed generation gives its place up. Through ``app.lane`` and the app's own callbacks."""
from __future__ import annotations

import gradio as gr
import pytest

from app import session
from app.downloads import Downloads
from app.fonts import Fonts
from app.handlers import Generate
from app.lane import Busy, Lane, queued_words


def test_one_font_at_a_time_per_session_and_the_place_in_line():
    lane = Lane()
    assert lane.admit("a", now=0.0) == (0, None)  # nothing timed yet: no estimate
    with pytest.raises(Busy, match="already waiting"):
        lane.admit("a", now=1.0)
    assert lane.admit("b", now=2.0) == (1, None)
    lane.begin("a", now=3.0)
    with pytest.raises(Busy, match="already being made"):
        lane.admit("a", now=4.0)
    lane.finish("a", 20.0)
    lane.begin("b", now=24.0)
    ahead, estimate = lane.admit("c", now=25.0)
    assert ahead == 1 and estimate == pytest.approx(40.0)  # b's font and c's own, 20 s each
    lane.finish("b", 10.0)
    assert lane.admit("a", now=30.0) == (1, pytest.approx(30.0))  # behind c; (20 + 10) / 2 s a font
    assert queued_words(0, None) == "Your font is being made now."
    assert queued_words(2, 31.4) == "2 fonts of other sessions ahead of yours (about 31 s until it is done)."


def test_a_session_whose_turn_never_came_is_forgotten():
    lane = Lane(stale_s=60.0)
    lane.admit("gone", now=0.0)
    assert lane.admit("other", now=30.0)[0] == 1
    assert lane.admit("gone", now=61.0)[0] == 1  # its old place dropped; "other" (admitted at 30) still ahead
    assert lane.waiting() == 2


@pytest.fixture(scope="module")
def gen(tiny_checkpoint, tiny_nearest, tmp_path_factory):
    from model.synthesis.studio import Studio

    studio = Studio(*tiny_checkpoint, nearest=tiny_nearest)
    return Generate(studio, Fonts(studio), Downloads(str(tmp_path_factory.mktemp("lane"))))


def test_the_page_refuses_a_second_font_until_the_first_is_done(gen):
    state = session.initial()
    assert gen.admit(state) == "Your font is being made now."
    with pytest.raises(gr.Error, match="A font of this session is already waiting"):
        gen.admit(state)
    assert gen.admit(session.initial()).startswith("1 font of other sessions ahead of yours")
    outs = list(gen.random_font(2, 0.8, True, 4, "Ab", None, "ofl", state))
    assert outs[-1]["status"].startswith("Generated"), outs[-1]["status"]
    assert gen.lane.waiting() == 1  # the other session's place only
    # the estimate now comes from that font's time
    words = gen.admit(state)
    assert "about" in words and words.startswith("1 font of other sessions ahead of yours")


def test_a_refused_generation_gives_its_place_up(gen):
    state = session.initial()
    gen.admit(state)
    outs = list(gen.fewshot_example("no such example", "", True, 0, 4, "Ab", state=state))
    assert "no example font named" in outs[-1]["status"]
    assert gen.admit(state)  # let in again: the refusal freed its place
