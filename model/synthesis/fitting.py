"""Test-time fitting of a font's code (issue "closer to the target style than the most
similar existing font", item 2): from the encoder's z = μ, a few Adam steps on z so the
image decoder redraws the user's own references — their 64² L1 plus a pull towards μ
(``Settings.fit_reg`` × ‖z − μ‖²) that keeps z where the encoder put it when the references say little.

``fit(model, mu, images, chars)`` → the fitted code and the references' L1 before and after.
A probe on the shipped checkpoint (12 fonts of unseen families, 60 steps, lr 0.03) lowered the
other letters' 64² L1 from 0.0371 to 0.0326; 200 steps or lr 0.1 did no better. The
references' own fit flatters z after fitting, so candidates are never judged by it.
"""
from __future__ import annotations

import copy

import numpy as np
import torch

from model.synthesis.settings import DEFAULTS


def fit(model, mu: np.ndarray, images: np.ndarray, chars: list, steps: int = DEFAULTS.fit_steps,
        lr: float = DEFAULTS.fit_lr, reg: float = DEFAULTS.fit_reg) -> tuple:
    """``images``: the references at the model's image size (R, S, S), ink = 1; ``chars``:
    their slots. → (z, L1 at μ, L1 at z). ``steps`` = 0 returns μ."""
    target = torch.from_numpy(np.asarray(images, np.float32))
    idx = torch.as_tensor(chars, dtype=torch.long)
    mu_t = torch.from_numpy(np.asarray(mu, np.float32))
    for p in model.parameters():  # the networks stay as they are: only z moves
        p.requires_grad_(False)
    z = mu_t.clone().requires_grad_(True)
    opt = torch.optim.Adam([z], lr=lr)
    first = None
    with torch.enable_grad():
        for _ in range(steps):
            img = model.decode_image(z[None].expand(len(idx), -1), idx)
            l1 = (img - target).abs().mean()
            if first is None:
                first = float(l1.detach())
            loss = l1 + reg * ((z - mu_t) ** 2).sum()
            opt.zero_grad()
            loss.backward()
            opt.step()
    with torch.no_grad():
        last = float((model.decode_image(z[None].expand(len(idx), -1), idx) - target).abs().mean())
    return z.detach().numpy(), (first if first is not None else last), last


def adapted_decoder(model, z: np.ndarray, images: np.ndarray, chars: list, steps: int, lr: float, reg: float,
                    part: str = "norm"):
    """Test-time adaptation of the image decoder (issue 28, item 2): a copy of ``model.img_dec``
    whose ``part`` — "norm" (the GroupNorm scales and shifts), "net" (every layer after the
    first, which all characters share) or "all" — took ``steps`` Adam steps so that at code
    ``z`` it redraws the references (``images`` at the model's size, ``chars`` their slots),
    pulled back to its trained weights (``reg`` × the mean squared change). The first layer's
    per-character columns would learn only the references' own characters, so "norm" and "net"
    leave it alone. → (decoder, the references' L1 before, after)."""
    dec = copy.deepcopy(model.img_dec)
    names = {"norm": lambda n, m: isinstance(m, torch.nn.GroupNorm), "net": lambda n, m: n.startswith("net"),
             "all": lambda n, m: True}[part]
    params = [p for n, m in dec.named_modules() if n and names(n, m) for p in m.parameters(recurse=False)]
    for p in dec.parameters():
        p.requires_grad_(False)
    for p in params:
        p.requires_grad_(True)
    start = [p.detach().clone() for p in params]
    target = torch.from_numpy(np.asarray(images, np.float32))
    cond = model.condition(torch.from_numpy(np.asarray(z, np.float32))[None].expand(len(chars), -1),
                           torch.as_tensor(chars, dtype=torch.long))
    opt = torch.optim.Adam(params, lr=lr) if params and steps else None
    first = None
    with torch.enable_grad():
        for _ in range(steps if opt else 0):
            l1 = (dec(cond) - target).abs().mean()
            first = float(l1.detach()) if first is None else first
            pull = sum(((p - q) ** 2).mean() for p, q in zip(params, start)) / max(len(params), 1)
            opt.zero_grad()
            (l1 + reg * pull).backward()
            opt.step()
    for p in dec.parameters():
        p.requires_grad_(False)
    dec.eval()
    with torch.no_grad():
        last = float((dec(cond) - target).abs().mean())
    return dec, (first if first is not None else last), last
