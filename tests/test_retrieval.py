"""Retrieval by the references, the target blend, the retrieval-conditioned synthesis net and
its training data (issue "closer to the target style than the most similar existing font")."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import torch

from model.data.dataset import load_split
from model.nets.analogy import AnalogyConfig, AnalogyNet, load, save
from model.outline.charset import LETTERS
from model.outline.fonts import open_font
from model.outline.glyph import path_data, render, render_outlines
from model.synthesis import fontmeta, retrieval, target
from model.synthesis.settings import DEFAULTS
from model.synthesis.references import References
from model.synthesis.studio import Studio
from model.training.analogy import _family, _retrieve_train
from conftest import find_font


@pytest.fixture(scope="module")
def studio():
    return Studio()


def _font_refs(studio, i: int, chars: str = "ABab") -> References:
    """A training font's own glyphs (the nearest-font asset's canvas outlines) as references."""
    row = int(studio.style_map.meta[i]["row"])
    return References(list(chars), {c: studio.nearest.outline(row, c) for c in chars},
                      {c: float(studio.style_map.advance[i, studio.chars.index(c)]) for c in chars})


def test_render_outlines_draws_as_cairosvg_does(studio):
    outlines = [studio.nearest.outline(r, c) for r in (0, 500, 2000) for c in "AgQ&"]
    for size in (64, 256):
        fast = render_outlines(outlines, size)
        assert np.abs(fast - render([path_data(o) for o in outlines], size)).max() < 1e-5
        assert fast.sum() > 100  # ink, not a blank sheet


@pytest.mark.parametrize("i", [3, 1000, 2500, 4000])
def test_a_training_font_given_its_own_references_ranks_first(studio, i):
    refs = _font_refs(studio, i)
    rank = retrieval.by_references(studio.library, refs, studio.encode(refs))
    assert rank.by == "references"
    first = studio.style_map.meta[int(rank.order[0])]["full_name"]
    own = studio.style_map.meta[i]["full_name"]
    # the font itself, or a font that draws the same A B a b (a twin under another name)
    assert first == own or rank.distance[0] < 1e-4
    assert rank.distance[0] < 1e-4 < DEFAULTS.twin
    assert np.all(np.diff(rank.distance) >= 0)  # closest first
    # another font's references put it further away
    other = retrieval.reference_distances(studio.library, [i], list("ABab"),
                                          retrieval.reference_images(_font_refs(studio, (i + 7) % 4000)))
    assert other[0] > 0.005


def test_the_whole_library_ranked_by_the_references_is_never_farther_than_the_shortlist(studio):
    """``retrieval_among`` "library": every font is ranked by its own glyphs of the reference
    characters (``Library.images``), so the j-th font is at most as far as the shortlist's j-th
    (a superset's j-th smallest; its images are uint8, hence the tolerance), the font itself is
    still first, and for most designs some font the code's shortlist missed comes nearer."""
    wide = replace(DEFAULTS, retrieval_among="library")
    nearer = 0
    for i in (3, 1000, 2500, 4000):
        refs = _font_refs(studio, i)
        z = studio.encode(refs)
        short = retrieval.by_references(studio.library, refs, z)
        every = retrieval.by_references(studio.library, refs, z, wide)
        assert every.by == "references" and len(every.order) == DEFAULTS.shortlist
        assert every.distance[0] < 2e-3 and np.all(np.diff(every.distance) >= 0)
        assert np.all(every.distance <= short.distance + 2e-3)
        again = retrieval.reference_distances(studio.library, every.order[:5], list("ABab"), retrieval.reference_images(refs))
        assert np.abs(again - every.distance[:5]).max() < 2e-3  # the distances the shortlist would give
        nearer += bool(np.any(every.distance < short.distance - 2e-3))
    assert nearer >= 3


def _named(studio, name: str) -> int:
    return next(i for i, m in enumerate(studio.style_map.meta) if m["full_name"] == name)


def test_a_monospace_design_is_ranked_among_monospace_fonts(studio, dejavu_sans):
    """DejaVu Sans Mono's A B a b (one advance): every font retrieved for them is monospace
    by its advances (Noto Sans Mono and Courier among them, which their files do not flag);
    DejaVu Sans's (proportional) are ranked among all fonts as before, and the same outlines
    given with unequal advances are not a monospace design."""
    mono_flags = studio.style_map.monospaced()
    assert mono_flags[_named(studio, "Noto Sans Mono Regular")] and mono_flags[_named(studio, "Courier")]
    assert not mono_flags[_named(studio, "DejaVu Sans")]
    mono = _font_refs(studio, _named(studio, "DejaVu Sans Mono"))
    assert mono.monospaced
    rank = retrieval.by_references(studio.library, mono, studio.encode(mono))
    assert mono_flags[rank.order].all() and len(rank.order) == DEFAULTS.shortlist
    every = retrieval.by_references(studio.library, mono, studio.encode(mono), replace(DEFAULTS, retrieval_among="library"))
    assert mono_flags[every.order].all() and len(every.order) == DEFAULTS.shortlist
    sans = _font_refs(studio, _named(studio, "DejaVu Sans"))
    assert not sans.monospaced
    rank = retrieval.by_references(studio.library, sans, studio.encode(sans))
    assert not mono_flags[rank.order].all()
    assert not References(mono.chars, mono.outlines, {"A": 0.6, "B": 0.6, "a": 0.55, "b": 0.6}).monospaced
    # references read from a font file: as the file says
    assert studio.references_from_font(find_font("DejaVuSansMono.ttf"), "ABab").monospaced
    assert not studio.references_from_font(dejavu_sans, "ABab").monospaced


def test_fonts_without_the_reference_glyphs_rank_behind(studio):
    refs = _font_refs(studio, 10)
    images = retrieval.reference_images(refs)
    d = retrieval.reference_distances(studio.library, [10, 11], list("ABab"), images)
    blank = float(images.mean())  # a font drawing nothing scores the references' own ink
    assert d[0] < 1e-4 < blank
    assert retrieval.reference_distances(studio.library, [10], list("ABab"), images * 0)[0] \
        == pytest.approx(float(render_outlines([refs.outlines[c] for c in "ABab"], 64).mean()), abs=1e-6)


@pytest.mark.slow
def test_the_blend_follows_the_reference_distances(studio):
    refs = _font_refs(studio, 1200)
    rank = retrieval.by_references(studio.library, refs, studio.encode(refs))
    img64, img256 = studio.images(studio.encode(refs))
    tgt = target.blend(studio.library, rank, studio.chars, img64, img256, synth_distance=0.03)
    # the twin (distance 0) carries the weight: the target is its own glyph, not the image
    assert tgt.weights[1][1] > 0.99
    row = int(studio.style_map.meta[int(rank.order[0])]["row"])
    j = studio.chars.index("g")
    own = render_outlines([studio.nearest.outline(row, "g")], 256)[0]
    assert np.abs(tgt.images256[j] - own).mean() < 0.002 < np.abs(img256[j] - own).mean()
    # equal distances: an even mix
    w = target.weights(0.02, [0.02, 0.02])
    assert np.allclose(w, 1 / 3)
    assert target.weights(0.01, [0.04])[0] > 0.999


def test_the_synthesized_images_keep_their_share_of_the_target_unless_a_twin_lends(studio, dejavu_sans):
    """``Settings.own_share``: the target is that share the synthesized images themselves and the
    rest the blend; where a lender draws the references as they are (a twin), the blend alone."""
    from model.synthesis import brief as B

    refs = studio.references_from_font(dejavu_sans, "ABab")
    z = studio.encode(refs)
    synthesized = studio.images(z)
    s0 = replace(DEFAULTS, own_share=0.0)  # under the default policy no Vera clone lends: DejaVu Sans has no twin
    plain = B.prepare(studio.library, z, refs, studio.chars, synthesized, z, 0.03, None, s0)
    assert not plain.twins
    half = B.prepare(studio.library, z, refs, studio.chars, synthesized, z, 0.03, None, replace(s0, own_share=0.5))
    for mine, blended, own in ((half.images64, plain.images64, synthesized[0]),
                               (half.images256, plain.images256, synthesized[1])):
        assert np.allclose(mine, 0.5 * own + 0.5 * blended, atol=1e-5)
        assert np.abs(mine - blended).mean() > 1e-3  # the share changed the target
    assert half.target.weights[-1] == ("synthesized, own share", 0.5)
    # a training font's own references: its glyphs are the design, the share is not taken
    tw = _font_refs(studio, 1200)
    zt = studio.encode(tw)
    st = studio.images(zt)
    anyone = replace(s0, licences="any")
    twin = B.prepare(studio.library, zt, tw, studio.chars, st, zt, 0.03, None, replace(anyone, own_share=0.5))
    base = B.prepare(studio.library, zt, tw, studio.chars, st, zt, 0.03, None, anyone)
    assert twin.twins and np.array_equal(twin.images256, base.images256)


def test_the_net_at_initialisation_returns_the_retrieved_glyph(studio):
    net = AnalogyNet(AnalogyConfig(chars=studio.chars, k=2))
    rows = [int(studio.style_map.meta[i]["row"]) for i in (40, 41, 42)]
    glyphs = torch.from_numpy(render_outlines([studio.nearest.outline(r, "R") for r in rows], 64))
    S, R = glyphs[:1], glyphs[1:][None]
    pairs = torch.rand(1, 4, 3, 64, 64)
    style = net.style(pairs, torch.ones(1, 4, dtype=torch.bool))
    char = torch.tensor([studio.chars.index("R")])
    # the closest retrieved font is far closer than the synthesized image: its glyph comes back
    out = net(S, R, torch.ones(1, 2), torch.tensor([[0.05, 0.0, 0.04]]), style, char)
    assert torch.abs(out[0] - R[0, 0]).max() < 1e-3
    assert torch.abs(out[0] - S[0]).mean() > 0.01
    # a glyph the closest font lacks is taken from the next
    out = net(S, R, torch.tensor([[0.0, 1.0]]), torch.tensor([[0.05, 0.0, 0.04]]), style, char)
    assert torch.abs(out[0] - R[0, 1]).mean() < 0.01


@pytest.mark.slow
def test_training_retrieval_never_returns_the_fonts_own_family(dejavu_dataset):
    split = load_split(dejavu_dataset, "train", None)
    truth = np.stack([np.asarray(split.get("images", r)) for r in range(len(split))])
    families = [_family(f) for f in split.fonts]
    assert len(set(families)) < len(families)  # some family has several fonts: the test can fail
    latents = truth[:, :4].reshape(len(truth), -1)[:, ::97].astype(np.float32) / 255  # codes near by looks
    rows, dist = _retrieve_train(latents, truth, families, [0, 1, 26, 27], k=2, shortlist=len(truth) - 1)
    for f in range(len(truth)):
        assert all(families[r] != families[f] for r in rows[f])
        assert np.all(np.diff(dist[f]) >= 0)


@pytest.mark.slow
def test_a_twins_glyphs_win_when_the_references_are_the_twins(studio, dejavu_serif):
    """DejaVu Serif is a training font: given its A B a b, the pool's winners are its own
    glyphs as they are, and the font comes back as DejaVu Serif draws it."""
    d = studio.design("few-shot", font=dejavu_serif, chars="ABab")
    res = studio.make_font(d, replace(DEFAULTS, samples=4, licences="any"))  # DejaVu: Bitstream Vera
    assert res.retrieval.by == "references" and res.retrieval.distance[0] < DEFAULTS.twin
    assert res.closest[0][0] == "DejaVu Serif"
    others = [c for c in LETTERS if c not in "ABab"]
    won = [c for c in others if res.pool[c][res.choice[c]].detail == "DejaVu Serif" and res.pool[c][res.choice[c]].frozen]
    assert len(won) >= 0.9 * len(others), sorted(set(others) - set(won))
    own = open_font(dejavu_serif)[0]
    truth = render_outlines([own.outline(c) for c in others], 256)
    made = render_outlines([res.final[c] for c in others], 256)
    assert float(np.abs(made - truth).mean()) < 0.002
    # the target the candidates were judged against is DejaVu Serif's drawing (and that of
    # the corpus' other fonts that draw the same A B a b), not the synthesized image
    assert res.target[0][0] == "synthesized" and res.target[0][1] < 0.01
    assert res.target[1][0] == "DejaVu Serif" and res.target[1][1] > 0.2
    # and the font names where its glyphs come from, with DejaVu Serif's licence
    borrowed = {b["font"]: b for b in fontmeta.provenance(res)["borrowed"]}
    assert set(won) <= set(borrowed["DejaVu Serif"]["chars"]) and "Bitstream" in borrowed["DejaVu Serif"]["license"]


@pytest.mark.slow
def test_the_untrained_net_in_the_product_returns_the_blend(studio, tmp_path):
    """The product's path through the net (``target.synthesize``): a net fresh from
    initialisation, saved and loaded as a shipped one is, gives the same target as the blend
    of the same fonts with its τ — at 64² and 256²."""
    path = str(tmp_path / "analogy.pt")
    save(path, AnalogyNet(AnalogyConfig(chars=studio.chars, k=4)))
    net, _ = load(path)
    refs = _font_refs(studio, 2200)
    far = float(studio.encode(refs).std())  # any distance: the same for both
    rank = retrieval.by_references(studio.library, refs, studio.encode(refs))
    img64, img256 = studio.images(studio.encode(refs))
    via_net = target.synthesize(net, studio.library, rank, refs, studio.chars, img64, img256,
                                0.02, retrieval.reference_images(refs))
    tau = float(net.log_tau.detach().exp())
    plain = target.blend(studio.library, rank, studio.chars, img64, img256, 0.02, replace(DEFAULTS, tau=tau, blend_fonts=4))
    # the glyphs all 4 fonts draw (where the closest lacks one, the plain blend has dropped the
    # fonts under Settings.min_weight and the net has not)
    rows = [studio.library.row(i) for i in rank.nearest(4)[0]]
    every = [j for j, c in enumerate(studio.chars) if all(studio.library.has(r, c) for r in rows)]
    assert len(every) >= 75
    assert far > 0 and np.abs(via_net.images64[every] - plain.images64[every]).max() < 1e-3
    assert np.abs(via_net.images256[every] - plain.images256[every]).max() < 1e-3
    assert via_net.weights[-1][0] == "retrieval-conditioned synthesis"


@pytest.mark.slow
def test_a_net_of_fewer_characters_than_the_checkpoint_serves_those_and_the_blend_the_rest(studio, tmp_path):
    """A checkpoint widened after the net was trained (the net draws the letters, the
    checkpoint also digits and punctuation): the studio keeps the net; the letters' target is
    the net's (an untrained one: its blend with its τ over its k fonts), every other glyph's the
    plain blend with the settings' τ — and the synthesized images are left as they were."""
    path = str(tmp_path / "analogy.pt")
    save(path, AnalogyNet(AnalogyConfig(chars=LETTERS, k=4)))
    net, _ = load(path)
    assert Studio(analogy_net=path).analogy is not None
    refs = _font_refs(studio, 2200)
    rank = retrieval.by_references(studio.library, refs, studio.encode(refs))
    img64, img256 = studio.images(studio.encode(refs))
    kept = img64.copy()
    got = target.synthesize(net, studio.library, rank, refs, studio.chars, img64, img256, 0.02,
                            retrieval.reference_images(refs))
    assert np.array_equal(img64, kept)
    tau = float(net.log_tau.detach().exp())
    letters = target.blend(studio.library, rank, studio.chars, img64, img256, 0.02, replace(DEFAULTS, tau=tau, blend_fonts=4))
    rest = target.blend(studio.library, rank, studio.chars, img64, img256, 0.02, DEFAULTS)
    n = len(LETTERS)
    assert len(studio.chars) > n and studio.chars.startswith(LETTERS)
    assert np.abs(got.images64[:n] - letters.images64[:n]).max() < 1e-3
    assert np.abs(got.images256[:n] - letters.images256[:n]).max() < 1e-3
    assert np.array_equal(got.images64[n:], rest.images64[n:]) and np.array_equal(got.images256[n:], rest.images256[n:])
    assert got.weights[-1][0] == "retrieval-conditioned synthesis"


def test_a_damaged_net_file_is_named_and_left_out(tmp_path):
    bad = tmp_path / "analogy.pt"
    bad.write_bytes(b"not a checkpoint at all")
    s = Studio(analogy_net=str(bad))
    assert s.analogy is None and "analogy.pt" in s.analogy_problem and "unreadable" in s.analogy_problem
    assert Studio(analogy_net=str(tmp_path / "none.pt")).analogy is None


@pytest.mark.slow
def test_a_damaged_or_foreign_letter_turning_table_is_named_and_left_out(tmp_path, tiny_checkpoint):
    """The letter-turning table is optional: a damaged file or one of other fonts than the
    style map is refused with a reason, and the check expects the retrieved fonts' turning."""
    bad = tmp_path / "letter_turning.npz"
    bad.write_bytes(b"PK\x03\x04 not a zip archive")
    s = Studio(letter_turning=str(bad))
    assert s.letter_turning is None and "letter_turning.npz" in s.letter_turning_problem
    assert "unreadable" in s.letter_turning_problem
    ckpt, smap = tiny_checkpoint
    foreign = Studio(ckpt, smap, nearest=None)  # the shipped table, the tiny map's fonts
    assert foreign.letter_turning is None and "other fonts" in foreign.letter_turning_problem
    assert Studio(letter_turning=str(tmp_path / "none.npz")).letter_turning is None


def test_the_nearest_font_candidates_come_from_where_nearest_among_says(studio, dejavu_serif):
    """``nearest_among``: "shortlist" borrows the lenders' first font; "library" the font of the
    whole library (of those that may lend) whose reference glyphs look most like the references,
    which no other lending font beats; "both" the two. The target, the ranking and the checks
    keep the shortlist's either way, and the pool's nearest-font candidates are those fonts'.
    (DejaVu Serif is not OFL and lends nothing: the shortlist's first is a sans, Gothic A1, the
    library's a serif.)"""
    from model.synthesis import brief as B
    from model.synthesis.sources import Nearest

    refs = studio.references_from_font(dejavu_serif, "ABab")
    z = studio.encode(refs)
    synthesized = studio.images(z)
    made = {among: B.prepare(studio.library, z, refs, studio.chars, synthesized, z, 0.03, None,
                             replace(DEFAULTS, nearest_among=among))
            for among in ("shortlist", "library", "both")}
    short, wide, both = made["shortlist"], made["library"], made["both"]
    first = int(short.lenders.order[0])
    assert short.borrowing is None and list(short.borrowed(1)) == [first]
    far, lacking = retrieval.every_distance(studio.library, list("ABab"), retrieval.reference_images(refs))
    may = np.array([studio.library.may_lend(i, DEFAULTS.licences) for i in range(len(far))]) & ~lacking
    theirs = int(wide.borrowed(1)[0])
    assert may[theirs] and far[theirs] <= far[may].min() + 1e-9
    assert far[theirs] < far[first] - 1e-3  # nearer than the shortlist's first
    assert list(both.borrowed(1)) == [first, theirs]
    for b in (wide, both):  # the rest of the brief is the shortlist's
        assert np.array_equal(b.lenders.order, short.lenders.order)
        assert np.array_equal(b.images256, short.images256)
    for b in (short, wide, both):
        pool = {c: [] for c in "Rg"}
        Nearest().offer(b, studio.library, pool)
        assert {x.detail for c in pool for x in pool[c]} == {studio.library.name(int(i)) for i in b.borrowed(1)}
    # ``borrow_beyond`` off: the look-alike beside the shortlist's font lends the letters only
    letters = B.prepare(studio.library, z, refs, studio.chars, synthesized, z, 0.03, None,
                        replace(DEFAULTS, nearest_among="both", borrow_beyond=False))
    pool = {c: [] for c in "Rg1&"}
    Nearest().offer(letters, studio.library, pool)
    names = [studio.library.name(i) for i in (first, theirs)]
    assert {c: {x.detail for x in pool[c]} for c in pool} == {"R": set(names), "g": set(names),
                                                             "1": {names[0]}, "&": {names[0]}}
