#!/usr/bin/env python3
"""Every figure of the README's "How good it is" table equals the result file it names (as the README rounds
it), so that the table cannot drift from docs/results/. Each row names its SIFT and GeoDesc files in its last
column; READERS says which fields of those files the row prints. A row without a reader fails too.
   usage: tests/docs/readme_figures.py [README.md]"""
import json
import os
import re
import sys

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))


def pct(x):
    return f"{100 * x:.1f}"


def count(x):
    return f"{x:,}"


def hpatches(d):
    return " / ".join(pct(d["mean"][k]) for k in ("verification", "matching", "retrieval"))


# Row label (its first cell, up to the first comma or colon) -> what the row prints of one result file.
READERS = {
    "graf 1-3": lambda d: count(d["correct"]),
    "Oxford": lambda d: f'{pct(d["overall"]["matching_score"])} / {pct(d["overall"]["recall"])}',
    "Strecha Herzjesu-P8 SfM": lambda d: f'{d["registered_images"]} / {count(d["sparse_points"])}',
    "Strecha Fountain-P11 SfM": lambda d: f'{d["registered_images"]} / {count(d["sparse_points"])}',
    "HPatches-format patches (made from Oxford)": hpatches,
    "the same patches as cut (sharper than the model's own)": hpatches,
}


def table(readme):
    """The rows of the first table under the heading "## How good it is"."""
    text = open(readme, encoding="utf-8").read()
    section = text.split("\n## How good it is\n", 1)
    if len(section) != 2:
        sys.exit(f"{readme}: no section \"## How good it is\"")
    rows = []
    for line in section[1].split("\n## ", 1)[0].splitlines():
        if line.startswith("|") and not line.startswith("| ---"):
            rows.append([c.strip() for c in line.strip("|").split("|")])
    return rows[0], rows[1:]


def main():
    readme = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "README.md")
    header, rows = table(readme)
    if header[:3] != ["benchmark", "SIFT", "GeoDesc (shipped model)"] or not rows:
        sys.exit(f"{readme}: the table's columns are {header}")
    errors = []
    for row in rows:
        label = re.split(r"[,:]", row[0])[0].strip()
        reader = READERS.get(label)
        if reader is None:
            errors.append(f"row '{row[0]}': no reader for it in {os.path.basename(__file__)}")
            continue
        files = re.findall(r"\]\(([^)]+\.json)\)", row[3])
        if len(files) != 2:
            errors.append(f"row '{row[0]}': names {len(files)} result files, not 2 (SIFT, GeoDesc)")
            continue
        for cell, path in zip(row[1:3], files):
            try:
                with open(os.path.join(os.path.dirname(readme), path), encoding="utf-8") as f:
                    want = reader(json.load(f))
            except (OSError, KeyError, ValueError) as e:
                errors.append(f"row '{row[0]}': {path}: {e}")
                continue
            if cell != want:
                errors.append(f"row '{row[0]}': README says {cell}, {path} says {want}")
    for e in errors:
        print(f"readme.figures: {e}", file=sys.stderr)
    if errors:
        return 1
    print(f"readme.figures: {2 * len(rows)} figures of {len(rows)} rows match their result files")
    return 0


if __name__ == "__main__":
    sys.exit(main())
