"""Whose font is it (model.report.identity): the visual font search of issue 28 on the tiny
corpus, its cache, and the evaluation's identity tables and ``--set`` sweeps."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from conftest import find_font
from model.data.library import Library
from model.data.nearest import NearestOutlines
from model.outline.fonts import open_font
from model.report.identity import (LETTERS, LibraryImages, StaleCache, Truth, identify, letter_images, library_fonts,
                                   library_key, markdown, rank_of_truth, summarize, weight_drift)
from model.synthesis.settings import DEFAULTS


@pytest.fixture(scope="module")
def lib(tiny_nearest):
    """The tiny corpus's training fonts (the outline asset alone, no style map) and their renderings."""
    library = Library(outlines=NearestOutlines.load(tiny_nearest))
    return library, LibraryImages.render(library)


def _own(library, row) -> dict:
    return {c: library.glyph(row, c) for c in LETTERS}


def _jitter(outlines: dict, amount: float, seed: int = 0) -> dict:
    """Every point moved by up to ``amount`` of the canvas (one point: one move, so contours stay closed)."""
    rng = np.random.default_rng(seed)
    moved = {}

    def m(p):
        if p is None:
            return None
        if p not in moved:
            dx, dy = rng.uniform(-amount, amount, 2)
            moved[p] = (p[0] + dx, p[1] + dy)
        return moved[p]

    return {c: [(m(start), [(k, m(c1), m(c2), m(e)) for k, c1, c2, e in segs]) for start, segs in o]
            for c, o in outlines.items()}


def _face(name: str) -> dict:
    face = open_font(find_font(name))[0]
    return {c: face.outline(c) for c in LETTERS}


