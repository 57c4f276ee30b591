"""scripts/frame_oracle.py: frames carried by a homography, mutual NN with and
without the ratio test, and a run on a generated Oxford-style sequence."""
import importlib.util
import json
import os
import subprocess
import sys

import cv2
import numpy as np

from conftest import DATA

SCRIPT = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "frame_oracle.py")
spec = importlib.util.spec_from_file_location("frame_oracle", SCRIPT)
frame_oracle = importlib.util.module_from_spec(spec)
spec.loader.exec_module(frame_oracle)


def unit(rows):
    rows = np.asarray(rows, np.float32)
    return rows / np.linalg.norm(rows, axis=1, keepdims=True)


def test_carried_frames_scale_and_turn_with_the_homography():
    kp = np.array([[10.0, 20.0, 2.0, 0.0]])
    turn = np.pi / 2
    H = np.array([[0, -2, 5], [2, 0, 7], [0, 0, 1]], np.float64)  # 2x, a quarter turn, a shift
    x, y, sigma, theta = frame_oracle.carried_frames(kp, H)[0]
    assert (x, y) == (5 - 40, 7 + 20)
    assert np.isclose(sigma, 4.0) and np.isclose(theta, turn)


def test_ratio_drops_the_ambiguous_mutual_match():
    da = unit([[1, 0, 0], [0, 1, 0]])
    # The first row's partner has a near twin; the second row's is clear.
    db = unit([[1, 0.05, 0], [1, -0.052, 0], [0, 1, 0]])
    i, j = frame_oracle.mutual_nn(da, db)
    assert list(zip(i, j)) == [(0, 0), (1, 2)]
    i, j = frame_oracle.mutual_nn(da, db, ratio=0.9)
    assert list(zip(i, j)) == [(1, 2)]
    # ratio >= 1 (or 0) is off, as in geodesc match.
    assert len(frame_oracle.mutual_nn(da, db, ratio=1.0)[0]) == 2


def test_a_generated_sequence_end_to_end(tmp_path):
    """img2..img6 are img1 turned a little more each time, with Oxford-style H files:
    the ratio keeps a subset of the correct matches, and exact frames help."""
    img1 = cv2.resize(cv2.imread(os.path.join(DATA, "graf1.png"), cv2.IMREAD_GRAYSCALE), (400, 320))
    seq = tmp_path / "oxford" / "generated"
    seq.mkdir(parents=True)
    cv2.imwrite(str(seq / "img1.png"), img1)
    for n in range(2, 7):
        H = np.vstack([cv2.getRotationMatrix2D((200, 160), 8.0 * (n - 1), 1.0 - 0.03 * n), [0, 0, 1]])
        cv2.imwrite(str(seq / f"img{n}.png"), cv2.warpPerspective(img1, H, (400, 320)))
        fs = cv2.FileStorage(str(seq / f"H1to{n}p.xml"), cv2.FILE_STORAGE_WRITE)
        fs.write(f"H1{n}", H)
        fs.release()
    runs = {}
    for ratio in (0, 0.9):
        out = tmp_path / f"r{ratio}.json"
        subprocess.run([sys.executable, SCRIPT, "--oxford", str(tmp_path / "oxford"), "--ratio", str(ratio),
                        "--json", str(out)], check=True, stdout=subprocess.PIPE)
        runs[ratio] = json.loads(out.read_text())
    assert runs[0.9]["ratio"] == 0.9 and len(runs[0.9]["pairs"]) == 5
    for plain, ratio in zip(runs[0]["pairs"], runs[0.9]["pairs"]):
        assert 0 < ratio["correct"]["detected"] <= plain["correct"]["detected"] <= plain["partners"]
        assert np.isclose(plain["detected"], plain["correct"]["detected"] / plain["inside"])
    frame = sum(p["correct"]["frame"] for p in runs[0]["pairs"])
    assert frame >= sum(p["correct"]["detected"] for p in runs[0]["pairs"])
