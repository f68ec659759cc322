"""Accented letters as composites (``model.outline.composites``): a font of DejaVu Sans's drawn
glyphs (the 158 characters of GF Latin Core that are drawn) gets every one of GF Latin Core's
319 code points, judged by HarfBuzz shaping nine languages, by DejaVu's own accented letters
(its designers placed them), by the glyf table's composites, the UFO's components and anchors,
FontForge's validate and fontbakery's GF Latin Core coverage check; and the evaluation of the
glyphs beyond the letters (``model.report.nonletters``)."""
import json
import os
import subprocess
import sys

import numpy as np
import ots
import pytest
import ufoLib2
import uharfbuzz as hb
from fontTools.ttLib import TTFont

from model.outline import charset
from model.outline.composites import buildable
from model.outline.fontfiles import FILES, write_fonts
from model.outline.fonts import open_font
from model.outline.glyph import LINE, canonicalize, outline_from_drawable, render_outlines
from model.report import coverage, nonletters
from model.report.preview import sample_text
from model.report.outline_quality import fontforge_counts
from tests.conftest import find_font

COMPOSED = [c for c in charset.LATIN_CORE if charset.is_composite(c)]


@pytest.fixture(scope="module")
def core_font(tmp_path_factory, dejavu_sans):
    """DejaVu Sans's drawn glyphs only (no accented letter, no combining mark) in every format."""
    face = open_font(dejavu_sans)[0]
    chars = [c for c in charset.DRAWN if face.has(c)]
    assert len(chars) == len(charset.DRAWN)
    out = tmp_path_factory.mktemp("core")
    data = write_fonts(str(out), {c: face.outline(c) for c in chars}, {c: face.advance(c) for c in chars},
                       "Core Sans", face.info())
    return out, data


def _outlines(path, chars, advances_from=None):
    """Canvas outlines of ``chars`` read from a font, each placed by the advance of the same
    glyph in ``advances_from`` (so that two fonts' glyphs share their origin)."""
    tt = TTFont(str(path))
    other = TTFont(str(advances_from)) if advances_from else tt
    gs, cmap, upm = tt.getGlyphSet(), tt.getBestCmap(), tt["head"].unitsPerEm
    ocmap, oupm = other.getBestCmap(), other["head"].unitsPerEm
    out = []
    for c in chars:
        adv = other["hmtx"][ocmap[ord(c)]][0] * upm / oupm
        out.append(canonicalize(outline_from_drawable(gs[cmap[ord(c)]].draw, gs, upm, adv)))
    return out


def _shape(path, text):
    with open(path, "rb") as f:
        font = hb.Font(hb.Face(hb.Blob(f.read())))
    buf = hb.Buffer()
    buf.add_str(text)
    buf.guess_segment_properties()
    hb.shape(font, buf, {})
    names = [font.glyph_to_string(g.codepoint) for g in buf.glyph_infos]
    return names, [(p.x_advance, p.x_offset, p.y_offset) for p in buf.glyph_positions]


def test_the_drawn_glyphs_cover_gf_latin_core_and_set_nine_languages(core_font, tmp_path):
    out, _ = core_font
    for fmt in ("otf", "ttf", "woff2"):
        n, missing = coverage.covered(str(out / FILES[fmt]))
        assert (n, missing) == (319, []), fmt
        r = ots.sanitize(str(out / FILES[fmt]), str(tmp_path / f"clean.{fmt}"), capture_output=True, text=True)
        assert r.returncode == 0, (fmt, r.stderr)  # OTS: GSUB ccmp, GPOS mark/mkmk and the composites are clean
    for fmt in ("otf", "ttf"):
        assert coverage.shaped(str(out / FILES[fmt])) == {lang: "" for lang in coverage.PANGRAMS}, fmt
    broken = str(out / "missing.ttf")  # the judge itself: a font without ł sets Polish with a .notdef
    tt = TTFont(str(out / FILES["ttf"]))
    for table in tt["cmap"].tables:
        table.cmap.pop(0x142, None)
    tt.save(broken)
    assert coverage.shaped(broken)["Polish"] == "łł"  # łódź, Łąka keeps its Ł


