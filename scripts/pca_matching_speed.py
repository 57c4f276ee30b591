#!/usr/bin/env python3
"""Matching time of GeoDesc descriptors at 128, 64 and 32 dimensions (compact descriptors): graf1
against graf3 (Debian's opencv-doc copies), geodesc.match on the CPU, each dimension's median over
interleaved repeats in one run; writes docs/results/beyond-the-paper/pca-matching-speed.json.
usage: python3 scripts/pca_matching_speed.py [--repeats N]   (needs models/geodesc.pca: geodesc train-pca)"""
import argparse
import json
import os
import re
import statistics
import time

import cv2

import geodesc

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = "/usr/share/doc/opencv-doc/examples/data"


def cpu_name():
    with open("/proc/cpuinfo") as f:
        text = f.read()
    name = re.search(r"model name\s*:\s*(.*)", text)
    flags = sorted(set(re.findall(r"\b(avx512\w*|avx2)\b", text)))
    return f"{name.group(1).strip() if name else 'unknown CPU'} ({os.cpu_count()} cores; {' '.join(flags)})"


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=15)
    args = p.parse_args()
    images = [cv2.imread(os.path.join(DATA, n)) for n in ("graf1.png", "graf3.png")]
    features = {}
    for dims in (128, 64, 32):
        e = geodesc.Extractor(dims=0 if dims == 128 else dims)
        features[dims] = [e.extract(im) for im in images]
    seconds = {d: [] for d in features}
    for _ in range(args.repeats):
        for d, (fa, fb) in features.items():
            t = time.perf_counter()
            geodesc.match(fa, fb, device="cpu")
            seconds[d].append(time.perf_counter() - t)
    fa, fb = features[128]
    out = {"benchmark": "pca-matching-speed", "cpu": cpu_name(), "repeats": args.repeats,
           "keypoints_a": len(fa.keypoints), "keypoints_b": len(fb.keypoints),
           "seconds": {str(d): statistics.median(s) for d, s in seconds.items()}}
    path = os.path.join(HERE, "..", "docs", "results", "beyond-the-paper", "pca-matching-speed.json")
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(out, f, indent=1)
    os.replace(tmp, path)
    print(json.dumps(out["seconds"]))


if __name__ == "__main__":
    main()
