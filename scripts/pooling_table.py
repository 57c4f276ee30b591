#!/usr/bin/env python3
"""The domain-pooling selection table (docs/results/pooling/CONCLUSION.md):
for each `eval ratio --synthetic` result of the held-out scenes' warps
(warps-ratio-poolN.json), the ratio at which the pooled GeoDesc descriptors
reach SIFT's precision at 0.8, and how many correct matches they give there
(linear between the curve's grid points). More correct matches at the same
precision is the better descriptor; no eval/ data is read.

  usage: scripts/pooling_table.py [DIR]   (default docs/results/pooling)
"""
import json
import pathlib
import re
import sys


def at_precision(curve, target):
    """(ratio, correct) where the curve's precision falls to `target`."""
    for lo, hi in zip(curve, curve[1:]):
        if lo["precision"] >= target >= hi["precision"]:
            t = (lo["precision"] - target) / max(1e-12, lo["precision"] - hi["precision"])
            return lo["ratio"] + t * (hi["ratio"] - lo["ratio"]), lo["correct"] + t * (hi["correct"] - lo["correct"])
    last = curve[-1] if curve[-1]["precision"] >= target else curve[0]
    return last["ratio"], last["correct"]


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "docs/results/pooling")
    rows = []
    for f in root.glob("warps-ratio-pool*.json"):
        j = json.loads(f.read_text())
        n = j.get("domain_pooling", int(re.search(r"pool(\d+)", f.name).group(1)))
        step = j.get("pooling_step", 0.25)  # the default, before the step was recorded
        ratio, correct = at_precision(j["descriptors"]["geodesc"]["curve"], j["baseline_precision"])
        _, sift = at_precision(j["descriptors"]["sift"]["curve"], j["baseline_precision"])
        rows.append((n > 1, step, n, ratio, correct, sift))
    if not rows:
        sys.exit(f"pooling_table: no warps-ratio-pool*.json in {root}")
    rows.sort()
    base = rows[0][4] if rows[0][2] == 1 else None
    print("| windows | step (log2) | ratio at SIFT's precision | correct matches there | vs 1 window | SIFT at 0.8 |")
    print("| --- | --- | --- | --- | --- | --- |")
    for _, step, n, ratio, correct, sift in rows:
        rel = f"{correct / base:.3f}x" if base else ""
        print(f"| {n} | {step if n > 1 else ''} | {ratio:.3f} | {correct:,.0f} | {rel} | {sift:,.0f} |")


if __name__ == "__main__":
    main()
