"""The glyph representation: reading, canonical form, tensor, SVG and images."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from model.outline.charset import FULL
from model.outline.fonts import open_font
from model.outline.glyph import (render_outlines, CHARS, CURVE, END, LINE, MOVE, GlyphError, GlyphTensor, OutlinePen,
                         canonicalize, command_count, decode, draw, encode, path_data, render,
                         signed_area, svg_filename, tensor_from_svg_path)
from tests.conftest import type1_font

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def roundtrip_errors(path, size=256):
    """Per-glyph mean |diff| at ``size`` between the font's own outline rendered directly
    and the glyph after outline → canonical → tensor → SVG."""
    face = open_font(path)[0]
    direct = render([face.direct_svg_path(c) for c in CHARS], size)
    via_tensor = render([path_data(encode(face.outline(c), 200)) for c in CHARS], size)
    assert direct.mean() > 0.03, "nothing rendered"
    return np.abs(direct - via_tensor).mean(axis=(1, 2))


@pytest.mark.parametrize("which", ["dejavu_sans", "dejavu_serif", "cff_font"])
def test_roundtrip_matches_direct_rendering(which, request):
    err = roundtrip_errors(request.getfixturevalue(which))
    assert err.max() <= 0.004, f"worst glyph {CHARS[err.argmax()]}: {err.max():.5f}"


def test_roundtrip_type1():
    path = type1_font()
    if path is None:
        pytest.skip("no Type 1 font installed (CI installs fonts-urw-base35)")
    err = roundtrip_errors(path)
    assert err.max() <= 0.004


@pytest.mark.slow
def test_export_svg_cli_matches_font(dejavu_serif, tmp_path):
    out = tmp_path / "exp"
    r = subprocess.run([sys.executable, "-m", "model.data", "export-svg", dejavu_serif, "--out", str(out)],
                       cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary["glyphs"]) == set(FULL)  # DejaVu has the digits and punctuation too
    assert summary["glyphs"]["A"] == "svg/A_.svg" and summary["glyphs"]["a"] == "svg/a.svg"
    assert summary["glyphs"]["0"] == "svg/zero.svg" and summary["glyphs"]['"'] == "svg/quotedbl.svg"
    import cairosvg
    import io
    from PIL import Image

    face = open_font(dejavu_serif)[0]
    direct = render([face.direct_svg_path(c) for c in FULL], 256)
    for i, c in enumerate(FULL):
        svg = (out / summary["glyphs"][c]).read_bytes()
        assert b'viewBox="0 0 1 1"' in svg
        png = cairosvg.svg2png(bytestring=svg, output_width=256, output_height=256, background_color="white")
        img = 1 - np.asarray(Image.open(io.BytesIO(png)).convert("L"), np.float32) / 255
        assert np.abs(img - direct[i]).mean() <= 0.004, c


def test_export_svg_cli_bad_font(tmp_path):
    bad = tmp_path / "x.ttf"
    bad.write_text("hello")
    r = subprocess.run([sys.executable, "-m", "model.data", "export-svg", str(bad), "--out", str(tmp_path / "o")],
                       cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 2
    assert "not a font file" in r.stderr and "Traceback" not in r.stderr


def test_descenders_are_not_clipped(dejavu_sans):
    face = open_font(dejavu_sans)[0]
    for c in "gjpqy":
        img = render([path_data(face.outline(c))], 256)[0]
        assert img[-3:].sum() == 0, f"{c} touches the bottom edge"
        assert img[200:].sum() > 10, f"{c} has no descender on the canvas"


def raw_outline(face, char):
    """The outline as the font draws it, before canonicalisation."""
    from model.outline.glyph import outline_from_drawable

    name = face._names[char]
    return outline_from_drawable(face._glyph_set[name].draw, face._glyph_set, face.units_per_em,
                                 face._advances[name])


@pytest.mark.parametrize("which", ["dejavu_serif", "cff_font"])
def test_canonical_form_is_idempotent_and_keeps_fill(which, request):
    face = open_font(request.getfixturevalue(which))[0]
    for c in "AaBgO8Q" if False else "ABOQRabegos":
        raw = raw_outline(face, c)
        canon = canonicalize(raw)
        assert canonicalize(canon) == canon
        again = canonicalize(decode(encode(canon)))
        assert np.allclose(encode(again).pos, encode(canon).pos, atol=1e-6)
        a, b = render([path_data(raw), path_data(canon)], 256)
        assert np.abs(a - b).max() < 1e-6, f"fill changed for {c}"
        # one orientation: the largest contour is clockwise on screen
        largest = max(canon, key=lambda k: abs(signed_area(k)))
        assert signed_area(largest) > 0
        # start at the top-left-most point, contours ordered by start
        for start, segs in canon:
            pts = [start] + [s[3] for s in segs]
            assert min(pts, key=lambda p: (round(p[1], 6), round(p[0], 6))) == start
        starts = [(round(s[1], 6), round(s[0], 6)) for s, _ in canon]
        assert starts == sorted(starts)


def test_truetype_and_cff_orientations_agree(dejavu_sans, cff_font):
    """TrueType runs outer contours clockwise, CFF counter-clockwise: canonical forms agree."""
    a = open_font(dejavu_sans)[0].outline("o")
    b = open_font(cff_font)[0].outline("o")
    assert [len(s) for _, s in a] == [len(s) for _, s in b]
    assert [np.sign(signed_area(k)) for k in a] == [np.sign(signed_area(k)) for k in b]


def test_relative_and_absolute_agree(dejavu_serif):
    face = open_font(dejavu_serif)[0]
    for c in CHARS:
        t = encode(face.outline(c))
        from fontTools.pens.recordingPen import RecordingPen

        exact, summed = RecordingPen(), RecordingPen()
        draw(t, exact)
        draw(GlyphTensor(t.types, t.args, None), summed)
        assert [op for op, _ in exact.value] == [op for op, _ in summed.value]
        for (_, pa), (_, pb) in zip(exact.value, summed.value):
            assert np.allclose(np.array(pa, float).ravel(), np.array(pb, float).ravel(), atol=2e-5)


def test_tensor_layout(dejavu_sans):
    face = open_font(dejavu_sans)[0]
    t = encode(face.outline("o"), 50)
    assert t.types.shape == (51,) and t.args.shape == (51, 6) and t.pos.shape == (51, 2)
    assert list(t.types[:1]) == [MOVE] and t.length == command_count(face.outline("o"))
    assert (t.types[t.length:] == END).all() and not t.args[t.length:].any()
    lines = t.types == LINE
    assert not t.args[lines, :4].any(), "unused arguments of lines must be 0"
    assert (t.types == CURVE).sum() > 0
    with pytest.raises(GlyphError) as e:
        encode(face.outline("o"), 3)
    assert e.value.reason == "too-many-commands"


def test_quadratics_become_cubics_exactly():
    pen = OutlinePen()
    pen.moveTo((0.0, 0.0))
    pen.qCurveTo((0.5, 1.0), (1.0, 0.0))
    pen.closePath()
    (start, segs), = pen.outline()
    kind, c1, c2, p = segs[0]
    assert kind == CURVE
    assert np.allclose(c1, (1 / 3, 2 / 3)) and np.allclose(c2, (2 / 3, 2 / 3)) and p == (1.0, 0.0)


def test_svg_filenames_do_not_collide():
    names = [svg_filename(c) for c in CHARS]
    assert len({n.lower() for n in names}) == 52
    assert svg_filename("A") == "A_.svg" and svg_filename("a") == "a.svg"


def test_svg_uses_only_m_l_c_z(dejavu_serif):
    face = open_font(dejavu_serif)[0]
    d = path_data(encode(face.outline("E")))  # E has horizontal and vertical lines
    letters = {ch for ch in d if ch.isalpha()}
    assert letters <= set("MLCZ"), letters


def test_render_sheet_equals_single_renders(dejavu_sans):
    face = open_font(dejavu_sans)[0]
    paths = [path_data(face.outline(c)) for c in "AgW"]
    sheet = render(paths, 64)
    for i, p in enumerate(paths):
        assert np.abs(render([p], 64)[0] - sheet[i]).max() < 1e-6
    assert sheet.min() >= 0 and sheet.max() <= 1 and sheet.max() > 0.99



def test_more_glyphs_than_one_cairo_surface_holds_render_in_sheets(dejavu_sans):
    """A wide character set's pool at 256² (158 glyphs × 20 candidates) is more than one cairo
    surface holds (32,767 px a side: 2,032 glyphs of 256² in 16 columns): rendered sheet by
    sheet, every glyph is as it renders alone."""
    face = open_font(dejavu_sans)[0]
    outlines = [face.outline(c) for c in "AgW&"] * 520
    images = render_outlines(outlines, 256)
    assert images.shape == (2080, 256, 256)
    alone = render_outlines(outlines[:4], 256)
    for i in (0, 1, 2, 3, 2031, 2032, 2033, 2079):
        assert np.abs(images[i] - alone[i % 4]).max() < 1e-6, i


# ----------------------------------------------------------------------- bad input


def test_text_file_named_ttf(tmp_path):
    p = tmp_path / "font.ttf"
    p.write_text("not a font")
    with pytest.raises(GlyphError) as e:
        open_font(str(p))
    assert e.value.reason == "unreadable" and "not a font file" in str(e.value)
    # said in plain words, not as a Python bytes literal
    assert "it begins with the text “not a font”" in str(e.value) and "b'" not in str(e.value)
    p.write_bytes(bytes([0xC8, 0xC9, 0, 1, 2, 3, 4, 5, 6]))
    with pytest.raises(GlyphError, match="it begins with the bytes c8 c9 00 01 02 03 04 05"):
        open_font(str(p))


def test_truncated_font(tmp_path, dejavu_serif):
    p = tmp_path / "cut.ttf"
    data = open(dejavu_serif, "rb").read()
    p.write_bytes(data[: len(data) // 3])
    with pytest.raises(GlyphError) as e:
        face = open_font(str(p))[0]
        for c in CHARS:
            face.outline(c)
    assert e.value.reason == "corrupt"


def test_missing_letters(tmp_path, dejavu_sans):
    from tests.conftest import build_cff_font

    face = open_font(build_cff_font(str(tmp_path / "m.otf"), dejavu_sans, chars="ABCabc"))[0]
    assert "Z" in face.missing()
    with pytest.raises(GlyphError) as e:
        face.outline("Z")
    assert e.value.reason == "missing-letters"


def test_empty_glyph(tmp_path, dejavu_sans):
    from tests.conftest import build_cff_font

    face = open_font(build_cff_font(str(tmp_path / "e.otf"), dejavu_sans, empty="q"))[0]
    face.outline("p")
    with pytest.raises(GlyphError) as e:
        face.outline("q")
    assert e.value.reason == "empty-glyph"


# ---------------------------------------------------------------- property: SVG inverse

coord = st.integers(min_value=0, max_value=100000).map(lambda v: v / 100000)


@st.composite
def outlines(draw_):
    contours = []
    for _ in range(draw_(st.integers(1, 4))):
        start = (draw_(coord), draw_(coord))
        segs, cur = [], start
        n = draw_(st.integers(1, 8))
        for k in range(n):
            end = start if k == n - 1 else (draw_(coord), draw_(coord))
            if end == cur:
                end = (round((cur[0] + 0.25) % 1, 5), cur[1])
                if k == n - 1:
                    break
            if draw_(st.booleans()):
                c1 = (draw_(coord), draw_(coord))
                c2 = (draw_(coord), draw_(coord))
                segs.append((CURVE, c1, c2, end))
            else:
                segs.append((LINE, None, None, end))
            cur = end
        if segs and segs[-1][3] != start:
            segs.append((LINE, None, None, start))
        if segs and not (len(segs) == 1 and segs[0][0] == LINE):
            contours.append((start, segs))
    return contours or [((0.1, 0.1), [(LINE, None, None, (0.5, 0.1)), (LINE, None, None, (0.1, 0.1))])]


@settings(max_examples=200, deadline=None)
@given(outlines())
def test_tensor_svg_tensor_identity(outline):
    t = encode(outline, 50)
    back = tensor_from_svg_path(path_data(t), 50)
    assert (back.types == t.types).all()
    assert np.allclose(back.pos, t.pos, atol=2e-6)
    assert np.allclose(back.args, t.args, atol=4e-6)


def test_fast_type1_decryption_is_bit_identical():
    import random

    from fontTools.misc import eexec

    from model.outline import type1 as eexec_fast

    rng = random.Random(7)
    for n in (0, 1, 3, 100, 511, 512, 513, 5000, 70000):
        data = bytes(rng.randrange(256) for _ in range(n))
        for key in (55665, 4330):
            want = eexec_fast._original(data, key) if eexec_fast._original else eexec.decrypt(data, key)
            assert eexec_fast.decrypt(data, key) == want
            assert eexec_fast._dispatch(data, key) == want
