"""scripts/sfm_pair_table.py: matches and verified matches per image gap, and
the keypoints with any verified match, read from COLMAP databases."""
import json
import os
import sqlite3
import subprocess
import sys

import numpy as np

SCRIPT = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "sfm_pair_table.py")


def write_database(path, verified, keypoints=b"k"):
    """Three images of 10 keypoints (`keypoints` their data); `verified` maps (i, j) (image ids 1..3) to
    keypoint index pairs; every pair also has 5 raw matches."""
    path.mkdir()
    con = sqlite3.connect(path / "database.db")
    con.execute("CREATE TABLE images (image_id INTEGER, name TEXT)")
    con.execute("CREATE TABLE keypoints (image_id INTEGER, rows INTEGER, data BLOB)")
    con.execute("CREATE TABLE matches (pair_id INTEGER, rows INTEGER, data BLOB)")
    con.execute("CREATE TABLE two_view_geometries (pair_id INTEGER, rows INTEGER, data BLOB)")
    for i, name in ((1, "0002.jpg"), (2, "0000.jpg"), (3, "0001.jpg")):  # ids out of name order
        con.execute("INSERT INTO images VALUES (?, ?)", (i, name))
        con.execute("INSERT INTO keypoints VALUES (?, 10, ?)", (i, keypoints))
    for (a, b), rows in verified.items():
        pair_id = 2147483647 * min(a, b) + max(a, b)
        con.execute("INSERT INTO matches VALUES (?, 5, NULL)", (pair_id,))
        con.execute("INSERT INTO two_view_geometries VALUES (?, ?, ?)",
                    (pair_id, len(rows), np.array(rows, np.uint32).tobytes()))
    con.commit()
    con.close()


def run_on(tmp_path, *names):
    """The script's stdout and JSON table for the databases tmp_path/NAME."""
    out = tmp_path / "t.json"
    text = subprocess.run([sys.executable, SCRIPT, "--json", str(out)] + [f"{n}={tmp_path / n}" for n in names],
                          check=True, stdout=subprocess.PIPE, text=True).stdout
    return text, json.loads(out.read_text())


def test_gaps_ratios_and_keypoint_coverage(tmp_path):
    # Name order: image 2 (0000), 3 (0001), 1 (0002): gap 1 pairs (2, 3), (3, 1); gap 2 pair (2, 1).
    write_database(tmp_path / "a", {(2, 3): [(0, 0), (1, 1)], (1, 3): [(0, 2)], (1, 2): [(5, 5)]})
    write_database(tmp_path / "b", {(2, 3): [(0, 0), (1, 1), (2, 2), (3, 3)], (1, 3): [(0, 2)],
                                    (1, 2): [(0, 0), (6, 6)]})
    text, t = run_on(tmp_path, "a", "b")
    assert t["gaps"] == [1, 2]
    assert t["runs"]["a"]["verified"] == [1.5, 1.0] and t["runs"]["b"]["verified"] == [2.5, 2.0]
    assert t["runs"]["a"]["matches"] == [5.0, 5.0] and t["runs"]["a"]["pairs"] == [2, 1]
    # a: image 1 {0, 5}, 2 {0, 1, 5}, 3 {0, 1, 2} -> 8 of 30; b: 1 {0, 6}, 2 {0, 1, 2, 3, 6}, 3 {0, 1, 2, 3} -> 11.
    assert (t["runs"]["a"]["keypoints_verified"], t["runs"]["b"]["keypoints_verified"]) == (8, 11)
    assert t["runs"]["b"]["verified_total"] == 7
    assert "1.67" in text and "2.00" in text  # gap 1 and gap 2 ratios b / a
    # Same keypoints: any run 1 {0, 5, 6}, 2 {0, 1, 2, 3, 5, 6}, 3 {0, 1, 2, 3} -> 13; every run 1 {0}, 2 {0, 1}, 3 {0, 1, 2} -> 6.
    assert t["same_keypoints"] == {"keypoints": 30, "any_run": 13, "every_run": 6}


def test_no_union_over_runs_on_other_keypoints(tmp_path):
    write_database(tmp_path / "a", {(2, 3): [(0, 0)]})
    write_database(tmp_path / "b", {(2, 3): [(0, 0)]}, keypoints=b"other")
    text, t = run_on(tmp_path, "a", "b")
    assert "same_keypoints" not in t and "no union" in text


def test_a_folder_without_a_database_is_a_clear_error(tmp_path):
    r = subprocess.run([sys.executable, SCRIPT, f"x={tmp_path}"], stderr=subprocess.PIPE, text=True)
    assert r.returncode != 0 and "WORK/database.db" in r.stderr
