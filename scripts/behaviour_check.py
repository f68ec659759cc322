"""Proof that a restructuring left generation unchanged: runs ``python -m model.generate`` on a
fixed set of inputs and records a digest of every file of ``svg/`` and ``raw/`` and of
``summary.json`` with its timings removed.

    python scripts/behaviour_check.py record --out DIR        # DIR/<case>/ and DIR/digests.json
    python scripts/behaviour_check.py compare A/digests.json B/digests.json

The set: few-shot from DejaVu Sans (A B a b), DejaVu Serif Bold (H a m b), DejaVu Sans Mono
(A B a b), an SVG set (DejaVu Serif's A B a b exported as the model sees them), an
interpolation of two style-map fonts and a random seed. ``compare`` names each file that
differs and exits 1 if any does.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys

DEJAVU = "/usr/share/fonts/truetype/dejavu"
CASES = {
    "sans": ["few-shot", "--font", f"{DEJAVU}/DejaVuSans.ttf", "--chars", "ABab"],
    "serif-bold": ["few-shot", "--font", f"{DEJAVU}/DejaVuSerif-Bold.ttf", "--chars", "Hamb"],
    "mono": ["few-shot", "--font", f"{DEJAVU}/DejaVuSansMono.ttf", "--chars", "ABab"],
    "svg": None,  # filled in by ``record``: the exported files
    "interpolate": ["interpolate", "--a", "DejaVu Sans", "--b", "DejaVu Serif", "--t", "0.5"],
    "random": ["random", "--seed", "3"],
}


def _without_seconds(value):
    """The summary with every timing removed (the keys named ``seconds``)."""
    if isinstance(value, dict):
        return {k: _without_seconds(v) for k, v in value.items() if k != "seconds"}
    if isinstance(value, list):
        return [_without_seconds(v) for v in value]
    return value


def digests(folder: str) -> dict:
    out = {}
    for sub in ("svg", "raw"):
        for name in sorted(os.listdir(os.path.join(folder, sub))):
            with open(os.path.join(folder, sub, name), "rb") as f:
                out[f"{sub}/{name}"] = hashlib.sha256(f.read()).hexdigest()
    with open(os.path.join(folder, "summary.json")) as f:
        summary = _without_seconds(json.load(f))
    out["summary.json"] = hashlib.sha256(json.dumps(summary, sort_keys=True).encode()).hexdigest()
    return out


def record(out: str) -> None:
    os.makedirs(out, exist_ok=True)
    svg_dir = os.path.join(out, "svg-input")
    subprocess.run([sys.executable, "-m", "model.data", "export-svg", f"{DEJAVU}/DejaVuSerif.ttf", "--out", svg_dir],
                   check=True, capture_output=True)
    files = [os.path.join(svg_dir, "svg", n) for n in ("A_.svg", "B_.svg", "a.svg", "b.svg")]
    cases = dict(CASES, svg=["few-shot", "--svg", *files])
    result = {}
    for name, args in cases.items():
        folder = os.path.join(out, name)
        subprocess.run([sys.executable, "-m", "model.generate", *args, "--out", folder], check=True)
        result[name] = digests(folder)
    with open(os.path.join(out, "digests.json"), "w") as f:
        json.dump(result, f, indent=1, sort_keys=True)
    print(f"recorded {sum(map(len, result.values()))} digests of {len(result)} cases in {out}/digests.json")


def compare(a: str, b: str) -> int:
    with open(a) as f:
        da = json.load(f)
    with open(b) as f:
        db = json.load(f)
    differ = []
    for case in sorted(set(da) | set(db)):
        files_a, files_b = da.get(case, {}), db.get(case, {})
        differ += [f"{case}/{k}" for k in sorted(set(files_a) | set(files_b)) if files_a.get(k) != files_b.get(k)]
    total = sum(map(len, da.values()))
    for d in differ:
        print(f"differs: {d}")
    print(f"{total - len(differ)} of {total} files identical")
    return 1 if differ else 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("record")
    r.add_argument("--out", required=True)
    c = sub.add_parser("compare")
    c.add_argument("a")
    c.add_argument("b")
    args = p.parse_args(argv)
    if args.cmd == "record":
        record(args.out)
        return 0
    return compare(args.a, args.b)


if __name__ == "__main__":
    sys.exit(main())
