#!/usr/bin/env bash
# Trains (or resumes) the shipped model: configs/geodesc.json on every
# prepared scene under work/scenes but EXCLUDE (validation scenes are named in
# the config). Safe to re-run after an interruption: it resumes from the last
# checkpoint. On a new machine (work/ empty) it first restores the run's state
# that `scripts/training_state.sh save` committed; with no state at all, a new
# run starts from INIT's weights and step (geodesc train --init).
#   usage: scripts/train_shipped_model.sh [RUN_DIR] [extra geodesc train flags]
#   env:   GEODESC_BIN, EXCLUDE (default lund: the run continues the ablation's
#          config-5b run, which was trained without it; models/README.md),
#          PRECISION (fp32 | bf16; default bf16 on a CPU with AVX512-BF16, ~1.7x
#          faster per step there (`geodesc bench train`), else fp32; the paired
#          check scripts/precision_ab.sh found no loss penalty: models/README.md),
#          INIT (default models/l2net-geodesc-e2mean-1k.gdm, the config-5b run's
#          step 1,000, from which geodesc-e2mean-2 started; it was the default until
#          that run's step 12,250 shipped)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
# work/runs/geodesc-e2mean reached step 7,096 and was lost with its machine
# (2026-12-15); geodesc-e2mean-2 is its restart from the shipped step-1,000 model.
run=${1:-$here/work/runs/geodesc-e2mean-2}
shift || true
bin=${GEODESC_BIN:-$here/build/geodesc}
exclude=${EXCLUDE:-lund}
init=${INIT:-$here/models/l2net-geodesc-e2mean-1k.gdm}
data=()
for d in "$here"/work/scenes/*/dataset; do
  [ "$(basename "$(dirname "$d")")" = "$exclude" ] && continue
  [ -f "$d/index.bin" ] && data+=("$d")
done
[ ${#data[@]} -gt 0 ] || { echo "no prepared scenes: run scripts/prepare_training_data.sh" >&2; exit 1; }
"$here/scripts/training_state.sh" restore "$run"
precision=${PRECISION:-$(grep -qw avx512_bf16 /proc/cpuinfo 2>/dev/null && echo bf16 || echo fp32)}
echo "training on ${#data[@]} prepared scenes into $run, precision $precision"
exec "$bin" train --data "${data[@]}" --out "$run" --config "$here/configs/geodesc.json" --resume \
  --init "$init" --precision "$precision" "$@"
