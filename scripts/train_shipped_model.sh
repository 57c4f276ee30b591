#!/usr/bin/env bash
# Trains (or resumes) a shipped model's recipe (CONFIG) on the accepted
# scenes of configs/training_scenes.txt, prepared under work/scenes (the
# validation scenes are named in the config and held out by the trainer). Safe
# to re-run after an interruption: it resumes from the last checkpoint. On a new
# machine (work/ empty) it first restores the run's state that
# `scripts/training_state.sh save` committed; with no state at all, a new run
# starts from scratch, or from INIT's weights and step (geodesc train --init).
#   usage: scripts/train_shipped_model.sh [RUN_DIR] [extra geodesc train flags]
#   env:   GEODESC_BIN, WORK (default work),
#          PRECISION (fp32 | bf16; default bf16 on a CPU with AVX512-BF16, ~1.7x
#          faster per step there (`geodesc bench train`), else fp32; the paired
#          check scripts/precision_ab.sh found no loss penalty: models/HISTORY.md),
#          INIT (a model file to start a new run from; default none),
#          CONFIG (default configs/geodesc.json, the recipe of l2net-fixed-hardnet.gdm,
#          7dbf9215, run into work/runs/geodesc-fixed-hardnet; the shipped model 2242ceb1 is
#          CONFIG=configs/geodesc-batch-1024.json into work/runs/geodesc-batch-1024:
#          models/README.md, "How to reproduce")
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
work=${WORK:-$here/work}
# The default run is 7dbf9215's; before it, 0269be25 came from
# work/runs/geodesc-e2mean-2 (models/HISTORY.md).
run=${1:-$work/runs/geodesc-fixed-hardnet}
shift || true
bin=${GEODESC_BIN:-$here/build/geodesc}
dirs=$("$here/scripts/scene_datasets.sh" "$work/scenes")
mapfile -t data <<< "$dirs"
"$here/scripts/training_state.sh" restore "$run"
precision=${PRECISION:-$(grep -qw avx512_bf16 /proc/cpuinfo 2>/dev/null && echo bf16 || echo fp32)}
init=()
[ -n "${INIT:-}" ] && init=(--init "$INIT")
echo "training on ${#data[@]} prepared scenes into $run, precision $precision"
exec "$bin" train --data "${data[@]}" --out "$run" --config "${CONFIG:-$here/configs/geodesc.json}" --resume \
  "${init[@]}" --precision "$precision" "$@"
