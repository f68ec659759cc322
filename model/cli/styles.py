"""`python -m model.cli.styles`: the named style sliders (``model.data.style_directions``, ``model.report.styles``).

    python -m model.cli.styles build [--measure decoded|outlines] [--style-map M] [--nearest N]
                                     [--traits-cache F] [--edge 5] [--out assets/style_directions.npz]
        measures every style-map font's traits (on the letters the model draws from its code, or
        on its own outlines), fits the directions, prints each trait's cross-validated R²
    python -m model.cli.styles calibrate [--fonts 40] [--amount 1.0] [--seed 1] [--rounds 1]
                                         [--directions assets/style_directions.npz] [--out F]
        measures how the letters the model draws follow each direction on fonts of the style map
        (none of ``check``'s fonts at its seed 0) and makes the directions move what they name
        (``StyleDirections.calibrated``); prints the response before and after
    python -m model.cli.styles check [--fonts 10] [--steps 7] [--tolerance 0.5] [--share 0] [--seed 0] [--json F]
        sweeps each slider over its range on fonts of the style map and prints, per slider, how
        many fonts' trait rose monotonically, its mean change and the largest change of another trait
"""
from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np
import torch
from tqdm import tqdm

from model import DEFAULT_CHECKPOINT, DEFAULT_NEAREST, DEFAULT_STYLE_MAP, cpu_threads
from model.data.library import Library
from model.data import style_directions as S
from model.report import styles as R
from model.synthesis.settings import LIMITS
from model.synthesis.studio import Studio


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m model.cli.styles")
    sub = p.add_subparsers(dest="cmd", required=True)
    b = sub.add_parser("build")
    b.add_argument("--style-map", default=DEFAULT_STYLE_MAP)
    b.add_argument("--nearest", default=DEFAULT_NEAREST)
    b.add_argument("--checkpoint", default=DEFAULT_CHECKPOINT)
    b.add_argument("--measure", choices=("decoded", "outlines"), default="decoded",
                   help="the traits of the letters the model draws from each font's code (default), or of "
                        "the fonts' own outlines")
    b.add_argument("--traits-cache", help="keep the library's measured traits here (.npy) and reuse them")
    b.add_argument("--out", default=S.DEFAULT_PATH)
    b.add_argument("--edge", type=float, default=S.EDGE, help="a move stops at the library's EDGE-th / "
                                                                "(100 − EDGE)-th percentile of the trait")
    k = sub.add_parser("calibrate")
    k.add_argument("--checkpoint", default=DEFAULT_CHECKPOINT)
    k.add_argument("--style-map", default=DEFAULT_STYLE_MAP)
    k.add_argument("--directions", default=S.DEFAULT_PATH)
    k.add_argument("--out", help="where to write the calibrated directions (default: over --directions)")
    k.add_argument("--fonts", type=int, default=40)
    k.add_argument("--amount", type=float, default=1.0, help="the move measured either way, in spreads")
    k.add_argument("--seed", type=int, default=1)
    k.add_argument("--rounds", type=int, default=1, help="measure and invert this many times")
    k.add_argument("--floor", type=float, default=S.GAIN_FLOOR, help="a direction's own response taken as at least this")
    k.add_argument("--check-fonts", type=int, default=10, help="check's font count at its seed 0: left out")
    c = sub.add_parser("check")
    c.add_argument("--checkpoint", default=DEFAULT_CHECKPOINT)
    c.add_argument("--style-map", default=DEFAULT_STYLE_MAP)
    c.add_argument("--directions", default=S.DEFAULT_PATH)
    c.add_argument("--fonts", type=int, default=10)
    c.add_argument("--steps", type=int, default=7)
    c.add_argument("--tolerance", type=float, default=0.5, help="the other traits' largest change, in spreads")
    c.add_argument("--share", type=float, default=0.0, help="… or this share of the named trait's own change")
    c.add_argument("--seed", type=int, default=0)
    c.add_argument("--json")
    return p


