"""Training: the neural rasterizer, the main model, the super-resolution net.

``train(kind, options) -> {"step", "val", "module"}`` trains ``kind`` (``ndr``, ``main`` or
``sr``) as ``options`` (a ``model.training.options.TrainOptions``) say; the command line is
``python -m model.train`` (``model.cli.train``).

Every run folder holds ``last.pt`` (model, optimizer, step, RNG states, config; written at
least every ``checkpoint_minutes``, default 5, and at the end), ``log.jsonl`` (one line per
logged step and per validation) and the terminal shows a progress bar. ``resume`` goes on
from ``last.pt`` exactly where it stopped. SIGTERM ends a run cleanly: validate, save, exit;
the handler in force before the run is back when it ends.
Under ``torchrun`` (``WORLD_SIZE`` > 1) the run is data-parallel (DistributedDataParallel,
gloo on CPU, nccl on GPU); each rank draws its fonts from its own shard of the training
split, and the last log line (``ddp``) proves the ranks ended with identical weights.

The learning rate warms up linearly over ``cfg.warmup`` steps, then follows a cosine down to
``cfg.min_lr_ratio`` of ``cfg.lr`` at ``cfg.total_steps`` (``lr_at``). Mixed precision:
``amp="auto"`` is bf16 autocast on cuda and full fp32 on cpu; ``"bf16"`` runs the same mixed
precision on a CPU.
"""
from __future__ import annotations

import json
import math
import os
import signal
import sys
import threading
import time

import numpy as np
import torch
import torch.distributed as dist
from torch.nn.parallel import DistributedDataParallel
from tqdm import tqdm

from model import cpu_threads
from model.data.batches import Batcher
from model.data.dataset import load_index, load_split
from model.nets.deepvecfont import (MODULES, Config, Perceptual, load_checkpoint, make_config, save_checkpoint,
                                    warm_start)
from model.training.losses import batch_losses
from model.training.options import TrainOptions
from model.training.rng import numpy_rng_state, rng_state, set_numpy_rng_state, set_rng_state
from model.training.validation import make_val_batches, validate


def lr_at(step, cfg: Config):
    if step < cfg.warmup:
        return cfg.lr * (step + 1) / cfg.warmup
    p = min(1.0, (step - cfg.warmup) / max(1, cfg.total_steps - cfg.warmup))
    return cfg.lr * (cfg.min_lr_ratio + (1 - cfg.min_lr_ratio) * 0.5 * (1 + math.cos(math.pi * p)))


