"""Training the retrieval-conditioned synthesis net (``model.nets.analogy``).

``prepare(data, checkpoint, style_map, out)`` writes, for every training font of the
dataset, what the net reads: DeepVecFont's synthesized 64² images of all its characters at
the encoder's μ of A B a b (the style map's code), the references' L1 of those images, and
the ``K`` training fonts closest to its A B a b — ranked as ``model.synthesis.retrieval``
ranks for a user (the ``SHORTLIST`` nearest in code, then by the references' 64² L1), but
never of the font's own family, so the net learns to edit another design rather than copy
its own (a twin under another family name stays, as it does for users). For ``val_fonts``
fonts of the test split it writes the same the way a user's font goes through the product:
the references' code fitted (``model.synthesis.fitting``) and retrieval by the shipped
nearest-font asset.

``train(prepared, data, run, minutes, …)`` trains from ``last.pt`` in ``run`` if there is one
(the optimiser and step too), saves it every ``SAVE_MINUTES`` and at the end, validates on
the prepared test fonts (L1 at 64² of the glyphs other than the references, against the
blend the net starts from, the closest retrieved font and the synthesized image) and logs
to ``log.jsonl``. ``run/best.pt`` is the net (float16) at its best validation.
"""
from __future__ import annotations

import json
import os
import sys
import time

import numpy as np
import torch
from tqdm import tqdm

from model import cpu_threads
from model.data.dataset import load_split
from model.data.style_map import StyleMap
from model.nets import analogy as A
from model.outline.glyph import GlyphTensor, decode
from model.synthesis import retrieval
from model.synthesis.references import References
from model.synthesis.settings import DEFAULTS
from model.synthesis.studio import Studio

REFS = "ABab"
K = 4
SHORTLIST = DEFAULTS.shortlist
SAVE_MINUTES = 5
FONTS_PER_BATCH = 16
GLYPHS_PER_FONT = 4


def _outlines(split, row: int) -> dict:
    shard, j = split.locate(row)
    t, a, p = shard["types"][j], shard["args"][j], shard["pos"][j]
    return {c: decode(GlyphTensor(np.asarray(t[i]), np.asarray(a[i]), np.asarray(p[i])))
            for i, c in enumerate(split.chars)}


def _family(entry: dict) -> str:
    return (entry.get("family") or entry.get("full_name") or "").strip().lower()


@torch.no_grad()
def _synthesize(model, codes: np.ndarray, n_chars: int, fonts_per_call: int = 8) -> np.ndarray:
    """Synthesized 64² images of every character for each code → uint8 (N, C, 64, 64)."""
    out = np.zeros((len(codes), n_chars, 64, 64), np.uint8)
    idx = torch.arange(n_chars)
    for s in tqdm(range(0, len(codes), fonts_per_call), desc="synthesizing", file=sys.stderr):
        z = torch.from_numpy(np.asarray(codes[s:s + fonts_per_call], np.float32))
        zz = z[:, None].expand(-1, n_chars, -1).reshape(-1, z.shape[1])
        img = model.decode_image(zz, idx.repeat(len(z)))
        out[s:s + len(z)] = (img.clamp(0, 1) * 255 + 0.5).byte().view(len(z), n_chars, 64, 64).numpy()
    return out


def _retrieve_train(latents: np.ndarray, truth: np.ndarray, families: list, ref_idx: list, k: int = K,
                    shortlist: int = SHORTLIST, query=None) -> tuple:
    """For each font of ``query`` (default: all): the ``k`` closest others of another family
    among the ``shortlist`` nearest in code, by the references' 64² L1 → (rows (Q, k), L1 (Q, k))."""
    n = len(latents)
    query = np.arange(n) if query is None else np.asarray(query)
    _, fam = np.unique(np.array(families), return_inverse=True)
    refs = truth[:, ref_idx].astype(np.int16)
    rows, dists = np.zeros((len(query), k), np.int64), np.zeros((len(query), k), np.float32)
    sq = (latents ** 2).sum(1)
    for q, f in enumerate(tqdm(query, desc="retrieving", file=sys.stderr, disable=len(query) < 100)):
        d = sq + sq[f] - 2 * latents @ latents[f]
        d[fam == fam[f]] = np.inf
        m = min(shortlist, n - 1)
        short = np.argpartition(d, m - 1)[:m]
        short = short[np.isfinite(d[short])]  # never the font's own family
        l1 = np.abs(refs[short] - refs[f][None]).mean((1, 2, 3)) / 255.0
        best = np.argsort(l1, kind="stable")[:k]
        if len(best) < k:
            raise ValueError(f"font {f}: fewer than {k} fonts of other families to retrieve")
        rows[q], dists[q] = short[best], l1[best]
    return rows, dists


