"""Training: the neural rasterizer, the main model, the super-resolution net.

    python -m model.train {ndr|main|sr} --data DIR --run runs/NAME [--preset small]
        [--config JSON] [--minutes N] [--steps N] [--resume] [--device cpu|cuda]
        [--amp auto|bf16|off] [--ndr runs/ndr/last.pt]

Every run folder holds ``last.pt`` (model, optimizer, step, RNG states, config; written at
least every ``--checkpoint-minutes``, default 5, and at the end), ``log.jsonl`` (one line per
logged step and per validation) and the terminal shows a progress bar. ``--resume`` goes on
from ``last.pt`` exactly where it stopped. Under ``torchrun --nproc_per_node N -m model.train
main … --run-dir DIR`` (torchrun's parser takes ``--run`` for its own) the run is
data-parallel (DistributedDataParallel, gloo on CPU, nccl on GPU); each rank draws its
fonts from its own shard of the training split.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import random
import sys
import time

import numpy as np
import torch
import torch.nn.functional as F

from model.data.corpus import load_index, load_split
from model.nets.deepvecfont import (Config, DeepVecFont, NeuralRasterizer, Perceptual, SuperResolution,
                          load_checkpoint, make_config, save_checkpoint, sequence_features)
from model.outline.glyph import CHARS, END, N_CHARS, GlyphTensor, path_data, render

UPPER = list(range(26))
LOWER = list(range(26, 52))
DEFAULT_REFS = [CHARS.index(c) for c in "ABab"]


# ----------------------------------------------------------------------------- batches


class Batcher:
    """Draws training batches from a memory-mapped split. Per font: references (two random
    upper + two random lower, or with ``random_ref_prob`` 1–8 random characters) and
    ``targets`` random target characters, all 52 glyphs of the font read once."""

    def __init__(self, split, cfg: Config, rows=None, seed: int = 0):
        self.split, self.cfg = split, cfg
        self.rows = np.arange(len(split)) if rows is None else np.asarray(rows)
        self.rng = np.random.default_rng(seed)

    def font(self, row):
        shard, j = self.split.locate(int(row))
        return (np.asarray(shard["types"][j]), np.asarray(shard["args"][j]),
                np.asarray(shard["lengths"][j]), np.asarray(shard["images"][j]))

    def choose_refs(self):
        cfg = self.cfg
        if self.rng.random() < cfg.random_ref_prob:
            n = int(self.rng.integers(1, 9))
            return list(self.rng.choice(N_CHARS, n, replace=False))
        half = cfg.n_refs // 2
        return list(self.rng.choice(UPPER, half, replace=False)) + \
            list(self.rng.choice(LOWER, cfg.n_refs - half, replace=False))

    def batch(self, n_fonts=None, targets=None, refs=None, rows=None, target_chars=None):
        cfg = self.cfg
        n_fonts = n_fonts or cfg.batch_fonts
        K = len(target_chars) if target_chars is not None else (targets or cfg.targets)
        rows = rows if rows is not None else self.rng.choice(self.rows, n_fonts, replace=len(self.rows) < n_fonts)
        ref_lists = [list(refs) if refs is not None else self.choose_refs() for _ in rows]
        R = max(len(r) for r in ref_lists)
        B, T, S = len(rows), cfg.rows, cfg.image_size
        out = {
            "ref_images": np.zeros((B, R, S, S), np.float32), "ref_types": np.full((B, R, T), END, np.int64),
            "ref_args": np.zeros((B, R, T, 6), np.float32), "ref_chars": np.zeros((B, R), np.int64),
            "ref_lengths": np.zeros((B, R), np.int64), "ref_mask": np.zeros((B, R), bool),
            "tgt_images": np.zeros((B, K, S, S), np.float32), "tgt_types": np.zeros((B, K, T), np.int64),
            "tgt_args": np.zeros((B, K, T, 6), np.float32), "tgt_chars": np.zeros((B, K), np.int64),
            "tgt_lengths": np.zeros((B, K), np.int64),
        }
        for b, (row, rl) in enumerate(zip(rows, ref_lists)):
            types, args, lengths, images = self.font(row)
            for r, c in enumerate(rl):
                out["ref_images"][b, r] = images[c] / 255.0
                out["ref_types"][b, r], out["ref_args"][b, r] = types[c], args[c]
                out["ref_chars"][b, r], out["ref_lengths"][b, r], out["ref_mask"][b, r] = c, lengths[c], True
            tc = target_chars if target_chars is not None else self.rng.choice(N_CHARS, K, replace=False)
            for k, c in enumerate(tc):
                out["tgt_images"][b, k] = images[c] / 255.0
                out["tgt_types"][b, k], out["tgt_args"][b, k] = types[c], args[c]
                out["tgt_chars"][b, k], out["tgt_lengths"][b, k] = c, lengths[c]
        return {k: torch.from_numpy(v) for k, v in out.items()}


def to_device(batch, device):
    return {k: v.to(device, non_blocking=True) for k, v in batch.items()}


# ------------------------------------------------------------------------------ losses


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


# ----------------------------------------------------------------------------- runner


def lr_at(step, cfg: Config):
    if step < cfg.warmup:
        return cfg.lr * (step + 1) / cfg.warmup
    p = min(1.0, (step - cfg.warmup) / max(1, cfg.total_steps - cfg.warmup))
    return cfg.lr * (cfg.min_lr_ratio + (1 - cfg.min_lr_ratio) * 0.5 * (1 + math.cos(math.pi * p)))


def rng_state():
    return {"torch": torch.get_rng_state(), "python": list(random.getstate()[1]),
            "python_version": random.getstate()[0], "python_gauss": random.getstate()[2]}


def set_rng_state(s):
    torch.set_rng_state(s["torch"])
    random.setstate((s["python_version"], tuple(s["python"]), s["python_gauss"]))


def numpy_rng_state(gen: np.random.Generator):
    st = gen.bit_generator.state
    return {"bit_generator": st["bit_generator"], "s": str(st["state"]["state"]), "inc": str(st["state"]["inc"]),
            "has_uint32": st["has_uint32"], "uinteger": st["uinteger"]}


def set_numpy_rng_state(gen, s):
    gen.bit_generator.state = {"bit_generator": s["bit_generator"],
                               "state": {"state": int(s["s"]), "inc": int(s["inc"])},
                               "has_uint32": s["has_uint32"], "uinteger": s["uinteger"]}


class Run:
    def __init__(self, kind, args):
        self.kind, self.args = kind, args
        self.world = int(os.environ.get("WORLD_SIZE", "1"))
        self.rank = int(os.environ.get("RANK", "0"))
        self.device = torch.device(args.device)
        if self.world > 1:
            import torch.distributed as dist

            dist.init_process_group("nccl" if self.device.type == "cuda" else "gloo")
            if self.device.type == "cuda":
                self.device = torch.device("cuda", int(os.environ.get("LOCAL_RANK", 0)))
                torch.cuda.set_device(self.device)
        if self.device.type == "cpu":
            from model import cpu_threads

            torch.set_num_threads(cpu_threads(max(1, (os.cpu_count() or 1) // self.world)))
        os.makedirs(args.run, exist_ok=True)
        self.ckpt_path = os.path.join(args.run, "last.pt")
        self.log_path = os.path.join(args.run, "log.jsonl")

    def log(self, record):
        if self.rank == 0:
            with open(self.log_path, "a") as f:
                f.write(json.dumps(record) + "\n")


def build_config(args, index) -> Config:
    overrides = json.loads(args.config) if args.config else {}
    cfg = make_config(args.preset, **overrides)
    cfg.max_commands = index["max_commands"]
    cfg.image_size = index["image_size"]
    cfg.arg_mean, cfg.arg_std = index["arg_stats"]["mean"], index["arg_stats"]["std"]
    if args.steps:
        cfg.total_steps = args.steps
    return cfg


def train(kind: str, args) -> dict:
    from tqdm import tqdm

    run = Run(kind, args)
    index = load_index(args.data)
    train_split = load_split(args.data, "train")
    val_split = load_split(args.data, "test")
    if len(val_split) == 0:
        val_split = train_split
    resume = None
    if args.resume and os.path.exists(run.ckpt_path):
        resume = torch.load(run.ckpt_path, map_location="cpu", weights_only=True)
        cfg = Config.from_dict(resume["config"])
        if args.config:  # a resumed run may change its training settings (weights, lr, batch)
            for k, v in json.loads(args.config).items():
                if not hasattr(cfg, k):
                    raise SystemExit(f"error: unknown config field {k!r}")
                setattr(cfg, k, v)
        if args.steps:
            cfg.total_steps = args.steps
    else:
        cfg = build_config(args, index)
    torch.manual_seed(args.seed)
    module = {"main": DeepVecFont, "ndr": NeuralRasterizer, "sr": SuperResolution}[kind](cfg)
    if resume:
        module.load_state_dict(resume["state"][kind])
    module.to(run.device)
    ndr = percep = None
    if kind == "main" and cfg.w_ras > 0:
        if not args.ndr:
            raise SystemExit("error: main training with w_ras > 0 needs --ndr (a trained rasterizer checkpoint)")
        _, mods, _ = load_checkpoint(args.ndr, str(run.device))
        ndr = mods["ndr"].requires_grad_(False)
    if kind == "main" and cfg.w_percep > 0:
        percep = Perceptual().to(run.device)
    net = module
    if run.world > 1:
        from torch.nn.parallel import DistributedDataParallel as DDP

        net = DDP(module)
    opt = torch.optim.Adam(module.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    step, elapsed, history = 0, 0.0, []
    rows = np.arange(len(train_split))[run.rank::run.world]
    batcher = Batcher(train_split, cfg, rows, seed=args.seed + 1000 * run.rank)
    if resume:
        opt.load_state_dict(resume["optimizer"])
        step, elapsed = resume["step"], resume["elapsed"]
        history = resume["extra"].get("val", [])
        set_rng_state(resume["rng"][run.rank] if run.rank < len(resume["rng"]) else resume["rng"][0])
        set_numpy_rng_state(batcher.rng, resume["np_rng"][min(run.rank, len(resume["np_rng"]) - 1)])
    val_batches = make_val_batches(val_split, cfg, args.val_fonts)

    def save():
        rngs = [rng_state()]
        nps = [numpy_rng_state(batcher.rng)]
        if run.world > 1:
            import torch.distributed as dist

            gathered = [None] * run.world
            dist.all_gather_object(gathered, (rngs[0], nps[0]))
            rngs, nps = [g[0] for g in gathered], [g[1] for g in gathered]
        if run.rank == 0:
            save_checkpoint(run.ckpt_path, {kind: module}, cfg, {"val": history, "kind": kind},
                            optimizer=opt.state_dict(), step=step, elapsed=elapsed, rng=rngs, np_rng=nps)

    # SIGTERM (a stop, a kill) ends the run cleanly: validate, save, exit
    import signal
    import threading

    stop = {"flag": False}
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, lambda *_: stop.__setitem__("flag", True))
    budget = args.minutes * 60 if args.minutes else float("inf")
    max_steps = args.max_steps or float("inf")
    t_start = time.time()
    start_elapsed = elapsed
    last_ckpt = time.time()
    bar = tqdm(desc=f"train {kind}", initial=step, disable=run.rank != 0, file=sys.stderr, unit="step")
    amp = getattr(args, "amp", "auto")
    use_bf16 = amp == "bf16" or (amp == "auto" and run.device.type == "cuda")
    # bf16 autocast is the GPU default; --amp bf16 runs the same mixed precision on a CPU
    autocast = torch.autocast(run.device.type, dtype=torch.bfloat16, enabled=use_bf16)
    module.train()
    while True:
        elapsed = start_elapsed + (time.time() - t_start)
        if elapsed - start_elapsed >= budget or step >= max_steps or stop["flag"]:
            break
        batch = batcher.batch()
        target256 = render_targets(batch).to(run.device) if kind == "sr" else None
        batch = to_device(batch, run.device)
        for g in opt.param_groups:
            g["lr"] = lr_at(step, cfg)
        with autocast:
            if kind == "main":
                losses = net(batch, ndr, percep)
            elif kind == "ndr":
                losses = ndr_loss(net, batch, cfg)
            else:
                losses = sr_loss(net, batch, cfg, target256)
        opt.zero_grad(set_to_none=True)
        losses["total"].backward()
        if cfg.grad_clip:
            torch.nn.utils.clip_grad_norm_(module.parameters(), cfg.grad_clip)
        opt.step()
        step += 1
        bar.update(1)
        if step % args.log_every == 0 or step == 1:
            rec = {"step": step, "t": round(elapsed, 1), "lr": lr_at(step, cfg), "amp": "bf16" if use_bf16 else "fp32",
                   **{k: round(v.item(), 5) for k, v in losses.items()}}
            run.log(rec)
            bar.set_postfix({k: f"{v.item():.4f}" for k, v in losses.items() if k != "total"})
        if step % args.val_every == 0:
            v = validate(kind, module, ndr, val_batches, cfg, run.device)
            v.update(step=step, t=round(elapsed, 1))
            history.append(v)
            run.log({"val": v})
            module.train()
        if time.time() - last_ckpt >= args.checkpoint_minutes * 60:
            save()
            last_ckpt = time.time()
    bar.close()
    v = validate(kind, module, ndr, val_batches, cfg, run.device)
    v.update(step=step, t=round(elapsed, 1))
    history.append(v)
    run.log({"val": v})
    save()
    if run.world > 1:
        import torch.distributed as dist

        # the proof that data-parallel training stayed in step: every rank's weights
        flat = torch.cat([p.detach().flatten().cpu() for p in module.parameters()])
        gathered = [None] * run.world
        dist.all_gather_object(gathered, (flat, rows.tolist()))
        if run.rank == 0:
            diff = max(float((g[0] - flat).abs().max()) for g in gathered)
            row_sets = [set(g[1]) for g in gathered]
            disjoint = all(not (row_sets[i] & row_sets[j]) for i in range(run.world) for j in range(i + 1, run.world))
            run.log({"ddp": {"ranks": run.world, "max_weight_diff": diff,
                             "rows_per_rank": [len(r) for r in row_sets], "rows_disjoint": disjoint}})
        dist.barrier()
        dist.destroy_process_group()
    return {"step": step, "val": v, "module": module}


def make_val_batches(split, cfg, n_fonts):
    """Fixed validation batches: A B a b as references, 8 fixed other targets per font."""
    batcher = Batcher(split, cfg, seed=1234)
    rows = np.arange(min(n_fonts, len(split)))
    others = [i for i in range(N_CHARS) if i not in DEFAULT_REFS]
    tg = [others[i] for i in np.linspace(0, len(others) - 1, 8).astype(int)]
    out = []
    for s in range(0, len(rows), 16):
        out.append(batcher.batch(rows=rows[s:s + 16], refs=DEFAULT_REFS, target_chars=tg))
    return out


@torch.no_grad()
def validate(kind, module, ndr, batches, cfg, device) -> dict:
    """Table 3's columns on the test split: image L1, MDN loss, command CE (main); image L1
    (ndr, sr)."""
    module.eval()
    sums, n = {}, 0
    for batch in batches:
        if kind == "sr":
            target256 = render_targets(batch).to(device)
            b = to_device(batch, device)
            pred = module(b["tgt_images"].flatten(0, 1))
            vals = {"l1_256": F.l1_loss(pred, target256)}
        else:
            b = to_device(batch, device)
            if kind == "main":
                ls = module(b, ndr, None, sample_z=False)
                vals = {k: ls[k] for k in ("l1", "mdn", "ce", "kl") if k in ls}
                if "ras" in ls:
                    vals["ras"] = ls["ras"]
            else:
                vals = {"l1": ndr_loss(module, b, cfg)["l1"]}
        for k, v in vals.items():
            sums[k] = sums.get(k, 0.0) + float(v)
        n += 1
    return {k: round(v / max(n, 1), 5) for k, v in sums.items()}


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m model.train", description=__doc__.split("\n\n")[0])
    p.add_argument("kind", choices=["ndr", "main", "sr"])
    p.add_argument("--data", required=True)
    # torchrun's own parser claims any "--run" (as a prefix of its --run-path): under
    # torchrun spell it --run-dir
    p.add_argument("--run", "--run-dir", dest="run", required=True)
    p.add_argument("--preset", default="small", choices=["tiny", "small", "original"])
    p.add_argument("--config", help="JSON object of Config overrides, e.g. '{\"w_kl\": 0.05}'")
    p.add_argument("--minutes", type=float, default=0, help="stop after this much training time")
    p.add_argument("--steps", type=int, default=0, help="horizon of the learning-rate schedule")
    p.add_argument("--max-steps", type=int, default=0, help="stop after this many steps")
    p.add_argument("--resume", action="store_true")
    p.add_argument("--device", default="cpu")
    p.add_argument("--amp", default="auto", choices=["auto", "bf16", "off"],
                   help="mixed precision: auto = bf16 autocast on cuda, full fp32 on cpu")
    p.add_argument("--ndr", help="rasterizer checkpoint (main training)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--log-every", type=int, default=20)
    p.add_argument("--val-every", type=int, default=300)
    p.add_argument("--val-fonts", type=int, default=64)
    p.add_argument("--checkpoint-minutes", type=float, default=5.0)
    a = p.parse_args(argv)
    if not a.minutes and not a.max_steps:
        p.error("give --minutes or --max-steps")
    try:
        out = train(a.kind, a)
    except FileNotFoundError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if int(os.environ.get("RANK", "0")) == 0:
        print(json.dumps({"step": out["step"], "val": out["val"]}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
