#!/usr/bin/env bash
# A training run's resumable state (checkpoint with the Adam state, config,
# log, the best-so-far and the latest model, and the models of its snapshots:
# the candidates scripts/ship_model.sh chooses among) kept in models/training-state/<run>/ so that it
# can be committed: a new machine keeps only the repository.
#   save:    copies RUN's state there (stop the run first, after a checkpoint)
#   restore: copies it back into RUN if RUN has no checkpoint of its own
#            (scripts/train_shipped_model.sh does this before resuming)
#   usage: scripts/training_state.sh save|restore [RUN_DIR]
#   env:   STATE_ROOT (default models/training-state; scripts/kill_tests.sh
#          points it elsewhere), GEODESC_BIN
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
mode=${1:?usage: training_state.sh save|restore [RUN_DIR]}
run=$(realpath -m "${2:-$here/work/runs/geodesc-fixed-hardnet}")
bin=${GEODESC_BIN:-$here/build/geodesc}
state=${STATE_ROOT:-$here/models/training-state}/$(basename "$run")
# last.gdm too: resuming a finished run writes nothing, so a run restored at its
# last step would otherwise have no last.gdm for scripts/ship_model.sh.
files=(checkpoint.pt config.json log.csv best.gdm last.gdm ORIGIN.txt)

copy() {  # copy FROM TO: each state file that exists, through a temporary name
  mkdir -p "$2"
  for f in "${files[@]}"; do
    [ -f "$1/$f" ] || continue
    cp "$1/$f" "$2/.$f.tmp" && mv "$2/.$f.tmp" "$2/$f"
  done
  # Snapshot models (2.7 MB each; their 16 MB checkpoints stay behind).
  for f in "$1"/snapshots/step-*.gdm; do
    [ -f "$f" ] || continue
    mkdir -p "$2/snapshots"
    local name
    name=$(basename "$f")
    [ -f "$2/snapshots/$name" ] && cmp -s "$f" "$2/snapshots/$name" && continue
    cp "$f" "$2/snapshots/.$name.tmp" && mv "$2/snapshots/.$name.tmp" "$2/snapshots/$name"
  done
}

case $mode in
  save)
    [ -f "$run/checkpoint.pt" ] || { echo "$run: no checkpoint.pt" >&2; exit 1; }
    # Any training into a folder of this name (given as an absolute or a relative path).
    if pgrep -f -- "--out (.*/)?$(basename "$run")/?( |$)" > /dev/null; then echo "$run: still training; stop it first" >&2; exit 1; fi
    copy "$run" "$state"
    step=$("$bin" info "$run/last.gdm" --get /steps 2>/dev/null || echo "?")
    echo "$step" > "$state/STEP"
    echo "saved $run at step $step into $state ($(du -sh "$state" | cut -f1))" ;;
  restore)
    [ -f "$run/checkpoint.pt" ] && exit 0  # the run's own checkpoint is newer than any saved state
    [ -f "$state/checkpoint.pt" ] || exit 0
    copy "$state" "$run"
    echo "restored $run from $state (step $(cat "$state/STEP" 2>/dev/null || echo ?))" ;;
  *) echo "usage: training_state.sh save|restore [RUN_DIR]" >&2; exit 2 ;;
esac