def test_accents_sit_where_dejavus_designers_put_them(core_font, dejavu_sans):
    out, _ = core_font
    assert coverage.placement(str(out / FILES["ttf"])) == {}
    ours = render_outlines(_outlines(out / FILES["ttf"], COMPOSED, dejavu_sans), 128)
    theirs = render_outlines(_outlines(dejavu_sans, COMPOSED), 128)
    l1 = np.abs(ours - theirs).mean((1, 2))
    assert l1.mean() < 0.012 and l1.max() < 0.04, sorted(zip(l1.round(4), COMPOSED))[-5:]
    # the judge sees a misplaced accent: é's acute pushed down into the e
    tt = TTFont(str(out / FILES["ttf"]))
    tt["glyf"]["eacute"].components[1].y -= 200
    tt.save(str(out / "low.ttf"))
    assert set(coverage.placement(str(out / "low.ttf"))) == {"é"}


def test_accented_letters_are_components_in_the_ttf_and_the_ufo(core_font):
    out, data = core_font
    glyf = TTFont(str(out / FILES["ttf"]))["glyf"]
    assert [c.glyphName for c in glyf["eacute"].components] == ["e", "acutecomb"]
    assert [c.glyphName for c in glyf["Eacute"].components] == ["E", "acutecomb.case"]
    assert [c.glyphName for c in glyf["iacute"].components] == ["dotlessi", "acutecomb"]
    assert [c.glyphName for c in glyf[charset.glyph_name("ș")].components][0] == "s"
    assert all(glyf[charset.glyph_name(c)].isComposite() for c in COMPOSED)
    ufo = ufoLib2.Font.open(str(out / FILES["ufo"]))
    assert [c.baseGlyph for c in ufo["aring"].components] == ["a", "uni030A"]
    assert {a.name for a in ufo["a"].anchors} >= {"top", "ogonek"} and ufo["uni030A"].anchors[0].name == "_top"
    assert "feature mark" in ufo.features.text and "feature ccmp" in ufo.features.text
    # the CFF has no components: its accented letters are drawn, and draw what the TrueType's do
    otf_ink = render_outlines(_outlines(out / FILES["otf"], COMPOSED), 128)
    ttf_ink = render_outlines(_outlines(out / FILES["ttf"], COMPOSED), 128)
    assert np.abs(otf_ink - ttf_ink).mean((1, 2)).max() < 0.01


def test_decomposed_text_takes_the_marks_the_composites_have(core_font):
    """Text typed as base + combining mark, in a font whose cmap lacks the precomposed letter
    (so that HarfBuzz cannot compose it), gets the mark where the composite has it: ccmp picks
    ı and the capital's .case mark, mark places it, mkmk stacks a second."""
    out, _ = core_font
    ttf = str(out / FILES["ttf"])
    tt = TTFont(ttf)
    glyf, hmtx = tt["glyf"], tt["hmtx"]
    cases = (("e\u0301", "é"), ("E\u0301", "É"), ("i\u0301", "í"), ("a\u0328", "ą"), ("c\u0327", "ç"),
             ("u\u030a", "ů"), ("S\u0326", "Ș"))
    for table in tt["cmap"].tables:
        for _, c in cases:
            table.cmap.pop(ord(c), None)
    tt.save(str(out / "decomposed.ttf"))
    for text, char in cases:
        names, pos = _shape(str(out / "decomposed.ttf"), text)
        base, mark = glyf[charset.glyph_name(char)].components
        assert names == [base.glyphName, mark.glyphName], text
        assert (hmtx[base.glyphName][0] + pos[1][1], pos[1][2]) == (mark.x, mark.y), (text, pos)
    names, pos = _shape(ttf, "x\u0308\u0301")  # the acute stacked on the dieresis (mkmk)
    assert names == ["x", "uni0308", "acutecomb"] and pos[2][2] > pos[1][2] + 100, pos


