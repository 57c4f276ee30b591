#!/usr/bin/env bash
# The reconstruction study: every row of configs/reconstruction/rows.txt
# through `geodesc eval sfm`, on the selection scene (entry-P10, from the
# training data: the reconstruction path's defaults are chosen there) and the
# evaluation scenes (Strecha fountain-P11, herzjesu-P8), with COLMAP's own SIFT
# pipeline as rows of the same run. Records: docs/results/reconstruction/<scene>/<row>-<descriptor>.json
# (and a model-view picture per record); `scripts/results_report.sh` (with `geodesc eval report --reconstruction
# docs/results/reconstruction`) tables them in docs/RESULTS.md.
# On scenes with ground-truth cameras, `geodesc eval consistency` measures each record's verified
# matches and tracks against the true epipolar lines: <scene>/consistency/<row>-<descriptor>.json.
# Resumable: a row whose JSON exists is kept, so running it again goes on where it stopped. A row that
# made no model leaves <row>-<descriptor>.failed (its error line) instead, kept as well.
# A scene NAME@K is every K-th photo of NAME (the first, the (K+1)-th, ...), with their ground-truth
# cameras: sparse views, made as links under WORK/subsets/.
#   usage: scripts/reconstruction_study.sh [SCENE...]   (default: entry-P10 fountain-P11 herzjesu-P8)
#   env:   GEODESC_BIN (default build/geodesc), WORK (default work/reconstruction), ROWS (only these rows),
#          PLOT_ROWS (rows that get a model-view picture; default "colmap refine"),
#          ROWS_FILE (default configs/reconstruction/rows.txt), OUT (default docs/results/reconstruction),
#          REPORT (default 1: regenerate docs/RESULTS.md at the end; 0: not)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
bin=${GEODESC_BIN:-$here/build/geodesc}
work=${WORK:-$here/work/reconstruction}
data=$here/../shared/data
out=${OUT:-docs/results/reconstruction}
rows=${ROWS_FILE:-configs/reconstruction/rows.txt}
plot_rows=${PLOT_ROWS:-colmap refine}
[ -d "$data/eval/strecha" ] || { echo "no evaluation data at $data/eval/strecha" >&2; exit 1; }
scene_dir() {
  if [[ $1 == *@* ]]; then
    subset_dir "${1%@*}" "${1#*@}"
    return
  fi
  case $1 in
    fountain-P11|herzjesu-P8) echo "$data/eval/strecha/$1" ;;
    *) echo "$data/train/$1" ;;
  esac
}
# subset_dir SCENE K: a folder of links to every K-th photo of SCENE and its ground-truth cameras.
subset_dir() {
  local full dir i=0 f name
  full=$(scene_dir "$1")
  dir=$work/subsets/$1@$2
  if [ ! -d "$dir/images" ]; then
    mkdir -p "$dir.tmp/images"
    for f in "$full"/images/*; do
      name=$(basename "$f")
      if (( i % $2 == 0 )); then
        ln -s "$f" "$dir.tmp/images/$name"
        if [ -f "$full/gt_dense_cameras/$name.camera" ]; then
          mkdir -p "$dir.tmp/gt_dense_cameras"
          ln -s "$full/gt_dense_cameras/$name.camera" "$dir.tmp/gt_dense_cameras/$name.camera"
        fi
      fi
      i=$((i + 1))
    done
    rm -rf "$dir"
    mv "$dir.tmp" "$dir"
  fi
  echo "$dir"
}
# consistency SCENE IMAGES RECORD RUN: the record's model and database against the true cameras,
# where the scene has them and the run's files are still there (kept: an existing record).
consistency() {
  local gt=$2/gt_dense_cameras record=$out/$1/consistency/$3.json model
  [ -d "$gt" ] && [ ! -f "$record" ] && [ -f "$4/database.db" ] || return 0
  model=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1])).get("model_dir", ""))' "$out/$1/$3.json")
  [ -d "$model" ] || return 0
  mkdir -p "$out/$1/consistency"
  "$bin" eval consistency --model "$model" --gt-cameras "$gt" --database "$4/database.db" --json "$record" \
    > "$4.consistency.log" 2>&1 || echo "FAILED: consistency of $1 $3 (see $4.consistency.log)" >&2
}
scenes=("$@")
[ ${#scenes[@]} -gt 0 ] || scenes=(entry-P10 fountain-P11 herzjesu-P8)
mkdir -p "$out"
cp "$rows" "$out/rows.txt"
for scene in "${scenes[@]}"; do
  images=$(scene_dir "$scene")
  [ -d "$images" ] || { echo "reconstruction study: no scene $images" >&2; exit 1; }
  mkdir -p "$out/$scene" "$work/$scene"
  while read -r name descriptors flags; do
    [[ -z $name || $name == \#* ]] && continue
    [ -n "${ROWS:-}" ] && [[ " $ROWS " != *" $name "* ]] && continue
    for d in ${descriptors//,/ }; do
      json=$out/$scene/$name-$d.json
      run=$work/$scene/$name-$d
      if [ -f "$json" ]; then
        consistency "$scene" "$images" "$name-$d" "$run"
        continue
      fi
      [ -f "${json%.json}.failed" ] && continue  # a recorded failure: delete it to try again
      rm -rf "$run"
      descriptor=()
      [ "$d" = colmap ] || descriptor=(--descriptor "$d")
      echo "== $scene $name $d: $(date +%T)"
      plot=()  # pictures of the baseline and of the defaults' row only (docs/RESULTS.md shows them)
      [[ " $plot_rows " == *" $name "* ]] && plot=(--plot "$out/$scene/$name-$d.png")
      # shellcheck disable=SC2086  # the flags are words by design
      if ! "$bin" eval sfm --images "$images" --work "$run" "${descriptor[@]}" $flags --label "$name" \
          --json "$json" "${plot[@]}" > "$run.log" 2>&1; then
        echo "FAILED: $scene $name $d (see $run.log)" >&2
        # Recorded: a pipeline that makes no model is a result (its last error line).
        grep '^geodesc: ' "$run.log" | tail -n 1 > "${json%.json}.failed" || echo "failed" > "${json%.json}.failed"
        continue
      fi
      tail -n 4 "$run.log" | grep -v '^sfm:' || true
      consistency "$scene" "$images" "$name-$d" "$run"
    done
  done < "$rows"
done
[ "${REPORT:-1}" = 0 ] || GEODESC_BIN=$bin bash scripts/results_report.sh
echo "== reconstruction study: done $(date +%T)"
