"""geodesc.reconstruct: the CLI's `reconstruct` from Python, on the rendered
room-corner scene (tests/tools/make_synthetic_scene)."""
import os
import shutil
import subprocess

import pytest

import geodesc

pytestmark = pytest.mark.skipif(shutil.which("colmap") is None, reason="colmap is not installed")


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    tool = os.environ.get("GEODESC_SYNTHETIC_SCENE")
    if not tool:
        tool = os.path.join(os.path.dirname(__file__), "..", "..", "build", "tests", "make_synthetic_scene")
    assert os.access(tool, os.X_OK), f"no make_synthetic_scene at {tool} (set GEODESC_SYNTHETIC_SCENE)"
    folder = tmp_path_factory.mktemp("scene") / "images"
    subprocess.run([tool, str(folder), "5"], check=True, stdout=subprocess.DEVNULL)
    return folder


def test_reconstruct_defaults_and_paper_protocol(scene, tmp_path):
    r = geodesc.reconstruct(str(scene), str(tmp_path / "out"), descriptor="sift")
    assert r["registered_images"] == r["images"] == 5
    assert r["points"] > 500 and r["mean_reprojection_error"] < 1.0
    assert not r["model_dir"].endswith("refined")  # the defaults do not refine
    assert os.path.isfile(r["database"])
    with pytest.raises(OSError, match="exists already"):
        geodesc.reconstruct(str(scene), str(tmp_path / "out"), descriptor="sift")
    p = geodesc.reconstruct(str(scene), str(tmp_path / "out"), descriptor="sift", paper_protocol=True,
                            refine=True, overwrite=True)
    assert p["model_dir"].endswith("refined") and p["registered_images"] == 5


def test_reconstruct_bad_input(tmp_path):
    with pytest.raises(OSError, match="no such image directory"):
        geodesc.reconstruct(str(tmp_path / "none"), str(tmp_path / "out"))
    with pytest.raises(ValueError):
        geodesc.reconstruct(str(tmp_path), str(tmp_path / "out"), descriptor="nope")