def _latents(style_map: str, n: int) -> np.ndarray:
    """The style map's codes in dataset-row order (the map must hold the training split's ``n``)."""
    sm = StyleMap.load(style_map)
    rows = np.array([int(m["row"]) for m in sm.meta])
    if sorted(rows.tolist()) != list(range(n)):
        raise ValueError(f"{style_map} does not map a training split of {n} fonts row for row")
    latents = np.zeros((n, sm.latents.shape[1]), np.float32)
    latents[rows] = sm.latents
    return latents


def targets_of(n: int, fonts: int) -> np.ndarray:
    """The training fonts (dataset rows, spread evenly) whose glyphs the net learns to draw."""
    return np.unique(np.linspace(0, n - 1, min(fonts, n)).astype(int))


def synthesize(checkpoint: str, style_map: str, n: int, fonts: int, out: str) -> np.ndarray:
    """DeepVecFont's images of the target fonts (``targets_of``) at their style-map code, cached
    in ``out/synth.npy`` (with ``out/targets.npy``) → (targets, C, 64, 64) uint8."""
    os.makedirs(out, exist_ok=True)
    targets = targets_of(n, fonts)
    path, tpath = os.path.join(out, "synth.npy"), os.path.join(out, "targets.npy")
    if os.path.exists(path) and os.path.exists(tpath) and np.array_equal(np.load(tpath), targets):
        return np.load(path)
    torch.set_num_threads(cpu_threads())
    studio = Studio(checkpoint, None, nearest=None)
    synth = _synthesize(studio.model, _latents(style_map, n)[targets], len(studio.chars))
    np.save(path + ".tmp.npy", synth)
    os.replace(path + ".tmp.npy", path)
    np.save(tpath, targets)
    return synth


def prepare(data: str, checkpoint: str, style_map: str, out: str, val_fonts: int = 60, fonts: int = 1500) -> dict:
    """Write the training and validation arrays of the module's text into ``out``: ``fonts``
    training fonts to learn from (all of them are retrieved from)."""
    os.makedirs(out, exist_ok=True)
    torch.set_num_threads(cpu_threads())
    studio = Studio(checkpoint, style_map)
    train = load_split(data, "train", None)
    if train.chars != studio.chars:
        raise ValueError(f"{data}: characters {train.chars!r} are not the checkpoint's {studio.chars!r}")
    latents = _latents(style_map, len(train))
    wrong = [m["full_name"] for m in studio.style_map.meta if train.fonts[int(m["row"])]["full_name"] != m["full_name"]]
    if wrong:
        raise ValueError(f"{style_map} was made from another build of the corpus ({len(wrong)} rows name other "
                         f"fonts, e.g. {wrong[0]})")
    truth = np.stack([np.asarray(train.get("images", r)) for r in range(len(train))])
    present = np.stack([np.asarray(train.get("present", r)) for r in range(len(train))])
    ref_idx = [studio.chars.index(c) for c in REFS]
    targets = targets_of(len(train), fonts)
    synth = synthesize(checkpoint, style_map, len(train), fonts, out)
    sdist = np.abs(synth[:, ref_idx].astype(np.int16) - truth[targets][:, ref_idx]).mean((1, 2, 3)) / 255.0
    rrows, rdist = _retrieve_train(latents, truth, [_family(f) for f in train.fonts], ref_idx, query=targets)
    np.save(os.path.join(out, "truth.npy"), truth)
    np.savez(os.path.join(out, "train.npz"), present=present, sdist=sdist.astype(np.float32), rows=rrows,
             rdist=rdist, targets=targets)
    val = _prepare_val(studio, data, val_fonts)
    np.savez(os.path.join(out, "val.npz"), **val)
    info = {"train_fonts": len(train), "val_fonts": int(len(val["truth"])), "chars": studio.chars,
            "synth_l1_train": float(np.abs(synth.astype(np.int16) - truth[targets]).mean() / 255.0),
            "synth_l1_val": float(np.abs(val["synth"].astype(np.int16) - val["truth"]).mean() / 255.0),
            "sdist_train": float(sdist.mean()), "sdist_val": float(val["sdist"].mean())}
    with open(os.path.join(out, "info.json"), "w") as f:
        json.dump(info, f, indent=1)
    return info


