"""The web app through its API: a launched studio on the tiny checkpoint, driven with
gradio_client as any script would, results checked by their pixels and files."""
from __future__ import annotations

import base64
import io
import json
import os
import re
import socket
import urllib.request
import zipfile

import numpy as np
import pytest
from fontTools.ttLib import TTFont
from PIL import Image

from conftest import build_cff_font
from model.outline.fonts import open_font
from model.outline.glyph import CHARS, path_data, render, svg_document, svg_filename
from model.report.preview import interpolate
from model.synthesis import retrieval

gradio_client = pytest.importorskip("gradio_client")
Client, handle_file = gradio_client.Client, gradio_client.handle_file

pytestmark = pytest.mark.slow  # every test but one drives the app on the session's trained tiny checkpoint

OUTPUTS = ("grid", "info", "status", "download", "files", "map", "tester", "a", "b", "history")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def app(tiny_checkpoint, tiny_nearest):
    """(url, Studio of the same checkpoint in this process) — the app runs in this process
    too, so both see the same torch settings and must agree to the pixel."""
    import torch

    from app.__main__ import launch
    from model.synthesis.studio import Studio

    threads = torch.get_num_threads()
    ckpt, smap = tiny_checkpoint
    demo, url = launch(ckpt, smap, port=_free_port(), block=False, nearest=tiny_nearest)
    try:
        yield url, Studio(ckpt, smap, nearest=tiny_nearest), demo
    finally:
        demo.close()
        torch.set_num_threads(threads)


@pytest.fixture(scope="module")
def client(app):
    return Client(app[0], verbose=False)


@pytest.fixture(scope="module")
def serif_svgs(tmp_path_factory, dejavu_serif):
    """A B a b of DejaVu Serif as SVG files named by the contract (A_.svg, a.svg)."""
    from model.outline.fonts import open_font

    d = tmp_path_factory.mktemp("svg_refs")
    face = open_font(dejavu_serif)[0]
    paths = []
    for c in "ABab":
        p = d / svg_filename(c)
        p.write_text(svg_document(path_data(face.outline(c))))
        paths.append(str(p))
    return paths


def _named(result) -> dict:
    return dict(zip(OUTPUTS, result))


def _fetch(url: str, server_path: str) -> bytes:
    """A file the app offers, fetched over HTTP as the browser would."""
    if isinstance(server_path, dict):
        server_path = server_path.get("value") or server_path.get("path")
    with urllib.request.urlopen(f"{url}gradio_api/file={server_path}", timeout=30) as r:
        return r.read()


_NUMBER = re.compile(rb"-?\d+(?:\.\d+)?(?:e-?\d+)?")


def _same_drawing(a: bytes, b: bytes, label: str) -> None:
    """Two SVG files hold the same commands with coordinates equal to within 1e-4 em."""
    assert _NUMBER.sub(b"#", a) == _NUMBER.sub(b"#", b), label
    x = np.array([float(v) for v in _NUMBER.findall(a)])
    y = np.array([float(v) for v in _NUMBER.findall(b)])
    assert np.allclose(x, y, rtol=0, atol=1e-4), (label, np.abs(x - y).max())


def _zip(url, out) -> zipfile.ZipFile:
    return zipfile.ZipFile(io.BytesIO(_fetch(url, out["download"])))


def _raw_images(z: zipfile.ZipFile, folder: str = "raw") -> np.ndarray:
    paths = []
    for c in CHARS:
        d = re.search(r'd="([^"]*)"', z.read(f"{folder}/{svg_filename(c)}").decode()).group(1)
        paths.append(d)
    return render(paths, 64)


def _cell_images(html: str) -> dict:
    """char → synthesized image decoded from the live preview's cells."""
    out = {}
    for c, b64 in re.findall(r'data-char="(.)".*?href="data:image/png;base64,([^"]+)"', html):
        out[c] = 1 - np.asarray(Image.open(io.BytesIO(base64.b64decode(b64))).convert("L")) / 255.0
    return out


