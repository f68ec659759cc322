"""The image every candidate is judged against: the best estimate of the design's glyphs
(issue "closer to the target style than the most similar existing font", item 4).

The synthesized image (DeepVecFont's decoder at the fitted code) is one estimate; the glyphs
of the training fonts retrieved by the references (``model.synthesis.retrieval``) are others,
and where a retrieved font draws the references almost exactly its glyphs are the better
estimate. ``blend`` mixes them per font: each source's weight is a softmax over −(its
references' L1 at 64²) / ``Settings.tau``: for the synthesized image the references' L1 of the decoder
at the code the images were drawn from (the fitted one: measured at μ instead, the blend was
worse, 64² L1 0.0267 against 0.0254 on 60 test fonts), for a retrieved font its distance in
the ranking. Only the ``Settings.blend_fonts`` closest fonts take part, and a font that lacks a glyph leaves
that glyph's weight to the others. The retrieved fonts are drawn at 256² (and averaged down
to 64²), so where one of them carries the weight the target is that font's crisp glyph.

Without references (interpolation, random fonts) the target is the synthesized image.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import torch

from model.outline.glyph import render_outlines
from model.synthesis.settings import DEFAULTS, Settings


@dataclass
class Target:
    images64: np.ndarray  # (n, 64, 64)
    images256: np.ndarray  # (n, 256, 256)
    weights: list = field(default_factory=list)  # [(source name, weight)] in order, the synthesized image first


def weights(synth_distance: float, distances, tau: float = DEFAULTS.tau) -> np.ndarray:
    """Softmax over −distance / ``tau`` of (the synthesized image, the retrieved fonts...)."""
    d = np.concatenate([[synth_distance], np.asarray(distances, np.float64)])
    w = np.exp(-(d - d.min()) / max(tau, 1e-9))
    return w / w.sum()


def _pool4(images256: np.ndarray) -> np.ndarray:
    x = torch.from_numpy(np.ascontiguousarray(images256, np.float32))[:, None]
    return torch.nn.functional.avg_pool2d(x, 4)[:, 0].numpy()


def _retrieved(library, idx, chars: str) -> tuple[np.ndarray, np.ndarray]:
    """The fonts ``idx``' glyphs of ``chars`` at 256² → (images (fonts, n, 256, 256), have (fonts, n))."""
    rows = [library.row(i) for i in idx]
    have = np.array([[library.holds(c) and library.has(row, c) for c in chars] for row in rows], bool).reshape(
        len(rows), len(chars))
    todo = [(f, j) for f, j in zip(*np.nonzero(have))]
    drawn = np.zeros((len(rows), len(chars), 256, 256), np.float32)
    for (f, j), im in zip(todo, render_outlines([library.glyph(rows[f], chars[j]) for f, j in todo], 256)):
        drawn[f, j] = im
    return drawn, have


def _mix(img: np.ndarray, drawn: np.ndarray, have: np.ndarray, w: np.ndarray) -> np.ndarray:
    """The synthesized images and the fonts' glyphs mixed by weights ``w`` (synthesized first);
    a font's weight counts only for the glyphs it has."""
    fw = w[1:, None] * have  # (fonts, chars)
    sw = np.full(img.shape[0], float(w[0]))
    return ((sw[:, None, None] * img + np.einsum("fc,fcyx->cyx", fw, drawn)) / (sw + fw.sum(0))[:, None, None]
            ).astype(np.float32)


def _names(library, idx, w) -> list:
    """[(source, weight)]: the synthesized images first, then the fonts ``idx``."""
    return [("synthesized", float(w[0]))] + [(library.name(i), float(x)) for i, x in zip(idx, w[1:])]


def blend(library, ranking, chars: str, img64: np.ndarray, img256: np.ndarray, synth_distance: float,
          s: Settings = DEFAULTS) -> Target:
    """The target of the module's text for the characters ``chars`` (the images' order)."""
    if ranking is None or ranking.by != "references" or library.outlines is None:
        return Target(img64, img256, [("synthesized", 1.0)])
    idx, dist = ranking.nearest(s.blend_fonts)
    w = weights(synth_distance, dist, s.tau)
    keep = [f for f in range(len(idx)) if w[1 + f] >= s.min_weight]
    if not keep:
        return Target(img64, img256, [("synthesized", 1.0)])
    idx, w = np.asarray(idx)[keep], np.concatenate([w[:1], w[1:][keep]])
    drawn, have = _retrieved(library, idx, chars)
    small = _pool4(drawn.reshape(-1, 256, 256)).reshape(len(idx), len(chars), 64, 64)
    names = _names(library, idx, w)
    return Target(_mix(img64, small, have, w), _mix(img256, drawn, have, w), names)


