#!/usr/bin/env python3
"""How far two preparations of the same training scenes differ (COLMAP's mapper
is not deterministic, so a new machine's `scripts/prepare_training_data.sh`
does not give the scenes it gave before). Compares two folders of the
summaries that preparation leaves (<scene>.json, as in docs/results/training-data/)
over the accepted scenes of configs/training_scenes.txt, and prints a Markdown
table of the changes to stdout.
  usage: scripts/preparation_spread.py FIRST_DIR SECOND_DIR
"""
import json
import pathlib
import sys

root = pathlib.Path(__file__).resolve().parent.parent
if len(sys.argv) != 3:
    sys.exit("usage: scripts/preparation_spread.py FIRST_DIR SECOND_DIR")
first, second = (pathlib.Path(a) for a in sys.argv[1:])
for d in (first, second):
    if not d.is_dir():
        sys.exit(f"preparation_spread: {d}: no such folder")
scenes = [l.split()[0] for l in (root / "configs" / "training_scenes.txt").read_text().splitlines()
          if l.strip() and not l.startswith("#")]


def usable(s):  # image pairs the trainer draws from (S_image <= 0.85)
    return s["pairs"] - s["pairs_above_similarity"]


keys = [("registered", lambda s: s["registered_images"]), ("kept points", lambda s: s["points_after_filter"]),
        ("patches", lambda s: s["patches"]), ("usable pairs", usable)]
print("| scene | " + " | ".join(k for k, _ in keys) + " |")
print("|---|" + "---|" * len(keys))
totals = [[0, 0] for _ in keys]
changed = []
for scene in scenes:
    a_file, b_file = first / f"{scene}.json", second / f"{scene}.json"
    if not (a_file.is_file() and b_file.is_file()):
        sys.exit(f"preparation_spread: {scene}: a summary is missing ({a_file} or {b_file})")
    a, b = json.loads(a_file.read_text()), json.loads(b_file.read_text())
    cells = []
    for i, (_, get) in enumerate(keys):
        x, y = get(a), get(b)
        totals[i][0] += x
        totals[i][1] += y
        cells.append(f"{x:,} -> **{y:,}**" if abs(y - x) > 0.1 * max(x, 1) else f"{x:,} -> {y:,}")
    if any("**" in c for c in cells):
        changed.append(scene)
    print(f"| {scene} | " + " | ".join(cells) + " |")
print("| **all** | " + " | ".join(f"{x:,} -> {y:,} ({100.0 * (y - x) / max(x, 1):+.1f} %)" for x, y in totals) + " |")
print()
print(f"Bold: a change of more than 10 %. Scenes with one: {len(changed)} of {len(scenes)} ({', '.join(changed)}).")
