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
