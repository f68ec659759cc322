"""The paper's evaluation, measured here (Tables 1 and 3, §4.9, the compactness figure).

    python -m model.evaluate --data DIR [--split test] [--n 100] [--out docs/eval.md]
        [--checkpoint assets/deepvecfont.pt] [--style-map assets/style_map.npz] [--samples 20]

For n fonts of the split (spread evenly over it), with A B a b as references, on the 48
other glyphs at 256² (cairosvg, ink = 1): mean L1 and IoU (ink > 0.5) against the ground
truth, and commands per glyph, for
- raw: the best-scoring sampled model candidate, unrefined (the paper's w/o R);
- each candidate source alone, refined (``model``: the paper's w/ R; ``nearest``: the k
  nearest training fonts, §4.9's "refining the most similar fonts"; ``trace``: the
  synthesized image traced and simplified), and the pool, with the share of glyphs each
  source wins in the pool;
- retrieval: the training font whose A B a b look most like the references, as it is;
- vtracer: the synthesized 256² image traced, as it is;
- image: the synthesized (super-resolved) image itself, for reference;
the validation losses (image L1, MDN, command CE) for N_r = 1, 2, 4, 8 references
(Table 3), and how letter-like random draws from the prior are (``prior_legibility``).
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import sys
import time

import numpy as np
import torch

from model import cpu_threads
from model.outline.glyph import CHARS, GlyphTensor, command_count, decode, path_data, render

REF_SETS = {1: "A", 2: "Aa", 4: "ABab", 8: "ABCDabcd"}
# A test font whose A B a b are this close (mean L1, 64²) to a training font's is a twin of
# it under another family name (TeX Gyre Termes / TeXGyreTermesX, IndUni-P / Free Paladin …):
# the family split cannot see that, so the evaluation also reports the fonts without one.
TWIN_L1 = 0.01
# a code "reads as a font" when at least this share of its 52 images reads as the right letter
READ_FONT = 0.75


def iou(a, b):
    a, b = a > 0.5, b > 0.5
    union = (a | b).sum((-1, -2))
    return np.where(union > 0, (a & b).sum((-1, -2)) / np.maximum(union, 1), 1.0)


def font_outlines(split, row):
    shard, j = split.locate(row)
    types, args, pos = shard["types"][j], shard["args"][j], shard["pos"][j]
    return {c: decode(GlyphTensor(np.asarray(types[i]), np.asarray(args[i]), np.asarray(pos[i])))
            for i, c in enumerate(CHARS)}


def evaluate(data: str, split_name: str, n: int, checkpoint: str, style_map: str, samples: int = 20,
             k_nearest: int = 1, progress: bool = True, nearest: str | None = None) -> dict:
    from tqdm import tqdm

    from model.data.corpus import load_split
    from model.synthesis.studio import DEFAULT_NEAREST, SOURCES, References, Studio
    from model.synthesis.trace import trace

    studio = Studio(checkpoint, style_map, nearest=nearest or DEFAULT_NEAREST)
    split = load_split(data, split_name)
    train = load_split(data, "train")
    rows = np.unique(np.linspace(0, len(split) - 1, min(n, len(split))).astype(int))
    ref_chars = list("ABab")
    others = [c for c in CHARS if c not in ref_chars]
    oi = [CHARS.index(c) for c in others]
    ri = [CHARS.index(c) for c in ref_chars]
    train_refs = np.stack([np.asarray(train.get("images", r))[ri] for r in range(len(train))]).astype(np.float32) / 255
    sources = [s for s in SOURCES if s != "nearest" or studio.nearest is not None]
    methods = ("raw", *sources, "pool", "retrieval", "vtracer", "image")
    l1 = {m: [] for m in methods}
    ious = {m: [] for m in methods}
    cmds = {m: [] for m in ("gt", *methods[:-1])}
    wins, twins = [], []
    seconds, fine_counts, codes, logvars = [], [], [], []
    for row in tqdm(rows, desc="evaluating", disable=not progress, file=sys.stderr):
        gt = font_outlines(split, int(row))
        gt_img = render([path_data(gt[c]) for c in others], 256)
        refs = References(ref_chars, {c: gt[c] for c in ref_chars},
                          {c: float(split.get("advance", int(row))[CHARS.index(c)]) for c in ref_chars})
        t = time.perf_counter()
        z, logvar = studio.posterior(refs)
        codes.append(z)
        logvars.append(logvar)
        res = studio.generate(z, refs, samples=samples, refine=True, sources=sources, k_nearest=k_nearest)
        seconds.append(time.perf_counter() - t)
        fine_counts.append(sum(x.stage == "fine" for c in others for x in res.pool[c]))
        # each source alone: its best after the 64² stage, refined to the end
        missing = [(c, min(mine, key=lambda x: x.coarse_score)) for c in others for s in sources
                   if (mine := [x for x in res.pool[c] if x.source == s]) and
                   min(mine, key=lambda x: x.coarse_score).stage != "fine"]
        studio._fine(res, missing)

        def best_of(c, s, stage="fine"):
            mine = [x for x in res.pool[c] if x.source == s]
            if not mine:
                return []
            if stage == "raw":
                return min(mine, key=lambda x: x.raw_score).raw
            return min((x for x in mine if x.stage == "fine"), key=lambda x: x.coarse_score).outline

        font_wins = {s: 0 for s in sources}
        for c in others:
            if c in res.choice:
                font_wins[res.pool[c][res.choice[c]].source] += 1
        wins.append(font_wins)
        ref_img = np.asarray(split.get("images", int(row)))[ri].astype(np.float32) / 255
        dist = np.abs(train_refs - ref_img[None]).mean((1, 2, 3))
        best = int(np.argmin(dist))
        twins.append(bool(dist[best] < TWIN_L1))
        retr = font_outlines(train, best)
        outs = {"raw": [best_of(c, "model", "raw") for c in others]}
        outs.update({s: [best_of(c, s) for c in others] for s in sources})
        outs["pool"] = [res.final.get(c) or [] for c in others]
        outs["retrieval"] = [retr[c] for c in others]
        outs["vtracer"] = [trace(res.images256[i]) for i in oi]
        for m, glyphs in outs.items():
            img = render([path_data(g) for g in glyphs], 256)
            l1[m].append(np.abs(img - gt_img).mean((1, 2)))
            ious[m].append(iou(img, gt_img))
            cmds[m].append([command_count(g) for g in glyphs])
        synth = res.images256[oi]
        l1["image"].append(np.abs(synth - gt_img).mean((1, 2)))
        ious["image"].append(iou(synth, gt_img))
        cmds["gt"].append([command_count(gt[c]) for c in others])
    def tabulate(keep):
        sel = lambda lists: np.concatenate([v for v, k in zip(lists, keep) if k])  # noqa: E731
        table = {m: {"l1": float(np.mean(sel(l1[m]))), "iou": float(np.mean(sel(ious[m])))} for m in methods}
        for m in cmds:
            if m in table:
                table[m]["commands"] = float(np.mean(sel(cmds[m])))
        total = max(1, sum(w[s] for w, k in zip(wins, keep) if k for s in sources))
        for s in sources:
            table[s]["wins"] = sum(w[s] for w, k in zip(wins, keep) if k) / total
        return table

    table = tabulate([True] * len(rows))
    clean = [not t for t in twins]
    table_clean = tabulate(clean) if any(clean) else None
    nr = validation_by_refs(studio, split, rows)
    prior = prior_legibility(studio, train, {"test fonts' μ": np.stack(codes)})
    spread = posterior_spread(np.stack(codes), np.stack(logvars)) if len(codes) > 1 else None
    return {"prior": prior, "spread": spread, "fonts": int(len(rows)), "table": table, "table_no_twin": table_clean,
            "twins": int(sum(twins)), "gt_commands": float(np.mean(np.concatenate(cmds["gt"]))),
            "by_refs": nr, "seconds_per_font": float(np.mean(seconds)), "samples": samples,
            "k_nearest": k_nearest, "sources": sources, "fine_per_glyph": float(np.mean(fine_counts)) / len(others)}


class LetterReader:
    """A nearest-neighbour letter classifier: its bank is the 52 glyph images of ``fonts``
    fonts (spread evenly over ``images``, (fonts, 52, S, S) in [0, 1]) at S/2 (L2 distance);
    an image is read as its nearest bank glyph's letter, case folded."""

    FOLDED = torch.tensor([CHARS.index(c.upper()) for c in CHARS])  # A and a → the same letter

    def __init__(self, images: np.ndarray, fonts: int = 600):
        pick = self.pick(len(images), fonts)
        self.bank = self._small(np.asarray(images)[pick])
        self.label = self.FOLDED.repeat(len(pick))
        self.bank_sq = (self.bank * self.bank).sum(1)

    @staticmethod
    def pick(n: int, fonts: int) -> np.ndarray:
        return np.unique(np.linspace(0, n - 1, min(fonts, n)).astype(int))

    @classmethod
    def from_split(cls, split, fonts: int = 600) -> "LetterReader":
        """Reads only the bank's fonts from the shards."""
        rows = cls.pick(len(split), fonts)
        return cls(np.stack([np.asarray(split.get("images", int(r))) for r in rows]).astype(np.float32) / 255, fonts)

    @staticmethod
    def _small(x) -> torch.Tensor:
        x = torch.as_tensor(np.asarray(x, np.float32))
        return torch.nn.functional.avg_pool2d(x.reshape(-1, 1, *x.shape[-2:]), 2).flatten(1)

    def read(self, images) -> torch.Tensor:
        """(n, S, S) → the folded character index each image reads as."""
        q = self._small(images)
        return self.label[(self.bank_sq[None] - 2 * q @ self.bank.T).argmin(1)]  # |q|² left out: same per row

    def rate(self, images52) -> float:
        """The share of a font's 52 images (in CHARS order) read as the letter they should be."""
        return float((self.read(images52) == self.FOLDED).float().mean())