class Run:
    """The process side of a run: rank and world size, the device, the process group under
    torchrun, torch's threads, the run folder and its log."""

    def __init__(self, options: TrainOptions):
        self.world = int(os.environ.get("WORLD_SIZE", "1"))
        self.rank = int(os.environ.get("RANK", "0"))
        self.device = torch.device(options.device)
        if self.world > 1:
            dist.init_process_group("nccl" if self.device.type == "cuda" else "gloo")
            if self.device.type == "cuda":
                self.device = torch.device("cuda", int(os.environ.get("LOCAL_RANK", 0)))
                torch.cuda.set_device(self.device)
        if self.device.type == "cpu":
            torch.set_num_threads(cpu_threads(max(1, (os.cpu_count() or 1) // self.world)))
        os.makedirs(options.run, exist_ok=True)
        self.ckpt_path = os.path.join(options.run, "last.pt")
        self.log_path = os.path.join(options.run, "log.jsonl")

    def log(self, record):
        if self.rank == 0:
            with open(self.log_path, "a") as f:
                f.write(json.dumps(record) + "\n")

    def gather(self, obj) -> list:
        """Every rank's ``obj``, in rank order (just ``[obj]`` outside torchrun)."""
        if self.world == 1:
            return [obj]
        gathered = [None] * self.world
        dist.all_gather_object(gathered, obj)
        return gathered

    def close(self):
        if self.world > 1:
            dist.barrier()
            dist.destroy_process_group()


def build_config(options: TrainOptions, index) -> Config:
    """A new run's config: the preset with its overrides, the dataset's character set,
    command limit, image size and argument statistics."""
    cfg = make_config(options.preset, **(options.config or {}))
    cfg.chars = (options.config or {}).get("chars") or index.get("chars") or cfg.chars
    cfg.max_commands = index["max_commands"]
    cfg.image_size = index["image_size"]
    cfg.arg_mean, cfg.arg_std = index["arg_stats"]["mean"], index["arg_stats"]["std"]
    if options.steps:
        cfg.total_steps = options.steps
    return cfg


def warm_config(init_path: str, options: TrainOptions, index) -> Config:
    """A warm-started run's config: the initial checkpoint's (its architecture and argument
    statistics, so its glyphs come out as they did), on the dataset's character set, with
    this run's training settings."""
    payload = torch.load(init_path, map_location="cpu", weights_only=True)
    cfg = resumed_config(payload, options)
    cfg.chars = (options.config or {}).get("chars") or index.get("chars") or cfg.chars
    if cfg.max_commands != index["max_commands"] or cfg.image_size != index["image_size"]:
        raise SystemExit(f"error: {init_path} was trained on {cfg.max_commands} commands at {cfg.image_size}², "
                         f"the dataset has {index['max_commands']} at {index['image_size']}²")
    return cfg


def resumed_config(resume: dict, options: TrainOptions) -> Config:
    """The checkpoint's config; a resumed run may change its training settings (weights, lr,
    batch) and the schedule's horizon."""
    cfg = Config.from_dict(resume["config"])
    for k, v in (options.config or {}).items():
        if not hasattr(cfg, k):
            raise SystemExit(f"error: unknown config field {k!r}")
        setattr(cfg, k, v)
    if options.steps:
        cfg.total_steps = options.steps
    return cfg


class Trainer:
    """One run's training state (module, optimizer, batch stream, step, elapsed time,
    validation history) built in the order that makes a resumed run repeat an unbroken one."""

    def __init__(self, kind: str, options: TrainOptions, run: Run):
        self.kind, self.options, self.run = kind, options, run
        index = load_index(options.data)
        resume = None
        if options.resume and os.path.exists(run.ckpt_path):
            resume = torch.load(run.ckpt_path, map_location="cpu", weights_only=True)
        if resume:
            self.cfg = cfg = resumed_config(resume, options)
        elif options.init:
            self.cfg = cfg = warm_config(options.init, options, index)
        else:
            self.cfg = cfg = build_config(options, index)
        train_split = load_split(options.data, "train", cfg.chars)
        val_split = load_split(options.data, "test", cfg.chars)
        if len(val_split) == 0:
            val_split = train_split
        torch.manual_seed(options.seed)
        self.module = MODULES[kind](cfg)
        if resume:
            self.module.load_state_dict(resume["state"][kind])
        elif options.init:
            self.module = warm_start(options.init, cfg, kind)
        self.module.to(run.device)
        self.ndr, self.percep = self._helpers()
        self.net = DistributedDataParallel(self.module) if run.world > 1 else self.module
        self.opt = torch.optim.Adam(self.module.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
        self.step, self.elapsed, self.history = 0, 0.0, []
        self.rows = np.arange(len(train_split))[run.rank::run.world]
        self.batcher = Batcher(train_split, cfg, self.rows, seed=options.seed + 1000 * run.rank)
        if resume:
            self._restore(resume)
        self.val_batches = make_val_batches(val_split, cfg, options.val_fonts)
        amp = options.amp
        self.use_bf16 = amp == "bf16" or (amp == "auto" and run.device.type == "cuda")
        self.autocast = torch.autocast(run.device.type, dtype=torch.bfloat16, enabled=self.use_bf16)
        self.stopping = False
        self.previous_sigterm = None  # the handler stop_on_sigterm replaced, until fit ends

    def _helpers(self):
        """The frozen rasterizer and the perceptual loss the main model's terms need."""
        ndr = percep = None
        if self.kind == "main" and self.cfg.w_ras > 0:
            if not self.options.ndr:
                raise SystemExit("error: main training with w_ras > 0 needs --ndr (a trained rasterizer checkpoint)")
            _, mods, _ = load_checkpoint(self.options.ndr, str(self.run.device))
            ndr = mods["ndr"].requires_grad_(False)
        if self.kind == "main" and self.cfg.w_percep > 0:
            percep = Perceptual().to(self.run.device)
        return ndr, percep

    def _restore(self, resume: dict):
        rank = self.run.rank
        self.opt.load_state_dict(resume["optimizer"])
        self.step, self.elapsed = resume["step"], resume["elapsed"]
        self.history = resume["extra"].get("val", [])
        set_rng_state(resume["rng"][rank] if rank < len(resume["rng"]) else resume["rng"][0])
        set_numpy_rng_state(self.batcher.rng, resume["np_rng"][min(rank, len(resume["np_rng"]) - 1)])

    def save(self):
        states = self.run.gather((rng_state(), numpy_rng_state(self.batcher.rng)))
        if self.run.rank == 0:
            save_checkpoint(self.run.ckpt_path, {self.kind: self.module}, self.cfg,
                            {"val": self.history, "kind": self.kind}, optimizer=self.opt.state_dict(),
                            step=self.step, elapsed=self.elapsed, rng=[s[0] for s in states],
                            np_rng=[s[1] for s in states])

    def train_step(self) -> dict:
        batch = self.batcher.batch()
        for g in self.opt.param_groups:
            g["lr"] = lr_at(self.step, self.cfg)
        with self.autocast:
            losses = batch_losses(self.kind, self.net, batch, self.cfg, self.run.device, self.ndr, self.percep)
        self.opt.zero_grad(set_to_none=True)
        losses["total"].backward()
        if self.cfg.grad_clip:
            torch.nn.utils.clip_grad_norm_(self.module.parameters(), self.cfg.grad_clip)
        self.opt.step()
        self.step += 1
        return losses

    def log_losses(self, losses: dict, bar):
        rec = {"step": self.step, "t": round(self.elapsed, 1), "lr": lr_at(self.step, self.cfg),
               "amp": "bf16" if self.use_bf16 else "fp32", **{k: round(v.item(), 5) for k, v in losses.items()}}
        self.run.log(rec)
        bar.set_postfix({k: f"{v.item():.4f}" for k, v in losses.items() if k != "total"})

    def validate(self) -> dict:
        v = validate(self.kind, self.module, self.ndr, self.val_batches, self.cfg, self.run.device)
        v.update(step=self.step, t=round(self.elapsed, 1))
        self.history.append(v)
        self.run.log({"val": v})
        return v

    def stop_on_sigterm(self):
        """SIGTERM (a stop, a kill) ends the loop at the next step, until ``fit`` ends: then the
        handler that was there before is back (``restore_sigterm``). Only the main thread may
        install a handler."""
        if threading.current_thread() is threading.main_thread():
            previous = signal.signal(signal.SIGTERM, lambda *_: setattr(self, "stopping", True))
            # None: a handler not set from Python, which cannot be put back; the default goes back
            self.previous_sigterm = signal.SIG_DFL if previous is None else previous

    def restore_sigterm(self):
        """The SIGTERM handler ``stop_on_sigterm`` replaced, back in force."""
        if self.previous_sigterm is not None:
            signal.signal(signal.SIGTERM, self.previous_sigterm)
            self.previous_sigterm = None

    def fit(self) -> dict:
        """Train until the time budget, ``max_steps`` or SIGTERM; then validate and save. However
        it ends (an exception included), the SIGTERM handler from before the run is back."""
        options = self.options
        budget = options.minutes * 60 if options.minutes else float("inf")
        max_steps = options.max_steps or float("inf")
        t_start, start_elapsed, last_ckpt = time.time(), self.elapsed, time.time()
        bar = tqdm(desc=f"train {self.kind}", initial=self.step, disable=self.run.rank != 0, file=sys.stderr,
                   unit="step")
        try:
            self.module.train()
            while True:
                self.elapsed = start_elapsed + (time.time() - t_start)
                if self.elapsed - start_elapsed >= budget or self.step >= max_steps or self.stopping:
                    break
                losses = self.train_step()
                bar.update(1)
                if self.step % options.log_every == 0 or self.step == 1:
                    self.log_losses(losses, bar)
                if self.step % options.val_every == 0:
                    self.validate()
                    self.module.train()
                if time.time() - last_ckpt >= options.checkpoint_minutes * 60:
                    self.save()
                    last_ckpt = time.time()
            bar.close()
            v = self.validate()
            self.save()
        finally:
            self.restore_sigterm()
        return v

    def log_ranks_agree(self):
        """The proof that data-parallel training stayed in step: every rank's weights, and
        that the ranks drew from disjoint fonts."""
        flat = torch.cat([p.detach().flatten().cpu() for p in self.module.parameters()])
        gathered = self.run.gather((flat, self.rows.tolist()))
        if self.run.rank == 0:
            diff = max(float((g[0] - flat).abs().max()) for g in gathered)
            row_sets = [set(g[1]) for g in gathered]
            world = self.run.world
            disjoint = all(not (row_sets[i] & row_sets[j]) for i in range(world) for j in range(i + 1, world))
            self.run.log({"ddp": {"ranks": world, "max_weight_diff": diff,
                                  "rows_per_rank": [len(r) for r in row_sets], "rows_disjoint": disjoint}})


def train(kind: str, options: TrainOptions) -> dict:
    run = Run(options)
    trainer = Trainer(kind, options, run)
    trainer.stop_on_sigterm()
    v = trainer.fit()
    if run.world > 1:
        trainer.log_ranks_agree()
        run.close()
    return {"step": trainer.step, "val": v, "module": trainer.module}
