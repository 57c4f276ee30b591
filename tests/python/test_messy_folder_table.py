"""scripts/messy_folder_table.py: cross-scene verified pairs, models and distractors from a database and
binary models that the test writes."""
import json
import os
import sqlite3
import struct
import subprocess
import sys

SCRIPT = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "messy_folder_table.py")
NAMES = ["bundler_kermit--k0.jpg", "bundler_kermit--k1.jpg", "sceaux_castle--c0.jpg", "fox--f0.jpg"]


def write_model(d, names, points):
    os.makedirs(d)
    with open(os.path.join(d, "images.bin"), "wb") as f:
        f.write(struct.pack("<Q", len(names)))
        for i, name in enumerate(names):
            f.write(struct.pack("<I7dI", i + 1, 1, 0, 0, 0, 0, 0, 0, 1) + name.encode() + b"\0")
            f.write(struct.pack("<Q", 1) + struct.pack("<ddq", 1.0, 2.0, -1))
    with open(os.path.join(d, "points3D.bin"), "wb") as f:
        f.write(struct.pack("<Q", points))


def test_record_and_table(tmp_path):
    run = tmp_path / "run"
    os.makedirs(run)
    db = sqlite3.connect(run / "database.db")
    db.execute("CREATE TABLE images (image_id INTEGER, name TEXT)")
    db.execute("CREATE TABLE two_view_geometries (pair_id INTEGER, rows INTEGER)")
    for i, name in enumerate(NAMES):
        db.execute("INSERT INTO images VALUES (?, ?)", (i + 1, name))
    for a, b, rows in ((1, 2, 300), (1, 3, 21), (2, 4, 0)):  # kermit-kermit, kermit-castle (wrong), none
        db.execute("INSERT INTO two_view_geometries VALUES (?, ?)", (2147483647 * a + b, rows))
    db.commit()
    write_model(run / "sparse" / "0", NAMES[:3], 50)
    write_model(run / "sparse" / "1", NAMES[3:], 5)
    out = tmp_path / "geodesc.json"
    subprocess.run([sys.executable, SCRIPT, "record", str(run), "12", str(out)], check=True)
    r = json.load(open(out))
    assert r["verified_pairs_within_scenes"] == 1 and r["verified_pairs_across_scenes"] == 1
    assert r["cross_pairs"][0] == {"images": NAMES[:1] + NAMES[2:3], "verified_matches": 21}
    assert r["models"][0]["scenes"] == ["bundler_kermit", "sceaux_castle"] and r["models"][0]["points"] == 50
    assert r["distractors_registered"] == ["fox--f0.jpg"] and r["unregistered"] == []
    table = subprocess.run([sys.executable, SCRIPT, "table", str(out)], check=True, capture_output=True,
                           text=True).stdout
    assert "| geodesc | 1 | 3: bundler_kermit+sceaux_castle (50 points); 1: fox (5 points) | none | 1 | 12 |" in table
    assert r["image_names"] == sorted(NAMES)