@torch.no_grad()
def prior_legibility(studio, train, codes: dict, n: int = 64, seed: int = 0, bank_fonts: int = 600) -> dict:
    """How letter-like the prior's draws are, for random codes z ~ N(0, I) and, to compare,
    the given codes (e.g. the test fonts' μ):
    - ``nearest_font_l1``: mean L1 at 64² between a code's 52 synthesized images and the
      closest training font's own 52 images;
    - ``letter_rate``: the share of the 52 images that a nearest-neighbour classifier reads
      as the letter asked for (case folded: o and O count alike), its bank being the 52
      glyphs of ``bank_fonts`` training fonts at 32² (L2). An image that looks like no
      letter, or like another one, misses;
    - ``fonts_read``: the share of codes with at least READ_FONT of their images read right.
    The same draws are also scaled to the app's default temperature.
    A KL weight too small for the latent leaves holes in N(0, I) whose draws look like no
    font at all."""
    imgs = np.stack([np.asarray(train.get("images", r)) for r in range(len(train))]).astype(np.float32) / 255
    flat = torch.from_numpy(imgs.reshape(len(train), -1))
    reader = LetterReader(imgs, bank_fonts)
    from model.synthesis.studio import RANDOM_TEMPERATURE

    draws = np.random.default_rng(seed).standard_normal((n, studio.cfg.latent)).astype(np.float32)
    t = RANDOM_TEMPERATURE
    sets = {"random N(0, I)": draws, f"random N(0, {t:g}² I) (the app's default)": draws * t, **codes}
    out = {}
    for name, zs in sets.items():
        best, decoded = [], []
        for z in zs:
            zt = torch.from_numpy(np.asarray(z, np.float32))[None].expand(len(CHARS), -1)
            decoded.append(studio.model.decode_image(zt, torch.arange(len(CHARS))))
        for s in range(0, len(decoded), 16):  # cdist: no (fonts × pixels) temporaries
            q = torch.stack(decoded[s:s + 16]).flatten(1)
            best += (torch.cdist(q, flat, p=1).min(1).values / flat.shape[1]).tolist()
        hits = [reader.rate(img) for img in decoded]
        out[name] = {"codes": len(zs), "nearest_font_l1": float(np.mean(best)), "letter_rate": float(np.mean(hits)),
                     "fonts_read": float(np.mean(np.array(hits) >= READ_FONT))}
    return out


