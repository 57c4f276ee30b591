"""scripts/checkpoint_table.py: the held-out warps column's AP (HPatches-style:
precision at each correct nearest neighbour, over all judged keypoints) from
the precision curve that `geodesc eval ratio` writes."""
import json
import os
import subprocess
import sys

SCRIPT = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "checkpoint_table.py")


def curve(points):
    return [{"ratio": r, "putative": p, "correct": c, "precision": c / p} for r, p, c in points]


def test_warps_ap_and_nn_accuracy(tmp_path):
    # 10 judged keypoints; ranked by ratio: 4 correct of 4, then 1 of 2, then 1 of 4.
    ours = {"samples": 10, "curve": curve([(0.5, 4, 4), (0.75, 6, 5), (1.0, 10, 6)])}
    sift = {"samples": 10, "curve": curve([(0.5, 2, 2), (0.75, 4, 3), (1.0, 10, 5)])}
    (tmp_path / "warps-step100.json").write_text(json.dumps({"descriptors": {"geodesc": ours, "sift": sift}}))
    (tmp_path / "patches-step200.json").write_text(json.dumps({"metrics": {"matchset_accuracy": 0.5}}))
    out = subprocess.run([sys.executable, SCRIPT, str(tmp_path)], check=True, stdout=subprocess.PIPE,
                         text=True).stdout.splitlines()
    header = [c.strip() for c in out[0].strip("|").split("|")]
    rows = {r.split("|")[1].strip(): [c.strip() for c in r.strip("|").split("|")] for r in out[2:]}
    warps = header.index("held-out warps AP / NN % (SIFT AP)")
    # (4 x 1 + 1 x 5/6 + 1 x 0.6) / 10 = 54.3 %; SIFT (2 + 3/4 + 0.5 x 2) / 10 = 37.5 %
    assert rows["100"][warps] == "54.3 / 60.0 (37.5)"
    assert rows["200"][warps] == "-"
    assert rows["200"][header.index("held-out top-1 %")] == "50.00"


def test_empty_folder_is_a_clear_error(tmp_path):
    r = subprocess.run([sys.executable, SCRIPT, str(tmp_path)], stderr=subprocess.PIPE, text=True)
    assert r.returncode != 0 and "no <benchmark>-step<N>.json files" in r.stderr
