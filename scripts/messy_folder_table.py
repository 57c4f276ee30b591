#!/usr/bin/env python3
"""The messy-folder benchmark's records and table (scripts/messy_folder_benchmark.sh).

Photo names are SCENE--FILE; a verified pair of two scenes is a wrong one, and a
model holding photos of two scenes joins what nothing joins.

    messy_folder_table.py record RUN_DIR SECONDS OUT.json   RUN_DIR: database.db and sparse/N
    messy_folder_table.py table RECORD.json...               markdown on stdout
"""
import glob
import json
import os
import sqlite3
import struct
import sys

PAIR_ID_BASE = 2147483647
MAIN_SCENES = ("bundler_kermit", "sceaux_castle")


def scene_of(name):
    return name.split("--", 1)[0]


def registered_names(model_dir):
    """Image names of a COLMAP binary model (images.bin), and its number of 3D points."""
    names = []
    with open(os.path.join(model_dir, "images.bin"), "rb") as f:
        (count,) = struct.unpack("<Q", f.read(8))
        for _ in range(count):
            f.read(4 + 8 * 7 + 4)  # id, qvec, tvec, camera id
            name = b""
            while (c := f.read(1)) != b"\0":
                name += c
            (points2d,) = struct.unpack("<Q", f.read(8))
            f.read(points2d * 24)
            names.append(name.decode())
    with open(os.path.join(model_dir, "points3D.bin"), "rb") as f:
        (points,) = struct.unpack("<Q", f.read(8))
    return sorted(names), points


def record(run_dir, seconds, out_path):
    db = sqlite3.connect(os.path.join(run_dir, "database.db"))
    names = dict(db.execute("SELECT image_id, name FROM images"))
    cross, within = [], 0
    for pair_id, rows in db.execute("SELECT pair_id, rows FROM two_view_geometries WHERE rows > 0"):
        a, b = names[pair_id // PAIR_ID_BASE], names[pair_id % PAIR_ID_BASE]
        if scene_of(a) == scene_of(b):
            within += 1
        else:
            cross.append({"images": [a, b], "verified_matches": rows})
    models = []
    for d in sorted(glob.glob(os.path.join(run_dir, "sparse", "[0-9]*"))):
        if os.path.exists(os.path.join(d, "images.bin")):
            images, points = registered_names(d)
            models.append({"dir": d, "images": images, "points": points,
                           "scenes": sorted({scene_of(n) for n in images})})
    models.sort(key=lambda m: -len(m["images"]))
    registered = {n for m in models for n in m["images"]}
    result = {
        "images": len(names),
        "image_names": sorted(names.values()),
        "verified_pairs_within_scenes": within,
        "verified_pairs_across_scenes": len(cross),
        "cross_pairs": cross,
        "models": models,
        "distractors_registered": sorted(n for n in registered if scene_of(n) not in MAIN_SCENES),
        "unregistered": sorted(n for n in names.values() if n not in registered),
        "seconds": float(seconds),
    }
    tmp = out_path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(result, f, indent=1)
    os.replace(tmp, out_path)


def table(paths):
    lines = ["| pipeline | verified pairs across scenes | models (images: scenes, points) | complete scenes | "
             "distractors registered | wall s |", "| --- | --- | --- | --- | --- | --- |"]
    for path in paths:
        with open(path) as f:
            r = json.load(f)
        per_scene = {s: sum(1 for n in r["image_names"] if scene_of(n) == s) for s in MAIN_SCENES}
        complete = [scene for scene in MAIN_SCENES
                    if any(m["scenes"] == [scene] and len(m["images"]) == per_scene[scene] for m in r["models"])]
        models = "; ".join(f"{len(m['images'])}: {'+'.join(m['scenes'])} ({m['points']:,} points)"
                           for m in r["models"]) or "none"
        name = os.path.basename(path)[:-len(".json")]  # FOLDER-PIPELINE
        lines.append(f"| {name} | {r['verified_pairs_across_scenes']} | {models} | "
                     f"{', '.join(complete) or 'none'} | {len(r['distractors_registered'])} | {r['seconds']:.0f} |")
    lines.append("")
    lines.append(f"messy: the {len(MAIN_SCENES)} scenes' 11 photos each ({', '.join(MAIN_SCENES)}) and 5 "
                 "distractors, one photo each of bundler_et, sacre_coeur, fox, lund, monstree; three-each: the "
                 "first 3 photos of each scene. A complete scene is one model of all its photos and nothing else. "
                 "Wall time: one run of each, on a machine that may be running other jobs.")
    return "\n".join(lines) + "\n"


def main(argv):
    if len(argv) == 4 and argv[0] == "record":
        record(argv[1], argv[2], argv[3])
    elif len(argv) >= 2 and argv[0] == "table":
        sys.stdout.write(table(argv[1:]))
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main(sys.argv[1:])
