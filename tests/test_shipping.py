"""A font a user may ship and install beside others (issue 30): licences classified and the
default policy kept, the names, metrics and STAT of the fonts, the reference's bad values
clamped before the work, and the output folder checked and cleaned — with fonts built here by
fontTools' FontBuilder and judged by fontbakery, OTS and ufoLib2."""
import json
import os
import signal
from dataclasses import replace
import subprocess
import sys

import pytest
import ufoLib2
from fontTools.ttLib import TTFont

from model.data import licences as L
from model.data.licence_asset import LicenceAsset, allowed_mask, build as build_asset, for_style_map
from model.outline import fontinfo
from model.outline.fontfiles import FILES, write_fonts
from model.outline.fonts import display_names, open_font
from model.outline.glyph import GlyphError
from model.synthesis import fontmeta, output
from model.synthesis.settings import DEFAULTS
from model.synthesis.studio import Studio
from tests.conftest import build_cff_font

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OFL_TEXT = ("This Font Software is licensed under the SIL Open Font License, Version 1.1. This license is "
            "available with a FAQ at: https://openfontlicense.org")
GPL_FE_TEXT = ("This font is free software; you can redistribute it and/or modify it under the terms of the GNU "
               "General Public License as published by the Free Software Foundation. As a special exception, if "
               "you create a document which uses this font, and embed this font or unaltered portions of this "
               "font into the document, this font does not by itself cause the resulting document to be covered "
               "by the GNU General Public License.")
GPL_TEXT = "This font is licensed under the GNU General Public License version 2 or later."


def _set_names(path: str, names: dict, os2: dict | None = None, post: dict | None = None) -> str:
    """Give a built font name records (ID → text) and OS/2 or post values, in place."""
    font = TTFont(path)
    for i, text in names.items():
        font["name"].setName(text, i, 3, 1, 0x409)
    for k, v in (os2 or {}).items():
        setattr(font["OS/2"], k, v)
    for k, v in (post or {}).items():
        setattr(font["post"], k, v)
    font.save(path)
    return path


def _font(tmp_path, dejavu_sans, name, family, style="Regular", names=None, os2=None, post=None, slant=0.0):
    path = build_cff_font(str(tmp_path / f"{name}.otf"), dejavu_sans, family=family, style=style, slant=slant)
    return _set_names(path, names or {}, os2, post)


def _info(path):
    return open_font(path)[0].info()


# ------------------------------------------------------------------------------ licences


@pytest.mark.parametrize("names,cls", [
    ({13: OFL_TEXT, 14: "https://openfontlicense.org"}, "OFL"),
    ({13: "Licensed under the Apache License, Version 2.0", 14: "https://www.apache.org/licenses/LICENSE-2.0"},
     "Apache-2.0"),
    ({13: "Permission is hereby granted, free of charge, to any person obtaining a copy of this font (MIT License)"},
     "permissive"),
    ({13: "To the extent possible under law, the author has dedicated this font to the public domain (CC0)."},
     "public-domain"),
    ({13: GPL_FE_TEXT}, "GPL-font-exception"),
    ({13: GPL_TEXT}, "GPL"),
    ({13: "Licensed under the Ubuntu Font Licence 1.0."}, "UFL"),
    ({13: "This work may be distributed under the GUST Font License, an instance of the LaTeX Project Public "
          "License"}, "LPPL"),
    ({13: "Version 1.0"}, "unknown"),
    ({}, "unknown"),
])
def test_a_fonts_licence_is_classified_from_its_own_name_table(names, cls, tmp_path, dejavu_sans):
    path = _font(tmp_path, dejavu_sans, "lic", "Lic Test", names={0: "Copyright 2020 Someone", **names})
    info = _info(path)
    e = L.entry(info.license, info.license_url, info.copyright)
    assert e["class"] == cls, (e["class"], names)
    assert L.allowed(e) == (cls in ("OFL", "Apache-2.0", "permissive", "public-domain"))
    assert L.allowed(e, "any")


def test_escaped_licence_and_copyright_are_read_whole_and_unescaped(tmp_path, dejavu_sans):
    notice = "Copyright \\050c\\051 2003 by Bitstream, Inc. All Rights Reserved.\\012" + "word " * 200
    path = _font(tmp_path, dejavu_sans, "esc", "Esc Test", names={0: notice, 13: notice})
    info = _info(path)
    assert info.copyright.startswith("Copyright (c) 2003 by Bitstream") and "\\050" not in info.license
    assert len(info.license) > 900  # not cut at 300 characters
    cut = L.cut("alpha beta gamma delta", 13)
    assert cut.startswith("alpha beta") and "gam" not in cut  # never mid-word


