"""The candidate pool: model samples, nearest training fonts, the traced image; selection,
switching, the outline asset, and the summary that records where each glyph came from."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from model.outline.charset import FULL, LETTERS
from model.outline.glyph import CHARS, CURVE, LINE, GlyphTensor, command_count, decode, path_data, render
from model.synthesis import pipeline

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.fixture(scope="module")
def studio(tiny_checkpoint, tiny_nearest):
    from model.synthesis.studio import Studio

    ckpt, smap = tiny_checkpoint
    return Studio(ckpt, smap, nearest=tiny_nearest)


def rectangle_image(size=256):
    img = np.zeros((size, size), np.float32)
    img[40:200, 60:180] = 1.0
    return img


def test_traced_rectangle_is_four_lines():
    from model.synthesis.trace import simplify, trace

    traced = trace(rectangle_image())
    simple = simplify(traced, budget=12)
    assert len(simple) == 1
    start, segs = simple[0]
    assert [k for k, *_ in segs] == [LINE] * 4
    corners = {start} | {s[3] for s in segs}
    xs, ys = sorted({round(x * 256) for x, _ in corners}), sorted({round(y * 256) for _, y in corners})
    assert xs == [60, 180] and ys == [40, 200]


def test_simplify_meets_the_budget_and_keeps_the_shape(dejavu_serif):
    from model.outline.fonts import open_font
    from model.synthesis.trace import simplify, trace

    face = open_font(dejavu_serif)[0]
    for c in "Sag":
        truth = face.outline(c)
        img = render([path_data(truth)], 256)[0]
        traced = trace(img)
        budget = command_count(truth)
        simple = simplify(traced, budget)
        assert command_count(simple) <= budget < command_count(traced)
        got = render([path_data(simple)], 256)[0]
        assert np.abs(got - img).mean() < 0.01, c
        assert any(s[0] == CURVE for _, segs in simple for s in segs)


@pytest.mark.slow
def test_outline_asset_decodes_the_dataset(dejavu_dataset, tiny_nearest):
    from model.data.dataset import load_split
    from model.report.evaluate import font_outlines
    from model.data.nearest import NearestOutlines

    asset = NearestOutlines.load(tiny_nearest)
    train = load_split(dejavu_dataset, "train")
    assert len(asset) == len(train)
    for row in range(len(train)):
        truth = font_outlines(train, row)
        a = render([path_data(truth[c]) for c in CHARS], 128)
        b = render([path_data(asset.outline(row, c)) for c in CHARS], 128)
        assert np.abs(a - b).mean() < 1e-3
        assert list(asset.counts(row, CHARS)) == [command_count(truth[c]) for c in CHARS]


@pytest.mark.slow
def test_pool_is_never_worse_than_the_best_single_source(studio, dejavu_serif):
    refs = studio.references_from_font(dejavu_serif, "ABab")
    z = studio.encode(refs)
    # every glyph competes here, by L1 alone (the letter check's own tests: tests/test_letter_check.py)
    kw = dict(samples=4, seed=0, compactness=0.0, keep_references=False, check_letters=False, licences="any")
    single = {}
    for s in ("model", "nearest", "trace"):
        res = studio.generate(z, refs, sources=[s], **kw)
        assert set(res.sources) == {s}
        single[s] = {c: res.pool[c][res.choice[c]].l1 for c in res.choice}
    pool = studio.generate(z, refs, **kw)
    assert set(pool.sources) == {"model", "nearest", "trace"}
    chosen = {c: pool.pool[c][pool.choice[c]] for c in pool.choice}
    for c, x in chosen.items():
        best = min(v[c] for v in single.values() if c in v)
        # the margin rule may skip a source far behind at 64²: it never costs more than a hair
        assert x.l1 <= best + 2e-3, (c, x.source, x.l1, best)
        # the glyph written is the candidate, or the candidate moved to its lenders' ink (model.synthesis.ink)
        assert x.stage == "fine" and (x.outline is pool.final[c] or c in pool.weighted)
    free = chosen
    assert np.mean([x.l1 for x in free.values()]) <= np.mean(
        [min(v[c] for v in single.values() if c in v) for c in free]) + 1e-4
    # more than one source reached the fine stage, and the summary names the winners
    assert len({x.source for c in pool.pool for x in pool.pool[c] if x.stage == "fine"}) >= 2
    assert {pool.scores[c]["source"] for c in chosen} <= {"model", "nearest", "trace"}


@pytest.mark.slow
def test_choose_switches_a_glyph_to_another_candidate(studio, dejavu_serif, tmp_path):
    refs = studio.references_from_font(dejavu_serif, "ABab")
    res = studio.generate(studio.encode(refs), refs, samples=3, seed=1, refine=False)
    best = {ch: min((x for x in cands if x.source == "model"), key=lambda x: (x.broken, x.raw_score))
            for ch, cands in res.pool.items() if ch not in res.kept and any(x.source == "model" for x in cands)}
    pipeline.refine_result(res)
    for ch, x in best.items():  # refinement took each glyph's best model sample (letter check, raw score), only it
        assert [id(y) for y in res.pool[ch] if y.source == "model" and y.stage != "raw"] == [id(x)], ch
    assert sum(y.stage == "raw" for cands in res.pool.values() for y in cands) > 50  # the others wait for ``choose``
    c = "g"
    other = next(i for i, x in enumerate(res.pool[c]) if i != res.choice[c] and x.stage != "fine")
    studio.choose(res, c, other)
    x = res.pool[c][other]
    assert res.choice[c] == other and res.final[c] is x.outline and x.stage == "fine"
    assert res.scores[c]["source"] == x.source and res.scores[c]["refined_l1"] == round(x.l1, 5)
    s = studio.write(res, str(tmp_path / "out"), "Switched")
    assert [e["chosen"] for e in s["pool"][c]].index(True) == other
    written = (tmp_path / "out" / "svg" / "g.svg").read_text()
    assert path_data(x.outline) in written
    with pytest.raises(Exception, match="no number"):
        studio.choose(res, c, 99)


@pytest.mark.slow
def test_summary_records_source_scores_and_commands(tiny_checkpoint, tiny_nearest, dejavu_serif, tmp_path):
    ckpt, smap = tiny_checkpoint
    out = tmp_path / "o"
    r = subprocess.run([sys.executable, "-m", "model.generate", "few-shot", "--font", dejavu_serif, "--out", str(out),
                        "--checkpoint", ckpt, "--style-map", smap, "--nearest", tiny_nearest, "--samples", "3"],
                       cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["sources"] == ["model", "nearest", "trace"]
    for c in CHARS:
        e = s["scores"][c]
        # the references (A B a b by default) come back as given; every other glyph is generated
        assert e["source"] == "reference" if c in "ABab" else e["source"] in ("model", "nearest", "trace")
        assert e["refined_l1"] <= e["raw_l1"] + 1e-3
        assert e["commands"] == s["commands"][c] > 0
        assert sum(x["chosen"] for x in s["pool"][c]) == 1


def test_outline_asset_byte_coding_round_trips_every_delta():
    """The asset's zigzag byte coding (``model.data.nearest``) gives back every int16 delta,
    those that fit a byte and those escaped, and a damaged escape list is named."""
    from model.data.nearest import ESCAPE, from_zigzag, zigzag_bytes

    d = np.array([[0, -1, 1, -127, 127, -128, 128, 2560, -2560, 32767, -32768],
                  [5, -5, 126, -126, 0, 1, -1, 300, -300, 12, -12]], np.int64)
    zz, esc = zigzag_bytes(d)
    assert zz.dtype == np.uint8 and esc.dtype == np.int16
    assert (zz == ESCAPE).sum() == len(esc) and zz[0, :3].tolist() == [0, 1, 2]
    assert np.array_equal(from_zigzag(zz, esc), d)
    with pytest.raises(ValueError, match="escaped coordinates"):
        from_zigzag(zz, esc[:-1])


@pytest.mark.slow
def test_missing_nearest_asset_runs_with_the_other_sources(tiny_checkpoint, dejavu_serif, tmp_path):
    """A nearest-font asset that is not there: the command line refuses a --nearest it was given
    (one line, exit 2, before the model loads); the studio, given one, makes the font from the
    other sources and says so."""
    from model.synthesis.studio import Studio

    ckpt, smap = tiny_checkpoint
    out = tmp_path / "o"
    gone = str(tmp_path / "gone.npz")
    r = subprocess.run([sys.executable, "-m", "model.generate", "few-shot", "--font", dejavu_serif, "--out", str(out),
                        "--checkpoint", ckpt, "--style-map", smap, "--nearest", gone,
                        "--samples", "2", "--no-refine"], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert r.returncode == 2 and "gone.npz" in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert not out.exists()
    st = Studio(ckpt, smap, nearest=gone)
    refs = st.references_from_font(dejavu_serif, "ABab")
    res = st.generate(st.encode(refs), refs, samples=2, refine=False)
    assert res.sources == ["model", "trace"]
    assert any("nearest-font candidates are off" in n and "gone.npz is missing" in n for n in res.notes)
    assert all(x.source != "nearest" for c in CHARS for x in res.pool[c])


@pytest.mark.slow
def test_asset_of_other_fonts_is_refused(tiny_checkpoint, dejavu_serif):
    from model.synthesis.studio import Studio

    ckpt, smap = tiny_checkpoint
    real = os.path.join(ROOT, "assets", "nearest_outlines.npz")
    st = Studio(ckpt, smap, nearest=real)
    assert st.nearest is None and "other fonts" in st.nearest_problem
    refs = st.references_from_font(dejavu_serif, "ABab")
    res = st.generate(st.encode(refs), refs, samples=2, refine=False)
    assert res.sources == ["model", "trace"] and any("other fonts" in n for n in res.notes)


@pytest.mark.slow
def test_a_damaged_optional_asset_is_a_note_of_the_font_not_silence(tiny_checkpoint, tiny_nearest, dejavu_serif,
                                                                      tmp_path):
    """A letter-turning table, letter bank or synthesis net that is named but damaged is left out
    and says so in the font's notes (the font is still made); one not named says nothing."""
    from model.synthesis.studio import Studio

    ckpt, smap = tiny_checkpoint
    broken = {}
    for what in ("turning", "bank", "net"):
        broken[what] = tmp_path / f"{what}.bin"
        broken[what].write_bytes(b"PK\x03\x04 not a zip archive at all")
    st = Studio(ckpt, smap, nearest=tiny_nearest, letter_turning=str(broken["turning"]),
                letter_bank=str(broken["bank"]), analogy_net=str(broken["net"]))
    assert st.letter_turning is None and st.letter_bank is None and st.analogy is None
    refs = st.references_from_font(dejavu_serif, "ABab")
    res = st.generate(st.encode(refs), refs, samples=2, refine=False)
    for what in ("letter turning", "letter bank", "synthesis net"):
        assert any(n.startswith(f"{what}:") and "unreadable" in n for n in res.notes), (what, res.notes)
    quiet = Studio(ckpt, smap, nearest=tiny_nearest, letter_turning=None, letter_bank=None, analogy_net=None)
    res = quiet.generate(quiet.encode(refs), refs, samples=2, refine=False)
    assert not any(n.startswith(("letter turning:", "letter bank:", "synthesis net:")) for n in res.notes)