def test_fewshot_from_svg_uploads_is_the_library_result(app, client, serif_svgs, tmp_path):
    url, studio, _ = app
    out = _named(client.predict([handle_file(p) for p in serif_svgs], "", False, 0, 6, "Hamburg",
                                api_name="/fewshot_svg"))
    assert out["status"].startswith("Generated"), out["status"]
    assert len(re.findall(r'class="dvf-cell(?: dvf-ref)?" data-char', out["grid"])) == len(studio.chars)
    assert re.findall(r'class="dvf-cell dvf-ref" data-char="(.)"', out["grid"]) == list("ABab")
    # the very glyphs python -m model.generate makes from the same files and settings
    refs = studio.references_from_svg(serif_svgs)
    want = studio.generate(studio.code(refs), refs, samples=6, refine=False, seed=0)
    want_img = render([path_data(want.raw[c] or []) for c in CHARS], 64)
    with _zip(url, out) as z:
        assert np.abs(_raw_images(z) - want_img).max() < 1e-6
        names = set(z.namelist())
        assert {f"svg/{svg_filename(c)}" for c in CHARS} <= names
        assert {"font.otf", "contact_sheet.png", "summary.json"} <= names
        summary = json.loads(z.read("summary.json"))
        (tmp_path / "font.otf").write_bytes(z.read("font.otf"))
        sheet = Image.open(io.BytesIO(z.read("contact_sheet.png")))
    assert summary["references"] == list("ABab")
    assert summary["latent"] == pytest.approx([round(float(v), 5) for v in want.z], abs=1e-5)
    font = TTFont(str(tmp_path / "font.otf"))
    assert {ord(c) for c in CHARS} <= set(font.getBestCmap())
    assert sheet.width > 1000
    # the generated font is a marked point on the map, with its 3 nearest training fonts named
    gen = json.loads(out["map"])["generated"]
    assert gen[-1]["name"] == "Few-shot (SVG) #1" and len(gen[-1]["nearest"]) == 3
    assert all(f"**{n}**" in out["info"] for n in gen[-1]["nearest"])
    # the separate files offered beside the zip open too
    files = out["files"]
    assert len(files) == 3 and _fetch(url, files[1])[:4] == b"OTTO"
    assert Image.open(io.BytesIO(_fetch(url, files[2]))).width == sheet.width
    # and the type tester sets the text in it: 7 letters, 7 glyph paths
    assert out["tester"].count("<path") == 7


def test_each_glyph_shows_its_source_and_can_switch_candidate(app, client, serif_svgs):
    url, studio, _ = app
    out = _named(client.predict([handle_file(p) for p in serif_svgs], "", True, 0, 3, "gag",
                                api_name="/fewshot_svg"))
    assert out["status"].startswith("Generated"), out["status"]
    sources = re.findall(r'data-char="([^"]*)" data-source="(\w+)"', out["grid"])
    # the uploaded references come back as given ("reference"); the rest are generated
    assert len(sources) == len(studio.chars)  # the tiny checkpoint draws all 75
    assert {s for _, s in sources} <= {"model", "nearest", "trace", "reference"}
    assert dict(sources)["g"] != "reference"
    assert len(re.findall(r'class="dvf-src dvf-src-(\w+)"', out["grid"])) == len(studio.chars)
    with _zip(url, out) as z:
        summary = json.loads(z.read("summary.json"))
        before = z.read("svg/g.svg").decode()
    pool = summary["pool"]["g"]
    chosen = [e["chosen"] for e in pool].index(True)
    assert summary["scores"]["g"]["source"] == pool[chosen]["source"] == dict(sources)["g"]
    listed = client.predict("g", api_name="/candidates")
    assert listed["value"] == chosen and [v for _, v in listed["choices"]] == list(range(len(pool)))
    assert listed["choices"][chosen][0].endswith("chosen") and "nan" not in str(listed["choices"])
    other = next(i for i, e in enumerate(pool) if i != chosen and e["source"] != pool[chosen]["source"]) \
        if len({e["source"] for e in pool}) > 1 else (chosen + 1) % len(pool)
    res = _named(client.predict("g", other, "gag", api_name="/use_candidate"))
    assert f"now uses candidate {other + 1}" in res["status"], res["status"]
    assert dict(re.findall(r'data-char="(.)" data-source="(\w+)"', res["grid"]))["g"] == pool[other]["source"]
    with _zip(url, res) as z:
        after = json.loads(z.read("summary.json"))
        assert [e["chosen"] for e in after["pool"]["g"]].index(True) == other
        assert after["pool"]["g"][other]["stage"] == "fine"
        assert z.read("svg/g.svg").decode() != before
        assert z.read("svg/a.svg") is not None
    # the other glyphs kept their choice
    assert {c: v["source"] for c, v in after["scores"].items() if c != "g"} == \
        {c: v["source"] for c, v in summary["scores"].items() if c != "g"}
    # no candidate chosen: refused with a message, the font stays as it was
    bad = _named(client.predict("g", None, "gag", api_name="/use_candidate"))
    assert "choose a glyph and one of its candidates" in bad["status"]
    assert client.predict("g", api_name="/candidates")["value"] == other