def prior_report(data: str, checkpoint: str, n: int = 64, fonts: int = 64) -> dict:
    """The prior's legibility alone (``--prior-only``): random codes against the μ of
    ``fonts`` test fonts encoded from their A B a b."""
    from model.data.corpus import load_split
    from model.synthesis.studio import References, Studio

    studio = Studio(checkpoint, None, nearest=None)
    split, train = load_split(data, "test"), load_split(data, "train")
    rows = np.unique(np.linspace(0, len(split) - 1, min(fonts, len(split))).astype(int))
    post = []
    for row in rows:
        gt = font_outlines(split, int(row))
        post.append(studio.posterior(References(list("ABab"), {c: gt[c] for c in "ABab"})))
    mu, logvar = (np.stack(x) for x in zip(*post))
    return {"prior": prior_legibility(studio, train, {"test fonts' μ": mu}, n=n),
            "spread": posterior_spread(mu, logvar)}


def posterior_spread(mu: np.ndarray, logvar: np.ndarray) -> dict:
    """How far the fonts' codes fill the prior: per latent dimension the variance of their
    aggregate posterior (var μ + mean σ², 1 where it matches N(0, I)) and ``aggregate_kl``,
    the term ``w_agg`` trains (0 where the moments match)."""
    from model.nets.deepvecfont import aggregate_kl, aggregate_moments

    mu, logvar = torch.from_numpy(mu), torch.from_numpy(logvar)
    q = np.quantile(aggregate_moments(mu, logvar)[1].numpy(), [0.1, 0.5, 0.9])
    return {"fonts": int(len(mu)), "var_p10": float(q[0]), "var_median": float(q[1]), "var_p90": float(q[2]),
            "aggregate_kl": float(aggregate_kl(mu, logvar))}


