"""The paper's evaluation, measured here (Tables 1 and 3, §4.9, the compactness figure).

    python -m model.evaluate --data DIR [--split test] [--n 100] [--out docs/eval.md]
        [--checkpoint assets/deepvecfont.pt] [--style-map assets/style_map.npz] [--samples 20]

(the command line is ``model.cli.evaluate``). For n fonts of the split (spread evenly over
it), with A B a b as references, on the 48 other glyphs at 256² (cairosvg, ink = 1): mean L1
and IoU (ink > 0.5) against the ground truth, and commands per glyph, for
- raw: the best-scoring sampled model candidate, unrefined (the paper's w/o R);
- each candidate source alone, refined (``model``: the paper's w/ R; ``nearest``: the k
  nearest training fonts, §4.9's "refining the most similar fonts"; ``trace``: the
  synthesized image traced and simplified), and the pool, with the share of glyphs each
  source wins in the pool (``model.synthesis.pipeline``);
- retrieval: the training font whose A B a b look most like the references (their 64² L1,
  searched over the whole training split), as it is; ``retrieved``: the font the product's own
  retrieval (``model.synthesis.retrieval``: the shortlist nearest in code, ranked by the
  references) puts first, as it is;
- vtracer: the synthesized 256² image traced, as it is;
- image: the target the candidates were judged against (``model.synthesis.target``), and
  synthesized: DeepVecFont's own (super-resolved) image, for reference;
the outline measures of ``model.report.outline_quality`` (turning error, topology, the
references' L1, FontForge's validate on font.otf, tesseract beside the source font), the
validation losses (image L1, MDN, command CE) for N_r = 1, 2, 4, 8 references
(Table 3), and how letter-like random draws from the prior are (``prior_legibility``, the
draws of ``model.synthesis.latent``). ``write_report`` writes the Markdown (``docs/eval.md``)
and the numbers beside it as JSON.
"""
from __future__ import annotations

import dataclasses
import datetime
import json
import math
import os
import platform
import sys
import tempfile
import time
from types import MappingProxyType

import numpy as np
import torch
from tqdm import tqdm

from model import DEFAULT_NEAREST
from model.data.batches import Batcher
from model.data.dataset import load_split
from model.data.twins import TWIN_L1  # the same design under two names: model.data.twins
from model.nets.deepvecfont import aggregate_kl, aggregate_moments
from model.outline.glyph import CHARS, GlyphError, GlyphTensor, command_count, decode, path_data, render
from model.outline.fonts import display_names
from model.report import identity as I
from model.report import nonletters
from model.report import outline_quality as Q
from model.synthesis.latent import random_latent
from model.synthesis import stages
from model.synthesis.limits import check_settings
from model.synthesis.settings import DEFAULTS, Settings
from model.synthesis.sources import NAMES as SOURCES, check_names
from model.synthesis.references import References
from model.synthesis.studio import Design, Studio, options
from model.synthesis.trace import trace

REF_SETS = {1: "A", 2: "Aa", 4: "ABab", 8: "ABCDabcd"}
REF_CHARS = list("ABab")  # the references of every evaluated font
REF_INDEX = [CHARS.index(c) for c in REF_CHARS]
OTHERS = [c for c in CHARS if c not in REF_CHARS]  # the 48 glyphs measured
# a code "reads as a font" when at least this share of its 52 images reads as the right letter
READ_FONT = 0.75


_TRUE, _FALSE = ("1", "true", "yes", "on"), ("0", "false", "no", "off")


def _setting_value(name: str, text: str, default):
    """One ``--set`` value parsed by the type of the setting's default."""
    text = text.strip()
    if isinstance(default, bool):
        if text.lower() not in _TRUE + _FALSE:
            raise ValueError(f"--set {name}: true or false, not {text!r}")
        return text.lower() in _TRUE
    if isinstance(default, int):
        try:
            return int(text)
        except ValueError:
            raise ValueError(f"--set {name}: a whole number, not {text!r}") from None
    if isinstance(default, float):
        try:
            v = float(text)
        except ValueError:
            raise ValueError(f"--set {name}: a number, not {text!r}") from None
        if not math.isfinite(v):
            raise ValueError(f"--set {name}: a finite number, not {text!r}")
        return v
    if isinstance(default, tuple):
        kind = type(default[0]) if default else str
        parts = [p.strip() for p in text.strip("()[] ").split(",") if p.strip()]
        if not parts:
            raise ValueError(f"--set {name}: one value or more, separated by commas")
        return tuple(_setting_value(name, p, kind()) for p in parts)
    if isinstance(default, str):
        return text
    raise ValueError(f"--set {name}: a table ({type(default).__name__}) cannot be set from the command line")


