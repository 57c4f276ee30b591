#!/usr/bin/env bash
# A short benchmark of one training checkpoint, for following a long run
# (models/HISTORY.md, "The continuation"): held-out validation with 512 match
# sets; image matching on random warps of the held-out scenes' photos (`eval
# ratio --synthetic`, SIFT on the same keypoints beside it: a held-out measure
# of whole-image matching like the benchmarks'); HPatches-format mAP, Oxford
# matching score, graf 1-3 through `geodesc match`, and both Strecha SfM
# scenes. About 8 minutes on 2 cores. Results go to
# OUT_DIR/<benchmark>-step<N>.json (N read from the model file; tabled by
# scripts/checkpoint_table.py); existing ones are kept, so it can be re-run
# after an interruption, but held-out results of another preparation of the
# validation scenes are refused (OUT_DIR/validation-preparation.txt).
#   usage: scripts/eval_checkpoint.sh MODEL.gdm [OUT_DIR]   (default docs/results/continuation)
#   env:   GEODESC_BIN (default build/geodesc), WORK (scratch, default work/eval),
#          HELD_OUT_ONLY=1 (only the two held-out measures: scripts/ship_model.sh's choice)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
[ $# -ge 1 ] || { echo "usage: $0 MODEL.gdm [OUT_DIR]" >&2; exit 2; }
model=$1
out=${2:-docs/results/continuation}
bin=${GEODESC_BIN:-$here/build/geodesc}
work=${WORK:-$here/work/eval}
eval_data=$here/../shared/data/eval
graf=/usr/share/doc/opencv-doc/examples/data
[ -d "$eval_data" ] || { echo "no evaluation data at $eval_data" >&2; exit 1; }
step=$("$bin" info "$model" --get /steps)
id=$("$bin" info "$model" --id)
# Held out by the model's own training run (its card's configuration).
val=() val_images=()
while read -r s; do
  val+=("$here/work/scenes/$s/dataset")
  val_images+=("$here/../shared/data/train/$s/images")
done < <("$bin" info "$model" --get /config/validation_scenes)
[ ${#val[@]} -gt 0 ] || { echo "$model: its card names no validation scenes" >&2; exit 1; }
mkdir -p "$out"
# The held-out patch results kept in OUT_DIR are of one preparation of the validation scenes
# (preparing them again moves the top-1 more than two models differ): its fingerprint is kept
# beside them, and results of another preparation are refused rather than compared.
for d in "${val[@]}"; do [ -f "$d/index.bin" ] || { echo "$d: not prepared (no index.bin)" >&2; exit 1; }; done
preparation=$(cat "${val[@]/%//index.bin}" | md5sum | cut -c1-16)
stamp=$out/validation-preparation.txt
if { compgen -G "$out/*patches*.json" || compgen -G "$out/*pairs*.json"; } > /dev/null && [ "$(cat "$stamp" 2> /dev/null)" != "$preparation" ]; then
  echo "$out: its held-out results are of another (or an unrecorded) preparation of the validation scenes ($stamp): move them away or use another OUT_DIR" >&2
  exit 1
fi
echo "$preparation" > "$stamp.tmp" && mv "$stamp.tmp" "$stamp"
run() {  # run NAME COMMAND...: skip if OUT_DIR/NAME-stepN.json exists (of this model: another's is refused)
  local json=$out/$1-step$step.json; shift
  if [ -f "$json" ]; then
    local had
    had=$(python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); print(j.get("model") or j.get("model_id") or "")' "$json")
    [ -z "$had" ] || [ "$had" = "$id" ] || { echo "$json: of model $had, not $id (another run at step $step: use another OUT_DIR)" >&2; exit 1; }
    echo "have $json"; return
  fi
  echo "== $json"
  "$@" --json "$json"
}
run patches "$bin" eval patches --model "$model" --data "${val[@]}" --match-sets 512
# 2,048 keypoints at most 768 px wide: a fifth of the default's cost, for a measure taken at every snapshot.
run warps "$bin" eval ratio --model "$model" --data '' --synthetic "${val_images[@]}" --max-keypoints 2048 \
  --max-side 768
[ "${HELD_OUT_ONLY:-0}" = 1 ] && exit 0
[ -d "$work/hpatches-oxford" ] || "$bin" eval hpatches-make --sequences "$eval_data/oxford" --out "$work/hpatches-oxford"
run hpatches "$bin" eval hpatches --model "$model" --data "$work/hpatches-oxford" --no-input-blur
run hpatches-blurred "$bin" eval hpatches --model "$model" --data "$work/hpatches-oxford" --input-blur
run homography "$bin" eval homography --model "$model"
run graf1-3 "$bin" match "$graf/graf1.png" "$graf/graf3.png" --model "$model" --geometry homography \
  --gt-homography "$graf/H1to3p.xml"
for scene in herzjesu-P8 fountain-P11; do
  [ -f "$out/sfm-$scene-step$step.json" ] || rm -rf "$work/continuation-sfm-$scene"
  run sfm-$scene "$bin" eval sfm --images "$eval_data/strecha/$scene" --work "$work/continuation-sfm-$scene" \
    --model "$model"
done
echo "step $step: results in $out"