def test_accented_letters_kern_as_their_bases(core_font):
    out, data = core_font
    otf = str(out / FILES["otf"])
    kern = lambda text: sum(p[0] for p in _shape(otf, text)[1])  # noqa: E731
    for pair, base in (("Té", "Te"), ("Vá", "Va"), ("Ŕa", "Ra"), ("ŤŮ", "TU")):
        assert kern(pair) - data.advances[charset.glyph_name(pair[1])] == \
            kern(base) - data.advances[charset.glyph_name(base[1])], pair
    assert kern("Te") < data.advances["T"] + data.advances["e"]  # and the bases are kerned
    ufo = ufoLib2.Font.open(str(out / FILES["ufo"]))
    assert any({"e", "eacute", "egrave", "ecaron"} <= set(g) for g in ufo.groups.values())


def test_fontforge_validates_the_composites_and_a_monospace_font_keeps_its_cell(core_font, tmp_path):
    out, _ = core_font
    for fmt in ("otf", "ttf"):
        counts = fontforge_counts(str(out / FILES[fmt]))
        assert counts and counts["glyphs"] > 150, counts
        assert counts["self_intersecting"] == counts["wrong_direction"] == counts["missing_extrema"] == 0, (fmt, counts)
    mono = open_font(find_font("DejaVuSansMono.ttf"))[0]
    chars = [c for c in charset.DRAWN if mono.has(c)]
    write_fonts(str(tmp_path), {c: mono.outline(c) for c in chars}, {c: mono.advance(c) for c in chars},
                "Core Mono", mono.info())
    tt = TTFont(str(tmp_path / FILES["ttf"]))
    undrawn = [c for c in charset.LATIN_CORE if c not in chars and not charset.is_composite(c)
               and c not in charset.COMBINING and c not in " \xa0"]
    # ď's apostrophe fits the cell once the d moves into its side bearing, hanging over its edge
    # as little as DejaVu Sans Mono's own ď does: every composite made, every accent on its base
    assert coverage.covered(str(tmp_path / FILES["ttf"]))[1] == sorted(undrawn)
    assert coverage.placement(str(tmp_path / FILES["ttf"])) == {}
    assert len({tt["hmtx"][g][0] for g in tt.getGlyphOrder()}) == 1
    cmap, glyf, upm = tt.getBestCmap(), tt["glyf"], tt["head"].unitsPerEm
    for c in "ďľť":
        g = glyf[cmap[ord(c)]]
        g.recalcBounds(glyf)
        (base, dx, _), (mark, _, _) = [(k.glyphName, k.x, k.y) for k in g.components]
        assert mark == "caroncomb.alt" and dx <= 0, (c, base, dx, mark)
        assert g.xMax <= tt["hmtx"][cmap[ord(c)]][0] + 0.08 * upm, (c, g.xMax)


def test_a_monospace_cell_with_no_room_for_the_apostrophe_takes_the_caron_above(tmp_path):
    """A monospace font whose apostrophe is too wide to stand beside the d's stem in the cell
    gets ď ľ ť Ľ with the caron above (Ď with them), rather than neither."""
    mono = open_font(find_font("DejaVuSansMono.ttf"))[0]
    chars = [c for c in charset.DRAWN if mono.has(c)]
    outlines = {c: mono.outline(c) for c in chars}
    wide = [(((x - 0.5) * 4 + 0.5, y), [(k, *[None if p is None else ((p[0] - 0.5) * 4 + 0.5, p[1]) for p in pts])
                                      for k, *pts in segs]) for (x, y), segs in outlines["\u2019"]]
    outlines["\u2019"] = outlines[","] = outlines["'"] = wide  # four times as wide about the cell's middle
    write_fonts(str(tmp_path), outlines, {c: mono.advance(c) for c in chars}, "Wide Mono", mono.info())
    path = str(tmp_path / FILES["ttf"])
    tt = TTFont(path)
    cmap, glyf = tt.getBestCmap(), tt["glyf"]
    for c in "ďľťĽĎ":
        marks = [k.glyphName for k in glyf[cmap[ord(c)]].components][1:]
        assert marks == ["uni030C.case" if c.isupper() else "uni030C"], (c, marks)
    assert "ď" not in coverage.covered(path)[1] and coverage.placement(path) == {}


