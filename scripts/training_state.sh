#!/usr/bin/env bash
# A training run's resumable state (checkpoint with the Adam state, config,
# log, the best-so-far and the latest model, and the models of its snapshots,
# so that they can still be measured after work/ is gone) kept in models/training-state/<run>/ so that it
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

put() {  # put FILE DIR: FILE into DIR through a temporary name, unless DIR holds it unchanged
  local name
  name=$(basename "$1")
  mkdir -p "$2"
  cmp -s "$1" "$2/$name" && return
  cp "$1" "$2/.$name.tmp" && mv "$2/.$name.tmp" "$2/$name"
}

copy() {  # copy FROM TO: each state file that exists
  mkdir -p "$2"
  for f in "${files[@]}"; do
    [ -f "$1/$f" ] && put "$1/$f" "$2"
  done
  # Snapshot models (2.7 MB each; their 16 MB checkpoints stay behind).
  for f in "$1"/snapshots/step-*.gdm; do
    [ -f "$f" ] && put "$f" "$2/snapshots"
  done
  return 0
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