def test_svg_characters_can_be_given_per_file(app, client, serif_svgs, tmp_path):
    # the same outlines under neutral names, told which letter each is (? = from the name)
    renamed = []
    for i, p in enumerate(serif_svgs):
        q = tmp_path / f"glyph{i}.svg"
        q.write_bytes(open(p, "rb").read())
        renamed.append(str(q))
    renamed[3] = serif_svgs[3]  # b.svg keeps its telling name
    out = _named(client.predict([handle_file(p) for p in renamed], "ABa?", False, 0, 2, "", api_name="/fewshot_svg"))
    assert out["status"].startswith("Generated"), out["status"]
    assert re.findall(r'class="dvf-cell dvf-ref" data-char="(.)"', out["grid"]) == list("ABab")


def test_the_svg_placement_is_shown_corrected_and_used(app, client, serif_svgs, tiny_checkpoint, tiny_nearest,
                                                        tmp_path):
    """The SVG tab shows the uploaded glyphs on the canvas with the guides; the person's scale
    and shift redraw them, a generation uses exactly that placement (its references come back
    so placed), and the command line with --svg-scale/--svg-shift writes the same font."""
    from model.cli.generate import main

    url, studio, _ = app
    files = [handle_file(p) for p in serif_svgs]
    plain = client.predict(files, "", 1.0, 0.0, api_name="/svg_placement")
    assert plain.count('class="reference"') == 4 and 'data-guide="x-height"' in plain
    assert "A_.svg" in plain and "corrected by hand" not in plain
    shown = client.predict(files, "", 1.3, 0.02, api_name="/svg_placement")
    refs = studio.references_from_svg(serif_svgs, None, 1.3, 0.02)
    assert f'd="{path_data(refs.outlines["A"])}"' in shown and f'd="{path_data(refs.outlines["A"])}"' not in plain
    assert "scaled ×1.3 and moved up 0.02 em" in shown
    broken = tmp_path / "A_.svg"
    broken.write_text("<svg xmlns='http://www.w3.org/2000/svg'><path d='M0 0 L'/></svg>")
    assert "⚠️" in client.predict([handle_file(str(broken))], "", 1.0, 0.0, api_name="/svg_placement")

    out = _named(client.predict(files, "", False, 0, 2, "", False, 1.3, 0.02, api_name="/fewshot_svg"))
    assert out["status"].startswith("Generated"), out["status"]
    ckpt, smap = tiny_checkpoint
    assert main(["few-shot", "--svg", *serif_svgs, "--svg-scale", "1.3", "--svg-shift", "0.02", "--samples", "2",
                 "--no-refine", "--seed", "0", "--checkpoint", ckpt, "--style-map", smap, "--nearest", tiny_nearest,
                 "--out", str(tmp_path / "cli")]) == 0
    cli = json.loads((tmp_path / "cli" / "summary.json").read_text())
    with _zip(url, out) as z:
        summary = json.loads(z.read("summary.json"))
        for c in "ABab":
            got = z.read(f"svg/{svg_filename(c)}")
            assert got == (tmp_path / "cli" / "svg" / svg_filename(c)).read_bytes(), c
            d = re.search(r'd="([^"]*)"', got.decode()).group(1)
            assert np.abs(render([d], 128) - render([path_data(refs.outlines[c])], 128)).mean() < 2e-3, c
        raw = {c: z.read(f"raw/{svg_filename(c)}") for c in CHARS}
    assert summary["svg_placement"] == cli["svg_placement"] == {"scale": 1.3, "shift_em": 0.02}
    assert summary["latent"] == cli["latent"]
    for c in CHARS:  # the same drawing; the last printed digit may differ (the server's torch threads)
        _same_drawing(raw[c], (tmp_path / "cli" / "raw" / svg_filename(c)).read_bytes(), c)


