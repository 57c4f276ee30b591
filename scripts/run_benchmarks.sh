#!/usr/bin/env bash
# Runs the whole evaluation suite into docs/results/ and regenerates
# docs/RESULTS.md. Each result that exists already is kept (delete a JSON to
# re-run it), so an interrupted run continues where it stopped.
#   usage: scripts/run_benchmarks.sh [MODEL.gdm]   (default: the shipped model)
#   env:   GEODESC_BIN (default build/geodesc), WORK (scratch, default work/eval)
set -uo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
bin=${GEODESC_BIN:-$here/build/geodesc}
work=${WORK:-$here/work/eval}
eval_data=$here/../shared/data/eval
[ -d "$eval_data" ] || { echo "no evaluation data at $eval_data" >&2; exit 1; }
model=()
[ $# -ge 1 ] && model=(--model "$1")
R=docs/results
mkdir -p "$work" "$R"
run() {  # run OUT.json COMMAND...: skip if OUT exists, report failures and go on
  local out=$1; shift
  [ -f "$out" ] && { echo "have $out"; return; }
  echo "== $*"
  "$@" || echo "FAILED ($?): $*" >&2
}
# TFeat, the published learned baseline, where its weights are (../shared/models).
tfeat=()
[ -f "${GEODESC_TFEAT_WEIGHTS:-$here/../shared/models/tfeat-liberty.params}" ] && tfeat=(tfeat) \
  || echo "TFeat weights missing: its rows are left out" >&2
graf=$eval_data/oxford/graf
for d in sift rootsift dspsift geodesc "${tfeat[@]}"; do
  m=(); [ $d = geodesc ] && m=("${model[@]}")
  run $R/homography-$d.json "$bin" eval homography --descriptor $d "${m[@]}" --json $R/homography-$d.json \
    --plot $R/homography-$d.png
  run $R/compactness-$d.json "$bin" eval compactness --descriptor $d "${m[@]}" --json $R/compactness-$d.json \
    --plot $R/compactness-$d.png
  # Oxford graf 1 -> 3 through `geodesc match` (the issue's acceptance pair), ratio test at each default.
  run $R/graf1-3-$d.json "$bin" match "$graf/img1.png" "$graf/img3.png" --descriptor $d "${m[@]}" \
    --geometry homography --gt-homography "$graf/H1to3p.xml" --json $R/graf1-3-$d.json
done
run $R/homography-geodesc-uint8.json "$bin" eval homography --quantize "${model[@]}" --json $R/homography-geodesc-uint8.json
# Patches on affine-adapted ellipses (features/affine_shape.h).
run $R/homography-geodesc-affine.json "$bin" eval homography --affine-shape "${model[@]}" --json $R/homography-geodesc-affine.json
# Descriptors pooled over window sizes (describe/domain_pooling.h; docs/results/pooling/CONCLUSION.md):
# 5 windows 2^0.25 apart (the option's default step; 5 chosen on held-out warps), and 3 windows
# 2^0.125 apart (as good on those warps, at 3/5 of the cost).
# (read, not `set --`: the script's own argument, the model, is needed after this loop.)
for p in "5 0.25 geodesc-pool5" "3 0.125 geodesc-pool3-step0.125"; do
  read -r windows step tag <<< "$p"
  run $R/homography-$tag.json "$bin" eval homography --domain-pooling $windows --pooling-step $step "${model[@]}" \
    --json $R/homography-$tag.json
  run $R/graf1-3-$tag.json "$bin" match "$graf/img1.png" "$graf/img3.png" --domain-pooling $windows --pooling-step $step \
    "${model[@]}" --geometry homography --gt-homography "$graf/H1to3p.xml" --json $R/graf1-3-$tag.json
  for scene in fountain-P11 herzjesu-P8; do
    out=$R/sfm-$scene-$tag.json
    [ -f "$out" ] || rm -rf "$work/sfm-$scene-$tag"
    run "$out" "$bin" eval sfm --images "$eval_data/strecha/$scene" --work "$work/sfm-$scene-$tag" \
      --domain-pooling $windows --pooling-step $step "${model[@]}" --json "$out"
  done
done
run $R/compactness-geodesc-uint8.json "$bin" eval compactness --quantize "${model[@]}" --json $R/compactness-geodesc-uint8.json
run $R/ratio-geodesc.json "$bin" eval ratio "${model[@]}" --json $R/ratio-geodesc.json --plot $R/ratio-geodesc.png
run $R/ratio-rootsift.json "$bin" eval ratio --descriptor rootsift --json $R/ratio-rootsift.json
run $R/ratio-dspsift.json "$bin" eval ratio --descriptor dspsift --json $R/ratio-dspsift.json
for d in "${tfeat[@]}"; do run $R/ratio-$d.json "$bin" eval ratio --descriptor $d --json $R/ratio-$d.json; done
run $R/ratio-geodesc-uint8.json "$bin" eval ratio --quantize "${model[@]}" --json $R/ratio-geodesc-uint8.json
[ -d "$work/hpatches-oxford" ] || "$bin" eval hpatches-make --sequences "$eval_data/oxford" --out "$work/hpatches-oxford"
for d in sift rootsift dspsift geodesc "${tfeat[@]}"; do
  m=(); [ $d = geodesc ] && m=("${model[@]}")
  run $R/hpatches-$d.json "$bin" eval hpatches --data "$work/hpatches-oxford" --descriptor $d "${m[@]}" \
    --no-input-blur --json $R/hpatches-$d.json --plots $R
done
run $R/hpatches-geodesc-u8.json "$bin" eval hpatches --data "$work/hpatches-oxford" --quantize "${model[@]}" \
  --no-input-blur --json $R/hpatches-geodesc-u8.json --plots $R
# The same patches blurred to the model's training blur (eval hpatches --input-blur), upright and oriented.
run $R/hpatches-geodesc-blurred.json "$bin" eval hpatches --data "$work/hpatches-oxford" --input-blur "${model[@]}" \
  --json $R/hpatches-geodesc-blurred.json --plots $R
# The same sequences cut in each region's dominant orientation, as the HPatches release is
# (hpatches-make --oriented); the report sets them beside the upright figures.
[ -d "$work/hpatches-oxford-oriented" ] || "$bin" eval hpatches-make --sequences "$eval_data/oxford" \
  --out "$work/hpatches-oxford-oriented" --oriented
for d in sift rootsift dspsift geodesc "${tfeat[@]}" config2; do
  m=(--descriptor $d); [ $d = geodesc ] && m+=("${model[@]}"); [ $d = config2 ] && m=(--model models/l2net-sfm-hardnet.gdm)
  run $R/hpatches-oriented-$d.json "$bin" eval hpatches --data "$work/hpatches-oxford-oriented" "${m[@]}" \
    --no-input-blur --json $R/hpatches-oriented-$d.json
done
run $R/hpatches-oriented-geodesc-blurred.json "$bin" eval hpatches --data "$work/hpatches-oxford-oriented" --input-blur \
  "${model[@]}" --json $R/hpatches-oriented-geodesc-blurred.json
# The control: the baselines' patches given the same blur (1.51 px, the shipped model's), and
# the config-2 HardNet model at its own training blur.
for d in sift rootsift "${tfeat[@]}"; do
  run $R/hpatches-$d-blur1.51.json "$bin" eval hpatches --data "$work/hpatches-oxford" --descriptor $d \
    --input-blur-px 1.5085 --json $R/hpatches-$d-blur1.51.json
done
run $R/hpatches-config2-blurred.json "$bin" eval hpatches --data "$work/hpatches-oxford" \
  --model models/l2net-sfm-hardnet.gdm --input-blur --json $R/hpatches-config2-blurred.json
for scene in fountain-P11 herzjesu-P8; do
  for m in colmap sift dspsift geodesc "${tfeat[@]}"; do
    out=$R/sfm-$scene-$m.json
    [ -f "$out" ] && continue
    rm -rf "$work/sfm-$scene-$m"
    if [ $m = colmap ]; then a=(--colmap-sift); else a=(--descriptor $m); [ $m = geodesc ] && a+=("${model[@]}"); fi
    run "$out" "$bin" eval sfm --images "$eval_data/strecha/$scene" --work "$work/sfm-$scene-$m" "${a[@]}" --json "$out"
  done
done
# uint8 descriptors through SfM (paper §5.3: quantisation costs nothing).
out=$R/sfm-herzjesu-P8-geodesc-uint8.json
[ -f "$out" ] || rm -rf "$work/sfm-herzjesu-P8-geodesc-uint8"
run "$out" "$bin" eval sfm --images "$eval_data/strecha/herzjesu-P8" --work "$work/sfm-herzjesu-P8-geodesc-uint8" \
  --quantize "${model[@]}" --json "$out" --plot $R/sfm-herzjesu-P8-geodesc-uint8.png
# Compact descriptors: the default model's PCA (models/geodesc.pca, geodesc train-pca on
# training scenes only) at 64 and 32 dimensions, float and uint8. Only for the shipped model: a
# --model given here has no PCA of its own unless its .pca side file exists.
pca=models/geodesc.pca; [ $# -ge 1 ] && pca=${1%.gdm}.pca
if [ -f "$pca" ]; then
  for k in 64 32; do
    run $R/hpatches-geodesc-d$k.json "$bin" eval hpatches --data "$work/hpatches-oxford" --dims $k "${model[@]}" \
      --no-input-blur --json $R/hpatches-geodesc-d$k.json
    run $R/hpatches-geodesc-d$k-u8.json "$bin" eval hpatches --data "$work/hpatches-oxford" --dims $k --quantize \
      "${model[@]}" --no-input-blur --json $R/hpatches-geodesc-d$k-u8.json
    run $R/homography-geodesc-d$k.json "$bin" eval homography --dims $k "${model[@]}" --json $R/homography-geodesc-d$k.json
    run $R/homography-geodesc-d$k-uint8.json "$bin" eval homography --dims $k --quantize "${model[@]}" \
      --json $R/homography-geodesc-d$k-uint8.json
    for q in "" -uint8; do
      out=$R/sfm-herzjesu-P8-geodesc-d$k$q.json
      [ -f "$out" ] || rm -rf "$work/sfm-herzjesu-P8-geodesc-d$k$q"
      quantize=(); [ -n "$q" ] && quantize=(--quantize)
      run "$out" "$bin" eval sfm --images "$eval_data/strecha/herzjesu-P8" --work "$work/sfm-herzjesu-P8-geodesc-d$k$q" \
        --dims $k "${quantize[@]}" "${model[@]}" --json "$out"
    done
  done
  # Whitening (L2-Net's "+"): its own PCA file from the same training images, HPatches-format only.
  white=$work/geodesc-whiten.pca
  [ -f "$white" ] || "$bin" train-pca --images "$here"/../shared/data/train/*/images --per-folder 2 --per-image 1000 \
    --whiten "${model[@]}" --out "$white" | grep "^PCA of model" > $R/beyond-the-paper/train-pca-whiten.log
  for k in 64 32; do
    run $R/beyond-the-paper/hpatches-geodesc-d$k-whiten.json "$bin" eval hpatches --data "$work/hpatches-oxford" --dims $k \
      --pca "$white" "${model[@]}" --no-input-blur --json $R/beyond-the-paper/hpatches-geodesc-d$k-whiten.json
  done
fi
# The shipped model's stored ratio against the paper's 0.89 (docs/BEYOND_THE_PAPER.md, part 3):
# graf 1 -> k through `geodesc match`, and Herzjesu SfM with a ratio test. Only for the shipped
# model: its files are "-geodesc" ones, renamed after its id when another ships.
if [ $# -eq 0 ]; then
  for k in 2 3 4 5 6; do
    for r in r089 rcal; do
      a=(); [ $r = r089 ] && a=(--ratio 0.89)
      run $R/beyond-the-paper/graf1-$k-geodesc-$r.json "$bin" match "$graf/img1.png" "$graf/img$k.png" "${a[@]}" \
        --geometry homography --gt-homography "$graf/H1to${k}p.xml" --json $R/beyond-the-paper/graf1-$k-geodesc-$r.json
    done
  done
  for r in r089 rcal; do
    a=(--default-ratio); [ $r = r089 ] && a=(--ratio 0.89)
    out=$R/beyond-the-paper/sfm-herzjesu-P8-geodesc-$r.json
    [ -f "$out" ] || rm -rf "$work/sfm-herzjesu-P8-geodesc-$r"
    run "$out" "$bin" eval sfm --images "$eval_data/strecha/herzjesu-P8" --work "$work/sfm-herzjesu-P8-geodesc-$r" \
      "${a[@]}" --json "$out"
  done
fi
# Held-out validation pairs of the training scenes (the model's own validation scenes, read from
# its card, so that a model trained on other scenes is never scored on its training data; never eval/).
val=()
for s in $("$bin" info ${1:+"$1"} --get /config/validation_scenes); do
  [ -f work/scenes/$s/dataset/index.bin ] && val+=(work/scenes/$s/dataset)
done
if [ ${#val[@]} -gt 0 ]; then
  # A held-out figure measured on other scenes (an earlier default's validation scenes) is not
  # comparable: it is measured again here, or left out where its model is gone.
  for f in $R/patches-*.json; do
    python3 -c 'import json,sys; sys.exit(json.load(open(sys.argv[1]))["scenes"] != sys.argv[2:])' "$f" \
      $("$bin" info ${1:+"$1"} --get /config/validation_scenes) || { echo "$f: other scenes, measured again"; rm -f "$f" "${f%.json}.png"; }
  done
  for d in sift rootsift geodesc "${tfeat[@]}"; do
    m=(); [ $d = geodesc ] && m=("${model[@]}")
    run $R/patches-$d.json "$bin" eval patches --data "${val[@]}" --match-sets 256 --descriptor $d "${m[@]}" \
      --json $R/patches-$d.json --plot $R/patches-$d.png
  done
  run $R/patches-geodesc-uint8.json "$bin" eval patches --data "${val[@]}" --match-sets 256 --quantize "${model[@]}" \
    --json $R/patches-geodesc-uint8.json
fi
# Ablation (paper Table 2): each run's last exported model, or the copy models/ keeps of it
# (config 5 is work/runs/geodesc, E2 summed; 5b: E2 averaged over the match set). The files
# of config 5 and 5b were the default model's "-geodesc" files while each was the default.
for n in 5b 5 4 3 2; do
  case $n in
    5b) gdm=models/l2net-geodesc-e2mean-1k.gdm ;;  # kept there by scripts/ship_model.sh
    5) gdm=models/l2net-geodesc-e2sum.gdm ;;
    2) gdm=models/l2net-sfm-hardnet.gdm ;;
    *) gdm=work/runs/ablation-config$n/last.gdm ;;
  esac
  [ -f "$gdm" ] || continue
  [ ${#val[@]} -gt 0 ] && run $R/patches-config$n.json "$bin" eval patches --data "${val[@]}" --match-sets 256 \
    --model "$gdm" --json $R/patches-config$n.json --plot $R/patches-config$n.png
  run $R/hpatches-config$n.json "$bin" eval hpatches --data "$work/hpatches-oxford" --model "$gdm" \
    --name geodesc-config$n --no-input-blur --json $R/hpatches-config$n.json
  run $R/homography-config$n.json "$bin" eval homography --model "$gdm" --json $R/homography-config$n.json \
    --plot $R/homography-config$n.png
  run $R/graf1-3-config$n.json "$bin" match "$graf/img1.png" "$graf/img3.png" --model "$gdm" --geometry homography \
    --gt-homography "$graf/H1to3p.xml" --json $R/graf1-3-config$n.json
  run $R/ratio-config$n.json "$bin" eval ratio --model "$gdm" --json $R/ratio-config$n.json --plot $R/ratio-config$n.png
  run $R/compactness-config$n.json "$bin" eval compactness --model "$gdm" --json $R/compactness-config$n.json \
    --plot $R/compactness-config$n.png
  for scene in herzjesu-P8 fountain-P11; do
    out=$R/sfm-$scene-config$n.json
    [ -f "$out" ] || rm -rf "$work/sfm-$scene-config$n"
    run "$out" "$bin" eval sfm --images "$eval_data/strecha/$scene" --work "$work/sfm-$scene-config$n" \
      --model "$gdm" --json "$out" --plot $R/sfm-$scene-config$n.png
  done
done
GEODESC_BIN=$bin bash scripts/results_report.sh
