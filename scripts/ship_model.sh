#!/usr/bin/env bash
# Makes a finished training run's model the default (models/README.md):
#  1. chooses between the run's best.gdm (its best 250-step validation) and last.gdm by
#     the held-out evaluation of scripts/eval_checkpoint.sh (512 match sets of the
#     validation scenes: top-1 within match sets, ties to the later step; the JSONs go to
#     docs/results/ship/<run>/). Only held-out training scenes decide, never eval/, so the
#     benchmarks below cannot pick the model; then the current default is measured on the
#     same held-out data, and the choice must be above it (FORCE_SHIP=1 overrides): on the
#     correct matches at SIFT's precision over the real image pairs of the validation scenes
#     where those are prepared (`eval ratio --sfm`), else on the top-1;
#  2. stores the ratio the choice carries (its card's matching_ratio, the default of match,
#     colmap-export and the Python API): where its precision equals SIFT's at 0.8
#     on real image pairs of its own held-out validation scenes, judged by their SfM cameras
#     (work/scenes/SCENE; `geodesc eval ratio --sfm ... --store-in`), or where those are not
#     prepared on random warps of their photos (`--synthetic`), never on eval/; the figures go to docs/results/beyond-the-paper/ratio-calibration.json (where
#     docs/BEYOND_THE_PAPER.md reads them);
#  3. keeps the current default as models/$KEEP_AS (refused where that file exists, unless the
#     choice is installed already: a resumed ship), and installs
#     the calibrated choice as models/geodesc.gdm (copy to a temporary file, then rename);
#  4. fits the new default's compact-descriptor PCA (models/geodesc.pca, for --dims)
#     on training-scene images only (`geodesc train-pca`), and its VLAD retrieval codebook
#     (models/geodesc-vlad64.gdv, `geodesc train-codebook`);
#  5. renames the old default's "-geodesc" result files after its id
#     (scripts/retire_default_results.py: it stays in docs/RESULTS.md beside the new one),
#     then runs scripts/run_benchmarks.sh, which measures the new default into new
#     "-geodesc" files and regenerates docs/RESULTS.md.
# The model card (models/README.md) is then written by hand from those files.
#   usage: scripts/ship_model.sh [RUN_DIR]   (default work/runs/geodesc-fixed-hardnet)
#   env:   GEODESC_BIN, WORK (default work), KEEP_AS (the file name the current default is kept under; default
#          l2net-geodesc-e2mean.gdm, which holds the default before the study, so the next
#          ship must name another), FORCE=1 (ship an
#          unfinished run), FORCE_SHIP=1 (ship a choice not above the current default on the
#          held-out scenes), EVAL_ONLY=1 (stop after step 1)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
run=${1:-work/runs/geodesc-fixed-hardnet}
bin=${GEODESC_BIN:-$here/build/geodesc}
work=${WORK:-$here/work}  # the prepared training scenes (work/scenes/SCENE)
keep=models/${KEEP_AS:-l2net-geodesc-e2mean.gdm}
# Its own folder: eval_checkpoint.sh keeps a result that exists, and another run's at the
# same step must not stand for this one's (it also refuses a file of another model).
out=docs/results/ship/$(basename "$run")
for f in best.gdm last.gdm; do
  [ -f "$run/$f" ] || { echo "$run: no $f (not a training run folder)" >&2; exit 1; }
done
# Copies, so that a run still writing (FORCE=1) cannot change a model between its reads.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cp "$run/best.gdm" "$run/last.gdm" "$tmp/"
steps=$("$bin" info "$tmp/last.gdm" --get /config/steps)
# Before anything is written: the current default needs a free KEEP_AS, unless it is this run's
# model already (a resumed ship).
if [ -f "$keep" ] && [ "$("$bin" info models/geodesc.gdm --get /name)" != "$("$bin" info "$tmp/last.gdm" --get /name)" ]; then
  echo "$keep exists: set KEEP_AS to a new file name for the current default" >&2
  exit 1
fi
last_step=$("$bin" info "$tmp/last.gdm" --get /steps)
best_step=$("$bin" info "$tmp/best.gdm" --get /steps)
if [ "$last_step" -lt "$steps" ] && [ "${FORCE:-0}" != 1 ]; then
  echo "$run: at step $last_step of $steps (FORCE=1 ships it anyway)" >&2
  exit 1
fi
accuracy() {  # accuracy PATCHES.json: the match-set top-1 of an `eval patches` JSON
  python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["metrics"]["matchset_accuracy"])' "$1"
}
above() {  # above A B: whether A > B
  python3 -c 'import sys; sys.exit(0 if float(sys.argv[1]) > float(sys.argv[2]) else 1)' "$1" "$2"
}
top1() {  # top1 MODEL STEP: held-out match-set top-1, from eval_checkpoint.sh's patches JSON
  HELD_OUT_ONLY=1 scripts/eval_checkpoint.sh "$1" "$out" >&2
  accuracy "$out/patches-step$2.json"
}
best=$(top1 "$tmp/best.gdm" "$best_step")
last=$(top1 "$tmp/last.gdm" "$last_step")
echo "held-out top-1 (512 sets): best.gdm (step $best_step) $best, last.gdm (step $last_step) $last"
choice=$tmp/last.gdm chosen=$last
above "$best" "$last" && choice=$tmp/best.gdm chosen=$best
echo "shipping $(basename "$choice") of $run"
scenes=$("$bin" info "$choice" --get /config/validation_scenes)
held_out=() prepared=()
for s in $scenes; do
  [ -d "$here/../shared/data/train/$s/images" ] && held_out+=("$here/../shared/data/train/$s/images")
  [ -f "$work/scenes/$s/dataset/summary.json" ] && prepared+=("$work/scenes/$s")
