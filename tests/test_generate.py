"""Generation end to end on a tiny checkpoint: the CLI, its output contract, refinement."""
import json
import os
import re
import subprocess
import sys

import numpy as np
import pytest
import torch
from fontTools.ttLib import TTFont

from model.nets.deepvecfont import DeepVecFont, SuperResolution, load_checkpoint, make_config, save_checkpoint
from model.outline.charset import FULL, LETTERS, glyph_name, svg_filename
from model.outline.composites import buildable
from model.outline.fonts import open_font
from model.outline.glyph import CURVE, LINE, path_data, render

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "model.generate", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=600)


def check_contract(out, refs, chars=FULL):
    """The output contract of a checkpoint drawing ``chars`` (the tiny one draws all 75)."""
    s = json.loads((out / "summary.json").read_text())
    assert list(s["glyphs"]) == list(chars) and list(s["raw"]) == list(chars)
    assert sorted(os.listdir(out / "svg")) == sorted(svg_filename(c) for c in chars)
    assert sorted(os.listdir(out / "raw")) == sorted(svg_filename(c) for c in chars)
    for c in chars:
        assert s["glyphs"][c] == f"svg/{svg_filename(c)}" and s["raw"][c] == f"raw/{svg_filename(c)}"
        for rel in (s["glyphs"][c], s["raw"][c]):
            text = (out / rel).read_text()
            assert 'viewBox="0 0 1 1"' in text and "<path" in text
    assert s["references"] == refs
    assert {"encode", "decode", "refine", "total"} <= set(s["seconds"])
    assert s["checkpoint"]
    font = TTFont(str(out / "font.otf"))
    cmap = font.getBestCmap()
    drawn = {ord(c): glyph_name(c) for c in chars}
    assert {cp: cmap[cp] for cp in drawn} == drawn
    # beyond the drawn glyphs, only what they compose (accented letters, combining marks, ı ȷ)
    assert {chr(cp) for cp in cmap if cp not in drawn} <= set(buildable(chars)) - set(chars)
    assert {c for c in s["composites"]} <= {chr(cp) for cp in cmap} and s["coverage"]["of"] == 319
    face = open_font(str(out / "font.otf"))[0]
    # the font draws what svg/ holds (the tiny model may put a glyph off the canvas: both agree)
    font_img = render([face.direct_svg_path(c) for c in chars], 64)
    svg_img = render([re.search(r' d="([^"]*)"', (out / s["glyphs"][c]).read_text()).group(1) for c in chars], 64)
    assert (svg_img.sum((1, 2)) > 0).mean() > 0.9  # the glyphs have ink
    diff = np.abs(font_img - svg_img).mean((1, 2))
    assert (diff < 0.01).all(), [c for c, v in zip(chars, diff) if v >= 0.01]
    return s


@pytest.mark.slow
def test_few_shot_from_font_writes_the_contract(tiny_checkpoint, dejavu_serif, tmp_path):
    ckpt, smap = tiny_checkpoint
    out = tmp_path / "fs"
    r = run_cli("few-shot", "--font", dejavu_serif, "--chars", "ABab", "--out", str(out),
                "--checkpoint", ckpt, "--style-map", smap, "--samples", "4", "--name", "Tiny Test")
    assert r.returncode == 0, r.stderr
    s = check_contract(out, ["A", "B", "a", "b"])
    assert TTFont(str(out / "font.otf"))["name"].getDebugName(1) == "Tiny Test"
    assert s["nearest_fonts"] and s["scores"]


@pytest.mark.slow
def test_few_shot_from_svg_no_refine(tiny_checkpoint, dejavu_sans, tmp_path):
    from model.outline.glyph import svg_document

    ckpt, smap = tiny_checkpoint
    face = open_font(dejavu_sans)[0]
    files = []
    for c in "Hao":
        p = tmp_path / svg_filename(c)
        p.write_text(svg_document(path_data(face.outline(c))))
        files.append(str(p))
    out = tmp_path / "svgout"
    r = run_cli("few-shot", "--svg", *files, "--out", str(out), "--checkpoint", ckpt, "--style-map", smap,
                "--samples", "3", "--no-refine")
    assert r.returncode == 0, r.stderr
    s = check_contract(out, ["H", "a", "o"])
    for c in FULL:  # without refinement the final glyphs are the raw ones
        assert (out / s["glyphs"][c]).read_text() == (out / s["raw"][c]).read_text()