def parse_settings(assignments: list, base: Settings = DEFAULTS) -> tuple:
    """``--set NAME=VALUE`` assignments → (``dataclasses.replace(base, **values)``, values): each
    value parsed by its field's type (int, float, bool, a tuple of its elements' type, split at
    commas), the whole checked as the command line's settings are (``check_settings``, the source
    names). Raises ValueError with a one-line message: an unknown name, a value of the wrong type."""
    names = {f.name for f in dataclasses.fields(Settings)}
    values = {}
    for a in assignments:
        name, eq, text = a.partition("=")
        name = name.strip()
        if not eq or not name:
            raise ValueError(f"--set takes NAME=VALUE, not {a!r}")
        if name not in names:
            raise ValueError(f"--set: no setting named {name!r} (the fields of model.synthesis.settings.Settings)")
        default = getattr(base, name)
        if isinstance(default, MappingProxyType):
            raise ValueError(f"--set {name}: a table cannot be set from the command line")
        values[name] = _setting_value(name, text, default)
    try:
        if "sources" in values:
            values["sources"] = check_names(",".join(values["sources"]))
        settings = dataclasses.replace(base, **values)
        check_settings(settings)
    except GlyphError as e:
        raise ValueError(f"--set: {e}") from None
    return settings, values


def iou(a, b):
    a, b = a > 0.5, b > 0.5
    union = (a | b).sum((-1, -2))
    return np.where(union > 0, (a & b).sum((-1, -2)) / np.maximum(union, 1), 1.0)


def font_outlines(split, row):
    shard, j = split.locate(row)
    types, args, pos = shard["types"][j], shard["args"][j], shard["pos"][j]
    return {c: decode(GlyphTensor(np.asarray(types[i]), np.asarray(args[i]), np.asarray(pos[i])))
            for i, c in enumerate(CHARS)}


class _Tally:
    """Per-font measurements of one evaluation run, and their tables."""

    def __init__(self, methods: tuple, sources: list):
        self.methods, self.sources = methods, sources
        self.l1 = {m: [] for m in methods}
        self.ious = {m: [] for m in methods}
        self.cmds = {m: [] for m in ("gt", *methods)}
        self.wins, self.twins = [], []
        self.seconds, self.fine_counts, self.codes, self.logvars = [], [], [], []

    def add(self, method: str, img: np.ndarray, gt_img: np.ndarray, glyphs: list | None = None):
        self.l1[method].append(np.abs(img - gt_img).mean((1, 2)))
        self.ious[method].append(iou(img, gt_img))
        if glyphs is not None:
            self.cmds[method].append([command_count(g) for g in glyphs])

    def table(self, keep: list) -> dict:
        def sel(lists):
            return np.concatenate([v for v, k in zip(lists, keep) if k])

        table = {m: {"l1": float(np.mean(sel(self.l1[m]))), "iou": float(np.mean(sel(self.ious[m])))}
                 for m in self.methods}
        for m in self.cmds:
            if m in table and self.cmds[m]:  # images (synthesized, target) have no commands
                table[m]["commands"] = float(np.mean(sel(self.cmds[m])))
        total = max(1, sum(w[s] for w, k in zip(self.wins, keep) if k for s in self.sources))
        for s in self.sources:
            table[s]["wins"] = sum(w[s] for w, k in zip(self.wins, keep) if k) / total
        return table


def best_of(res, c: str, source: str, stage: str = "fine"):
    """A source's best outline of a glyph: unrefined by its cheap score (``stage="raw"``),
    else the fine one that was best after 64²; [] where the source has none."""
    mine = [x for x in res.pool[c] if x.source == source]
    if not mine:
        return []
    if stage == "raw":
        return min(mine, key=lambda x: x.raw_score).raw
    return min((x for x in mine if x.stage == "fine"), key=lambda x: x.coarse_score).outline


def each_source_refined(res, sources, chars=OTHERS) -> None:
    """Each source alone: its best candidate of every glyph after the 64² stage, refined to the
    end where the pool did not (in place; ``best_of`` then finds it)."""
    missing = [(c, min(mine, key=lambda x: x.coarse_score)) for c in chars for s in sources
               if (mine := [x for x in res.pool[c] if x.source == s]) and
               min(mine, key=lambda x: x.coarse_score).stage != "fine"]
    stages.fine(res.brief, missing)


