"""Random fonts: the letter bank that checks a draw, the check itself (noise, empty ink and
shapeless letters refused; real fonts pass), the bounded redraw, and tesseract as the
outside reader of a font set in text."""
from dataclasses import replace

import numpy as np
import pytest
import torch

from conftest import build_picture_font
from model.data.dataset import load_split
from model.data.letter_bank import LetterBank, build
from model.report import ocr
from model.synthesis.draws import check_images
from model.synthesis.settings import DEFAULTS
from model.synthesis.latent import random_latent
from model.synthesis.studio import Studio

pytestmark = pytest.mark.slow  # the DejaVu dataset's letter bank, the trained tiny checkpoint, tesseract


@pytest.fixture(scope="module")
def bank(dejavu_dataset):
    return build(load_split(dejavu_dataset, "train"), fonts=50, k=2)


def _font_images(dejavu_dataset, row=0):
    return torch.from_numpy(np.asarray(load_split(dejavu_dataset, "train").get("images", row)).astype(np.float32) / 255)


def test_the_bank_reads_fonts_and_not_blanks(bank, dejavu_dataset, tmp_path):
    images = _font_images(dejavu_dataset)
    assert bank.rate(images) >= 0.9
    assert bank.rate(torch.zeros(52, 64, 64)) <= 1 / 26 + 1e-6  # every blank reads as one letter at most
    bank.save(str(tmp_path / "bank.npz"))
    again = LetterBank.load(str(tmp_path / "bank.npz"))
    assert again.rate(images) == pytest.approx(bank.rate(images), abs=0.02)  # uint8 rounding


def test_the_check_refuses_noise_empty_ink_and_copies(bank, dejavu_dataset):
    images = _font_images(dejavu_dataset)
    assert check_images(images, bank).passed
    empty = images.clone()
    empty[:10] = 0
    c = check_images(empty, bank)
    assert not c.passed and any("empty" in w for w in c.why)
    rng = np.random.default_rng(0)
    speckled = images.clone()
    for g in range(52):  # four 3×3 blots of ink around each glyph: what a noisy draw looks like
        for y, x in rng.integers(2, 60, (4, 2)):
            speckled[g, y:y + 3, x:x + 3] = 1.0
    c = check_images(speckled, bank)
    assert not c.passed and any("noise" in w for w in c.why)
    c = check_images(images, bank, nearest_distance=0.1, radius=0.5)
    assert not c.passed and any("copy" in w for w in c.why)


def test_the_redraw_is_bounded_and_reproducible(tiny_checkpoint, bank):
    ckpt, smap = tiny_checkpoint
    studio = Studio(ckpt, smap, nearest=None)
    z1, r1 = studio.random_code(3, 0.8, bank=bank)
    z2, r2 = studio.random_code(3, 0.8, bank=bank)
    assert np.array_equal(z1, z2) and r1 == r2
    assert 1 <= r1["draws"] <= DEFAULTS.max_draws and len(r1["attempts"]) == r1["draws"]
    if r1["chosen_attempt"] == 0:
        assert np.array_equal(z1, random_latent(studio.cfg.latent, 3, 0.8))
    # a bank that reads nothing: every draw fails, the bound holds, the best one is returned
    blind = LetterBank(bank.centroids[:1] * 0 + 1, bank.labels[:1] * 0 + 25)
    z, r = studio.random_code(3, 0.8, replace(DEFAULTS, max_draws=3), bank=blind)
    assert r["draws"] == 3 and not r["passed"] and z.shape == (studio.cfg.latent,)


def test_tesseract_reads_a_real_font_and_not_boxes(dejavu_sans, tmp_path):
    assert ocr.available(), "tesseract-ocr is installed by scripts/install-system.sh"
    assert ocr.font_cer(dejavu_sans) <= 0.02
    assert ocr.font_cer(build_picture_font(str(tmp_path / "boxes.otf"), "Boxes", [(50, 0), (550, 0), (550, 700), (50, 700)], 600)) >= 0.5
    assert ocr.cer("abc def", "abc  dxf") == pytest.approx(1 / 7)


@pytest.mark.parametrize("seed", [0, 5])
def test_a_random_font_written_is_no_training_font(seed):
    """Issue 28, item 5, on the shipped checkpoint, style map and outlines: the refined font of a
    random draw, by its written letters (48 at 64², ``model.report.identity``), is farther than
    the twin threshold from every font that lent it a candidate and from its 16 nearest fonts on
    the map — the only fonts it could be a copy of (the whole library: ``python -m model.evaluate
    --prior-only --ocr-seeds 16``, 0.0243 at the closest over seeds 0–15)."""
    from model.report import identity as I

    studio = Studio()
    d = studio.design("random", seed=seed)
    res = studio.make_font(d, replace(DEFAULTS, samples=4))
    lib = studio.library
    names = {x.detail for cands in res.pool.values() for x in cands if x.source == "nearest"}
    names |= {studio.style_map.names()[int(i)] for i in studio.style_map.nearest(res.z, 16)[0]}
    assert len(names) >= 8  # the map's names repeat
    out = I.letter_images({c: res.final.get(c) or [] for c in I.LETTERS})
    for name in names:
        row = lib.row(studio.style_map.find(name))
        own = I.letter_images({c: lib.glyph(row, c) if lib.has(row, c) else [] for c in I.LETTERS})
        assert I.mean_l1(out, own) >= I.TWIN, name
