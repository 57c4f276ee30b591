#!/usr/bin/env python3
"""Folds `geodesc match --json` files of the view-synthesis study into one small
docs/results/beyond-the-paper/views.json: every field but the per-match list, which the tables never read
(the 42 full files were 6.5 MB). Entries already there are kept unless a file replaces them.
   usage: scripts/slim_view_results.py NAME-views.json [NAME-plain.json ...]
   (NAME-views.json: match --view-synthesis; NAME-plain.json: the plain match; NAME-extract.json and
    other suffixes: any other variant, keyed by the suffix)"""
import json
import os
import sys

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "docs", "results", "beyond-the-paper", "views.json")


def main(paths):
    try:
        with open(OUT) as f:
            slim = json.load(f)
    except FileNotFoundError:
        slim = {}
    for p in paths:
        base = os.path.basename(p)[:-len(".json")]
        name, _, variant = base.rpartition("-")
        if not name:
            sys.exit(f"{p}: the name must be PAIR-VARIANT.json (e.g. graf-1-6-views.json)")
        with open(p) as f:
            j = json.load(f)
        j.pop("matches", None)
        slim.setdefault(name, {})[variant] = j
    tmp = OUT + ".tmp"
    with open(tmp, "w") as f:
        json.dump(dict(sorted(slim.items())), f, indent=1, sort_keys=True)
        f.write("\n")
    os.replace(tmp, OUT)  # atomic: a reader never sees half a file


if __name__ == "__main__":
    main(sys.argv[1:])
