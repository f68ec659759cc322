"""The app follows its checkpoint's character set: with the tiny checkpoint (the 52 letters,
the digits and the marks: 75 glyphs) the page offers, draws, sets and switches every one of
them; with a letters-only checkpoint (as the shipped one) it shows the 52 letters as before.
Both studios are launched and driven through gradio_client, as any script would."""
from __future__ import annotations

import base64
import html
import io
import json
import re
import socket
import urllib.request
import zipfile

import numpy as np
import pytest
from fontTools.ttLib import TTFont
from PIL import Image

from model.outline.charset import FULL, LETTERS, svg_filename
from model.outline.glyph import path_data, svg_document
from model.synthesis.latent import interpolate

gradio_client = pytest.importorskip("gradio_client")
Client, handle_file = gradio_client.Client, gradio_client.handle_file

pytestmark = pytest.mark.slow  # the app on the session's trained tiny checkpoint

MISSING_BOX = 'width="0.4" height="0.7" fill="none"'  # what the type setter draws for a missing glyph
OUTPUTS = ("grid", "info", "status", "download", "files", "map", "tester", "a", "b", "history")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _launched(ckpt, smap, nearest):
    """(url, Studio of the same checkpoint in this process, client), the app closed after."""
    import torch

    from app.__main__ import launch
    from model.synthesis.studio import Studio

    threads = torch.get_num_threads()
    demo, url = launch(ckpt, smap, port=_free_port(), block=False, nearest=nearest)
    try:
        yield url, Studio(ckpt, smap, nearest=nearest), Client(url, verbose=False)
    finally:
        demo.close()
        torch.set_num_threads(threads)


@pytest.fixture(scope="module")
def wide(tiny_checkpoint, tiny_nearest):
    ckpt, smap = tiny_checkpoint
    yield from _launched(ckpt, smap, tiny_nearest)


@pytest.fixture(scope="module")
def letters(tiny_letters_checkpoint, tiny_checkpoint, tiny_nearest):
    yield from _launched(tiny_letters_checkpoint, tiny_checkpoint[1], tiny_nearest)


def _named(result) -> dict:
    return dict(zip(OUTPUTS, result))


def _cells(grid: str) -> list:
    """The characters of the glyph grid's cells, in order (the HTML escapes & " ')."""
    return [html.unescape(c) for c in re.findall(r'class="dvf-cell(?: dvf-ref)?" data-char="([^"]*)"', grid)]


def _refs(grid: str) -> list:
    return [html.unescape(c) for c in re.findall(r'class="dvf-cell dvf-ref" data-char="([^"]*)"', grid)]


def _sources(grid: str) -> dict:
    return {html.unescape(c): s for c, s in re.findall(r'data-char="([^"]*)" data-source="(\w+)"', grid)}


def _preview_cells(view: str) -> dict:
    """char → synthesized image decoded from the live preview's cells."""
    out = {}
    for c, b64 in re.findall(r'data-char="([^"]*)".*?href="data:image/png;base64,([^"]+)"', view):
        img = Image.open(io.BytesIO(base64.b64decode(b64))).convert("L")
        out[html.unescape(c)] = 1 - np.asarray(img) / 255.0
    return out


def _component(client, elem_id: str) -> dict:
    for comp in client.config["components"]:
        if comp.get("props", {}).get("elem_id") == elem_id:
            return comp["props"]
    raise AssertionError(f"no component #{elem_id}")


def _title(client) -> str:
    values = [str(c.get("props", {}).get("value")) for c in client.config["components"]]
    return next(v for v in values if "dvf-title" in v)


def _values(props) -> list:
    return [c[1] if isinstance(c, (list, tuple)) else c for c in props["choices"]]


def _zip(url: str, out) -> zipfile.ZipFile:
    path = out["download"]
    if isinstance(path, dict):
        path = path.get("value") or path.get("path")
    with urllib.request.urlopen(f"{url}gradio_api/file={path}", timeout=30) as r:
        return zipfile.ZipFile(io.BytesIO(r.read()))


# ---------------------------------------------------------------------------- the page


