"""examples/match_pair.py runs and writes its picture."""
import os
import subprocess
import sys

import cv2

EXAMPLE = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "match_pair.py")


def test_example_matches_the_pair(pair, tmp_path):
    _, paths, _ = pair
    out = tmp_path / "m.png"
    text = subprocess.run([sys.executable, EXAMPLE, *map(str, paths), "--max-keypoints", "600", "--out", str(out)],
                          check=True, stdout=subprocess.PIPE, text=True).stdout
    assert "inliers" in text and "correct" not in text
    assert cv2.imread(str(out)).shape[1] == 800
