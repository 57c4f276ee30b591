#!/usr/bin/env bash
# Warp match sets (`geodesc prepare-warps`) for the photos of the accepted
# training scenes (configs/training_scenes.txt), the validation scenes of
# configs/study/reference.json left out, into WORK_ROOT/<scene>/dataset. The
# positives are given by random homographies, not by SIFT matching
# (src/dataset/warp_pairs.h says why). Photos only: no SfM, a few seconds a scene.
# Resumable: a scene with its summary.json is skipped.
#   usage: scripts/prepare_warps.sh [DATA_ROOT] [WORK_ROOT]
#   env:   GEODESC_BIN (default build/geodesc), WINDOW_K (default the reference's 21.2),
#          WARPS (per photo, default 2), CORNER_SHIFT (perspective, default the command's)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
data=${1:-$here/../shared/data/train}
work=${2:-$here/work/warps}
bin=${GEODESC_BIN:-$here/build/geodesc}
window_k=${WINDOW_K:-21.213203435596427}
[ -d "$data" ] || { echo "no training data at $data" >&2; exit 1; }
mapfile -t validation < <(python3 -c "import json; print('\n'.join(json.load(open('$here/configs/study/reference.json'))['validation_scenes']))")
mkdir -p "$work"
for scene in $(grep -v '^#' "$here/configs/training_scenes.txt" | awk 'NF {print $1}'); do
  case " ${validation[*]} " in *" $scene "*) echo "=== $scene: validation scene, left out"; continue ;; esac
  [ -f "$work/$scene/dataset/summary.json" ] && { echo "=== $scene: done"; continue; }
  echo "=== $scene $(date +%T)"
  "$bin" prepare-warps --images "$data/$scene/images" --out "$work/$scene/dataset" --name "$scene-warps" \
    --window-k "$window_k" --warps "${WARPS:-2}" ${CORNER_SHIFT:+--corner-shift "$CORNER_SHIFT"} \
    > "$work/$scene.summary.json"
done
echo "=== done $(date +%T)"