def _prepare_val(studio, data: str, n: int) -> dict:
    """The test split's fonts as the product sees them (the module's text)."""
    test = load_split(data, "test", None)
    picks = np.unique(np.linspace(0, len(test) - 1, min(n, len(test))).astype(int))
    out = {k: [] for k in ("truth", "present", "synth", "sdist", "sdist_fit", "rows", "rdist", "test_row")}
    for row in tqdm(picks, desc="validation fonts", file=sys.stderr):
        gt = _outlines(test, int(row))
        refs = References(list(REFS), {c: gt[c] for c in REFS},
                          {c: float(test.get("advance", int(row))[studio.chars.index(c)]) for c in REFS})
        mu = studio.encode(refs)
        z = studio.code(refs)
        img64, _ = studio.images(z)
        rank = retrieval.by_references(studio.library, refs, mu)
        idx, dist = rank.nearest(K)
        out["truth"].append(np.asarray(test.get("images", int(row))))
        out["present"].append(np.asarray(test.get("present", int(row))))
        out["synth"].append((np.clip(img64, 0, 1) * 255 + 0.5).astype(np.uint8))
        out["sdist"].append(studio.reference_l1(mu, refs))
        out["sdist_fit"].append(studio.reference_l1(z, refs))
        out["rows"].append([int(studio.style_map.meta[int(i)]["row"]) for i in idx])
        out["rdist"].append(dist)
        out["test_row"].append(int(row))
    return {k: np.asarray(v) for k, v in out.items()}


class Prepared:
    """The arrays ``prepare`` wrote, in memory, and batches drawn from them."""

    def __init__(self, folder: str):
        self.truth = np.load(os.path.join(folder, "truth.npy"))
        self.synth = np.load(os.path.join(folder, "synth.npy"))
        with np.load(os.path.join(folder, "train.npz")) as f:
            self.train = {k: f[k] for k in f.files}
        with np.load(os.path.join(folder, "val.npz")) as f:
            self.val = {k: f[k] for k in f.files}
        with open(os.path.join(folder, "info.json")) as f:
            self.info = json.load(f)
        self.chars = self.info["chars"]
        self.ref_idx = [self.chars.index(c) for c in REFS]
        self.others = np.array([i for i in range(len(self.chars)) if i not in self.ref_idx])

    def inputs(self, truth_f, synth_f, present_f, sdist, rows, rdist, chars) -> dict:
        """Tensors for one font's glyphs ``chars`` (dataset slots): its own arrays, and its
        retrieved fonts' ``rows`` in the training arrays."""
        c = np.asarray(chars)
        R = self.truth[rows][:, c].transpose(1, 0, 2, 3)  # (glyphs, K, 64, 64)
        have = self.train["present"][rows][:, c].T
        pairs = np.stack([truth_f[self.ref_idx], self.truth[rows[0]][self.ref_idx], synth_f[self.ref_idx]], 1)
        f32 = lambda a: torch.from_numpy(np.ascontiguousarray(a, np.float32) / 255.0)  # noqa: E731
        return {"S": f32(synth_f[c]), "R": f32(R), "have": torch.from_numpy(have.astype(np.float32)),
                "dist": torch.from_numpy(np.concatenate([[sdist], rdist]).astype(np.float32))[None].expand(len(c), -1),
                "pairs": f32(pairs)[None], "char": torch.from_numpy(c.astype(np.int64)),
                "target": f32(truth_f[c]), "mask": torch.from_numpy(present_f[c].astype(np.float32))}

    def batch(self, rng: np.random.Generator) -> dict:
        """``FONTS_PER_BATCH`` target fonts × ``GLYPHS_PER_FONT`` of their glyphs that are
        not references (glyphs a font lacks are masked out of the loss)."""
        t = self.train
        parts = []
        for i in rng.choice(len(t["targets"]), FONTS_PER_BATCH, replace=False):
            f = int(t["targets"][i])
            chars = rng.choice(self.others, GLYPHS_PER_FONT, replace=False)
            parts.append(self.inputs(self.truth[f], self.synth[i], t["present"][f], t["sdist"][i], t["rows"][i],
                                     t["rdist"][i], chars))
        return _join(parts)

    def val_batches(self, fitted: bool = False):
        """One batch per validation font: all its glyphs but the references (``fitted``: the
        synthesized images' distance measured at the fitted code, not at μ)."""
        v = self.val
        for i in range(len(v["truth"])):
            sd = v["sdist_fit"][i] if fitted else v["sdist"][i]
            yield self.inputs(v["truth"][i], v["synth"][i], v["present"][i], sd, v["rows"][i], v["rdist"][i],
                              self.others)


