#!/usr/bin/env bash
# Copies a training run's resumable state (checkpoint with the Adam state,
# config, log, the best-so-far model) into models/training-state/<run>/ so that it can be committed:
# a new machine keeps only the repository, and scripts/train_shipped_model.sh
# restores the run from there. Stop the run first (after a checkpoint).
#   usage: scripts/save_training_state.sh [RUN_DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
run=${1:-$here/work/runs/geodesc-e2mean-2}
bin=${GEODESC_BIN:-$here/build/geodesc}
[ -f "$run/checkpoint.pt" ] || { echo "$run: no checkpoint.pt" >&2; exit 1; }
if pgrep -f -- "--out $run( |$)" > /dev/null; then echo "$run: still training; stop it first" >&2; exit 1; fi
state=$here/models/training-state/$(basename "$run")
mkdir -p "$state"
for f in checkpoint.pt config.json log.csv best.gdm ORIGIN.txt; do
  [ -f "$run/$f" ] || continue
  cp "$run/$f" "$state/.$f.tmp" && mv "$state/.$f.tmp" "$state/$f"
done
step=$("$bin" info "$run/last.gdm" --get /steps)
echo "$step" > "$state/STEP"
echo "saved $run at step $step into $state ($(du -sh "$state" | cut -f1))"