@pytest.mark.slow
def test_evaluation_reports_each_source_and_the_pool(tiny_checkpoint, tiny_nearest, dejavu_dataset):
    from model.report.evaluate import evaluate, to_markdown

    ckpt, smap = tiny_checkpoint
    r = evaluate(dejavu_dataset, "train", 1, ckpt, smap, samples=2, k_nearest=1, progress=False, nearest=tiny_nearest)
    t = r["table"]
    assert r["sources"] == ["model", "nearest", "trace"]
    assert {"raw", "model", "nearest", "trace", "pool", "retrieval", "retrieved", "vtracer", "synthesized",
            "image"} <= set(t)
    # the product's own retrieval finds the font itself too; the groups (by source) repeat the table
    assert t["retrieved"]["l1"] < 0.003
    assert r["groups"]["other sources"]["pool"]["l1"] == t["pool"]["l1"] and r["group_sizes"]["other sources"] == 1
    assert sum(t[s]["wins"] for s in r["sources"]) == pytest.approx(1.0)
    # on a training font its own outlines are the most similar font's: retrieval is exact
    assert t["retrieval"]["l1"] == 0.0 and t["retrieval"]["iou"] == 1.0
    assert t["retrieval"]["commands"] == pytest.approx(r["gt_commands"])
    assert r["twins"] == 1 and r["table_no_twin"] is None  # and it is its own twin
    for m in ("model", "nearest", "trace", "pool"):
        assert 0 <= t[m]["l1"] < 1
    assert t["nearest"]["commands"] > 0 and t["pool"]["commands"] > 0
    assert len(r["prior"]) == 3 and {"random N(0, I)", "test fonts' μ"} <= set(r["prior"])
    for v in r["prior"].values():
        assert 0 <= v["letter_rate"] <= 1 and 0 <= v["fonts_read"] <= 1
    md = to_markdown(r, "tiny.pt", "ds", "train")
    assert "**pool**" in md and "pool wins" in md and "closest training font" in md
    q = r["quality"]  # retrieval of a training font is the font itself: no turning error, no topology change
    assert q["turning_retrieval"] == 0.0 and q["topology_retrieval"] == 0.0 and q["turning_pool"] > 0
    assert q["reference_l1"] < 0.003  # the references come back as given
    assert set(q["fontforge"]) == {"open", "self_intersecting", "wrong_direction", "missing_extrema"}
    assert q["fontforge"]["wrong_direction"] == 0 and 0 <= q["cer"] <= 1.5 and q["cer_source"] < 0.05
    assert "turning error" in md and "FontForge validate" in md
    cover = r["coverage"][0]  # the written font's GF Latin Core: the letters, ı ȷ and what the checkpoint draws
    assert cover["of"] == 319 and cover["covered"] >= 56 and "é" in cover["missing"]
    assert "GF Latin Core:" in md


