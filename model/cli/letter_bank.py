"""`python -m model.cli.letter_bank --data DIR [--out assets/letter_bank.npz]`: build the
compact letter reader that checks random draws (``model.data.letter_bank``)."""
from __future__ import annotations

import argparse
import sys

from model import DEFAULT_LETTER_BANK
from model.data.dataset import load_split
from model.data.letter_bank import build


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m model.cli.letter_bank")
    p.add_argument("--data", required=True)
    p.add_argument("--fonts", type=int, default=2000)
    p.add_argument("--k", type=int, default=12)
    p.add_argument("--out", default=DEFAULT_LETTER_BANK)
    a = p.parse_args(argv)
    try:
        bank = build(load_split(a.data, "train"), a.fonts, a.k)
    except FileNotFoundError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    bank.save(a.out)
    print(f"wrote {a.out}: {len(bank.labels)} centroids")
    return 0


if __name__ == "__main__":
    sys.exit(main())
