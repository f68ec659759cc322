"""`python -m model.evaluate`: the paper's evaluation (``model.report.evaluate``).

    python -m model.evaluate --data DIR [--split test] [--n 100] [--out docs/eval.md]
        [--checkpoint assets/deepvecfont.pt] [--style-map assets/style_map.npz] [--samples 20]
        [--k-nearest 1] [--prior-only]

Writes ``--out`` (Markdown) and the numbers beside it (``.json``) and prints the Markdown;
``--prior-only`` prints only how letter-like random codes are, as JSON and Markdown.
"""
from __future__ import annotations

import argparse
import json
import sys

import torch

from model import DEFAULT_CHECKPOINT, DEFAULT_STYLE_MAP, cpu_threads
from model.report.evaluate import evaluate, prior_markdown, prior_report, write_report


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m model.evaluate")
    p.add_argument("--data", required=True)
    p.add_argument("--split", default="test")
    p.add_argument("--n", type=int, default=100)
    p.add_argument("--out", default="docs/eval.md")
    p.add_argument("--checkpoint", default=DEFAULT_CHECKPOINT)
    p.add_argument("--style-map", default=DEFAULT_STYLE_MAP)
    p.add_argument("--samples", type=int, default=20)
    p.add_argument("--k-nearest", type=int, default=1)
    p.add_argument("--prior-only", action="store_true",
                   help="only how letter-like random codes are (printed; --out is left alone)")
    return p


def main(argv=None):
    a = parser().parse_args(argv)
    torch.set_num_threads(cpu_threads())
    if a.prior_only:
        rep = prior_report(a.data, a.checkpoint)
        print(json.dumps(rep))
        print("\n".join(prior_markdown(rep["prior"], rep["spread"])))
        return 0
    r = evaluate(a.data, a.split, a.n, a.checkpoint, a.style_map, a.samples, a.k_nearest)
    print(write_report(r, a.out, a.checkpoint, a.data, a.split))
    return 0


if __name__ == "__main__":
    sys.exit(main())
