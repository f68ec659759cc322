"""Assemble the shipped checkpoint from training runs: the main model and the super-
resolution net (the rasterizer is only needed in training), optionally in fp16.

    python -m model.cli.export --main runs/main/last.pt --sr runs/sr/last.pt --out assets/deepvecfont.pt [--half]

``export(main_path, sr_path, out, half=True)`` writes the file and returns what it records
under ``extra["training"]``: per network the last validation, the source run, its step and
its training hours.
"""
from __future__ import annotations

import os

import torch

from model.nets.deepvecfont import load_checkpoint, save_checkpoint


def export(main_path: str, sr_path: str | None, out: str, half: bool = True) -> dict:
    cfg, mods, extra = load_checkpoint(main_path)
    modules = {"main": mods["main"]}
    info = {"main": {"val": extra.get("val", [])[-1:], "source": main_path}}
    if sr_path:
        _, sr_mods, sr_extra = load_checkpoint(sr_path)
        modules["sr"] = sr_mods["sr"]
        info["sr"] = {"val": sr_extra.get("val", [])[-1:], "source": sr_path}
    for name, path in (("main", main_path), ("sr", sr_path)):
        if path:
            payload = torch.load(path, map_location="cpu", weights_only=True)
            info[name].update(step=payload.get("step"), hours=round(payload.get("elapsed", 0) / 3600, 3))
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    save_checkpoint(out, modules, cfg, {"training": info}, half=half)
    return info