@pytest.mark.slow
def test_interpolate_and_random(tiny_checkpoint, dejavu_sans, dejavu_serif, tmp_path):
    ckpt, smap = tiny_checkpoint
    out = tmp_path / "interp"
    r = run_cli("interpolate", "--a", dejavu_sans, "--b", "DejaVu Serif", "--t", "0.5", "--out", str(out),
                "--checkpoint", ckpt, "--style-map", smap, "--samples", "2", "--no-refine")
    assert r.returncode == 0, r.stderr
    s = check_contract(out, [])
    assert s["interpolation"]["t"] == 0.5
    outs = []
    for k in (1, 2):
        o = tmp_path / f"rnd{k}"
        r = run_cli("random", "--seed", "7", "--out", str(o), "--checkpoint", ckpt, "--style-map", smap,
                    "--samples", "2", "--no-refine")
        assert r.returncode == 0, r.stderr
        outs.append(json.loads((o / "summary.json").read_text())["latent"])
    assert outs[0] == outs[1]  # a seed is a font


@pytest.mark.slow
@pytest.mark.parametrize("args,needle", [
    (["few-shot", "--font", "__TEXT__"], "not a font file"),
    (["few-shot", "--font", "__CFF_MISSING__", "--chars", "AZ"], "no glyph for Z"),
    (["few-shot", "--svg", "__BAD_SVG__"], "svg"),
    (["interpolate", "--a", "No Such Font", "--b", "DejaVu Serif"], "no font named"),
])
def test_cli_errors_are_one_line_exit_2(args, needle, tiny_checkpoint, tmp_path, dejavu_sans, capsys):
    # in this process: the command line's own main, as `python -m model.generate` runs it
    # (the tests above run the real module)
    from model.cli.generate import main
    from tests.conftest import build_cff_font

    ckpt, smap = tiny_checkpoint
    text = tmp_path / "font.ttf"
    text.write_text("just text")
    bad = tmp_path / "A_.svg"
    bad.write_text("<html><body>not an svg</body></html>")
    missing = build_cff_font(str(tmp_path / "m.otf"), dejavu_sans, chars="ABab")
    args = [a.replace("__TEXT__", str(text)).replace("__CFF_MISSING__", missing).replace("__BAD_SVG__", str(bad))
            for a in args]
    threads = torch.get_num_threads()  # main sets the thread count of the process it runs in
    try:
        code = main([*args, "--out", str(tmp_path / "o"), "--checkpoint", ckpt, "--style-map", smap])
    finally:
        torch.set_num_threads(threads)
    err = capsys.readouterr().err
    assert code == 2
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert needle.lower() in err.lower()
    assert not (tmp_path / "o").exists()  # nothing written


@pytest.mark.slow
def test_refinement_lowers_l1_and_keeps_command_types(dejavu_serif):
    from model.synthesis.refine import refine_batch

    face = open_font(dejavu_serif)[0]
    rng = np.random.default_rng(0)
    glyphs = [face.outline(c) for c in "gR"]
    targets = torch.from_numpy(render([path_data(g) for g in glyphs], 256))
    perturbed = []
    for g in glyphs:
        contours = []
        for start, segs in g:
            jit = lambda p: (p[0] + rng.normal(0, 0.012), p[1] + rng.normal(0, 0.012))
            new = [(k, jit(c1) if k == CURVE else None, jit(c2) if k == CURVE else None,
                    start if i == len(segs) - 1 else jit(p)) for i, (k, c1, c2, p) in enumerate(segs)]
            contours.append((start, new))
        perturbed.append(contours)
    refined, after, before = refine_batch(perturbed, targets, (30, 20, 10), (64, 128, 256))
    assert (after < 0.6 * before).all(), (before, after)
    for p, r in zip(perturbed, refined):
        assert [[k for k, *_ in s] for _, s in p] == [[k for k, *_ in s] for _, s in r]


# ------------------------------------------------------------------ character sets