def test_fewshot_from_a_font_file(app, client, dejavu_sans):
    url, studio, _ = app
    out = _named(client.predict(handle_file(dejavu_sans), ["A", "B", "a", "b"], False, 0, 4, "Ab",
                                api_name="/fewshot_font"))
    assert out["status"].startswith("Generated"), out["status"]
    # the page names the 3 training fonts whose A B a b are closest to the references, with
    # their distance (model.synthesis.retrieval): DejaVu Sans itself first
    names = re.findall(r"\*\*([^*]+)\*\* \((\d+\.\d+)\)", out["info"].split("closest existing fonts**")[1])
    assert len(names) == 3 and all(n in studio.style_map.names() for n, _ in names)
    refs = studio.references_from_font(dejavu_sans, "ABab")
    rank = retrieval.by_references(studio.library, refs, studio.encode(refs))
    assert [n for n, _ in names] == [n for n, _ in rank.named(studio.library, 3)]
    assert names[0][0] == "DejaVu Sans" and float(names[0][1]) < 0.001
    with _zip(url, out) as z:
        assert json.loads(z.read("summary.json"))["references"] == list("ABab")


def test_the_regenerate_checkbox_draws_the_references_anew(app, client, dejavu_sans, tmp_path):
    """By default the uploaded font's A B a b come back as given (source "reference", the
    font's own outlines in the zip); ticked, "regenerate" makes them generated glyphs. (A
    slanted DejaVu Sans: a design no training font draws, so a generated glyph is not the
    given one; DejaVu Sans itself is a training font, whose own a would come back.)"""
    url, studio, _ = app
    font = build_cff_font(str(tmp_path / "Slanted.otf"), dejavu_sans, family="Slanted Sans", slant=0.25)
    kept = _named(client.predict(handle_file(font), ["A", "B", "a", "b"], False, 0, 2, "", False,
                                 api_name="/fewshot_font"))
    anew = _named(client.predict(handle_file(font), ["A", "B", "a", "b"], False, 0, 2, "", True,
                                 api_name="/fewshot_font"))
    src = lambda out: dict(re.findall(r'data-char="([^"]*)" data-source="(\w+)"', out["grid"]))  # noqa: E731
    assert [src(kept)[c] for c in "ABab"] == ["reference"] * 4
    assert all(src(anew)[c] != "reference" for c in "ABab"), src(anew)
    face = open_font(font)[0]
    for out, same in ((kept, True), (anew, False)):
        with _zip(url, out) as z:
            d = re.search(r'd="([^"]*)"', z.read("svg/a.svg").decode()).group(1)
        l1 = np.abs(render([d], 256) - render([path_data(face.outline("a"))], 256)).mean()
        assert (l1 < 0.003) == same, l1


def test_fewshot_from_an_example_font(app, client):
    from app.fonts import example_fonts

    examples = example_fonts()
    if not examples:
        pytest.skip("no example fonts shipped or on this machine")
    name = next(iter(examples))
    out = _named(client.predict(name, ["H", "a", "m"], False, 0, 2, "", api_name="/fewshot_example"))
    assert out["status"].startswith("Generated"), out["status"]
    assert re.findall(r'class="dvf-cell dvf-ref" data-char="(.)"', out["grid"]) == ["H", "a", "m"]


def test_interpolation_ends_are_the_fonts_themselves(app, client):
    url, studio, _ = app
    names = studio.style_map.names()
    a, b = names[0], names[-1]
    za, zb = studio.style_map.latents[0], studio.style_map.latents[-1]
    own_a, _ = studio.preview(za, CHARS)  # the letters the page previews
    own_b, _ = studio.preview(zb, CHARS)
    views = {t: _cell_images(client.predict(a, b, t, "", api_name="/interp_preview")) for t in (0.0, 0.5, 1.0)}
    for t, cells in views.items():
        assert sorted(cells) == sorted(CHARS), t
    stack = {t: np.stack([views[t][c] for c in CHARS]) for t in views}
    tol = 1 / 255 + 1e-6  # the images travel as 8-bit PNG
    assert np.abs(stack[0.0] - own_a).max() <= tol
    assert np.abs(stack[1.0] - own_b).max() <= tol
    own_mid, _ = studio.preview(interpolate(za, zb, 0.5), CHARS)
    assert np.abs(stack[0.5] - own_mid).max() <= tol
    if np.abs(own_a - own_b).mean() > 1e-3:  # a model whose images tell the two fonts apart
        assert np.abs(stack[0.5] - own_a).mean() > 1e-4 and np.abs(stack[0.5] - own_b).mean() > 1e-4
    # a word previews only its letters
    word = _cell_images(client.predict(a, b, 0.3, "Hamburg", api_name="/interp_preview"))
    assert sorted(word) == sorted("Hamburg")
    # the whole font at λ = 0 is A itself: its own outlines where its licence lets it lend (the
    # tiny library's slanted copies are OFL; DejaVu's Vera licence is not, tests/conftest.py)
    lending = [n for n in names if n.startswith("Slant")]
    a, b = lending[0], lending[-1]
    at0 = _named(client.predict(a, b, 0.0, False, 0, 3, "", api_name="/interpolate"))
    assert at0["status"].startswith("Generated"), at0["status"]
    lib = studio.library
    row = lib.row(studio.style_map.find(a))
    own = render([path_data(lib.glyph(row, c)) for c in CHARS], 64)
    with _zip(url, at0) as z0:
        got = _raw_images(z0, "svg")
        assert json.loads(z0.read("summary.json"))["interpolation"] == {"a": a, "b": b, "t": 0.0}
    assert np.abs(got - own).mean() < 1e-3 and np.abs(got - own).max() < 0.2  # the written coordinates' rounding


