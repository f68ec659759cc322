"""Test-time fitting of a font's code: a few Adam steps on z make the image decoder redraw
the references better than z = μ does, and leave the networks untouched (the shipped
checkpoint: the tiny test model's decoder hardly listens to z)."""
import numpy as np
import pytest
import torch

from model import DEFAULT_CHECKPOINT
from model.synthesis.studio import Studio

pytestmark = pytest.mark.slow  # thirty Adam steps through the shipped checkpoint's decoder


def test_fitting_lowers_the_references_reconstruction_loss(dejavu_serif):
    studio = Studio(DEFAULT_CHECKPOINT, style_map=None, nearest=None, letter_bank=None)
    refs = studio.references_from_font(dejavu_serif, "ABab")
    weights = [p.detach().clone() for p in studio.model.parameters()]
    mu = studio.encode(refs)
    z, before, after = studio.fitted(refs, steps=30)
    assert after < 0.95 * before, (before, after)
    assert np.abs(z - mu).max() > 0  # the code moved
    assert all(torch.equal(a, b) for a, b in zip(weights, studio.model.parameters()))  # the nets did not
    z0, b0, a0 = studio.fitted(refs, steps=0)
    assert np.array_equal(z0, mu) and b0 == a0


@pytest.mark.parametrize("part", ["norm", "net"])
def test_the_adapted_decoder_redraws_the_references_and_leaves_the_model_alone(dejavu_serif, part):
    """Test-time adaptation (issue 28, item 2): a copy of the image decoder, adapted to the
    references at their code, redraws them better; the studio's own decoder is untouched; with
    no steps the copy draws exactly what the model draws; a design made with it has other
    synthesized images than one made without."""
    from dataclasses import replace

    from model.outline.glyph import path_data, render
    from model.synthesis import fitting
    from model.synthesis.settings import DEFAULTS

    studio = Studio(DEFAULT_CHECKPOINT, style_map=None, nearest=None, letter_bank=None)
    refs = studio.references_from_font(dejavu_serif, "ABab")
    z = studio.encode(refs)
    tensors = refs.tensors(studio.cfg.max_commands)
    images = render([path_data(tensors[c]) for c in refs.chars], studio.cfg.image_size)
    slots = [studio.chars.index(c) for c in refs.chars]
    weights = [p.detach().clone() for p in studio.model.parameters()]
    same, b0, a0 = fitting.adapted_decoder(studio.model, z, images, slots, 0, 1e-3, 1.0, part)
    assert b0 == a0
    assert np.array_equal(studio.images(z, same)[0], studio.images(z)[0])
    dec, before, after = fitting.adapted_decoder(studio.model, z, images, slots, 20, 1e-3, 1.0, part)
    assert after < 0.97 * before, (before, after)
    assert all(torch.equal(a, b) for a, b in zip(weights, studio.model.parameters()))
    others = [k for k, c in enumerate(studio.chars) if c not in refs.chars]
    plain, moved = studio.images(z)[0][others], studio.images(z, dec)[0][others]
    assert np.abs(plain - moved).mean() > 1e-4  # the letters not given change too
    s = replace(DEFAULTS, adapt_steps=20, adapt_part=part, sources=("model",), samples=1)
    brief, _, _ = studio.brief(z, refs, s)
    assert np.allclose(brief.synthesized[0], studio.images(z, studio.adapted(z, refs, s))[0], atol=1e-6)
    assert np.abs(brief.synthesized[0][others] - plain).mean() > 1e-4
