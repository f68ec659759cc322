"""`python -m model.cli.export`: assemble the shipped checkpoint from training runs
(``model.training.export.export``).

    python -m model.cli.export --main runs/main/last.pt --sr runs/sr/last.pt --out assets/deepvecfont.pt [--half]
"""
from __future__ import annotations

import argparse
import os
import sys

from model.training.export import export


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m model.cli.export")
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
