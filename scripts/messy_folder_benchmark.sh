#!/usr/bin/env bash
# A photo folder as users have them: two unrelated scenes of the training data
# (bundler_kermit and sceaux_castle, 11 photos each) and 5 distractors, one photo
# each of five other scenes. `geodesc reconstruct` with its defaults, and
# COLMAP's own pipeline (feature_extractor + exhaustive_matcher + mapper) on the
# same folder; scripts/messy_folder_table.py reads both databases and models:
# verified pairs that cross scenes, the models and their images, the distractors
# registered, wall time. Also a folder of 3 photos of each of the two scenes.
# Records: docs/results/messy-folder/{messy,three-each}-{geodesc,colmap}.json and
# TABLE.md. Resumable: a finished side is kept.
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
# make_folder DIR PER_SCENE DISTRACTORS: links named SCENE--FILE to the first PER_SCENE photos (all: 0)
# of each main scene and to one photo of each of the first DISTRACTORS other scenes.
make_folder() {
  local dir=$1 n=$2 d=$3 scene f
  [ -d "$dir" ] && return
  mkdir -p "$dir.tmp"
  for scene in bundler_kermit sceaux_castle; do
    find "$train/$scene/images" -maxdepth 1 -type f | sort | { [ "$n" -gt 0 ] && head -n "$n" || cat; } |
      while read -r f; do ln -s "$f" "$dir.tmp/$scene--$(basename "$f")"; done
  done
  for scene in bundler_et sacre_coeur fox lund monstree; do
    [ "$d" -gt 0 ] || break
    d=$((d - 1))
    f=$(find "$train/$scene/images" -maxdepth 1 -type f | sort | head -n 1)
    ln -s "$f" "$dir.tmp/$scene--$(basename "$f")"
  done
  mv "$dir.tmp" "$dir"
}
# run_both NAME: both pipelines on $work/NAME/photos, records $out/NAME-{geodesc,colmap}.json.
run_both() {
  local name=$1 photos=$work/$1/photos
  if [ ! -f "$out/$name-geodesc.json" ]; then
    rm -rf "$work/$name/geodesc"
    SECONDS=0
    "$bin" reconstruct --images "$photos" --out "$work/$name/geodesc" > "$work/$name/geodesc.log" 2>&1 || true
    python3 scripts/messy_folder_table.py record "$work/$name/geodesc" "$SECONDS" "$out/$name-geodesc.json"
  fi
  if [ ! -f "$out/$name-colmap.json" ]; then
    rm -rf "$work/$name/colmap"
    mkdir -p "$work/$name/colmap/sparse"
    SECONDS=0
    {
      colmap feature_extractor --database_path "$work/$name/colmap/database.db" --image_path "$photos" \
        --SiftExtraction.use_gpu 0 &&
        colmap exhaustive_matcher --database_path "$work/$name/colmap/database.db" --SiftMatching.use_gpu 0 &&
        colmap mapper --database_path "$work/$name/colmap/database.db" --image_path "$photos" \
          --output_path "$work/$name/colmap/sparse"
    } > "$work/$name/colmap.log" 2>&1 || true
    python3 scripts/messy_folder_table.py record "$work/$name/colmap" "$SECONDS" "$out/$name-colmap.json"
  fi
}
# The whole folder: 11 + 11 photos and 5 distractors; and 3 photos of each scene alone.
make_folder "$work/messy/photos" 0 5
make_folder "$work/three-each/photos" 3 0
run_both messy
run_both three-each
python3 scripts/messy_folder_table.py table "$out"/messy-geodesc.json "$out"/messy-colmap.json \
  "$out"/three-each-geodesc.json "$out"/three-each-colmap.json > "$out/TABLE.md"
cat "$out/TABLE.md"
