#!/usr/bin/env bash
# View synthesis through one feature set per image: `extract --view-synthesis`
# then `match` of the feature files on Oxford graf and wall 1->5, 1->6, and
# `colmap-export --view-synthesis --reconstruct` on Herzjesu-P8 against the plain
# export. Oxford matches at ratio 0.89, as the `match --view-synthesis` figures
# beside them. Writes docs/results/beyond-the-paper/views.json (variants "files": plain
# feature files, "extract": with the views; scripts/slim_view_results.py),
# views-extract.json (keypoints and seconds per image, both ways, one run) and
# sfm-herzjesu-views.json. Resumable: each step whose output exists is skipped.
#   usage: scripts/view_synthesis_bench.sh   env: GEODESC_BIN (build/geodesc), WORK (work/views)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
bin=${GEODESC_BIN:-$here/build/geodesc}
work=${WORK:-$here/work/views}
eval_data=$here/../shared/data/eval
I=docs/results/beyond-the-paper
mkdir -p "$work"
times=$work/extract-times.txt  # image variant seconds keypoints
for seq in graf wall; do
  for k in 1 5 6; do
    for v in plain views; do
      out=$work/$v/$seq; f=$out/img$k.png.gdf
      [ -f "$f" ] && continue
      extra=(); [ $v = views ] && extra=(--view-synthesis)
      SECONDS=0
      line=$("$bin" extract "$eval_data/oxford/$seq/img$k.png" --out "$out" "${extra[@]}" | tail -1)
      echo "$seq-img$k $v $SECONDS $(sed -E 's/.*\(([0-9]+) keypoints\).*/\1/' <<<"$line")" >>"$times"
    done
  done
  for k in 5 6; do
    for v in plain views; do
      variant=files; [ $v = views ] && variant=extract
      j=$work/$seq-1-$k-$variant.json
      [ -f "$j" ] || "$bin" match "$work/$v/$seq/img1.png.gdf" "$work/$v/$seq/img$k.png.gdf" --geometry homography \
        --gt-homography "$eval_data/oxford/$seq/H1to${k}p.xml" --ratio 0.89 --json "$j" >/dev/null
      python3 scripts/slim_view_results.py "$j"
    done
  done
done
python3 - "$times" "$I/views-extract.json" <<'PY'
import json, os, sys
rows = {}
for line in open(sys.argv[1]):
    image, variant, seconds, keypoints = line.split()
    rows.setdefault(image, {})[variant] = {"seconds": int(seconds), "keypoints": int(keypoints)}
cpu = sorted({w for l in open("/proc/cpuinfo") if l.startswith("flags") for w in l.split() if w.startswith("avx")})
out = {"images": rows, "cpu": "AMD EPYC (2 cores; " + " ".join(cpu) + ")",
       "command": "geodesc extract IMAGE --out DIR [--view-synthesis]"}
tmp = sys.argv[2] + ".tmp"
json.dump(out, open(tmp, "w"), indent=1, sort_keys=True)
os.replace(tmp, sys.argv[2])
PY
# Herzjesu-P8: the same export (the model's ratio, exhaustive pairs) with and without the views.
sfm=$I/sfm-herzjesu-views.json
for v in plain views; do
  log=$work/sfm-$v.log
  [ -s "$log" ] && grep -q "^reconstruction " "$log" && continue
  rm -rf "$work/sfm-$v"; mkdir -p "$work/sfm-$v"
  extra=(); [ $v = views ] && extra=(--view-synthesis)
  SECONDS=0
  "$bin" colmap-export --images "$eval_data/strecha/herzjesu-P8/images" --database "$work/sfm-$v/db.db" \
    --reconstruct "$work/sfm-$v/sparse" "${extra[@]}" >"$log.tmp" 2>&1
  echo "seconds $SECONDS" >>"$log.tmp"
  mv "$log.tmp" "$log"
done
python3 - "$work" "$sfm" <<'PY'
import json, os, re, sys
out = {"command": "geodesc colmap-export --images herzjesu-P8 --database DB --reconstruct DIR [--view-synthesis]"}
for v in ("plain", "views"):
    text = open(os.path.join(sys.argv[1], f"sfm-{v}.log")).read()
    d = re.search(r": (\d+) images, (\d+) keypoints, (\d+)/(\d+) pairs .*?, (\d+) matches \(extraction ([\d.e+-]+) s, "
                  r"matching ([\d.e+-]+) s\)", text)
    r = re.search(r"reconstruction .*?: (\d+)/(\d+) images registered, (\d+) points, (\d+) observations, mean track "
                  r"length ([\d.]+), mean reprojection error ([\d.]+) px", text)
    ratio = re.search(r"ratio test (\S+)", text)
    out[v] = {"images": int(d[1]), "keypoints": int(d[2]), "pairs": int(d[3]), "matches": int(d[5]),
              "extract_seconds": float(d[6]), "match_seconds": float(d[7]), "ratio": ratio[1] if ratio else None,
              "registered": int(r[1]), "points": int(r[3]), "observations": int(r[4]),
              "track_length": float(r[5]), "reprojection_px": float(r[6]),
              "seconds": int(re.search(r"seconds (\d+)", text)[1])}
tmp = sys.argv[2] + ".tmp"
json.dump(out, open(tmp, "w"), indent=1, sort_keys=True)
os.replace(tmp, sys.argv[2])
PY
echo "wrote $I/views.json, $I/views-extract.json, $sfm"
