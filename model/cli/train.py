"""Train the neural rasterizer, the main model or the super-resolution net.

    python -m model.train {ndr|main|sr} --data DIR --run runs/NAME [--preset small]
        [--config JSON] [--minutes N] [--steps N] [--resume] [--device cpu|cuda]
        [--amp auto|bf16|off] [--ndr runs/ndr/last.pt] [--init assets/deepvecfont.pt]

The flags are the fields of ``model.training.options.TrainOptions`` (same names, same
defaults); what a run writes is ``model.training.loop``'s contract. Under ``torchrun
--nproc_per_node N -m model.train main … --run-dir DIR`` (torchrun's parser takes ``--run``
for its own) the run is data-parallel. The last line on stdout (rank 0) is the JSON
``{"step", "val"}``; a missing dataset is one line on stderr and exit code 2.
"""
from __future__ import annotations

import argparse
import json
import os
import sys

from model.training.loop import train
from model.training.options import TrainOptions


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m model.train", description=__doc__.split("\n\n")[0])
    p.add_argument("kind", choices=["ndr", "main", "sr"])
    p.add_argument("--data", required=True)
    # torchrun's own parser claims any "--run" (as a prefix of its --run-path): under
    # torchrun spell it --run-dir
    p.add_argument("--run", "--run-dir", dest="run", required=True)
    p.add_argument("--preset", default="small", choices=["tiny", "small", "original"])
    p.add_argument("--config", help="JSON object of Config overrides, e.g. '{\"w_kl\": 0.05}'")
    p.add_argument("--minutes", type=float, default=0, help="stop after this much training time")
    p.add_argument("--steps", type=int, default=0, help="horizon of the learning-rate schedule")
    p.add_argument("--max-steps", type=int, default=0, help="stop after this many steps")
    p.add_argument("--resume", action="store_true")
    p.add_argument("--device", default="cpu")
    p.add_argument("--amp", default="auto", choices=["auto", "bf16", "off"],
                   help="mixed precision: auto = bf16 autocast on cuda, full fp32 on cpu")
    p.add_argument("--ndr", help="rasterizer checkpoint (main training)")
    p.add_argument("--init", help="warm start from this checkpoint (e.g. assets/deepvecfont.pt): its networks, "
                                  "widened to the dataset's character set")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--log-every", type=int, default=20)
    p.add_argument("--val-every", type=int, default=300)
    p.add_argument("--val-fonts", type=int, default=64)
    p.add_argument("--checkpoint-minutes", type=float, default=5.0)
    return p


def main(argv=None):
    p = parser()
    a = p.parse_args(argv)
    if not a.minutes and not a.max_steps:
        p.error("give --minutes or --max-steps")
    options = TrainOptions(data=a.data, run=a.run, preset=a.preset, config=json.loads(a.config) if a.config else None,
                           minutes=a.minutes, steps=a.steps, max_steps=a.max_steps, resume=a.resume,
                           device=a.device, amp=a.amp, ndr=a.ndr, init=a.init, seed=a.seed, log_every=a.log_every,
                           val_every=a.val_every, val_fonts=a.val_fonts, checkpoint_minutes=a.checkpoint_minutes)
    try:
        out = train(a.kind, options)
    except (FileNotFoundError, ValueError, KeyError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if int(os.environ.get("RANK", "0")) == 0:
        print(json.dumps({"step": out["step"], "val": out["val"]}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
