#!/usr/bin/env python3
"""A Markdown table of a training run's checkpoints, one row per step, from the
JSON files that scripts/eval_checkpoint.sh leaves in a folder
(<benchmark>-step<N>.json): held-out top-1, matching on warps of the held-out
scenes' photos (our AP and nearest-neighbour accuracy, SIFT's AP on the same
warps), HPatches-format V / M / R (as cut, and blurred to the model's training
blur: eval hpatches --input-blur), Oxford
matching score / recall, graf 1-3 correct matches, and the two Strecha SfM
scenes (registered / images, points). A benchmark not run at a step shows "-".
Prints to stdout.
  usage: scripts/checkpoint_table.py RESULTS_DIR
"""
import json
import pathlib
import re
import sys

if len(sys.argv) != 2:
    sys.exit("usage: scripts/checkpoint_table.py RESULTS_DIR")
root = pathlib.Path(sys.argv[1])
if not root.is_dir():
    sys.exit(f"checkpoint_table: {root}: no such folder")

results = {}  # step -> benchmark -> JSON
for f in root.glob("*-step*.json"):
    m = re.fullmatch(r"(.+)-step(\d+)\.json", f.name)
    if m:
        try:
            results.setdefault(int(m.group(2)), {})[m.group(1)] = json.loads(f.read_text())
        except json.JSONDecodeError as e:
            sys.exit(f"checkpoint_table: {f}: not JSON ({e})")
if not results:
    sys.exit(f"checkpoint_table: {root}: no <benchmark>-step<N>.json files")


def cell(r, name, fmt):
    return fmt(r[name]) if name in r else "-"


def warps_ap(curve, samples):
    """Matching AP of the keypoints' nearest neighbours ranked by their ratio, as
    HPatches' matching task ranks them: precision at each correct match over
    all judged keypoints (a keypoint has one true match), on the ratio grid of
    `eval ratio` (0.50 ... 1.00; what lies below 0.50 counts at 0.50's precision)."""
    ap, before = 0.0, 0
    for p in curve:
        ap += p["precision"] * (p["correct"] - before)
        before = p["correct"]
    return ap / samples


def warps(d):
    """Our AP / nearest-neighbour accuracy (the curve's end, ratio 1.00), and SIFT's AP."""
    ours, sift = d["descriptors"]["geodesc"], d["descriptors"]["sift"]
    return "{:.1f} / {:.1f} ({:.1f})".format(100 * warps_ap(ours["curve"], ours["samples"]),
                                             100 * ours["curve"][-1]["precision"],
                                             100 * warps_ap(sift["curve"], sift["samples"]))


def sfm(d):
    return f"{d['registered_images']}/{d['images']}, {d['sparse_points']:,}"


columns = [
    ("held-out top-1 %", lambda r: cell(r, "patches", lambda d: f"{100 * d['metrics']['matchset_accuracy']:.2f}")),
    ("held-out warps AP / NN % (SIFT AP)", lambda r: cell(r, "warps", warps)),
    ("HPatches-format V / M / R", lambda r: cell(r, "hpatches", lambda d: " / ".join(
        f"{100 * d['mean'][k]:.1f}" for k in ("verification", "matching", "retrieval")))),
    ("HPatches-format, input blurred", lambda r: cell(r, "hpatches-blurred", lambda d: " / ".join(
        f"{100 * d['mean'][k]:.1f}" for k in ("verification", "matching", "retrieval")))),
    ("Oxford MS / recall %", lambda r: cell(r, "homography", lambda d: " / ".join(
        f"{100 * d['overall'][k]:.1f}" for k in ("matching_score", "recall")))),
    ("graf 1-3 correct", lambda r: cell(r, "graf1-3", lambda d: f"{d['correct']:,}")),
    ("Herzjesu-P8 SfM", lambda r: cell(r, "sfm-herzjesu-P8", sfm)),
    ("Fountain-P11 SfM", lambda r: cell(r, "sfm-fountain-P11", sfm)),
]
print("| step | " + " | ".join(c[0] for c in columns) + " |")
print("|---" * (len(columns) + 1) + "|")
for step in sorted(results):
    print(f"| {step:,} | " + " | ".join(c[1](results[step]) for c in columns) + " |")
