"""Generation end to end on a tiny checkpoint: the CLI, its output contract, refinement."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest
import torch
from fontTools.ttLib import TTFont

from model.outline.fonts import open_font
from model.outline.glyph import CHARS, CURVE, LINE, path_data, render, svg_filename

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "model.generate", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=600)


def check_contract(out, refs):
    s = json.loads((out / "summary.json").read_text())
    assert set(s["glyphs"]) == set(CHARS) and set(s["raw"]) == set(CHARS)
    for c in CHARS:
        assert s["glyphs"][c] == f"svg/{svg_filename(c)}" and s["raw"][c] == f"raw/{svg_filename(c)}"
        for rel in (s["glyphs"][c], s["raw"][c]):
            text = (out / rel).read_text()
            assert 'viewBox="0 0 1 1"' in text and "<path" in text
    assert s["references"] == refs
    assert {"encode", "decode", "refine", "total"} <= set(s["seconds"])
    assert s["checkpoint"]
    font = TTFont(str(out / "font.otf"))
    cmap = font.getBestCmap()
    assert all(ord(c) in cmap for c in CHARS)
    face = open_font(str(out / "font.otf"))[0]
    ink = render([face.direct_svg_path(c) for c in CHARS], 64).sum((1, 2))
    assert (ink > 0).all(), [c for c, v in zip(CHARS, ink) if v == 0]
    return s


def test_few_shot_from_font_writes_the_contract(tiny_checkpoint, dejavu_serif, tmp_path):
    ckpt, smap = tiny_checkpoint
    out = tmp_path / "fs"
    r = run_cli("few-shot", "--font", dejavu_serif, "--chars", "ABab", "--out", str(out),
                "--checkpoint", ckpt, "--style-map", smap, "--samples", "4", "--name", "Tiny Test")
    assert r.returncode == 0, r.stderr
    s = check_contract(out, ["A", "B", "a", "b"])
    assert TTFont(str(out / "font.otf"))["name"].getDebugName(1) == "Tiny Test"
    assert s["nearest_fonts"] and s["scores"]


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
    for c in CHARS:  # without refinement the final glyphs are the raw ones
        assert (out / s["glyphs"][c]).read_text() == (out / s["raw"][c]).read_text()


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
    refined, after, before = refine_batch(perturbed, targets)
    assert (after < 0.6 * before).all(), (before, after)
    for p, r in zip(perturbed, refined):
        assert [[k for k, *_ in s] for _, s in p] == [[k for k, *_ in s] for _, s in r]
