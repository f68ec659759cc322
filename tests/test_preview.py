"""model.report.preview: the pictures and bundles made from a generated alphabet, checked by their
pixels and files (real DejaVu outlines, cairosvg, the tiny trained model)."""
from __future__ import annotations

import base64
import io
import json
import re
import zipfile

import numpy as np
import pytest
from fontTools.ttLib import TTFont
from PIL import Image

from model.report import preview as P
from model.outline.fonts import open_font
from model.outline.charset import FULL, svg_filename
from model.outline.glyph import CHARS, LINE, path_data, render
from model.synthesis.latent import interpolate, random_latent


def _typeset_png(outlines: dict, advances: dict, text: str, em: float = 48.0) -> bytes:
    """A text set in the glyphs, as a PNG (the tester's SVG through cairosvg)."""
    return P.svg_png(P.typeset(outlines, advances, text, em).svg)


def _rgb(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


def _hex(c: str):
    return np.array([int(c[i:i + 2], 16) for i in (1, 3, 5)])


@pytest.fixture(scope="module")
def serif(dejavu_serif):
    f = open_font(dejavu_serif)[0]
    return {c: f.outline(c) for c in CHARS}, {c: f.advance(c) for c in CHARS}


def test_each_command_gets_the_next_colour_of_the_palette():
    # a square drawn as move + 4 lines: the edges must carry palette colours 1, 2, 3, 4
    sq = [((0.2, 0.2), [(LINE, None, None, (0.8, 0.2)), (LINE, None, None, (0.8, 0.8)),
                        (LINE, None, None, (0.2, 0.8)), (LINE, None, None, (0.2, 0.2))])]
    img = _rgb(P.svg_png(P.command_svg(sq, 200, guides=False)))
    mids = [(100, 40), (160, 100), (100, 160), (40, 100)]  # (x, y) of each edge's middle, in pixels
    for k, (x, y) in enumerate(mids, start=1):
        assert np.abs(img[y, x] - _hex(P.PALETTE[k])).max() < 40, (k, img[y, x])
    # the start is marked in the move's own colour, and the inside shows the glyph's body
    assert np.abs(img[100, 100] - _hex(P.BODY)).max() < 8
    ring = img[34:47, 34:47].reshape(-1, 3)
    assert (np.abs(ring - _hex(P.PALETTE[0])).max(1) < 40).any()


def test_palette_is_periodic_over_long_glyphs(serif):
    outlines, _ = serif
    g = outlines["g"]
    n = sum(1 + len(s) for _, s in g)
    assert n > len(P.PALETTE)  # more commands than colours, so the palette must wrap
    svg = P.command_svg(g, guides=False)
    used = set(re.findall(r'stroke="(#[0-9a-f]{6})" stroke-width', svg))
    assert used == set(P.PALETTE)


def test_glyph_svg_draws_the_outline_as_the_project_renders_it(serif):
    outlines, _ = serif
    o = outlines["R"]
    ink = 1 - _rgb(P.svg_png(P.glyph_svg(o, 64, fill="black", guides=False))).mean(2) / 255.0
    ref = render([path_data(o)], 64)[0]
    assert np.abs(ink - ref).mean() < 0.002
    assert ref.sum() > 50  # not an empty comparison


def test_preview_sheet_embeds_the_images_it_is_given(serif):
    outlines, _ = serif
    chars = "Hamburg"
    images = render([path_data(outlines[c]) for c in chars], 64)
    svg = P.preview_sheet(images, outlines, chars)
    cells = re.findall(r'data-char="(.)".*?href="data:image/png;base64,([^"]+)"', svg)
    assert [c for c, _ in cells] == list(chars)
    for (c, b64), img in zip(cells, images):
        back = 1 - np.asarray(Image.open(io.BytesIO(base64.b64decode(b64))).convert("L")) / 255.0
        assert np.abs(back - img).max() <= 1 / 255 + 1e-6, c


def test_typeset_moves_the_pen_by_the_advances(serif):
    outlines, advances = serif
    em = 50
    one = _rgb(_typeset_png(outlines, advances, "l", em))
    two = _rgb(_typeset_png(outlines, advances, "ll", em))
    spaced = _rgb(_typeset_png(outlines, advances, " l", em))

    def ink_cols(img):
        return np.nonzero((img.mean(2) < 128).any(0))[0]

    first = ink_cols(one)[0]
    # the second l starts one advance of l later; a leading space moves by the word space
    assert abs(ink_cols(two)[ink_cols(two) > ink_cols(one)[-1] + 1][0] - (first + advances["l"] * em)) <= 1.5
    assert abs(ink_cols(spaced)[0] - (first + P.space_width(advances) * em)) <= 1.5
    ts = P.typeset(outlines, advances, "Ab 42\nz")
    assert ts.missing == ["4", "2"]
    assert ts.svg.count("<path") == 3
    assert ts.height_em > P.typeset(outlines, advances, "Ab").height_em  # two lines are taller


def test_typeset_wraps_between_words(serif):
    outlines, advances = serif
    one_line = P.typeset(outlines, advances, "abc abc abc abc")
    wrapped = P.typeset(outlines, advances, "abc abc abc abc", max_width_em=4.5)
    assert wrapped.width_em < one_line.width_em
    assert wrapped.height_em > 1.5 * one_line.height_em


def test_thumb_png_puts_the_glyphs_side_by_side():
    thumbs = np.zeros((3, 32, 32), np.uint8)
    thumbs[1, 8:24, 8:24] = 255  # ink only in the middle glyph
    img = _rgb(P.thumb_png(thumbs, scale=2))
    assert img.shape == (64, 192, 3)
    assert img[32, 96].max() < 30 and img[32, 32].min() > 225 and img[32, 160].min() > 225


def test_interpolate_and_random_latent_follow_the_cli():
    za, zb = np.zeros(8, np.float32), np.ones(8, np.float32)
    assert np.array_equal(interpolate(za, zb, 0.0), za)
    assert np.array_equal(interpolate(za, zb, 1.0), zb)
    assert np.allclose(interpolate(za, zb, 0.25), 0.25)
    want = np.random.default_rng(5).standard_normal(8).astype(np.float32) * 0.7
    assert np.array_equal(random_latent(8, 5, 0.7), want)


@pytest.fixture(scope="module")
def studio(tiny_checkpoint):
    import torch

    from model.synthesis.studio import Studio

    # one thread, as the app runs it: on 2 busy cores two threads only wait for each other
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    ckpt, smap = tiny_checkpoint
    yield Studio(ckpt, smap)
    torch.set_num_threads(threads)


@pytest.fixture(scope="module")
def result(studio, dejavu_sans):
    refs = studio.references_from_font(dejavu_sans, "ABab")
    return studio.generate(studio.encode(refs), refs, samples=4, refine=False, seed=0)


@pytest.mark.slow
def test_contact_sheet_frames_the_references(result):
    from PIL import Image as I

    cell, cols = 60, 6
    svg = P.contact_sheet_svg(result, "Test", columns=cols, cell=cell)
    assert result.chars == FULL and len(result.images64) == 75  # the tiny checkpoint draws all 75
    assert svg.count('href="data:image/png') == 75
    img = np.asarray(I.open(io.BytesIO(P.svg_png(svg))).convert("RGB")).astype(int)
    orange = (np.abs(img - _hex(P.REFERENCE)).max(2) < 30)
    # every glyph's block, located from the layout: references framed, others not
    pad, gap, label, head = 10, 4, 16, 40
    cw = 3 * cell + 2 * gap
    for i, c in enumerate(result.chars):
        r, k = divmod(i, cols)
        x, y = pad + k * (cw + 3 * gap), head + pad + r * (cell + label + 3 * gap)
        block = orange[y + label - 1:y + label + cell + 2, x - 1:x + cw + 2]
        assert (block.sum() > 4 * cell) == (c in result.references), c


@pytest.mark.slow
def test_bundle_holds_the_contract_svgs_the_font_and_the_sheet(studio, result, tmp_path):
    path = tmp_path / "font.zip"
    summary = P.bundle(studio, result, str(path), "Bundle Test")
    with zipfile.ZipFile(path) as z:
        names = set(z.namelist())
        assert len([n for n in names if n.startswith("svg/")]) == len(result.chars) == 75
        assert {"svg/zero.svg", "raw/quotedbl.svg", "svg/ampersand.svg"} <= names
        for c in result.chars:
            assert f"svg/{svg_filename(c)}" in names and f"raw/{svg_filename(c)}" in names
            assert z.read(f"svg/{svg_filename(c)}").startswith(b"<svg")
        assert {"font.otf", "summary.json", "contact_sheet.png"} <= names
        (tmp_path / "font.otf").write_bytes(z.read("font.otf"))
        sheet = Image.open(io.BytesIO(z.read("contact_sheet.png")))
        assert sheet.width > 1000 and sheet.height > 500
        assert json.loads(z.read("summary.json"))["references"] == ["A", "B", "a", "b"]
    font = TTFont(str(tmp_path / "font.otf"))
    assert {ord(c) for c in result.chars if result.final.get(c)} <= set(font.getBestCmap())
    assert {ord(c) for c in CHARS} <= set(font.getBestCmap())
    assert font["name"].getDebugName(1) == "Bundle Test"
    assert summary["family"] == "Bundle Test"


@pytest.mark.slow
def test_a_bundle_that_fails_leaves_the_zip_before_it_whole(studio, result, tmp_path):
    """The zip is written under a temporary name and renamed: a failed bundle (here notes the
    summary cannot hold) leaves the earlier zip as it was and no partial file."""
    path = tmp_path / "font.zip"
    P.bundle(studio, result, str(path), "Bundle Test")
    before = path.read_bytes()
    with pytest.raises(Exception):
        P.bundle(studio, result, str(path), "Bundle Test", {"not json": object()})
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["font.zip"]


@pytest.mark.slow
def test_interpolation_steps_run_from_a_to_b(studio):
    sm = studio.style_map
    za, zb = sm.latents[0], sm.latents[-1]
    steps = P.interpolation_steps(studio, za, zb, steps=5, chars="Ab")
    assert [round(t, 2) for t, *_ in steps] == [0.0, 0.25, 0.5, 0.75, 1.0]
    ia, _ = studio.preview(za, "Ab")
    ib, _ = studio.preview(zb, "Ab")
    assert np.allclose(steps[0][1], ia, atol=1e-5) and np.allclose(steps[-1][1], ib, atol=1e-5)
    for t, images, outlines, advances in steps:  # each step is the code on the straight line
        want, _ = studio.preview(interpolate(za, zb, t), "Ab")
        assert np.allclose(images, want, atol=1e-5), t
        assert set(outlines) == {"A", "b"} and set(advances) >= {"A", "b"}
    svg = P.strip_svg(steps, "Ab")
    assert svg.count("λ=") == 5 and "λ=0.00 A" in svg and "λ=1.00 B" in svg
    P.svg_png(svg)  # a well-formed drawing


@pytest.mark.slow
def test_bench_interpolate_reports_milliseconds(tiny_checkpoint):
    from model.report.bench import bench_interpolate

    ckpt, smap = tiny_checkpoint
    out = bench_interpolate(ckpt, smap, updates=3, chars="Ab")
    assert out["chars"] == 2 and out["updates"] == 3
    assert 0 < out["ms_per_update"]["median"] <= out["ms_per_update"]["max"]


def test_typeset_sets_the_digits_and_marks_a_font_has(dejavu_serif):
    f = open_font(dejavu_serif)[0]
    outlines, advances = {c: f.outline(c) for c in FULL}, {c: f.advance(c) for c in FULL}
    ts = P.typeset(outlines, advances, 'A0 "9&?"')
    assert ts.missing == [] and ts.svg.count("<path") == 7
    sheet = P.preview_sheet(np.zeros((3, 64, 64), np.float32), {c: outlines[c] for c in "0.&"})
    assert re.findall(r'data-char="([^"]*)"', sheet) == ["0", ".", "&amp;"]
