#!/usr/bin/env python3
"""The per-scene table of docs/TRAINING_DATA.md, from the summaries that
scripts/prepare_training_data.sh leaves (work/scenes/<scene>.summary.json,
copied to docs/results/training-data/ so that the table can be made again
without work/). Applies the acceptance rule in the open: a scene that failed,
registers fewer than half its images, or has no image pair below S_image
0.85 (the trainer skips the others, so it would add nothing) is left out, with
its cause; a scene not prepared yet is listed as pending. Writes configs/training_scenes.txt
(the accepted scenes) and replaces the table between the markers of
docs/TRAINING_DATA.md.
  usage: scripts/training_data_table.py [WORK_SCENES]   (default work/scenes)
"""
import json
import pathlib
import shutil
import sys

root = pathlib.Path(__file__).resolve().parent.parent
work = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else root / "work" / "scenes"
data = root.parent / "shared" / "data" / "train"
record = root / "docs" / "results" / "training-data"
record.mkdir(parents=True, exist_ok=True)
validation = json.loads((root / "configs" / "study" / "reference.json").read_text())["validation_scenes"]

rows, accepted, left_out, pending = [], [], [], []
totals = dict(images=0, registered=0, sfm=0, before=0, after=0, patches=0, pairs=0, usable=0)
for scene_dir in sorted(p for p in data.iterdir() if (p / "images").is_dir()):
    scene = scene_dir.name
    images = sum(1 for _ in (scene_dir / "images").iterdir())
    summary = work / f"{scene}.summary.json"
    if summary.is_file() and summary.stat().st_size > 0:
        shutil.copyfile(summary, record / f"{scene}.json")
    kept = record / f"{scene}.json"
    if not kept.is_file() and not (work / f"{scene}.log").is_file():
        pending.append(scene)
        rows.append(f"| {scene} | {images} | - | - | - | - | - | - | - | - | - | not prepared yet |")
        continue
    if not kept.is_file():
        # The CLI's one-line error ("geodesc: ...") ends the log of a failed scene;
        # any other last line is a preparation still running or interrupted.
        lines = [l for l in (work / f"{scene}.log").read_text(errors="replace").splitlines() if l.strip()]
        if not lines or not lines[-1].startswith("geodesc: "):
            pending.append(scene)
            rows.append(f"| {scene} | {images} | - | - | - | - | - | - | - | - | - | not finished |")
            continue
        cause = lines[-1][len("geodesc: "):].strip()
        mapper_log = work / scene / "logs" / "mapper.log"
        if "colmap mapper failed" in cause and mapper_log.is_file() and \
                "No good initial image pair found" in mapper_log.read_text(errors="replace"):
            cause = "COLMAP's mapper found no initial image pair, also with the relaxed initialisation"
        left_out.append((scene, f"prepare failed: {cause}"))
        rows.append(f"| {scene} | {images} | - | - | - | - | - | - | - | - | - | left out: {cause} |")
        continue
    s = json.loads(kept.read_text())
    usable = s["pairs"] - s["pairs_above_similarity"]
    cause = None
    if s["registered_images"] < images / 2:
        cause = f"registers only {s['registered_images']} of {images} images"
    elif usable < 1:
        cause = f"none of its {s['pairs']} image pairs is below S_image 0.85 (nearly identical views)"
    status = "validation" if scene in validation else ("training" if cause is None else "left out: " + cause)
    if cause is None:
        accepted.append(scene)
    else:
        left_out.append((scene, cause))
    rows.append(
        f"| {scene} | {images} | {s['registered_images']} | {s['sfm_points']:,} | {s['points_before_filter']:,} | "
        f"{s['points_after_filter']:,} | {100 * s['fraction_discarded']:.1f}% | {s['patches']:,} | {s['pairs']} | "
        f"{s['pairs_above_similarity']} | {s['mean_s_image']:.2f} | {status} |")
    if cause is None:
        for k, v in dict(images=images, registered=s["registered_images"], sfm=s["sfm_points"],
                         before=s["points_before_filter"], after=s["points_after_filter"], patches=s["patches"],
                         pairs=s["pairs"], usable=usable).items():
            totals[k] += v

table = [
    "| scene | images | registered | SfM points | points before filter | kept after filter | discarded | patches "
    "| image pairs | pairs S_image > 0.85 | mean S_image | use |",
    "|---|---|---|---|---|---|---|---|---|---|---|---|",
    *rows,
    f"| **accepted ({len(accepted)})** | {totals['images']} | {totals['registered']} | {totals['sfm']:,} | "
    f"{totals['before']:,} | {totals['after']:,} | | {totals['patches']:,} | {totals['pairs']} | "
    f"{totals['pairs'] - totals['usable']} | | |",
]
missing = [v for v in validation if v not in accepted and v not in pending]
if missing:
    sys.exit(f"validation scenes not accepted: {', '.join(missing)}")
(root / "configs" / "training_scenes.txt").write_text(
    "# The accepted training scenes (scripts/training_data_table.py: half their images registered or\n"
    "# more, a pair below S_image 0.85); the validation scenes of configs/study/reference.json are among\n"
    "# them and are held out by the trainer. Left out:\n"
    + "".join(f"#   {s}: {c}\n" for s, c in left_out)
    + (f"# Not prepared yet: {' '.join(pending)}\n" if pending else "") + "".join(f"{s}\n" for s in accepted))
doc = root / "docs" / "TRAINING_DATA.md"
text = doc.read_text()
begin, end = "<!-- scene table: scripts/training_data_table.py -->", "<!-- end of scene table -->"
if begin not in text:
    sys.exit(f"{doc}: no '{begin}' marker")
head, rest = text.split(begin, 1)
_, tail = rest.split(end, 1)
doc.write_text(head + begin + "\n" + "\n".join(table) + "\n" + end + tail)
print(f"{len(accepted)} accepted, {len(left_out)} left out: {', '.join(s for s, _ in left_out) or 'none'}; "
      f"{len(pending)} not prepared yet")