def prior_markdown(prior: dict, spread: dict | None = None) -> list:
    lines = ["How letter-like the latent prior is: mean L1 (64²) between a code's 52 synthesized images "
             "and the closest training font's 52 images; the share of the 52 images a nearest-neighbour "
             "reader (52 glyphs of 600 training fonts, 32², case folded) reads as the letter asked for; and "
             f"the share of codes with at least {READ_FONT:.0%} of their images read right:", "",
             "| codes | n | L1 to the closest training font ↓ | letters read right ↑ | codes that read as a font ↑ |",
             "|---|---|---|---|---|"]
    for k, v in prior.items():
        lines.append(f"| {k} | {v['codes']} | {v['nearest_font_l1']:.4f} | {v['letter_rate']:.1%} | {v['fonts_read']:.0%} |")
    if spread:
        s = spread
        lines += ["", f"Spread of the {s['fonts']} test fonts' codes (variance of their aggregate posterior per "
                  f"latent dimension, 1 = the prior's): 10 / 50 / 90 % quantiles {s['var_p10']:.2f} / "
                  f"{s['var_median']:.2f} / {s['var_p90']:.2f}; aggregate KL {s['aggregate_kl']:.3f} nats per dimension."]
    return lines


@torch.no_grad()
def validation_by_refs(studio, split, rows) -> dict:
    """Table 3: validation losses with 1, 2, 4 and 8 references (z = μ)."""
    from model.training.loop import Batcher

    cfg = studio.model.cfg
    batcher = Batcher(split, cfg, seed=0)
    out = {}
    for k, refs in REF_SETS.items():
        ri = [CHARS.index(c) for c in refs]
        targets = [i for i in range(len(CHARS)) if CHARS[i] not in "ABCDabcd"][::5]
        sums, nb = {}, 0
        for s in range(0, len(rows), 16):
            b = batcher.batch(rows=rows[s:s + 16], refs=ri, target_chars=targets)
            losses = studio.model(b, None, None, sample_z=False)
            for key in ("l1", "mdn", "ce"):
                sums[key] = sums.get(key, 0.0) + float(losses[key])
            nb += 1
        out[k] = {key: v / nb for key, v in sums.items()}
    return out