@pytest.mark.slow
def test_a_training_font_is_identified_as_itself(lib):
    library, images = lib
    rows, names = library_fonts(library)
    assert len(images) == len(rows) >= 10 and images.images.shape[1:] == (48, 64, 64)
    for i in (1, len(rows) // 2, len(rows) - 1):  # (font 0, DejaVu Math TeX Gyre, has a twin: DejaVu Serif)
        own = _own(library, rows[i])
        r = identify(images, own, own)
        assert r["rank"] == 1 and r["identified"] and r["distance_truth"] == 0.0
        assert r["distance_nearest"] == 0.0 and r["nearest_font"] == names[i]
        assert r["weight_drift"] == 0.0 and all(v in (0.0, None) for v in r["trait_errors"].values())
        # the truth left out of the library (a training font evaluated): another font is the nearest,
        # and the output is still identified
        left_out = identify(images, own, own, exclude_row=rows[i])
        assert left_out["rank"] == 1 and left_out["distance_nearest"] > 0.005 and left_out["nearest"] != i


@pytest.mark.slow
def test_a_perturbed_font_ranks_its_font_first(lib):
    """A font's outlines jittered by up to 0.002 of the canvas are that font's, not another's."""
    library, images = lib
    rows, names = library_fonts(library)
    for i, j in ((1, 4), (len(rows) - 2, 0)):
        x = _own(library, rows[i])
        out = _jitter(x, 0.002, seed=i)
        r = identify(images, out, _own(library, rows[j]), exclude_row=rows[j])
        assert r["nearest"] == i and r["nearest_font"] == names[i] and 0 < r["distance_nearest"] < 0.01
        assert r["rank"] > 1 and not r["identified"]  # the truth is another font: not identified
        mine = identify(images, out, x, exclude_row=rows[i])  # made to be x: identified
        assert mine["rank"] == 1 and mine["distance_truth"] < 0.01


@pytest.mark.slow
def test_a_library_font_as_it_is_cannot_identify_another_truth(lib):
    """Retrieval's output is a library font, at distance 0 from itself: a truth that is not that
    font (here the font's letters jittered: another design, not in the library) ranks at best 2nd."""
    library, images = lib
    rows, _ = library_fonts(library)
    retrieved = _own(library, rows[3])
    r = identify(images, retrieved, Truth.of(_jitter(retrieved, 0.003, seed=7)))
    assert r["distance_nearest"] == 0.0 and r["nearest"] == 3 and r["distance_truth"] > 0
    assert r["rank"] >= 2 and not r["identified"]
    # a tie goes to the truth: the rank counts only the fonts strictly closer
    assert rank_of_truth(np.array([0.0, 0.1, 0.2]), 0.0) == 1
    assert rank_of_truth(np.array([0.0, 0.1, 0.2]), 0.15) == 3
    assert rank_of_truth(np.array([0.0, 0.1, 0.2]), 0.15, exclude=0) == 2


@pytest.mark.slow
def test_distances_in_chunks_are_the_mean_l1(lib):
    library, images = lib
    q = letter_images(_jitter(_own(library, library_fonts(library)[0][2]), 0.004, seed=1))
    want = np.abs(images.images.astype(np.float64) - q[None].astype(np.float64)).mean((1, 2, 3)) / 255
    for chunk in (1, 3, 1000):
        assert np.allclose(images.distances(q, chunk=chunk), want, atol=1e-12)
    with pytest.raises(ValueError):
        images.distances(q[:10])


def test_weight_drift_of_a_font_against_its_bold():
    sans, bold = _face("DejaVuSans.ttf"), _face("DejaVuSans-Bold.ttf")
    a, b = letter_images(sans), letter_images(bold)
    assert weight_drift(a, a) == 0.0
    drift = weight_drift(a, b)
    assert drift > 0.3 and weight_drift(b, a) == pytest.approx(drift)  # Bold inks ~1.5× more
    # an empty output letter counts as one pixel of ink, not as an infinite drift
    empty = a.copy()
    empty[0] = 0
    assert math.isfinite(weight_drift(empty, a)) and weight_drift(empty, a) > 0


@pytest.mark.slow
def test_identify_reports_weight_drift_and_trait_errors(lib):
    _, images = lib
    sans, bold = _face("DejaVuSans.ttf"), _face("DejaVuSans-Bold.ttf")
    r = identify(images, bold, sans)
    assert r["weight_drift"] > 0.3 and r["distance_truth"] > 0.02
    assert r["trait_errors"]["stem"] > 0.07 and r["trait_errors"]["weight"] > 0.1
    assert r["trait_errors"]["slant"] < 0.2 and r["trait_errors"]["x_height"] < 0.003
    json.dumps(r)  # the report's JSON takes it as it is


@pytest.mark.slow
def test_the_cache_is_kept_and_a_stale_one_refused(tmp_path, lib, tiny_nearest):
    library, images = lib
    path = str(tmp_path / "library64.npz")
    first = LibraryImages.cached(library, path, quiet=True)
    assert first.built and np.array_equal(first.images, images.images)
    again = LibraryImages.cached(library, path, quiet=True)
    assert not again.built and np.array_equal(again.images, first.images) and again.names == first.names
    assert again.rows == first.rows
    # another asset: the same fonts under one other name, or one point moved
    with np.load(tiny_nearest) as f:
        arrays = {k: f[k] for k in f.files}
    renamed = dict(arrays, names=np.asarray(["Another Font"] + list(arrays["names"][1:])))
    zz = arrays["coords_zz"].copy()
    k = int(np.argmax(zz[0] < 100))
    zz[0, k] += 2
    moved = dict(arrays, coords_zz=zz)
    for other in (Library(outlines=NearestOutlines(renamed)), Library(outlines=NearestOutlines(moved))):
        assert library_key(other) != library_key(library)
        with pytest.raises(StaleCache):
            LibraryImages.load(path, library_key(other))
    with pytest.raises(StaleCache):
        LibraryImages.load(path, library_key(library, size=32))
    # cached() renders another library's again and replaces the file
    other = Library(outlines=NearestOutlines(renamed))
    rebuilt = LibraryImages.cached(other, path, quiet=True)
    assert rebuilt.built and rebuilt.names[0] == "Another Font"
    assert LibraryImages.load(path, library_key(other)).names[0] == "Another Font"
    with pytest.raises(StaleCache):
        LibraryImages.load(path, library_key(library))
    np.savez(str(tmp_path / "other.npz"), images=np.zeros(3))
    with pytest.raises(StaleCache):
        LibraryImages.load(str(tmp_path / "other.npz"), library_key(library))
    # a damaged file is rendered again and replaced
    damaged = tmp_path / "damaged.npz"
    damaged.write_bytes(open(path, "rb").read()[:2000])
    assert LibraryImages.cached(library, str(damaged), quiet=True).built
    assert not LibraryImages.cached(library, str(damaged), quiet=True).built


@pytest.mark.slow
def test_summaries_and_their_table(lib):
    library, images = lib
    rows, names = library_fonts(library)
    own = [_own(library, rows[i]) for i in range(3)]
    hits = [identify(images, o, o, exclude_row=r) for o, r in zip(own, rows)]
    misses = [identify(images, own[i], Truth.of(_jitter(own[i], 0.003, seed=i))) for i in range(3)]
    s, t = summarize(hits), summarize(misses)
    assert s["identified"] == 3 and s["identified_share"] == 1.0 and s["median_rank"] == 1.0
    assert t["identified"] == 0 and t["median_rank"] >= 2 and t["distance_nearest"] == 0.0
    assert s["trait_errors"]["stem"] == 0.0 and s["weight_drift"] == 0.0
    md = "\n".join(markdown({"pool": s, "retrieval": t}, {"pool": "the pool"}, len(images)))
    assert "| the pool | 3 of 3 (100%) | 1 |" in md and "| retrieval | 0 of 3 (0%) |" in md
    assert f"the {len(images)} training fonts" in md and "slant °" in md
    assert summarize([]) == {"fonts": 0}


# ------------------------------------------------------------------------ --set


def test_set_parses_each_setting_by_its_type():
    from model.report.evaluate import parse_settings

    s, values = parse_settings(["samples=3", "refine_lr=0.01", "check_letters=false", "sources=model, trace",
                                "coarse_steps=6,6", "style_range=(0.5, 2)", "blend=1"])
    assert s.samples == 3 and s.refine_lr == 0.01 and s.check_letters is False and s.blend is True
    assert s.sources == ("model", "trace") and s.coarse_steps == (6, 6) and s.style_range == (0.5, 2.0)
    assert isinstance(s.style_range[1], float) and isinstance(s.coarse_steps[0], int)
    assert set(values) == {"samples", "refine_lr", "check_letters", "sources", "coarse_steps", "style_range", "blend"}
    assert s.turn_weight == DEFAULTS.turn_weight and s.fine_steps == DEFAULTS.fine_steps
    base = DEFAULTS.__class__(samples=7)
    assert parse_settings([], base)[0] == base


@pytest.mark.parametrize("bad", ["nope=1", "samples=2.5", "samples=many", "check_letters=maybe",
                                 "sources=model,magic", "pairs=Q", "samples", "=3", "samples=0", "refine_lr=nan",
                                 "coarse_steps=", "k_nearest=99"])
def test_set_refuses_unknown_names_and_bad_values(bad, capsys):
    from model.cli.evaluate import main
    from model.report.evaluate import parse_settings

    with pytest.raises(ValueError) as e:
        parse_settings([bad])
    assert "\n" not in str(e.value) and "--set" in str(e.value)
    assert main(["--data", "nowhere", "--set", "samples=2", "--set", bad]) == 2  # before anything loads
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: --set") and "\n" not in err


# ---------------------------------------------------------------------- the reports


@pytest.mark.slow
def test_the_evaluation_reports_identity_and_sweeps_a_setting(tiny_checkpoint, tiny_nearest, dejavu_dataset, tmp_path,
                                                              capsys):
    """``python -m model.evaluate`` on the tiny corpus with ``--set sources=model,nearest``: the
    sources asked for are the ones generated, and the Markdown and JSON carry the identity table."""
    from model.cli.evaluate import main

    ckpt, smap = tiny_checkpoint
    out = tmp_path / "eval.md"
    cache = tmp_path / "lib.npz"
    assert main(["--data", dejavu_dataset, "--split", "train", "--n", "1", "--checkpoint", ckpt, "--style-map", smap,
                 "--nearest", tiny_nearest, "--identity-cache", str(cache), "--samples", "2",
                 "--set", "sources=model,nearest", "--set", "fine_steps=5", "--out", str(out)]) == 0
    assert cache.exists() and "rendered" in capsys.readouterr().err
    r = json.loads((tmp_path / "eval.json").read_text())
    assert r["sources"] == ["model", "nearest"] and "trace" not in r["table"]
    assert r["settings"] == {"samples": 2, "sources": ["model", "nearest"], "fine_steps": [5]}
    ident = r["identity"]
    assert set(ident["table"]) == {"model", "nearest", "pool", "retrieval"}
    assert ident["library_fonts"] > 10 and ident["library_built"]
    # the font is a training font: left out of the library, its own letters (retrieval) are identified
    t = ident["table"]["retrieval"]
    assert t["identified"] == 1 and t["median_rank"] == 1 and t["distance_truth"] == 0.0 and t["distance_nearest"] > 0
    assert t["weight_drift"] == 0.0 and t["trait_errors"]["stem"] == 0.0
    for m in ("model", "nearest", "pool"):
        assert ident["table"][m]["fonts"] == 1 and ident["table"][m]["median_rank"] >= 1
    assert len(ident["fonts"]) == 1 and ident["fonts"][0]["pool"]["rank"] >= 1
    md = out.read_text()
    assert "Identity (issue 28)" in md and "| L1 ↓ | IoU ↑ |" in md  # beside the L1 table
    assert "--set sources=model,nearest" in md and "--set fine_steps=5" in md
    assert "| retrieval (most similar font by A B a b, whole split, as it is) | 1 of 1 (100%) | 1 |" in md


@pytest.mark.slow
def test_the_unseen_report_carries_identity(tiny_checkpoint, tiny_nearest, dejavu_sans, tmp_path):
    from model.report.unseen import evaluate_fonts, markdown
    from model.synthesis.studio import Studio

    ckpt, smap = tiny_checkpoint
    rep = evaluate_fonts(Studio(ckpt, smap, nearest=tiny_nearest), [dejavu_sans], samples=2, progress=False,
                         identity_cache=str(tmp_path / "lib.npz"))
    ident = rep["identity"]
    assert {"model", "nearest", "trace", "pool", "lookup", "retrieved"} == set(ident["table"])
    look = rep["fonts"][0]["identity"]["lookup"]
    # DejaVu Sans is in the tiny library: the lookup is that font as it is (the file's own letters
    # within the asset's quantisation of it)
    assert look["nearest_font"] == "DejaVu Sans" and look["distance_nearest"] == 0.0 and look["distance_truth"] < 0.002
    assert look["weight_drift"] < 0.01
    md = markdown(rep, "cmd")
    assert "Identity (issue 28)" in md and "pool: rank of the truth" in md and "lookup (most similar font" in md