@pytest.fixture(scope="module")
def letters_checkpoint(tmp_path_factory):
    """A checkpoint made before the wider set: the tiny networks for the 52 letters, with
    random weights (nothing trained: only which characters it draws matters here)."""
    torch.manual_seed(0)
    cfg = make_config("tiny", chars=LETTERS)
    path = str(tmp_path_factory.mktemp("letters") / "letters.pt")
    save_checkpoint(path, {"main": DeepVecFont(cfg).eval(), "sr": SuperResolution(cfg).eval()}, cfg)
    return path


@pytest.mark.slow
def test_full_set_checkpoint_writes_all_75_glyphs(tiny_checkpoint, dejavu_dataset, dejavu_serif, tmp_path):
    """The tiny checkpoint draws the 75 characters: every one is written, named as the UFO
    does, keyed by itself in the summary and mapped from its code point in the font; the
    nearest-font source of a letters-only asset offers letters only, and says so."""
    from model.data.nearest import NearestOutlines, pack

    ckpt, smap = tiny_checkpoint
    assert load_checkpoint(ckpt)[0].chars == FULL
    letters_asset = str(tmp_path / "letters_nearest.npz")
    pack(dejavu_dataset, letters_asset, progress=False, chars=LETTERS)
    assert NearestOutlines.load(letters_asset).chars == LETTERS
    out = tmp_path / "full"
    r = run_cli("few-shot", "--font", dejavu_serif, "--out", str(out), "--checkpoint", ckpt, "--style-map", smap,
                "--nearest", letters_asset, "--samples", "2", "--no-refine")
    assert r.returncode == 0, r.stderr
    assert "wrote" in r.stdout and "75 glyphs" in r.stdout
    s = check_contract(out, ["A", "B", "a", "b"], FULL)
    assert s["glyphs"]["0"] == "svg/zero.svg" and s["glyphs"]['"'] == "svg/quotedbl.svg"
    assert s["glyphs"]["."] == "svg/period.svg" and s["raw"]["&"] == "raw/ampersand.svg"
    zero = (out / "svg" / "zero.svg").read_text()
    d = zero.split(' d="', 1)[1].split('"', 1)[0]
    assert d.startswith("M") and render([d], 64).sum() > 10  # a real outline, with ink
    assert s["commands"]["0"] > 0 and "0" in s["advances_em"] and '"' in s["pool"]
    cmap = TTFont(str(out / "font.otf")).getBestCmap()
    assert [cmap[cp] for cp in range(0x30, 0x3A)] == [glyph_name(c) for c in "0123456789"]
    assert {cmap[ord(c)] for c in ".,:;!?'\"-()&/"} == {"period", "comma", "colon", "semicolon", "exclam",
                                                          "question", "quotesingle", "quotedbl", "hyphen",
                                                          "parenleft", "parenright", "ampersand", "slash"}
    ink = render([open_font(str(out / "font.otf"))[0].direct_svg_path("0")], 128).sum()
    assert ink > 10, "the font's 0 draws nothing"
    # the letters-only asset: nearest candidates for letters, none for the digits and marks
    assert s["sources"] == ["model", "nearest", "trace"]
    assert any(x["source"] == "nearest" for x in s["pool"]["A"])
    assert all(x["source"] != "nearest" for c in FULL[len(LETTERS):] for x in s["pool"][c])
    assert any("have no 0 1 2" in n for n in s["notes"]), s["notes"]
    assert 5 <= s["scores"]["."]["budget"] < s["scores"]["&"]["budget"]


@pytest.mark.slow
def test_full_set_checkpoint_takes_digits_and_marks_as_references(tiny_checkpoint, dejavu_serif, tmp_path):
    from model.outline.glyph import svg_document
    from model.synthesis.studio import Studio

    ckpt, smap = tiny_checkpoint
    studio = Studio(ckpt, smap)
    refs = studio.references_from_font(dejavu_serif, "A0&")
    assert refs.chars == ["A", "0", "&"]
    mu, logvar = studio.posterior(refs)
    assert mu.shape == (studio.cfg.latent,) and np.isfinite(mu).all() and np.isfinite(logvar).all()
    face = open_font(dejavu_serif)[0]
    p = tmp_path / "zero.svg"  # the UFO name of 0 says which character the file is
    p.write_text(svg_document(path_data(face.outline("0"))))
    q = tmp_path / "a.svg"
    q.write_text(svg_document(path_data(face.outline("a"))))
    svg_refs = studio.references_from_svg([str(p), str(q)])
    assert svg_refs.chars == ["a", "0"]
    assert not np.allclose(studio.encode(svg_refs), studio.encode(studio.references_from_svg([str(q)])))


