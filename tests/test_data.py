"""The dataset builder on a small real corpus with every kind of bad file in it."""
import os
import subprocess
import sys

import numpy as np
import pytest

from model.data.corpus import build, family_key, split_of
from model.data.dataset import load_index, load_split
from model.outline.glyph import CHARS, GlyphTensor, path_data, render

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def test_build_counts_keeps_and_drops(font_folder, tmp_path):
    out = tmp_path / "ds"
    s = build([str(font_folder)], str(out), workers=2, progress=False)
    assert s["scanned_files"] == 8
    assert s["kept"] == 3
    d = s["dropped"]
    assert d["duplicate"] == 1 and d["missing-letters"] == 1 and d["empty-glyph"] == 1
    assert d["unreadable"] == 1 and d["corrupt"] == 1
    assert s["train"] + s["test"] == 3
    index = load_index(str(out))
    names = {f["full_name"] for f in index["fonts"]}
    assert names == {"DejaVu Sans", "DejaVu Serif", "Slanted Test Regular"}
    for f in index["fonts"]:
        for key in ("path", "family", "style", "full_name", "weight_class", "italic_angle",
                    "width_class", "serif_hint", "license", "lengths", "split"):
            assert key in f, key
        assert len(f["lengths"]) == 75  # the letters, digits and punctuation
    sans = next(f for f in index["fonts"] if f["full_name"] == "DejaVu Sans")
    assert sans["serif_hint"] == "sans" and sans["weight_class"] == 400
    assert "DejaVu" in sans["license"] or "Bitstream" in sans["license"]


def test_shards_hold_what_the_font_draws(font_folder, tmp_path):
    out = tmp_path / "ds"
    build([str(font_folder)], str(out), workers=1, progress=False)
    rows = []
    for split in ("train", "test"):
        sp = load_split(str(out), split, chars=None)
        for r in range(len(sp)):
            rows.append((sp, r))
    assert len(rows) == 3
    for sp, r in rows:
        types, args, pos = sp.get("types", r), sp.get("args", r), sp.get("pos", r)
        images = sp.get("images", r)
        present = np.asarray(sp.get("present", r))
        assert images.shape == (75, 64, 64) and images.dtype == np.uint8
        assert isinstance(images, np.memmap)
        assert list(sp.get("lengths", r)) == sp.fonts[r]["lengths"]
        assert present[:52].all()  # a font is kept only with all its letters
        again = render([path_data(GlyphTensor(types[i], args[i], pos[i])) for i in range(75)], 64)
        assert np.abs(again - images / 255.0).max() <= 1 / 255 + 1e-6
        assert (images[~present] == 0).all() and (sp.get("lengths", r)[~present] == 0).all()
        assert (sp.get("advance", r)[present] > 0.2).all()


def test_split_is_by_family_and_deterministic():
    assert family_key("Foo Sans Condensed") == family_key("Foo Sans") == "foo sans"
    assert family_key("Bar Serif Bold Italic") == "bar serif"
    families = [f"Family {i}" for i in range(400)]
    splits = [split_of(f) for f in families]
    assert splits == [split_of(f) for f in families]
    share = splits.count("test") / len(splits)
    assert 0.05 < share < 0.15
    for f in families[:50]:
        assert split_of(f + " Light") == split_of(f + " Bold") == split_of(f)


@pytest.mark.slow
def test_stats_cli_prints_the_summary(font_folder, tmp_path):
    out = tmp_path / "ds"
    r = subprocess.run([sys.executable, "-m", "model.data", "build", "--fonts", str(font_folder),
                        "--out", str(out), "--workers", "2"], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "kept      3" in r.stdout
    s = subprocess.run([sys.executable, "-m", "model.data", "stats", str(out)], cwd=ROOT,
                       capture_output=True, text=True)
    assert s.returncode == 0
    assert s.stdout.strip() == r.stdout.strip()


def test_build_cli_refuses_missing_folder(tmp_path):
    r = subprocess.run([sys.executable, "-m", "model.data", "build", "--fonts", str(tmp_path / "nope"),
                        "--out", str(tmp_path / "o")], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 2 and "not a folder" in r.stderr and "Traceback" not in r.stderr


def test_unicase_font_is_dropped(tmp_path, dejavu_sans):
    """A font whose lower case is its upper case (a real unicase design's structure)."""
    from fontTools.pens.t2CharStringPen import T2CharStringPen
    from fontTools.ttLib import TTFont

    from conftest import save_cff

    src = TTFont(dejavu_sans)
    gs, cmap = src.getGlyphSet(), src.getBestCmap()
    names = [".notdef"] + [f"g{i}" for i in range(52)]
    cs, metrics, out_cmap = {}, {}, {}
    p = T2CharStringPen(500, None)
    cs[".notdef"], metrics[".notdef"] = p.getCharString(), (500, 0)
    for i, c in enumerate(CHARS):
        upper = c.upper()
        pen = T2CharStringPen(src["hmtx"][cmap[ord(upper)]][0], gs)
        gs[cmap[ord(upper)]].draw(pen)
        cs[f"g{i}"], metrics[f"g{i}"] = pen.getCharString(), src["hmtx"][cmap[ord(upper)]]
        out_cmap[ord(c)] = f"g{i}"
    d = tmp_path / "f"
    d.mkdir()
    save_cff(str(d / "Uni.otf"), src["head"].unitsPerEm, names, out_cmap, cs, metrics, "Uni")
    s = build([str(d)], str(tmp_path / "ds"), workers=1, progress=False)
    assert s["dropped"]["unicase"] == 1 and s["kept"] == 0


def test_unreadable_names_fall_back_to_usable_ones(tmp_path, dejavu_sans):
    """Some fonts carry placeholders ('.\\x7f') in their name table; the font reader takes a
    usable record of the same name ID where there is one, else the file name, and the style
    map repairs datasets built before."""
    from fontTools.ttLib import TTFont

    from tests.conftest import build_cff_font
    from model.outline.fonts import display_names, open_font

    path = build_cff_font(str(tmp_path / "Broken-Named-Bold.otf"), dejavu_sans, chars="AB", family="Junk")
    f = TTFont(path)
    name = f["name"]
    for rec in list(name.names):
        if rec.nameID in (1, 2, 4, 6, 16, 17):
            name.removeNames(nameID=rec.nameID)
    name.setName(".\x7f", 1, 3, 1, 0x409)
    name.setName("\x7f", 2, 3, 1, 0x409)
    name.setName(".\x7f", 4, 3, 1, 0x409)
    name.setName("Broken Named Bold Mac", 4, 1, 0, 0)  # a usable record on another platform
    f.save(path)
    meta = open_font(path)[0].metadata
    assert meta["full_name"] == "Broken Named Bold Mac"
    assert meta["family"] == "Broken" and meta["style"] == ""
    for v in (meta["family"], meta["full_name"]):
        assert v.isprintable()
    old = {"path": "/x/Roboto-Condensed-Bold.ttf", "family": ".\x7f", "style": "\x7f", "full_name": ".\x7f",
           "postscript_name": "\x7f"}
    fixed = display_names(old)
    assert fixed["full_name"] == "Roboto Condensed Bold" and fixed["family"] == "Roboto"
    assert display_names({"path": "/x/a.ttf", "family": "DejaVu Sans", "style": "Bold",
                          "full_name": "DejaVu Sans Bold"})["full_name"] == "DejaVu Sans Bold"