done
# Real pairs of the prepared validation scenes where every one is prepared (the warps are far
# easier than real photos, so their ratio is strict: docs/BEYOND_THE_PAPER.md, part 3);
# otherwise warps of their photos.
real_pairs=0
if [ ${#prepared[@]} -gt 0 ] && [ ${#prepared[@]} -eq ${#held_out[@]} ]; then
  calibration=(--sfm "${prepared[@]}") real_pairs=1
else
  [ ${#held_out[@]} -gt 0 ] || { echo "$run: no images of its validation scenes to calibrate the ratio on" >&2; exit 1; }
  echo "ship: validation scenes not prepared in $work/scenes: the ratio is calibrated on warps of their photos" >&2
  calibration=(--synthetic "${held_out[@]}")
fi
calibrate() {  # calibrate MODEL JSON [--store-in OUT]: eval ratio on the held-out pairs, kept in $out if there
  local model=$1 json=$2; shift 2
  [ -f "$json" ] && [ $# -eq 0 ] && return
  "$bin" eval ratio --model "$model" --data '' "${calibration[@]}" --json "$json.tmp" --plot "${json%.json}.png" "$@" >&2
  mv "$json.tmp" "$json"
}
pairs_correct() {  # pairs_correct RATIO.json: GeoDesc's correct matches at the baseline's precision
  python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["correct_at_baseline_precision"]["geodesc"])' "$1"
}
# 1b. The choice replaces the default only where it is better on the same held-out data: the
# current default is measured again here (the scenes may have been prepared again since its
# card), on the choice's validation scenes; its results are kept in $out beside the choice's, so
# of the same preparation (eval_checkpoint.sh checks). Where the validation scenes are prepared,
# their real image pairs decide (the correct matches at SIFT's precision, `eval ratio --sfm`:
# it told the last two defaults apart by 3.6 %, where the top-1 moved by 0.04 points); the
# top-1 decides otherwise. Skipped for a resumed ship.
default_id=$("$bin" info models/geodesc.gdm --id)
pairs_json=$out/pairs-$("$bin" info "$choice" --id).json
if [ "$("$bin" info models/geodesc.gdm --get /name)" != "$("$bin" info "$choice" --get /name)" ]; then
  val=()
  for s in $scenes; do val+=("$work/scenes/$s/dataset"); done
  against=$out/default-$default_id-patches.json
  [ -f "$against" ] || "$bin" eval patches --model models/geodesc.gdm --data "${val[@]}" --match-sets 512 \
    --json "$against" >&2
  current=$(accuracy "$against")
  echo "held-out top-1 (512 sets): the choice $chosen, the current default $default_id $current"
  ours=$chosen theirs=$current measure="held-out top-1"
  if [ $real_pairs = 1 ]; then
    calibrate "$choice" "$pairs_json" --store-in "$tmp/calibrated.gdm"
    calibrate models/geodesc.gdm "$out/default-$default_id-pairs.json"
    ours=$(pairs_correct "$pairs_json") theirs=$(pairs_correct "$out/default-$default_id-pairs.json")
    measure="correct matches at SIFT's precision on the held-out pairs"
    echo "$measure: the choice $ours, the current default $theirs"
  fi
  if ! above "$ours" "$theirs"; then
    if [ "${FORCE_SHIP:-0}" != 1 ]; then
      echo "$run: not better than the current default on the held-out scenes ($measure; FORCE_SHIP=1 ships it anyway)" >&2
      exit 1
    fi
    echo "FORCE_SHIP=1: shipping a choice that is not better on the held-out scenes" >&2
  fi
fi
[ "${EVAL_ONLY:-0}" = 1 ] && exit 0
[ -f "$tmp/calibrated.gdm" ] || calibrate "$choice" "$pairs_json" --store-in "$tmp/calibrated.gdm"
cp "$pairs_json" docs/results/beyond-the-paper/ratio-calibration.json
cp "${pairs_json%.json}.png" docs/results/beyond-the-paper/ratio-calibration.png
choice=$tmp/calibrated.gdm
# The check above left $keep in place only where the current default is this run's already.
[ -f "$keep" ] || cp models/geodesc.gdm "$keep"
cp "$choice" models/geodesc.gdm.tmp
mv models/geodesc.gdm.tmp models/geodesc.gdm
new_id=$("$bin" info models/geodesc.gdm --id)
python3 scripts/retire_default_results.py "$new_id"
"$bin" info | head -5
"$bin" train-pca --images "$here"/../shared/data/train/*/images --per-folder 2 --per-image 1000 \
  --out models/geodesc.pca
# The retrieval codebook is pinned to the model id too (docs/CLI.md, "Large collections").
"$bin" train-codebook --images "$here"/../shared/data/train/*/images --every 3 --out models/geodesc-vlad64.gdv
scripts/run_benchmarks.sh