def build(a) -> int:
    lib = Library.load(a.style_map, a.nearest)
    if not lib.ready:
        print(f"error: needs the style map and the outline asset ({lib.problems})", file=sys.stderr)
        return 2
    if a.traits_cache and os.path.exists(a.traits_cache):
        values = np.load(a.traits_cache, allow_pickle=False)
    else:
        bar = tqdm(total=len(lib.style_map), desc="measuring the library", unit="font")
        if a.measure == "decoded":
            torch.set_num_threads(cpu_threads())
            values = R.decoded_traits(Studio(a.checkpoint, a.style_map), lib.style_map.latents, lambda i: bar.update(1))
        else:
            values = S.library_traits(lib, lambda i: bar.update(1))
        bar.close()
        if a.traits_cache:
            np.save(a.traits_cache, values)
    sd = S.fit(lib.style_map.latents.astype(np.float32), values, edge=a.edge)
    sd.save(a.out)
    print(f"{sd.fonts} of {len(values)} fonts with every trait measured → {a.out}")
    print("| trait | R² from the code (5-fold) | spread |\n|---|---|---|")
    for t, r, s in zip(sd.traits, sd.r2, sd.std):
        print(f"| {t} | {r:.3f} | {s:.4f}{' (log)' if t in S.LOG_TRAITS else ''} |")
    return 0


def picked(n_fonts: int, count: int, seed: int) -> list:
    """The style-map fonts ``check`` sweeps at ``seed``: ``count`` of ``n_fonts``, sorted."""
    return sorted(np.random.default_rng(seed).choice(n_fonts, size=count, replace=False).tolist())


def calibrate(a) -> int:
    torch.set_num_threads(cpu_threads())
    studio = Studio(a.checkpoint, a.style_map)
    sd = S.StyleDirections.load(a.directions)
    n = len(studio.library.style_map)
    held_out = set(picked(n, a.check_fonts, 0))
    order = [i for i in np.random.default_rng(a.seed).permutation(n).tolist() if i not in held_out][:a.fonts]
    latents = studio.library.style_map.latents[order].astype(np.float32)
    for r in range(a.rounds):
        bar = tqdm(total=len(order), desc=f"round {r + 1}: the decoder's response", unit="font")
        up, down = R.response(studio, sd, latents, a.amount, lambda i: bar.update(1))
        bar.close()
        print(f"round {r + 1}: response before (rows: traits moved; columns: directions; up / down)")
        for t, ru, rd in zip(sd.traits, up, down):
            print(f"  {t:>10}: " + "  ".join(f"{u:+.2f}/{d:+.2f}" for u, d in zip(ru, rd)))
        sd = sd.calibrated(up, down, a.floor)
    out = a.out or a.directions
    sd.save(out)
    print(f"calibrated on {len(order)} fonts (±{a.amount:g} spreads, {a.rounds} round(s)) → {out}")
    return 0


def check(a) -> int:
    torch.set_num_threads(cpu_threads())
    studio = Studio(a.checkpoint, a.style_map)
    sd = S.StyleDirections.load(a.directions)
    lib = studio.library
    picks = picked(len(lib.style_map), a.fonts, a.seed)
    rows = []
    for i in tqdm(picks, desc="fonts", unit="font"):
        z = lib.style_map.latents[i].astype(np.float32)
        for name in sd.names:
            amounts, values = R.sweep(studio, sd, z, name, a.steps)
            rows.append({"font": lib.name(i), "slider": name, **R.judged(sd, name, values, a.tolerance, a.share),
                         "values": values.round(3).tolist(), "amounts": amounts.tolist()})
    print(f"| slider | monotonic | its trait's change over ±{LIMITS.style_reach:g} (spreads) | others' largest change "
          f"(mean / worst) | others ≤ {a.tolerance:g}{f' or {a.share:g} of its own' if a.share else ''} |\n|---|---|---|---|---|")
    for name in sd.names:
        mine = [r for r in rows if r["slider"] == name]
        worst = max(mine, key=lambda r: r["others_max"])
        print(f"| {name} | {sum(r['monotonic'] for r in mine)}/{len(mine)} | "
              f"{np.mean([r['change'] for r in mine]):.2f} | {np.mean([r['others_max'] for r in mine]):.2f} / "
              f"{worst['others_max']:.2f} ({worst['worst_other']}) | {sum(r['others_ok'] for r in mine)}/{len(mine)} |")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)
    return 0


def main(argv=None) -> int:
    a = parser().parse_args(argv)
    return {"build": build, "calibrate": calibrate, "check": check}[a.cmd](a)


if __name__ == "__main__":
    sys.exit(main())