@pytest.mark.slow
def test_fontbakery_finds_gf_latin_core_covered(core_font, tmp_path):
    out, _ = core_font
    report = tmp_path / "gf.json"
    subprocess.run([sys.executable, "-m", "fontbakery", "check-googlefonts", "-c", "glyph_coverage", "--json",
                    str(report), str(out / FILES["ttf"])], capture_output=True, text=True, timeout=600)
    results = {c["key"][1]: c["result"] for s in json.loads(report.read_text())["sections"] for c in s["checks"]}
    assert results == {"<FontBakeryCheck:googlefonts/glyph_coverage>": "PASS"}, results


def test_glyphs_beyond_the_letters_are_judged_against_the_fonts_that_draw_them(dejavu_dataset):
    """The evaluation's non-letter L1 per group: a font's own glyphs score 0, a digit drawn as
    another digit does not, and DejaVu Sans as the floor is 0 on DejaVu Sans only."""
    beyond = nonletters.NonLetters(dejavu_dataset, "train", charset.FULL)
    paths = [os.path.basename(f["path"]) for f in beyond.split.fonts]
    serif, sans = paths.index("DejaVuSerif.ttf"), paths.index("DejaVuSans.ttf")
    own = beyond.truth(serif)
    assert set(own) == set(charset.DIGITS + charset.PUNCTUATION)
    beyond.add(serif, own)
    t = beyond.table()
    assert set(t["pool"]) == {"digits", "punctuation"} and all(v["l1"] == 0 for v in t["pool"].values())
    assert t["pool"]["digits"]["glyphs"] == 10 and t["DejaVu Sans"]["digits"]["l1"] > 0.005
    wrong = dict(own, **{"1": own["7"]})
    again = nonletters.NonLetters(dejavu_dataset, "train", charset.FULL)
    again.add(serif, wrong)
    again.add(sans, again.truth(sans))
    t = again.table()
    assert t["pool"]["digits"]["l1"] > 0.001 and t["pool"]["digits"]["glyphs"] == 20
    assert t["DejaVu Sans"]["digits"]["l1"] < beyond.table()["DejaVu Sans"]["digits"]["l1"]  # half its fonts are itself
    md = "\n".join(nonletters.markdown(t, []))
    assert "| digits |" in md and "DejaVu Sans" in md
    # a character few training fonts draw is reported alone: "1" (drawn wrong once, right once) is
    rare = again.rare({"1": 0.2, "7": 0.9})
    assert list(rare) == ["1"] and rare["1"]["fonts"] == 2 and rare["1"]["share"] == 0.2
    assert rare["1"]["l1"] == pytest.approx(np.mean(again.by_char["1"])) and rare["1"]["l1"] > 0.001
    assert "1 0.0" in "\n".join(nonletters.markdown(t, [], rare)) and "20% of the training fonts" in \
        "\n".join(nonletters.markdown(t, [], rare))


def test_what_a_character_set_can_set_is_what_its_fonts_map(core_font, dejavu_sans, tmp_path):
    """``buildable`` (the tester's first text comes from it) says what the written fonts map,
    for the letters, the 75 characters and the drawn set."""
    out, _ = core_font
    assert set(buildable(charset.DRAWN)) == {chr(u) for u in TTFont(str(out / FILES["ttf"])).getBestCmap()}
    face = open_font(dejavu_sans)[0]
    for name, chars in (("letters", charset.LETTERS), ("full", charset.FULL)):
        write_fonts(str(tmp_path), {c: face.outline(c) for c in chars}, {c: face.advance(c) for c in chars}, name)
        assert set(buildable(chars)) == {chr(u) for u in TTFont(str(tmp_path / FILES["ttf"])).getBestCmap()}, name
    assert sample_text(charset.FULL).endswith("lazy dog")  # no accent drawn: no sentence with one
    text = sample_text(charset.DRAWN)
    assert "zwölf" in text and "cœur" in text
    assert coverage.shaped(str(out / FILES["ttf"]), {"sample": text.replace("\n", " ")}) == {"sample": ""}