def test_a_debian_copyright_file_decides_where_the_font_says_nothing(tmp_path):
    pkg = tmp_path / "doc" / "fonts-test"
    pkg.mkdir(parents=True)
    (pkg / "copyright").write_text(
        "Format: https://www.debian.org/doc/packaging-manuals/copyright-format/1.0/\n\n"
        "Files: *\nCopyright: 2001 Someone\nLicense: GPL-3+\n\n"
        "Files: */*.ttf\nCopyright: 2002 The Font Authors\nLicense: GPL-3+ with Font exception\n"
        " The font is under the GPL with the font exception.\n\n"
        "Files: debian/*\nCopyright: 2003 A Packager\nLicense: OFL-1.1\n\n"
        "License: GPL-3+\n The GNU General Public License, version 3 or later.\n")
    e = L.entry(package="fonts-test", path="/usr/share/fonts/truetype/test/Test.ttf", doc_root=str(tmp_path / "doc"))
    assert e["class"] == "GPL-font-exception" and "2002 The Font Authors" in e["copyright"]
    assert "Debian copyright file" in e["origin"] and not L.allowed(e)
    # a cut ID 13 saying only "GPL" takes the package's font exception
    e = L.entry("This font is free software under the GNU General Public License", package="fonts-test",
                path="x/Test.ttf", doc_root=str(tmp_path / "doc"))
    assert e["class"] == "GPL-font-exception"
    # the packaging's own licence (debian/*) is never the font's; an .otf falls to "Files: *"
    e = L.entry(package="fonts-test", path="x/Test.otf", doc_root=str(tmp_path / "doc"))
    assert e["class"] == "GPL" and "version 3" in e["license"]
    assert L.entry(package="fonts-not-installed", doc_root=str(tmp_path / "doc"))["class"] == "unknown"


def test_the_licence_of_a_mixed_font_is_the_strictest_or_none(tmp_path):
    from fontbakery.constants import PLACEHOLDER_LICENSING_TEXT

    out = L.output_licence(["generated"])
    assert out.cls == "OFL" and out.text == PLACEHOLDER_LICENSING_TEXT["OFL.txt"]  # fontbakery's own notice
    assert out.url == "https://openfontlicense.org"
    assert L.output_licence(["OFL", "Apache-2.0", "permissive", "public-domain", "generated"]).cls == "OFL"
    fe = L.entry(GPL_FE_TEXT)
    out = L.output_licence([fe, "generated", "permissive"])
    assert out.cls == "GPL-font-exception" and out.text == fe["license"]
    assert L.output_licence([fe, L.entry(GPL_TEXT)]).cls == "GPL"
    for parts in (["OFL", "GPL"], ["OFL", "UFL"], ["unknown", "generated"], ["OFL", "other"]):
        out = L.output_licence(parts)
        assert out.cls == "none" and "private use" in out.text and out.problems, parts


# -------------------------------------------------------------------- corpus and asset


