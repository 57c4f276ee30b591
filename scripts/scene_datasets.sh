#!/usr/bin/env bash
# The prepared dataset folders of training scenes, one per line: ROOT/<scene>/dataset
# for each SCENE given, or for the accepted scenes of configs/training_scenes.txt.
# Fails, naming the first, if a scene is not prepared.
#   usage: scripts/scene_datasets.sh ROOT [SCENE...]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
root=${1:?usage: scene_datasets.sh ROOT [SCENE...]}
shift
names=("$@")
[ ${#names[@]} -gt 0 ] || mapfile -t names < <(grep -v '^#' "$here/configs/training_scenes.txt" | awk 'NF {print $1}')
for s in "${names[@]}"; do
  [ -f "$root/$s/dataset/index.bin" ] || { echo "$root/$s is not prepared (scripts/prepare_training_data.sh)" >&2; exit 1; }
  echo "$root/$s/dataset"
done