def _generate_font(studio, split, row: int, tally: _Tally, settings: Settings):
    """One test font: its ground truth, and its pool generated from A B a b with ``settings`` and
    refined, each source's best refined to the end too → (ground truth outlines, result)."""
    sources = tally.sources
    gt = font_outlines(split, row)
    refs = References(REF_CHARS, {c: gt[c] for c in REF_CHARS},
                      {c: float(split.get("advance", row)[CHARS.index(c)]) for c in REF_CHARS})
    t = time.perf_counter()
    z, logvar = studio.posterior(refs)
    tally.codes.append(z)
    tally.logvars.append(logvar)
    res = studio.make_font(Design(z, refs, "", {}), settings)
    tally.seconds.append(time.perf_counter() - t)
    tally.fine_counts.append(sum(x.stage == "fine" for c in OTHERS for x in res.pool[c]))
    each_source_refined(res, sources)
    font_wins = {s: 0 for s in sources}
    for c in OTHERS:
        if c in res.choice:
            font_wins[res.pool[c][res.choice[c]].source] += 1
    tally.wins.append(font_wins)
    return gt, res


def _retrieve(split, train, train_refs: np.ndarray, row: int, tally: _Tally) -> dict:
    """The training font whose A B a b look most like this font's (its outlines), and
    whether it is a twin (``TWIN_L1``)."""
    ref_img = np.asarray(split.get("images", row))[REF_INDEX].astype(np.float32) / 255
    dist = np.abs(train_refs - ref_img[None]).mean((1, 2, 3))
    best = int(np.argmin(dist))
    tally.twins.append(bool(dist[best] < TWIN_L1))
    return font_outlines(train, best)


def _retrieved(studio, res) -> list:
    """The closest font of the product's retrieval, as it is ([] where it lacks a glyph)."""
    if res.retrieval is None or studio.nearest is None:
        return [[] for _ in OTHERS]
    return studio.library.glyphs(res.retrieval.order[0], OTHERS)


def _groups(entry: dict, advances: np.ndarray) -> list:
    """The report groups a test font belongs to: its source (Debian / Google Fonts) and
    whether it is monospace (its 52 letters' advances within 1 % of one another)."""
    out = [{"fontsource": "Google Fonts", "debian": "Debian"}.get(entry.get("source"), "other sources")]
    adv = np.asarray(advances, np.float64)[:len(CHARS)]
    if adv.size and np.all(np.isfinite(adv)) and adv.min() > 0 and adv.max() - adv.min() <= 0.01 * adv.max():
        out.append("monospace")
    return out


def _quality(studio, res, split, row: int, gt: dict, outs: dict, gt_img: np.ndarray) -> dict:
    """The outline measures of ``model.report.outline_quality`` for one font: turning error and
    topology mismatches of the pool and of retrieval against the truth, the references' L1 to
    the glyphs given, and — on the written font.otf — FontForge's flags and tesseract's error
    rate beside the source font's."""
    truth = [gt[c] for c in OTHERS]
    q = {}
    for m in ("pool", "retrieval"):
        q[f"turning_{m}"] = Q.turning_error(outs[m], truth)
        q[f"topology_{m}"] = Q.topology_mismatches(render([path_data(g) for g in outs[m]], 256), gt_img)
    given = render([path_data(gt[c]) for c in REF_CHARS], 256)
    back = render([path_data(res.final.get(c) or []) for c in REF_CHARS], 256)
    q["reference_l1"] = float(np.abs(given - back).mean())
    with tempfile.TemporaryDirectory(prefix="dvf-eval-") as tmp:
        studio.write(res, os.path.join(tmp, "font"), "Eval Font")
        font = os.path.join(tmp, "font", "font.otf")
        q["fontforge"] = Q.fontforge_counts(font)
        q["coverage"] = nonletters.covered(os.path.join(tmp, "font", "font.ttf"))
        try:
            q["cer"], q["cer_source"] = Q.cer_pair(font, split.fonts[row]["path"])
        except OSError:  # a source Pillow's FreeType cannot open (e.g. a Type 1 font)
            q["cer"], q["cer_source"] = Q.cer_pair(font, font)[0], float("nan")
    return q