def test_the_slider_shows_the_outlines_the_font_will_have(app, client):
    """Where the two fonts may lend (the tiny library's slanted copies are OFL), the live view's
    vector glyphs are their outlines blended at λ — A's own at 0, B's at 1, neither between —
    not the decoder's raw guesses; DejaVu (Vera licence) lends only when the switch allows any."""
    from model.report.preview import command_elements

    url, studio, _ = app
    names = studio.style_map.names()
    lending = [n for n in names if n.startswith("Slant")]
    a, b = lending[0], lending[-1]
    lib = studio.library

    def own(name, c):
        return command_elements(lib.glyph(lib.row(studio.style_map.find(name)), c), points=False, scale=1.6)

    at = {t: client.predict(a, b, t, "", api_name="/interp_preview") for t in (0.0, 0.5, 1.0)}
    for c in "AHag":
        assert own(a, c) in at[0.0] and own(b, c) in at[1.0], c
        assert own(a, c) not in at[0.5] and own(b, c) not in at[0.5], c
    vera = [n for k, n in enumerate(names) if not lib.may_lend(k, "ofl")][:2]
    ofl = client.predict(vera[0], vera[1], 0.0, "", "ofl", api_name="/interp_preview")
    anyone = client.predict(vera[0], vera[1], 0.0, "", "any", api_name="/interp_preview")
    assert own(vera[0], "H") not in ofl and own(vera[0], "H") in anyone


def test_a_generated_font_is_an_interpolation_end(app, client):
    url, studio, _ = app
    out = _named(client.predict(21, 0.8, False, 2, "", api_name="/random_font"))
    with _zip(url, out) as z:
        z_gen = np.asarray(json.loads(z.read("summary.json"))["latent"], np.float32)
    name = "★ " + json.loads(out["map"])["generated"][-1]["name"]
    assert name in [c[0] for c in out["a"]["choices"]]  # offered as A (and B)
    cells = _cell_images(client.predict(name, studio.style_map.names()[0], 0.0, "Ab", api_name="/interp_preview"))
    own, _ = studio.preview(z_gen, "Ab")
    # the summary's code is rounded to 5 decimals: the images agree to a grey level or two
    assert np.abs(np.stack([cells["A"], cells["b"]]) - own).max() < 0.02


def test_interpolation_strip_has_seven_steps(client):
    info = client.view_api(return_format="dict")
    assert "/interp_strip" in info["named_endpoints"]
    a = client.predict("DejaVu Sans", "DejaVu Serif", "Ab", api_name="/interp_strip")
    assert a.count("λ=") == 7 and "λ=0.00 A" in a and "λ=1.00 B" in a


def test_random_sampling_is_deterministic(app, client):
    url, _, _ = app

    def draw(seed):
        out = _named(client.predict(seed, 1.0, False, 2, "", api_name="/random_font"))
        assert out["status"].startswith("Generated"), out["status"]
        with _zip(url, out) as z:
            return {n: z.read(n) for n in z.namelist() if n.startswith(("svg/", "raw/"))}

    first, again, other = draw(3), draw(3), draw(4)
    assert first == again
    assert first != other