def test_fontforge_opens_the_ufo_with_its_composites_intact(core_font, tmp_path):
    out, _ = core_font
    script = tmp_path / "refs.py"
    script.write_text("import fontforge, sys, json\nf = fontforge.open(sys.argv[1])\n"
                      "print(json.dumps({n: [[r[0], list(r[1])[4:]] for r in f[n].references] + [len(f[n].foreground)]"
                      " for n in ('eacute', 'Aogonek', 'uni0219', 'iacute')}))\n")
    r = subprocess.run(["fontforge", "-quiet", "-lang=py", "-script", str(script), str(out / FILES["ufo"])],
                       capture_output=True, text=True, timeout=300)
    got = json.loads(r.stdout.strip().splitlines()[-1])
    glyf = TTFont(str(out / FILES["ttf"]))["glyf"]
    for n, refs in got.items():  # the components, where the TrueType has them, and no outline of its own
        want = [[c.glyphName, [c.x, c.y]] for c in glyf[n].components]
        assert refs[:-1] == want and refs[-1] == 0, (n, refs, want)


def test_a_small_cedilla_and_ogonek_still_hang_below_the_baseline(dejavu_sans, tmp_path):
    """A design whose ¸ and ˛ are small (a model's first draws are): they tuck into the base at
    most half their height, so every one still reaches under the baseline."""
    face = open_font(dejavu_sans)[0]
    outlines = {c: face.outline(c) for c in charset.DRAWN}
    for c in "\u00b8\u02db":  # shrunk to a fifth about the canvas's middle
        outlines[c] = [(tuple(0.5 + 0.2 * (v - 0.5) for v in start),
                        [tuple(tuple(0.5 + 0.2 * (v - 0.5) for v in p) if isinstance(p, tuple) else p for p in seg)
                         for seg in segs]) for start, segs in outlines[c]]
    write_fonts(str(tmp_path), outlines, {c: face.advance(c) for c in charset.DRAWN}, "Small Marks")
    assert coverage.placement(str(tmp_path / FILES["ttf"])) == {}


def test_an_ogonek_hangs_from_its_head_not_from_the_middle_of_its_ink(tmp_path, dejavu_sans):
    """A small ogonek drawn as a tick (its joint the top of a long stroke at the right, its
    tail low at the left, the whole mark within the em band an anchor is read from) is placed
    by its head: the head's middle under the base, as the evaluation's placement check asks."""
    face = open_font(dejavu_sans)[0]
    chars = [c for c in charset.DRAWN if face.has(c)]
    outlines = {c: face.outline(c) for c in chars}
    x0, x1, top, low = 0.42, 0.58, 0.75, 0.84  # canvas units, y down: a mark under the baseline (0.75)
    w, h = x1 - x0, low - top
    tick = [(x0, top + 0.45 * h), (x0 + 0.3 * w, low), (x1, top), (x1 - 0.15 * w, top),
            (x0 + 0.3 * w, low - 0.35 * h), (x0 + 0.12 * w, top + 0.4 * h)]
    outlines["\u02db"] = canonicalize([(tick[0], [(LINE, None, None, p) for p in tick[1:] + tick[:1]])])
    write_fonts(str(tmp_path), outlines, {c: face.advance(c) for c in chars}, "Tick Sans", face.info())
    wrong = coverage.placement(str(tmp_path / FILES["ttf"]))
    assert not any(c in wrong for c in "ĄąĘęĮįŲų"), wrong


def test_a_cedilla_hangs_below_the_baseline_under_a_letter_that_floats_above_it(tmp_path, dejavu_sans):
    """A drawn s whose bottom sits above the baseline (a generated glyph drawn small and high)
    still gets its cedilla under the baseline, where the text line puts it."""
    face = open_font(dejavu_sans)[0]
    chars = [c for c in charset.DRAWN if face.has(c)]
    outlines = {c: face.outline(c) for c in chars}
    outlines["s"] = [((x, y - 0.2), [(k, *[None if p is None else (p[0], p[1] - 0.2) for p in pts])
                                       for k, *pts in segs]) for (x, y), segs in outlines["s"]]  # 0.2 em up
    write_fonts(str(tmp_path), outlines, {c: face.advance(c) for c in chars}, "Float Sans", face.info())
    wrong = coverage.placement(str(tmp_path / FILES["ttf"]))
    assert "ş" not in wrong and "Ş" not in wrong, wrong