@pytest.mark.slow
def test_unseen_font_report_judges_outlines_beside_the_lookup(tiny_checkpoint, tiny_nearest, dejavu_sans):
    """The report on fonts given as files carries the outline measures: on the tiny corpus's own
    font the lookup is the font itself (no turning error, no topology change), the pool's are
    measured, and FontForge and tesseract judge the written font.otf."""
    from model.report.unseen import evaluate_fonts, markdown
    from model.synthesis.studio import Studio

    ckpt, smap = tiny_checkpoint
    rep = evaluate_fonts(Studio(ckpt, smap, nearest=tiny_nearest), [dejavu_sans], samples=2, progress=False)
    row = rep["fonts"][0]
    assert row["turning_lookup"] < 0.005 and row["topology_lookup"] == 0  # (the asset stores integer units)
    assert row["turning_pool"] > 0 and 0 <= row["topology_pool"] <= 48
    assert row["fontforge"]["wrong_direction"] == 0 and row["fontforge"]["glyphs"] >= 52
    assert 0 <= row["cer"] <= 1.5 and row["cer_source"] < 0.05
    md = markdown(rep, "cmd")
    assert "turning pool" in md and f"{row['turning_pool']:.3f}" in md


@pytest.mark.slow
def test_letter_reader_reads_real_glyphs_and_refuses_wrong_ones(dejavu_dataset):
    """The prior's legibility measure: a font left out of the bank is read as its own letters;
    the same images under the wrong characters, or blank ones, are not."""
    from model.data.dataset import load_split
    from model.report.evaluate import LetterReader

    split = load_split(dejavu_dataset, "train")
    imgs = np.stack([np.asarray(split.get("images", r)) for r in range(len(split))]).astype(np.float32) / 255
    reader = LetterReader(imgs[1:])
    assert reader.rate(imgs[0]) >= 0.8
    assert reader.rate(np.roll(imgs[0], 1, axis=0)) <= 0.1
    assert reader.rate(np.zeros_like(imgs[0])) <= 0.1


