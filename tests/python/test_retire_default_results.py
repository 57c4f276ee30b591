"""scripts/retire_default_results.py (run by scripts/ship_model.sh): the old default's
"-geodesc" result files, and their pictures, take its id in their names; the new
default's files stay; a file that names no model stops it before anything moves."""
import json
import os
import subprocess
import sys

SCRIPT = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "retire_default_results.py")
OLD, NEW = "0269be2538b2c216", "7dbf921570f98047"


def retire(results, new_id=NEW):
    return subprocess.run([sys.executable, SCRIPT, new_id, str(results)], stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True)


def test_old_default_files_take_its_id_and_the_new_ones_stay(tmp_path):
    (tmp_path / "beyond-the-paper").mkdir()
    (tmp_path / "hpatches-geodesc.json").write_text(json.dumps({"model": OLD}))
    (tmp_path / "hpatches-geodesc.png").write_bytes(b"png")
    (tmp_path / "graf1-3-geodesc.json").write_text(json.dumps({"model_id": OLD}))  # `match` names it so
    (tmp_path / "beyond-the-paper" / "hpatches-geodesc-d64-whiten.json").write_text(json.dumps({"model": OLD}))
    (tmp_path / "homography-geodesc.json").write_text(json.dumps({"model": NEW}))  # a resumed ship's
    (tmp_path / "hpatches-sift.json").write_text(json.dumps({"descriptor": "sift"}))
    r = retire(tmp_path)
    assert r.returncode == 0, r.stderr
    names = sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*") if p.is_file())
    assert names == ["beyond-the-paper/hpatches-0269be25-d64-whiten.json", "graf1-3-0269be25.json",
                     "homography-geodesc.json", "hpatches-0269be25.json", "hpatches-0269be25.png", "hpatches-sift.json"]
    # Run again: nothing left to move.
    assert retire(tmp_path).stdout == ""


def test_a_file_without_a_model_is_refused(tmp_path):
    (tmp_path / "hpatches-geodesc.json").write_text(json.dumps({"model": OLD}))
    (tmp_path / "ratio-geodesc.json").write_text(json.dumps({"benchmark": "ratio"}))
    r = retire(tmp_path)
    assert r.returncode != 0
    assert "names no model" in r.stderr and r.stderr.count("\n") == 1
    assert (tmp_path / "ratio-geodesc.json").exists() and (tmp_path / "hpatches-geodesc.json").exists()


def test_an_existing_target_is_not_overwritten(tmp_path):
    (tmp_path / "hpatches-geodesc.json").write_text(json.dumps({"model": OLD}))
    (tmp_path / "hpatches-0269be25.json").write_text("{}")
    r = retire(tmp_path)
    assert r.returncode != 0 and "not overwritten" in r.stderr
    assert (tmp_path / "hpatches-geodesc.json").exists()
