#!/usr/bin/env python3
"""How much a frame option changes what the descriptor sees, on the same keypoints:
each keypoint's affine shape (the ratio of its ellipse's axes; 1 for SIFT's circles)
and the cosine between its descriptors with SIFT's frames and with the option's
(the shipped model). Run on the validation scenes' photos: it says whether the
descriptor, trained on SIFT's frames, is fed something else enough to want
retraining on the new frames.

    usage: frames_input_change.py [--frames ours-affnet] [--images N] [--json OUT] SCENE_IMAGES...
"""
import argparse
import glob
import json
import os
import sys

import cv2
import numpy as np

import geodesc


def axis_ratio(affine):
    """Per keypoint: the ratio of the frame's singular values (>= 1)."""
    s = np.linalg.svd(affine.astype(np.float64), compute_uv=False)
    return s[:, 0] / s[:, 1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("folders", nargs="+")
    ap.add_argument("--frames", default="ours-affnet")
    ap.add_argument("--images", type=int, default=5, help="photos per folder (sorted, evenly spaced)")
    ap.add_argument("--max-keypoints", type=int, default=8192)
    ap.add_argument("--json")
    a = ap.parse_args()
    circle = geodesc.Extractor(max_keypoints=a.max_keypoints, frames="sift", precision="fp32")
    other = geodesc.Extractor(max_keypoints=a.max_keypoints, frames=a.frames, precision="fp32")
    ratios, cosines = [], []
    used = []
    for folder in a.folders:
        paths = sorted(p for p in glob.glob(os.path.join(folder, "*")) if p.lower().endswith((".jpg", ".jpeg", ".png")))
        if not paths:
            sys.exit(f"frames_input_change: no photos in {folder}")
        for p in [paths[i] for i in np.linspace(0, len(paths) - 1, min(a.images, len(paths))).astype(int)]:
            image = cv2.imread(p, cv2.IMREAD_GRAYSCALE)
            f0, f1 = circle.extract(image), other.extract(image)
            if len(f0) != len(f1) or not np.array_equal(f0.keypoints[:, :2], f1.keypoints[:, :2]):
                sys.exit(f"frames_input_change: {p}: the two options' keypoints differ (an upright option?)")
            ratios.append(axis_ratio(f1.affine))
            cosines.append(np.sum(f0.descriptors * f1.descriptors, axis=1))
            used.append(os.path.relpath(p, os.path.dirname(os.path.dirname(folder.rstrip("/")))))
    r, c = np.concatenate(ratios), np.concatenate(cosines)
    q = lambda x: {k: float(np.percentile(x, v)) for k, v in (("p10", 10), ("median", 50), ("p90", 90))}
    result = {"frames": a.frames, "images": used, "keypoints": int(len(r)),
              "axis_ratio": {**q(r), "above_1.25": float(np.mean(r > 1.25)), "above_1.5": float(np.mean(r > 1.5))},
              "descriptor_cosine": {**q(c), "below_0.9": float(np.mean(c < 0.9)), "below_0.7": float(np.mean(c < 0.7))}}
    print(f"{a.frames} against sift on {len(used)} photos, {len(r)} keypoints:")
    print(f"  axis ratio     median {result['axis_ratio']['median']:.3f}, p90 {result['axis_ratio']['p90']:.3f}; "
          f"{100 * result['axis_ratio']['above_1.25']:.1f} % above 1.25, {100 * result['axis_ratio']['above_1.5']:.1f} % above 1.5")
    print(f"  descriptor cos median {result['descriptor_cosine']['median']:.3f}, p10 {result['descriptor_cosine']['p10']:.3f}; "
          f"{100 * result['descriptor_cosine']['below_0.9']:.1f} % below 0.9, {100 * result['descriptor_cosine']['below_0.7']:.1f} % below 0.7")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(result, f, indent=1)


if __name__ == "__main__":
    main()