def test_bad_inputs_say_why_and_keep_the_results(app, client, serif_svgs, tmp_path):
    good = _named(client.predict(7, 1.0, False, 2, "Ab", api_name="/random_font"))
    assert good["status"].startswith("Generated")
    before = client.predict("Ab", api_name="/typeset")
    assert before.count("<path") == 2

    def svg_call(paths, chars=""):
        return _named(client.predict([handle_file(p) for p in paths], chars, False, 0, 2, "Ab",
                                     api_name="/fewshot_svg"))["status"]

    not_svg = tmp_path / "A_.svg"
    not_svg.write_text("this is a shopping list, not a drawing")
    bad_path = tmp_path / "B_.svg"
    bad_path.write_text('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 1 1"><path d="M0 0 L oops"/></svg>')
    nine = []
    (tmp_path / "nine").mkdir()
    for i in range(9):
        q = tmp_path / "nine" / f"{CHARS[i]}_.svg"
        q.write_bytes(open(serif_svgs[0], "rb").read())
        nine.append(str(q))
    not_font = tmp_path / "font.ttf"
    not_font.write_text("not a font")
    cases = {
        "not-svg": (svg_call([str(not_svg)]), "not"),
        "unparsable": (svg_call([str(bad_path)]), "path data"),
        "too many": (svg_call(nine), "at most 8"),
        "chars vs files": (svg_call(serif_svgs, "AB"), "one per file"),
        "no files": (_named(client.predict([], "", False, 0, 2, "", api_name="/fewshot_svg"))["status"], "upload 1 to 8"),
        "not a font": (_named(client.predict(handle_file(str(not_font)), ["A"], False, 0, 2, "",
                                             api_name="/fewshot_font"))["status"], "not a font file"),
        "no references": (_named(client.predict(handle_file(str(not_font)), [], False, 0, 2, "",
                                                api_name="/fewshot_font"))["status"], "tick 1 to 8"),
        "unknown font": (_named(client.predict("No Such Font", "DejaVu Sans", 0.5, False, 0, 2, "",
                                               api_name="/interpolate"))["status"], "No Such Font"),
    }
    for what, (status, needle) in cases.items():
        assert status.startswith("⚠️"), (what, status)
        assert needle.lower() in status.lower(), (what, status)
        assert "/tmp/gradio" not in status, (what, status)  # names the file, not the server's folders
    # refused before it leaves: over 5 MB, and a file that is not .svg for the SVG input
    big = tmp_path / "a.svg"
    big.write_text(open(serif_svgs[2]).read().replace("</svg>", "<!--" + "x" * (5 * 2**20 + 10) + "--></svg>"))
    with pytest.raises(Exception, match="maximum file size"):
        svg_call([str(big)])
    with pytest.raises(Exception, match="Invalid file type"):
        svg_call([str(not_font)])
    # the server is up and the session's font is the one made before the refusals
    assert client.predict("Ab", api_name="/typeset") == before


def test_each_session_keeps_its_own_font(app):
    url = app[0]
    one, two = Client(url, verbose=False), Client(url, verbose=False)
    t1 = _named(one.predict(11, 1.0, False, 2, "Hamburg", api_name="/random_font"))["tester"]
    t2 = _named(two.predict(12, 1.0, False, 2, "Hamburg", api_name="/random_font"))["tester"]
    assert t1 != t2
    assert one.predict("Hamburg", api_name="/typeset") == t1
    assert two.predict("Hamburg", api_name="/typeset") == t2
    fresh = Client(url, verbose=False)
    assert "Generate a font" in fresh.predict("Hamburg", api_name="/typeset")


def test_the_map_finds_colours_and_selects(app, client):
    _, studio, _ = app
    names = studio.style_map.names()
    i = names.index("DejaVu Serif")
    m, selected, status = client.predict("dejavu serif", api_name="/search")
    v = json.loads(m)
    assert i in v["highlight"] and selected == "DejaVu Serif" and v["selected"] == i
    assert all("dejavu serif" in names[k].lower() for k in v["highlight"])
    assert "No font" in client.predict("zzzz-no-such", api_name="/search")[2]
    assert json.loads(client.predict("weight", api_name="/colour"))["colour"] == "weight"
    assert json.loads(client.predict(names[2], api_name="/select_font"))["selected"] == 2


