"""The wider corpus: digits and punctuation with a per-glyph mask, Google Fonts files (WOFF2)
with their licence and package, duplicates of Debian designs, and a split that keeps twins
together — on fonts built here from DejaVu's outlines."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest
from fontTools.ttLib import TTFont

from conftest import build_cff_font
from model.data import twins
from model.data.corpus import build, split_of
from model.data.dataset import load_index, load_split
from model.outline.charset import FULL, LETTERS, char_of_name, glyph_name, svg_filename
from model.outline.fonts import open_font

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _names_on_both_sides(prefix: str) -> tuple[str, str]:
    """Two family names that the family hash alone sends to different sides."""
    sides = {}
    for i in range(500):
        sides.setdefault(split_of(f"{prefix} {i}"), f"{prefix} {i}")
        if len(sides) == 2:
            return sides["train"], sides["test"]
    raise AssertionError("no names on both sides")


def _woff2(path_otf: str, out: str) -> str:
    f = TTFont(path_otf)
    f.flavor = "woff2"
    f.save(out)
    return out


def test_charset_names_follow_the_ufo_convention():
    assert len(FULL) == 75 and FULL.startswith(LETTERS)
    assert [svg_filename(c) for c in "Aa0.\"'/"] == ["A_.svg", "a.svg", "zero.svg", "period.svg",
                                                     "quotedbl.svg", "quotesingle.svg", "slash.svg"]
    for c in FULL:
        assert char_of_name(svg_filename(c)[:-4]) == c
        assert char_of_name(glyph_name(c)) == c
    assert len({svg_filename(c).lower() for c in FULL}) == 75


def test_twin_pairs_are_found_by_l1_not_by_name():
    rng = np.random.default_rng(0)
    a = (rng.random((4, 64, 64)) > 0.5).astype(np.float32)
    near = a.copy()
    near[0, :2, :] = 1 - near[0, :2, :]  # 128 of 16,384 pixels: L1 0.0078
    far = (rng.random((4, 64, 64)) > 0.5).astype(np.float32)
    pairs = twins.twin_pairs(np.stack([a, far, near]))
    assert [(i, j) for i, j, _ in pairs] == [(0, 2)]
    assert abs(pairs[0][2] - 128 / 16384) < 1e-6
    assert twins.groups(["x", "y", "z"], pairs) == [0, 1, 0]
    assert twins.groups(["x", "y", "y"], []) == [0, 1, 1]


def test_build_masks_missing_extras_and_keeps_twins_on_one_side(tmp_path, dejavu_sans, dejavu_serif):
    fonts = tmp_path / "fonts"
    fonts.mkdir()
    train_name, test_name = _names_on_both_sides("Twin")
    # the same design under two family names (slanted a hair apart, so the outline hash differs)
    build_cff_font(str(fonts / "TwinA.otf"), dejavu_sans, chars=LETTERS + "0123", family=train_name)
    build_cff_font(str(fonts / "TwinB.otf"), dejavu_sans, chars=LETTERS + "0123", family=test_name, slant=0.002)
    build_cff_font(str(fonts / "Other.otf"), dejavu_serif, chars=LETTERS, family="Other Serif", slant=0.2)
    s = build([str(fonts)], str(tmp_path / "ds"), workers=1, progress=False)
    assert s["kept"] == 3 and s["dropped"]["duplicate"] == 0
    t = s["twins"]
    assert t["twin_pairs"] == 1 and t["across_split"] == 0 and t["across_split_by_family_alone"] == 1
    index = load_index(str(tmp_path / "ds"))
    assert index["chars"] == FULL and index["version"] == 2
    by_name = {f["family"]: f for f in index["fonts"]}
    assert by_name[train_name]["split"] == by_name[test_name]["split"]
    assert by_name[train_name]["missing"] == FULL[56:]  # all but the 52 letters and 0–3
    assert by_name["Other Serif"]["missing"] == FULL[52:]
    assert s["coverage"]["0"] == round(2 / 3, 4) and s["coverage"]["A"] == 1.0
    f = by_name[train_name]
    sp = load_split(str(tmp_path / "ds"), f["split"], chars=None)
    present, images = sp.get("present", f["row"]), sp.get("images", f["row"])
    assert images.shape == (75, 64, 64) and present.tolist() == [True] * 56 + [False] * 19
    assert images[52:56].max() > 100 and images[56:].max() == 0  # the digits drawn, the rest blank
    assert (sp.get("lengths", f["row"])[56:] == 0).all()
    # readers made for the letters see 52 slots, as views of the same maps
    letters = load_split(str(tmp_path / "ds"), f["split"])
    assert letters.get("images", f["row"]).shape == (52, 64, 64)
    assert np.array_equal(letters.get("images", f["row"]), images[:52])


@pytest.mark.slow
def test_google_fonts_files_carry_licence_package_and_drop_debian_duplicates(tmp_path, dejavu_sans, dejavu_serif):
    debian = tmp_path / "debian"
    debian.mkdir()
    build_cff_font(str(debian / "Shared-Regular.otf"), dejavu_sans, family="Shared Sans")
    fs = tmp_path / "fontsource"
    for pkg, family, source, slant in (("shared-sans", "Shared Sans", dejavu_sans, 0.01),
                                       ("new-serif", "New Serif", dejavu_serif, 0.0)):
        d = fs / pkg
        d.mkdir(parents=True)
        otf = build_cff_font(str(tmp_path / f"{pkg}.otf"), source, family=family, slant=slant)
        name = f"{pkg}-latin-400-normal.woff2"
        _woff2(otf, str(d / name))
        (d / "source.json").write_text(json.dumps({"package": f"@fontsource/{pkg}", "version": "5.0.0",
                                                   "license": "OFL-1.1", "files": [name],
                                                   "attribution": f"Copyright {family} authors"}))
    face = open_font(str(fs / "new-serif" / "new-serif-latin-400-normal.woff2"))[0]
    assert face.missing(LETTERS) == [] and face.metadata["family"] == "New Serif"
    s = build([str(debian)], str(tmp_path / "ds"), workers=1, progress=False, fontsource=str(fs))
    assert s["kept"] == 2 and s["dropped"]["duplicate"] == 1
    assert s["files_by_format"] == {"ttf/otf": 1, "woff": 2}
    fonts = {f["family"]: f for f in load_index(str(tmp_path / "ds"))["fonts"]}
    assert set(fonts) == {"Shared Sans", "New Serif"}
    assert fonts["New Serif"]["source"] == "fontsource" and fonts["New Serif"]["package"] == "@fontsource/new-serif"
    assert fonts["New Serif"]["license"] == "OFL-1.1" and "New Serif authors" in fonts["New Serif"]["copyright"]
    assert fonts["Shared Sans"]["path"].endswith("Shared-Regular.otf")
    r = subprocess.run([sys.executable, "-m", "model.data", "stats", str(tmp_path / "ds")], cwd=ROOT,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "fontsource: 1 fonts" in r.stdout and "twins" in r.stdout and "coverage" in r.stdout
