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
