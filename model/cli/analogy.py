"""The retrieval-conditioned synthesis net (``model.nets.analogy``, trained by
``model.training.analogy``)::

    python -m model.cli.analogy prepare --data DIR --out FOLDER [--val-fonts 60]
    python -m model.cli.analogy train --prepared FOLDER --run RUN [--minutes 40] [--steps 20000]
    python -m model.cli.analogy ship --run RUN [--out assets/analogy.pt]

``prepare`` uses the shipped checkpoint and style map (``--checkpoint``, ``--style-map``);
``train`` resumes from RUN/last.pt; ``ship`` copies RUN/best.pt to the assets.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import sys

from model import DEFAULT_ANALOGY, DEFAULT_CHECKPOINT, DEFAULT_STYLE_MAP
from model.training import analogy


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m model.cli.analogy")
    sub = p.add_subparsers(dest="cmd", required=True)
    pr = sub.add_parser("prepare", help="the arrays the net trains on, from a dataset")
    pr.add_argument("--data", required=True)
    pr.add_argument("--out", required=True)
    pr.add_argument("--checkpoint", default=DEFAULT_CHECKPOINT)
    pr.add_argument("--style-map", default=DEFAULT_STYLE_MAP)
    pr.add_argument("--val-fonts", type=int, default=60)
    tr = sub.add_parser("train", help="train (or go on training) the net")
    tr.add_argument("--prepared", required=True)
    tr.add_argument("--run", required=True)
    tr.add_argument("--minutes", type=float, default=40.0)
    tr.add_argument("--steps", type=int, default=20000)
    tr.add_argument("--lr", type=float, default=1e-3)
    sh = sub.add_parser("ship", help="copy the run's best net to the assets")
    sh.add_argument("--run", required=True)
    sh.add_argument("--out", default=DEFAULT_ANALOGY)
    a = p.parse_args(argv)
    try:
        if a.cmd == "prepare":
            print(json.dumps(analogy.prepare(a.data, a.checkpoint, a.style_map, a.out, a.val_fonts)))
        elif a.cmd == "train":
            print(json.dumps(analogy.train(a.prepared, a.run, a.minutes, a.steps, a.lr)))
        else:
            shutil.copyfile(os.path.join(a.run, "best.pt"), a.out)
            print(f"wrote {a.out}")
    except (FileNotFoundError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
