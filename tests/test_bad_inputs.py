"""Every case of the bad-input corpus (tests/bad_inputs.py) through the real command line:
a one-line error naming the problem and exit code 2, or a correct result — never a
traceback, never a hang, and nothing half-written."""
import json
import math
import os
import subprocess
import sys

import pytest

from bad_inputs import cli_cases

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FLAGS = ("--checkpoint", "--style-map", "--nearest")


@pytest.fixture(scope="module")
def corpus(tmp_path_factory, dejavu_serif):
    root = str(tmp_path_factory.mktemp("bad"))
    return root, {c.name: c for c in cli_cases(root, {"serif": dejavu_serif})}


def _run(argv, tiny_checkpoint, tiny_nearest):
    ckpt, smap = tiny_checkpoint
    defaults = {"--checkpoint": ckpt, "--style-map": smap, "--nearest": tiny_nearest}
    extra = [x for flag in FLAGS if flag not in argv for x in (flag, defaults[flag])]
    return subprocess.run([sys.executable, "-m", "model.generate", *argv, *extra], cwd=ROOT,
                          capture_output=True, text=True, timeout=180,
                          env={**os.environ, "DVF_THREADS": "1"})


NAMES = [c.name for c in cli_cases("", {"serif": ""}, make=False)]


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_cli_bad_input_is_one_line_and_exit_2(name, corpus, tiny_checkpoint, tiny_nearest):
    root, cases = corpus
    case = cases[name]
    out = case.argv[case.argv.index("--out") + 1]
    existed = os.path.exists(out)
    r = _run(case.argv, tiny_checkpoint, tiny_nearest)
    assert "Traceback" not in r.stderr, r.stderr[-2000:]
    if case.expect is None:
        assert r.returncode == 0, r.stderr
        summary = json.load(open(os.path.join(out, "summary.json")))
        assert len(summary["glyphs"]) >= 52 and os.path.getsize(os.path.join(out, "font.otf")) > 1000
        return
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1 and lines[0].startswith("error: "), r.stderr
    for word in case.expect:
        assert word in lines[0].lower(), (word, lines[0])
    if not existed and out and not out.startswith("/proc"):
        assert not os.path.exists(out), f"{out} was left behind"


@pytest.mark.slow
def test_a_failed_write_leaves_the_earlier_output_whole(corpus, tiny_checkpoint, tiny_nearest):
    """The folder is written next to --out and renamed at the end: a run that fails keeps
    what an earlier run wrote, a run that succeeds replaces it whole."""
    root, cases = corpus
    out = os.path.join(root, "out-rerun")
    ok = ["few-shot", "--font", cases["few-shot-font-ok"].argv[2], "--out", out, "--samples", "2", "--no-refine"]
    assert _run(ok, tiny_checkpoint, tiny_nearest).returncode == 0
    before = json.load(open(os.path.join(out, "summary.json")))
    bad = _run(ok[:-3] + ["--samples", "0"], tiny_checkpoint, tiny_nearest)
    assert bad.returncode == 2
    assert json.load(open(os.path.join(out, "summary.json"))) == before
    assert sorted(os.listdir(root)) == sorted(x for x in os.listdir(root) if ".tmp" not in x)
    again = _run(ok[:-3] + ["--samples", "3", "--no-refine", "--name", "Again"], tiny_checkpoint, tiny_nearest)
    assert again.returncode == 0, again.stderr
    assert json.load(open(os.path.join(out, "summary.json"))) != before


def test_a_variable_font_is_read_at_its_default_instance_and_says_so(tmp_path, dejavu_sans):
    from fontTools.fontBuilder import FontBuilder
    from fontTools.ttLib import TTFont

    from model.outline.glyph import CHARS
    from model.synthesis.references import from_font

    fb = FontBuilder(font=TTFont(dejavu_sans))  # a real font given an fvar table
    fb.setupFvar([("wght", 100, 400, 900, "Weight")], [])
    path = str(tmp_path / "Variable.ttf")
    fb.save(path)
    refs = from_font(path, "ABab", 0, 50)
    assert refs.chars == list("ABab") and set(refs.outlines) <= set(CHARS)
    assert any("variable font" in n and "wght 400" in n for n in refs.notes), refs.notes


def test_a_dingbat_font_is_named_a_symbol_font(tmp_path, dejavu_sans):
    """A font without letters, and one whose 'letters' are pictures, are called symbol fonts,
    not 'missing glyphs' or 'too many commands'."""
    from conftest import build_picture_font
    from model.outline.glyph import GlyphError
    from model.synthesis.references import from_font

    star = [(400 + (350 if k % 2 else 150) * math.cos(2 * math.pi * k / 80),
             350 + (350 if k % 2 else 150) * math.sin(2 * math.pi * k / 80)) for k in range(80)]
    build_picture_font(str(tmp_path / "Pictures.otf"), "Pictures", star)  # 80-point stars: pictures
    with pytest.raises(GlyphError, match="symbol or dingbat font"):
        from_font(str(tmp_path / "Pictures.otf"), "ABab", 0, 50)
    dingbats = "/usr/share/fonts/type1/urw-base35/D050000L.t1"  # fonts-urw-base35 (scripts/install-system.sh)
    with pytest.raises(GlyphError, match="none of the letters"):
        from_font(dingbats, "ABab", 0, 50)