def with_own(tgt: Target, img64: np.ndarray, img256: np.ndarray, share: float) -> Target:
    """``tgt`` mixed with the synthesized images themselves, ``share`` of them: the blend's
    retrieved fonts pull every candidate toward existing designs, the images alone carry the
    references' own (test-time adapted) features but blur at 256²."""
    if share <= 0:
        return tgt
    return Target((share * img64 + (1.0 - share) * tgt.images64).astype(np.float32),
                  (share * img256 + (1.0 - share) * tgt.images256).astype(np.float32),
                  [(n, w * (1.0 - share)) for n, w in tgt.weights] + [("synthesized, own share", share)])


def synthesize(net, library, ranking, refs, chars: str, img64: np.ndarray, img256: np.ndarray,
               synth_distance: float, ref_images: np.ndarray, s: Settings = DEFAULTS) -> Target:
    """The retrieval-conditioned synthesis net's images (``model.nets.analogy``) as the
    target: its 64² output, and at 256² the blend of the same sources drawn at 256² plus the
    net's edit of it (its output less its blend, upsampled), so retrieved edges stay crisp.
    ``ref_images``: the references at 64² in ``refs.chars`` order. The characters the net was
    not trained for (a checkpoint widened after it) take ``blend``'s target."""
    if ranking is None or ranking.by != "references" or library.outlines is None:
        return Target(img64, img256, [("synthesized", 1.0)])
    known = [j for j, c in enumerate(chars) if c in net.cfg.chars]
    if len(known) == len(chars):
        return _synthesized(net, library, ranking, refs, chars, img64, img256, synth_distance, ref_images)
    if not known or any(c not in net.cfg.chars for c in refs.chars):
        return blend(library, ranking, chars, img64, img256, synth_distance, s)
    drawn_by_net = set(known)
    rest = [j for j in range(len(chars)) if j not in drawn_by_net]
    sub = _synthesized(net, library, ranking, refs, "".join(chars[j] for j in known), img64[known],
                       img256[known], synth_distance, ref_images)
    other = blend(library, ranking, "".join(chars[j] for j in rest), img64[rest], img256[rest], synth_distance, s)
    images64, images256 = np.empty_like(img64), np.empty_like(img256)  # each glyph drawn by one of the two, once
    images64[known], images256[known] = sub.images64, sub.images256
    images64[rest], images256[rest] = other.images64, other.images256
    return Target(images64, images256, sub.weights)


@torch.no_grad()
def _synthesized(net, library, ranking, refs, chars: str, img64: np.ndarray, img256: np.ndarray,
                 synth_distance: float, ref_images: np.ndarray) -> Target:
    k, tau = net.cfg.k, float(net.log_tau.detach().exp())
    idx, dist = ranking.nearest(k)
    drawn, have = _retrieved(library, idx, chars)
    small = _pool4(drawn.reshape(-1, 256, 256)).reshape(len(idx), len(chars), 64, 64)
    if len(idx) < k:  # a style map smaller than the net's k: the missing fonts lack every glyph
        pad = k - len(idx)
        small = np.concatenate([small, np.zeros((pad, *small.shape[1:]), np.float32)])
        have = np.concatenate([have, np.zeros((pad, len(chars)), bool)])
        dist = np.concatenate([dist, np.full(pad, 1.0)])
    n = len(chars)
    S = torch.from_numpy(np.ascontiguousarray(img64, np.float32))
    R = torch.from_numpy(small.transpose(1, 0, 2, 3).copy())
    hv = torch.from_numpy(have.T.astype(np.float32))
    d = torch.from_numpy(np.concatenate([[synth_distance], dist]).astype(np.float32))[None].expand(n, -1)
    slots = [chars.index(c) for c in refs.chars]
    pairs = torch.from_numpy(np.stack([ref_images, small[0][slots], img64[slots]], 1).astype(np.float32))[None]
    style = net.style(pairs, torch.ones(1, len(slots), dtype=torch.bool)).expand(n, -1)
    out = net(S, R, hv, d, style, torch.tensor([net.cfg.chars.index(c) for c in chars], dtype=torch.long))
    edit = torch.nn.functional.interpolate((out - net.blend(S, R, hv, d))[:, None], scale_factor=4,
                                           mode="bilinear")[:, 0].numpy()
    w = weights(synth_distance, dist[:len(idx)], tau)
    out256 = np.clip(_mix(img256, drawn, have[:len(idx)], w) + edit, 0.0, 1.0)
    names = _names(library, idx, w)
    return Target(out.numpy(), out256.astype(np.float32), names + [("retrieval-conditioned synthesis", 1.0)])
