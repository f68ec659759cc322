#!/usr/bin/env bash
# Training on the wider corpus (Debian + Google Fonts, 75 characters), warm-started from the
# shipped checkpoint: the rasterizer from scratch (it is not shipped), then the main model and
# the super-resolution net from assets/deepvecfont.pt (the 52 letter slots carry over; the
# digits and punctuation start as the mean of the letters). Every stage resumes from its
# last.pt, so the script can be re-run after a stop; --init only applies to a fresh run.
# Usage: scripts/train-wide.sh DATA RUNS [NDR_MIN MAIN_MIN SR_MIN]
set -euo pipefail
data=${1:-data/corpus75}; runs=${2:-runs/wide}
ndr_min=${3:-20}; main_min=${4:-60}; sr_min=${5:-10}
common=(--data "$data" --preset small --resume --checkpoint-minutes 5)
python -m model.train ndr "${common[@]}" --run "$runs/ndr" --minutes "$ndr_min" --steps 1400 \
  --config '{"batch_fonts": 32, "targets": 8}'
python -m model.train main "${common[@]}" --run "$runs/main" --minutes "$main_min" --steps 6000 \
  --ndr "$runs/ndr/last.pt" --init assets/deepvecfont.pt \
  --config '{"batch_fonts": 16, "targets": 8, "lr": 5e-4, "warmup": 100}'
python -m model.train sr "${common[@]}" --run "$runs/sr" --minutes "$sr_min" --steps 900 \
  --init assets/deepvecfont.pt --config '{"batch_fonts": 8, "targets": 4}'