def to_markdown(r: dict, checkpoint: str, data: str, split: str) -> str:
    t = r["table"]
    names = {"raw": "raw model sample (w/o R)", "model": "model samples refined (w/ R, the paper)",
             "nearest": f"nearest fonts refined (k = {r['k_nearest']}, §4.9)",
             "trace": "traced image, simplified, refined", "pool": "**pool** (the default)",
             "retrieval": "retrieval (most similar font, as it is)", "vtracer": "vtracer on the synthesized image, as it is",
             "image": "synthesized image (SR 256²)"}
    lines = [
        "# Evaluation", "",
        f"- date: {datetime.date.today().isoformat()}",
        f"- checkpoint: `{checkpoint}`",
        f"- data: `{data}`, split `{split}`, {r['fonts']} fonts, references A B a b, the 48 other glyphs, 256²",
        f"- machine: {platform.machine()}, {os.cpu_count()} cores, torch {torch.__version__}; "
        f"{r['seconds_per_font']:.1f} s per font (pool generation with refinement, N_s = {r['samples']}, "
        f"sources {', '.join(r['sources'])}; {r['fine_per_glyph']:.2f} candidates per glyph refined to 256²)",
        f"- command: `python -m model.evaluate --data {data} --split {split} --n {r['fonts']}`",
        "- L1 and IoU against the ground truth; wins: share of glyphs where the pool chose that source", "",
        "| method | L1 ↓ | IoU ↑ | commands per glyph | pool wins |", "|---|---|---|---|---|",
    ]
    def rows_of(t):
        out = []
        for m in ("raw", *r["sources"], "pool", "retrieval", "vtracer", "image"):
            c = f"{t[m]['commands']:.1f}" if "commands" in t[m] else "–"
            w = f"{100 * t[m]['wins']:.0f}%" if "wins" in t[m] else ""
            out.append(f"| {names[m]} | {t[m]['l1']:.4f} | {t[m]['iou']:.3f} | {c} | {w} |")
        return out

    lines += rows_of(t)
    lines.append(f"| ground truth | 0 | 1 | {r['gt_commands']:.1f} | |")
    if r.get("table_no_twin"):
        lines += ["", f"{r['twins']} of the {r['fonts']} test fonts have a twin in the training split (their A B a b "
                  f"within mean L1 {TWIN_L1} of a training font's: the same design under another family name), "
                  "which retrieval finds. Without them "
                  f"({r['fonts'] - r['twins']} fonts):", "",
                  "| method | L1 ↓ | IoU ↑ | commands per glyph | pool wins |", "|---|---|---|---|---|"]
        lines += rows_of(r["table_no_twin"])
    lines += ["", "Validation losses by number of references (Table 3), z = μ:", "",
              "| N_r | references | image L1 | MDN | command CE |", "|---|---|---|---|---|"]
    for k, v in r["by_refs"].items():
        lines.append(f"| {k} | {REF_SETS[int(k)]} | {v['l1']:.4f} | {v['mdn']:.4f} | {v['ce']:.4f} |")
    if "prior" in r:
        lines += [""] + prior_markdown(r["prior"], r.get("spread"))
    return "\n".join(lines) + "\n"


def main(argv=None):
    from model.synthesis.studio import DEFAULT_CHECKPOINT, DEFAULT_STYLE_MAP

    p = argparse.ArgumentParser(prog="python -m model.evaluate")
    p.add_argument("--data", required=True)
    p.add_argument("--split", default="test")
    p.add_argument("--n", type=int, default=100)
    p.add_argument("--out", default="docs/eval.md")
    p.add_argument("--checkpoint", default=DEFAULT_CHECKPOINT)
    p.add_argument("--style-map", default=DEFAULT_STYLE_MAP)
    p.add_argument("--samples", type=int, default=20)
    p.add_argument("--k-nearest", type=int, default=1)
    p.add_argument("--prior-only", action="store_true",
                   help="only how letter-like random codes are (printed; --out is left alone)")
    a = p.parse_args(argv)
    torch.set_num_threads(cpu_threads())
    if a.prior_only:
        rep = prior_report(a.data, a.checkpoint)
        print(json.dumps(rep))
        print("\n".join(prior_markdown(rep["prior"], rep["spread"])))
        return 0
    r = evaluate(a.data, a.split, a.n, a.checkpoint, a.style_map, a.samples, a.k_nearest)
    md = to_markdown(r, os.path.relpath(a.checkpoint), a.data, a.split)
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    with open(a.out, "w") as f:
        f.write(md)
    with open(os.path.splitext(a.out)[0] + ".json", "w") as f:
        json.dump(r, f, indent=1)
    print(md)
    return 0


if __name__ == "__main__":
    sys.exit(main())
