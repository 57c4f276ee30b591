#!/usr/bin/env bash
# Cuts a variant of the prepared training data from the same SfM models
# (work/scenes/<scene>/sparse/best; no SfM is re-run): the visibility filter,
# match sets and patches again, with another patch window or level blur, into
# work/scenes-<VARIANT>/<scene>. The training study compares data variants this
# way on identical geometry. Resumable like prepare_training_data.sh.
#   usage: scripts/prepare_variant.sh VARIANT   (k12: window k = 12, the paper's;
#          blur0.5: level blur 0.5, the reference's half_sigma)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
[ $# -eq 1 ] || { echo "usage: $0 k12|blur0.5" >&2; exit 2; }
bin=${GEODESC_BIN:-$here/build/geodesc}
data=$here/../shared/data/train
work=$here/work
window_k=21.213203435596427 level_blur=1
case $1 in
  k12) window_k=12 ;;
  blur0.5) level_blur=0.5 ;;
  *) echo "unknown variant '$1' (k12 or blur0.5)" >&2; exit 2 ;;
esac
mkdir -p "$work/scenes-$1"
for sparse in "$work"/scenes/*/sparse/best; do
  scene=$(basename "$(dirname "$(dirname "$sparse")")")
  [ -f "$work/scenes/$scene/dataset/index.bin" ] || continue
  echo "=== $1: $scene $(date +%T)"
  "$bin" prepare --images "$data/$scene/images" --sparse "$sparse" --work "$work/scenes-$1/$scene" --name "$scene" \
    --window-k "$window_k" --level-blur "$level_blur" > "$work/scenes-$1/$scene.summary.json" 2> >(tee "$work/scenes-$1/$scene.log" >&2) \
    || echo "FAILED: $scene (see $work/scenes-$1/$scene.log)"
done
