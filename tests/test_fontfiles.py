"""The font files a user installs and ships: OTF, TTF, WOFF2 and UFO from one layout, judged
by tools nobody here wrote — OTS (opentype-sanitizer), fontbakery's universal profile,
HarfBuzz shaping the kerning, ufoLib2 and FontForge opening the UFO — and the metrics,
weight, monospace, names and provenance carried from the references."""
import json
import os
import subprocess
import sys
import zipfile

import numpy as np
import ots
import pytest
import ufoLib2
import uharfbuzz as hb
from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.svgPathPen import SVGPathPen
from fontTools.pens.transformPen import TransformPen
from fontTools.ttLib import TTFont

from app import html as app_html
from model.outline import fontinfo
from model.outline.charset import FULL, glyph_name
from model.outline.fontfiles import EM_SVG_DIR, FILES, write_fonts
from model.outline.fonts import open_font
from model.outline.glyph import canvas_transform, path_data, render, svg_document
from model.report import spacing
from model.report.preview import bundle
from model.synthesis import pipeline
from model.synthesis.studio import Studio, options
from tests.conftest import find_font

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.fixture(scope="module")
def dejavu_fonts(tmp_path_factory, dejavu_sans):
    """DejaVu Sans's own outlines and metrics written in every format, without its kerning."""
    face = open_font(dejavu_sans)[0]
    chars = [c for c in FULL if face.has(c)]
    out = tmp_path_factory.mktemp("fonts")
    data = write_fonts(str(out), {c: face.outline(c) for c in chars}, {c: face.advance(c) for c in chars},
                       "Roundtrip Sans", face.info(), {"description": "test", "license": "test licence"})
    return out, data, face


def _fontbakery(path, tmp_path) -> dict:
    """{check id: result} of fontbakery's universal profile (fontdata_namecheck needs the internet)."""
    report = tmp_path / f"fb-{os.path.basename(path)}.json"
    subprocess.run([sys.executable, "-m", "fontbakery", "check-universal", "-x", "fontdata_namecheck", "--json",
                    str(report), str(path)], capture_output=True, text=True, timeout=600)
    d = json.loads(report.read_text())
    return {c["key"][1].split(":", 1)[1].rstrip(">"): c["result"] for s in d["sections"] for c in s["checks"]}


def _bad(results: dict) -> dict:
    return {k: v for k, v in results.items() if v in ("FAIL", "ERROR") or (v == "WARN" and "kerning" in k)}


def _render(font_path, chars, size=128):
    """The font's own glyphs (fontTools' SVGPathPen) on the canvas."""
    tt = TTFont(str(font_path))
    gs, cmap, upm = tt.getGlyphSet(), tt.getBestCmap(), tt["head"].unitsPerEm
    paths = []
    for c in chars:
        pen = SVGPathPen(gs)
        name = cmap[ord(c)]
        gs[name].draw(TransformPen(pen, canvas_transform(upm, tt["hmtx"][name][0])))
        paths.append(pen.getCommands())
    return render(paths, size)


def _kern(path, pair) -> int:
    with open(path, "rb") as f:
        font = hb.Font(hb.Face(hb.Blob(f.read())))
    advances = []
    for feats in ({"kern": False}, {"kern": True}):
        buf = hb.Buffer()
        buf.add_str(pair)
        buf.guess_segment_properties()
        hb.shape(font, buf, feats)
        advances.append(buf.glyph_positions[0].x_advance)
    return advances[1] - advances[0]


def test_every_format_is_ots_clean_and_draws_the_same_glyphs(dejavu_fonts, tmp_path):
    out, _, face = dejavu_fonts
    for fmt in ("otf", "ttf", "woff2"):
        r = ots.sanitize(str(out / FILES[fmt]), str(tmp_path / f"clean.{fmt}"), capture_output=True, text=True)
        assert r.returncode == 0, (fmt, r.stderr)
    chars = "AQRagx&0?"
    want = render([face.direct_svg_path(c) for c in chars], 128)
    for fmt in ("otf", "ttf"):
        got = _render(out / FILES[fmt], chars)
        assert np.abs(got - want).mean((1, 2)).max() < 0.01, fmt  # rounding and cu2qu only
    woff2, ttf = TTFont(str(out / FILES["woff2"])), TTFont(str(out / FILES["ttf"]))
    assert woff2.flavor == "woff2" and woff2.getBestCmap() == ttf.getBestCmap()
    assert "CFF " in TTFont(str(out / FILES["otf"])) and "glyf" in ttf