def test_fonts_found_by_the_search_are_the_ones_used(app, client):
    """The font lists' search (``/find_fonts``, what typing into A, B or the selected font
    asks): the names that hold the text, the exact one first; the preview of two of them is
    those fonts' own. The API schema names no font: any map name is taken."""
    _, studio, _ = app
    names = studio.style_map.names()
    found = client.predict("dejavu serif", api_name="/find_fonts")
    assert found[0] == "DejaVu Serif" and all("dejavu serif" in n.lower() for n in found)
    assert sorted(found) == sorted(n for n in names if "dejavu serif" in n.lower())
    assert client.predict("zzzz-no-such", api_name="/find_fonts") == []
    a, b = found[-1], client.predict("mono", api_name="/find_fonts")[0]
    cells = _cell_images(client.predict(a, b, 0.0, "Ab", api_name="/interp_preview"))
    own, _ = studio.preview(studio.style_map.latents[names.index(a)], "Ab")
    assert np.abs(np.stack([cells["A"], cells["b"]]) - own).max() <= 1 / 255 + 1e-6
    info = client.view_api(return_format="dict")["named_endpoints"]["/interp_preview"]["parameters"]
    assert [p["type"] for p in info[:2]] == [{"type": "string"}] * 2
    # a generation offers the session's fonts and the map's first few dozen as A and B, not all
    out = _named(client.predict(23, 0.8, False, 2, "", api_name="/random_font"))
    offered = [c[0] for c in out["a"]["choices"]]
    assert offered[0].startswith("★ Random seed 23") and len(offered) <= 1 + 50 + 50


def _name_table(url, out, tmp_path):
    """The name table of the font.otf in a reply's zip."""
    with _zip(url, out) as z:
        (tmp_path / "named.otf").write_bytes(z.read("font.otf"))
    return TTFont(str(tmp_path / "named.otf"))["name"]


def test_the_font_name_names_every_kind_of_font(app, client, serif_svgs, dejavu_sans, tmp_path, capsys):
    """The "Font name" field: given, each kind of generation writes it into font.otf's name
    table; left empty, the name the command line gives by default; a bad one is refused in
    one line, in the words of the command line's --family check, before any work."""
    from model.cli.generate import main

    url, _, _ = app
    kinds = {  # kind → (call with a font name, the command line's default family)
        "svg": (lambda f: client.predict([handle_file(p) for p in serif_svgs], "", False, 0, 2, "", False, 1.0, 0.0,
                                         f, api_name="/fewshot_svg"), "Drawn "),
        "font": (lambda f: client.predict(handle_file(dejavu_sans), ["A", "B", "a", "b"], False, 0, 2, "", False, f,
                                          api_name="/fewshot_font"), "DejaVu Sans DVF"),
        "interpolation": (lambda f: client.predict("DejaVu Sans", "DejaVu Serif", 0.5, False, 0, 2, "", f,
                                                   api_name="/interpolate"), "DejaVu Sans x Serif 50"),
        "random": (lambda f: client.predict(7, 0.8, False, 2, "", f, api_name="/random_font"), "Random 7"),
        "reconstruct": (lambda f: client.predict("DejaVu Serif", False, 0, 2, "", f, api_name="/reconstruct"),
                        "DejaVu Serif DVF"),
    }
    for kind, (call, default) in kinds.items():
        for given, want in (("Studio  Test 9", "Studio Test 9"), ("", default)):
            out = _named(call(given))
            assert out["status"].startswith("Generated"), (kind, out["status"])
            names = _name_table(url, out, tmp_path)
            family = names.getDebugName(16) or names.getDebugName(1)
            assert family.startswith(want), (kind, given, family)
            if given:
                assert "font name **Studio Test 9**" in out["info"], out["info"]
    before = client.predict("Ab", api_name="/typeset")
    for bad in ("My/Font", "x" * 40):
        status = _named(client.predict(3, 0.8, False, 2, "", bad, api_name="/random_font"))["status"]
        assert main(["random", "--seed", "3", "--family", bad, "--out", str(tmp_path / "never")]) == 2
        cli = capsys.readouterr().err.strip()
        assert status.startswith("⚠️") and "\n" not in status, status
        assert status.split("the font name", 1)[1] == cli.split("--family", 1)[1], (status, cli)
    assert not (tmp_path / "never").exists()
    assert client.predict("Ab", api_name="/typeset") == before  # the refusals kept the font on show


