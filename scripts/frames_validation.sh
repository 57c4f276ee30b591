#!/usr/bin/env bash
# Chooses the default keypoint frames (`--frames`) as scripts/ship_model.sh
# chooses models: on the real image pairs of the shipped model's held-out
# validation scenes (prepared by `geodesc prepare`, judged by their SfM
# cameras), each option's correct matches at SIFT's precision (SIFT at ratio 0.8
# with its own frames; `geodesc eval ratio --sfm`). The evaluation sets choose
# nothing. Writes docs/results/frames/validation/ratio-F.json per option and
# CHOICE.md (the table and the winner among the options that estimate orientation: upright
# frames are reported but not eligible, as upright validation photos cannot show what they cost
# on a turned camera).
#   usage: scripts/frames_validation.sh [FRAMES...]   (default: every option)
#   env:   GEODESC_BIN (default build/geodesc), WORK (prepared scenes in WORK/scenes; default work)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
bin=${GEODESC_BIN:-$here/build/geodesc}
work=${WORK:-$here/work}
out=docs/results/frames/validation
mkdir -p "$out"
frames=("$@")
[ ${#frames[@]} -gt 0 ] || frames=(sift upright baumberg orinet affnet affnet+orinet ours-orinet ours-affnet ours)
scenes=$("$bin" info models/geodesc.gdm --get /config/validation_scenes)
sfm=()
for s in $scenes; do
  [ -f "$work/scenes/$s/dataset/summary.json" ] || {
    echo "frames_validation: validation scene $s is not prepared in $work/scenes (ONLY=\"$scenes\" scripts/prepare_training_data.sh)" >&2
    exit 1
  }
  sfm+=("$work/scenes/$s")
done
for f in "${frames[@]}"; do
  json=$out/ratio-${f//+/-}.json
  [ -f "$json" ] && { echo "have $json"; continue; }
  "$bin" eval ratio --frames "$f" --data '' --sfm "${sfm[@]}" --json "$json.tmp"
  mv "$json.tmp" "$json"
done
python3 - "$out" $scenes <<'PY'
import glob, json, os, sys
out, scenes = sys.argv[1], sys.argv[2:]
rows = []
for path in sorted(glob.glob(os.path.join(out, "ratio-*.json"))):
    j = json.load(open(path))
    c = j["correct_at_baseline_precision"]
    rows.append((j.get("frames", "sift"), c["geodesc"], c["sift"], j.get("chosen_ratio", j.get("ratio"))))
rows.sort(key=lambda r: -r[1])
lines = [f"Correct matches at SIFT's precision (SIFT: ratio 0.8, its own frames) over the real image pairs of the "
         f"validation scenes {', '.join(scenes)} (`scripts/frames_validation.sh`, `geodesc eval ratio --sfm`):", "",
         "| frames | correct at SIFT's precision | x SIFT |", "| --- | ---: | ---: |"]
for f, ours, sift, _ in rows:
    lines.append(f"| {f} | {ours} | {ours / max(1, sift):.2f} |")
# upright is not an estimate but the assumption that no photo is turned, which upright validation
# scenes cannot test: it is reported, and the default is the best of the estimating options.
eligible = [r for r in rows if r[0] != "upright"]
lines += ["", f"Chosen (among the options that estimate orientation; `upright` assumes no photo is turned, which "
          f"upright validation photos cannot test): **{eligible[0][0]}**."]
open(os.path.join(out, "CHOICE.md"), "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
PY