@pytest.mark.parametrize("which,chars", [("wide", FULL), ("letters", LETTERS)], ids=["wide", "letters"])
def test_the_page_offers_the_checkpoints_set(which, chars, request):
    _, studio, client = request.getfixturevalue(which)
    assert studio.chars == chars
    groups = [p for c in client.config["components"] if c.get("type") == "checkboxgroup" for p in [c["props"]]]
    assert len(groups) == 2 and all(_values(p) == list(chars) for p in groups)  # font file, example font
    pick = _component(client, "pick-char")
    assert _values(pick) == list(chars)
    assert _component(client, "download")["label"].startswith(f"Download zip ({len(chars)} SVGs")
    if chars == LETTERS:  # as before the wider set
        assert "give a few letters, get all 52 as images" in _title(client)
        assert pick["label"] == "Switch a glyph: letter"
        assert all(p["label"] == "Reference letters (1 to 8)" for p in groups)
    else:
        assert "get all 75 (52 letters, 10 digits and 13 marks) as images" in _title(client)
        assert pick["label"] == "Switch a glyph: character"
        assert all(p["label"] == "Reference characters (1 to 8)" for p in groups)


# ---------------------------------------------------------------------------- the grid and the tester


def test_wide_font_shows_every_glyph_and_sets_digits(wide, dejavu_serif):
    url, studio, client = wide
    ticked = ["A", "b", "0", "&"]
    out = _named(client.predict(handle_file(dejavu_serif), ticked, False, 0, 3, "A1 b&?",
                                api_name="/fewshot_font"))
    assert out["status"].startswith("Generated"), out["status"]
    assert _cells(out["grid"]) == list(FULL)
    assert 'data-char="0"' in out["grid"] and 'data-char="&amp;"' in out["grid"]
    assert _refs(out["grid"]) == ticked  # a digit and a mark are references too
    # the glyphs are the library's own for the same references and settings
    refs = studio.references_from_font(dejavu_serif, "Ab0&")
    want = studio.generate(studio.code(refs), refs, samples=3, refine=False, seed=0)
    for c in "1&?":
        assert want.final[c], c
    # the type tester draws the digit and the marks: 5 glyphs, the library's outlines, no boxes
    tester = out["tester"]
    assert tester.count("<path") == 5 and "not in the font" not in tester
    assert f'd="{path_data(want.final["1"])}"' in tester and f'd="{path_data(want.final["?"])}"' in tester
    typed = client.predict("A1", api_name="/typeset")
    assert typed.count("<path") == 2 and f'd="{path_data(want.final["1"])}"' in typed
    # the letters the font composes from its glyphs are set too: Ș (S and the comma below), ı (i undotted)
    typed = client.predict("Șı", api_name="/typeset")
    assert typed.count("<path") == 2 and "not in the font" not in typed
    assert "not in the font (shown as boxes): é" in client.predict("é", api_name="/typeset")  # no acute drawn
    with _zip(url, out) as z:
        summary = json.loads(z.read("summary.json"))
        assert {f"svg/{svg_filename(c)}" for c in FULL} <= set(z.namelist())
        cmap = TTFont(io.BytesIO(z.read("font.ttf"))).getBestCmap()
        assert ord("Ș") in cmap and ord("ı") in cmap and ord("é") not in cmap
    assert summary["references"] == ["A", "b", "0", "&"] and list(summary["glyphs"]) == list(FULL)
    assert summary["composites"]["Ș"] == ["S", "uni0326"] and summary["coverage"]["of"] == 319


def test_letters_only_font_is_as_before(letters, dejavu_serif):
    _, studio, client = letters
    out = _named(client.predict(handle_file(dejavu_serif), ["A", "b"], False, 0, 2, "A1", api_name="/fewshot_font"))
    assert out["status"].startswith("Generated"), out["status"]
    assert _cells(out["grid"]) == list(LETTERS)
    assert 'data-char="0"' not in out["grid"] and 'data-char="&amp;"' not in out["grid"]
    assert "each letter:" in out["grid"]
    # the 1 is not in the font: a box and a note, as before
    assert out["tester"].count("<path") == 1 and "not in the font (shown as boxes): 1" in out["tester"]
    # a digit is no reference choice of this checkpoint
    with pytest.raises(Exception, match="not one of its 52 choices"):
        client.predict(handle_file(dejavu_serif), ["A", "0"], False, 0, 2, "", api_name="/fewshot_font")


def test_a_digit_svg_is_a_reference_of_the_wide_font(wide, dejavu_serif, tmp_path):
    from model.outline.fonts import open_font

    _, _, client = wide
    face = open_font(dejavu_serif)[0]
    paths = []
    for c in "a0":
        p = tmp_path / svg_filename(c)  # a.svg, zero.svg: the name says which character
        p.write_text(svg_document(path_data(face.outline(c))))
        paths.append(str(p))
    out = _named(client.predict([handle_file(p) for p in paths], "", False, 0, 2, "", api_name="/fewshot_svg"))
    assert out["status"].startswith("Generated"), out["status"]
    assert _refs(out["grid"]) == ["a", "0"] and _cells(out["grid"]) == list(FULL)


