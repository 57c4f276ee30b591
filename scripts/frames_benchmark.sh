#!/usr/bin/env bash
# The keypoint frame options (`--frames`, docs/FRAMES.md) on the evaluation sets,
# all on the same SIFT keypoints and the shipped model (or MODEL):
#  - Oxford matching score and recall (`geodesc eval homography --frames F`);
#  - graf 1-2 .. 1-6 correct matches through `geodesc match` at the model's ratio;
#  - SfM on Fountain and Herzjesu through `geodesc eval sfm` (the paper's protocol:
#    mutual nearest neighbours, COLMAP's verification and mapper), with camera errors;
#  - the frame oracle (scripts/frame_oracle.py --frames F): the detected row
#    beside the carried orientation, similarity frame and affine frame, on
#    Oxford (mutual NN) and on graf at the model's ratio.
# Results go to docs/results/frames/ (one JSON per option and measurement; a
# result that exists is kept, delete it to re-run), then docs/RESULTS.md is
# regenerated. These sets choose nothing: the default is chosen on the
# validation scenes (scripts/frames_validation.sh).
#   usage: scripts/frames_benchmark.sh [FRAMES...]   (default: every option)
#   env:   GEODESC_BIN (default build/geodesc), MODEL (default: the shipped model), REPORT=0 (no RESULTS.md),
#          ORACLE=0 (no frame oracle), WORK (SfM work folders; default work/frames)
set -uo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
bin=${GEODESC_BIN:-$here/build/geodesc}
oxford=$here/../shared/data/eval/oxford
strecha=$here/../shared/data/eval/strecha
work=${WORK:-$here/work/frames}
[ -d "$oxford" ] || { echo "frames_benchmark: no Oxford sequences at $oxford" >&2; exit 1; }
model=()
[ -n "${MODEL:-}" ] && model=(--model "$MODEL")
R=docs/results/frames
mkdir -p "$R"
frames=("$@")
[ ${#frames[@]} -gt 0 ] || frames=(sift upright baumberg orinet affnet affnet+orinet ours-orinet ours-affnet ours)
ratio=$("$bin" info "${MODEL:-models/geodesc.gdm}" --get /matching_ratio 2>/dev/null || echo 0)
run() {  # run OUT.json COMMAND...: skip if OUT exists, report failures and go on
  local out=$1; shift
  [ -f "$out" ] && { echo "have $out"; return; }
  echo "== $*"
  "$@" || echo "FAILED ($?): $*" >&2
}
# SfM's baseline: the SIFT descriptor (its own frames) through the same path.
for scene in fountain-P11 herzjesu-P8; do
  out=$R/sfm-$scene-sift-descriptor.json
  [ -f "$out" ] || rm -rf "$work/sfm-$scene-sift-descriptor"
  run "$out" "$bin" eval sfm --images "$strecha/$scene" --work "$work/sfm-$scene-sift-descriptor" --descriptor sift \
    --json "$out"
done
# The direct measurements of every option first, then the oracle (four descriptions a pair).
for f in "${frames[@]}"; do
  tag=${f//+/-}
  for scene in fountain-P11 herzjesu-P8; do
    out=$R/sfm-$scene-$tag.json
    [ -f "$out" ] || rm -rf "$work/sfm-$scene-$tag"
    run "$out" "$bin" eval sfm --images "$strecha/$scene" --work "$work/sfm-$scene-$tag" --frames "$f" "${model[@]}" \
      --json "$out"
  done
  run $R/homography-$tag.json "$bin" eval homography --frames "$f" "${model[@]}" --json $R/homography-$tag.json
  for k in 2 3 4 5 6; do
    run $R/graf1-$k-$tag.json "$bin" match "$oxford/graf/img1.png" "$oxford/graf/img$k.png" --frames "$f" "${model[@]}" \
      --geometry homography --gt-homography "$oxford/graf/H1to${k}p.xml" --json $R/graf1-$k-$tag.json
  done
done
for f in "${frames[@]}"; do
  [ "${ORACLE:-1}" = 0 ] && break
  tag=${f//+/-}
  [ "$f" = upright ] && continue  # carried orientations are the point of the oracle: upright has none
  run $R/frame-oracle-frames-$tag-graf-ratio.json /usr/bin/python3 scripts/frame_oracle.py --frames "$f" "${model[@]}" \
    --sequences graf --ratio "$ratio" --json $R/frame-oracle-frames-$tag-graf-ratio.json
  run $R/frame-oracle-frames-$tag.json /usr/bin/python3 scripts/frame_oracle.py --frames "$f" "${model[@]}" \
    --json $R/frame-oracle-frames-$tag.json
done
[ "${REPORT:-1}" = 0 ] || GEODESC_BIN=$bin bash scripts/results_report.sh
