#!/usr/bin/env python3
"""Which preparation of the scenes a training-study row trained on: for each
scene of the row's data.txt, the registered images, SfM points and patches of
its preparation summary (<scene>.summary.json under work/scenes, or
<scene>.json as in docs/results/training-data/). COLMAP's mapper is not
deterministic, so these counts tell preparations apart; `geodesc eval report
--study` groups rows by them. Prints the JSON to stdout.
  usage: scripts/study_scenes_record.py SUMMARY_DIR DATA_TXT
"""
import json
import pathlib
import sys

if len(sys.argv) != 3:
    sys.exit("usage: scripts/study_scenes_record.py SUMMARY_DIR DATA_TXT")
summaries, data_txt = (pathlib.Path(a) for a in sys.argv[1:])
record = {}
for line in data_txt.read_text().split():
    if "/warps/" in line:  # warp match sets: no SfM, the same for the same photos and seed
        continue
    scene = pathlib.Path(line).parent.name  # <root>/<scene>/dataset
    for name in (f"{scene}.summary.json", f"{scene}.json"):
        if (summaries / name).is_file():
            s = json.loads((summaries / name).read_text())
            record[scene] = {k: s[k] for k in ("registered_images", "sfm_points", "patches")}
            break
    else:
        sys.exit(f"study_scenes_record: no summary of {scene} in {summaries}")
print(json.dumps(record, indent=1, sort_keys=True))
