"""Retrieval-conditioned synthesis (issue "closer to the target style than the most similar
existing font", item 3): a glyph image drawn from the user's references, the training fonts
retrieved by them and DeepVecFont's own synthesized image — an analogy, references :
retrieved references :: ? : retrieved glyph.

For one glyph c of one font, at 64²:
- ``S``: DeepVecFont's synthesized image of c; ``R`` (K, 64, 64): the K retrieved fonts'
  glyphs c (``have``: whether each font has c); ``dist`` (K + 1): the references' L1 of the
  synthesized images and of each retrieved font (how far each source is from the user's
  style, ``model.synthesis.target``);
- ``pairs`` (P, 3, 64, 64): for each reference letter r, the user's r, the closest retrieved
  font's r and the synthesized r (``pair_mask`` marks the references given);
- ``char``: the index of c.

The net first blends the sources as ``model.synthesis.target`` does (softmax over
−dist / τ, τ learnt from ``TAU``, missing glyphs left out); a style vector read from the
reference triples (what the user draws that the retrieved font and the decoder do not: weight,
contrast, width, slant) and c's embedding steer a small U-Net over [blend, S, R…] through FiLM,
and its output is added to the blend. The last layer starts at zero, so at initialisation the
net returns the blend — the retrieved glyph itself where that font carries the weight — and
training only has to learn the edit. The checkpoint carries its config (``AnalogyConfig``)
and loads with ``weights_only``.
"""
from __future__ import annotations

import math
import os
from dataclasses import asdict, dataclass

import torch
from torch import nn
from torch.nn import functional as F

TAU = 0.003


@dataclass
class AnalogyConfig:
    chars: str  # the character set (the DeepVecFont checkpoint's)
    k: int = 4  # retrieved fonts
    width: int = 24  # channels of the U-Net's first level
    style: int = 64  # the style vector
    size: int = 64

    @classmethod
    def from_dict(cls, d: dict) -> "AnalogyConfig":
        return cls(**{k: d[k] for k in cls.__dataclass_fields__ if k in d})


def _block(cin: int, cout: int, stride: int = 1) -> nn.Sequential:
    return nn.Sequential(nn.Conv2d(cin, cout, 3, stride, 1), nn.SiLU())


