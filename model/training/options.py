"""What one training run is asked to do: ``TrainOptions``, the typed options of
``model.training.loop.train`` (the command line ``python -m model.train`` builds one from
its flags, which have the same names and defaults)."""
from __future__ import annotations

from dataclasses import dataclass


@dataclass
class TrainOptions:
    data: str  # dataset folder (model.data)
    run: str  # run folder: last.pt, log.jsonl
    preset: str = "small"  # tiny | small | original (model.nets.deepvecfont.make_config)
    config: dict | None = None  # Config overrides, e.g. {"w_kl": 0.05}; a resumed run may change its training ones
    minutes: float = 0  # stop after this much training time (0: no limit)
    steps: int = 0  # horizon of the learning-rate schedule (0: the preset's)
    max_steps: int = 0  # stop after this many steps (0: no limit)
    resume: bool = False  # go on from last.pt where it stopped
    device: str = "cpu"
    amp: str = "auto"  # auto = bf16 autocast on cuda, full fp32 on cpu | bf16 | off
    ndr: str | None = None  # rasterizer checkpoint (main training with w_ras > 0)
    init: str | None = None  # warm start: a checkpoint whose networks (and character set, a prefix) start this run
    seed: int = 0
    log_every: int = 20
    val_every: int = 300
    val_fonts: int = 64
    checkpoint_minutes: float = 5.0