def quality_table(rows: list) -> dict:
    """Means over fonts of ``_quality``'s numbers (FontForge flags as the share of glyphs)."""
    out = {k: float(np.nanmean([r[k] for r in rows])) for k in
           ("turning_pool", "turning_retrieval", "topology_pool", "topology_retrieval", "reference_l1", "cer",
            "cer_source")}
    ff = [r["fontforge"] for r in rows if r.get("fontforge")]
    if ff:
        glyphs = sum(f["glyphs"] for f in ff)
        out["fontforge"] = {k: sum(f[k] for f in ff) / max(glyphs, 1) for k in Q.FONTFORGE_FLAGS.values()}
    return out


def quality_markdown(q: dict) -> list:
    lines = ["", "Outlines as a type designer sees them (pool; `model/report/outline_quality.py`):", "",
             "| measure | pool | retrieval |", "|---|---|---|",
             f"| turning error (mean \\|log ratio\\| per letter) ↓ | {q['turning_pool']:.3f} | "
             f"{q['turning_retrieval']:.3f} |",
             f"| letters per font whose parts/holes differ from the truth ↓ | {q['topology_pool']:.2f} | "
             f"{q['topology_retrieval']:.2f} |",
             f"| references' L1 to the glyphs given (256²) | {q['reference_l1']:.4f} | |",
             f"| tesseract character error rate, pangrams at 48 px (source font: {q['cer_source']:.1%}) | "
             f"{q['cer']:.1%} | |"]
    if "fontforge" in q:
        lines.append("| FontForge validate on font.otf, share of glyphs: " + ", ".join(
            f"{k.replace('_', ' ')} {v:.1%}" for k, v in q["fontforge"].items()) + " | | |")
    return lines


IDENTITY = ("model", "nearest", "trace", "pool", "retrieval")  # the outputs whose identity is measured


def identity_report(lib, rows: dict, keep: list | None = None) -> dict:
    """The identity tables of ``model.report.identity`` from per-source lists of its rows (one per
    font; ``keep``: which fonts count)."""
    def table(keep):
        return {m: I.summarize([r for r, k in zip(v, keep) if k]) for m, v in rows.items()}

    n = len(next(iter(rows.values()), []))
    keep = keep or [True] * n
    return {"table": table(keep), "library_fonts": len(lib), "library_seconds": round(lib.seconds, 2),
            "library_built": lib.built,
            "rank_seconds": float(np.mean([r["seconds"] for v in rows.values() for r in v])) if n else 0.0}


