"""The training losses of the two helper networks, and the batch preparation they share.

- ``ndr_loss(ndr, batch, cfg)``: the neural rasterizer (§3.5) on ground-truth sequences,
  image L1 + MSE against the dataset's 64² images;
- ``sr_loss(sr, batch, cfg, target256)``: the super-resolution net, L1 against 256²
  renderings of the target outlines (``render_targets``) from 64² inputs made to look
  synthesized (``degrade``: a 3×3 binomial blur mixed in at a random 0–70 % and Gaussian
  noise of σ 0.03);
- ``batch_losses(kind, net, batch, cfg, device, ndr, percep)``: one training batch's loss
  terms for ``kind`` (``main`` uses the model's own §3.7 losses), ``"total"`` among them.
"""
from __future__ import annotations

import torch
import torch.nn.functional as F

from model.nets.deepvecfont import sequence_features
from model.outline.glyph import GlyphTensor, path_data, render


def to_device(batch, device):
    return {k: v.to(device, non_blocking=True) for k, v in batch.items()}


def ndr_loss(ndr, batch, cfg):
    types = batch["tgt_types"].flatten(0, 1)
    feats = sequence_features(types, batch["tgt_args"].flatten(0, 1), cfg)
    pred = ndr(feats)
    tgt = batch["tgt_images"].flatten(0, 1)
    l1 = F.l1_loss(pred, tgt)
    return {"l1": l1, "total": l1 + F.mse_loss(pred, tgt)}


def render_targets(batch, size=256):
    types = batch["tgt_types"].flatten(0, 1).numpy()
    args = batch["tgt_args"].flatten(0, 1).numpy()
    paths = [path_data(GlyphTensor(types[i], args[i])) for i in range(len(types))]
    return torch.from_numpy(render(paths, size))


def degrade(img64, gen=None):
    """Make ground-truth 64² images look like synthesized ones: a little blur and noise."""
    k = torch.tensor([1.0, 2.0, 1.0])
    k = (k[:, None] * k[None]) / 16
    blurred = F.conv2d(img64[:, None], k.view(1, 1, 3, 3), padding=1)[:, 0]
    mix = torch.rand(img64.shape[0], 1, 1) * 0.7
    out = img64 * (1 - mix) + blurred * mix
    return (out + 0.03 * torch.randn_like(out)).clamp(0, 1)


def sr_loss(sr, batch, cfg, target256):
    img64 = degrade(batch["tgt_images"].flatten(0, 1))
    pred = sr(img64.to(target256.device))
    l1 = F.l1_loss(pred, target256)
    return {"l1": l1, "total": l1}


def batch_losses(kind: str, net, batch, cfg, device, ndr=None, percep=None) -> dict:
    """One training batch (CPU tensors from ``Batcher``) → the loss terms of ``kind``."""
    target256 = render_targets(batch).to(device) if kind == "sr" else None
    batch = to_device(batch, device)
    if kind == "main":
        return net(batch, ndr, percep)
    if kind == "ndr":
        return ndr_loss(net, batch, cfg)
    return sr_loss(net, batch, cfg, target256)
