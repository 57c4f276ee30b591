"""scripts/camera_accuracy_table.py: the camera-accuracy rule on made-up records."""
import json
import os
import subprocess
import sys

SCRIPT = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "camera_accuracy_table.py")


def record(root, scene, row, runs, images=4):
    """runs: (registered, points, rotation deg, position) per mapping run."""
    os.makedirs(root / scene, exist_ok=True)
    mapping = [{"registered_images": r, "sparse_points": p, "observations": 3 * p,
                "camera_accuracy": {"median_rotation_error_deg": rot, "median_position_error": pos}}
               for r, p, rot, pos in runs]
    with open(root / scene / (row + ".json"), "w") as f:
        json.dump({"images": images, "mapping_runs": mapping, "seconds": {"features": 1.0, "mapping": 2.0}}, f)


def run(root, *flags):
    p = subprocess.run([sys.executable, SCRIPT, str(root), *flags], capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


def test_score_is_the_mean_of_the_error_ratios_and_fewer_images_is_out(tmp_path):
    for scene in ("a", "a@2"):
        record(tmp_path, scene, "colmap-colmap", [(4, 100, 1.0, 0.1)] * 3)
    # half the baseline's errors on one scene, equal on the other: (0.5 + 0.5 + 1 + 1) / 4
    record(tmp_path, "a", "good-geodesc", [(4, 200, 0.4, 0.04), (4, 200, 0.6, 0.06), (4, 200, 0.5, 0.05)])
    record(tmp_path, "a@2", "good-geodesc", [(4, 200, 1.0, 0.1)] * 3)
    # better cameras, but an image short on one scene: out
    record(tmp_path, "a", "short-geodesc", [(4, 300, 0.1, 0.01)] * 3)
    record(tmp_path, "a@2", "short-geodesc", [(3, 300, 0.1, 0.01)] * 3)
    # a wrong model: huge errors
    record(tmp_path, "a", "wrong-geodesc", [(4, 500, 150.0, 3.0)] * 3)
    record(tmp_path, "a@2", "wrong-geodesc", [(4, 500, 1.0, 0.1)] * 3)
    os.makedirs(tmp_path / "a" / "consistency")
    with open(tmp_path / "a" / "consistency" / "wrong-geodesc.json", "w") as f:
        json.dump({"verified_matches": {"fraction_above_px": {"4": 0.25}}}, f)
    rc, out, err = run(tmp_path, "--score")
    assert rc == 0, err
    assert "| 150.00 **wrong** | 3.0000 | 25.0 % |" in out
    assert "| good-geodesc | **0.750** (wins) | 0.50 / 0.50 | 1.00 / 1.00 |" in out
    assert "out: a@2: 3.0 images registered against 4.0" in out
    assert "winner: good-geodesc" in err
    assert "150.00 **wrong**" in out
    # rows in scene order, a scene's subsets after it, the baseline first
    assert out.index("| a | colmap-colmap |") < out.index("| a | good-geodesc |") < out.index("| a@2 | colmap-colmap |")


def test_ties_within_two_percent_go_to_more_points(tmp_path):
    record(tmp_path, "a", "colmap-colmap", [(4, 100, 1.0, 0.1)])
    record(tmp_path, "a", "lean-geodesc", [(4, 100, 0.50, 0.05)])
    record(tmp_path, "a", "rich-geodesc", [(4, 900, 0.505, 0.0505)])
    rc, out, err = run(tmp_path, "--score")
    assert rc == 0, err
    assert "winner: rich-geodesc" in err


def test_missing_folder_is_one_line(tmp_path):
    rc, out, err = run(tmp_path / "none")
    assert rc != 0 and err.strip().count("\n") == 0 and "no such results folder" in err


def test_a_pipeline_without_a_model(tmp_path):
    # The baseline failed on one scene: shown, left out of the score; a row that failed where the baseline
    # made a model is out.
    record(tmp_path, "a", "colmap-colmap", [(4, 100, 1.0, 0.1)])
    record(tmp_path, "a", "ours-geodesc", [(4, 100, 0.5, 0.05)])
    record(tmp_path, "b", "ours-geodesc", [(4, 100, 0.5, 0.05)])
    (tmp_path / "b" / "colmap-colmap.failed").write_text("geodesc: colmap mapper failed (exit code 1)\n")
    record(tmp_path, "a", "bad-geodesc", [(4, 100, 0.1, 0.01)])
    (tmp_path / "b" / "bad-geodesc.failed").write_text("")
    (tmp_path / "a" / "bad-geodesc.json").unlink()
    (tmp_path / "a" / "bad-geodesc.failed").write_text("geodesc: no model\n")
    rc, out, err = run(tmp_path, "--score")
    assert rc == 0, err
    assert "| b | colmap-colmap | **no model** |" in out
    assert "| ours-geodesc | **0.500** (wins) | 0.50 / 0.50 |" in out
    assert "out: a: no model" in out
    assert "b, colmap-colmap: geodesc: colmap mapper failed (exit code 1)" in out