def evaluate(data: str, split_name: str, n: int, checkpoint: str, style_map: str, samples: int = 20,
             k_nearest: int = 1, progress: bool = True, nearest: str | None = None,
             settings: Settings | None = None, identity_cache: str | None = None, identity: bool = True) -> dict:
    """The evaluation of the module docstring on ``n`` fonts of a split → the report's numbers.
    ``settings``: what the fonts are generated with (``samples``, ``k_nearest`` and the usable
    sources put over it); ``identity``: rank the outputs among the training fonts
    (``model.report.identity``, its renderings cached at ``identity_cache``, default the user's
    cache folder)."""
    studio = Studio(checkpoint, style_map, nearest=nearest or DEFAULT_NEAREST)
    split = load_split(data, split_name)
    train = load_split(data, "train")
    rows = np.unique(np.linspace(0, len(split) - 1, min(n, len(split))).astype(int))
    oi = [CHARS.index(c) for c in OTHERS]
    train_refs = np.stack([np.asarray(train.get("images", r))[REF_INDEX]
                           for r in range(len(train))]).astype(np.float32) / 255
    base = settings or DEFAULTS
    sources = [s for s in base.sources if s != "nearest" or studio.nearest is not None]
    settings = options(base, samples=samples, k_nearest=k_nearest, sources=sources)
    tally = _Tally(("raw", *sources, "pool", "retrieval", "retrieved", "vtracer", "synthesized", "image"), sources)
    lib = I.LibraryImages.cached(studio.library, identity_cache, quiet=not progress) \
        if identity and studio.nearest is not None else None
    who = {m: [] for m in IDENTITY if m in tally.methods}
    quality, groups = [], []
    beyond = nonletters.NonLetters(data, split_name, studio.chars)
    for row in tqdm(rows, desc="evaluating", disable=not progress, file=sys.stderr):
        gt, res = _generate_font(studio, split, int(row), tally, settings)
        beyond.add(int(row), res.final)
        gt_img = render([path_data(gt[c]) for c in OTHERS], 256)
        retr = _retrieve(split, train, train_refs, int(row), tally)
        outs = {"raw": [best_of(res, c, "model", "raw") for c in OTHERS]}
        outs.update({s: [best_of(res, c, s) for c in OTHERS] for s in sources})
        outs["pool"] = [res.final.get(c) or [] for c in OTHERS]
        outs["retrieval"] = [retr[c] for c in OTHERS]
        outs["retrieved"] = _retrieved(studio, res)
        outs["vtracer"] = [trace(res.images256[i]) for i in oi]
        for m, glyphs in outs.items():
            tally.add(m, render([path_data(g) for g in glyphs], 256), gt_img, glyphs)
        tally.add("image", res.images256[oi], gt_img)
        tally.add("synthesized", (res.synthesized[1] if res.synthesized else res.images256)[oi], gt_img)
        groups.append(_groups(split.fonts[int(row)], split.get("advance", int(row))))
        tally.cmds["gt"].append([command_count(gt[c]) for c in OTHERS])
        quality.append(_quality(studio, res, split, int(row), gt, outs, gt_img))
        if lib is not None:
            # a font of the training split is in the library itself: it is left out of the ranking
            truth = I.Truth.of({c: gt[c] for c in OTHERS}, lib.chars, lib.size,
                               row=int(row) if split_name == "train" else None)
            for m in who:
                who[m].append(I.identify(lib, dict(zip(OTHERS, outs[m])), truth))
    table = tally.table([True] * len(rows))
    clean = [not t for t in tally.twins]
    table_clean = tally.table(clean) if any(clean) else None
    by_group = {g: tally.table([g in gs for gs in groups]) for g in sorted({g for gs in groups for g in gs})}
    nr = validation_by_refs(studio, split, rows)
    codes = np.stack(tally.codes)
    prior = prior_legibility(studio, train, {"test fonts' μ": codes})
    spread = posterior_spread(codes, np.stack(tally.logvars)) if len(tally.codes) > 1 else None
    ident = None
    if lib is not None:
        ident = identity_report(lib, who)
        ident["table_no_twin"] = identity_report(lib, who, clean)["table"] if any(clean) and not all(clean) else None
        ident["fonts"] = [{"font": display_names(split.fonts[int(r)])["full_name"],
                           **{m: {k: who[m][i][k] for k in ("rank", "nearest_font", "distance_nearest",
                                                            "distance_truth", "weight_drift")} for m in who}}
                          for i, r in enumerate(rows)]
    changed = {f.name: (list(v) if isinstance(v, tuple) else v) for f in dataclasses.fields(Settings)
               if (v := getattr(settings, f.name)) != getattr(DEFAULTS, f.name) and not isinstance(v, MappingProxyType)}
    return {"prior": prior, "spread": spread, "fonts": int(len(rows)), "table": table, "table_no_twin": table_clean,
            "groups": by_group, "group_sizes": {g: sum(g in gs for gs in groups) for g in by_group},
            "twins": int(sum(tally.twins)), "gt_commands": float(np.mean(np.concatenate(tally.cmds["gt"]))),
            "by_refs": nr, "seconds_per_font": float(np.mean(tally.seconds)), "samples": samples,
            "k_nearest": k_nearest, "sources": sources,
            "fine_per_glyph": float(np.mean(tally.fine_counts)) / len(OTHERS), "quality": quality_table(quality),
            "identity": ident, "settings": changed, "nonletters": beyond.table(),
            "rare": beyond.rare(_shares(studio)),
            "coverage": [q["coverage"] for q in quality]}


def _shares(studio) -> dict:
    """char → the share of the training fonts (the outline asset's) that draw it; {} without it."""
    out = studio.nearest
    if out is None:
        return {}
    present = np.asarray(out.present)
    return {c: float(present[:, i].mean()) for i, c in enumerate(out.chars)}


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
    draws = random_latent(studio.cfg.latent, seed, 1.0, n=n)
    t = DEFAULTS.random_temperature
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
    studio = Studio(checkpoint, None, nearest=None)
    split, train = load_split(data, "test"), load_split(data, "train")
    rows = np.unique(np.linspace(0, len(split) - 1, min(fonts, len(split))).astype(int))
    post = []
    for row in rows:
        gt = font_outlines(split, int(row))
        post.append(studio.posterior(References(REF_CHARS, {c: gt[c] for c in REF_CHARS})))
    mu, logvar = (np.stack(x) for x in zip(*post))
    return {"prior": prior_legibility(studio, train, {"test fonts' μ": mu}, n=n),
            "spread": posterior_spread(mu, logvar)}