class StyleReader(nn.Module):
    """Reference triples (F, P, 3, 64, 64) and their mask (F, P) → a style vector per font
    (F, style): the mean over the references given of what one triple says."""

    def __init__(self, cfg: AnalogyConfig):
        super().__init__()
        w = cfg.width
        self.net = nn.Sequential(_block(4, w, 2), _block(w, 2 * w, 2), _block(2 * w, 4 * w, 2),
                                 _block(4 * w, 4 * w, 2), nn.AdaptiveAvgPool2d(1), nn.Flatten(),
                                 nn.Linear(4 * w, cfg.style))

    def forward(self, pairs: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        f, p = pairs.shape[:2]
        x = pairs.flatten(0, 1)
        x = torch.cat([x, x[:, :1] - x[:, 1:2]], 1)  # and the user's r less the retrieved r
        v = self.net(x).view(f, p, -1)
        m = mask.float()[..., None]
        return (v * m).sum(1) / m.sum(1).clamp(min=1.0)


class FiLM(nn.Module):
    """Scale and shift per channel from a condition vector, starting as the identity."""

    def __init__(self, cond: int, channels: int):
        super().__init__()
        self.lin = nn.Linear(cond, 2 * channels)
        nn.init.zeros_(self.lin.weight)
        nn.init.zeros_(self.lin.bias)

    def forward(self, x: torch.Tensor, c: torch.Tensor) -> torch.Tensor:
        g, b = self.lin(c)[..., None, None].chunk(2, 1)
        return x * (1 + g) + b


class AnalogyNet(nn.Module):
    """The module's net. Its U-Net works at 32² to 8² (a CPU budget); the 64² level only
    joins its upsampled features with the inputs (1×1) before the last 3×3 layer."""

    def __init__(self, cfg: AnalogyConfig):
        super().__init__()
        self.cfg = cfg
        w, k = cfg.width, cfg.k
        cin = 2 + 2 * k
        self.log_tau = nn.Parameter(torch.tensor(math.log(TAU)))
        self.reader = StyleReader(cfg)
        self.embed = nn.Embedding(len(cfg.chars), cfg.style)
        cond = 2 * cfg.style
        self.d32, self.d16, self.d8 = _block(cin, w, 2), _block(w, 2 * w, 2), _block(2 * w, 4 * w, 2)
        self.mid = _block(4 * w, 4 * w)
        self.f16, self.f8, self.fmid = FiLM(cond, 2 * w), FiLM(cond, 4 * w), FiLM(cond, 4 * w)
        self.u16, self.u32 = _block(4 * w + 2 * w, 2 * w), _block(2 * w + w, w)
        self.join = nn.Sequential(nn.Conv2d(w + cin, w, 1), nn.SiLU())
        self.out = nn.Conv2d(w, 1, 3, 1, 1)
        nn.init.zeros_(self.out.weight)
        nn.init.zeros_(self.out.bias)

    def blend(self, S: torch.Tensor, R: torch.Tensor, have: torch.Tensor, dist: torch.Tensor) -> torch.Tensor:
        """The sources mixed by softmax over −dist / τ (B, 64, 64); a missing glyph takes no weight."""
        logits = -(dist - dist.min(1, keepdim=True).values) / self.log_tau.exp()
        present = torch.cat([torch.ones_like(have[:, :1]), have], 1).bool()
        w = torch.softmax(logits.masked_fill(~present, -1e9), 1)
        return w[:, :1, None, None].mul(S[:, None]).sum(1) + (w[:, 1:, None, None] * R).sum(1)

    def style(self, pairs: torch.Tensor, pair_mask: torch.Tensor) -> torch.Tensor:
        """One style vector per font (``StyleReader``)."""
        return self.reader(pairs, pair_mask)

    def forward(self, S, R, have, dist, style, char) -> torch.Tensor:
        """Glyph images (B, 64, 64) in [0, 1]; ``style``: each sample's font's ``style`` vector."""
        base = self.blend(S, R, have, dist)
        cond = torch.cat([style, self.embed(char)], 1)
        x = torch.cat([base[:, None], S[:, None], R, have.float()[..., None, None].expand_as(R)], 1)
        h32 = self.d32(x)
        h16 = self.f16(self.d16(h32), cond)
        h8 = self.f8(self.d8(h16), cond)
        h = self.fmid(self.mid(h8), cond)
        h = self.u16(torch.cat([F.interpolate(h, scale_factor=2), h16], 1))
        h = self.u32(torch.cat([F.interpolate(h, scale_factor=2), h32], 1))
        h = self.join(torch.cat([F.interpolate(h, scale_factor=2, mode="bilinear"), x], 1))
        return (base + self.out(h)[:, 0]).clamp(0.0, 1.0)


def save(path: str, net: AnalogyNet, extra: dict | None = None) -> None:
    """The net's weights (float16) and config, written atomically."""
    state = {k: v.half() if v.is_floating_point() else v for k, v in net.state_dict().items()}
    tmp = path + ".tmp"
    torch.save({"config": asdict(net.cfg), "state": state, "extra": extra or {}}, tmp)
    os.replace(tmp, path)


def load(path: str, device: str = "cpu") -> tuple[AnalogyNet, dict]:
    """→ (the net in eval mode, extra). Executes nothing from the file (``weights_only``)."""
    payload = torch.load(path, map_location=device, weights_only=True)
    net = AnalogyNet(AnalogyConfig.from_dict(payload["config"]))
    net.load_state_dict({k: v.float() if v.is_floating_point() else v for k, v in payload["state"].items()})
    return net.to(device).eval(), payload.get("extra", {})