@pytest.mark.slow
def test_fontbakery_universal_finds_no_fail_no_error_no_kerning_warning(dejavu_fonts, tmp_path):
    out, _, _ = dejavu_fonts
    for fmt in ("otf", "ttf"):
        results = _fontbakery(out / FILES[fmt], tmp_path)
        assert len(results) > 100 and _bad(results) == {}, (fmt, _bad(results))
        assert results["gpos_kerning_info"] == "PASS" and results["no_mac_entries"] == "PASS"
        assert results["whitespace_glyphs"] == "PASS" and results["opentype/code_pages"] == "PASS"


def test_ufo_round_trips_and_opens_in_fontforge(dejavu_fonts, tmp_path):
    out, data, face = dejavu_fonts
    ufo = ufoLib2.Font.open(str(out / FILES["ufo"]))
    assert ufo.info.familyName == "Roundtrip Sans" and ufo.info.unitsPerEm == 1000
    assert (ufo.info.ascender, ufo.info.descender) == data.line[:2] and ufo.info.capHeight == data.cap_height
    otf = TTFont(str(out / FILES["otf"]))
    for c in "AQg0&":
        g = ufo[glyph_name(c)]
        assert g.unicodes == [ord(c)] and g.width == otf["hmtx"][glyph_name(c)][0]
    # the UFO's outlines draw the OTF's glyphs (a UFO written back by ufo2ft-less fontTools: via pens)
    paths = []
    for c in "AQg0&":
        pen = SVGPathPen(ufo)
        ufo[glyph_name(c)].draw(TransformPen(pen, canvas_transform(1000, ufo[glyph_name(c)].width)))
        paths.append(pen.getCommands())
    assert np.abs(render(paths, 128) - _render(out / FILES["otf"], "AQg0&")).mean() < 1e-3
    # the kerning: groups and class pairs giving what HarfBuzz reads from the OTF's GPOS
    groups = {g: set(m) for g, m in ufo.groups.items()}
    checked = 0
    for (left, right), value in list(ufo.kerning.items())[:40]:
        a = next(iter(sorted(groups[left]))); b = next(iter(sorted(groups[right])))
        ca = next(c for c in FULL if glyph_name(c) == a); cb = next(c for c in FULL if glyph_name(c) == b)
        assert _kern(str(out / FILES["otf"]), ca + cb) == value, (ca, cb)
        checked += 1
    assert checked >= 20
    script = tmp_path / "open.py"
    script.write_text("import fontforge, sys\nf = fontforge.open(sys.argv[1])\n"
                      "print(f.familyname, sum(1 for g in f.glyphs() if g.isWorthOutputting()), f.em)\n")
    r = subprocess.run(["fontforge", "-quiet", "-lang=py", "-script", str(script), str(out / FILES["ufo"])],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-400:]
    family, count, em = r.stdout.split()[-3:] if len(r.stdout.split()) >= 3 else ("", 0, 0)
    assert int(count) >= len(data.order) and int(em) == 1000


def test_kerning_is_class_based_and_brings_pairs_to_the_designer_gaps(dejavu_fonts, dejavu_sans):
    out, data, _ = dejavu_fonts
    otf = str(out / FILES["otf"])
    assert _kern(otf, "AV") < -20 and _kern(otf, "To") < -40 and _kern(otf, "HH") == 0
    gpos = TTFont(otf)["GPOS"].table
    formats = {st.Format for lk in gpos.LookupList.Lookup for st in lk.SubTable if lk.LookupType == 2}
    assert formats == {2}  # class pairs
    r = spacing.compare(dejavu_sans, otf)  # DejaVu's own kerning is the designer's
    assert r["pairs"] >= 40 and r["kerned"] < 0.75 * r["unkerned"], r


def test_names_metrics_whitespace_and_no_mac_records(dejavu_fonts, dejavu_sans):
    out, data, face = dejavu_fonts
    tt = TTFont(str(out / FILES["otf"]))
    assert {n.platformID for n in tt["name"].names} == {3}
    cmap = tt.getBestCmap()
    assert cmap[0xA0] == "uni00A0" and tt["hmtx"]["uni00A0"] == tt["hmtx"]["space"]
    src = TTFont(dejavu_sans)
    line = lambda f: (f["hhea"].ascent - f["hhea"].descent + f["hhea"].lineGap) / f["head"].unitsPerEm  # noqa: E731
    assert abs(line(tt) / line(src) - 1) < 0.01
    assert tt["OS/2"].fsSelection & (1 << 7) and tt["OS/2"].ulCodePageRange1 & 1  # Latin 1
    assert tt["OS/2"].ulUnicodeRange1 & 1  # Basic Latin
    assert tt["name"].getDebugName(13) == "test licence" and tt["name"].getDebugName(3).endswith(data.unique)
    assert tt["post"].underlineThickness > 0 and tt["OS/2"].yStrikeoutSize > 0 and "STAT" in tt
    (out.parent / "other").mkdir(exist_ok=True)
    other = write_fonts(str(out.parent / "other"), {"A": face.outline("B")}, {"A": 0.7}, "Roundtrip Sans")
    assert other.unique != data.unique  # one unique ID per distinct generation