def posterior_spread(mu: np.ndarray, logvar: np.ndarray) -> dict:
    """How far the fonts' codes fill the prior: per latent dimension the variance of their
    aggregate posterior (var μ + mean σ², 1 where it matches N(0, I)) and ``aggregate_kl``,
    the term ``w_agg`` trains (0 where the moments match)."""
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
             "retrieval": "retrieval (most similar font by A B a b, whole split, as it is)",
             "retrieved": "the product's retrieval (shortlist by code, ranked by A B a b), as it is",
             "vtracer": "vtracer on the target image, as it is",
             "synthesized": "synthesized image (SR 256²)", "image": "target image (synthesized + retrieved, 256²)"}
    lines = [
        "# Evaluation", "",
        f"- date: {datetime.date.today().isoformat()}",
        f"- checkpoint: `{checkpoint}`",
        f"- data: `{data}`, split `{split}`, {r['fonts']} fonts, references A B a b, the 48 other glyphs, 256²",
        f"- machine: {platform.machine()}, {os.cpu_count()} cores, torch {torch.__version__}; "
        f"{r['seconds_per_font']:.1f} s per font (pool generation with refinement, N_s = {r['samples']}, "
        f"sources {', '.join(r['sources'])}; {r['fine_per_glyph']:.2f} candidates per glyph refined to 256²)",
        f"- command: `python -m model.evaluate --data {data} --split {split} --n {r['fonts']}"
        + "".join(f" --set {k}={_setting_text(v)}" for k, v in (r.get("settings") or {}).items()) + "`",
        "- L1 and IoU against the ground truth; wins: share of glyphs where the pool chose that source", "",
        "| method | L1 ↓ | IoU ↑ | commands per glyph | pool wins |", "|---|---|---|---|---|",
    ]
    def rows_of(t):
        out = []
        for m in ("raw", *r["sources"], "pool", "retrieval", "retrieved", "vtracer", "synthesized", "image"):
            if m not in t:
                continue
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
    for g, tg in (r.get("groups") or {}).items():
        lines += ["", f"{g} fonts ({r['group_sizes'][g]}):", "",
                  "| method | L1 ↓ | IoU ↑ | commands per glyph | pool wins |", "|---|---|---|---|---|"]
        lines += rows_of(tg)
    if r.get("identity"):
        lines += identity_markdown(r["identity"], names)
    lines += ["", "Validation losses by number of references (Table 3), z = μ:", "",
              "| N_r | references | image L1 | MDN | command CE |", "|---|---|---|---|---|"]
    for k, v in r["by_refs"].items():
        lines.append(f"| {k} | {REF_SETS[int(k)]} | {v['l1']:.4f} | {v['mdn']:.4f} | {v['ce']:.4f} |")
    if r.get("quality"):
        lines += quality_markdown(r["quality"])
    lines += nonletters.markdown(r.get("nonletters") or {}, r.get("coverage") or [], r.get("rare"))
    if "prior" in r:
        lines += [""] + prior_markdown(r["prior"], r.get("spread"))
    return "\n".join(lines) + "\n"


def _setting_text(v) -> str:
    return ",".join(str(x) for x in v) if isinstance(v, (list, tuple)) else str(v)


def identity_markdown(ident: dict, names: dict) -> list:
    """The identity tables (``model.report.identity.markdown``) of all fonts, then without twins."""
    short = {m: names.get(m, m) for m in IDENTITY}
    lines = I.markdown(ident["table"], short, ident.get("library_fonts"))
    if ident.get("table_no_twin"):
        lines += ["", "Without the test fonts that have a twin in the training split:"]
        lines += I.markdown(ident["table_no_twin"], short, intro=False)
    lines += ["", f"(the library's renderings: {ident['library_seconds']:.1f} s "
              f"{'rendering' if ident.get('library_built') else 'loading the cache'}; ranking "
              f"{ident['rank_seconds']:.2f} s per output)"]
    return lines


def write_report(r: dict, out: str, checkpoint: str, data: str, split: str) -> str:
    """``to_markdown`` at ``out`` and the numbers at the same name with ``.json`` → the Markdown."""
    md = to_markdown(r, os.path.relpath(checkpoint), data, split)
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    with open(out, "w") as f:
        f.write(md)
    with open(os.path.splitext(out)[0] + ".json", "w") as f:
        json.dump(r, f, indent=1)
    return md
