"""Random fonts a user would keep: a draw from N(0, T² I) is checked before it is shown, and
redrawn (a bounded number of times) when its synthesized letters do not read as a font.

Why N(0, T² I) and not a density fitted to the training fonts' codes: on the shipped
checkpoint (64 draws each, ``docs/measurements.md``) a 16-component Gaussian mixture on the
style map's codes reads a little better on average (draws that read as a font: 89 % against
80 % at T = 1, 94 % against 92 % at the default T = 0.8), but its worst draw reads 4 % of its
letters at every T (one component sits on an odd font), and its draws lie ~2 latent units
from a training font's code against ~9 for N(0, T² I): they are near-copies. So the prior
stays, and this check removes its bad draws instead.

The check, on the 52 synthesized 64² images (``check_images``):
- letters: at least ``MIN_LETTERS`` of them read as their letter by the shipped letter bank
  (``model.data.letter_bank``) — catches near-empty and shapeless draws;
- empty: at most ``MAX_EMPTY`` of them without ink (coverage > 0.5 nowhere);
- parts: on average at most ``MAX_PARTS`` ink parts of ≥ 4 px per glyph — catches noise,
  which the letter reader alone accepts (seed 4 at T = 0.8 reads 85 % of its letters but
  breaks every glyph into 4 parts; clean draws have 1.0–1.8);
- not a copy: the code at least the map's median gap between neighbouring training fonts
  from the nearest training font's code (``copy_radius``).
Attempt 0 is the plain draw of the seed (``random_latent``), so a seed that passed before
gives the same font; attempt i > 0 draws from the seed sequence (seed, i).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import torch
from scipy import ndimage

from model.synthesis.latent import random_latent

MAX_TRIES = 8
MIN_LETTERS = 0.8
MAX_EMPTY = 0.02
MAX_PARTS = 2.0
MIN_PART_PX = 4


@dataclass
class DrawCheck:
    letters: float
    empty: float
    parts: float
    nearest_distance: float | None
    passed: bool = False
    why: list = field(default_factory=list)

    def row(self) -> dict:
        return {"letters_read": round(self.letters, 3), "empty": round(self.empty, 3),
                "parts_per_glyph": round(self.parts, 2),
                "nearest_font_distance": None if self.nearest_distance is None else round(self.nearest_distance, 3),
                "passed": self.passed, "why": self.why}


def copy_radius(style_map) -> float:
    """The median distance from a training font's code to its nearest neighbour's."""
    z = torch.from_numpy(np.asarray(style_map.latents, np.float32))
    d = torch.cdist(z, z)
    d.fill_diagonal_(float("inf"))
    return float(d.min(1).values.median())


def check_images(images52: torch.Tensor, bank, nearest_distance: float | None = None,
                 radius: float | None = None) -> DrawCheck:
    x = images52.detach().float().numpy()
    parts = []
    for g in x:
        labels, _ = ndimage.label(g > 0.5)
        parts.append(int((np.bincount(labels.ravel())[1:] >= MIN_PART_PX).sum()))
    parts = np.array(parts)
    c = DrawCheck(bank.rate(images52) if bank is not None else 1.0, float((parts == 0).mean()),
                  float(parts.mean()), nearest_distance)
    if c.letters < MIN_LETTERS:
        c.why.append(f"only {c.letters:.0%} of the letters read as letters")
    if c.empty > MAX_EMPTY:
        c.why.append(f"{c.empty:.0%} of the glyphs are empty")
    if c.parts > MAX_PARTS:
        c.why.append(f"{c.parts:.1f} ink parts per glyph (noise)")
    if nearest_distance is not None and radius is not None and nearest_distance < radius:
        c.why.append(f"a near-copy of a training font (latent distance {nearest_distance:.2f} < {radius:.2f})")
    c.passed = not c.why
    return c


def draw(seed: int, attempt: int, latent: int, temperature: float) -> np.ndarray:
    if attempt == 0:
        return random_latent(latent, seed, temperature)
    return np.random.default_rng([seed, attempt]).standard_normal(latent).astype(np.float32) * temperature


@torch.no_grad()
def checked_random_latent(studio, seed: int, temperature: float, bank, max_tries: int = MAX_TRIES) -> tuple:
    """(z, report): the first draw of the seed that passes the check, or, if none of
    ``max_tries`` does, the one that read best; ``report`` lists every attempt."""
    radius = copy_radius(studio.style_map) if studio.style_map is not None else None
    attempts, best = [], None
    for attempt in range(max_tries):
        z = draw(seed, attempt, studio.cfg.latent, temperature)
        images = studio.model.decode_image(torch.from_numpy(z)[None].expand(52, -1), torch.arange(52))
        dist = float(studio.style_map.nearest(z, 1)[1][0]) if studio.style_map is not None else None
        check = check_images(images, bank, dist, radius)
        attempts.append(check.row())
        if best is None or (check.passed, check.letters) > (best[1].passed, best[1].letters):
            best = (z, check, attempt)
        if check.passed:
            break
    z, check, attempt = best
    return z, {"draws": len(attempts), "chosen_attempt": attempt, "passed": check.passed, "attempts": attempts}