@pytest.mark.parametrize("weight,italic,family,style,typo", [
    (400, False, "F", "Regular", None), (700, True, "F", "Bold Italic", None),
    (800, True, "F ExtraBold", "Italic", "ExtraBold Italic"), (300, False, "F Light", "Regular", "Light")])
def test_style_names_follow_weight_and_slope(tmp_path, dejavu_sans, weight, italic, family, style, typo):
    face = open_font(dejavu_sans)[0]
    info = fontinfo.FontInfo(weight_class=weight, italic=italic, italic_angle=-12.0 if italic else 0.0)
    write_fonts(str(tmp_path), {c: face.outline(c) for c in "Hn"}, {c: face.advance(c) for c in "Hn"}, "F", info)
    tt = TTFont(str(tmp_path / FILES["otf"]))
    names = tt["name"]
    assert (names.getDebugName(1), names.getDebugName(2), names.getDebugName(17)) == (family, style, typo)
    assert tt["OS/2"].usWeightClass == weight and bool(tt["OS/2"].fsSelection & 1) == italic
    assert bool(tt["OS/2"].fsSelection & (1 << 5)) == (weight == 700) == bool(tt["head"].macStyle & 1)
    assert bool(tt["OS/2"].fsSelection & (1 << 6)) == (weight != 700 and not italic)
    assert tt["post"].italicAngle == (-12.0 if italic else 0.0) and (tt["hhea"].caretSlopeRun > 0) == italic


def _generate(studio, font, tmp_path, name):
    refs = studio.references_from_font(font, "ABab")
    res = studio.generate(studio.encode(refs), refs, samples=2, refine=False)
    out = tmp_path / name
    studio.write(res, str(out), studio.design("few-shot", font=font).name)
    return res, out


@pytest.mark.slow
def test_weight_monospace_and_line_height_follow_a_bold_monospace_reference(tiny_checkpoint, tiny_nearest,
                                                                            tmp_path):
    src = find_font("DejaVuSansMono-Bold.ttf")
    studio = Studio(*tiny_checkpoint, nearest=tiny_nearest)
    res, out = _generate(studio, src, tmp_path, "mono")
    tt = TTFont(str(out / "font.otf"))
    os2, names = tt["OS/2"], tt["name"]
    assert os2.usWeightClass == 700 and os2.fsSelection & (1 << 5) and names.getDebugName(2) == "Bold"
    assert names.getDebugName(1) == "DejaVu Sans Mono DVF"
    assert tt["post"].isFixedPitch == 1 and os2.panose.bProportion == 9
    widths = {tt["hmtx"][g][0] for g in tt.getGlyphOrder()}
    assert len(widths) == 1, widths
    source = TTFont(src)
    assert widths == {round(source["hmtx"]["A"][0] * 1000 / source["head"].unitsPerEm)}
    gs, cell = tt.getGlyphSet(), next(iter(widths))
    for g in tt.getGlyphOrder():
        b = BoundsPen(gs)
        gs[g].draw(b)
        if b.bounds:
            assert b.bounds[0] >= 0 and b.bounds[2] <= cell, g  # no ink outside its cell
    line = lambda f: (f["hhea"].ascent - f["hhea"].descent + f["hhea"].lineGap) / f["head"].unitsPerEm  # noqa: E731
    assert abs(line(tt) / line(source) - 1) < 0.10
    kern = [fr for fr in tt["GPOS"].table.FeatureList.FeatureRecord if fr.FeatureTag == "kern"] if "GPOS" in tt else []
    assert kern == []  # a monospace font is not kerned: its cells are its spacing (GPOS only places marks)
    results = _fontbakery(out / "font.ttf", tmp_path)
    assert _bad(results) == {}, _bad(results)
    s = json.loads((out / "summary.json").read_text())
    assert s["metrics"]["monospace"] and s["metrics"]["weight_class"] == 700
    assert sorted(os.listdir(out)) == sorted(["PROVENANCE.txt", "font.otf", "font.ttf", "font.ufo", "font.woff2",
                                              "raw", "summary.json", "svg", "svg-em"])


