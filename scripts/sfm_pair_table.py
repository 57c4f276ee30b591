#!/usr/bin/env python3
"""Where along the baseline one descriptor's SfM matches beat another's.

Reads the COLMAP databases of `geodesc eval sfm` runs (their --work folders) on
one Strecha scene, whose images are numbered along the camera path, and tables
per image gap |i - j| the mean mutual-NN matches and the geometrically verified
ones (two_view_geometries) of each run, with each run's verified matches as a
ratio to the first run's; then each run's verified matches in all and the
keypoints that have at least one (a keypoint joins at most one 3D point, so
these bound the reconstruction's observations). Where all runs share their
keypoints (the same detections, e.g. SIFT and GeoDesc through our path), also the
keypoints that any run matched: a floor under the keypoints that have a true
partner, and a ceiling on what choosing between these descriptors could give.
  usage: scripts/sfm_pair_table.py [--json out.json] NAME=WORK ...
"""
import argparse
import hashlib
import json
import sqlite3
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np


def keypoint_coverage(database):
    """(keypoints, {image name: (hash of its keypoints, indices with at least one verified match)})."""
    con = sqlite3.connect(f"file:{database}?mode=ro", uri=True)
    names = dict(con.execute("SELECT image_id, name FROM images"))
    keypoints, digest = {}, {}
    for image_id, rows, data in con.execute("SELECT image_id, rows, data FROM keypoints"):
        keypoints[image_id] = rows
        digest[image_id] = hashlib.sha1(data or b"").hexdigest()
    matched = {i: set() for i in keypoints}
    for pair_id, rows, data in con.execute("SELECT pair_id, rows, data FROM two_view_geometries"):
        if not rows:
            continue
        a, b = divmod(pair_id, 2147483647)
        m = np.frombuffer(data, np.uint32).reshape(-1, 2)
        matched[a].update(m[:, 0].tolist())
        matched[b].update(m[:, 1].tolist())
    con.close()
    return sum(keypoints.values()), {names[i]: (digest[i], matched[i]) for i in keypoints}


def pair_counts(database):
    """{(i, j): (matches, verified)} for image indices i < j in name order."""
    con = sqlite3.connect(f"file:{database}?mode=ro", uri=True)
    names = dict(con.execute("SELECT image_id, name FROM images"))
    order = {image_id: k for k, image_id in enumerate(sorted(names, key=lambda i: names[i]))}
    counts = {}
    for table, slot in (("matches", 0), ("two_view_geometries", 1)):
        for pair_id, rows in con.execute(f"SELECT pair_id, rows FROM {table}"):
            a, b = divmod(pair_id, 2147483647)
            key = tuple(sorted((order[a], order[b])))
            counts.setdefault(key, [0, 0])[slot] = rows or 0
    con.close()
    return {k: tuple(v) for k, v in counts.items()}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("runs", nargs="+", metavar="NAME=WORK")
    parser.add_argument("--json")
    args = parser.parse_args()
    runs = []
    for spec in args.runs:
        name, _, work = spec.partition("=")
        database = Path(work) / "database.db"
        if not work or not database.is_file():
            sys.exit(f"sfm_pair_table: {spec}: expected NAME=WORK with WORK/database.db")
        runs.append((name, pair_counts(database), keypoint_coverage(database)))
    gaps = sorted({j - i for _, c, _ in runs for i, j in c})
    table = {"gaps": gaps, "runs": {}}
    for name, counts, (keypoints, per_image) in runs:
        covered = sum(len(m) for _, m in per_image.values())
        by_gap = defaultdict(list)
        for (i, j), v in counts.items():
            by_gap[j - i].append(v)
        table["runs"][name] = {
            "matches": [float(np.mean([m for m, _ in by_gap[g]])) if by_gap[g] else 0.0 for g in gaps],
            "verified": [float(np.mean([v for _, v in by_gap[g]])) if by_gap[g] else 0.0 for g in gaps],
            "pairs": [len(by_gap[g]) for g in gaps],
            "verified_total": int(sum(v for _, v in counts.values())),
            "keypoints": keypoints, "keypoints_verified": covered}
    base_name = runs[0][0]
    base = table["runs"][base_name]["verified"]
    header = f"{'gap':>4} {'pairs':>5} " + " ".join(f"{n + ' mutual':>16} {n + ' verified':>16}" for n, _, _ in runs)
    header += " " + " ".join(f"{n + '/' + base_name:>14}" for n, _, _ in runs[1:])
    print(header)
    for k, g in enumerate(gaps):
        row = f"{g:>4} {table['runs'][base_name]['pairs'][k]:>5} "
        row += " ".join(f"{table['runs'][n]['matches'][k]:>16.0f} {table['runs'][n]['verified'][k]:>16.0f}"
                        for n, _, _ in runs)
        row += " " + " ".join(
            f"{table['runs'][n]['verified'][k] / base[k]:>14.2f}" if base[k] else f"{'-':>14}" for n, _, _ in runs[1:])
        print(row)
    print()
    print(f"{'run':>10} {'verified':>9} {'ratio':>6} {'keypoints with a verified match':>32} {'ratio':>6}")
    first = table["runs"][base_name]
    for name, _, _ in runs:
        r = table["runs"][name]
        print(f"{name:>10} {r['verified_total']:>9} {r['verified_total'] / first['verified_total']:>6.2f} "
              f"{r['keypoints_verified']:>12} of {r['keypoints']:>6} ({100 * r['keypoints_verified'] / r['keypoints']:4.1f} %)"
              f" {r['keypoints_verified'] / first['keypoints_verified']:>6.2f}")
    # Runs on the same detections: the keypoints any of them matched, and those all of them did.
    images = [r[2][1] for r in runs]
    if len(runs) > 1 and all(im.keys() == images[0].keys() and
                             all(im[n][0] == images[0][n][0] for n in im) for im in images[1:]):
        any_run = sum(len(set().union(*(im[n][1] for im in images))) for n in images[0])
        every_run = sum(len(set.intersection(*(im[n][1] for im in images))) for n in images[0])
        keypoints = runs[0][2][0]
        table["same_keypoints"] = {"keypoints": keypoints, "any_run": any_run, "every_run": every_run}
        print(f"same keypoints in every run: matched by any run {any_run} ({100 * any_run / keypoints:4.1f} %), "
              f"by every run {every_run} ({100 * every_run / keypoints:4.1f} %)")
    else:
        print("the runs' keypoints differ: no union")
    if args.json:
        Path(args.json).write_text(json.dumps(table, indent=1) + "\n")


if __name__ == "__main__":
    main()
