#!/usr/bin/env bash
# The shipped checkpoint's training chain on this CPU: rasterizer, main model, super-
# resolution. Every stage resumes from its last.pt, so the script can be re-run after a stop.
# Usage: scripts/train-all.sh DATA RUNS [NDR_MIN MAIN_MIN SR_MIN]
set -euo pipefail
data=${1:-data/corpus50}; runs=${2:-runs}
ndr_min=${3:-20}; main_min=${4:-70}; sr_min=${5:-20}
common=(--data "$data" --preset small --resume --checkpoint-minutes 5)
python -m model.train ndr "${common[@]}" --run "$runs/ndr" --minutes "$ndr_min" --steps 1400 \
  --config '{"batch_fonts": 32, "targets": 8}'
python -m model.train main "${common[@]}" --run "$runs/main" --minutes "$main_min" --steps 4200 \
  --ndr "$runs/ndr/last.pt" --config '{"batch_fonts": 16, "targets": 8}'
python -m model.train sr "${common[@]}" --run "$runs/sr" --minutes "$sr_min" --steps 900 \
  --config '{"batch_fonts": 8, "targets": 4}'