@pytest.mark.slow
def test_shipped_assets_agree_so_the_app_pools_nearest_fonts():
    """The shipped checkpoint, style map and nearest-font outlines load together with every
    source on (a style map remade with repaired names once turned the nearest source off)."""
    from model.synthesis.studio import Studio

    st = Studio()
    assert st.nearest is not None, st.nearest_problem
    assert st.nearest_problem is None and st.style_map is not None
    assert len(st.nearest) == len(st.style_map.meta)


@pytest.mark.slow
def test_nearest_asset_accepts_repaired_names_only_for_unusable_ones(dejavu_dataset, tiny_nearest):
    from model.data.nearest import NearestOutlines

    asset = NearestOutlines.load(tiny_nearest)
    row = next(iter(asset.row_index))
    meta = [{"row": row, "full_name": asset.names[asset.row_index[row]]}]
    assert asset.matches(meta)
    assert not asset.matches([{**meta[0], "full_name": "Another Font"}])
    assert not asset.matches([{**meta[0], "row": max(asset.row_index) + 1}])
    asset.names[asset.row_index[row]] = ".\x7f"  # as an asset packed before the names were repaired
    assert asset.matches([{**meta[0], "full_name": "Roboto Condensed Light"}])


@pytest.mark.slow
def test_outline_asset_packs_the_datasets_whole_set_with_its_mask(dejavu_dataset, tiny_nearest, tmp_path):
    """The asset holds every character of the dataset; a font lacking a glyph (the CFF
    fonts built from letters only) has it stored empty and flagged; a letters-only packing
    and an asset packed before the wider set (no ``chars``) holds the letters."""
    from model.data.dataset import load_split
    from model.data.nearest import NearestOutlines, pack

    asset = NearestOutlines.load(tiny_nearest)
    train = load_split(dejavu_dataset, "train", None)
    assert asset.chars == train.chars == FULL
    lacking = 0
    for row in range(len(train)):
        shard, j = train.locate(row)
        present = np.asarray(shard["present"][j])
        for i, c in enumerate(FULL):
            assert asset.has(row, c) == bool(present[i]), (row, c)
            if not present[i]:
                lacking += 1
                assert asset.outline(row, c) == [] and asset.counts(row, c)[0] == 0
                continue
            truth = decode(GlyphTensor(np.asarray(shard["types"][j][i]), np.asarray(shard["args"][j][i]),
                                       np.asarray(shard["pos"][j][i])))
            got = asset.outline(row, c)
            assert command_count(truth) == asset.counts(row, c)[0], (row, c)
            # a segment shorter than the 1/1024-canvas quantum may merge into its neighbour
            assert 0 <= command_count(truth) - command_count(got) <= 1, (row, c)
            if c in "0&\"":  # within the quantum (1/1024 of the canvas: a quarter pixel at 256²)
                assert np.abs(render([path_data(got)], 64) - render([path_data(truth)], 64)).mean() < 2e-3
    assert lacking > 0  # the dataset's letters-only fonts
    assert all(asset.holds(c) for c in FULL)
    # the typical count is over the fonts that have the glyph, not dragged down by the rest
    zero = [asset.counts(r, "0")[0] for r in range(len(train)) if asset.has(r, "0")]
    assert asset.typical("0") == pytest.approx(np.mean(zero), rel=1e-5)
    letters = str(tmp_path / "letters.npz")
    info = pack(dejavu_dataset, letters, progress=False, chars=LETTERS)
    small = NearestOutlines.load(letters)
    assert small.chars == LETTERS and info["chars"] == 52 and not small.holds("0") and not small.has(0, "0")
    assert np.array_equal(small.counts(0), asset.counts(0, LETTERS))
    shipped = NearestOutlines.load(os.path.join(ROOT, "assets", "nearest_outlines.npz"))
    if shipped.chars == LETTERS:  # packed before the wider set: every letter present
        assert shipped.present.all() and not shipped.holds("0")
    else:  # the drawn set the shipped checkpoint was widened to, its first 75 FULL's
        assert shipped.chars.startswith(FULL) and all(shipped.holds(c) for c in shipped.chars)