def _join(parts: list) -> dict:
    out = {k: torch.cat([p[k] for p in parts]) for k in parts[0] if k != "pairs"}
    out["pairs"] = torch.cat([p["pairs"] for p in parts])
    out["font"] = torch.cat([torch.full((len(p["char"]),), i, dtype=torch.long) for i, p in enumerate(parts)])
    return out


def predict(net, b: dict) -> torch.Tensor:
    style = net.style(b["pairs"], torch.ones(b["pairs"].shape[:2], dtype=torch.bool))
    return net(b["S"], b["R"], b["have"], b["dist"], style[b["font"]] if "font" in b else style.expand(len(b["S"]), -1),
               b["char"])


def masked_l1(pred: torch.Tensor, b: dict) -> torch.Tensor:
    per = (pred - b["target"]).abs().mean((1, 2)) * b["mask"]
    return per.sum() / b["mask"].sum().clamp(min=1.0)


@torch.no_grad()
def validate(net, prep: Prepared) -> dict:
    """Mean L1 at 64² over the validation fonts' glyphs (references excluded) of the net, the
    blend it starts from, the closest retrieved font and the synthesized image."""
    sums = {"net": 0.0, "blend": 0.0, "retrieval": 0.0, "synthesized": 0.0, "net_fit": 0.0, "blend_fit": 0.0}
    for b in prep.val_batches():
        sums["net"] += float(masked_l1(predict(net, b), b))
        sums["blend"] += float(masked_l1(net.blend(b["S"], b["R"], b["have"], b["dist"]), b))
        sums["retrieval"] += float(masked_l1(b["R"][:, 0], b))
        sums["synthesized"] += float(masked_l1(b["S"], b))
    if "sdist_fit" in prep.val:
        for b in prep.val_batches(fitted=True):
            sums["net_fit"] += float(masked_l1(predict(net, b), b))
            sums["blend_fit"] += float(masked_l1(net.blend(b["S"], b["R"], b["have"], b["dist"]), b))
    n = len(prep.val["truth"])
    return {k: round(v / n, 5) for k, v in sums.items()}


def _log(run: str, row: dict) -> None:
    with open(os.path.join(run, "log.jsonl"), "a") as f:
        f.write(json.dumps(row) + "\n")


def train(prepared: str, run: str, minutes: float, steps: int = 20000, lr: float = 1e-3, val_every: int = 250,
          seed: int = 0) -> dict:
    """Train (or go on training) the net of ``run`` on ``prepared`` for ``minutes`` or up to
    ``steps``; → the last validation."""
    torch.set_num_threads(cpu_threads())
    os.makedirs(run, exist_ok=True)
    prep = Prepared(prepared)
    net = A.AnalogyNet(A.AnalogyConfig(chars=prep.chars, k=K))
    opt = torch.optim.Adam(net.parameters(), lr)
    step, best, last = 0, float("inf"), os.path.join(run, "last.pt")
    if os.path.exists(last):
        state = torch.load(last, weights_only=True)
        net.load_state_dict(state["net"])
        opt.load_state_dict(state["opt"])
        step, best = int(state["step"]), float(state["best"])
    rng = np.random.default_rng(seed + step)
    t0 = saved = time.time()
    val = validate(net.eval(), prep) if step == 0 else {}
    if val:
        _log(run, {"step": 0, **val})
    net.train()
    while step < steps and time.time() - t0 < minutes * 60:
        for g in opt.param_groups:
            g["lr"] = lr * 0.5 * (1 + np.cos(np.pi * min(1.0, step / steps)))
        b = prep.batch(rng)
        loss = masked_l1(predict(net, b), b)
        opt.zero_grad()
        loss.backward()
        opt.step()
        step += 1
        if step % 50 == 0:
            _log(run, {"step": step, "loss": round(float(loss), 5), "tau": round(float(net.log_tau.detach().exp()), 5)})
        if step % val_every == 0:
            val = validate(net.eval(), prep)
            net.train()
            _log(run, {"step": step, **val})
            if val["net"] < best:
                best = val["net"]
                A.save(os.path.join(run, "best.pt"), net, {"step": step, "val": val, "prepared": prep.info})
        if time.time() - saved > SAVE_MINUTES * 60:
            _save_last(last, net, opt, step, best)
            saved = time.time()
    _save_last(last, net, opt, step, best)
    return validate(net.eval(), prep)


def _save_last(path: str, net, opt, step: int, best: float) -> None:
    tmp = path + ".tmp"
    torch.save({"net": net.state_dict(), "opt": opt.state_dict(), "step": step, "best": best}, tmp)
    os.replace(tmp, path)