def test_the_corpus_records_licences_and_the_asset_keeps_them_whole(tmp_path, dejavu_sans):
    """A tiny corpus of an OFL, a GPL and an unknown-licence font: index.json records each
    one's class, copyright and URL, ``python -m model.data stats`` counts them, the licence
    asset built from it matches its training fonts and lends by default from the OFL one only."""
    from model.data.corpus import build
    from model.data.dataset import load_split

    fonts = tmp_path / "fonts"
    fonts.mkdir()
    made = {"Ofl Test": {0: "Copyright 2019 The Ofl Test Project Authors", 13: OFL_TEXT,
                         14: "https://openfontlicense.org"},
            "Gpl Test": {0: "Copyright 2018 A Gpl Author", 13: GPL_TEXT},
            "Unknown Test": {0: "Made by someone"}}
    for i, (family, names) in enumerate(made.items()):
        _font(fonts, dejavu_sans, f"f{i}", family, names=names, slant=0.1 * i)
    data = tmp_path / "ds"
    build([str(fonts)], str(data), max_commands=50, workers=1, progress=False)
    index = json.loads((data / "index.json").read_text())
    by = {f["family"]: f for f in index["fonts"]}
    assert by["Ofl Test"]["license_class"] == "OFL" and by["Ofl Test"]["license_url"] == "https://openfontlicense.org"
    assert by["Gpl Test"]["license_class"] == "GPL" and by["Gpl Test"]["copyright"] == "Copyright 2018 A Gpl Author"
    assert by["Unknown Test"]["license_class"] == "unknown"
    r = subprocess.run([sys.executable, "-m", "model.data", "stats", str(data)], cwd=ROOT, capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0 and "licences  OFL 1, GPL 1, unknown 1" in r.stdout, r.stdout
    for split in ("train", "test"):
        fonts_of = [f for f in index["fonts"] if f["split"] == split]
        if not fonts_of:
            continue
        asset_path = tmp_path / f"licences-{split}.json"
        r = subprocess.run([sys.executable, "-m", "model.cli.licences", "build", "--data", str(data), "--split",
                            split, "--out", str(asset_path)], cwd=ROOT, capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, r.stderr
        asset = LicenceAsset.load(str(asset_path))
        meta = [{"full_name": display_names(f)["full_name"], "row": f["row"]}
                for f in load_split(str(data), split).fonts]
        assert asset.matches(meta) and not asset.matches(meta[:-1] + [{"full_name": "Other", "row": 99}])
        for m in meta:
            e = asset.get(m["full_name"])
            family = next(f["family"] for f in fonts_of if display_names(f)["full_name"] == m["full_name"])
            assert L.allowed(e) == (family == "Ofl Test"), (family, e["class"])
            if family == "Ofl Test":
                assert e["license"] == OFL_TEXT and e["copyright"].startswith("Copyright 2019")
    r = subprocess.run([sys.executable, "-m", "model.cli.licences", "build", "--data", str(tmp_path)], cwd=ROOT,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1


# ------------------------------------------------------------------------ names and metrics


def test_weight_and_width_come_from_the_style_name_where_os2_disagrees(tmp_path, dejavu_sans):
    bold = _font(tmp_path, dejavu_sans, "xb", "Bogus Test", "ExtraBold", os2={"usWeightClass": 190})
    info = _info(bold)
    assert info.weight_class == 800 and any("190" in n for n in info.notes)
    wide = _font(tmp_path, dejavu_sans, "w", "Width Test", os2={"usWidthClass": 1029})
    info = _info(wide)
    assert info.width_class == 5 and any("1029" in n for n in info.notes)
    cond = _font(tmp_path, dejavu_sans, "c", "Black Slim Test Condensed", "Condensed", os2={"usWidthClass": 5})
    info = _info(cond)
    assert info.width_class == 3 and info.family == "Black Slim Test"  # its Black is no weight of its
    write_fonts(str(tmp_path), {c: open_font(cond)[0].outline(c) for c in "Hn"}, {"H": 0.6, "n": 0.5},
                "Slim Test DVF", info)
    names = TTFont(str(tmp_path / FILES["otf"]))["name"]
    assert (names.getDebugName(1), names.getDebugName(2), names.getDebugName(6)) == \
        ("Slim Test DVF Condensed", "Regular", "SlimTestDVFCondensed-Regular")
    assert TTFont(str(tmp_path / FILES["otf"]))["OS/2"].usWidthClass == 3


@pytest.mark.parametrize("weight,width,italic,ids", [
    (800, 5, True, ("F ExtraBold", "Italic", "F", "ExtraBold Italic", "F-ExtraBoldItalic")),
    (700, 3, False, ("F Condensed", "Bold", None, None, "FCondensed-Bold")),
    (200, 3, True, ("F Condensed ExtraLight", "Italic", "F Condensed", "ExtraLight Italic",
                    "FCondensed-ExtraLightItalic")),
    (400, 5, False, ("F", "Regular", None, None, "F-Regular")),
])
def test_names_follow_the_spec_and_google_fonts_rules(weight, width, italic, ids, tmp_path, dejavu_sans):
    face = open_font(dejavu_sans)[0]
    info = fontinfo.FontInfo(weight_class=weight, width_class=width, italic=italic,
                             italic_angle=-10.0 if italic else 0.0)
    write_fonts(str(tmp_path), {c: face.outline(c) for c in "Hn"}, {c: face.advance(c) for c in "Hn"}, "F", info)
    names = TTFont(str(tmp_path / FILES["otf"]))["name"]
    assert tuple(names.getDebugName(i) for i in (1, 2, 16, 17, 6)) == ids
    assert names.getDebugName(6).count("-") == 1


def _judge(path, tmp_path, profile="check-universal"):
    report = tmp_path / f"fb-{os.path.basename(os.path.dirname(path))}-{os.path.basename(path)}.json"
    extra = ["-x", "fontdata_namecheck"] if profile == "check-universal" else ["--skip-network"]
    subprocess.run([sys.executable, "-m", "fontbakery", profile, *extra, "--json", str(report), str(path)],
                   capture_output=True, text=True, timeout=900)
    d = json.loads(report.read_text())
    return {c["key"][1].split(":", 1)[1].rstrip(">"): c["result"] for s in d["sections"] for c in s["checks"]}


def test_metrics_underline_strikeout_and_stat_come_from_the_reference_in_every_format(tmp_path, dejavu_sans):
    src = _font(tmp_path, dejavu_sans, "m", "Metric Test", "Bold Italic", slant=0.2,
                os2={"yStrikeoutPosition": 333, "yStrikeoutSize": 77, "usWeightClass": 700, "fsSelection": 0x21},
                post={"underlinePosition": -155, "underlineThickness": 66, "italicAngle": -11.3})
    sf = TTFont(src)
    sf["hhea"].lineGap = 120
    sf.save(src)
    info = _info(src)
    face = open_font(src)[0]
    out = tmp_path / "out"
    out.mkdir()
    chars = "HhOoNnXx"
    write_fonts(str(out), {c: face.outline(c) for c in chars}, {c: face.advance(c) for c in chars}, "Metric DVF",
                info)
    upm = TTFont(src)["head"].unitsPerEm
    want = lambda v: round(v * 1000 / upm)  # noqa: E731
    for fmt in ("otf", "ttf", "woff2"):
        tt = TTFont(str(out / FILES[fmt]))
        assert (tt["post"].underlinePosition, tt["post"].underlineThickness) == (want(-155), want(66)), fmt
        assert (tt["OS/2"].yStrikeoutPosition, tt["OS/2"].yStrikeoutSize) == (want(333), want(77)), fmt
        # the source's line gap split above and below: its distance between baselines, gap 0
        assert tt["hhea"].lineGap == tt["OS/2"].sTypoLineGap == 0
        assert tt["hhea"].ascent - tt["hhea"].descent == \
            want(sf["hhea"].ascent - sf["hhea"].descent + 120), fmt
        assert tt["hhea"].ascent == want(sf["hhea"].ascent + 60) and tt["OS/2"].sTypoAscender == tt["hhea"].ascent
        axes = {a.AxisTag: a for a in tt["STAT"].table.DesignAxisRecord.Axis}
        assert set(axes) == {"wght", "wdth", "ital"}
        ital = [v for v in tt["STAT"].table.AxisValueArray.AxisValue
                if tt["STAT"].table.DesignAxisRecord.Axis[v.AxisIndex].AxisTag == "ital"]
        assert [(v.Value, v.Flags) for v in ital] == [(1.0, 0)]  # an italic: value 1, not elidable
        assert {n.platformID for n in tt["name"].names} == {3}
    ufo = ufoLib2.Font.open(str(out / FILES["ufo"]))
    i = ufo.info
    assert (i.postscriptUnderlinePosition, i.postscriptUnderlineThickness) == (want(-155), want(66))
    assert (i.openTypeOS2StrikeoutPosition, i.openTypeOS2StrikeoutSize) == (want(333), want(77))
    assert i.openTypeHheaLineGap == i.openTypeOS2TypoLineGap == 0
    assert i.openTypeHheaAscender == want(sf["hhea"].ascent + 60)
    results = _judge(out / FILES["otf"], tmp_path)
    bad = {k: v for k, v in results.items() if v in ("FAIL", "ERROR") and k != "opentype/STAT/ital_axis"}
    assert bad == {} and results["STAT_in_statics"] in ("PASS", "SKIP")
    assert results["name/family_and_style_max_length"] == "PASS" and results["name/char_restrictions"] == "PASS"


def test_the_clipping_box_never_shrinks_below_the_references(tmp_path, dejavu_sans):
    """usWinAscent/Descent at 1,000 units per em are the reference's rounded up, never down: the
    Regular and the Italic of a family whose members share a clipping box of 443/2048 em below
    the baseline (216.3 units) each say 217, as the Regular's own glyph reaching 217 needs — a
    font made from each member agrees with its siblings (fontbakery's family check of win
    values), and no glyph inside the reference's box is clipped."""
    src = _font(tmp_path, dejavu_sans, "w", "Win Test")
    face = open_font(src)[0]
    chars = "Hhpgyq"
    outlines, advances = {c: face.outline(c) for c in chars}, {c: face.advance(c) for c in chars}
    got = {}
    for asc, desc in ((1825, 443), (1824, 442)):
        info = replace(face.info(), win_ascent=asc / 2048, win_descent=desc / 2048)
        out = tmp_path / f"out{desc}"
        out.mkdir()
        write_fonts(str(out), outlines, advances, "Win DVF", info)
        for fmt in ("otf", "ttf"):
            os2 = TTFont(str(out / FILES[fmt]))["OS/2"]
            got[desc, fmt] = (os2.usWinAscent, os2.usWinDescent)
        ufo = ufoLib2.Font.open(str(out / FILES["ufo"])).info
        got[desc, "ufo"] = (ufo.openTypeOS2WinAscent, ufo.openTypeOS2WinDescent)
    for fmt in ("otf", "ttf", "ufo"):
        assert got[443, fmt] == (892, 217), got  # 891.1 and 216.3 units, rounded up
        assert got[442, fmt] == (891, 216), got  # 890.6 and 215.8


def test_a_monospace_ufo_is_monospace_to_its_notdef(tmp_path):
    info = _info(find_mono())
    face = open_font(find_mono())[0]
    chars = "AMWil"
    data = write_fonts(str(tmp_path), {c: face.outline(c) for c in chars}, {c: face.advance(c) for c in chars},
                       "Mono DVF", info)
    ufo = ufoLib2.Font.open(str(tmp_path / FILES["ufo"]))
    widths = {g.name: g.width for g in ufo}
    assert len(set(widths.values())) == 1, widths
    otf = TTFont(str(tmp_path / FILES["otf"]))
    assert {otf["hmtx"][g][0] for g in otf.getGlyphOrder()} == set(widths.values())
    assert data.info.fixed_pitch and ufo.info.postscriptIsFixedPitch


def find_mono():
    from tests.conftest import find_font

    return find_font("DejaVuSansMono.ttf")


@pytest.mark.parametrize("bad,check", [
    ({"usWidthClass": 1029}, lambda i: i.width_class == 5),
    ({"usWeightClass": 0}, lambda i: i.weight_class == 400),
    ({"sTypoAscender": 30000, "sTypoDescender": -30000}, lambda i: i.typo_ascender <= 3.0),
    ({"usWinAscent": 0, "usWinDescent": 0}, lambda i: True),
    ({"yStrikeoutSize": 4000, "yStrikeoutPosition": -9000}, lambda i: i.strikeout_size is None),
])
def test_bad_reference_values_are_clamped_before_any_writer_meets_them(bad, check, tmp_path, dejavu_sans):
    src = _font(tmp_path, dejavu_sans, "bad", "Bad Test", os2=bad)
    info = _info(src)
    assert check(info)
    face = open_font(src)[0]
    write_fonts(str(tmp_path), {c: face.outline(c) for c in "Hn"}, {c: face.advance(c) for c in "Hn"}, "Bad DVF",
                info)
    ufo = ufoLib2.Font.open(str(tmp_path / FILES["ufo"]))  # the writer that crashed on 1029
    assert 1 <= ufo.info.openTypeOS2WidthClass <= 9


def test_a_long_family_gives_way_in_every_record_alike(tmp_path, dejavu_sans):
    face = open_font(dejavu_sans)[0]
    info = fontinfo.FontInfo(weight_class=600, width_class=4)
    write_fonts(str(tmp_path), {c: face.outline(c) for c in "Hn"}, {c: face.advance(c) for c in "Hn"},
                "Computer Modern Sans Serif DVF", info)
    names = TTFont(str(tmp_path / FILES["otf"]))["name"]
    id1, full = names.getDebugName(1), names.getDebugName(4)
    assert len(id1) <= 31 and id1.endswith("SemiCondensed SemiBold") and full.startswith(id1)
    assert names.getDebugName(16) + " SemiBold" == id1 and names.getDebugName(17) == "SemiBold"


def test_default_family_names_are_unique_safe_and_short():
    names = [fontmeta.interpolation_family("DejaVu Sans", "DejaVu Serif", 0.5),
             fontmeta.interpolation_family("DejaVu Sans Bold", "DejaVu Serif", 0.5),
             fontmeta.interpolation_family("DejaVu Sans", "DejaVu Serif", 0.25),
             fontmeta.interpolation_family("Gentium Book Plus Italic", "Noto Sans Display Condensed Bold", 0.5),
             fontmeta.interpolation_family("Gentium Book Plus Italic", "Noto Sans Display Condensed Black", 0.5),
             fontmeta.random_family(7, 0.8), fontmeta.random_family(8, 0.8), fontmeta.random_family(7, 1.2)]
    assert names[0] == "DejaVu Sans x Serif 50" and names[5] == "Random 7"
    assert len(set(names)) == len(names), names
    for n in names:
        assert fontmeta.check_family(n) == n and len(n) <= fontmeta.DEFAULT_BUDGET, n
        assert not set(n) & set("-:,=\\()"), n  # fontconfig pattern syntax
    for bad in ("Few-shot (SVG)", "Random seed 7 T=0.8", "", "x" * 40):
        with pytest.raises(GlyphError):
            fontmeta.check_family(bad)


def test_a_reserved_font_name_is_never_the_default_family(tmp_path, dejavu_sans):
    src = _font(tmp_path, dejavu_sans, "rfn", "Gentle Sans", names={
        0: "Copyright 2020 The Gentle Project Authors, with Reserved Font Name \"Gentle\".", 13: OFL_TEXT})
    face = open_font(src)[0]

    class Refs:  # what design() hands family_name: the references' font and its info
        info, source, outlines = face.info(), face.metadata["full_name"], {}

    name = fontmeta.family_name(Refs, Refs.info)
    assert "Gentle" not in name and name.endswith("DVF") and fontmeta.check_family(name) == name
    plain = _font(tmp_path, dejavu_sans, "plain", "Plain Sans", names={13: OFL_TEXT})

    class Plain:
        info, source, outlines = open_font(plain)[0].info(), "Plain Sans Regular", {}

    assert fontmeta.family_name(Plain, Plain.info) == "Plain Sans DVF"


# ------------------------------------------------------------------ the output folder


def test_the_output_folder_is_checked_before_the_work(tmp_path):
    with pytest.raises(GlyphError, match="too long"):
        output.check_out(str(tmp_path / ("x" * 300)))
    with pytest.raises(GlyphError, match="too long"):
        output.check_out(str(tmp_path / ("x" * 240)))  # fits alone, not with the temporary name beside it
    with pytest.raises(GlyphError, match="cannot write"):
        output.check_out("/proc/dvf-out")
    free = __import__("shutil").disk_usage(str(tmp_path)).free
    saved = output.NEED_BYTES
    try:  # the real file system's free space, asked for more than it has
        output.NEED_BYTES = free + (1 << 40)
        with pytest.raises(GlyphError, match="free"):
            output.check_out(str(tmp_path / "out"))
    finally:
        output.NEED_BYTES = saved
    assert output.check_out(str(tmp_path / "out")) == str(tmp_path / "out")


def test_temporary_folders_of_killed_runs_are_removed_on_the_next_run(tmp_path):
    out = tmp_path / "font-out"
    script = ("import os, sys, tempfile, time\nfrom model.synthesis import output\n"
              "tempfile.mkdtemp(prefix=f'.{os.path.basename(sys.argv[1])}{output.TMP_TAG}{os.getpid()}-', "
              "dir=os.path.dirname(sys.argv[1]))\nprint('ready', flush=True)\ntime.sleep(60)\n")
    p = subprocess.Popen([sys.executable, "-c", script, str(out)], cwd=ROOT, stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "ready"
    live = [n for n in os.listdir(tmp_path) if ".tmp-" in n]
    assert len(live) == 1
    assert output.remove_stale(str(out)) == []  # its run is alive: kept
    os.kill(p.pid, signal.SIGKILL)
    p.wait()
    other = tmp_path / f".other{output.TMP_TAG}{p.pid}-x"  # another --out's folder: not ours to remove
    other.mkdir()
    removed = output.remove_stale(str(out))
    assert [os.path.basename(r) for r in removed] == live and other.exists()
    assert not [n for n in os.listdir(tmp_path) if n.startswith(".font-out")]


def test_font_tools_warnings_go_into_the_notes_not_to_stderr(tmp_path, dejavu_sans, capfd):
    src = build_cff_font(str(tmp_path / "old.otf"), dejavu_sans)
    font = TTFont(src)
    font["head"].created = 1  # a timestamp fontTools warns about when it reads the table
    font.save(src)
    notes = []
    with output.font_warnings(notes):
        TTFont(src)["head"].created
    assert any("timestamp" in n for n in notes), notes
    assert "timestamp" not in capfd.readouterr().err


def test_the_cli_names_a_generation_and_cleans_up_after_a_killed_run(tiny_checkpoint, tiny_nearest, dejavu_serif,
                                                                     tmp_path):
    """The whole command line on the tiny checkpoint: --family names the font, an interpolation
    and a random draw take their default names, a killed run's folder goes on the next run."""
    ckpt, smap = tiny_checkpoint
    common = ["--checkpoint", ckpt, "--style-map", smap, "--nearest", tiny_nearest, "--samples", "2", "--no-refine"]
    run = lambda *a: subprocess.run([sys.executable, "-m", "model.generate", *a, *common], cwd=ROOT,  # noqa: E731
                                    capture_output=True, text=True, timeout=600, env={**os.environ, "DVF_THREADS": "1"})
    out = tmp_path / "named"
    stale = tmp_path / f".named{output.TMP_TAG}999999-abcd"  # no process 999999: a killed run's
    stale.mkdir()
    r = run("few-shot", "--font", dejavu_serif, "--out", str(out), "--family", "My Serif")
    assert r.returncode == 0, r.stderr
    assert "Traceback" not in r.stderr and "WARNING" not in r.stderr
    tt = TTFont(str(out / "font.otf"))
    assert tt["name"].getDebugName(1) == "My Serif" and tt["name"].getDebugName(6) == "MySerif-Regular"
    assert not stale.exists()
    s = json.loads((out / "summary.json").read_text())
    assert any("killed" in n for n in s["notes"])
    prov = s["provenance"]
    assert prov["license"] and prov["copyright"].startswith("Copyright")
    assert tt["name"].getDebugName(0) == prov["copyright"] and tt["name"].getDebugName(13) == prov["license"]
    text = (out / "PROVENANCE.txt").read_text()
    assert "Glyph by glyph:" in text and "  A  DejaVu Serif" in text
    r = run("interpolate", "--a", "DejaVu Sans", "--b", "DejaVu Serif", "--t", "0.5", "--out", str(tmp_path / "i"))
    assert r.returncode == 0, r.stderr
    assert TTFont(str(tmp_path / "i" / "font.otf"))["name"].getDebugName(1).startswith(
        "DejaVu Sans x Serif 50")
    r = run("random", "--seed", "7", "--out", str(tmp_path / "r"))
    assert r.returncode == 0, r.stderr
    assert TTFont(str(tmp_path / "r" / "font.otf"))["name"].getDebugName(1).startswith("Random 7")


def test_borrowed_glyphs_name_their_font_copyright_and_licence(tiny_checkpoint, tiny_nearest, dejavu_dataset,
                                                               dejavu_serif, tmp_path):
    """The licence entries the pipeline passes in decide IDs 0, 13, 14 and PROVENANCE.txt: an
    OFL lender keeps the font OFL with the OFL notice; a GPL lender makes it private use."""
    from model.synthesis import pipeline
    from model.synthesis.studio import Studio

    studio = Studio(*tiny_checkpoint, nearest=tiny_nearest)
    refs = studio.references_from_font(dejavu_serif, "ABab")
    res = studio.generate(studio.encode(refs), refs, samples=2, refine=False, sources=("model", "nearest"))
    k = next(i for i, x in enumerate(res.pool["g"]) if x.source == "nearest")
    pipeline.choose(res, "g", k)
    lender = res.pool["g"][k].detail
    res.refs.info.license, res.refs.info.copyright = OFL_TEXT, "Copyright 2021 The Ref Project Authors"
    res.refs.info.license_url = "https://openfontlicense.org"
    ofl = L.entry(OFL_TEXT, "", "Copyright 2017 The Lender Project Authors")
    prov = fontmeta.provenance(res, {lender: ofl})
    assert prov["license"] == OFL_TEXT and prov["license_url"] == "https://openfontlicense.org"
    assert "Copyright 2021 The Ref Project Authors" in prov["copyright"]
    assert "Copyright 2017 The Lender Project Authors" in prov["copyright"]
    assert prov["glyphs"]["g"] == lender and prov["glyphs"]["A"] == refs.source
    gpl = L.entry(GPL_TEXT, "", "Copyright 2016 A Gpl Author")
    prov = fontmeta.provenance(res, {lender: gpl})
    assert prov["license_class"] == "none" and "private use" in prov["license"]
    assert any("does not allow" in n and lender in n for n in prov["notes"])
    text = fontmeta.provenance_text(prov, "Prov Test")
    assert "Copyright 2016 A Gpl Author" in text and GPL_TEXT in text and f"  g  {lender}" in text
    # the licence asset of the style map's own dataset: found for the map, whole texts; the DejaVu
    # fonts (Bitstream Vera) lend nothing by default, their slanted copies (OFL, tests/conftest.py) do
    asset_path = str(tmp_path / "font_licences.json")
    build_asset(dejavu_dataset, asset_path)
    asset = for_style_map(studio.style_map, asset_path)
    assert asset is not None and len(asset) == len(studio.style_map.meta)
    lent = fontmeta.licences(studio.style_map, res.pool, asset)
    assert lender in lent and lent[lender]["class"] == "OFL" and all(L.allowed(e) for e in lent.values())
    names = studio.style_map.names()
    vera = [n for n in names if n.startswith("DejaVu") and asset.get(n)["class"] == "Bitstream-Vera"]
    assert vera and any("Permission is hereby granted" in asset.get(n)["license"] for n in vera)  # kept whole
    mask = allowed_mask(studio.style_map, "ofl", asset)  # what a source may pass as among=
    assert mask.shape == (len(names),) and [bool(m) for m in mask] == [n.startswith("Slant") for n in names]
    assert allowed_mask(studio.style_map, "any", asset).all()
    near = studio.style_map.nearest(res.z, 3, among=mask)[0]
    assert len(near) and all(names[int(i)].startswith("Slant") for i in near)
    other = tmp_path / "other.json"
    other.write_text(json.dumps({"version": 1, "split": "train", "texts": [""], "fonts": [
        {"row": 0, "full_name": "Not On The Map", "class": "OFL", "license": 0}]}))
    assert for_style_map(studio.style_map, str(other)) is None  # another dataset's asset is refused


@pytest.mark.slow
@pytest.mark.parametrize("font", ["DejaVuSans.ttf", "DejaVuSerif-Bold.ttf", "DejaVuSansMono.ttf"])
def test_by_default_no_font_outside_the_policy_lends_a_glyph(font):
    """The shipped checkpoint, style map and outlines: from DejaVu references (DejaVu's own
    Bitstream Vera licence is outside the OFL policy, and DejaVu is in the library) every
    nearest-font candidate of the pool, every font the target was made of and every lender in
    the provenance is a font the policy allows; with ``licences="any"`` the closest font lends again."""
    studio = _shipped_studio()
    d = studio.design("few-shot", font=f"/usr/share/fonts/truetype/dejavu/{font}", chars="ABab")
    res = studio.make_font(d, replace(DEFAULTS, samples=4), refine=False)
    lenders = {x.detail for cands in res.pool.values() for x in cands if x.source == "nearest"}
    assert lenders and all(studio.library.may_lend(studio.style_map.find(n), "ofl") for n in lenders)
    assert all("DejaVu" not in n for n, _ in res.target[1:] if n != "retrieval-conditioned synthesis")
    prov = fontmeta.provenance(res)
    assert prov["borrowed"] and all(L.allowed(res.licences[r["font"]]) for r in prov["borrowed"])
    # under any licence the closest font lends, whatever its licence: here one the policy refuses
    anyone = studio.make_font(d, replace(DEFAULTS, samples=4, licences="any"), refine=False)
    first = anyone.closest[0][0]
    assert not studio.library.may_lend(studio.style_map.find(first), "ofl") and first not in lenders
    # the closest font's candidates, and the whole library's look-alike's beside them (``nearest_among``)
    borrowed = [studio.library.name(int(i)) for i in anyone.brief.borrowed(1)]
    assert borrowed[0] == first
    assert {x.detail for cands in anyone.pool.values() for x in cands if x.source == "nearest"} == set(borrowed)


_STUDIO = []


def _shipped_studio():
    if not _STUDIO:
        _STUDIO.append(Studio())
    return _STUDIO[0]
