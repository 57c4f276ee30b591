#!/usr/bin/env bash
# A photo folder as users have them: two unrelated scenes of the training data
# (bundler_kermit and sceaux_castle, 11 photos each) and 5 distractors, one photo
# each of five other scenes. `geodesc reconstruct` with its defaults, and
# COLMAP's own pipeline (feature_extractor + exhaustive_matcher + mapper) on the
# same folder; scripts/messy_folder_table.py reads both databases and models:
# verified pairs that cross scenes, the models and their images, the distractors
# registered, wall time. Records: docs/results/messy-folder/{geodesc,colmap}.json
# and TABLE.md. Resumable: a finished side is kept.
#   usage: scripts/messy_folder_benchmark.sh        env: GEODESC_BIN, WORK (default work/messy-folder)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
bin=${GEODESC_BIN:-$here/build/geodesc}
work=${WORK:-$here/work/messy-folder}
train=$here/../shared/data/train
out=docs/results/messy-folder
[ -d "$train/bundler_kermit" ] || { echo "messy-folder benchmark: no training data at $train" >&2; exit 1; }
mkdir -p "$out" "$work"
photos=$work/photos
if [ ! -d "$photos" ]; then
  mkdir -p "$photos.tmp"
  for scene in bundler_kermit sceaux_castle; do
    for f in "$train/$scene"/images/*; do ln -s "$f" "$photos.tmp/$scene--$(basename "$f")"; done
  done
  for scene in bundler_et sacre_coeur fox lund monstree; do
    f=$(find "$train/$scene/images" -maxdepth 1 -type f | sort | head -n 1)
    ln -s "$f" "$photos.tmp/$scene--$(basename "$f")"
  done
  mv "$photos.tmp" "$photos"
fi
if [ ! -f "$out/geodesc.json" ]; then
  rm -rf "$work/geodesc"
  SECONDS=0
  "$bin" reconstruct --images "$photos" --out "$work/geodesc" > "$work/geodesc.log" 2>&1 || true
  python3 scripts/messy_folder_table.py record "$work/geodesc" "$SECONDS" "$out/geodesc.json"
fi
if [ ! -f "$out/colmap.json" ]; then
  rm -rf "$work/colmap"
  mkdir -p "$work/colmap/sparse"
  SECONDS=0
  {
    colmap feature_extractor --database_path "$work/colmap/database.db" --image_path "$photos" \
      --SiftExtraction.use_gpu 0 &&
      colmap exhaustive_matcher --database_path "$work/colmap/database.db" --SiftMatching.use_gpu 0 &&
      colmap mapper --database_path "$work/colmap/database.db" --image_path "$photos" \
        --output_path "$work/colmap/sparse"
  } > "$work/colmap.log" 2>&1 || true
  python3 scripts/messy_folder_table.py record "$work/colmap" "$SECONDS" "$out/colmap.json"
fi
python3 scripts/messy_folder_table.py table "$out/geodesc.json" "$out/colmap.json" > "$out/TABLE.md"
cat "$out/TABLE.md"
