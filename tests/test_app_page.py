"""The page's weight: the studio as it ships (the shipped checkpoint and its style map of
4,403 training fonts, launched here on 127.0.0.1) sends a page under 1 MB and a /config
under 300 KB, gzipped to a client that asks for it — the font lists hold a few dozen
names and the map's points come once from its server function, none of them in the
config or the API schema. Measured as ``python -m app.bench_page`` measures them."""
from __future__ import annotations

import json

import httpx
import pytest

from app.bench_page import fetch, sizes
from app.chromium import free_port
from app.fonts import OFFERED
from model import DEFAULT_CHECKPOINT, DEFAULT_NEAREST, DEFAULT_STYLE_MAP

gradio_client = pytest.importorskip("gradio_client")

pytestmark = pytest.mark.slow  # loads the shipped model and serves its whole map

MAX_PAGE, MAX_CONFIG = 1_000_000, 300_000
PICKERS = ("font-a", "font-b", "selected-font", "style-base")


@pytest.fixture(scope="module")
def shipped():
    """(url, the map's names, Client) of the studio on the shipped assets."""
    import torch

    from app.__main__ import launch
    from model.data.style_map import StyleMap

    threads = torch.get_num_threads()
    demo, url = launch(DEFAULT_CHECKPOINT, DEFAULT_STYLE_MAP, port=free_port(), block=False, nearest=DEFAULT_NEAREST)
    try:
        yield url, StyleMap.load(DEFAULT_STYLE_MAP).names(), gradio_client.Client(url, verbose=False)
    finally:
        demo.close()
        torch.set_num_threads(threads)


def test_the_page_and_its_config_are_light_and_gzipped(shipped):
    url, names, _ = shipped
    assert len(names) > 4000  # the whole training library is on the map
    got = sizes(url)
    assert got["/"]["plain"] <= MAX_PAGE, got
    assert got["/config"]["plain"] <= MAX_CONFIG, got
    for route, s in got.items():
        assert s["encoding"] == "gzip", (route, s)
        assert s["decoded"] == s["plain"] and s["gzip"] < s["plain"] / 3, (route, s)
    # a client that does not ask for gzip gets the plain bytes
    assert fetch(url + "config", False)[2] == ""


def test_no_font_list_carries_the_map(shipped):
    """The font lists start with their one font; the API schema names no font; a font list's
    search and the map's points reach the whole library (the map has every point)."""
    url, names, client = shipped
    config = client.config
    for comp in config["components"]:
        if comp.get("props", {}).get("elem_id") in PICKERS:
            assert len(comp["props"]["choices"]) <= 1, comp["props"]["elem_id"]
    info = httpx.get(f"{url}gradio_api/info", timeout=60).json()
    for p in info["named_endpoints"]["/interpolate"]["parameters"][:2]:
        assert p["type"] == {"type": "string"}, p
    found = client.predict("bold italic", api_name="/find_fonts")
    assert len(found) == OFFERED and all("bold italic" in n.lower() for n in found)
    last = names[-1]  # far beyond any list's first names
    assert client.predict(last, api_name="/find_fonts")[0] == last
    smap = next(c["id"] for c in config["components"] if c.get("props", {}).get("elem_id") == "style-map")
    r = httpx.post(f"{url}gradio_api/component_server/", timeout=60, headers={"Accept-Encoding": "gzip"},
                   content=json.dumps({"session_hash": "page-test", "component_id": smap, "fn_name": "all_points",
                                       "data": None}))
    assert r.status_code == 200 and r.headers.get("content-encoding") == "gzip"
    assert r.json()["names"] == names and len(r.json()["x"]) == len(names)


def test_the_first_pair_is_two_readable_text_faces_far_apart(shipped):
    """Issue 31, item 3: the Interpolation tab opens on two upright regular text faces that may
    lend under the default policy (so the slider blends their outlines) and that differ in
    design — measured from their own outlines: one a sans, the other a serif of higher contrast,
    and farther apart in code than half the text faces are from the first."""
    import numpy as np

    from model.data.library import Library
    from model.outline import traits

    url, names, client = shipped
    values = {c["props"]["elem_id"]: c["props"].get("value") for c in client.config["components"]
              if c.get("props", {}).get("elem_id") in PICKERS}
    lib = Library.load(DEFAULT_STYLE_MAP, DEFAULT_NEAREST)
    a, b = lib.text_pair("ofl")
    assert (values["font-a"], values["font-b"]) == (names[a], names[b])
    chars = "IlixzvwuyHEFTabcdeghknopq"
    seen = {}
    for i in (a, b):
        m = lib.style_map.meta[i]
        assert lib.may_lend(i, "ofl") and m["weight_class"] == 400 and not m["italic_angle"], m
        seen[i] = traits.measure(dict(zip(chars, lib.glyphs(i, chars))))
        assert abs(seen[i]["slant"]) < 1 and 0.4 < seen[i]["x_height"] < 0.6, (names[i], seen[i])
    serifs = sorted([(seen[a]["serif"], seen[a]["contrast"]), (seen[b]["serif"], seen[b]["contrast"])])
    assert serifs[0][0] < 0.3 and serifs[1][0] > 0.8 and serifs[1][1] > serifs[0][1] + 0.5, serifs
    z, text = lib.style_map.latents, lib.text_faces("ofl")
    assert np.linalg.norm(z[b] - z[a]) > np.median(np.linalg.norm(z[text] - z[a], axis=1))


def test_a_generation_shows_its_progress_on_the_font_only(shipped):
    """Issue 31, item 6: the progress of a generation greys the glyph grid and the font's
    info, not the map, the font fields or the other outputs."""
    _, _, client = shipped
    config = client.config
    ids = {c.get("props", {}).get("elem_id"): c["id"] for c in config["components"]}
    for dep in config["dependencies"]:
        if dep.get("api_name") in ("random_font", "interpolate", "fewshot_font", "styled"):
            assert sorted(dep["show_progress_on"]) == sorted([ids["glyph-grid"], ids["font-info"]]), dep["api_name"]
            assert ids["style-map"] in dep["outputs"] and ids["style-map"] not in dep["show_progress_on"]