@pytest.mark.slow
def test_letters_only_checkpoint_writes_52_glyphs(letters_checkpoint, tiny_checkpoint, tiny_nearest, dejavu_serif,
                                                  tmp_path):
    """An old checkpoint draws the letters only, as before the wider set, even with an
    outline asset that holds all 75 characters."""
    _, smap = tiny_checkpoint
    out = tmp_path / "letters"
    r = run_cli("few-shot", "--font", dejavu_serif, "--out", str(out), "--checkpoint", letters_checkpoint,
                "--style-map", smap, "--nearest", tiny_nearest, "--samples", "2", "--no-refine")
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert list(s["glyphs"]) == list(LETTERS) and list(s["raw"]) == list(LETTERS)
    assert list(s["commands"]) == list(LETTERS) and list(s["pool"]) == list(LETTERS)
    assert set(s["advances_em"]) == set(LETTERS)
    assert sorted(os.listdir(out / "svg")) == sorted(svg_filename(c) for c in LETTERS)
    assert len(os.listdir(out / "raw")) == 52
    cmap = TTFont(str(out / "font.otf")).getBestCmap()
    assert set(cmap) <= {ord(c) for c in buildable(LETTERS)}  # the letters, the spaces, ı ȷ
    assert not any("have no" in n for n in s["notes"])


@pytest.mark.parametrize("chars", ["A0", "B&"])
def test_letters_only_checkpoint_refuses_a_digit_reference(chars, letters_checkpoint, dejavu_serif, tmp_path,
                                                           capsys):
    from model.cli.generate import main

    threads = torch.get_num_threads()
    try:
        code = main(["few-shot", "--font", dejavu_serif, "--chars", chars, "--out", str(tmp_path / "o"),
                     "--checkpoint", letters_checkpoint, "--style-map", ""])
    finally:
        torch.set_num_threads(threads)
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert "letters only" in err and f"not {chars[1]}" in err
    assert not (tmp_path / "o").exists()


@pytest.mark.slow
def test_references_come_back_as_given(tiny_checkpoint, dejavu_serif, tmp_path):
    """The glyphs the user gave are in svg/ and font.otf as given (pixels compared with the
    font's own rendering), with their own advances; --regenerate-references draws them anew."""
    import cairosvg
    import io

    import numpy as np
    from PIL import Image

    from model.outline.glyph import render

    ckpt, smap = tiny_checkpoint
    face = open_font(dejavu_serif)[0]
    out = tmp_path / "kept"
    r = run_cli("few-shot", "--font", dejavu_serif, "--chars", "ABab", "--out", str(out), "--checkpoint", ckpt,
                "--style-map", smap, "--samples", "2")
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    truth = render([face.direct_svg_path(c) for c in "ABab"], 256)
    for c, want in zip("ABab", truth):
        png = cairosvg.svg2png(bytestring=(out / s["glyphs"][c]).read_bytes(), output_width=256, output_height=256,
                               background_color="white")
        got = 1 - np.asarray(Image.open(io.BytesIO(png)).convert("L"), np.float32) / 255
        assert np.abs(got - want).mean() <= 0.003, c
        assert s["scores"][c]["source"] == "reference"
        assert abs(s["advances_em"][c] - face.advance(c)) < 1e-3
    font = TTFont(str(out / "font.otf"))
    assert abs(font["hmtx"][font.getBestCmap()[ord("A")]][0] / font["head"].unitsPerEm - face.advance("A")) < 2e-3
    again = tmp_path / "regen"
    r = run_cli("few-shot", "--font", dejavu_serif, "--chars", "ABab", "--out", str(again), "--checkpoint", ckpt,
                "--style-map", smap, "--samples", "2", "--no-refine", "--regenerate-references")
    assert r.returncode == 0, r.stderr
    s2 = json.loads((again / "summary.json").read_text())
    assert all(s2["scores"][c]["source"] != "reference" for c in "ABab")