@pytest.mark.slow
def test_provenance_names_the_fonts_that_lent_glyphs(tiny_checkpoint, tiny_nearest, dejavu_serif, tmp_path):
    studio = Studio(*tiny_checkpoint, nearest=tiny_nearest)
    refs = studio.references_from_font(dejavu_serif, "ABab")
    res = studio.generate(studio.encode(refs), refs, samples=2, refine=False, sources=("model", "nearest"))
    for c, i in res.choice.items():  # no glyph of a training font: the page names no lender
        if res.pool[c][i].source == "nearest":
            pipeline.choose(res, c, next(j for j, x in enumerate(res.pool[c]) if x.source == "model"))
    assert "come from" not in app_html.info("Prov Test", "test", res)
    # the references kept as given are DejaVu Serif's own: the font is under its Vera licence, and says so
    assert any("Bitstream Vera" in n for n in pipeline.fontmeta.provenance(res)["notes"])
    k = next(i for i, x in enumerate(res.pool["g"]) if x.source == "nearest")
    pipeline.choose(res, "g", k)
    lender = res.pool["g"][k].detail
    page = app_html.info("Prov Test", "test", res)
    assert "Licence notice" in page and lender in page  # the app warns once a borrowed glyph is chosen
    out = tmp_path / "prov"
    studio.write(res, str(out), "Prov Test")
    text = (out / "PROVENANCE.txt").read_text()
    assert lender in text and "ABab" in text and "DejaVu Serif" in text and f"  g  {lender}" in text
    tt = TTFont(str(out / "font.otf"))
    assert "Bitstream" in tt["name"].getDebugName(0) and "Bitstream" in tt["name"].getDebugName(13)
    assert "\n" not in tt["name"].getDebugName(13)  # the whole licence, on one line (no line breaks in names)
    s = json.loads((out / "summary.json").read_text())
    assert any(r["font"] == lender and "g" in r["chars"] for r in s["provenance"]["borrowed"])
    assert any("licence" in n and lender in n for n in pipeline.fontmeta.provenance(res)["notes"])


@pytest.mark.slow
def test_svg_references_take_the_nearest_fonts_metrics(tiny_checkpoint, tiny_nearest, dejavu_sans, tmp_path):
    face = open_font(dejavu_sans)[0]
    files = []
    for c in "ABab":
        p = tmp_path / f"{c}{'_' if c.isupper() else ''}.svg"
        p.write_text(svg_document(path_data(face.outline(c))))
        files.append(str(p))
    studio = Studio(*tiny_checkpoint, nearest=tiny_nearest)
    d = studio.design("few-shot", svg=files)
    res = studio.make_font(d, options(samples=2), refine=False)
    assert res.info.source.startswith("the 5 nearest training fonts") and res.info.ascender > 0.7
    out = tmp_path / "svgout"
    studio.write(res, str(out), d.name)
    tt = TTFont(str(out / "font.otf"))
    asc = res.info.typo_ascender if res.info.use_typo_metrics else res.info.ascender
    assert abs(tt["hhea"].ascent - round(asc * 1000)) <= 1 + 500 * res.info.line_gap


@pytest.mark.slow
def test_the_app_zip_holds_every_format(tiny_checkpoint, tiny_nearest, dejavu_sans, tmp_path):
    studio = Studio(*tiny_checkpoint, nearest=tiny_nearest)
    refs = studio.references_from_font(dejavu_sans, "ABab")
    res = studio.generate(studio.encode(refs), refs, samples=2, refine=False)
    bundle(studio, res, str(tmp_path / "f.zip"), "Zip Test")
    names = zipfile.ZipFile(tmp_path / "f.zip").namelist()
    for fn in ("font.otf", "font.ttf", "font.woff2", "PROVENANCE.txt", "summary.json", "contact_sheet.png",
               "font.ufo/metainfo.plist", "font.ufo/fontinfo.plist", "font.ufo/kerning.plist",
               "font.ufo/glyphs/contents.plist", "svg/A_.svg", "raw/a.svg"):
        assert fn in names, fn


def test_em_box_svgs_import_into_fontforge_at_their_size_on_the_baseline(dejavu_fonts, tmp_path):
    """svg-em/: FontForge's File > Import (importOutlines) of each file into a new 1000-unit
    font gives the glyph the font file holds, to the unit."""
    out, _, _ = dejavu_fonts
    script = tmp_path / "imp.py"
    script.write_text(
        "import fontforge, sys, json\n"
        "src = fontforge.open(sys.argv[1]); f = fontforge.font(); f.em = 1000\n"
        "out = {}\n"
        "for name, fn in (('A', 'A_.svg'), ('g', 'g.svg'), ('p', 'p.svg'), ('zero', 'zero.svg'), ('Q', 'Q_.svg')):\n"
        "    g = f.createChar(-1, name); g.importOutlines(sys.argv[2] + '/' + fn)\n"
        "    out[name] = [list(g.boundingBox()), list(src[name].boundingBox())]\n"
        "print(json.dumps(out))\n")
    r = subprocess.run(["fontforge", "-quiet", "-lang=py", "-script", str(script), str(out / FILES["otf"]),
                        str(out / EM_SVG_DIR)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-400:]
    boxes = json.loads(r.stdout.strip().splitlines()[-1])
    for name, (imported, font) in boxes.items():
        assert np.abs(np.subtract(imported, font)).max() <= 1.0, (name, imported, font)
