"""Assemble the shipped checkpoint from training runs: the main model and the super-
resolution net (the rasterizer is only needed in training), optionally in fp16.

    python -m model.training.export --main runs/main/last.pt --sr runs/sr/last.pt --out assets/deepvecfont.pt [--half]
"""
from __future__ import annotations

import argparse
import os
import sys

import torch

from model.nets.deepvecfont import load_checkpoint, save_checkpoint


def export(main_path: str, sr_path: str | None, out: str, half: bool = True) -> dict:
    cfg, mods, extra = load_checkpoint(main_path)
    modules = {"main": mods["main"]}
    info = {"main": {"val": extra.get("val", [])[-1:] , "source": main_path}}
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


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m model.training.export")
    p.add_argument("--main", required=True)
    p.add_argument("--sr")
    p.add_argument("--out", required=True)
    p.add_argument("--half", action="store_true", help="store weights as fp16 (half the size)")
    a = p.parse_args(argv)
    info = export(a.main, a.sr, a.out, a.half)
    print(f"wrote {a.out} ({os.path.getsize(a.out) / 2**20:.1f} MiB): {info}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