# ---------------------------------------------------------------------------- switching a glyph


def test_a_mark_of_the_wide_font_can_switch_candidate(wide, dejavu_serif):
    url, _, client = wide
    out = _named(client.predict(handle_file(dejavu_serif), ["A", "b"], True, 0, 3, "?", api_name="/fewshot_font"))
    assert out["status"].startswith("Generated"), out["status"]
    with _zip(url, out) as z:
        summary = json.loads(z.read("summary.json"))
        before = z.read("svg/question.svg").decode()
    pool = summary["pool"]["?"]
    chosen = [e["chosen"] for e in pool].index(True)
    assert _sources(out["grid"])["?"] == pool[chosen]["source"]
    listed = client.predict("?", api_name="/candidates")
    assert listed["value"] == chosen and [v for _, v in listed["choices"]] == list(range(len(pool)))
    other = next((i for i, e in enumerate(pool) if e["source"] != pool[chosen]["source"]), (chosen + 1) % len(pool))
    res = _named(client.predict("?", other, "?", api_name="/use_candidate"))
    assert f"now uses candidate {other + 1}" in res["status"], res["status"]
    assert _sources(res["grid"])["?"] == pool[other]["source"]
    with _zip(url, res) as z:
        after = json.loads(z.read("summary.json"))
        assert [e["chosen"] for e in after["pool"]["?"]].index(True) == other
        assert z.read("svg/question.svg").decode() != before
    assert {c: v["source"] for c, v in after["scores"].items() if c != "?"} == \
        {c: v["source"] for c, v in summary["scores"].items() if c != "?"}


def test_letters_only_font_offers_no_mark_to_switch(letters):
    _, _, client = letters
    with pytest.raises(Exception, match="not one of its 52 choices"):
        client.predict("?", api_name="/candidates")


# ---------------------------------------------------------------------------- interpolation and random


def test_wide_interpolation_previews_and_strips_digits(wide):
    _, studio, client = wide
    names = studio.style_map.names()
    a, b = names[0], names[-1]
    view = client.predict(a, b, 0.5, "A1&", api_name="/interp_preview")
    cells = _preview_cells(view)
    assert sorted(cells) == sorted("A1&")
    own, _ = studio.preview(interpolate(studio.style_map.latents[0], studio.style_map.latents[-1], 0.5), "A1&")
    assert np.abs(np.stack([cells[c] for c in "A1&"]) - own).max() <= 1 / 255 + 1e-6
    assert MISSING_BOX not in view  # the word above the sheet is set whole
    strip = client.predict(a, b, "A1", api_name="/interp_strip")
    assert strip.count("λ=") == 7 and strip.count("<path") == 14  # A and 1 in each of the 7 steps
    assert MISSING_BOX not in strip
    # empty: the 52 letters, as the word box says
    assert sorted(_preview_cells(client.predict(a, b, 0.5, "", api_name="/interp_preview"))) == sorted(LETTERS)


def test_letters_only_interpolation_keeps_to_the_letters(letters):
    _, studio, client = letters
    names = studio.style_map.names()
    a, b = names[0], names[-1]
    view = client.predict(a, b, 0.5, "A1&", api_name="/interp_preview")
    assert sorted(_preview_cells(view)) == ["A"]
    assert view.count(MISSING_BOX) == 2  # the word is set with boxes for 1 and &, as before
    strip = client.predict(a, b, "A1", api_name="/interp_strip")
    assert strip.count("λ=") == 7
    assert MISSING_BOX not in strip  # the 1 is left out of the strip's text (no box for it), as before


def test_a_wide_random_font_has_every_glyph(wide):
    url, _, client = wide
    out = _named(client.predict(5, 1.0, False, 2, "0?", api_name="/random_font"))
    assert out["status"].startswith("Generated"), out["status"]
    assert _cells(out["grid"]) == list(FULL) and _refs(out["grid"]) == []
    assert out["tester"].count("<path") == 2 and "not in the font" not in out["tester"]
    with _zip(url, out) as z:
        assert {"svg/zero.svg", "svg/question.svg", "raw/ampersand.svg"} <= set(z.namelist())


def test_a_letters_only_random_font_has_the_letters(letters):
    _, _, client = letters
    out = _named(client.predict(5, 1.0, False, 2, "0?", api_name="/random_font"))
    assert out["status"].startswith("Generated"), out["status"]
    assert _cells(out["grid"]) == list(LETTERS)
    assert "not in the font (shown as boxes): 0 ?" in out["tester"]