def test_the_licence_switch_decides_whose_glyphs_are_borrowed(app, client, dejavu_sans):
    """By default only fonts the result may ship under the OFL lend glyphs (of the tiny
    map, the OFL-licensed slanted copies, not DejaVu's own Bitstream Vera fonts); switched
    to any licence, DejaVu Sans, the closest, lends its own, and PROVENANCE.txt, the info
    and the status say which fonts lent and the licence that results."""
    url, _, _ = app

    def made(policy):
        out = _named(client.predict(handle_file(dejavu_sans), ["A", "B", "a", "b"], False, 0, 4, "", True, "",
                                    policy, api_name="/fewshot_font"))
        assert out["status"].startswith("Generated"), out["status"]
        with _zip(url, out) as z:
            return out, json.loads(z.read("summary.json"))["provenance"], z.read("PROVENANCE.txt").decode()

    ofl, ofl_prov, ofl_text = made("ofl")
    anyone, any_prov, any_text = made("any")
    assert all(r["font"].startswith("Slant") and r["allowed"] for r in ofl_prov["borrowed"]), ofl_prov["borrowed"]
    assert "DejaVu Sans" not in {r["font"] for r in ofl_prov["borrowed"]}
    vera = [r for r in any_prov["borrowed"] if r["font"].startswith("DejaVu")]
    assert vera and vera[0]["class"] == "Bitstream-Vera", any_prov["borrowed"]
    by_glyph = lambda text: dict(re.findall(r"^  (\S+)  (.+)$", text.split("Glyph by glyph:")[1], re.M))  # noqa: E731
    assert by_glyph(any_text)[vera[0]["chars"][0]] == vera[0]["font"]
    assert not any(f.startswith("DejaVu") for f in by_glyph(ofl_text).values()), by_glyph(ofl_text)
    assert "only from fonts it may ship under the OFL" in ofl["status"] and "OFL" in ofl["info"]
    assert "from fonts of any licence" in anyone["status"]
    assert f"Licence: **{any_prov['license_name']}**" in anyone["info"]
    assert f"Licence: **{ofl_prov['license_name']}**" in ofl["status"]


def test_bound_to_this_machine_by_default(app):
    from app.__main__ import parser

    a = parser().parse_args([])
    assert a.host == "127.0.0.1" and a.share is False
    assert app[2].server_name == "127.0.0.1" and app[2].share_url is None


def test_idle_sessions_end_and_free_their_state_and_files(tiny_checkpoint, tiny_nearest, tmp_path):
    """A studio with a 4 s session TTL: three sessions that each made a font are, once idle,
    gone from Gradio's store, their fonts are garbage (the weak references die) and their
    download folders are deleted; the next request of one of them starts afresh."""
    import gc
    import time
    import weakref

    from app.__main__ import launch

    ckpt, smap = tiny_checkpoint
    demo, url = launch(ckpt, smap, port=_free_port(), block=False, nearest=tiny_nearest, session_ttl=4,
                       work_dir=str(tmp_path / "work"))
    try:
        holder, downloads = demo.state_holder, demo.dvf["downloads"]
        clients, alive, folders = [Client(url, verbose=False) for _ in range(3)], [], []
        for i, c in enumerate(clients):
            out = _named(c.predict(30 + i, 1.0, False, 2, "Ab", api_name="/random_font"))
            assert out["status"].startswith("Generated"), out["status"]
            # just made: the session's state holds its font, and its folder its files
            state = next(v for v in holder.session_data[c.session_hash].state_data.values() if isinstance(v, dict))
            alive.append(weakref.ref(state["current"]["result"].images256))  # the bulk of a session's memory
            folders.append(downloads.folder(state["id"]))
            assert os.listdir(folders[-1])
            del state
        assert len(set(folders)) == 3
        end = time.time() + 60
        while time.time() < end and (holder.session_data or downloads.sessions()):
            time.sleep(0.5)
        gc.collect()
        assert len(holder.session_data) == 0 and downloads.sessions() == []
        assert not any(os.path.exists(f) for f in folders)
        assert [r() for r in alive] == [None, None, None]
        assert demo.dvf["expiry"].ended_count == 3
        assert "Generate a font" in clients[0].predict("Ab", api_name="/typeset")
    finally:
        demo.close()


def test_session_ttl_is_an_option(tiny_checkpoint):
    from app.__main__ import main, parser

    assert parser().parse_args([]).session_ttl == 3600
    assert parser().parse_args(["--session-ttl", "90"]).session_ttl == 90
    assert main(["--checkpoint", tiny_checkpoint[0], "--session-ttl", "0"]) == 2


def test_old_files_of_a_live_session_stay(tmp_path):
    """A session still in use keeps its downloads however long ago it made its font (a visitor
    typing in the tester for an hour); an abandoned folder of the same age goes."""
    import time

    from app.downloads import Downloads

    d = Downloads(str(tmp_path), max_age_s=5)
    live, gone = "a" * 32, "b" * 32
    for sid in (live, gone):
        os.makedirs(os.path.join(d.folder(sid), "0001-font"))
        old = time.time() - 60
        os.utime(d.folder(sid), (old, old))
    d.prune(live=[live])
    assert d.sessions() == [live]
    d.prune()
    assert d.sessions() == []
