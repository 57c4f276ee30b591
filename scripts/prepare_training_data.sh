#!/usr/bin/env bash
# Prepares every training scene of ../shared/data/train (COLMAP SfM, visibility
# filter, match sets, patches) into work/scenes/<scene>. Resumable: re-run it
# after an interruption and finished steps are skipped.
#   usage: scripts/prepare_training_data.sh [DATA_ROOT] [WORK_ROOT]
#   env:   SKIP (scene names to leave out), ONLY (just these scenes), FORCE, WINDOW_K,
#          LEVEL_BLUR (1: the default; 0.5 the reference's half_sigma; re-cut with FORCE=1)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
data=${1:-$here/../shared/data/train}
work=${2:-$here/work/scenes}
bin=${GEODESC_BIN:-$here/build/geodesc}
# The released reference model's window (SIFT's support, 15 sqrt(2) sigma):
# more context than the paper's 12 sigma; extraction reads k from the model.
window_k=${WINDOW_K:-21.213203435596427}
level_blur=${LEVEL_BLUR:-1}
[ -d "$data" ] || { echo "no training data at $data" >&2; exit 1; }
mkdir -p "$work"
for scene_dir in "$data"/*/; do
  scene=$(basename "$scene_dir")
  [ -d "$scene_dir/images" ] || continue
  case " ${SKIP:-} " in *" $scene "*) echo "=== $scene skipped (SKIP)"; continue ;; esac
  if [ -n "${ONLY:-}" ]; then case " $ONLY " in *" $scene "*) ;; *) continue ;; esac; fi
  echo "=== $scene $(date +%T)"
  "$bin" prepare --images "$scene_dir/images" --work "$work/$scene" --name "$scene" \
    --window-k "$window_k" --level-blur "$level_blur" ${FORCE:+--force} > "$work/$scene.summary.json" 2> >(tee "$work/$scene.log" >&2) \
    || echo "FAILED: $scene (see $work/$scene.log)"
done
echo "=== done $(date +%T)"