@pytest.mark.slow
def test_budgets_of_characters_the_asset_lacks(dejavu_dataset, tmp_path, dejavu_serif):
    """With a letters-only asset, a digit or mark gets the corpus' typical count for it,
    scaled as the design's letters compare with the corpus; the letters keep theirs."""
    from model.data.nearest import NearestOutlines, pack
    from model.outline.fonts import open_font
    from model.data.library import Library
    from model.synthesis.budgets import budgets
    from model.synthesis.settings import DEFAULTS
    from model.synthesis.references import References

    path = str(tmp_path / "letters.npz")
    pack(dejavu_dataset, path, progress=False, chars=LETTERS)
    asset = NearestOutlines.load(path)
    face = open_font(dejavu_serif)[0]
    refs = References(list("ABab"), {c: face.outline(c) for c in "ABab"})
    letters_only = budgets(Library(outlines=asset), np.zeros(4), refs, LETTERS)
    full = budgets(Library(outlines=asset), np.zeros(4), refs, FULL)
    assert list(full) == list(FULL) and all(v >= 5 for v in full.values())
    assert {c: full[c] for c in LETTERS} == letters_only  # the letters as before
    ratio = np.median([command_count(refs.outlines[c]) / asset.typical(c) for c in "ABab"])
    for c in "0&?":
        assert full[c] == round(DEFAULTS.typical_commands[c] * ratio), c
    assert full["."] < full["0"] < full["&"]
    # without the asset: the references' mean for the letters, the table scaled to it for the rest
    bare = budgets(Library(), np.zeros(4), refs, FULL)
    mean = np.mean([command_count(o) for o in refs.outlines.values()])
    assert bare["A"] == round(mean) and bare["&"] == round(DEFAULTS.typical_commands["&"] * mean / DEFAULTS.typical_letter)
    assert budgets(Library(), np.zeros(4), None, FULL)["-"] == 7  # 5.8 × 25 / 20.7


