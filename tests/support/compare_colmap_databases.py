#!/usr/bin/env python3
"""Exit 0 if two COLMAP databases hold the same cameras, images, keypoints,
descriptors and raw matches (row by row, by id), else print the first
difference and exit 1. For the sharded-pipeline tests (tests/slurm,
tests/python): the merge must give what colmap-export gives in one process.
   usage: compare_colmap_databases.py A.db B.db"""
import sqlite3
import sys

TABLES = {
    "cameras": "camera_id",
    "images": "image_id",
    "keypoints": "image_id",
    "descriptors": "image_id",
    "matches": "pair_id",
}


def rows(path, table, key):
    with sqlite3.connect(f"file:{path}?mode=ro", uri=True) as db:
        return db.execute(f"SELECT * FROM {table} ORDER BY {key}").fetchall()


def main(a, b):
    for table, key in TABLES.items():
        ra, rb = rows(a, table, key), rows(b, table, key)
        if len(ra) != len(rb):
            print(f"{table}: {len(ra)} rows in {a}, {len(rb)} in {b}")
            return 1
        for x, y in zip(ra, rb):
            if x != y:
                print(f"{table}: first difference at {key} {x[0]}")
                return 1
        print(f"{table}: {len(ra)} rows identical")
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1], sys.argv[2]))
