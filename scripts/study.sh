#!/usr/bin/env bash
# The controlled training study: every row of configs/study/rows.txt
# trains configs/study/reference.json, with that row's overrides (`geodesc
# train --set`; a word against=ROW names the row it is read against in the table), for the same number of steps on the same validation scenes,
# then scores its last model on the proxies: HPatches-format V/M/R (upright
# set; again with the patches blurred to the model's training blur), Oxford matching score / recall, graf 1-3 correct matches, match-set
# top-1 on the held-out scenes. Each row's record goes to
# docs/results/study/<row>/ (config.json, log.csv, data.txt, scenes.json: which
# preparation of the scenes, one JSON per benchmark) and
# scripts/results_report.sh tables it in docs/RESULTS.md.
# Resumable: a killed run continues from its checkpoint, and finished
# evaluations are kept, so running it again goes on where it stopped.
#   usage: scripts/study.sh [ROW...]   (default: every row, in file order)
#   env:   STUDY_STEPS (default: the reference's "steps"), GEODESC_BIN (default build/geodesc),
#          WORK (default work), UNTIL (stop each run at this step for now)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
bin=${GEODESC_BIN:-$here/build/geodesc}
work=${WORK:-$here/work}
rows_file=configs/study/rows.txt
reference=configs/study/reference.json
eval_data=$here/../shared/data/eval
graf=$eval_data/oxford/graf
[ -d "$eval_data" ] || { echo "no evaluation data at $eval_data" >&2; exit 1; }
json_get() { python3 -c "import json,sys; v=json.load(open(sys.argv[1]))[sys.argv[2]]; print('\n'.join(v) if isinstance(v, list) else v)" "$@"; }
steps=${STUDY_STEPS:-$(json_get "$reference" steps)}
mapfile -t validation < <(json_get "$reference" validation_scenes)

# The scene folders of a data keyword: all (the accepted scenes), ten (the 10
# training scenes of the models before the 29-scene data, plus the validation
# scenes), warps (all, plus the warp match sets), or a variant cut from the same SfM models (scripts/prepare_variant.sh).
data_dirs() {
  case $1 in
    all) scripts/scene_datasets.sh "$work/scenes" ;;
    ten) scripts/scene_datasets.sh "$work/scenes" berlin bundler_et castle-P19 castle-P30 co3d_apple co3d_teddybear \
           co3d_toytrain monstree sacre_coeur sceaux_castle "${validation[@]}" ;;
    # all, plus warp match sets of the training scenes' photos (scripts/prepare_warps.sh).
    warps) scripts/scene_datasets.sh "$work/scenes" &&
           scripts/scene_datasets.sh "$work/warps" $(grep -v '^#' configs/training_scenes.txt | awk 'NF {print $1}' |
                                                     grep -vxF "$(printf '%s\n' "${validation[@]}")") ;;
    *) scripts/scene_datasets.sh "$work/scenes-$1" ;;
  esac || { echo "study: data '$1' is not prepared" >&2; return 1; }
}

run_row() {  # run_row NAME DATA [KEY=VALUE...]
  local name=$1 data=$2; shift 2
  local run=$work/study/$name record=docs/results/study/$name sets=()
  for kv in "$@"; do [[ $kv == against=* ]] || sets+=(--set "$kv"); done  # against=ROW: the table's comparator
  local dirs
  dirs=$(data_dirs "$data") || return 1
  mapfile -t dirs <<< "$dirs"
  echo "== study row $name ($data${*:+: $*}): $steps steps on ${#dirs[@]} scenes, $(date +%T)"
  "$bin" train --data "${dirs[@]}" --out "$run" --config "$reference" "${sets[@]}" --steps "$steps" \
    --stop-at "${UNTIL:-$steps}" --resume
  [ "$("$bin" info "$run/last.gdm" --get /steps)" -ge "$steps" ] || { echo "== $name: paused before step $steps"; return 0; }
  mkdir -p "$record"
  cp "$run/config.json" "$run/log.csv" "$record/"
  printf '%s\n' "${dirs[@]}" > "$record/data.txt"
  # Variants are cut from the SfM models of work/scenes, so that preparation names them too.
  python3 scripts/study_scenes_record.py "$work/scenes" "$record/data.txt" > "$record/scenes.json.tmp"
  mv "$record/scenes.json.tmp" "$record/scenes.json"
  cp "$rows_file" docs/results/study/rows.txt  # the table's row order
  [ -f "$run/weights.csv" ] && cp "$run/weights.csv" "$record/"
  local model=$run/last.gdm val=()
  # The held-out scenes as this row's data cut them (a variant's patches match its model's sampling).
  for s in "${validation[@]}"; do
    for d in "${dirs[@]}"; do [[ $d == */$s/dataset ]] && val+=("$d"); done
  done
  [ ${#val[@]} -eq ${#validation[@]} ] || { echo "study: row $name lacks a validation scene" >&2; return 1; }
  score() {  # score NAME COMMAND...: skip if the row has it (the JSONs are written atomically)
    local json=$record/$1.json; shift
    [ -f "$json" ] || "$@" --json "$json"
  }
  score patches "$bin" eval patches --model "$model" --data "${val[@]}" --match-sets 512
  [ -d "$work/eval/hpatches-oxford" ] || "$bin" eval hpatches-make --sequences "$eval_data/oxford" --out "$work/eval/hpatches-oxford"
  score hpatches "$bin" eval hpatches --model "$model" --data "$work/eval/hpatches-oxford" --no-input-blur
  # The same patches blurred to the model's training blur (its own extraction's).
  score hpatches-blurred "$bin" eval hpatches --model "$model" --data "$work/eval/hpatches-oxford" --input-blur
  score homography "$bin" eval homography --model "$model"
  score graf1-3 "$bin" match "$graf/img1.png" "$graf/img3.png" --model "$model" --geometry homography \
    --gt-homography "$graf/H1to3p.xml"
  echo "== $name: scored in $record"
}

wanted=" $* "
while read -r name data overrides; do
  [[ -z $name || $name == \#* ]] && continue
  [ $# -gt 0 ] && [[ $wanted != *" $name "* ]] && continue
  # shellcheck disable=SC2086  # the overrides are words by design
  run_row "$name" "$data" $overrides || echo "FAILED: study row $name" >&2
done < "$rows_file"
echo "== study: done $(date +%T)"
