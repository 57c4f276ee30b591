#!/usr/bin/env python3
"""Keeps the previous default model's benchmark files when a new default ships
(scripts/ship_model.sh): run_benchmarks.sh keeps every result file that exists,
so the "-geodesc" files of the old default would otherwise stand for the new one.
Each docs/results/*-geodesc*.json (and beyond-the-paper/*-geodesc*.json) written for
another model than NEW_ID is renamed to *-<its id's first 8 hex digits>*, with
the picture of the same name; the report names rows by model id, not file name,
so the old default stays in docs/RESULTS.md beside the new one. Files already
of NEW_ID are left alone, so that a ship resumed after an interruption keeps
what it measured.   usage: scripts/retire_default_results.py NEW_ID [RESULTS_DIR]"""
import glob
import json
import os
import sys


def model_id(path):
    with open(path) as f:
        j = json.load(f)
    return j.get("model") or j.get("model_id") or ""


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__.splitlines()[-1].strip())
    new_id = sys.argv[1]
    results = sys.argv[2] if len(sys.argv) == 3 else os.path.join(os.path.dirname(__file__), "..", "docs", "results")
    files = glob.glob(os.path.join(results, "*-geodesc*.json")) + glob.glob(os.path.join(results, "beyond-the-paper", "*-geodesc*.json"))
    # Every file is checked before any moves, so that a refusal leaves the folder as it was.
    moves = []
    for path in sorted(files):
        old = model_id(path)
        if not old:
            sys.exit(f"{path}: names no model (its 'model' or 'model_id'), so it cannot be told apart")
        if old == new_id:
            continue
        for src in (path, path[: -len(".json")] + ".png"):
            if not os.path.exists(src):
                continue
            folder, name = os.path.split(src)
            dst = os.path.join(folder, name.replace("-geodesc", "-" + old[:8], 1))
            if os.path.exists(dst):
                sys.exit(f"{dst}: exists already, not overwritten")
            moves.append((src, dst))
    for src, dst in moves:
        os.rename(src, dst)
        print(f"{src} -> {dst}")

if __name__ == "__main__":
    main()