@pytest.mark.slow
def test_the_identity_charge_makes_a_borrowed_glyph_earn_its_place(dejavu_serif):
    """Issue 28, item 3, on the shipped checkpoint and library: with ``identity_weight`` a nearest
    font's glyph is charged for how much closer it stayed to the glyph it entered as than the
    image is, so fewer borrowed glyphs win and every one that still does carries its charge; at 0
    the selection is the one it always was."""
    from dataclasses import replace

    from model.synthesis.settings import DEFAULTS
    from model.synthesis.studio import Studio

    studio = Studio()
    d = studio.design("few-shot", font=dejavu_serif, chars="ABab")
    s = replace(DEFAULTS, samples=4)
    wins, charged = {}, 0
    for w in (0.0, 2.0):
        res = studio.make_font(d, replace(s, identity_weight=w))
        chosen = [res.pool[c][res.choice[c]] for c in res.chars if c in res.choice and c not in res.kept]
        wins[w] = sum(x.source == "nearest" for x in chosen)
        for x in chosen:
            if x.source == "nearest" and x.stage == "fine" and w and np.isfinite(x.last.moved):
                a = x.last  # (a letter-check fall-back, refined no further, has nothing measured)
                assert a.score >= a.l1 + w * max(0.0, a.raw_l1 - a.moved) - 1e-9
                charged += 1
            elif x.source == "nearest" and x.stage == "fine":
                assert not np.isfinite(x.last.moved)  # off: nothing measured, nothing charged
    assert wins[2.0] < wins[0.0] and charged, (wins, charged)
